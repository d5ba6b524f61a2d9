/* Measures issue 16's per-frame stalls on the demo, old and new path interleaved frame by
 * frame in one process (the machine is noisy):
 *   video: each frame of data/video/demo.mp4 goes to the screen light as the app's texture
 *     (as alvis-play does); per frame: the wall time of set_light_texture + render (the time
 *     the render thread is blocked), the part of it blocked in glReadPixels (interposed here),
 *     the glFinish after it, and the malloc/calloc/realloc calls made from this executable
 *     (libalvis is linked in statically; the driver's own are not counted). Old path:
 *     ALVIS_VPL_POWERS=cpu (readback + core's selection every video frame).
 *   classify: a camera moving every frame (each frame marches in full) over the point where
 *     the coarse classes are built; per frame the wall time of render + glFinish. Old path:
 *     ALVIS_CLASSIFY=inline.
 * Built by make bench (the Makefile's tests/ rule); run from the repository root:
 *   ./build/tests/bench/measure_frame_stalls [frames] [width height] */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_context.h"
#include "alvis_io.h"
#include "alvis_video.h"

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

/* ---- interposers ---- */
extern char __executable_start[], etext[];
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
static int counting;
static long allocs;
#define FROM_EXE(ret) ((char *)(ret) >= __executable_start && (char *)(ret) < etext)
void *malloc(size_t n) {
    if (counting && FROM_EXE(__builtin_return_address(0))) allocs++;
    return __libc_malloc(n);
}
void *calloc(size_t a, size_t b) {
    if (counting && FROM_EXE(__builtin_return_address(0))) allocs++;
    return __libc_calloc(a, b);
}
void *realloc(void *p, size_t n) {
    if (counting && FROM_EXE(__builtin_return_address(0))) allocs++;
    return __libc_realloc(p, n);
}
static double readpixels_ms;
void glReadPixels(GLint x, GLint y, GLsizei w, GLsizei h, GLenum f, GLenum t, void *d) {
    static void (*real)(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void *);
    if (!real) *(void **)&real = dlsym(RTLD_NEXT, "glReadPixels");
    double t0 = now_ms();
    real(x, y, w, h, f, t, d);
    readpixels_ms += now_ms() - t0;
}

typedef struct path {
    const char *name;
    alvis_renderer *r;
    GLuint tex[2];
    double blocked, readback, finish, longest, light;
    long allocs;
    int longest_at, classes_at;
} path;

/* (the old path's environment variable is read at a renderer's first frame: set around the
 * second renderer's first frame only) */
static alvis_renderer *make(const alvis_scene *s, unsigned flags) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.flags = flags;
    alvis_renderer *r = NULL;
    if (alvis_renderer_create(&d, &r) != ALVIS_OK || alvis_renderer_set_scene(r, s) != ALVIS_OK) {
        fprintf(stderr, "renderer: %s\n", r ? alvis_renderer_last_error(r) : "create failed");
        exit(1);
    }
    return r;
}

static void frame_of(path *p, int w, int h, int i, const float *rgba, int vw, int vh, int count) {
    int k = i & 1;
    glBindTexture(GL_TEXTURE_2D, p->tex[k]);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, vw, vh, GL_RGBA, GL_FLOAT, rgba);
    readpixels_ms = 0.0;
    allocs = 0;
    counting = count;
    alvis_frame_stats st;
    double t0 = now_ms();
    if (alvis_renderer_set_light_texture(p->r, 0, p->tex[k], vw, vh, ALVIS_TEXTURE_LINEAR) != ALVIS_OK ||
        alvis_renderer_render(p->r, 0, 0, 0, w, h, &st) != ALVIS_OK) {
        fprintf(stderr, "%s: %s\n", p->name, alvis_renderer_last_error(p->r));
        exit(1);
    }
    double t1 = now_ms();
    counting = 0;
    glFinish();
    double t2 = now_ms();
    if (count) {
        p->blocked += t1 - t0;
        p->readback += readpixels_ms;
        p->finish += t2 - t1;
        p->allocs += allocs;
        p->light += st.ms_light; /* (ALVIS_FLAG_PROFILE renderers only) */
    }
}

int main(int argc, char **argv) {
    int frames = argc > 1 ? atoi(argv[1]) : 40, w = argc > 3 ? atoi(argv[2]) : 640,
        h = argc > 3 ? atoi(argv[3]) : 360;
    char err[512];
    alvis_context *ctx;
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "context: %s\n", err);
        return 1;
    }
    alvis_scene s;
    memset(&s, 0, sizeof s);
    if (alvis_scene_import("data/scenes/demo.gltf", &s, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    alvis_video *v;
    if (alvis_video_open("data/video/demo.mp4", &v, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    alvis_video_info vi;
    alvis_video_get_info(v, &vi);
    int vw = vi.width, vh = vi.height;
    float *rgb = malloc((size_t)vw * vh * 12), *rgba = malloc((size_t)vw * vh * 16);
    /* ---- video ---- */
    /* 2, 3: the same with ALVIS_FLAG_PROFILE, for the light pass's own time */
    path p[4];
    memset(p, 0, sizeof p);
    p[0].name = "GPU powers";
    p[1].name = "readback (ALVIS_VPL_POWERS=cpu)";
    p[2].name = "GPU powers, profiled";
    p[3].name = "readback, profiled";
    for (int k = 0; k < 4; k++) {
        p[k].r = make(&s, k >= 2 ? ALVIS_FLAG_PROFILE : 0);
        glGenTextures(2, p[k].tex);
        for (int t = 0; t < 2; t++) {
            glBindTexture(GL_TEXTURE_2D, p[k].tex[t]);
            glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, vw, vh);
        }
    }
    const int warm = 3;
    for (int i = 0; i < warm + frames; i++) {
        if (alvis_video_read(v, i % vi.frame_count, vw, vh, ALVIS_FIT_CONTAIN, rgb, err, sizeof err) != ALVIS_OK) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        for (int q = 0; q < vw * vh; q++) {
            memcpy(rgba + (size_t)q * 4, rgb + (size_t)q * 3, 12);
            rgba[(size_t)q * 4 + 3] = 1.0f;
        }
        /* interleaved, the order alternating */
        for (int k = 0; k < 4; k++) {
            int which = (k & 2) | ((k + i) & 1);
            if (i == 0 && (which & 1)) setenv("ALVIS_VPL_POWERS", "cpu", 1);
            frame_of(&p[which], w, h, i, rgba, vw, vh, i >= warm);
            unsetenv("ALVIS_VPL_POWERS");
        }
    }
    printf("video %dx%d on the demo, %dx%d, %d frames after %d (interleaved):\n", vw, vh, w, h, frames, warm);
    for (int k = 0; k < 2; k++)
        printf("  %-32s blocked in set_light_texture + render %7.2f ms/frame (glReadPixels %6.2f), "
               "glFinish after %7.2f ms, mallocs %5.1f/frame\n",
               p[k].name, p[k].blocked / frames, p[k].readback / frames, p[k].finish / frames,
               (double)p[k].allocs / frames);
    printf("  ratio new/old: blocked %.3f, blocked + finish %.3f\n", p[0].blocked / p[1].blocked,
           (p[0].blocked + p[0].finish) / (p[1].blocked + p[1].finish));
    printf("  light pass (ALVIS_FLAG_PROFILE: glFinish-bracketed): GPU powers %.2f ms/frame, readback "
           "%.2f ms/frame, ratio %.3f\n", p[2].light / frames, p[3].light / frames, p[2].light / p[3].light);
    for (int k = 0; k < 4; k++) alvis_renderer_destroy(p[k].r);
    /* ---- classification: the camera moves every frame ---- */
    path c[2];
    memset(c, 0, sizeof c);
    c[0].name = "background";
    c[1].name = "inline (ALVIS_CLASSIFY=inline)";
    c[0].classes_at = c[1].classes_at = -1;
    for (int k = 0; k < 2; k++) c[k].r = make(&s, 0);
    int cf = argc > 4 ? atoi(argv[4]) : 8;
    if (cf > 32) cf = 32;
    double ms[2][32];
    for (int i = 0; i < cf; i++) {
        for (int k = 0; k < 2; k++) {
            path *q = &c[(k + i) & 1];
            alvis_camera cam = s.camera;
            cam.world[12] += 0.02f * (float)i;
            alvis_renderer_set_camera(q->r, &cam);
            alvis_frame_stats st;
            if (i == 0 && k == 1) setenv("ALVIS_CLASSIFY", "inline", 1);
            double t0 = now_ms();
            if (alvis_renderer_render(q->r, 0, 0, 0, w, h, &st) != ALVIS_OK) {
                fprintf(stderr, "%s: %s\n", q->name, alvis_renderer_last_error(q->r));
                return 1;
            }
            glFinish();
            double t = now_ms() - t0;
            if (i == 0) unsetenv("ALVIS_CLASSIFY");
            ms[q - c][i] = t;
            if (st.coarse_unoccluded_fraction > 0.0 && q->classes_at < 0) q->classes_at = i;
            if (t > q->longest) {
                q->longest = t;
                q->longest_at = i;
            }
            q->blocked += t;
        }
    }
    printf("classification crossing (camera moving, %dx%d, %d frames, interleaved):\n", w, h, cf);
    for (int k = 0; k < 2; k++) {
        printf("  %-32s longest frame %7.1f ms (frame %d), all frames %7.1f ms, classes in use from frame "
               "%d; per frame:", c[k].name, c[k].longest, c[k].longest_at, c[k].blocked, c[k].classes_at);
        for (int i = 0; i < cf; i++) printf(" %.0f", ms[k][i]);
        printf("\n");
    }
    printf("  ratio background/inline: longest frame %.3f, sum %.3f\n", c[0].longest / c[1].longest,
           c[0].blocked / c[1].blocked);
    for (int k = 0; k < 2; k++) alvis_renderer_destroy(c[k].r);
    alvis_video_close(v);
    alvis_scene_free(&s);
    free(rgb);
    free(rgba);
    alvis_context_destroy(ctx);
    return 0;
}
