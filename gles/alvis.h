/* alvis: the public embedding API. Renders direct light from textured (video) area lights
 * with soft shadows into the caller's framebuffer, on the caller's *current* OpenGL ES 3.1
 * context (or desktop GL 4.5 with ARB_ES3_1_compatibility). The library never creates a
 * context and never prints: errors come back as alvis_status plus a message
 * (alvis_renderer_last_error) and, optionally, through a log callback.
 *
 * Typical use (a kiosk app with a video texture):
 *     alvis_renderer_desc d = {0};            // 0 = default everywhere
 *     alvis_renderer *r;
 *     if (alvis_renderer_create(&d, &r) != ALVIS_OK)   // r is NULL then
 *         fail(alvis_renderer_last_error(NULL));
 *     alvis_renderer_set_scene(r, &scene);    // a core scene (alvis_scene_import fills one)
 *     per frame:
 *         alvis_renderer_set_light_texture(r, 0, video_tex, w, h, ALVIS_TEXTURE_SRGB);
 *         alvis_renderer_render(r, fbo, 0, 0, width, height, &stats);
 *     alvis_renderer_destroy(r);
 *
 * Contract of every call (what the library checks, and what it cannot):
 * - Context. The GL context current at create is the renderer's: every later call, destroy
 *   included, must find it current, on the thread that created the renderer. A call that
 *   finds no context current returns ALVIS_E_GL and does nothing. Where the process has EGL
 *   or OSMesa (looked up at run time with dlsym: libalvis links no EGL), a call that finds
 *   *another* context current returns ALVIS_E_GL and does nothing too: its GL objects would
 *   be the other context's (a destroy there would delete the app's own textures).
 * - The app's GL errors. GL has one error flag per kind and no way to set one, so alvis sets
 *   aside what the app left pending, checks only its own calls, and raises the app's errors
 *   again before returning (with a side-effect-free call of the same kind: glEnable(0) for
 *   GL_INVALID_ENUM, glLineWidth(-1) for GL_INVALID_VALUE, glEndQuery of an idle target for
 *   GL_INVALID_OPERATION, a glClear of an empty framebuffer for
 *   GL_INVALID_FRAMEBUFFER_OPERATION). So glGetError after a call returns what it would have
 *   returned before it, and an ALVIS_E_GL status is always alvis's own error. The exception:
 *   GL_OUT_OF_MEMORY, GL_CONTEXT_LOST and unknown codes cannot be raised again, and leave the
 *   context state undefined; a call that finds one pending consumes it, does nothing and
 *   returns ALVIS_E_GL with a message naming it.
 * - Renderer pointers. NULL is refused (ALVIS_E_ARGUMENT; destroy(NULL) is a no-op). Using a
 *   destroyed renderer is undefined behaviour in C; alvis keeps a registry of live renderers
 *   and refuses (ALVIS_E_ARGUMENT, without reading the pointer) a destroyed one, a second
 *   destroy included, unless a new renderer has since been given the same address.
 * Calls on different renderers, each on its own thread and context, are independent. Compiles
 * as C99 and as C++. */
#ifndef ALVIS_H
#define ALVIS_H

#include <stddef.h>
#include <stdint.h>

#include "alvis_base.h"
#include "alvis_render.h" /* alvis_quality and the presets, shared with the CPU renderer */

#ifdef __cplusplus
extern "C" {
#endif

typedef struct alvis_renderer alvis_renderer;

/* desc.targets: the formats of the renderer's float render targets (see alvis_memory_plan) */
typedef enum alvis_targets {
    ALVIS_TARGETS_AUTO = 0, /* RGBA16F where the driver renders it, else RGBA32F (issue 18:
                               the error is the same within 1.02x, half the bytes) */
    ALVIS_TARGETS_FLOAT,    /* RGBA32F (EXT_color_buffer_float + EXT_float_blend, or 3.2) */
    ALVIS_TARGETS_HALF      /* RGBA16F (EXT_color_buffer_half_float or color_buffer_float) */
} alvis_targets;

typedef enum alvis_voxelizer {
    ALVIS_VOXELIZER_AUTO = 0, /* fragment-stage SSBO atomics when the driver has them */
    ALVIS_VOXELIZER_FRAGMENT,
    ALVIS_VOXELIZER_COMPUTE
} alvis_voxelizer;

/* desc.flags */
#define ALVIS_FLAG_NO_SHADOWS 0x1u   /* visibility off ("unshadowed") */
#define ALVIS_FLAG_NO_COARSE 0x2u    /* fine march for every pair (no coarse classes) */
#define ALVIS_FLAG_NO_FILTER 0x4u    /* deprecated: desc.filter = ALVIS_FILTER_NONE */
#define ALVIS_FLAG_NO_NEAR_FIELD 0x8u /* point-VPL term everywhere (unbounded near the light) */
#define ALVIS_FLAG_LINEAR_OUTPUT 0x10u /* write linear radiance instead of sRGB to the target */
#define ALVIS_FLAG_NO_SKIP 0x20u     /* recompute everything every frame (for tests) */
#define ALVIS_FLAG_VPL_CENTROID 0x80u /* VPLs at the power centroid of adaptively split strata
                                        instead of fixed stratum centres. By default (fixed)
                                        visibility does not depend on the video, and is cached
                                        per pixel while geometry, camera and VPL positions stay
                                        (needs <= 32 VPLs per subset): frames then skip all
                                        marching. */
#define ALVIS_FLAG_NO_RATIO 0x40u    /* deprecated: desc.filter = ALVIS_FILTER_PAPER */
#define ALVIS_FLAG_RATIO 0x100u      /* deprecated: desc.filter = ALVIS_FILTER_RATIO */
#define ALVIS_FLAG_PROFILE 0x200u    /* per-pass times in alvis_frame_stats (see there); without
                                        it render() adds no glFinish and no timer query */
/* Evaluate F at the pixels where it cannot be interpolated inside the filter pass (the path a
 * driver without fragment storage buffers takes) instead of listing them for a compute pass;
 * the same image (one merged-VPL chunk; with more the list is kept). */
#define ALVIS_FLAG_F_IN_FILTER 0x2000u
/* Interpolate F between its even-pixel samples under the stricter test of before (a sample's
 * filter weight above 0.99 instead of 0.9: 1.24x the pixels where F is evaluated on the demo;
 * alvis_render_params.f_interp_strict), to measure the cheaper default against it. */
#define ALVIS_FLAG_F_STRICT 0x4000u
#define ALVIS_FLAG_NO_INCREMENTAL 0x1000u /* march every pair again when meshes moved (by default,
                                        with camera and VPL positions held, only the pairs whose
                                        segment passes where the moved meshes were or are) */
/* The deprecated filter flags are refused (ALVIS_E_ARGUMENT) in contradictory pairs (RATIO with
 * NO_RATIO or NO_FILTER) and together with a desc.filter other than ALVIS_FILTER_DEFAULT.
 * Unknown flag bits are refused. */
#define ALVIS_FLAG_FINE_MARCH 0x400u /* march the fine voxel grid alone, without the occupancy
                                        levels (the same visibility; for tests and timing) */
#define ALVIS_FLAG_HIER_MARCH 0x800u /* march over the occupancy levels at any grid resolution
                                        (by default only from ALVIS_GLES_LEVELS_MIN_RES voxels,
                                        where it is faster on llvmpipe) */
/* Keep the visibility cache's geometric factors per pixel (4 bytes a subset VPL: 64 B a pixel
 * at default) instead of computing them again from the VPL records in the frames that reuse
 * the visibility bits (the default since issue 18: the same image, no per-pixel factors). */
#define ALVIS_FLAG_KEEP_FACTORS 0x8000u
/* The voxelizer's surface rule (alvis_voxel_grid.thin; the preset's when neither is set, both
 * together are refused): THIN marks the cells whose inner diamond a triangle touches
 * (6-separating: leak-free for the march, occluders not fattened), CONSERVATIVE every cell a
 * triangle touches (up to sqrt(3) cells thick for a slanted plane: shadows too dark). */
#define ALVIS_FLAG_VOXEL_THIN 0x10000u
#define ALVIS_FLAG_VOXEL_CONSERVATIVE 0x20000u
/* Voxelize closed meshes at their surface, as before the inset (every preset voxelizes them
 * ALVIS_VOXEL_INSET_CELLS inside it, less when thinner than a cell, core/alvis_voxel.h:
 * shadows no bigger than the occluder), to measure the inset against. */
#define ALVIS_FLAG_NO_INSET 0x40000u

/* What combines the interleaved subsets (see alvis_render.h). */
typedef enum alvis_filter_mode {
    ALVIS_FILTER_DEFAULT = 0, /* the preset's: PAPER for fast, RATIO for default and high */
    ALVIS_FILTER_PAPER,       /* the paper's geometry-aware filter of the shadowed sums */
    ALVIS_FILTER_RATIO,       /* the ratio estimator: E = F * sum w S / sum w U */
    ALVIS_FILTER_NONE         /* the interleaved result unfiltered (a tile pattern) */
} alvis_filter_mode;

/* Zero-initialise, set what you need; 0 means the quality preset's value. create checks every
 * field and refuses the first one out of range with ALVIS_E_ARGUMENT and a message naming it
 * ("gles: desc.tile_w 9 outside 1..8"); the ranges are the CPU renderer's and the CLI's. */
typedef struct alvis_renderer_desc {
    alvis_quality quality; /* ALVIS_QUALITY_DEFAULT, _FAST or _HIGH */
    int vpls;          /* VPL budget, shared by all lights by power: 1..65536 */
    int tile_w, tile_h; /* interleave tile, 1..8 each; 1x1 = every VPL at every pixel */
    int voxel_res;     /* voxels along the scene's longest axis: 32..512 */
    int coarse_factor; /* fine voxels per coarse cell per axis: 2, 4 or 8 */
    alvis_voxelizer voxelizer;
    unsigned flags;    /* ALVIS_FLAG_* */
    void (*log)(void *user, const char *line);
    void *log_user;
    /* Progressive refinement (0 or 1: off, every frame at full quality). K >= 2: a frame whose
     * camera, geometry or VPL positions changed marches only every K-th VPL of each pixel's
     * subset (the others' visibility estimated from those); each following frame marches the
     * next 1/K and reads the earlier ones from the visibility cache, so K frames after the
     * last change the image equals the full-quality one bit for bit. A playing video does not
     * restart it (fixed VPL positions; needs the visibility cache). 0..32. */
    int refine_steps;
    alvis_filter_mode filter;
    /* ---- GPU memory and target formats (alvis_renderer_plan_bytes) ---- */
    /* Most bytes the renderer may hold on the GPU (alvis_renderer_gpu_bytes; 0: no limit).
     * Over it, render() drops the optional caches (the F samples' factors, then the
     * incremental re-march's copies, then the rest of the visibility cache, then the F list:
     * the image stays the same, frames cost more; alvis_memory_plan.dropped says which); if
     * the rest still does not fit it returns ALVIS_E_LIMIT before allocating anything of the
     * size. */
    uint64_t gpu_budget;
    alvis_targets targets;
    /* Multiresolution gather (Nichols, Shopf and Wyman 2009; core/multires.c is the
     * specification, gles/pass_multires.c the port): levels above the pixels, 0..4 (0: off,
     * today's per-pixel gather). Flat image regions are gathered at the coarsest level whose
     * footprint has no depth or normal edge and upsampled geometry-aware; those frames march
     * every VPL (no visibility cache or refinement). multires_debug 1: the output shows each
     * surface pixel's level as grey (level + 1) / (multires + 1). */
    int multires, multires_debug;
} alvis_renderer_desc;

/* Per-frame counts, and with ALVIS_FLAG_PROFILE the time of each pass in milliseconds:
 * - where the driver has GL_EXT_disjoint_timer_query (and the app runs no GL_TIME_ELAPSED
 *   query of its own): one GL_TIME_ELAPSED query per pass, GPU-timeline time from the pass's
 *   start to its end; render waits for the results once, at its end; ms_total is the call's
 *   wall time; gpu_timers 1 (a disjoint frame reports 0 everywhere);
 * - else CPU time with a glFinish after every pass (gpu_timers 0).
 * Without the flag every ms_ field is 0 and render() adds no glFinish: asking for the counts
 * costs nothing. */
typedef struct alvis_frame_stats {
    double ms_light;     /* light content: upload/downsample, readback, VPL selection */
    double ms_voxelize;  /* voxel grid (0 when skipped: static geometry) */
    double ms_coarse;    /* coarse grid and classification */
    double ms_gbuffer;
    double ms_gather;
    double ms_filter;    /* filter + composite + output */
    double ms_total;
    int gpu_timers;      /* 1 when the times come from timer queries */
    uint32_t vpls;       /* VPLs used this frame (all lights) */
    uint32_t strata_skipped; /* dark strata that emitted no VPL */
    int voxelized;       /* 1 if the voxel grid was rebuilt this frame */
    uint32_t triangles_voxelized; /* of the rebuild: all occluders, or only the dynamic
                                     meshes' when the static ones' voxels were kept */
    int classified;      /* 1 if this frame started the coarse classification (a worker
                          * builds it; a later frame uploads it; NO_SKIP waits for it) */
    int classify_deferred; /* 1 if the gather marched without classes: this geometry has not
                              been marched often enough yet for them to pay (moving geometry,
                              a first frame) */
    int vpls_reselected; /* 1 if the VPLs were reselected (light content changed) */
    int frame_reused;    /* 1 if nothing changed and the previous frame was returned */
    int vis_cached;      /* 1 if visibility came from the cache (no marching this frame) */
    int gbuffer_reused;  /* 1 if camera and geometry held: only the lights' pixels redrawn */
    int refine_done, refine_steps; /* progressive: steps of visibility this frame holds, of
                                      refine_steps (equal: full quality); 1, 1 without */
    double coarse_unoccluded_fraction; /* of classified (cell, cluster) pairs */
    int voxel_res[3];
    unsigned memory_dropped; /* ALVIS_MEMORY_DROPPED_* bits: caches left out for desc.gpu_budget */
    /* incremental re-march (camera and VPL positions held, meshes moved): 1 if only the
     * (pixel, VPL) pairs through the boxes the moved meshes swept were marched; the pairs
     * marched (of pairs_total: contributing pairs of gathered pixels; counted with
     * ALVIS_FLAG_PROFILE only, as reading them waits for the gather) and the swept boxes */
    int vis_incremental;
    uint32_t swept_boxes;
    uint64_t pairs_remarched, pairs_total;
    /* with ALVIS_FLAG_PROFILE (reading it waits for the filter): the pixels whose F the
     * fallback list evaluated (0 when F was evaluated in the filter or not needed) */
    uint32_t f_listed;
    /* desc.multires > 0: the surface pixels whose value came from level 0..4 (the CPU's
     * alvis_render_stats.mres_pixels; reading them waits for the frame's level pass) */
    uint32_t mres_pixels[5];
} alvis_frame_stats;

typedef enum alvis_texture_encoding {
    ALVIS_TEXTURE_LINEAR = 0, /* texel values are linear radiance factors */
    ALVIS_TEXTURE_SRGB        /* texel values are sRGB-encoded (decoded in the shaders) */
} alvis_texture_encoding;

/* Checks the desc (see alvis_renderer_desc), that a context is current and that it has what
 * alvis needs (OpenGL ES 3.1, GL_EXT_color_buffer_float for RGBA32F targets, GL_EXT_float_blend,
 * a 64 KB uniform block, 5 shader storage blocks in fragment shaders: ALVIS_E_UNSUPPORTED with
 * the missing extension or limit named), then builds the programs. On any failure *dest is
 * NULL and alvis_renderer_last_error(NULL) says why. desc NULL = all defaults. */
alvis_status alvis_renderer_create(const alvis_renderer_desc *desc, alvis_renderer **dest);
/* The method parameters a desc stands for (its preset with the desc's fields and flags on
 * top), width x height: what the core CPU renderer needs to render the same image
 * (alvis_cpu_render_mt). No GL; desc NULL = all defaults. */
void alvis_desc_params(const alvis_renderer_desc *desc, int width, int height,
                       alvis_render_params *dest);
/* Deletes the renderer's GL objects (in its context, which must be current: else
 * ALVIS_E_GL and nothing is freed, so destroy can be called again with the context current)
 * and frees it. NULL: ALVIS_OK, nothing done. A renderer already destroyed: ALVIS_E_ARGUMENT
 * (see the contract above). Destroy renderers before their context. */
alvis_status alvis_renderer_destroy(alvis_renderer *r);
/* Message of r's last failure (one line; empty if none). r NULL: the calling thread's last
 * failure message of any call (thread-local; the only one a failed create leaves). */
const char *alvis_renderer_last_error(const alvis_renderer *r);

/* Uploads the scene's geometry, materials, textures and lights (copied; the scene may be
 * freed afterwards). Replaces any previous scene. Meshes with `dynamic` set are expected to
 * move; the others are voxelized once. */
alvis_status alvis_renderer_set_scene(alvis_renderer *r, const alvis_scene *scene);
/* Moves a mesh: `transform` (column-major 4x4) is applied on top of the imported world
 * positions. Marks the voxel grid dirty. An emissive mesh moves its light with it (the
 * imported rectangle under the transform; its VPLs and the visibility cache follow). */
alvis_status alvis_renderer_set_mesh_transform(alvis_renderer *r, uint32_t mesh,
                                               const float transform[16]);
alvis_status alvis_renderer_set_camera(alvis_renderer *r, const alvis_camera *camera);
/* Light content from CPU pixels: linear RGB floats, row 0 = uv v 0 (top). */
alvis_status alvis_renderer_set_light_pixels(alvis_renderer *r, uint32_t light,
                                             const float *rgb, int width, int height);
/* Light content from the app's own GL_TEXTURE_2D (e.g. a video decoder's). The texture is
 * read every frame this is called; call it again (with the same name) when its content
 * changed. Texture name 0 returns to the scene's own light image. */
alvis_status alvis_renderer_set_light_texture(alvis_renderer *r, uint32_t light,
                                              unsigned int texture, int width, int height,
                                              alvis_texture_encoding encoding);
/* Renders one frame into `framebuffer` (0 = the default one) at the viewport (x, y, w, h).
 * stats may be NULL. A framebuffer name that is no framebuffer object, or an incomplete one:
 * ALVIS_E_ARGUMENT before anything is drawn. Framebuffer 0 without a default framebuffer (a
 * surfaceless context) renders offscreen only (read it with alvis_renderer_read_linear). The
 * output is sRGB-encoded (ALVIS_FLAG_LINEAR_OUTPUT: linear) unless the target's draw buffer
 * is an sRGB attachment (GL_FRAMEBUFFER_ATTACHMENT_COLOR_ENCODING GL_SRGB, with
 * GL_FRAMEBUFFER_SRGB_EXT on where GL_EXT_sRGB_write_control has it): GL encodes there, so
 * linear values are written and the stored texels are encoded once. GL state: whatever the app left of scissor, blend, depth, stencil, cull,
 * polygon offset, rasterizer discard, sample coverage and the write masks is reset first, and
 * render() returns with those disabled (write masks all on); it also changes the bound
 * framebuffer, program, vertex array, buffers, textures, image unit 0 and the viewport. */
alvis_status alvis_renderer_render(alvis_renderer *r, unsigned int framebuffer, int x, int y,
                                   int width, int height, alvis_frame_stats *stats);
/* The last rendered frame's linear radiance, width * height * 3 floats, row 0 top, into
 * rgb_dest of `capacity` floats: fewer than width * height * 3 is ALVIS_E_CAPACITY and
 * nothing is written. */
alvis_status alvis_renderer_read_linear(alvis_renderer *r, float *rgb_dest, size_t capacity);
/* GPU memory held by the renderer's buffers and textures, in bytes (an estimate from sizes). */
uint64_t alvis_renderer_gpu_bytes(const alvis_renderer *r);

/* ---- the memory plan: what the renderer allocates for a size (GL-free, gles/memplan.c) ---- */
typedef enum alvis_memory_item_id {
    ALVIS_MEMORY_GBUFFER = 0, /* position + normal, colour + distance (two integer targets) */
    ALVIS_MEMORY_DEPTH,       /* depth + stencil */
    ALVIS_MEMORY_GATHER,      /* S and U, the gather's shadowed and unshadowed sums */
    ALVIS_MEMORY_VIS_BITS,    /* the visibility cache's bits (written by every gather) */
    ALVIS_MEMORY_VIS_BITS2,   /* optional: a second copy of the bits (progressive refinement or
                                 the incremental re-march read one and write the other) */
    ALVIS_MEMORY_OUTPUT,      /* linear radiance */
    ALVIS_MEMORY_F_SAMPLES,   /* F at the even pixels (a quarter of the pixels) */
    ALVIS_MEMORY_F_LIST,      /* optional: pixels whose F is evaluated (+ partial sums) */
    ALVIS_MEMORY_VIS_FACTORS, /* optional: the visibility cache's geometric factors */
    ALVIS_MEMORY_F_FACTORS,   /* optional: the F samples' merged-VPL factors */
    ALVIS_MEMORY_GBUFFER_PREV, /* optional: the incremental re-march's copy of the G-buffer's
                                  position + normal target the visibility cache was written for */
    ALVIS_MEMORY_MULTIRES,    /* desc.multires > 0: the levels' atlases (position, normal, need,
                                 S, U, F), the level map and need of the pixels, and (fragment
                                 storage buffers) the compact gather's targets and list */
    ALVIS_MEMORY_ITEM_COUNT
} alvis_memory_item_id;

#define ALVIS_MEMORY_DROPPED_F_FACTORS 0x1u  /* F over every merged VPL each frame */
#define ALVIS_MEMORY_DROPPED_VIS_CACHE 0x2u  /* no visibility cache: every frame marches */
#define ALVIS_MEMORY_DROPPED_F_LIST 0x4u     /* the filter evaluates F itself (slower) */
#define ALVIS_MEMORY_DROPPED_FLOAT_TARGETS 0x8u /* RGBA16F instead of RGBA32F (targets auto) */
#define ALVIS_MEMORY_DROPPED_INCREMENTAL 0x10u /* no incremental re-march: a frame whose meshes
                                                  moved marches every pair */
#define ALVIS_MEMORY_DROPPED_VOXEL_RES 0x20u /* the voxel grid at a lower resolution than
                                                desc.voxel_res (voxel_res says which): the last
                                                step before refusing; visibility is coarser */

typedef struct alvis_memory_item {
    const char *name;
    unsigned format;  /* GL internal format of a texture, 0 for a buffer */
    uint64_t bytes;   /* 0 when not allocated (feature off, or dropped) */
    int optional;     /* a cache the budget may drop */
    int dropped;
} alvis_memory_item;

typedef struct alvis_memory_plan {
    int width, height;
    alvis_targets targets;  /* the formats planned: FLOAT or HALF */
    uint64_t bytes;         /* the items (per-size state), what is kept */
    uint64_t required;      /* the items the budget cannot drop */
    uint64_t scene_bytes;   /* the scene's buffers (geometry, images, light textures, VPLs,
                               voxels, coarse classes); 0 in the pre-create query */
    uint64_t budget;        /* desc.gpu_budget */
    double bytes_per_pixel; /* bytes / (width * height) */
    unsigned dropped;       /* ALVIS_MEMORY_DROPPED_* */
    int fits;               /* bytes + scene_bytes <= budget (or no budget) */
    int voxel_res;          /* the voxel grid's resolution (along the scene's longest axis)
                               planned: desc's, or lower (ALVIS_MEMORY_DROPPED_VOXEL_RES); 0
                               without a grid or a scene */
    uint64_t voxel_bytes;   /* the grid at voxel_res, its static copy and its occupancy levels
                               (part of scene_bytes) */
    int gather_passes;      /* the gather's passes at voxel_res (the VPLs a pixel over the march
                               bound); targets auto takes RGBA32F from
                               ALVIS_GATHER_PASSES_FLOAT passes */
    alvis_memory_item item[ALVIS_MEMORY_ITEM_COUNT];
} alvis_memory_plan;

/* The plan for a desc at width x height, before create and without GL: the bytes of every
 * per-size buffer, by the formulas the allocation uses, and what desc.gpu_budget would drop.
 * Assumes `lights` lights (0: one) of square aspect and equal power sharing the VPL budget
 * (the F factors follow the merged-VPL count, which the lights' aspects and powers change
 * slightly; the visibility factors and bits follow the pixel's subset over all lights). targets AUTO is
 * planned as HALF (a driver that renders RGBA16F). ALVIS_E_ARGUMENT on a size < 1. */
alvis_status alvis_renderer_plan_bytes(const alvis_renderer_desc *desc, int width, int height,
                                       int lights, alvis_memory_plan *dest);
/* The same plan for a scene, before create and without GL: its lights (as above: square, equal
 * power) and its voxel grid from its bounds (the grid, the static meshes' copy where a mesh is
 * dynamic, the occupancy levels), which count against desc.gpu_budget as in the renderer; when
 * even every cache dropped is over, the grid is lowered in steps of ALVIS_VOXEL_RES_BUDGET_STEP
 * down to ALVIS_VOXEL_RES_BUDGET_MIN (voxel_res, ALVIS_MEMORY_DROPPED_VOXEL_RES) before
 * refusing. scene_bytes is the grid's alone (the scene's geometry, images and light textures,
 * the renderer's rest of it, are not known here). */
alvis_status alvis_renderer_plan_scene(const alvis_renderer_desc *desc, int width, int height,
                                       const alvis_scene *scene, alvis_memory_plan *dest);
/* the budget's grid steps (alvis_renderer_plan_scene) */
#define ALVIS_VOXEL_RES_BUDGET_STEP 32
#define ALVIS_VOXEL_RES_BUDGET_MIN 128
/* targets auto: RGBA32F for a gather of this many passes or more (their sum by half-float
 * blending drifts low; doc/design-notes.md), RGBA16F below */
#define ALVIS_GATHER_PASSES_FLOAT 4
/* The plan the last render() followed (exact counts, what was dropped), with the scene's
 * bytes as held now: alvis_renderer_gpu_bytes = bytes + scene_bytes. The budget decision
 * counts the scene as held after the frame's voxelization; the coarse classes, built a few
 * frames later (a few KB), count from the frame after. ALVIS_E_NOT_FOUND before a frame. */
alvis_status alvis_renderer_memory_plan(const alvis_renderer *r, alvis_memory_plan *dest);

/* Light content per material (issue 19: a video wall): every light whose mesh uses `material`
 * shows it, each panel its own part through its own UVs. Pixels as set_light_pixels, uploaded
 * once for all the panels (the first light's texture; the scene's own shared emissive image
 * is uploaded once too); a texture as set_light_texture, shared by name. Setting one of the
 * panels' content by light afterwards gives that panel its own. ALVIS_E_NOT_FOUND when no
 * light uses the material. At most ALVIS_LIGHTS_MAX (64) lights a scene. */
alvis_status alvis_renderer_set_material_light_pixels(alvis_renderer *r, uint32_t material,
                                                      const float *rgb, int width, int height);
alvis_status alvis_renderer_set_material_light_texture(alvis_renderer *r, uint32_t material,
                                                       unsigned int texture, int width, int height,
                                                       alvis_texture_encoding encoding);

#ifdef __cplusplus
}
#endif
#endif
