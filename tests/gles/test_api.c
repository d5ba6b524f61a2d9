/* The public API as a careful embedder uses it (gles/alvis.h's contract): every desc field
 * checked at create with a message naming it and no renderer handed back, the filter mode,
 * capabilities (a child process with extensions taken away by MESA_EXTENSION_OVERRIDE),
 * read_linear's capacity, the target framebuffer (missing, incomplete, sRGB), the app's
 * pending GL errors left as they were, a destroyed renderer, no context and another context
 * current, and per-pass times only when asked for. The desc checks run without GL. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <EGL/egl.h>
#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_context.h"
#include "gles_vs_cpu.h"
#include "harness.h"

/* ---- desc validation (no GL needed: create checks the desc first) ---- */

typedef struct bad_desc {
    const char *field; /* what the message must name */
    alvis_renderer_desc d;
} bad_desc;

static int n_bad;
static bad_desc bads[40];

static alvis_renderer_desc *bad(const char *field) {
    bad_desc *b = &bads[n_bad++];
    memset(b, 0, sizeof *b);
    b->field = field;
    return &b->d;
}

static void fill_bads(void) {
    n_bad = 0;
    bad("desc.quality")->quality = (alvis_quality)3;
    bad("desc.quality")->quality = (alvis_quality)-1;
    bad("desc.vpls")->vpls = -1;
    bad("desc.vpls")->vpls = 65537;
    bad("desc.vpls")->vpls = 10000000;
    bad("desc.tile_w")->tile_w = 9;
    bad("desc.tile_w")->tile_w = 1000;
    bad("desc.tile_w")->tile_w = -1;
    bad("desc.tile_h")->tile_h = 9;
    alvis_renderer_desc *t94 = bad("desc.tile_w");
    t94->tile_w = 9;
    t94->tile_h = 4;
    bad("desc.voxel_res")->voxel_res = ALVIS_VOXEL_RES_MIN - 1;
    bad("desc.voxel_res")->voxel_res = ALVIS_VOXEL_RES_MAX + 1;
    bad("desc.voxel_res")->voxel_res = -5;
    bad("desc.coarse_factor")->coarse_factor = 3;
    bad("desc.coarse_factor")->coarse_factor = 16;
    bad("desc.coarse_factor")->coarse_factor = -2;
    bad("desc.voxelizer")->voxelizer = (alvis_voxelizer)3;
    bad("desc.targets")->targets = (alvis_targets)3;
    bad("desc.refine_steps")->refine_steps = -1;
    bad("desc.refine_steps")->refine_steps = 33;
    bad("desc.filter")->filter = (alvis_filter_mode)4;
    bad("desc.flags")->flags = 0x40000000u;
    bad("ALVIS_FLAG_NO_RATIO")->flags = ALVIS_FLAG_RATIO | ALVIS_FLAG_NO_RATIO;
    bad("ALVIS_FLAG_NO_FILTER")->flags = ALVIS_FLAG_RATIO | ALVIS_FLAG_NO_FILTER;
    bad("ALVIS_FLAG_VOXEL_CONSERVATIVE")->flags = ALVIS_FLAG_VOXEL_THIN | ALVIS_FLAG_VOXEL_CONSERVATIVE;
    alvis_renderer_desc *both = bad("desc.filter");
    both->filter = ALVIS_FILTER_RATIO;
    both->flags = ALVIS_FLAG_NO_RATIO;
    alvis_renderer_desc *same = bad("desc.filter");
    same->filter = ALVIS_FILTER_PAPER;
    same->flags = ALVIS_FLAG_NO_RATIO; /* agreeing, but two ways of saying it: refused too */
}

static int logged;
static char log_last[512];
static void log_cb(void *user, const char *line) {
    (void)user;
    logged++;
    snprintf(log_last, sizeof log_last, "%s", line);
}

/* Each bad field: ALVIS_E_ARGUMENT, *dest NULL, the thread's message and the log name it. */
static void test_desc_fields(void) {
    fill_bads();
    for (int i = 0; i < n_bad; i++) {
        alvis_renderer *r = (alvis_renderer *)&bads[i]; /* garbage: create must clear it */
        bads[i].d.log = log_cb;
        logged = 0;
        alvis_status st = alvis_renderer_create(&bads[i].d, &r);
        const char *m = alvis_renderer_last_error(NULL);
        if (st != ALVIS_E_ARGUMENT || r != NULL || !strstr(m, bads[i].field) || logged != 1 ||
            strcmp(log_last, m)) {
            fprintf(stderr, "     bad desc %d (%s): status %d, renderer %p, message \"%s\"\n", i,
                    bads[i].field, (int)st, (void *)r, m);
            CHECK(0);
            if (st == ALVIS_OK && r) alvis_renderer_destroy(r);
        }
    }
    printf("     %d bad descs refused, each message naming its field\n", n_bad);
    CHECK(alvis_renderer_create(NULL, NULL) == ALVIS_E_ARGUMENT);
}

/* desc.filter resolves like the deprecated flags did (GL-free: alvis_desc_params). */
static void test_filter_mode(void) {
    alvis_renderer_desc d;
    alvis_render_params p;
    memset(&d, 0, sizeof d);
    alvis_desc_params(&d, 8, 8, &p);
    CHECK(p.ratio == 1 && p.filter == 1); /* default preset: ratio */
    d.filter = ALVIS_FILTER_PAPER;
    alvis_desc_params(&d, 8, 8, &p);
    CHECK(p.ratio == 0 && p.filter == 1);
    d.quality = ALVIS_QUALITY_FAST; /* paper by default */
    d.filter = ALVIS_FILTER_RATIO;
    alvis_desc_params(&d, 8, 8, &p);
    CHECK(p.ratio == 1 && p.filter == 1);
    d.filter = ALVIS_FILTER_NONE;
    alvis_desc_params(&d, 8, 8, &p);
    CHECK(p.filter == 0);
    d.filter = ALVIS_FILTER_DEFAULT;
    d.flags = ALVIS_FLAG_NO_FILTER;
    alvis_desc_params(&d, 8, 8, &p);
    CHECK(p.filter == 0);
}

/* ---- with a context ---- */

static alvis_context *ctx;
static EGLDisplay dpy;
static EGLContext ctx_a;

static int current_a(void) { return eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_a); }

static alvis_renderer *scene_renderer(alvis_renderer_desc *d) {
    static alvis_scene *s;
    if (!s) s = build_scene(1, 4.0f);
    alvis_renderer_desc z;
    if (!d) {
        memset(&z, 0, sizeof z);
        z.vpls = 32;
        d = &z;
    }
    return s ? make(s, d) : NULL;
}

/* The limits themselves are accepted; the filter mode renders what the flags rendered. */
static void test_desc_edges(void) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = 65536;
    d.tile_w = d.tile_h = 8;
    d.voxel_res = ALVIS_VOXEL_RES_MAX;
    d.coarse_factor = 8;
    d.refine_steps = 32;
    alvis_renderer *r = NULL;
    CHECK(alvis_renderer_create(&d, &r) == ALVIS_OK && r != NULL);
    alvis_renderer_destroy(r);
    d.vpls = 1;
    d.tile_w = d.tile_h = 1;
    d.voxel_res = ALVIS_VOXEL_RES_MIN;
    d.coarse_factor = 2;
    r = NULL;
    CHECK(alvis_renderer_create(&d, &r) == ALVIS_OK && r != NULL);
    alvis_renderer_destroy(r);
    /* desc.filter = PAPER renders the image ALVIS_FLAG_NO_RATIO rendered */
    alvis_renderer_desc a, b;
    memset(&a, 0, sizeof a);
    a.vpls = 32;
    b = a;
    a.filter = ALVIS_FILTER_PAPER;
    b.flags = ALVIS_FLAG_NO_RATIO;
    alvis_renderer *ra = scene_renderer(&a), *rb = scene_renderer(&b), *rc = scene_renderer(NULL);
    CHECK(ra && rb && rc);
    if (!ra || !rb || !rc) return;
    float *ia = render(ra, 32, 24, NULL), *ib = render(rb, 32, 24, NULL), *ic = render(rc, 32, 24, NULL);
    CHECK(ia && ib && ic);
    if (ia && ib && ic) {
        CHECK(!memcmp(ia, ib, (size_t)32 * 24 * 12));
        CHECK(memcmp(ia, ic, (size_t)32 * 24 * 12) != 0); /* the ratio estimator differs */
    }
    free(ia);
    free(ib);
    free(ic);
    alvis_renderer_destroy(ra);
    alvis_renderer_destroy(rb);
    alvis_renderer_destroy(rc);
}

/* read_linear refuses a buffer smaller than the frame and writes nothing. */
static void test_read_capacity(void) {
    alvis_renderer *r = scene_renderer(NULL);
    CHECK(r != NULL);
    if (!r) return;
    const int w = 16, h = 12;
    size_t n = (size_t)w * h * 3;
    float *buf = malloc((n + 1) * sizeof(float));
    CHECK(alvis_renderer_read_linear(r, buf, n) == ALVIS_E_ARGUMENT); /* nothing rendered */
    CHECK(alvis_renderer_render(r, 0, 0, 0, w, h, NULL) == ALVIS_OK);
    for (size_t i = 0; i <= n; i++) buf[i] = -7.0f;
    CHECK(alvis_renderer_read_linear(r, buf, n - 1) == ALVIS_E_CAPACITY);
    CHECK(strstr(alvis_renderer_last_error(r), "read_linear") != NULL);
    int untouched = 1;
    for (size_t i = 0; i <= n; i++) untouched &= buf[i] == -7.0f;
    CHECK(untouched);
    CHECK(alvis_renderer_read_linear(r, buf, n) == ALVIS_OK);
    CHECK(buf[n] == -7.0f && buf[0] != -7.0f);
    CHECK(alvis_renderer_read_linear(r, NULL, n) == ALVIS_E_ARGUMENT);
    free(buf);
    alvis_renderer_destroy(r);
}

static GLuint color_fbo(GLenum internal, int w, int h, GLuint *tex) {
    GLuint fb;
    glGenTextures(1, tex);
    glBindTexture(GL_TEXTURE_2D, *tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, internal, w, h);
    glGenFramebuffers(1, &fb);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, *tex, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return fb;
}

/* A name that is no framebuffer and an incomplete one are refused before anything runs. */
static void test_bad_framebuffer(void) {
    alvis_renderer *r = scene_renderer(NULL);
    CHECK(r != NULL);
    if (!r) return;
    CHECK(alvis_renderer_render(r, 4242, 0, 0, 16, 12, NULL) == ALVIS_E_ARGUMENT);
    CHECK(strstr(alvis_renderer_last_error(r), "does not exist") != NULL);
    GLuint empty;
    glGenFramebuffers(1, &empty);
    glBindFramebuffer(GL_FRAMEBUFFER, empty); /* exists now, with no attachment */
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    CHECK(alvis_renderer_render(r, empty, 0, 0, 16, 12, NULL) == ALVIS_E_ARGUMENT);
    CHECK(strstr(alvis_renderer_last_error(r), "incomplete") != NULL);
    GLuint tex, fb = color_fbo(GL_RGBA8, 16, 12, &tex);
    CHECK(alvis_renderer_render(r, fb, 0, 0, 16, 12, NULL) == ALVIS_OK);
    CHECK(glGetError() == GL_NO_ERROR);
    glDeleteFramebuffers(1, &fb);
    glDeleteFramebuffers(1, &empty);
    glDeleteTextures(1, &tex);
    alvis_renderer_destroy(r);
}

static double srgb_byte(float c) {
    double x = c < 0.0f ? 0.0 : c > 1.0f ? 1.0 : (double)c;
    x = x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
    return floor(x * 255.0 + 0.5);
}

/* Bytes of an RGBA8 and of an SRGB8_ALPHA8 target both equal the linear frame encoded once. */
static void test_srgb_target(void) {
    alvis_renderer *r = scene_renderer(NULL);
    CHECK(r != NULL);
    if (!r) return;
    const int w = 32, h = 24;
    float *lin = malloc((size_t)w * h * 12);
    unsigned char *px = malloc((size_t)w * h * 4);
    const GLenum fmt[2] = {GL_RGBA8, GL_SRGB8_ALPHA8};
    for (int k = 0; k < 2; k++) {
        GLuint tex, fb = color_fbo(fmt[k], w, h, &tex);
        CHECK(alvis_renderer_render(r, fb, 0, 0, w, h, NULL) == ALVIS_OK);
        CHECK(alvis_renderer_read_linear(r, lin, (size_t)w * h * 3) == ALVIS_OK);
        glBindFramebuffer(GL_FRAMEBUFFER, fb);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px);
        int off = 0, lit = 0;
        double worst = 0.0;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++)
                for (int c = 0; c < 3; c++) {
                    /* GL's row 0 is the bottom, the frame's the top */
                    float v = lin[((size_t)(h - 1 - y) * w + x) * 3 + c];
                    double d = fabs((double)px[((size_t)y * w + x) * 4 + c] - srgb_byte(v));
                    off += d > 1.0;
                    lit += v > 0.01f;
                    if (d > worst) worst = d;
                }
        printf("     %s target: %d of %d values off by more than 1/255 (worst %.0f), %d lit\n",
               k ? "SRGB8_ALPHA8" : "RGBA8", off, w * h * 3, worst, lit);
        CHECK(off == 0 && lit > w * h);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glDeleteFramebuffers(1, &fb);
        glDeleteTextures(1, &tex);
    }
    free(lin);
    free(px);
    alvis_renderer_destroy(r);
}

/* The app's own error of each kind, made the way an app would make it. */
static void app_error(GLenum e) {
    if (e == GL_INVALID_ENUM) glBindBuffer(0x1234, 0);
    if (e == GL_INVALID_VALUE) glViewport(0, 0, -1, -1);
    if (e == GL_INVALID_OPERATION) glBindVertexArray(999999u); /* no such vertex array */
    if (e == GL_INVALID_FRAMEBUFFER_OPERATION) {
        GLuint fb;
        glGenFramebuffers(1, &fb);
        glBindFramebuffer(GL_FRAMEBUFFER, fb);
        glClear(GL_COLOR_BUFFER_BIT);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glDeleteFramebuffers(1, &fb);
    }
}

/* An error the app left pending is neither alvis's status nor lost: every call returns OK
 * and glGetError afterwards gives the app's error, then none. */
static void test_app_errors_kept(void) {
    const GLenum kinds[4] = {GL_INVALID_ENUM, GL_INVALID_VALUE, GL_INVALID_OPERATION,
                             GL_INVALID_FRAMEBUFFER_OPERATION};
    alvis_scene *s = build_scene(0, 4.0f);
    float px[3] = {1, 1, 1}, *buf = malloc((size_t)16 * 12 * 12);
    while (glGetError() != GL_NO_ERROR) {
    }
    for (int k = 0; k < 4; k++) {
        GLenum e = kinds[k];
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.vpls = 32;
        alvis_renderer *r = NULL;
        alvis_status st[6];
        GLenum after[6][2];
        app_error(e);
        st[0] = alvis_renderer_create(&d, &r);
        after[0][0] = glGetError(), after[0][1] = glGetError();
        if (!r) {
            CHECK(r != NULL);
            continue;
        }
        app_error(e);
        st[1] = alvis_renderer_set_scene(r, s);
        after[1][0] = glGetError(), after[1][1] = glGetError();
        app_error(e);
        st[2] = alvis_renderer_set_light_pixels(r, 0, px, 1, 1);
        after[2][0] = glGetError(), after[2][1] = glGetError();
        app_error(e);
        st[3] = alvis_renderer_render(r, 0, 0, 0, 16, 12, NULL);
        after[3][0] = glGetError(), after[3][1] = glGetError();
        app_error(e);
        st[4] = alvis_renderer_read_linear(r, buf, (size_t)16 * 12 * 3);
        after[4][0] = glGetError(), after[4][1] = glGetError();
        app_error(e);
        st[5] = alvis_renderer_destroy(r);
        after[5][0] = glGetError(), after[5][1] = glGetError();
        for (int c = 0; c < 6; c++) {
            if (st[c] == ALVIS_OK && after[c][0] == e && after[c][1] == GL_NO_ERROR) continue;
            fprintf(stderr, "     app error 0x%04x, call %d: status %d, then 0x%04x, 0x%04x\n",
                    (unsigned)e, c, (int)st[c], (unsigned)after[c][0], (unsigned)after[c][1]);
            CHECK(0);
        }
    }
    free(buf);
}

static EGLContext other_context(void) {
    EGLint id = 0, n = 0;
    EGLConfig cfg;
    eglQueryContext(dpy, ctx_a, EGL_CONFIG_ID, &id);
    const EGLint ca[] = {EGL_CONFIG_ID, id, EGL_NONE};
    if (!eglChooseConfig(dpy, ca, &cfg, 1, &n) || n < 1) return EGL_NO_CONTEXT;
    const EGLint attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 1, EGL_NONE};
    return eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, attr);
}

/* With the app's other context current, calls do nothing and say so: destroy there must not
 * delete that context's objects (they share names with the renderer's); destroy again with
 * the renderer's context current frees it. No context at all: set_scene and create refuse. */
static void test_wrong_context(void) {
    alvis_renderer *r = scene_renderer(NULL);
    CHECK(r != NULL);
    if (!r) return;
    CHECK(alvis_renderer_render(r, 0, 0, 0, 16, 12, NULL) == ALVIS_OK);
    EGLContext b = other_context();
    CHECK(b != EGL_NO_CONTEXT);
    if (b == EGL_NO_CONTEXT) return;
    CHECK(eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, b));
    enum { N = 4096 }; /* past the names the renderer holds in its context */
    static GLuint tex[N], buf[N], fb[N];
    glGenTextures(N, tex);
    glGenBuffers(N, buf);
    glGenFramebuffers(N, fb);
    for (int i = 0; i < N; i++) {
        glBindTexture(GL_TEXTURE_2D, tex[i]);
        glBindBuffer(GL_ARRAY_BUFFER, buf[i]);
        glBindFramebuffer(GL_FRAMEBUFFER, fb[i]);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    CHECK(alvis_renderer_render(r, 0, 0, 0, 16, 12, NULL) == ALVIS_E_GL);
    CHECK(strstr(alvis_renderer_last_error(r), "another") != NULL);
    CHECK(alvis_renderer_destroy(r) == ALVIS_E_GL);
    int kept = 0;
    for (int i = 0; i < N; i++)
        kept += glIsTexture(tex[i]) + glIsBuffer(buf[i]) + glIsFramebuffer(fb[i]);
    printf("     destroy with another context current: %d of %d of its objects kept\n", kept, 3 * N);
    CHECK(kept == 3 * N);
    glDeleteTextures(N, tex);
    glDeleteBuffers(N, buf);
    glDeleteFramebuffers(N, fb);
    /* no context current */
    CHECK(eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT));
    alvis_scene *s = build_scene(0, 4.0f);
    CHECK(alvis_renderer_set_scene(r, s) == ALVIS_E_GL);
    CHECK(strstr(alvis_renderer_last_error(r), "no GL context") != NULL);
    CHECK(alvis_renderer_render(r, 0, 0, 0, 16, 12, NULL) == ALVIS_E_GL);
    CHECK(alvis_renderer_destroy(r) == ALVIS_E_GL); /* nothing freed: called again below */
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    alvis_renderer *z = (alvis_renderer *)&d;
    CHECK(alvis_renderer_create(&d, &z) == ALVIS_E_GL && z == NULL);
    CHECK(strstr(alvis_renderer_last_error(NULL), "no GL context") != NULL);
    CHECK(current_a());
    eglDestroyContext(dpy, b);
    /* the renderer survived all of it */
    float *img = render(r, 16, 12, NULL);
    CHECK(img != NULL);
    free(img);
    CHECK(alvis_renderer_destroy(r) == ALVIS_OK);
}

/* destroy(NULL) is a no-op; a destroyed renderer is refused, not freed twice. */
static void test_destroyed(void) {
    CHECK(alvis_renderer_destroy(NULL) == ALVIS_OK);
    alvis_renderer *r = scene_renderer(NULL);
    CHECK(r != NULL);
    if (!r) return;
    CHECK(alvis_renderer_destroy(r) == ALVIS_OK);
    CHECK(alvis_renderer_destroy(r) == ALVIS_E_ARGUMENT);
    CHECK(alvis_renderer_render(r, 0, 0, 0, 8, 8, NULL) == ALVIS_E_ARGUMENT);
    CHECK(strstr(alvis_renderer_last_error(NULL), "not a live renderer") != NULL);
    CHECK(alvis_renderer_set_camera(r, NULL) == ALVIS_E_ARGUMENT);
    CHECK(alvis_renderer_gpu_bytes(r) == 0);
    CHECK(alvis_renderer_render(NULL, 0, 0, 0, 8, 8, NULL) == ALVIS_E_ARGUMENT);
}

static double pass_sum(const alvis_frame_stats *s) {
    return s->ms_light + s->ms_voxelize + s->ms_coarse + s->ms_gbuffer + s->ms_gather +
           s->ms_filter;
}

/* Stats without ALVIS_FLAG_PROFILE: counts, no times (no glFinish). With it: GPU timer
 * queries on a driver with GL_EXT_disjoint_timer_query, the passes within the call's time. */
static void test_profile(int expect_gpu) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = 32;
    alvis_renderer *r = scene_renderer(&d);
    CHECK(r != NULL);
    if (!r) return;
    alvis_frame_stats s;
    memset(&s, 0xff, sizeof s);
    CHECK(alvis_renderer_render(r, 0, 0, 0, 32, 24, &s) == ALVIS_OK);
    CHECK(s.vpls > 0 && s.voxelized == 1);
    CHECK(pass_sum(&s) == 0.0 && s.ms_total == 0.0 && s.gpu_timers == 0);
    alvis_renderer_destroy(r);
    d.flags = ALVIS_FLAG_PROFILE | ALVIS_FLAG_NO_SKIP;
    r = scene_renderer(&d);
    CHECK(r != NULL);
    if (!r) return;
    CHECK(alvis_renderer_render(r, 0, 0, 0, 32, 24, &s) == ALVIS_OK);
    printf("     profiled: gpu_timers %d, light %.3f voxelize %.3f coarse %.3f gbuffer %.3f "
           "gather %.3f filter %.3f, total %.3f ms\n", s.gpu_timers, s.ms_light, s.ms_voxelize,
           s.ms_coarse, s.ms_gbuffer, s.ms_gather, s.ms_filter, s.ms_total);
    CHECK(s.gpu_timers == expect_gpu);
    CHECK(s.ms_gather > 0.0 && s.ms_total > 0.0 && pass_sum(&s) <= s.ms_total * 1.001 + 1e-3);
    if (expect_gpu) {
        /* the app's own GL_TIME_ELAPSED query running: CPU times, the app's query untouched */
        GLuint q;
        GLint cur = 0;
        glGenQueries(1, &q);
        glBeginQuery(0x88BF /* GL_TIME_ELAPSED_EXT */, q);
        CHECK(alvis_renderer_render(r, 0, 0, 0, 32, 24, &s) == ALVIS_OK);
        glGetQueryiv(0x88BF, GL_CURRENT_QUERY, &cur);
        CHECK(s.gpu_timers == 0 && s.ms_gather > 0.0 && cur == (GLint)q);
        glEndQuery(0x88BF);
        glDeleteQueries(1, &q);
        CHECK(glGetError() == GL_NO_ERROR);
    }
    alvis_renderer_destroy(r);
}
static void test_profile_timer_queries(void) { test_profile(1); }

/* ---- capabilities: a child process whose driver lacks an extension ---- */

static const char *child_mode;

/* Without a float32 target or float blending (on a strict 3.1 context, where core 3.2 does not
 * supply them) targets auto takes RGBA16F and creates; targets float is refused, naming the
 * missing extension, with no renderer handed back. */
static void child_missing(const char *ext) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    alvis_renderer *r = NULL;
    CHECK(alvis_renderer_create(&d, &r) == ALVIS_OK && r != NULL);
    alvis_renderer_destroy(r);
    d.targets = ALVIS_TARGETS_FLOAT;
    r = (alvis_renderer *)&d;
    CHECK(alvis_renderer_create(&d, &r) == ALVIS_E_UNSUPPORTED && r == NULL);
    CHECK(strstr(alvis_renderer_last_error(NULL), ext + 3) != NULL); /* the name without GL_ */
    printf("     without %s: auto creates (half targets); float: \"%s\"\n", ext,
           alvis_renderer_last_error(NULL));
}

static void test_child(void) {
    if (!strcmp(child_mode, "no-float")) child_missing("GL_EXT_color_buffer_float");
    else if (!strcmp(child_mode, "no-blend")) child_missing("GL_EXT_float_blend");
    else if (!strcmp(child_mode, "no-timer")) test_profile(0);
    else CHECK(0);
}

static void run_child(const char *ext, const char *mode) {
    char cmd[4600], self[4096];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    CHECK(n > 0);
    if (n <= 0) return;
    self[n] = '\0';
    snprintf(cmd, sizeof cmd, "MESA_GLES_VERSION_OVERRIDE=3.1 MESA_EXTENSION_OVERRIDE=-%s '%s' --child %s",
             ext, self, mode);
    int rc = system(cmd);
    CHECK(rc == 0);
}

static void test_caps_float(void) { run_child("GL_EXT_color_buffer_float", "no-float"); }
static void test_caps_blend(void) { run_child("GL_EXT_float_blend", "no-blend"); }
static void test_caps_no_timer(void) { run_child("GL_EXT_disjoint_timer_query", "no-timer"); }

int main(int argc, char **argv) {
    char err[256];
    if (argc == 3 && !strcmp(argv[1], "--child")) child_mode = argv[2];
    if (!child_mode) {
        RUN(test_desc_fields); /* before any context: the desc checks need no GL */
        RUN(test_filter_mode);
    }
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        printf("SKIP gles api: %s\n", err);
        TEST_MAIN_END();
    }
    dpy = eglGetCurrentDisplay();
    ctx_a = eglGetCurrentContext();
    if (child_mode) { /* no summary line: the parent's is the program's */
        RUN(test_child);
        alvis_context_destroy(ctx);
        return th_failed ? 1 : 0;
    } else {
        RUN(test_desc_edges);
        RUN(test_read_capacity);
        RUN(test_bad_framebuffer);
        RUN(test_srgb_target);
        RUN(test_app_errors_kept);
        RUN(test_wrong_context);
        RUN(test_destroyed);
        RUN(test_profile_timer_queries);
        RUN(test_caps_float);
        RUN(test_caps_blend);
        RUN(test_caps_no_timer);
    }
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
