/* Timing of the voxel pipeline on the room scene (not a test; no pass/fail): voxelize, coarse
 * build, classification (fine 128, coarse f=4, 4x4 clusters) and fine steps saved. The
 * classification is timed twice in the same run: alvis_coarse_classify (the fast pair test)
 * and every masked pair through alvis_coarse_classify_pair_reference (the original), with the
 * pairs where the two differ.
 * Build and run (not in the Makefile's suites):
 *   cc -std=c99 -O2 -D_POSIX_C_SOURCE=199309L -Icore -Itests tests/bench/bench_voxel.c \
 *      build/libalvis_core.a -lm -o build/bench_voxel && build/bench_voxel [res] [factor] */
#include "alvis_voxel.h"
#include "scene_builder.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static uint32_t fine_words[512 * 512 * 16], scratch_words[512 * 512 * 16];
static uint8_t cflags[256 * 256 * 256], cmask[256 * 256 * 256];
static uint32_t classes[64 * 64 * 64 * 16 / 16 * 4];
static unsigned char edge_scratch[1 << 20];

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts); /* CPU time: the machine is shared */
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint32_t rng = 99u;
static float rnd(void) {
    rng = rng * 1664525u + 1013904223u;
    return (float)(rng >> 8) / 16777216.0f;
}

int main(int argc, char **argv) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    float w0[3] = {-2, 0, -2}, w1[3] = {2, 0, -2}, w3[3] = {-2, 3, -2};
    float l0[3] = {-0.8f, 1, -1.8f}, l1[3] = {0.8f, 1, -1.8f}, l3[3] = {-0.8f, 1.9f, -1.8f};
    float b0[3] = {-1.2f, 0, -0.5f}, b1[3] = {-0.6f, 0.6f, 0.1f};
    float c0[3] = {0.4f, 0, 0.2f}, c1[3] = {1.0f, 0.9f, 0.8f};
    int res = argc > 1 ? atoi(argv[1]) : 128, factor = argc > 2 ? atoi(argv[2]) : 4, m, e, i;
    unsigned char solid[TSB_MAX_MESHES];
    alvis_scene *sc;
    alvis_voxel_grid g;
    alvis_coarse_grid c;
    size_t masked = 0, unocc = 0, k, ref_unocc = 0, ref_looser = 0, ref_tighter = 0;
    double t0, t1, t2, t3, t4, t5, sf = 0, scl = 0;
    float eps;
    tsb_reset();
    m = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    e = tsb_material(0, 0, 0, 4, 4, 4, 0);
    tsb_quad(m, f0, f1, f3);
    tsb_quad(m, w0, w1, w3);
    tsb_quad(e, l0, l1, l3);
    tsb_box(m, b0, b1);
    tsb_box(m, c0, c1);
    sc = tsb_finish();
    if (!sc) return 1;
    for (i = 0; i < (int)sc->mesh_count; i++) {
        int closed = 0;
        alvis_mesh_is_closed(sc, (uint32_t)i, 1e-4f, edge_scratch, sizeof edge_scratch, &closed);
        solid[i] = (unsigned char)closed;
    }
    if (alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, res, fine_words,
                               sizeof fine_words / 4, &g) != ALVIS_OK)
        return 1;
    t0 = now();
    alvis_voxelize_scene(&g, sc, solid, scratch_words, sizeof scratch_words / 4);
    t1 = now();
    if (alvis_coarse_build(&g, factor, cflags, sizeof cflags, &c) != ALVIS_OK) return 1;
    alvis_coarse_mask_near_occupied(&c, cmask);
    t2 = now();
    eps = (float)ALVIS_VOXEL_OFFSET_CELLS * g.cell;
    if (alvis_coarse_classify(&g, &c, sc->lights, 1, 4, 4, eps, cmask, classes, sizeof classes / 4,
                              &unocc) != ALVIS_OK)
        return 1;
    t3 = now();
    for (k = 0; k < c.cell_count; k++) masked += cmask[k];
    t4 = now();
    for (k = 0; k < c.cell_count; k++) {
        int cx, cy;
        if (!cmask[k]) continue;
        for (cy = 0; cy < 4; cy++)
            for (cx = 0; cx < 4; cx++) {
                unsigned r = alvis_coarse_classify_pair_reference(
                    &g, &c, k, &sc->lights[0], (float)cx / 4.0f, (float)cy / 4.0f,
                    (float)(cx + 1) / 4.0f, (float)(cy + 1) / 4.0f, eps, NULL);
                unsigned fcls = alvis_vis_class_get(classes, k * 16 + (size_t)(cy * 4 + cx));
                ref_unocc += r == ALVIS_VIS_UNOCCLUDED;
                if (r == ALVIS_VIS_UNOCCLUDED && fcls != r) ref_tighter++;
                if (r != ALVIS_VIS_UNOCCLUDED && fcls == ALVIS_VIS_UNOCCLUDED) ref_looser++;
            }
    }
    t5 = now();
    /* steps: receivers on the floor and the boxes' tops toward random VPLs */
    for (i = 0; i < 200000; i++) {
        const alvis_light *l = &sc->lights[0];
        float x[3], n[3] = {0, 1, 0}, y[3], a[3], b[3], s = rnd(), t = rnd();
        uint32_t s1, s2;
        int j;
        x[0] = -2 + 4 * rnd(); x[1] = 0; x[2] = -2 + 4 * rnd();
        for (j = 0; j < 3; j++) y[j] = l->origin[j] + s * l->edge_s[j] + t * l->edge_t[j];
        if (l->normal[0] * (x[0] - y[0]) + l->normal[1] * (x[1] - y[1]) + l->normal[2] * (x[2] - y[2]) <= 0) continue;
        alvis_voxel_segment_endpoints(x, n, y, l->normal, eps, a, b);
        alvis_voxel_segment_blocked(&g, a, b, &s1);
        alvis_voxel_visible_classified(&g, &c, classes, 16, a, b, (uint32_t)alvis_light_cluster(4, 4, s, t), &s2);
        sf += s1;
        scl += s2;
    }
    printf("grid %dx%dx%d, coarse f=%d %dx%dx%d, 16 clusters\n", g.res[0], g.res[1], g.res[2],
           factor, c.res[0], c.res[1], c.res[2]);
    printf("voxelize %.2f ms, coarse build + mask %.2f ms\n", 1e3 * (t1 - t0), 1e3 * (t2 - t1));
    printf("classify: %zu masked cells x 16 = %zu pairs in %.1f ms = %.2f us/pair; %.1f%% unoccluded\n",
           masked, masked * 16, 1e3 * (t3 - t2), 1e6 * (t3 - t2) / (double)(masked * 16),
           100.0 * (double)unocc / (double)(masked * 16));
    printf("reference: %.1f ms = %.2f us/pair; %.1f%% unoccluded; speed-up %.1fx; fast PARTIAL "
           "where reference UNOCCLUDED %zu, fast UNOCCLUDED where reference PARTIAL %zu\n",
           1e3 * (t5 - t4), 1e6 * (t5 - t4) / (double)(masked * 16),
           100.0 * (double)ref_unocc / (double)(masked * 16), (t5 - t4) / (t3 - t2), ref_tighter,
           ref_looser);
    printf("floor receivers: fine steps saved %.1f%%\n", 100.0 * (1.0 - scl / sf));
    return 0;
}
