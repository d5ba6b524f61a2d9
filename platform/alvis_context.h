/* alvis platform: creating a GLES 3.1-capable context for the command line program and the
 * tests. The renderer (gles/alvis.h) never creates a context; apps with their own pass theirs.
 *
 * Backends: EGL surfaceless (EGL_MESA_platform_surfaceless, what headless Mesa offers), EGL
 * device (EGL_EXT_platform_device, what an NVIDIA server offers), and OSMesa (GL 4.5 core
 * with ARB_ES3_1_compatibility, so the same `#version 310 es` shaders run). OSMesa is not
 * linked: libOSMesa.so.8 is dlopened by the first OSMesa create, and since the program's gl*
 * calls go through libGLESv2 (glvnd), which reaches Mesa's dispatch only while a Mesa EGL
 * context is current, an OSMesa context also holds a surfaceless EGL context current beneath
 * it. OSMesa and EGL share one GL dispatch table in this process: pick one backend at start-up
 * and never switch (a second create of a different kind is refused with ALVIS_E_UNSUPPORTED).
 * Rendering goes to framebuffer objects: there is no default framebuffer. */
#ifndef ALVIS_CONTEXT_H
#define ALVIS_CONTEXT_H

#include <stddef.h>

#include "alvis_base.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum alvis_context_kind {
    ALVIS_CONTEXT_AUTO = 0,          /* device if it has a GPU-backed one, else surfaceless */
    ALVIS_CONTEXT_EGL_SURFACELESS,
    ALVIS_CONTEXT_EGL_DEVICE,
    ALVIS_CONTEXT_OSMESA,
    ALVIS_CONTEXT_EGL_PBUFFER,       /* surfaceless display with a pbuffer: a default framebuffer
                                        of pbuffer_w x pbuffer_h (alvis_context_create_pbuffer) */
    ALVIS_CONTEXT_EGL_WINDOW         /* an app's native window (alvis_context_create_window) */
} alvis_context_kind;

typedef struct alvis_context alvis_context;

/* Creates the context and makes it current on the calling thread. */
alvis_status alvis_context_create(alvis_context_kind kind, alvis_context **dest, char *err,
                                  size_t errlen);
/* EGL with a pbuffer surface of w x h as the default framebuffer (headless, but
 * alvis_renderer_render(r, 0, ...) then has a framebuffer 0 to present into). */
alvis_status alvis_context_create_pbuffer(int w, int h, alvis_context **dest, char *err,
                                          size_t errlen);
/* EGL on an app's native display and window (X11 Display* / Window, a Wayland wl_display /
 * wl_egl_window, a GBM device / surface: whatever the EGL implementation's default platform
 * takes), for apps that have a display; swap with alvis_context_swap. */
alvis_status alvis_context_create_window(void *native_display, void *native_window,
                                         alvis_context **dest, char *err, size_t errlen);
/* eglSwapBuffers for window contexts; no-op otherwise. */
void alvis_context_swap(alvis_context *c);
/* "EGL surfaceless: OpenGL ES 3.2 Mesa 22.3.6 (llvmpipe ...)" */
const char *alvis_context_describe(const alvis_context *c);
alvis_context_kind alvis_context_get_kind(const alvis_context *c);
void alvis_context_destroy(alvis_context *c);
/* Parses "auto", "egl", "surfaceless", "device", "osmesa"; -1 if unknown. */
int alvis_context_kind_parse(const char *name);

#ifdef __cplusplus
}
#endif
#endif
