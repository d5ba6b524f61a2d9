/* alvis gles: the renderer's private state, shared by renderer.c (objects), scene.c (uploads)
 * and frame.c (the passes). */
#ifndef ALVIS_RENDERER_INTERNAL_H
#define ALVIS_RENDERER_INTERNAL_H

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_render.h"
#include "alvis_voxel.h"
#include "alvis_vpl.h"
#include "pass_voxel_levels.h"

#define ALVIS_GLES_MAX_LIGHTS 4
/* emissive meshes the G-buffer's stencil can tell apart (more: no light-only redraw) */
#define ALVIS_GLES_MAX_EMITTERS 255
#define ALVIS_GLES_SMALL_MAX 128
#define ALVIS_GLES_CLASSIFY_AFTER 3.0 /* the full march of one geometry that classifies first */
#define ALVIS_GLES_REFINE_MAX 32 /* most progressive refinement steps (VPLs per subset, too) */
/* vec4s of the merged-VPL uniform block: 3 per merged VPL, 64 KB (the GLES minimum is 16 KB: a
 * driver with less gets a shader error at create) */
#define ALVIS_GLES_COMPACT_VEC4 4096 /* longest side of the light image VPL selection reads */

typedef struct alvis_gles_mesh {
    uint32_t first_triangle, triangle_count;
    int material;
    int light;          /* light index for emissive meshes, -1 otherwise */
    int dynamic;
    int solid;          /* closed: solid-filled in the voxel grid */
    float transform[16]; /* on top of the imported world positions */
    float box_min[3], box_max[3]; /* of its occluder triangles (imported positions) */
    int has_box;
} alvis_gles_mesh;

typedef struct alvis_gles_light {
    alvis_light light;          /* geometry and factors; light.image points at `image` */
    alvis_image image;          /* CPU content (pixels owned here), or the small readback */
    float *pixels;
    GLuint tex, tex_back;       /* own textures of the CPU content (double-buffered) */
    int tex_w, tex_h;
    GLuint app_tex;             /* app's texture (0: none) */
    int app_w, app_h, app_srgb;
    GLuint small_fbo, small_tex; /* downsample target of the app's texture */
    int small_w, small_h;
    float *small_rgb;
    uint64_t content_serial, selected_serial;
    alvis_vpl *vpls;
    int vpl_count, vpl_capacity;
    int fvpl_first, fvpl_count; /* its merged VPLs in the compact uniform block */
    alvis_interleave ilv;
    alvis_vpl_stats vstats;
    float dual_s[3], dual_t[3]; /* (p - origin) . dual = (s, t) */
} alvis_gles_light;

struct alvis_renderer {
    alvis_renderer_desc desc;
    alvis_render_params p;
    char err[512];
    int fragment_ssbo, use_fragment_voxelizer;

    GLuint prog_gbuffer, prog_gather, prog_filter, prog_present, prog_down;
    GLuint prog_vox_cs, prog_vox_fs, prog_unsh;
    GLuint prog_gather_cached, prog_unsh_cached; /* variants for frames read from the cache */
    GLuint prog_gather_write, prog_gather_unshadowed, prog_filter_plain;
    GLuint prog_gather_refine; /* progressive refinement (desc.refine_steps >= 2) */
    GLuint prog_filter_list, prog_fallback, prog_fallback_args; /* F evaluated over a list */
    GLuint empty_vao;

    /* scene */
    int has_scene;
    GLuint vao, vbo, ibo;
    GLuint ssbo_tris;    /* per triangle 3 x vec4 world positions (w = mesh index) */
    GLuint ssbo_mesh_xf; /* per mesh mat4 transform */
    GLuint ssbo_vox, ssbo_classes, ssbo_vpl, ssbo_ranges, ubo_compact;
    uint32_t triangle_count, vertex_count, occluder_count;
    uint32_t occluder_static; /* occluders [0, this) are static meshes', the rest dynamic's */
    /* the static meshes' voxels alone (scenes with dynamic meshes): a frame where only dynamic
     * meshes moved copies them and voxelizes the dynamic triangles on top */
    GLuint ssbo_vox_static;
    int vox_static_valid;
    alvis_voxel_grid vox_static_grid; /* its geometry (words unused) */
    uint64_t static_serial, vox_static_serial; /* transforms of non-dynamic meshes */
    uint32_t *tri_mesh;
    alvis_gles_mesh *meshes;
    uint32_t mesh_count;
    alvis_material *materials;
    uint32_t material_count;
    GLuint *image_tex;
    uint64_t *image_bytes;
    uint32_t image_count;
    alvis_gles_light *lights;
    uint32_t light_count;
    float bounds_min[3], bounds_max[3];
    uint64_t geometry_bytes, vox_bytes, class_bytes, vpl_bytes;

    /* voxel grid and coarse visibility */
    alvis_voxel_grid grid; /* words point at cpu_words (the readback for classification) */
    uint32_t *cpu_words;
    alvis_coarse_grid coarse;
    uint8_t *coarse_flags, *cell_mask;
    uint32_t *classes;
    size_t class_words;
    uint32_t cluster_count;
    double unoccluded_fraction;
    int geometry_dirty, classes_dirty;
    double march_work; /* full gathers marched since the last voxelization (classes pay later) */
    alvis_gles_voxel_levels vlevels; /* occupancy levels pass (pass_voxel_levels.c) */
    int gather_passes; /* of the last gather (llvmpipe's loop limit) */
    GLuint ssbo_kcache, ssbo_fcache; /* geometric factors: subset VPLs per pixel, merged per F sample */
    size_t kcache_cap, fcache_cap;   /* floats */
    int kper, fper;                  /* floats per pixel per light / per F sample */
    GLuint ubo_power;                /* VPL powers for the cached gather */
    int power_ubo_ok;
    uint64_t last_camera_serial, last_geometry_serial, last_vpl_hash; /* of the last frame */
    uint64_t frames_done;

    alvis_camera camera;
    int has_camera;
    uint64_t camera_serial, geometry_serial, light_serial;
    uint64_t frame_camera_serial, frame_geometry_serial, frame_light_serial;
    int frame_valid, frame_w, frame_h;
    int vpl_total;
    int vpl_dark; /* VPLs of zero power this frame (fixed positions keep dark strata) */

    /* targets */
    int target_w, target_h;
    GLuint fbo_g, tex_g[3], rb_depth; /* rb_depth: depth + the emitter number of each pixel */
    int gbuf_valid, gbuf_emitters;
    uint64_t gbuf_camera_serial, gbuf_geometry_serial;
    GLuint fbo_e, tex_e, tex_u;
    GLuint fbo_e_read, tex_vis[2]; /* visibility cache: fbo_e writes a tex_vis, fbo_e_read reads it */
    int vis_cur;                   /* the tex_vis holding the bits (refinement writes the other) */
    int refine_steps;              /* K of progressive refinement (0: off) */
    int refine_have;               /* steps whose bits the cache holds */
    int frame_full;                /* the last frame was at full quality (refinement done) */
    int frame_refine_steps;        /* its stats.refine_steps */
    int vis_cache;              /* enabled (flag, visibility on, <= 32 VPLs per subset) */
    int vis_valid;
    uint64_t vis_camera_serial, vis_geometry_serial, vis_vpl_hash;
    uint64_t vpl_hash;          /* of the VPL positions and subsets, after selection */
    double vpl_power;           /* sum of all VPL powers (0: an all-black light) */
    GLuint fbo_out, tex_out;
    GLuint fbo_f, tex_f; /* F samples at the even pixels (half resolution) */
    GLuint ssbo_flist;   /* count, dispatch size, the pixels whose F is evaluated */
    int inline_f;        /* testing aid: evaluate F in the filter (as without fragment SSBOs) */
    uint64_t flist_bytes;
};

alvis_status alvis_gles__fail(alvis_renderer *r, alvis_status st, const char *fmt, ...);
void alvis_gles__free_scene(alvis_renderer *r);
void alvis_gles__free_targets(alvis_renderer *r);
/* Testing aid: the current GPU voxel grid words (and its geometry in *grid, words = dest). */
alvis_status alvis_gles__read_voxels(alvis_renderer *r, uint32_t *dest, size_t cap,
                                     alvis_voxel_grid *grid);

#endif
