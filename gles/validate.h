/* alvis gles: what the public API checks before the renderer runs (private to gles/).
 *
 * Two halves:
 *   gles/validate.c (no GL): every alvis_renderer_desc field against its range, the filter
 *     mode, the calling thread's last error message and the registry of live renderers
 *     (double destroy, use after destroy). A test links it without a GL context.
 *   gles/api.c (GL): the public entry points. Each one checks the renderer, the current
 *     context and the app's pending GL errors (set aside and raised again, see alvis.h),
 *     then calls the implementation named alvis_gles__<call> (renderer.c, scene.c, frame.c,
 *     pass_present.c).
 * The implementations keep their old bodies; only their names changed, so the checks sit in
 * one place whatever file a pass lives in. */
#ifndef ALVIS_GLES_VALIDATE_H
#define ALVIS_GLES_VALIDATE_H

#include <stddef.h>
#include <stdint.h>

#include "alvis.h"

/* Limits of the desc fields (0 means the preset's value everywhere). The same as the CPU
 * path's (core/render_cpu.c) and the command line's. */
#define ALVIS_GLES_VPLS_MAX 65536
#ifndef ALVIS_GLES_REFINE_MAX
#define ALVIS_GLES_REFINE_MAX 32 /* as gles/renderer_internal.h */
#endif

/* ---- GL-free (validate.c) ---- */

/* ALVIS_OK, or ALVIS_E_ARGUMENT and "gles: desc.FIELD ..." in msg for the first bad field. */
alvis_status alvis_gles__validate_desc(const alvis_renderer_desc *d, char *msg, size_t cap);
/* The filter mode a (valid) desc asks for: desc.filter, or the deprecated flags. */
alvis_filter_mode alvis_gles__desc_filter(const alvis_renderer_desc *d);
/* Applies the desc's filter mode to resolved params (alvis_desc_params calls it). */
void alvis_gles__apply_filter(const alvis_renderer_desc *d, alvis_render_params *p);

/* The calling thread's last failure message (alvis_renderer_last_error(NULL)). */
void alvis_gles__set_thread_error(const char *msg);
const char *alvis_gles__thread_error(void);

/* Live renderers: add at create, remove at destroy. alvis_gles__live never reads *r, so a
 * destroyed pointer is recognised without touching freed memory. */
int alvis_gles__register(const alvis_renderer *r);
void alvis_gles__unregister(const alvis_renderer *r);
int alvis_gles__live(const alvis_renderer *r);

/* ---- per-renderer state of the checks (a field of struct alvis_renderer) ---- */
#define ALVIS_GLES_TIMER_SLOTS 16
typedef struct alvis_gles_guard {
    void *egl_context;    /* eglGetCurrentContext() at create (NULL: not EGL or no libEGL) */
    void *osmesa_context; /* OSMesaGetCurrentContext() at create */
    int target_srgb;      /* this frame's target encodes sRGB itself: present writes linear */
    int srgb_write_control; /* GL_EXT_sRGB_write_control: GL_FRAMEBUFFER_SRGB_EXT can be off */
    /* profiling (ALVIS_FLAG_PROFILE) with GL_EXT_disjoint_timer_query: one GL_TIME_ELAPSED
     * query per pass, read at the end of the frame */
    int timer_queries;    /* the extension is there */
    int timing_gpu;       /* this frame uses them */
    unsigned int query[ALVIS_GLES_TIMER_SLOTS];
    double *query_dest[ALVIS_GLES_TIMER_SLOTS];
    int query_count, query_open;
    double t_start;       /* CPU clock at timing_begin (ms) */
} alvis_gles_guard;

/* ---- the implementations the public calls wrap (renderer.c, scene.c, frame.c, pass_present.c) ---- */
alvis_status alvis_gles__create(const alvis_renderer_desc *desc, alvis_renderer **dest);
void alvis_gles__destroy(alvis_renderer *r);
alvis_status alvis_gles__set_scene(alvis_renderer *r, const alvis_scene *scene);
alvis_status alvis_gles__set_mesh_transform(alvis_renderer *r, uint32_t mesh,
                                            const float transform[16]);
alvis_status alvis_gles__set_camera(alvis_renderer *r, const alvis_camera *camera);
alvis_status alvis_gles__set_light_pixels(alvis_renderer *r, uint32_t light, const float *rgb,
                                          int width, int height);
alvis_status alvis_gles__set_light_texture(alvis_renderer *r, uint32_t light,
                                           unsigned int texture, int width, int height,
                                           alvis_texture_encoding encoding);
alvis_status alvis_gles__set_material_light_pixels(alvis_renderer *r, uint32_t material,
                                                   const float *rgb, int width, int height);
alvis_status alvis_gles__set_material_light_texture(alvis_renderer *r, uint32_t material,
                                                    unsigned int texture, int width, int height,
                                                    alvis_texture_encoding encoding);
alvis_status alvis_gles__render(alvis_renderer *r, unsigned int framebuffer, int x, int y,
                                int width, int height, alvis_frame_stats *stats);
alvis_status alvis_gles__read_linear(alvis_renderer *r, float *rgb_dest);
uint64_t alvis_gles__gpu_bytes(const alvis_renderer *r);

/* ---- pass timing (api.c), called by the frame between passes ----
 * Adds the time since the previous mark to *dest: with GPU timer queries it is filled in by
 * alvis_gles__timing_end (no stall between passes), else glFinish-bracketed CPU time. *t is
 * the CPU clock of the previous mark (ms). timing 0: nothing. */
void alvis_gles__timing_begin(alvis_renderer *r, int timing, double *t);
void alvis_gles__mark(alvis_renderer *r, int timing, double *t, double *dest);
/* Waits for the frame's queries and adds their times to the marks' dests; sets
 * stats->gpu_timers, and with GPU times stats->ms_total (the call's wall time up to the GPU
 * finishing it: CPU work such as VPL selection and classification included). */
void alvis_gles__timing_end(alvis_renderer *r, int timing, alvis_frame_stats *stats);

#endif
