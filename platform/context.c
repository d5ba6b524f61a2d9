/* alvis platform: EGL (surfaceless, device) and OSMesa contexts. See alvis_context.h. */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <GLES3/gl31.h>

#include "alvis_context.h"

struct alvis_context {
    alvis_context_kind kind;
    EGLDisplay display;
    EGLContext egl;
    EGLSurface surface;
    OSMesaContext osmesa;
    unsigned char osmesa_buffer[4 * 4 * 4];
    char describe[256];
};

/* OSMesa is loaded only when an OSMesa context is asked for: linked, its ~1300 exported gl*
 * symbols would come first in every program's symbol lookup, and on a vendor's GLES driver the
 * app's GL calls could bind to OSMesa. Loaded once, never unloaded (Mesa does not unload
 * cleanly). */
typedef OSMesaContext (*osmesa_create_fn)(const int *attribs, OSMesaContext share);
typedef GLboolean (*osmesa_make_current_fn)(OSMesaContext, void *, GLenum, GLsizei, GLsizei);
typedef void (*osmesa_destroy_fn)(OSMesaContext);
typedef const GLubyte *(*osmesa_get_string_fn)(GLenum);
static struct {
    void *lib;
    osmesa_create_fn create;
    osmesa_make_current_fn make_current;
    osmesa_destroy_fn destroy;
    osmesa_get_string_fn get_string; /* OSMesa's own glGetString, not the linked libGLESv2's */
} osm;

/* dlsym's object pointer to a function pointer without the cast ISO C leaves undefined */
static int osmesa_sym(const char *name, void *fn_dest, size_t fn_size) {
    void *p = dlsym(osm.lib, name);
    if (p) memcpy(fn_dest, &p, fn_size);
    return p != NULL;
}

static alvis_status osmesa_load(char *err, size_t errlen) {
    static const char *const names[] = {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"};
    if (osm.lib) return ALVIS_OK;
    for (size_t i = 0; i < sizeof names / sizeof names[0] && !osm.lib; i++)
        osm.lib = dlopen(names[i], RTLD_NOW | RTLD_LOCAL);
    if (!osm.lib) {
        snprintf(err, errlen, "OSMesa: cannot load libOSMesa.so.8: %s", dlerror());
        return ALVIS_E_UNSUPPORTED;
    }
    if (!osmesa_sym("OSMesaCreateContextAttribs", &osm.create, sizeof osm.create) ||
        !osmesa_sym("OSMesaMakeCurrent", &osm.make_current, sizeof osm.make_current) ||
        !osmesa_sym("OSMesaDestroyContext", &osm.destroy, sizeof osm.destroy) ||
        !osmesa_sym("glGetString", &osm.get_string, sizeof osm.get_string)) {
        snprintf(err, errlen, "OSMesa: libOSMesa lacks OSMesaCreateContextAttribs");
        dlclose(osm.lib);
        memset(&osm, 0, sizeof osm);
        return ALVIS_E_UNSUPPORTED;
    }
    return ALVIS_OK;
}

/* One backend per process (shared GL dispatch): the first kind created wins. */
static alvis_context_kind process_kind = ALVIS_CONTEXT_AUTO;

static int has_extension(const char *list, const char *name) {
    size_t n = strlen(name);
    for (const char *p = list; p && (p = strstr(p, name)) != NULL; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return 1;
    return 0;
}

/* surface: 0 none (surfaceless), 1 pbuffer of pw x ph, 2 window `win` */
static alvis_status egl_context_surface(alvis_context *c, EGLDisplay d, int surface, int pw,
                                        int ph, void *win, char *err, size_t errlen);

static alvis_status egl_context(alvis_context *c, EGLDisplay d, char *err, size_t errlen) {
    return egl_context_surface(c, d, 0, 0, 0, NULL, err, errlen);
}

static alvis_status egl_context_surface(alvis_context *c, EGLDisplay d, int surface, int pw,
                                        int ph, void *win, char *err, size_t errlen) {
    EGLint major, minor;
    if (!eglInitialize(d, &major, &minor)) {
        snprintf(err, errlen, "EGL: eglInitialize failed (0x%x)", (unsigned)eglGetError());
        return ALVIS_E_GL;
    }
    c->display = d;
    if (!eglBindAPI(EGL_OPENGL_ES_API)) {
        snprintf(err, errlen, "EGL: no OpenGL ES API");
        return ALVIS_E_UNSUPPORTED;
    }
    const EGLint cfg_attr[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE,
                               surface == 2 ? EGL_WINDOW_BIT : EGL_PBUFFER_BIT,
                               EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
    EGLConfig cfg = NULL;
    EGLint n = 0;
    const char *exts = eglQueryString(d, EGL_EXTENSIONS);
    if (!eglChooseConfig(d, cfg_attr, &cfg, 1, &n) || n < 1) {
        /* surfaceless displays may have no pbuffer configs: no-config contexts then */
        if (surface || !has_extension(exts, "EGL_KHR_no_config_context")) {
            snprintf(err, errlen, "EGL: no GLES 3 config");
            return ALVIS_E_UNSUPPORTED;
        }
        cfg = NULL;
    }
    const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 1,
                               EGL_NONE};
    c->egl = eglCreateContext(d, cfg, EGL_NO_CONTEXT, ctx_attr);
    if (c->egl == EGL_NO_CONTEXT) {
        snprintf(err, errlen, "EGL: cannot create a GLES 3.1 context (0x%x)",
                 (unsigned)eglGetError());
        return ALVIS_E_UNSUPPORTED;
    }
    c->surface = EGL_NO_SURFACE;
    if (surface == 1) {
        const EGLint pa[] = {EGL_WIDTH, pw, EGL_HEIGHT, ph, EGL_NONE};
        c->surface = eglCreatePbufferSurface(d, cfg, pa);
    } else if (surface == 2) {
        c->surface = eglCreateWindowSurface(d, cfg, (EGLNativeWindowType)(uintptr_t)win, NULL);
    }
    if (surface && c->surface == EGL_NO_SURFACE) {
        snprintf(err, errlen, "EGL: cannot create the %s surface (0x%x)",
                 surface == 1 ? "pbuffer" : "window", (unsigned)eglGetError());
        return ALVIS_E_UNSUPPORTED;
    }
    if (!eglMakeCurrent(d, c->surface, c->surface, c->egl)) {
        snprintf(err, errlen, "EGL: eglMakeCurrent without a surface failed (0x%x)",
                 (unsigned)eglGetError());
        return ALVIS_E_UNSUPPORTED;
    }
    return ALVIS_OK;
}

static alvis_status make_egl_device(alvis_context *c, int want_gpu, char *err, size_t errlen) {
    PFNEGLQUERYDEVICESEXTPROC query =
        (PFNEGLQUERYDEVICESEXTPROC)eglGetProcAddress("eglQueryDevicesEXT");
    PFNEGLQUERYDEVICESTRINGEXTPROC qstr =
        (PFNEGLQUERYDEVICESTRINGEXTPROC)eglGetProcAddress("eglQueryDeviceStringEXT");
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!query || !get_display) {
        snprintf(err, errlen, "EGL: EGL_EXT_platform_device is not available");
        return ALVIS_E_UNSUPPORTED;
    }
    EGLDeviceEXT devs[16];
    EGLint n = 0;
    if (!query(16, devs, &n) || n < 1) {
        snprintf(err, errlen, "EGL: no EGL devices");
        return ALVIS_E_UNSUPPORTED;
    }
    /* Prefer a device backed by real hardware (it has a DRM node or is not Mesa's software
     * device); fall back to the first. */
    int pick = 0;
    for (EGLint i = 0; i < n; i++) {
        const char *e = qstr ? qstr(devs[i], EGL_EXTENSIONS) : NULL;
        if (e && !has_extension(e, "EGL_MESA_device_software")) { pick = (int)i; break; }
        if (want_gpu && i == n - 1) {
            snprintf(err, errlen, "EGL: no hardware EGL device");
            return ALVIS_E_NOT_FOUND;
        }
    }
    EGLDisplay d = get_display(EGL_PLATFORM_DEVICE_EXT, devs[pick], NULL);
    if (d == EGL_NO_DISPLAY) {
        snprintf(err, errlen, "EGL: no display for the device");
        return ALVIS_E_UNSUPPORTED;
    }
    return egl_context(c, d, err, errlen);
}

static alvis_status make_egl_surfaceless(alvis_context *c, char *err, size_t errlen) {
    const char *client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!get_display || !has_extension(client, "EGL_MESA_platform_surfaceless")) {
        snprintf(err, errlen, "EGL: EGL_MESA_platform_surfaceless is not available");
        return ALVIS_E_UNSUPPORTED;
    }
    EGLDisplay d = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (d == EGL_NO_DISPLAY) {
        snprintf(err, errlen, "EGL: no surfaceless display");
        return ALVIS_E_UNSUPPORTED;
    }
    return egl_context(c, d, err, errlen);
}

/* Whether the program's gl* calls (libGLESv2) reach the current OSMesa context. */
static int gl_reaches_osmesa(void) {
    const char *mine = (const char *)glGetString(GL_VERSION);
    const char *its = (const char *)osm.get_string(GL_VERSION);
    return mine && its && !strcmp(mine, its);
}

static alvis_status make_osmesa(alvis_context *c, char *err, size_t errlen) {
    const int attr[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                        OSMESA_CONTEXT_MAJOR_VERSION, 4, OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    alvis_status st = osmesa_load(err, errlen);
    if (st != ALVIS_OK) return st;
    c->osmesa = osm.create(attr, NULL);
    if (!c->osmesa) {
        snprintf(err, errlen, "OSMesa: cannot create a GL 4.5 core context");
        return ALVIS_E_UNSUPPORTED;
    }
    if (!osm.make_current(c->osmesa, c->osmesa_buffer, GL_UNSIGNED_BYTE, 4, 4)) {
        snprintf(err, errlen, "OSMesa: make current failed");
        return ALVIS_E_UNSUPPORTED;
    }
    if (gl_reaches_osmesa()) return ALVIS_OK; /* a program that links OSMesa itself */
    /* libGLESv2 (glvnd) forwards to Mesa's GL dispatch only while a Mesa EGL context is
     * current, and OSMesa shares that dispatch: so a surfaceless (Mesa-only) EGL context made
     * current first, then OSMesa made current, routes every gl* call to the OSMesa context.
     * The EGL context only carries the routing; nothing renders through it. */
    st = make_egl_surfaceless(c, err, errlen);
    if (st != ALVIS_OK) {
        char why[200];
        snprintf(why, sizeof why, "%s", err);
        snprintf(err, errlen, "OSMesa: GL calls reach OSMesa only through Mesa's EGL: %s", why);
        return st;
    }
    if (!osm.make_current(c->osmesa, c->osmesa_buffer, GL_UNSIGNED_BYTE, 4, 4) ||
        !gl_reaches_osmesa()) {
        snprintf(err, errlen, "OSMesa: the program's GL calls do not reach the OSMesa context");
        return ALVIS_E_UNSUPPORTED;
    }
    return ALVIS_OK;
}

static const char *kind_name(alvis_context_kind k) {
    switch (k) {
    case ALVIS_CONTEXT_EGL_SURFACELESS: return "EGL surfaceless";
    case ALVIS_CONTEXT_EGL_DEVICE: return "EGL device";
    case ALVIS_CONTEXT_OSMESA: return "OSMesa";
    case ALVIS_CONTEXT_EGL_PBUFFER: return "EGL pbuffer";
    case ALVIS_CONTEXT_EGL_WINDOW: return "EGL window";
    default: return "auto";
    }
}

void alvis_context_destroy(alvis_context *c);

static alvis_status finish_create(alvis_context *c, alvis_context_kind kind, alvis_status st,
                                  alvis_context **dest, char *err, size_t errlen) {
    c->kind = kind;
    if (st != ALVIS_OK) {
        alvis_context_destroy(c);
        return st;
    }
    process_kind = kind;
    snprintf(c->describe, sizeof c->describe, "%s: %s (%s)", kind_name(kind),
             (const char *)glGetString(GL_VERSION), (const char *)glGetString(GL_RENDERER));
    if (errlen) err[0] = '\0';
    *dest = c;
    return ALVIS_OK;
}

alvis_status alvis_context_create(alvis_context_kind kind, alvis_context **dest, char *err,
                                  size_t errlen) {
    if (!dest) return ALVIS_E_ARGUMENT;
    *dest = NULL;
    if (!err || !errlen) {
        static char sink[8];
        err = sink;
        errlen = sizeof sink;
    }
    err[0] = '\0';
    alvis_context *c = calloc(1, sizeof *c);
    if (!c) return ALVIS_E_NO_MEMORY;
    alvis_status st;
    if (process_kind != ALVIS_CONTEXT_AUTO && kind != ALVIS_CONTEXT_AUTO &&
        (kind == ALVIS_CONTEXT_OSMESA) != (process_kind == ALVIS_CONTEXT_OSMESA)) {
        snprintf(err, errlen, "%s: this process already uses %s (one GL backend per process)",
                 kind_name(kind), kind_name(process_kind));
        free(c);
        return ALVIS_E_UNSUPPORTED;
    }
    if (kind == ALVIS_CONTEXT_AUTO && process_kind == ALVIS_CONTEXT_OSMESA)
        kind = ALVIS_CONTEXT_OSMESA;
    switch (kind) {
    case ALVIS_CONTEXT_EGL_SURFACELESS: st = make_egl_surfaceless(c, err, errlen); break;
    case ALVIS_CONTEXT_EGL_DEVICE: st = make_egl_device(c, 0, err, errlen); break;
    case ALVIS_CONTEXT_OSMESA: st = make_osmesa(c, err, errlen); break;
    default:
        kind = ALVIS_CONTEXT_EGL_DEVICE;
        st = make_egl_device(c, 1, err, errlen);
        if (st != ALVIS_OK) {
            if (c->display != EGL_NO_DISPLAY && c->display) eglTerminate(c->display);
            memset(c, 0, sizeof *c);
            kind = ALVIS_CONTEXT_EGL_SURFACELESS;
            st = make_egl_surfaceless(c, err, errlen);
        }
        break;
    }
    return finish_create(c, kind, st, dest, err, errlen);
}

const char *alvis_context_describe(const alvis_context *c) { return c ? c->describe : ""; }
alvis_context_kind alvis_context_get_kind(const alvis_context *c) {
    return c ? c->kind : ALVIS_CONTEXT_AUTO;
}

void alvis_context_destroy(alvis_context *c) {
    if (!c) return;
    if (c->osmesa) {
        osm.make_current(NULL, NULL, 0, 0, 0);
        osm.destroy(c->osmesa);
    }
    if (c->display) {
        eglMakeCurrent(c->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (c->surface) eglDestroySurface(c->display, c->surface);
        if (c->egl) eglDestroyContext(c->display, c->egl);
        eglTerminate(c->display);
    }
    free(c);
}


/* The shared start of the EGL surface variants: one backend per process, a fresh context. */
static alvis_status egl_surface_begin(const char *what, alvis_context **c, char *err,
                                      size_t errlen) {
    if (process_kind == ALVIS_CONTEXT_OSMESA) {
        snprintf(err, errlen, "EGL %s: this process already uses OSMesa", what);
        return ALVIS_E_UNSUPPORTED;
    }
    *c = calloc(1, sizeof **c);
    return *c ? ALVIS_OK : ALVIS_E_NO_MEMORY;
}

alvis_status alvis_context_create_pbuffer(int w, int h, alvis_context **dest, char *err,
                                          size_t errlen) {
    static char sink[8];
    alvis_context *c;
    if (!dest || w < 1 || h < 1) return ALVIS_E_ARGUMENT;
    *dest = NULL;
    if (!err || !errlen) { err = sink; errlen = sizeof sink; }
    alvis_status st = egl_surface_begin("pbuffer", &c, err, errlen);
    if (st != ALVIS_OK) return st;
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    EGLDisplay d = get_display ? get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL)
                               : EGL_NO_DISPLAY;
    st = ALVIS_E_UNSUPPORTED;
    if (d == EGL_NO_DISPLAY) snprintf(err, errlen, "EGL: no surfaceless display for a pbuffer");
    else st = egl_context_surface(c, d, 1, w, h, NULL, err, errlen);
    return finish_create(c, ALVIS_CONTEXT_EGL_PBUFFER, st, dest, err, errlen);
}

alvis_status alvis_context_create_window(void *native_display, void *native_window,
                                         alvis_context **dest, char *err, size_t errlen) {
    static char sink[8];
    alvis_context *c;
    if (!dest || !native_window) return ALVIS_E_ARGUMENT;
    *dest = NULL;
    if (!err || !errlen) { err = sink; errlen = sizeof sink; }
    alvis_status st = egl_surface_begin("window", &c, err, errlen);
    if (st != ALVIS_OK) return st;
    EGLDisplay d = eglGetDisplay((EGLNativeDisplayType)native_display);
    st = ALVIS_E_UNSUPPORTED;
    if (d == EGL_NO_DISPLAY) snprintf(err, errlen, "EGL: no display for the native display");
    else st = egl_context_surface(c, d, 2, 0, 0, native_window, err, errlen);
    return finish_create(c, ALVIS_CONTEXT_EGL_WINDOW, st, dest, err, errlen);
}

void alvis_context_swap(alvis_context *c) {
    if (c && c->display && c->surface) eglSwapBuffers(c->display, c->surface);
}

int alvis_context_kind_parse(const char *name) {
    if (!name) return -1;
    if (!strcmp(name, "auto") || !strcmp(name, "gles")) return ALVIS_CONTEXT_AUTO;
    if (!strcmp(name, "egl") || !strcmp(name, "surfaceless")) return ALVIS_CONTEXT_EGL_SURFACELESS;
    if (!strcmp(name, "device")) return ALVIS_CONTEXT_EGL_DEVICE;
    if (!strcmp(name, "osmesa")) return ALVIS_CONTEXT_OSMESA;
    return -1;
}
