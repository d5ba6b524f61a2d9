/* alvis benchmark: incremental visibility against the full re-march on an animated scene with
 * a still camera (issue 14, item 4). Two renderers of the same desc, one with
 * ALVIS_FLAG_NO_INCREMENTAL, get the same animation pose and the same light content every
 * frame (a smoothly changing pattern stands in for the playing video) and render interleaved
 * frame by frame; their images are compared bit for bit (the incremental path equals the full
 * one, so their errors are the same). Prints per-frame and median times. Not a test.
 *
 *   bench_incremental [--scene data/scenes/demo_anim.gltf] [--size 640x360]
 *                     [--quality fast|default|high] [--frames N] [--warmup N] [--fps F]
 * Exit 0 ok (images equal), 1 failure or images differ, 2 usage. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_context.h"
#include "alvis_io.h"

#define MAXF 256

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n ? (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2])) : 0.0;
}

/* a smooth pattern that drifts with the frame (the "video") */
static void light_frame(float *rgb, int w, int h, int f) {
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float u = (float)x / (float)w, v = (float)y / (float)h, t = 0.05f * (float)f;
            float *p = rgb + ((size_t)y * (size_t)w + (size_t)x) * 3;
            p[0] = 2.0f + 1.5f * u + 0.5f * t;
            p[1] = 2.5f + 1.0f * v;
            p[2] = 3.0f - 1.0f * u * v + 0.2f * t;
        }
}

int main(int argc, char **argv) {
    const char *scene = "data/scenes/demo_anim.gltf";
    int w = 640, h = 360, frames = 12, warmup = 2;
    double fps = 12.0;
    int still = 0; /* --still: the pose of t = 0 held (a static room with a playing video) */
    alvis_quality q = ALVIS_QUALITY_DEFAULT;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--scene") && v) scene = argv[++i];
        else if (!strcmp(a, "--size") && v && sscanf(argv[++i], "%dx%d", &w, &h) == 2) continue;
        else if (!strcmp(a, "--frames") && v) frames = atoi(argv[++i]);
        else if (!strcmp(a, "--warmup") && v) warmup = atoi(argv[++i]);
        else if (!strcmp(a, "--fps") && v) fps = atof(argv[++i]);
        else if (!strcmp(a, "--still")) still = 1;
        else if (!strcmp(a, "--quality") && v) {
            const char *n = argv[++i];
            q = !strcmp(n, "fast") ? ALVIS_QUALITY_FAST : !strcmp(n, "high") ? ALVIS_QUALITY_HIGH : ALVIS_QUALITY_DEFAULT;
        } else {
            fprintf(stderr, "usage: bench_incremental [--scene F] [--size WxH] [--quality Q] "
                            "[--frames N] [--warmup N] [--fps F] [--still]\n");
            return 2;
        }
    }
    if (w < 1 || h < 1 || frames < 1 || frames > MAXF || warmup < 0 || !(fps > 0.0)) {
        fprintf(stderr, "bench_incremental: bad size, frames (1..%d), warmup or fps\n", MAXF);
        return 2;
    }
    char err[512];
    alvis_context *ctx = NULL;
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "bench_incremental: %s\n", err);
        return 1;
    }
    alvis_scene sc;
    alvis_scene_anim *anim = NULL;
    if (alvis_scene_import_animated(scene, &sc, &anim, err, sizeof err) != ALVIS_OK || !anim) {
        fprintf(stderr, "%s: %s\n", scene, anim ? err : "no animation");
        return 2;
    }
    alvis_renderer *r[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.quality = q;
        d.flags = ALVIS_FLAG_PROFILE | (k ? ALVIS_FLAG_NO_INCREMENTAL : 0); /* times, pair counts */
        if (alvis_renderer_create(&d, &r[k]) != ALVIS_OK || alvis_renderer_set_scene(r[k], &sc) != ALVIS_OK) {
            fprintf(stderr, "renderer: %s\n", r[k] ? alvis_renderer_last_error(r[k]) : "create failed");
            return 1;
        }
    }
    const int lw = 160, lh = 90;
    float *light = malloc((size_t)lw * lh * 12), *img[2];
    img[0] = malloc((size_t)w * (size_t)h * 12);
    img[1] = malloc((size_t)w * (size_t)h * 12);
    double t_total[2][MAXF], t_gather[2][MAXF], frac[MAXF];
    int differ = 0, n = 0;
    printf("%s %dx%d, %d measured frames after %d (t = f / %.0f s), interleaved\n", scene, w, h, frames,
           warmup, fps);
    printf("frame | incremental ms (gather) | full ms (gather) | ratio | pairs marched again\n");
    for (int f = 0; f < warmup + frames; f++) {
        if (alvis_scene_anim_apply(&sc, anim, still ? 0.0 : (double)f / fps, err, sizeof err) != ALVIS_OK) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        light_frame(light, lw, lh, f);
        alvis_frame_stats st[2];
        for (int k = 0; k < 2; k++) {
            for (uint32_t m = 0; m < sc.mesh_count; m++) {
                const float *xf = alvis_scene_anim_mesh_delta(anim, m);
                if (xf && alvis_renderer_set_mesh_transform(r[k], m, xf) != ALVIS_OK) return 1;
            }
            if (alvis_renderer_set_light_pixels(r[k], 0, light, lw, lh) != ALVIS_OK ||
                alvis_renderer_render(r[k], 0, 0, 0, w, h, &st[k]) != ALVIS_OK ||
                alvis_renderer_read_linear(r[k], img[k], (size_t)w * (size_t)h * 3) != ALVIS_OK) {
                fprintf(stderr, "render: %s\n", alvis_renderer_last_error(r[k]));
                return 1;
            }
        }
        int same = !memcmp(img[0], img[1], (size_t)w * (size_t)h * 12);
        differ += !same;
        double fr = st[0].pairs_total ? (double)st[0].pairs_remarched / (double)st[0].pairs_total : 1.0;
        printf("%5d | %8.1f (%6.1f) %s | %8.1f (%6.1f) | %.3f | %.1f%%%s\n", f, st[0].ms_total,
               st[0].ms_gather, st[0].vis_incremental ? "inc" : "   ", st[1].ms_total, st[1].ms_gather,
               st[0].ms_total / st[1].ms_total, 100.0 * fr, same ? "" : "  IMAGES DIFFER");
        for (int k = 0; k < 2; k++)
            printf("        %s: light %.1f voxelize %.1f coarse %.1f gbuffer %.1f gather %.1f filter %.1f\n",
                   k ? "full" : "incr", st[k].ms_light, st[k].ms_voxelize, st[k].ms_coarse,
                   st[k].ms_gbuffer, st[k].ms_gather, st[k].ms_filter);
        if (f < warmup) continue;
        t_total[0][n] = st[0].ms_total;
        t_total[1][n] = st[1].ms_total;
        t_gather[0][n] = st[0].ms_gather;
        t_gather[1][n] = st[1].ms_gather;
        frac[n] = fr;
        n++;
    }
    double ti = median(t_total[0], n), tf = median(t_total[1], n);
    double gi = median(t_gather[0], n), gf = median(t_gather[1], n);
    printf("median frame: incremental %.1f ms, full re-march %.1f ms: %.3fx; gather %.1f against %.1f ms "
           "(%.3fx); pairs marched again %.1f%% (median); images %s\n",
           ti, tf, ti / tf, gi, gf, gi / gf, 100.0 * median(frac, n),
           differ ? "DIFFER" : "equal bit for bit every frame");
    for (int k = 0; k < 2; k++) alvis_renderer_destroy(r[k]);
    alvis_scene_anim_free(anim);
    alvis_scene_free(&sc);
    free(light);
    free(img[0]);
    free(img[1]);
    alvis_context_destroy(ctx);
    return differ ? 1 : 0;
}
