/* Timing of the coarse classification (alvis_coarse_classify_range) against the code before
 * the hierarchical descent (tests/unit/coarse_old.h), on a glTF scene at several voxel
 * resolutions (coarse factor 4, 4 x 4 clusters per light, near-occupied cell mask: what the
 * CPU renderer's --coarse 4 and the GLES worker classify). Not a test; but it exits 1 if a
 * single class differs between old and new. The masked cells are split in chunks and old and
 * new alternate chunk by chunk (CPU time of this thread; the machine is shared), so both see
 * the same noise. `stride` N classifies only every Nth masked cell (a sample; 1 = all).
 * Build and run (not in the Makefile's suites):
 *   make _all build/tests/bench/bench_coarse
 *   build/tests/bench/bench_coarse [scene.gltf] [stride] [res ...]
 *   (defaults: data/scenes/demo.gltf 1 128 256 512) */
#define _POSIX_C_SOURCE 199309L
#include "alvis_io.h"
#include "alvis_voxel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "unit/coarse_old.h"

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define CHUNKS 16

static int run(const alvis_scene *sc, int res, int stride) {
    size_t words = (size_t)res * (size_t)res * (size_t)((res + 31) / 32), cells, cw, k;
    uint32_t *fine = calloc(words, 4), *cls_new, *cls_old, clusters = sc->light_count * 16;
    uint8_t *flags, *mask;
    alvis_voxel_grid g;
    alvis_coarse_grid c;
    double t_old = 0, t_new = 0;
    size_t masked = 0, un_old = 0, un_new = 0, diff = 0, timed = 0;
    int ch, rc = 0;
    float eps;
    if (!fine) return 1;
    if (alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, res, fine, words, &g) != ALVIS_OK ||
        alvis_voxelize_scene(&g, sc, NULL, NULL, 0) != ALVIS_OK)
        return 1;
    cells = alvis_coarse_cell_count(&g, 4);
    flags = malloc(cells);
    mask = malloc(cells);
    cw = alvis_vis_class_words(cells, clusters);
    cls_new = calloc(cw, 4);
    cls_old = calloc(cw, 4);
    if (!flags || !mask || !cls_new || !cls_old) return 1;
    if (alvis_coarse_build(&g, 4, flags, cells, &c) != ALVIS_OK) return 1;
    alvis_coarse_mask_near_occupied(&c, mask);
    for (k = 0; k < cells; k++)
        if (mask[k] && masked++ % (size_t)stride) mask[k] = 0;
    eps = (float)ALVIS_VOXEL_OFFSET_CELLS * g.cell;
    for (ch = 0; ch < CHUNKS; ch++) {
        /* chunk bounds on cells whose first pair starts a word (clusters is a multiple of 16) */
        size_t b = cells * (size_t)ch / CHUNKS, e = cells * (size_t)(ch + 1) / CHUNKS, u;
        int o;
        for (k = b; k < e; k++) timed += mask[k];
        for (o = 0; o < 2; o++) { /* alternate which goes first: odd chunks the old one */
            int old = (o == 0) == ((ch & 1) != 0);
            double t0 = now();
            (old ? old_coarse_classify_range : alvis_coarse_classify_range)(
                &g, &c, sc->lights, sc->light_count, 4, 4, eps, mask, b, e, old ? cls_old : cls_new,
                cw, &u);
            *(old ? &un_old : &un_new) += u;
            *(old ? &t_old : &t_new) += now() - t0;
        }
        for (k = b * clusters / 16; k < e * clusters / 16; k++) diff += cls_new[k] != cls_old[k];
    }
    printf("res %3d: coarse %dx%dx%d, %zu masked cells (%zu timed) x %u clusters, %.1f%% "
           "unoccluded; old %.3f s, new %.3f s (%.2f us/pair), speed-up %.1fx; class words "
           "differing %zu%s\n",
           res, c.res[0], c.res[1], c.res[2], masked, timed, (unsigned)clusters,
           timed ? 100.0 * (double)un_new / (double)(timed * clusters) : 0.0, t_old, t_new,
           timed ? 1e6 * t_new / (double)(timed * clusters) : 0.0, t_new > 0 ? t_old / t_new : 0.0,
           diff, un_old == un_new ? "" : " (UNOCCLUDED counts differ)");
    if (diff || un_old != un_new) rc = 1;
    free(fine);
    free(flags);
    free(mask);
    free(cls_new);
    free(cls_old);
    return rc;
}

int main(int argc, char **argv) {
    const char *path = argc > 1 ? argv[1] : "data/scenes/demo.gltf";
    int stride = argc > 2 ? atoi(argv[2]) : 1, i, rc = 0;
    static const int def[3] = {128, 256, 512};
    alvis_scene sc;
    char err[256];
    if (stride < 1) stride = 1;
    if (alvis_scene_import(path, &sc, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    if (argc > 3) {
        for (i = 3; i < argc; i++) rc |= run(&sc, atoi(argv[i]), stride);
    } else {
        for (i = 0; i < 3; i++) rc |= run(&sc, def[i], stride);
    }
    alvis_scene_free(&sc);
    return rc;
}
