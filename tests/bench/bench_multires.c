/* alvis bench: the multiresolution gather of the core CPU renderer, multires off (today's
 * path) against levels 1..3, rendered in one process with the configurations interleaved
 * frame by frame (one thread each), and each configuration's error against an Embree
 * reference over the receivers.
 *
 *   bench_multires SCENE.gltf REF.pfm MASK.pfm [rounds] [quality: default|fast|high]
 *
 * REF / MASK: `alvis reference SCENE --size WxH --spp 8 --strata 32 --out REF.pfm
 * --mask-out MASK.pfm` (the size is the reference's). Prints one line per configuration:
 * median ms (the whole frame, and after the prepare that every configuration shares), the
 * ratios to off, recv rel_rmse and bias, the VPL evaluations and the surface
 * pixels per level.
 *
 *   bench_multires --gles SCENE.gltf REF.pfm MASK.pfm [rounds] [levels]
 *
 * The GLES renderer (gles/pass_multires.c, EGL surfaceless) instead: multires 0..levels
 * (default 2), one renderer each, frames interleaved; every frame moves the camera by 1e-5 of
 * the scene and back (so each one is a full frame: G-buffer, gather, F, filter; the voxels and
 * classes kept, as when the camera orbits), timed to glFinish; then each one's image against
 * the reference over the receivers and its pixels per level. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_context.h"
#include "alvis_io.h"
#include "alvis_metrics.h"
#include "alvis_render.h"

#define CONFIGS 4
#define ROUNDS_MAX 64

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

#define GLES_CONFIGS (ALVIS_MULTIRES_LEVELS_MAX + 1)

static int bench_gles(int argc, char **argv) {
    alvis_scene sc;
    alvis_image ref, mask;
    alvis_context *ctx;
    alvis_renderer *ren[GLES_CONFIGS];
    alvis_frame_stats st[GLES_CONFIGS];
    static double ms[GLES_CONFIGS][ROUNDS_MAX];
    char err[512];
    int rounds = argc > 4 ? atoi(argv[4]) : 5, levels = argc > 5 ? atoi(argv[5]) : 2, c, r;
    if (rounds < 1) rounds = 1;
    if (rounds > ROUNDS_MAX) rounds = ROUNDS_MAX;
    if (levels < 0 || levels > ALVIS_MULTIRES_LEVELS_MAX) levels = 2;
    if (alvis_scene_import(argv[1], &sc, err, sizeof err) != ALVIS_OK ||
        alvis_image_read_linear(argv[2], &ref, err, sizeof err) != ALVIS_OK ||
        alvis_image_read_linear(argv[3], &mask, err, sizeof err) != ALVIS_OK ||
        alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "bench_multires: %s\n", err);
        return 2;
    }
    int w = ref.width, h = ref.height;
    float *rgb = malloc((size_t)w * (size_t)h * 3 * sizeof(float));
    if (!rgb) return 1;
    alvis_camera cam[2] = {sc.camera, sc.camera};
    cam[1].world[12] += 1e-5f; /* a camera move nobody sees: every frame a full one */
    for (c = 0; c <= levels; c++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.multires = c;
        if (getenv("BENCH_PROFILE")) d.flags |= ALVIS_FLAG_PROFILE; /* the passes' times */
        if (alvis_renderer_create(&d, &ren[c]) != ALVIS_OK ||
            alvis_renderer_set_scene(ren[c], &sc) != ALVIS_OK) {
            fprintf(stderr, "bench_multires: %s\n", alvis_renderer_last_error(ren[c]));
            return 1;
        }
    }
    /* two warm-up frames each (shader compiles, voxels, classes), then the rounds */
    for (r = -2; r < rounds; r++)
        for (c = 0; c <= levels; c++) {
            double t0 = now_ms();
            alvis_renderer_set_camera(ren[c], &cam[(r + 2) & 1]);
            if (alvis_renderer_render(ren[c], 0, 0, 0, w, h, &st[c]) != ALVIS_OK) {
                fprintf(stderr, "bench_multires: %s\n", alvis_renderer_last_error(ren[c]));
                return 1;
            }
            glFinish();
            if (r >= 0) ms[c][r] = now_ms() - t0;
        }
    printf("%s %dx%d, GLES (%s), %d rounds interleaved\n", argv[1], w, h,
           (const char *)glGetString(GL_RENDERER), rounds);
    for (c = 0; c <= levels; c++) qsort(ms[c], (size_t)rounds, sizeof(double), cmp_d);
    for (c = 0; c <= levels; c++) {
        alvis_compare_result e;
        uint64_t surf = 0;
        int L;
        alvis_renderer_read_linear(ren[c], rgb, (size_t)w * (size_t)h * 3);
        alvis_image_compare(rgb, ref.rgb, mask.rgb, w, h, &e);
        for (L = 0; L <= ALVIS_MULTIRES_LEVELS_MAX; L++) surf += st[c].mres_pixels[L];
        printf("gles multires %d: frame %.1f ms (%.3fx off), recv rel_rmse %.4f bias %+.4f", c,
               ms[c][rounds / 2], ms[c][rounds / 2] / ms[0][rounds / 2], e.rel_rmse, e.bias);
        if (c > 0) {
            printf(" pixels per level");
            for (L = 0; L <= c; L++)
                printf(" %u (%.1f%%)", st[c].mres_pixels[L], 100.0 * (double)st[c].mres_pixels[L] / (double)surf);
        }
        if (getenv("BENCH_PROFILE"))
            printf(" (last frame: gbuffer+levels %.1f gather %.1f filter %.1f ms, F listed %u)", st[c].ms_gbuffer,
                   st[c].ms_gather, st[c].ms_filter, st[c].f_listed);
        printf("\n");
        alvis_renderer_destroy(ren[c]);
    }
    free(rgb);
    alvis_context_destroy(ctx);
    return 0;
}

int main(int argc, char **argv) {
    if (argc > 1 && !strcmp(argv[1], "--gles")) return bench_gles(argc - 1, argv + 1);
    alvis_scene sc;
    alvis_image ref, mask;
    alvis_render_params p[CONFIGS];
    alvis_render_stats st[CONFIGS];
    alvis_quality q = ALVIS_QUALITY_DEFAULT;
    static double ms[CONFIGS][ROUNDS_MAX], gms[CONFIGS][ROUNDS_MAX];
    static alvis_cpu_frame f;
    float *rgb[CONFIGS];
    char err[512];
    size_t size = 0;
    void *ws;
    int rounds = argc > 4 ? atoi(argv[4]) : 5, c, r, L;
    if (argc < 4) {
        fprintf(stderr, "usage: bench_multires [--gles] SCENE REF.pfm MASK.pfm [rounds] [quality | levels]\n");
        return 2;
    }
    if (argc > 5) q = !strcmp(argv[5], "fast") ? ALVIS_QUALITY_FAST
                      : !strcmp(argv[5], "high") ? ALVIS_QUALITY_HIGH : ALVIS_QUALITY_DEFAULT;
    if (rounds < 1) rounds = 1;
    if (rounds > ROUNDS_MAX) rounds = ROUNDS_MAX;
    if (alvis_scene_import(argv[1], &sc, err, sizeof err) != ALVIS_OK ||
        alvis_image_read_linear(argv[2], &ref, err, sizeof err) != ALVIS_OK ||
        alvis_image_read_linear(argv[3], &mask, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "bench_multires: %s\n", err);
        return 2;
    }
    for (c = 0; c < CONFIGS; c++) {
        size_t s;
        alvis_quality_preset(q, ref.width, ref.height, &p[c]);
        p[c].multires = c;
        s = alvis_cpu_workspace_size(&sc, &p[c]);
        if (s > size) size = s;
        rgb[c] = malloc((size_t)ref.width * (size_t)ref.height * 3 * sizeof(float));
        if (!rgb[c]) return 1;
    }
    ws = malloc(size);
    if (!ws) return 1;
    for (r = 0; r < rounds; r++)
        for (c = 0; c < CONFIGS; c++) {
            /* alvis_cpu_render's stages, the prepare (BVH, voxels, classes, VPLs: the same in
             * every configuration) timed apart from the rest */
            double t0 = now_ms(), t1;
            uint32_t l;
            memset(&st[c], 0, sizeof st[c]);
            if (alvis_cpu_prepare(&sc, &p[c], ws, size, &f) != ALVIS_OK) {
                fprintf(stderr, "bench_multires: prepare failed\n");
                return 1;
            }
            t1 = now_ms();
            alvis_cpu_gather_rows(&f, 0, p[c].height, &st[c]);
            alvis_cpu_multires_rows(&f, 0, 0, p[c].height, &st[c]);
            alvis_cpu_multires_rows(&f, 1, 0, p[c].height, &st[c]);
            alvis_cpu_composite_rows(&f, 0, p[c].height, rgb[c]);
            ms[c][r] = now_ms() - t0;
            gms[c][r] = now_ms() - t1;
            for (l = 0; l < sc.light_count; l++) st[c].vpl_count += f.vpl_count[l];
        }
    printf("%s %dx%d, %d rounds interleaved, one thread\n", argv[1], ref.width, ref.height,
           rounds);
    for (c = 0; c < CONFIGS; c++) {
        qsort(ms[c], (size_t)rounds, sizeof(double), cmp_d);
        qsort(gms[c], (size_t)rounds, sizeof(double), cmp_d);
    }
    for (c = 0; c < CONFIGS; c++) {
        alvis_compare_result e;
        uint64_t surf = 0;
        alvis_image_compare(rgb[c], ref.rgb, mask.rgb, ref.width, ref.height, &e);
        for (L = 0; L <= ALVIS_MULTIRES_LEVELS_MAX; L++) surf += st[c].mres_pixels[L];
        printf("multires %d: frame %.1f ms (%.3fx off), after prepare %.1f ms (%.3fx off), recv "
               "rel_rmse %.4f bias %+.4f evaluations %llu (%.3fx)", c, ms[c][rounds / 2],
               ms[c][rounds / 2] / ms[0][rounds / 2], gms[c][rounds / 2],
               gms[c][rounds / 2] / gms[0][rounds / 2],
               e.rel_rmse, e.bias, (unsigned long long)st[c].vpl_evaluations,
               (double)st[c].vpl_evaluations / (double)st[0].vpl_evaluations);
        if (c > 0) {
            printf(" pixels per level");
            for (L = 0; L <= c; L++)
                printf(" %llu (%.1f%%)", (unsigned long long)st[c].mres_pixels[L],
                       100.0 * (double)st[c].mres_pixels[L] / (double)surf);
            printf(" gathered");
            for (L = 0; L <= c; L++) printf(" %llu", (unsigned long long)st[c].mres_gathered[L]);
        }
        printf("\n");
    }
    return 0;
}
