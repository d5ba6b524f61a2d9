/* Voxel resolution against error and time on the GLES renderer (issue 15 item 4: the presets
 * move with the occupancy hierarchy). Not a test (no pass/fail); built by the Makefile's
 * generic rule: make build/tests/bench/bench_voxres.
 *
 *   build/tests/bench/bench_voxres REF.pfm MASK.pfm WxH FRAMES CFG,CFG,... [QUALITY]
 *
 * CFG: RES[:VPLS[:f|h[:COARSE]]] (COARSE: 0 no coarse classes, 2/4/8 the factor; the
 * preset's when left out). The demo (data/scenes/demo.gltf, its own light texture) at WxH, the
 * preset (default, or QUALITY: fast / default / high) with voxel_res RES, the VPL budget VPLS
 * (0: the preset's) and the fine (f) or the hierarchical (h) march (ALVIS_FLAG_FINE_MARCH /
 * ALVIS_FLAG_HIER_MARCH; neither letter: both, two configurations). Every configuration's
 * renderer exists at once and the frames are
 * interleaved configuration by configuration, so the machine's load falls on all alike.
 *   moving: the sphere and the small box (dynamic) move every frame, as the bench's dynamic
 *           scene: every frame voxelizes and marches every pair (no classes);
 *   static: the camera moved by one float ulp every other frame: every frame marches, with the
 *           coarse classes from the third full march on (frames 0-2 are warm-up).
 * Prints per configuration the median wall ms and process CPU ms a frame (llvmpipe's threads
 * count in the latter), the static case's first frame and its third (the one that classifies)
 * and, from the static case's last image, rel_rmse and bias over the
 * receivers (MASK: `alvis reference --mask-out`) against REF (`alvis reference`). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_context.h"
#include "alvis_io.h"
#include "alvis_metrics.h"

#define MAXC 16
#define MAXF 16

static double now_ms(clockid_t c) {
    struct timespec ts;
    clock_gettime(c, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}
static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static int find_mesh(const alvis_scene *sc, const char *name) {
    for (uint32_t i = 0; i < sc->mesh_count; i++)
        if (!strcmp(sc->meshes[i].name, name)) return (int)i;
    return -1;
}

/* the bench's dynamic motion (tests/bench/bench.c move_xf) */
static void move_xf(int which, int f, float dest[16]) {
    float a = 0.45f * (float)f;
    memset(dest, 0, 64);
    dest[0] = dest[5] = dest[10] = dest[15] = 1;
    if (which == 0) {
        dest[12] = 0.5f * sinf(a);
        dest[14] = 0.35f * cosf(a) - 0.35f;
    } else {
        dest[12] = -0.6f * (1.0f - cosf(0.7f * a));
    }
}

int main(int argc, char **argv) {
    char err[512] = "";
    int w, h, frames, res[MAXC], vpl[MAXC], march[MAXC], coarse[MAXC], nc = 0;
    alvis_quality q = ALVIS_QUALITY_DEFAULT;
    if (argc > 6) q = !strcmp(argv[6], "high") ? ALVIS_QUALITY_HIGH : !strcmp(argv[6], "fast") ? ALVIS_QUALITY_FAST : q;
    if (argc < 6 || sscanf(argv[3], "%dx%d", &w, &h) != 2 || (frames = atoi(argv[4])) < 1 ||
        frames + 3 > MAXF) {
        fprintf(stderr, "usage: bench_voxres REF.pfm MASK.pfm WxH FRAMES RES[:VPLS[:f|h]],... [QUALITY]\n");
        return 2;
    }
    for (char *s = strtok(argv[5], ","); s && nc < MAXC - 1; s = strtok(NULL, ",")) {
        int rr = 0, vv = 0, cf = -1;
        char m = 0;
        if (sscanf(s, "%d:%d:%c:%d", &rr, &vv, &m, &cf) < 1) return 2;
        res[nc] = rr, vpl[nc] = vv, march[nc] = m == 'f' ? 0 : 1, coarse[nc] = cf;
        nc++;
        if (m != 'f' && m != 'h') res[nc] = rr, vpl[nc] = vv, march[nc - 1] = 0, march[nc] = 1, coarse[nc++] = cf;
    }
    alvis_image ref, mask;
    alvis_scene sc;
    memset(&sc, 0, sizeof sc);
    if (alvis_pfm_read(argv[1], &ref, err, sizeof err) != ALVIS_OK ||
        alvis_pfm_read(argv[2], &mask, err, sizeof err) != ALVIS_OK ||
        alvis_scene_import("data/scenes/demo.gltf", &sc, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "bench_voxres: %s\n", err);
        return 1;
    }
    if (ref.width != w || ref.height != h || mask.width != w || mask.height != h) {
        fprintf(stderr, "bench_voxres: reference or mask is not %dx%d\n", w, h);
        return 2;
    }
    int moved[2] = {find_mesh(&sc, "sphere"), find_mesh(&sc, "box_small")};
    if (moved[0] < 0 || moved[1] < 0) {
        fprintf(stderr, "bench_voxres: demo.gltf has no sphere / box_small\n");
        return 1;
    }
    sc.meshes[moved[0]].dynamic = sc.meshes[moved[1]].dynamic = 1;
    alvis_context *ctx = NULL;
    if (alvis_context_create(ALVIS_CONTEXT_AUTO, &ctx, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "bench_voxres: %s\n", err);
        return 1;
    }
    printf("GL_RENDERER %s\n", (const char *)glGetString(GL_RENDERER));
    alvis_renderer *r[MAXC];
    static double wall[2][MAXC][MAXF], cpu[2][MAXC][MAXF];
    alvis_compare_result cr[MAXC];
    float *img = malloc((size_t)w * h * 12);
    const alvis_camera cam0 = sc.camera;
    for (int mode = 0; mode < 2; mode++) { /* 0 moving, 1 static */
        for (int c = 0; c < nc; c++) {
            alvis_renderer_desc d;
            memset(&d, 0, sizeof d);
            d.quality = q;
            d.voxel_res = res[c];
            d.vpls = vpl[c];
            d.flags = march[c] ? ALVIS_FLAG_HIER_MARCH : ALVIS_FLAG_FINE_MARCH;
            if (coarse[c] == 0) d.flags |= ALVIS_FLAG_NO_COARSE;
            if (coarse[c] > 0) d.coarse_factor = coarse[c];
            r[c] = NULL;
            if (alvis_renderer_create(&d, &r[c]) != ALVIS_OK || alvis_renderer_set_scene(r[c], &sc) != ALVIS_OK) {
                fprintf(stderr, "bench_voxres: %s\n", alvis_renderer_last_error(r[c]));
                return 1;
            }
        }
        int nf = frames + (mode ? 3 : 1);
        for (int f = 0; f < nf; f++)
            for (int c = 0; c < nc; c++) {
                if (mode == 0) {
                    for (int k = 0; k < 2; k++) {
                        float xf[16];
                        move_xf(k, f + 1, xf);
                        alvis_renderer_set_mesh_transform(r[c], (uint32_t)moved[k], xf);
                    }
                } else {
                    alvis_camera cm = cam0;
                    if (f % 2) cm.world[13] = nextafterf(cm.world[13], INFINITY);
                    alvis_renderer_set_camera(r[c], &cm);
                }
                alvis_frame_stats st;
                double t0 = now_ms(CLOCK_MONOTONIC), c0 = now_ms(CLOCK_PROCESS_CPUTIME_ID);
                if (alvis_renderer_render(r[c], 0, 0, 0, w, h, &st) != ALVIS_OK) {
                    fprintf(stderr, "bench_voxres: %s\n", alvis_renderer_last_error(r[c]));
                    return 1;
                }
                glFinish();
                wall[mode][c][f] = now_ms(CLOCK_MONOTONIC) - t0;
                cpu[mode][c][f] = now_ms(CLOCK_PROCESS_CPUTIME_ID) - c0;
                if (st.vis_cached) fprintf(stderr, "bench_voxres: frame %d of config %d cached\n", f, c);
                if (mode == 1 && f == nf - 1) {
                    /* the camera back where the reference has it (odd frame: one ulp off) */
                    if (alvis_renderer_read_linear(r[c], img, (size_t)w * h * 3) != ALVIS_OK ||
                        alvis_image_compare(img, ref.rgb, mask.rgb, w, h, &cr[c]) != ALVIS_OK)
                        return 1;
                }
                fprintf(stderr, ".");
            }
        for (int c = 0; c < nc; c++) alvis_renderer_destroy(r[c]);
        fprintf(stderr, "\n");
    }
    printf("| demo %dx%d, %s | VPLs | march | moving: wall ms | cpu ms | static: wall ms | cpu ms "
           "| recv rel_rmse | bias | first frame cpu ms | classifying frame cpu ms |\n"
           "| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
           w, h, q == ALVIS_QUALITY_HIGH ? "high" : q == ALVIS_QUALITY_FAST ? "fast" : "default");
    for (int c = 0; c < nc; c++) {
        double mw = median(wall[0][c] + 1, frames), mc = median(cpu[0][c] + 1, frames);
        double sw = median(wall[1][c] + 3, frames), scpu = median(cpu[1][c] + 3, frames);
        printf("| %d voxels%s | %d | %s | %.0f | %.0f | %.0f | %.0f | %.4f | %+.4f | %.0f | %.0f |\n", res[c],
               coarse[c] == 0 ? ", no classes" : coarse[c] > 0 ? (coarse[c] == 8 ? ", coarse 8" : ", coarse 2") : "",
               vpl[c], march[c] ? "hier" : "fine", mw, mc, sw, scpu, cr[c].rel_rmse, cr[c].bias,
               cpu[1][c][0], cpu[1][c][2]);
    }
    free(img);
    alvis_context_destroy(ctx);
    alvis_scene_free(&sc);
    alvis_image_free(&ref);
    alvis_image_free(&mask);
    return 0;
}
