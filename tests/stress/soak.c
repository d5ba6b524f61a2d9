/* Long-run soak (make soak; not part of make test): the video demo, FRAMES frames (default 2000)
 * in one process through the public API: EGL surfaceless context, alvis_renderer_* with
 * set_light_pixels every frame from data/video/demo.mp4 (looped), rendered at W x H (default
 * 160 x 90, fast preset).
 *
 * Checks, after a warm-up of WARMUP frames:
 *   - RSS growth (VmRSS from /proc/self/status) from the end of warm-up to the end < 1 MiB;
 *   - no GL object leak: the names 1..4096 for which glIsBuffer / glIsTexture /
 *     glIsFramebuffer / glIsRenderbuffer / glIsProgram / glIsShader / glIsVertexArray say yes
 *     are the same count at the end of warm-up and at the end (and, after destroy, none of the
 *     renderer's remain);
 *   - frame N (source frame N of the video) rendered at the start and again at the end (same
 *     content set again) gives bit-identical linear output.
 * Prints the numbers; exit 0 when all hold, 1 otherwise, 2 on bad usage or missing input.
 * Usage: soak [FRAMES [W H]] (run from the repository root). */
#define _POSIX_C_SOURCE 200809L
#include <GLES3/gl31.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "alvis.h"
#include "alvis_context.h"
#include "alvis_io.h"
#include "alvis_video.h"

#define WARMUP 100
#define FRAME_N 10
#define LW 128
#define LH 72
#define NAMES 4096

static long rss_kib(void) {
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long v = -1;
    if (!f) return -1;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, "VmRSS:", 6)) v = atol(line + 6);
    fclose(f);
    return v;
}

static int gl_objects(void) {
    GLuint i;
    int n = 0;
    for (i = 1; i <= NAMES; i++)
        n += glIsBuffer(i) + glIsTexture(i) + glIsFramebuffer(i) + glIsRenderbuffer(i) +
             glIsProgram(i) + glIsShader(i) + glIsVertexArray(i);
    return n;
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

int main(int argc, char **argv) {
    int frames = argc > 1 ? atoi(argv[1]) : 2000, w = argc > 3 ? atoi(argv[2]) : 160,
        h = argc > 3 ? atoi(argv[3]) : 90;
    char err[512] = "";
    alvis_context *ctx = NULL;
    alvis_scene sc;
    alvis_video *v = NULL;
    alvis_video_info vi;
    alvis_renderer *r = NULL;
    alvis_renderer_desc d;
    float *light, *first, *img;
    long rss_warm = 0, rss_end = 0, rss_start;
    int gl_base, gl_warm = 0, gl_end = 0, gl_after, k, fail = 0, reselected = 0;
    double t0, t_warm = 0;
    size_t i, diff = 0;
    if (frames < WARMUP + FRAME_N + 1 || w < 1 || h < 1) {
        fprintf(stderr, "usage: soak [FRAMES >= %d [W H]]\n", WARMUP + FRAME_N + 1);
        return 2;
    }
    memset(&sc, 0, sizeof sc);
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK ||
        alvis_scene_import("data/scenes/demo.gltf", &sc, err, sizeof err) != ALVIS_OK ||
        alvis_video_open("data/video/demo.mp4", &v, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    alvis_video_get_info(v, &vi);
    light = malloc(LW * LH * 3 * sizeof(float));
    first = malloc((size_t)w * (size_t)h * 3 * sizeof(float));
    img = malloc((size_t)w * (size_t)h * 3 * sizeof(float));
    if (!light || !first || !img) return 1;
    gl_base = gl_objects();
    rss_start = rss_kib();
    memset(&d, 0, sizeof d);
    d.quality = ALVIS_QUALITY_FAST;
    if (alvis_renderer_create(&d, &r) != ALVIS_OK || alvis_renderer_set_scene(r, &sc) != ALVIS_OK ||
        alvis_renderer_set_camera(r, &sc.camera) != ALVIS_OK) {
        fprintf(stderr, "soak: renderer: %s\n", r ? alvis_renderer_last_error(r) : "create failed");
        return 1;
    }
    t0 = now_s();
    for (k = 0; k < frames; k++) {
        /* the last frame shows source frame FRAME_N again */
        int64_t src = k == frames - 1 ? FRAME_N : k % vi.frame_count;
        alvis_frame_stats fs;
        if (alvis_video_read(v, src, LW, LH, ALVIS_FIT_STRETCH, light, err, sizeof err) != ALVIS_OK) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        if (alvis_renderer_set_light_pixels(r, 0, light, LW, LH) != ALVIS_OK ||
            alvis_renderer_render(r, 0, 0, 0, w, h, &fs) != ALVIS_OK) {
            fprintf(stderr, "soak: frame %d: %s\n", k, alvis_renderer_last_error(r));
            return 1;
        }
        reselected += fs.vpls_reselected;
        if (k == FRAME_N || k == frames - 1) {
            if (alvis_renderer_read_linear(r, k == FRAME_N ? first : img, (size_t)w * (size_t)h * 3) != ALVIS_OK) return 1;
        }
        if (k == WARMUP) {
            rss_warm = rss_kib();
            gl_warm = gl_objects();
            t_warm = now_s();
        }
    }
    rss_end = rss_kib();
    gl_end = gl_objects();
    for (i = 0; i < (size_t)w * (size_t)h * 3; i++) diff += memcmp(&first[i], &img[i], sizeof(float)) != 0;
    printf("soak: %d frames %dx%d, video %dx%d %lld frames (looped), light %dx%d, %d VPL reselections\n",
           frames, w, h, vi.width, vi.height, (long long)vi.frame_count, LW, LH, reselected);
    printf("soak: %.2f ms/frame after warm-up (%.1f s total)\n",
           1e3 * (now_s() - t_warm) / (frames - WARMUP - 1), now_s() - t0);
    printf("soak: RSS start %ld KiB, after warm-up %ld KiB, end %ld KiB: growth %ld KiB (limit 1024)\n",
           rss_start, rss_warm, rss_end, rss_end - rss_warm);
    printf("soak: GL objects (names 1..%d) before create %d, after warm-up %d, end %d\n", NAMES,
           gl_base, gl_warm, gl_end);
    printf("soak: frame %d at start vs end: %zu differing floats of %zu\n", FRAME_N, diff,
           (size_t)w * (size_t)h * 3);
    if (rss_end - rss_warm >= 1024) fail = 1;
    if (gl_end != gl_warm) fail = 1;
    if (diff) fail = 1;
    alvis_renderer_destroy(r);
    gl_after = gl_objects();
    printf("soak: GL objects after destroy %d (before create %d)\n", gl_after, gl_base);
    for (i = 1; i <= NAMES; i++) {
        static const char *const kind[7] = {"buffer", "texture", "framebuffer", "renderbuffer",
                                            "program", "shader", "vertex array"};
        int is[7], j;
        GLuint nm = (GLuint)i;
        is[0] = glIsBuffer(nm); is[1] = glIsTexture(nm); is[2] = glIsFramebuffer(nm);
        is[3] = glIsRenderbuffer(nm); is[4] = glIsProgram(nm); is[5] = glIsShader(nm);
        is[6] = glIsVertexArray(nm);
        for (j = 0; j < 7; j++)
            if (is[j]) printf("soak: left after destroy: %s %u\n", kind[j], nm);
    }
    if (gl_after != gl_base) fail = 1;
    alvis_video_close(v);
    alvis_scene_free(&sc);
    alvis_context_destroy(ctx);
    free(light);
    free(first);
    free(img);
    printf("soak: %s\n", fail ? "FAIL" : "ok");
    return fail;
}
