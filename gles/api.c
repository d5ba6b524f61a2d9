/* alvis gles: the public entry points (gles/alvis.h). Each checks the renderer pointer (the
 * registry of live renderers), the current context, sets aside the GL errors the app left
 * pending, calls the implementation (alvis_gles__<call>), reports any GL error that is
 * then pending as alvis's own, and raises the app's errors again. create also checks the desc
 * (gles/validate.c) and the context's capabilities; render also checks the target
 * framebuffer and its colour encoding. The pass timers (ALVIS_FLAG_PROFILE) live here too.
 * libalvis links no EGL: the current EGL / OSMesa context is looked up with dlsym. */
#define _GNU_SOURCE /* RTLD_DEFAULT */
#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "gl_util.h"
#include "renderer_internal.h"
#include "validate.h"

#ifndef GL_TIME_ELAPSED_EXT
#define GL_TIME_ELAPSED_EXT 0x88BF
#endif
#ifndef GL_GPU_DISJOINT_EXT
#define GL_GPU_DISJOINT_EXT 0x8FBB
#endif
#ifndef GL_FRAMEBUFFER_SRGB_EXT
#define GL_FRAMEBUFFER_SRGB_EXT 0x8DB9
#endif
#define ALVIS_GL_CONTEXT_LOST 0x0507 /* GLES 3.2 / KHR_robustness */

/* ------------------------------------------------------------------ messages */

/* A failure without a renderer (create, a bad pointer): the thread's message and the log. */
static alvis_status fail_thread(const alvis_renderer_desc *d, alvis_status st, const char *fmt,
                                ...) {
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    alvis_gles__set_thread_error(msg);
    if (d && d->log) d->log(d->log_user, msg);
    return st;
}

/* ------------------------------------------------------------------ the current context */

typedef void *(*current_fn)(void);
static current_fn egl_current, osmesa_current;
static pthread_once_t lookup_once = PTHREAD_ONCE_INIT;

static void lookup(void) {
    void *a = dlsym(RTLD_DEFAULT, "eglGetCurrentContext");
    void *b = dlsym(RTLD_DEFAULT, "OSMesaGetCurrentContext");
    memcpy(&egl_current, &a, sizeof a); /* object to function pointer, as POSIX allows */
    memcpy(&osmesa_current, &b, sizeof b);
}

static void record_context(alvis_gles_guard *g) {
    pthread_once(&lookup_once, lookup);
    g->egl_context = egl_current ? egl_current() : NULL;
    g->osmesa_context = osmesa_current ? osmesa_current() : NULL;
}

/* ALVIS_OK when the renderer's context is current (as far as this process can tell). */
static alvis_status context_check(alvis_renderer *r, const char *what) {
    if (!glGetString(GL_VERSION))
        return alvis_gles__fail(r, ALVIS_E_GL, "gles: %s: no GL context is current (the one "
                                "current at create must be)", what);
    pthread_once(&lookup_once, lookup);
    const alvis_gles_guard *g = &r->guard;
    if ((g->egl_context && egl_current && egl_current() != g->egl_context) ||
        (g->osmesa_context && osmesa_current && osmesa_current() != g->osmesa_context))
        return alvis_gles__fail(r, ALVIS_E_GL, "gles: %s: another %s context is current (the "
                                "renderer's objects live in the one current at create); "
                                "nothing done", what, g->egl_context ? "EGL" : "OSMesa");
    return ALVIS_OK;
}

/* ------------------------------------------------------------------ the app's GL errors */

typedef struct app_errors {
    GLenum e[4];
    int n;
} app_errors;

static int raisable(GLenum e) {
    return e == GL_INVALID_ENUM || e == GL_INVALID_VALUE || e == GL_INVALID_OPERATION ||
           e == GL_INVALID_FRAMEBUFFER_OPERATION;
}

/* Sets e again with a call that changes no state. */
static void raise_error(GLenum e) {
    if (e == GL_INVALID_ENUM) {
        glEnable(0);
    } else if (e == GL_INVALID_VALUE) {
        glLineWidth(-1.0f);
    } else if (e == GL_INVALID_OPERATION) {
        /* ending a query target with none active (one of these is idle unless the app
         * has all three running) */
        static const GLenum targets[3] = {GL_ANY_SAMPLES_PASSED,
                                          GL_ANY_SAMPLES_PASSED_CONSERVATIVE,
                                          GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN};
        for (int i = 0; i < 3; i++) {
            GLint q = 0;
            glGetQueryiv(targets[i], GL_CURRENT_QUERY, &q);
            if (!q) {
                glEndQuery(targets[i]);
                break;
            }
        }
    } else if (e == GL_INVALID_FRAMEBUFFER_OPERATION) {
        /* a clear of a framebuffer without attachments (incomplete) */
        GLint draw = 0;
        GLuint fb = 0;
        glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw);
        glGenFramebuffers(1, &fb);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fb);
        glClear(GL_COLOR_BUFFER_BIT);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, (GLuint)draw);
        glDeleteFramebuffers(1, &fb);
    }
}

static void restore_errors(const app_errors *a) {
    /* ours were reported already: the app must see its own (bounded: a lost context may
     * report forever) */
    for (int i = 0; i < 8 && glGetError() != GL_NO_ERROR; i++) {
    }
    for (int i = 0; i < a->n; i++) raise_error(a->e[i]);
}

/* Takes the app's pending errors off the flags (a bounded loop: a lost context may report
 * forever). One that cannot be raised again: ALVIS_E_GL, the others raised again. */
static alvis_status set_aside_errors(alvis_renderer *r, const alvis_renderer_desc *d,
                                     const char *what, app_errors *a) {
    GLenum bad = GL_NO_ERROR;
    a->n = 0;
    for (int i = 0; i < 8; i++) {
        GLenum e = glGetError();
        if (e == GL_NO_ERROR) break;
        if (!raisable(e)) bad = e;
        else if (a->n < 4) a->e[a->n++] = e;
    }
    if (bad == GL_NO_ERROR) return ALVIS_OK;
    restore_errors(a);
    const char *name = bad == GL_OUT_OF_MEMORY ? "GL_OUT_OF_MEMORY"
                       : bad == ALVIS_GL_CONTEXT_LOST ? "GL_CONTEXT_LOST" : "an unknown GL error";
    const char *fmt = "gles: %s: the app left %s (0x%04x) pending: GL state is undefined, "
                      "nothing done";
    if (r) return alvis_gles__fail(r, ALVIS_E_GL, fmt, what, name, (unsigned)bad);
    return fail_thread(d, ALVIS_E_GL, fmt, what, name, (unsigned)bad);
}

/* After the implementation: a GL error pending now is alvis's own. */
static alvis_status finish(alvis_renderer *r, alvis_status st, const char *what,
                           const app_errors *a) {
    GLenum e = glGetError();
    if (e != GL_NO_ERROR && st == ALVIS_OK)
        st = alvis_gles__fail(r, ALVIS_E_GL, "gles: %s: GL error 0x%04x", what, (unsigned)e);
    restore_errors(a);
    return st;
}

/* The checks every call on a live renderer starts with. */
static alvis_status enter(alvis_renderer *r, const char *what, int gl, app_errors *a) {
    a->n = 0;
    if (!r) return fail_thread(NULL, ALVIS_E_ARGUMENT, "gles: %s: renderer is NULL", what);
    if (!alvis_gles__live(r))
        return fail_thread(NULL, ALVIS_E_ARGUMENT, "gles: %s: %p is not a live renderer "
                           "(destroyed already?)", what, (const void *)r);
    if (!gl) return ALVIS_OK;
    alvis_status st = context_check(r, what);
    if (st != ALVIS_OK) return st;
    return set_aside_errors(r, NULL, what, a);
}

/* ------------------------------------------------------------------ capabilities */

static int has_ext(const char *name) {
    GLint n = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &n);
    for (GLint i = 0; i < n; i++) {
        const char *e = (const char *)glGetStringi(GL_EXTENSIONS, (GLuint)i);
        if (e && !strcmp(e, name)) return 1;
    }
    return 0;
}

static int get_int(GLenum what) {
    GLint v = 0;
    glGetIntegerv(what, &v);
    return v;
}

/* Everything beyond core GLES 3.1 (or what GLES 3.1 only guarantees smaller) that every
 * renderer needs: refused here, naming it, rather than as a shader or framebuffer error later. */
static alvis_status check_caps(const alvis_renderer_desc *d, alvis_gles_guard *g) {
    const char *ver = (const char *)glGetString(GL_VERSION);
    int es = ver && !strncmp(ver, "OpenGL ES", 9);
    int v = get_int(GL_MAJOR_VERSION) * 10 + get_int(GL_MINOR_VERSION);
    const alvis_status U = ALVIS_E_UNSUPPORTED;
    if (es && v < 31) return fail_thread(d, U, "gles: needs OpenGL ES 3.1; the context is %s", ver);
    if (!es && !has_ext("GL_ARB_ES3_1_compatibility"))
        return fail_thread(d, U, "gles: desktop GL needs GL_ARB_ES3_1_compatibility (%s)", ver);
    /* float render targets: alvis_gles__targets_choose (pass_targets.c) at create takes RGBA32F
     * where the context renders and blends it, else RGBA16F, and names the missing extension
     * when desc.targets asks for what the context lacks */
    int ubo = get_int(GL_MAX_UNIFORM_BLOCK_SIZE), need = ALVIS_GLES_COMPACT_VEC4 * 16;
    if (ubo < need)
        return fail_thread(d, U, "gles: GL_MAX_UNIFORM_BLOCK_SIZE is %d bytes; the VPL uniform "
                           "blocks need %d", ubo, need);
    int fs = get_int(GL_MAX_FRAGMENT_SHADER_STORAGE_BLOCKS);
    int bind = get_int(GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS);
    if (fs < 5 || bind < 6)
        return fail_thread(d, U, "gles: the gather reads 5 shader storage blocks in a fragment "
                           "shader (bindings 0..5); GL_MAX_FRAGMENT_SHADER_STORAGE_BLOCKS is %d, "
                           "GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS %d", fs, bind);
    g->timer_queries = es && has_ext("GL_EXT_disjoint_timer_query");
    return ALVIS_OK;
}

/* ------------------------------------------------------------------ the calls */

alvis_status alvis_renderer_create(const alvis_renderer_desc *desc, alvis_renderer **dest) {
    if (!dest) return fail_thread(desc, ALVIS_E_ARGUMENT, "gles: create: dest is NULL");
    *dest = NULL;
    alvis_gles__set_thread_error("");
    char msg[512];
    alvis_status st = alvis_gles__validate_desc(desc, msg, sizeof msg);
    if (st != ALVIS_OK) return fail_thread(desc, st, "%s", msg);
    if (!glGetString(GL_VERSION))
        return fail_thread(desc, ALVIS_E_GL, "gles: create: no GL context is current");
    app_errors a;
    st = set_aside_errors(NULL, desc, "create", &a);
    if (st != ALVIS_OK) return st;
    alvis_gles_guard g;
    memset(&g, 0, sizeof g);
    st = check_caps(desc, &g);
    alvis_renderer *r = NULL;
    if (st == ALVIS_OK) st = alvis_gles__create(desc, &r);
    if (st == ALVIS_OK && r && glGetError() != GL_NO_ERROR)
        st = alvis_gles__fail(r, ALVIS_E_GL, "gles: create: GL error");
    if (st == ALVIS_OK && r && !alvis_gles__register(r))
        st = alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: create: out of memory");
    if (st != ALVIS_OK) {
        /* never a renderer on failure; its message stays the thread's */
        if (r) {
            snprintf(msg, sizeof msg, "%s", r->err);
            alvis_gles__destroy(r);
            alvis_gles__set_thread_error(msg);
        } else if (!alvis_gles__thread_error()[0]) {
            fail_thread(desc, st, "gles: create: %s", alvis_status_message(st));
        }
        restore_errors(&a);
        return st;
    }
    r->guard = g;
    record_context(&r->guard);
    r->guard.srgb_write_control = has_ext("GL_EXT_sRGB_write_control");
    restore_errors(&a);
    *dest = r;
    return ALVIS_OK;
}

alvis_status alvis_renderer_destroy(alvis_renderer *r) {
    if (!r) return ALVIS_OK;
    app_errors a;
    alvis_status st = enter(r, "destroy", 1, &a);
    if (st != ALVIS_OK) return st;
    alvis_gles__unregister(r);
    if (r->guard.query[0]) glDeleteQueries(ALVIS_GLES_TIMER_SLOTS, r->guard.query);
    alvis_gles__destroy(r);
    restore_errors(&a);
    return ALVIS_OK;
}

const char *alvis_renderer_last_error(const alvis_renderer *r) {
    if (!r) return alvis_gles__thread_error();
    return alvis_gles__live(r) ? r->err : "gles: not a live renderer";
}

alvis_status alvis_renderer_set_scene(alvis_renderer *r, const alvis_scene *scene) {
    app_errors a;
    alvis_status st = enter(r, "set_scene", 1, &a);
    if (st != ALVIS_OK) return st;
    return finish(r, alvis_gles__set_scene(r, scene), "set_scene", &a);
}

alvis_status alvis_renderer_set_mesh_transform(alvis_renderer *r, uint32_t mesh,
                                               const float transform[16]) {
    app_errors a;
    alvis_status st = enter(r, "set_mesh_transform", 1, &a);
    if (st != ALVIS_OK) return st;
    return finish(r, alvis_gles__set_mesh_transform(r, mesh, transform), "set_mesh_transform", &a);
}

alvis_status alvis_renderer_set_camera(alvis_renderer *r, const alvis_camera *camera) {
    app_errors a;
    alvis_status st = enter(r, "set_camera", 0, &a); /* no GL */
    if (st != ALVIS_OK) return st;
    return alvis_gles__set_camera(r, camera);
}

alvis_status alvis_renderer_set_light_pixels(alvis_renderer *r, uint32_t light,
                                             const float *rgb, int width, int height) {
    app_errors a;
    alvis_status st = enter(r, "set_light_pixels", 1, &a);
    if (st != ALVIS_OK) return st;
    return finish(r, alvis_gles__set_light_pixels(r, light, rgb, width, height),
                  "set_light_pixels", &a);
}

alvis_status alvis_renderer_set_light_texture(alvis_renderer *r, uint32_t light,
                                              unsigned int texture, int width, int height,
                                              alvis_texture_encoding encoding) {
    app_errors a;
    alvis_status st = enter(r, "set_light_texture", 1, &a);
    if (st != ALVIS_OK) return st;
    return finish(r, alvis_gles__set_light_texture(r, light, texture, width, height, encoding),
                  "set_light_texture", &a);
}

alvis_status alvis_renderer_set_material_light_pixels(alvis_renderer *r, uint32_t material,
                                                      const float *rgb, int width, int height) {
    app_errors a;
    alvis_status st = enter(r, "set_material_light_pixels", 1, &a);
    if (st != ALVIS_OK) return st;
    return finish(r, alvis_gles__set_material_light_pixels(r, material, rgb, width, height),
                  "set_material_light_pixels", &a);
}

alvis_status alvis_renderer_set_material_light_texture(alvis_renderer *r, uint32_t material,
                                                       unsigned int texture, int width, int height,
                                                       alvis_texture_encoding encoding) {
    app_errors a;
    alvis_status st = enter(r, "set_material_light_texture", 1, &a);
    if (st != ALVIS_OK) return st;
    return finish(r, alvis_gles__set_material_light_texture(r, material, texture, width, height,
                                                            encoding),
                  "set_material_light_texture", &a);
}

/* The target: an existing, complete framebuffer (or 0 without a default one), and whether
 * GL sRGB-encodes what is written to its draw buffer. */
static alvis_status check_target(alvis_renderer *r, GLuint fb) {
    r->guard.target_srgb = 0;
    if (fb && !glIsFramebuffer(fb))
        return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: render: framebuffer %u does not "
                                "exist", fb);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    GLenum s = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (fb == 0 && s == GL_FRAMEBUFFER_UNDEFINED) return ALVIS_OK; /* surfaceless: offscreen */
    if (s != GL_FRAMEBUFFER_COMPLETE)
        return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: render: framebuffer %u is "
                                "incomplete (status 0x%04x)", fb, (unsigned)s);
    GLint buf = get_int(GL_DRAW_BUFFER0), type = GL_NONE, enc = GL_LINEAR;
    if (buf == GL_NONE) return ALVIS_OK;
    glGetFramebufferAttachmentParameteriv(GL_FRAMEBUFFER, (GLenum)buf,
                                          GL_FRAMEBUFFER_ATTACHMENT_OBJECT_TYPE, &type);
    if (type == GL_NONE) return ALVIS_OK;
    glGetFramebufferAttachmentParameteriv(GL_FRAMEBUFFER, (GLenum)buf,
                                          GL_FRAMEBUFFER_ATTACHMENT_COLOR_ENCODING, &enc);
    int encodes = !r->guard.srgb_write_control || glIsEnabled(GL_FRAMEBUFFER_SRGB_EXT);
    r->guard.target_srgb = enc == GL_SRGB && encodes;
    return ALVIS_OK;
}

alvis_status alvis_renderer_render(alvis_renderer *r, unsigned int framebuffer, int x, int y,
                                   int width, int height, alvis_frame_stats *stats) {
    app_errors a;
    alvis_status st = enter(r, "render", 1, &a);
    if (st != ALVIS_OK) return st;
    st = check_target(r, framebuffer);
    if (st == ALVIS_OK) st = alvis_gles__render(r, framebuffer, x, y, width, height, stats);
    if (r->guard.query_open) { /* a profiled frame that failed midway: close its timer */
        glEndQuery(GL_TIME_ELAPSED_EXT);
        r->guard.query_open = 0;
    }
    return finish(r, st, "render", &a);
}

alvis_status alvis_renderer_read_linear(alvis_renderer *r, float *rgb_dest, size_t capacity) {
    app_errors a;
    alvis_status st = enter(r, "read_linear", 1, &a);
    if (st != ALVIS_OK) return st;
    size_t need = (size_t)r->tg.w * (size_t)r->tg.h * 3;
    if (r->st.frame_valid && capacity < need) {
        st = alvis_gles__fail(r, ALVIS_E_CAPACITY, "gles: read_linear: %zu floats given, the "
                              "%dx%d frame needs %zu", capacity, r->tg.w, r->tg.h, need);
        restore_errors(&a);
        return st;
    }
    return finish(r, alvis_gles__read_linear(r, rgb_dest), "read_linear", &a);
}

uint64_t alvis_renderer_gpu_bytes(const alvis_renderer *r) {
    return alvis_gles__live(r) ? alvis_gles__gpu_bytes(r) : 0;
}

/* ------------------------------------------------------------------ pass timing */

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

void alvis_gles__timing_begin(alvis_renderer *r, int timing, double *t) {
    alvis_gles_guard *g = &r->guard;
    g->timing_gpu = g->query_count = g->query_open = 0;
    *t = 0.0;
    if (!timing) return;
    /* timer queries unless the app has a GL_TIME_ELAPSED query of its own running */
    GLint busy = 0;
    if (g->timer_queries) glGetQueryiv(GL_TIME_ELAPSED_EXT, GL_CURRENT_QUERY, &busy);
    if (g->timer_queries && !busy) {
        if (!g->query[0]) glGenQueries(ALVIS_GLES_TIMER_SLOTS, g->query);
        (void)get_int(GL_GPU_DISJOINT_EXT); /* reading it clears it */
        glBeginQuery(GL_TIME_ELAPSED_EXT, g->query[0]);
        g->query_open = g->timing_gpu = 1;
    } else {
        glFinish();
    }
    *t = g->t_start = now_ms();
}

void alvis_gles__mark(alvis_renderer *r, int timing, double *t, double *dest) {
    alvis_gles_guard *g = &r->guard;
    if (!timing) return;
    if (g->timing_gpu) {
        if (g->query_count + 1 >= ALVIS_GLES_TIMER_SLOTS) return; /* the rest: the last slot */
        glEndQuery(GL_TIME_ELAPSED_EXT);
        g->query_dest[g->query_count++] = dest;
        glBeginQuery(GL_TIME_ELAPSED_EXT, g->query[g->query_count]);
        return;
    }
    glFinish();
    double n = now_ms();
    *dest += n - *t;
    *t = n;
}

/* GL_EXT_disjoint_timer_query's 64-bit result (glvnd's libGLESv2 exports only the 32-bit
 * glGetQueryObjectuiv, which saturates at 4.29 s): through eglGetProcAddress, looked up with
 * dlsym as the current context is (libalvis links no EGL); NULL where there is none. */
typedef void (*query_u64_fn)(GLuint, GLenum, uint64_t *);
static query_u64_fn query_u64(void) {
    static int looked;
    static query_u64_fn fn;
    if (!looked) {
        typedef void (*(*gpa_fn)(const char *))(void);
        void *gpa = dlsym(RTLD_DEFAULT, "eglGetProcAddress");
        if (gpa) {
            gpa_fn get;
            memcpy(&get, &gpa, sizeof get);
            void (*f)(void) = get("glGetQueryObjectui64vEXT");
            memcpy(&fn, &f, sizeof fn);
        }
        looked = 1;
    }
    return fn;
}

void alvis_gles__timing_end(alvis_renderer *r, int timing, alvis_frame_stats *s) {
    alvis_gles_guard *g = &r->guard;
    s->gpu_timers = 0;
    if (!timing || !g->timing_gpu) return;
    if (g->query_open) glEndQuery(GL_TIME_ELAPSED_EXT);
    g->query_open = 0;
    double ms[ALVIS_GLES_TIMER_SLOTS], total = 0.0;
    for (int i = 0; i < g->query_count; i++) {
        uint64_t ns = 0;
        query_u64_fn q64 = query_u64();
        if (q64) {
            q64(g->query[i], GL_QUERY_RESULT, &ns); /* waits: the frame's end */
        } else {
            GLuint ns32 = 0;
            glGetQueryObjectuiv(g->query[i], GL_QUERY_RESULT, &ns32);
            ns = ns32;
        }
        ms[i] = (double)ns * 1e-6;
        total += ms[i];
    }
    if (get_int(GL_GPU_DISJOINT_EXT)) { /* the times are meaningless: report none */
        for (int i = 0; i < g->query_count; i++) *g->query_dest[i] = 0.0;
        s->ms_total = 0.0;
        return;
    }
    double wall = now_ms() - g->t_start;
    /* A query longer than the frame's wall time is a driver's bad result (llvmpipe, demo with
     * moving meshes at 512 voxels: a G-buffer query of the machine's uptime, as if begun at
     * 0): such a slot gets the wall time the other slots leave, so the pass times still sum
     * to the frame's and no impossible time is reported. */
    double good = 0.0;
    int bad = 0;
    for (int i = 0; i < g->query_count; i++) {
        if (ms[i] > wall + 1.0) bad++;
        else good += ms[i];
    }
    if (bad) {
        double rest = wall > good ? (wall - good) / bad : 0.0;
        for (int i = 0; i < g->query_count; i++)
            if (ms[i] > wall + 1.0) ms[i] = rest;
        total = good + rest * bad;
    }
    for (int i = 0; i < g->query_count; i++) *g->query_dest[i] += ms[i];
    s->ms_total = wall > total ? wall : total;
    s->gpu_timers = 1;
}
