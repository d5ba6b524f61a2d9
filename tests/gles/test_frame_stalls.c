/* Issue 16, "per frame": no frame waits on the CPU.
 * - A new video frame of a fixed-strata texture light takes its VPL powers from the GPU
 *   (gles/pass_vpl_power.c): over a sequence of frames (content with NaN and negative texels,
 *   an all-black frame, a size change, a second light, CPU pixels on one light) every image
 *   equals the one of a renderer on the old path (readback + core's selection:
 *   ALVIS_VPL_POWERS=cpu), and the GPU renderer reads nothing back after its first selection.
 * - The coarse classification runs on a worker thread: a camera sequence crossing the
 *   classification point gives the images of a renderer without classes (NO_COARSE) and of
 *   one classifying inline every frame (NO_SKIP); the classes arrive a frame after the start;
 *   a geometry change or a destroy during a running classification is clean (ASan/LSan in
 *   make check-asan). */
#define _POSIX_C_SOURCE 200809L /* setenv */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_context.h"
#include "gles_vs_cpu.h"
#include "harness.h"
#include "lights_scenes.h"
#include "renderer_internal.h"

static alvis_context *ctx;

/* max |a - b| over the mean of b (the mean of b in *mean) */
static double max_rel(const float *a, const float *b, size_t n, double *mean) {
    double m = 0.0, e = 0.0;
    for (size_t i = 0; i < n; i++) m += b[i];
    m /= (double)n;
    for (size_t i = 0; i < n; i++) {
        double d = fabs((double)a[i] - (double)b[i]);
        if (!(d <= e)) e = d; /* (a NaN counts as a difference) */
    }
    *mean = m;
    return m > 0.0 ? e / m : e;
}

/* Frame f of a video: a float texture w x h, frame 3 all black, some texels non-finite or
 * negative (the integral reads them as 0, as core does). */
static void video_frame(int f, int w, int h, float *rgba) {
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float *p = rgba + ((size_t)y * (size_t)w + (size_t)x) * 4;
            for (int c = 0; c < 3; c++)
                p[c] = f == 3 ? 0.0f
                              : 0.5f + 0.5f * sinf(0.37f * (float)(x + 2 * c) + 0.23f * (float)(y * (f + 1)) +
                                                   (float)f);
            p[3] = 1.0f;
            if (f != 3 && (x * 7 + y * 3 + f) % 53 == 0) p[0] = NAN;
            if (f != 3 && (x * 5 + y + f) % 61 == 0) p[1] = -1.0f;
        }
}

static GLuint float_texture(int w, int h, const float *rgba) {
    GLuint t;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, w, h);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, rgba);
    return t;
}

/* r (GPU powers) and q (ALVIS_VPL_POWERS=cpu) render frame by frame; what changes between
 * frames is set on both by step(). Returns frames whose images differ. */
typedef void (*step_fn)(alvis_renderer *r, int f, void *user);
/* loose: frames (bits) where the shares may be a frame late: only the means within 3% */
static int powers_sequence(const alvis_scene *s, int frames, step_fn step, void *user,
                           const char *what, unsigned loose, alvis_renderer **keep_r,
                           alvis_renderer **keep_q) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    /* float targets: the two power paths differ by float summation order only, which half
     * targets (auto since issue 18) would round to a half's step at some pixels */
    d.targets = ALVIS_TARGETS_FLOAT;
    alvis_renderer *r = make(s, &d), *q = make(s, &d);
    CHECK(r && q);
    if (!r || !q) return frames;
    int bad = 0;
    const int w = 64, h = 48;
    for (int f = 0; f < frames; f++) {
        step(r, f, user);
        step(q, f, user);
        float *a = render(r, w, h, NULL);
        if (f == 0) setenv("ALVIS_VPL_POWERS", "cpu", 1); /* (read at q's first update) */
        float *b = render(q, w, h, NULL);
        if (f == 0) unsetenv("ALVIS_VPL_POWERS");
        CHECK(a && b);
        double mean = 0.0, e = a && b ? max_rel(a, b, (size_t)w * h * 3, &mean) : 1.0, ma = 0.0;
        for (size_t i = 0; a && i < (size_t)w * h * 3; i++) ma += a[i];
        ma /= (double)w * h * 3;
        printf("     %s, frame %d: mean %.5f (%.5f), GPU powers vs readback: max diff / mean %.2e%s\n",
               what, f, mean, ma, e, (loose >> f) & 1u ? " (shares a frame late)" : "");
        bad += (loose >> f) & 1u ? !(fabs(ma - mean) <= 0.03 * mean) : !(e < 2e-4);
        free(a);
        free(b);
    }
    *keep_r = r;
    *keep_q = q;
    return bad;
}

typedef struct video {
    int w, h;
    GLuint tex[2];
    float *rgba;
} video;

/* light 0 shows frame f of the video (size w x h, from frame 4 on twice as wide) */
static void video_step(alvis_renderer *r, int f, void *user) {
    video *v = user;
    int w = f >= 4 ? 2 * v->w : v->w;
    int k = f >= 4;
    if (r == NULL) return;
    video_frame(f, w, v->h, v->rgba);
    glBindTexture(GL_TEXTURE_2D, v->tex[k]);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, v->h, GL_RGBA, GL_FLOAT, v->rgba);
    CHECK(alvis_renderer_set_light_texture(r, 0, v->tex[k], w, v->h, ALVIS_TEXTURE_LINEAR) == ALVIS_OK);
}

static void test_gpu_powers(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    video v = {40, 24, {0, 0}, NULL};
    v.rgba = malloc((size_t)v.w * 2 * (size_t)v.h * 4 * sizeof(float));
    video_frame(0, v.w, v.h, v.rgba);
    v.tex[0] = float_texture(v.w, v.h, v.rgba);
    video_frame(0, 2 * v.w, v.h, v.rgba);
    v.tex[1] = float_texture(2 * v.w, v.h, v.rgba);
    alvis_renderer *r = NULL, *q = NULL;
    const int frames = 7;
    CHECK(powers_sequence(s, frames, video_step, &v, "one light", 0, &r, &q) == 0);
    if (r && q) {
        printf("     GPU renderer: %llu readbacks, %llu GPU updates; readback renderer: %llu, %llu\n",
               (unsigned long long)r->vpl.readbacks, (unsigned long long)r->vpl.gpu_updates,
               (unsigned long long)q->vpl.readbacks, (unsigned long long)q->vpl.gpu_updates);
        /* the first selection reads back; every later frame's powers come from the GPU */
        CHECK(r->vpl.readbacks == 1 && r->vpl.gpu_updates == frames - 1);
        CHECK(q->vpl.readbacks == frames && q->vpl.gpu_updates == 0);
    }
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
    glDeleteTextures(2, v.tex);
    free(v.rgba);
}

/* Two panels: each shows its own video; at frame 3 panel 1 gets CPU pixels (the CPU path:
 * panel 0's GPU-updated image is read back and selected again), at frame 5 a texture again. */
typedef struct wall {
    GLuint tex[2];
    float *rgba;
} wall;

/* Two 24 x 16 float textures showing video frame 0, and the scratch frame the steps fill. */
static void wall_open(wall *wl) {
    wl->rgba = malloc(24 * 16 * 4 * sizeof(float));
    video_frame(0, 24, 16, wl->rgba);
    wl->tex[0] = float_texture(24, 16, wl->rgba);
    wl->tex[1] = float_texture(24, 16, wl->rgba);
}

static void wall_close(wall *wl) {
    glDeleteTextures(2, wl->tex);
    free(wl->rgba);
}

static void wall_step(alvis_renderer *r, int f, void *user) {
    wall *wl = user;
    const int w = 24, h = 16;
    for (int l = 0; l < 2; l++) {
        if (l == 1 && f == 3) {
            float px[4 * 4 * 3];
            for (int i = 0; i < 4 * 4 * 3; i++) px[i] = 0.2f + 0.05f * (float)(i % 7);
            CHECK(alvis_renderer_set_light_pixels(r, 1, px, 4, 4) == ALVIS_OK);
            continue;
        }
        if (l == 1 && f == 4) continue; /* its pixels stay */
        video_frame(f + 5 * l, w, h, wl->rgba);
        glBindTexture(GL_TEXTURE_2D, wl->tex[l]);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, wl->rgba);
        CHECK(alvis_renderer_set_light_texture(r, (uint32_t)l, wl->tex[l], w, h, ALVIS_TEXTURE_LINEAR) ==
              ALVIS_OK);
    }
}

static void test_gpu_powers_two_lights(void) {
    alvis_scene *s = wall_scene(2, 1, 1);
    wall wl;
    wall_open(&wl);
    alvis_renderer *r = NULL, *q = NULL;
    CHECK(powers_sequence(s, 7, wall_step, &wl, "two panels", 0, &r, &q) == 0);
    if (r) {
        printf("     GPU renderer: %llu readbacks, %llu GPU updates\n", (unsigned long long)r->vpl.readbacks,
               (unsigned long long)r->vpl.gpu_updates);
        /* frames 1, 2, 5 and 6 on the GPU (both panels); read back: frame 0 (both), 3 (panel
         * 0: panel 1's new pixels take the CPU path) and 4 (panel 0 was black: no VPLs) */
        CHECK(r->vpl.gpu_updates == 8 && r->vpl.readbacks == 4);
    }
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
    wall_close(&wl);
}

/* Two panels on their own videos, panel 0 black at frames 3 and 4, only textures: frame 3 is
 * a GPU-only frame (the old path moves panel 0's share to panel 1 at once), the light totals
 * read at frame 4's start send both to the CPU path, equal again from there on. */
static void black_step(alvis_renderer *r, int f, void *user) {
    wall *wl = user;
    const int w = 24, h = 16;
    for (int l = 0; l < 2; l++) {
        video_frame(l == 0 && (f == 3 || f == 4) ? 3 : f + 5 * l + (f >= 3), w, h, wl->rgba);
        glBindTexture(GL_TEXTURE_2D, wl->tex[l]);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, wl->rgba);
        CHECK(alvis_renderer_set_light_texture(r, (uint32_t)l, wl->tex[l], w, h, ALVIS_TEXTURE_LINEAR) ==
              ALVIS_OK);
    }
}

static void test_gpu_powers_share_move(void) {
    alvis_scene *s = wall_scene(2, 1, 1);
    wall wl;
    wall_open(&wl);
    alvis_renderer *r = NULL, *q = NULL;
    CHECK(powers_sequence(s, 7, black_step, &wl, "a panel going black", 1u << 3, &r, &q) == 0);
    if (r) {
        printf("     GPU renderer: %llu readbacks, %llu GPU updates, %llu share moves\n",
               (unsigned long long)r->vpl.readbacks, (unsigned long long)r->vpl.gpu_updates,
               (unsigned long long)r->vpl.share_moves);
        CHECK(r->vpl.share_moves >= 1);
    }
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
    wall_close(&wl);
}

/* ---- the classification off the render thread ---- */

static void sleep_ms(long ms) {
    struct timespec t = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&t, NULL);
}

/* Until r's running classification has been polled (frames that change nothing: reused, but
 * polled at their start), at most 300 s (a sanitizer build is slow). */
static void wait_classes(alvis_renderer *r, int w, int h) {
    for (int i = 0; i < 30000 && r->vox.job; i++) {
        sleep_ms(10);
        CHECK(alvis_renderer_render(r, 0, 0, 0, w, h, NULL) == ALVIS_OK);
    }
    CHECK(r->vox.job == NULL);
}

static void orbit(alvis_renderer *r, const alvis_scene *s, int f) {
    alvis_camera cam = s->camera;
    cam.world[12] += 0.05f * (float)f;
    CHECK(alvis_renderer_set_camera(r, &cam) == ALVIS_OK);
}

static void test_classify_background(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    alvis_renderer *r = make(s, &d);
    d.flags = ALVIS_FLAG_NO_COARSE;
    alvis_renderer *none = make(s, &d);
    d.flags = ALVIS_FLAG_NO_SKIP;
    alvis_renderer *inl = make(s, &d);
    d.flags = 0;
    alvis_renderer *old = make(s, &d); /* ALVIS_CLASSIFY=inline: the render thread waits */
    CHECK(r && none && inl && old);
    if (!r || !none || !inl || !old) return;
    const int w = 64, h = 48, frames = 6;
    int started = -1, bad = 0;
    double frac[6] = {0};
    for (int f = 0; f < frames; f++) {
        /* every frame moves the camera: each marches in full (the visibility cache missed) */
        orbit(r, s, f);
        orbit(none, s, f);
        orbit(inl, s, f);
        orbit(old, s, f);
        alvis_frame_stats st, so;
        float *a = render(r, w, h, &st), *b = render(none, w, h, NULL), *c = render(inl, w, h, NULL);
        if (f == 0) setenv("ALVIS_CLASSIFY", "inline", 1); /* (read at old's first frame) */
        float *o = render(old, w, h, &so);
        if (f == 0) unsetenv("ALVIS_CLASSIFY");
        CHECK(a && b && c && o);
        /* inline: the classes in use in the frame that builds them */
        if (f == 2) CHECK(so.classified && so.coarse_unoccluded_fraction > 0.0);
        if (a && o) CHECK(!memcmp(a, o, (size_t)w * h * 12));
        if (st.classified && started < 0) started = f;
        frac[f] = st.coarse_unoccluded_fraction;
        double mean = 0.0, e1 = a && b ? max_rel(a, b, (size_t)w * h * 3, &mean) : 1.0;
        double e2 = a && c ? max_rel(a, c, (size_t)w * h * 3, &mean) : 1.0;
        printf("     frame %d: classified %d, UNOCCLUDED fraction %.3f; vs no classes %.1e, vs inline %.1e\n",
               f, st.classified, st.coarse_unoccluded_fraction, e1, e2);
        bad += !(e1 < 1e-5 && e2 < 1e-5);
        free(a);
        free(b);
        free(c);
        free(o);
        if (f == 2) wait_classes(r, w, h); /* (however slow the worker: a sanitizer build) */
    }
    CHECK(bad == 0);
    /* started at the third march, without its classes in that frame; there the next (the
     * test waited for the worker) */
    CHECK(started == 2 && frac[2] == 0.0 && frac[3] > 0.0);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(none);
    alvis_renderer_destroy(inl);
    alvis_renderer_destroy(old);
}

/* The geometry changes while a classification runs (a fine grid: it takes a few frames): its
 * result is for the old grid and must be discarded; the images match the renderer without
 * classes throughout (the box moves into where the old classes said UNOCCLUDED). */
static void test_classify_stale(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = 192;
    alvis_renderer *r = make(s, &d);
    d.flags = ALVIS_FLAG_NO_COARSE;
    alvis_renderer *none = make(s, &d);
    CHECK(r && none);
    if (!r || !none) return;
    const int w = 32, h = 24;
    int bad = 0, overlapped = 0, after = -1, f = 0;
    /* until classes are in use and 3 frames more (at most 2000 frames; while a classification
     * runs the frames are spaced 20 ms, so a slow build gets there too) */
    for (f = 0; f < 2000 && (after < 0 || f < after + 3); f++) {
        if (f > 3 && r->vox.job) sleep_ms(20);
        orbit(r, s, f);
        orbit(none, s, f);
        if (f == 3) { /* right after the start (frame 2) */
            const float xf[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -0.8f, -0.1f, -0.7f, 1};
            CHECK(alvis_renderer_set_mesh_transform(r, 2, xf) == ALVIS_OK);
            CHECK(alvis_renderer_set_mesh_transform(none, 2, xf) == ALVIS_OK);
        }
        alvis_frame_stats st;
        float *a = render(r, w, h, &st), *b = render(none, w, h, NULL);
        double mean = 0.0, e = a && b ? max_rel(a, b, (size_t)w * h * 3, &mean) : 1.0;
        if (f == 3) overlapped = r->vox.job != NULL; /* the old grid's job outlived the move */
        if (after < 0 && st.coarse_unoccluded_fraction > 0.0) after = f;
        bad += !(e < 1e-5);
        if (e >= 1e-5) printf("     frame %d differs: %.2e\n", f, e);
        free(a);
        free(b);
    }
    printf("     geometry moved while the classification ran: %s; classes in use from frame %d\n",
           overlapped ? "yes" : "no (it was faster)", after);
    CHECK(bad == 0 && after > 3);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(none);
}

/* Destroy (and set_scene) while a classification runs: cancelled and joined, nothing left. */
static void test_destroy_while_classifying(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = 256; /* a classification long enough to be running */
    for (int k = 0; k < 2; k++) {
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) return;
        int running = 0;
        for (int f = 0; f < 3; f++) {
            orbit(r, s, f);
            CHECK(alvis_renderer_render(r, 0, 0, 0, 32, 24, NULL) == ALVIS_OK);
        }
        running = r->vox.job != NULL;
        printf("     %s with a classification %s\n", k ? "set_scene" : "destroy",
               running ? "started" : "not started");
        CHECK(running);
        if (k) {
            CHECK(alvis_renderer_set_scene(r, s) == ALVIS_OK);
            CHECK(r->vox.job == NULL);
            CHECK(alvis_renderer_render(r, 0, 0, 0, 32, 24, NULL) == ALVIS_OK);
        }
        alvis_renderer_destroy(r);
    }
}

int main(void) {
    char err[256];
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        TH_NO_GL_MAIN("frame_stalls", err);
    }
    RUN(test_gpu_powers);
    RUN(test_gpu_powers_two_lights);
    RUN(test_gpu_powers_share_move);
    RUN(test_classify_background);
    RUN(test_classify_stale);
    RUN(test_destroy_while_classifying);
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
