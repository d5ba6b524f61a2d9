/* alvis: the public embedding API. Renders direct light from textured (video) area lights
 * with soft shadows into the caller's framebuffer, on the caller's *current* OpenGL ES 3.1
 * context (or desktop GL 4.5 with ARB_ES3_1_compatibility). The library never creates a
 * context and never prints: errors come back as alvis_status plus a message
 * (alvis_renderer_last_error) and, optionally, through a log callback.
 *
 * Typical use (a kiosk app with a video texture):
 *     alvis_renderer_desc d = {0};            // 0 = default everywhere
 *     alvis_renderer *r;
 *     alvis_renderer_create(&d, &r);
 *     alvis_renderer_set_scene(r, &scene);    // a core scene (alvis_scene_import fills one)
 *     per frame:
 *         alvis_renderer_set_light_texture(r, 0, video_tex, w, h, ALVIS_TEXTURE_SRGB);
 *         alvis_renderer_render(r, fbo, 0, 0, width, height, &stats);
 *     alvis_renderer_destroy(r);
 *
 * All calls must come from the thread whose GL context was current at create time. Compiles
 * as C99 and as C++. */
#ifndef ALVIS_H
#define ALVIS_H

#include <stdint.h>

#include "alvis_base.h"
#include "alvis_render.h" /* alvis_quality and the presets, shared with the CPU renderer */

#ifdef __cplusplus
extern "C" {
#endif

typedef struct alvis_renderer alvis_renderer;

typedef enum alvis_voxelizer {
    ALVIS_VOXELIZER_AUTO = 0, /* fragment-stage SSBO atomics when the driver has them */
    ALVIS_VOXELIZER_FRAGMENT,
    ALVIS_VOXELIZER_COMPUTE
} alvis_voxelizer;

/* desc.flags */
#define ALVIS_FLAG_NO_SHADOWS 0x1u   /* visibility off ("unshadowed") */
#define ALVIS_FLAG_NO_COARSE 0x2u    /* fine march for every pair (no coarse classes) */
#define ALVIS_FLAG_NO_FILTER 0x4u    /* interleaved result without the geometry-aware filter */
#define ALVIS_FLAG_NO_NEAR_FIELD 0x8u /* point-VPL term everywhere (unbounded near the light) */
#define ALVIS_FLAG_LINEAR_OUTPUT 0x10u /* write linear radiance instead of sRGB to the target */
#define ALVIS_FLAG_NO_SKIP 0x20u     /* recompute everything every frame (for tests) */
#define ALVIS_FLAG_VPL_CENTROID 0x80u /* VPLs at the power centroid of adaptively split strata
                                        instead of fixed stratum centres. By default (fixed)
                                        visibility does not depend on the video, and is cached
                                        per pixel while geometry, camera and VPL positions stay
                                        (needs <= 32 VPLs per subset): frames then skip all
                                        marching. */
#define ALVIS_FLAG_NO_RATIO 0x40u    /* the paper's filter: average the shadowed sums alone */
#define ALVIS_FLAG_RATIO 0x100u      /* the ratio estimator (see alvis_render.h; the high preset
                                        uses it by default) */

/* Zero-initialise, set what you need; 0 means the quality preset's value. */
typedef struct alvis_renderer_desc {
    alvis_quality quality;
    int vpls;          /* VPL budget per light */
    int tile_w, tile_h; /* interleave tile; 1x1 = every VPL at every pixel */
    int voxel_res;     /* voxels along the scene's longest axis */
    int coarse_factor; /* fine voxels per coarse cell per axis */
    alvis_voxelizer voxelizer;
    unsigned flags;
    void (*log)(void *user, const char *line);
    void *log_user;
    /* Progressive refinement (0 or 1: off, every frame at full quality). K >= 2: a frame whose
     * camera, geometry or VPL positions changed marches only every K-th VPL of each pixel's
     * subset (the others' visibility estimated from those); each following frame marches the
     * next 1/K and reads the earlier ones from the visibility cache, so K frames after the
     * last change the image equals the full-quality one bit for bit. A playing video does not
     * restart it (fixed VPL positions; needs the visibility cache). */
    int refine_steps;
} alvis_renderer_desc;

/* Per-frame timings (milliseconds; GPU timer queries where the driver has them, otherwise
 * glFinish-bracketed CPU times) and the counts that explain them. */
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
    int classified;      /* 1 if the coarse classes were rebuilt this frame */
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
} alvis_frame_stats;

typedef enum alvis_texture_encoding {
    ALVIS_TEXTURE_LINEAR = 0, /* texel values are linear radiance factors */
    ALVIS_TEXTURE_SRGB        /* texel values are sRGB-encoded (decoded in the shaders) */
} alvis_texture_encoding;

alvis_status alvis_renderer_create(const alvis_renderer_desc *desc, alvis_renderer **dest);
/* The method parameters a desc stands for (its preset with the desc's fields and flags on
 * top), width x height: what the core CPU renderer needs to render the same image
 * (alvis_cpu_render_mt). No GL; desc NULL = all defaults. */
void alvis_desc_params(const alvis_renderer_desc *desc, int width, int height,
                       alvis_render_params *dest);
void alvis_renderer_destroy(alvis_renderer *r);
/* Message of the last failure (one line; empty if none). */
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
 * stats may be NULL. GL state: whatever the app left of scissor, blend, depth, stencil, cull,
 * polygon offset, rasterizer discard, sample coverage and the write masks is reset first, and
 * render() returns with those disabled (write masks all on); it also changes the bound
 * framebuffer, program, vertex array, buffers, textures, image unit 0 and the viewport. */
alvis_status alvis_renderer_render(alvis_renderer *r, unsigned int framebuffer, int x, int y,
                                   int width, int height, alvis_frame_stats *stats);
/* The last rendered frame's linear radiance, width * height * 3 floats, row 0 top. */
alvis_status alvis_renderer_read_linear(alvis_renderer *r, float *rgb_dest);
/* GPU memory held by the renderer's buffers and textures, in bytes (an estimate from sizes). */
uint64_t alvis_renderer_gpu_bytes(const alvis_renderer *r);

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
