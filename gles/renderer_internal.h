/* alvis gles: the renderer's private state: the parameters, the program table, the scene and
 * one small struct per pass (each created, updated and deleted by its pass_*.c file), the
 * planner's state (planner.h), and the functions the passes offer frame.c. */
#ifndef ALVIS_RENDERER_INTERNAL_H
#define ALVIS_RENDERER_INTERNAL_H

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_render.h"
#include "alvis_voxel.h"
#include "alvis_vpl.h"
#include "memplan.h"
#include "pass_voxel_levels.h"
#include "planner.h"
#include "validate.h" /* API checks (gles/api.c): the guard field, the alvis_gles__ names */

#define ALVIS_GLES_MAX_LIGHTS ALVIS_LIGHTS_MAX /* 64 (core/alvis_vpl.h); their data: a UBO */
#define ALVIS_GLES_SMALL_MAX 128 /* longest side of the light image VPL selection reads */
#define ALVIS_GLES_REFINE_MAX 32 /* most progressive refinement steps (VPLs per subset, too) */
/* ALVIS_GLES_COMPACT_VEC4, ALVIS_GLES_F_CHUNK: memplan.h */
/* boxes the incremental gather tests each segment against (more are merged to fit) */
#define ALVIS_GLES_SWEPT_MAX 8
/* float rounding a swept box allows for, in voxels: the shader's transformed vertices against
 * the CPU's box of them, and the march's cell steps against the segment it follows */
#define ALVIS_GLES_SWEPT_ROUND_CELLS 0.05f
/* incremental re-march on: the visibility cache, no refinement, not ALVIS_FLAG_NO_INCREMENTAL */
#define ALVIS_GLES_INCREMENTAL(r) \
    ((r)->ga.vis_cache && !(r)->ga.refine_steps && !((r)->desc.flags & ALVIS_FLAG_NO_INCREMENTAL))

typedef struct alvis_gles_mesh {
    uint32_t first_triangle, triangle_count;
    int material;
    int light;          /* light index for emissive meshes, -1 otherwise */
    int dynamic;
    int solid;          /* closed: solid-filled in the voxel grid */
    float transform[16]; /* on top of the imported world positions */
    float box_min[3], box_max[3]; /* of its occluder triangles (imported positions) */
    int has_box;
    float sphere_r;     /* the box centre's distance to its farthest occluder vertex */
    float vis_transform[16]; /* its transform when the visibility cache was last written */
} alvis_gles_mesh;

typedef struct alvis_gles_light {
    alvis_light light;          /* geometry and factors; light.image points at `image` */
    alvis_light rest_light;     /* h-anim: the imported rectangle (set_mesh_transform moves it) */
    alvis_image image;          /* CPU content (pixels owned here), or the small readback */
    float *pixels;
    GLuint tex, tex_back;       /* own textures of the CPU content (double-buffered) */
    int tex_w, tex_h;
    GLuint app_tex;             /* app's texture (0: none) */
    int app_w, app_h, app_srgb;
    GLuint small_fbo, small_tex; /* downsample target of the app's texture */
    int small_w, small_h;
    float *small_rgb;
    int image_stale;            /* small_rgb predates the content (its powers came from the GPU) */
    int force_cpu;              /* the GPU totals say its budget share moves: select on the CPU */
    uint64_t content_serial, selected_serial;
    alvis_vpl *vpls;
    int vpl_count, vpl_capacity;
    int fvpl_first, fvpl_count; /* its merged VPLs (index over all lights' merged VPLs) */
    int share, share_selected;  /* its part of the VPL budget now / when last selected */
    int dealt;                  /* the subset turn applied to its VPLs (alvis_vpl_deal_rotate) */
    int shared_from;            /* 1 + the light whose pixels and texture it shows (0: its own) */
    alvis_interleave ilv;
    alvis_vpl_stats vstats;
    float dual_s[3], dual_t[3]; /* (p - origin) . dual = (s, t) */
} alvis_gles_light;

/* The programs (programs.c builds them from the table there): llvmpipe runs a big shader much
 * slower even where uniform branches skip its code, so each pass has one program per
 * combination of features it meets. */
#define ALVIS_GLES_PROGRAM_IDS(X)                                                                 \
    X(GBUFFER) X(GATHER) X(GATHER_WRITE) X(GATHER_CACHED) X(GATHER_REFINE) X(GATHER_UNSHADOWED) \
    X(FILTER) X(FILTER_LIST) X(FALLBACK) X(FALLBACK_ARGS) X(FILTER_PLAIN) X(UNSH)               \
    X(UNSH_CACHED) X(PRESENT) X(DOWN) X(VOX_CS) X(VOX_FS) X(GATHER_INCR) X(VPL_POWER) X(GPREV)      \
    X(MRES_PYR) X(MRES_LEVEL) X(MRES_NEED) X(MRES_SCATTER)
typedef enum alvis_gles_program_id {
#define ALVIS__X(id) ALVIS_GLES_P_##id,
    ALVIS_GLES_PROGRAM_IDS(ALVIS__X)
#undef ALVIS__X
    ALVIS_GLES_P_COUNT
} alvis_gles_program_id;

/* Every uniform any program sets, resolved once per program at link time (-1 where a
 * program does not have it: glUniform* ignores that location, as it ignores a name lookup
 * that fails). Arrays resolve to element 0 and are set with glUniform*v. */
#define ALVIS_GLES_UNIFORMS(X) X(g_pos) X(g_nrm) X(g_col) X(u_acc) X(u_area) X(u_base) X(u_cache) \
    X(u_count) X(u_first) X(u_step) \
    X(u_box_count) X(u_box_hi) X(u_box_lo) X(u_prev_g) \
    X(u_cam) X(u_chunk) X(u_chunk_begin) X(u_chunk_len) X(u_chunks) X(u_cluster_count) \
    X(u_clusters_per_light) X(u_coarse) X(u_coarse_factor) X(u_coarse_res) X(u_e) \
    X(u_emissive) X(u_eps) X(u_f) X(u_f_base) X(u_f_interp) X(u_fcache) X(u_filter) X(u_fper) X(u_has_tex) \
    X(u_hier_levels) X(u_hier_off) X(u_hier_res) \
    X(u_img) X(u_kper) X(u_l_dual_s) X(u_l_dual_t) X(u_l_has_tex) X(u_l_normal) X(u_l_origin) \
    X(u_l_radiance) X(u_l_srgb) X(u_l_tex) X(u_l_two_sided) X(u_l_uv0) X(u_l_uvs) X(u_l_uvt) \
    X(u_f_count) X(u_l_es) X(u_l_et) X(u_l_two) X(u_light_count) X(u_linear) \
    X(u_model) X(u_mres_cw) X(u_mres_debug) X(u_mres_e) X(u_mres_f) X(u_mres_level) X(u_mres_levels) \
    X(u_mres_lvl) X(u_mres_need) X(u_mres_nrm) X(u_mres_off) X(u_mres_pos) X(u_mres_ratio) X(u_mres_u) \
    X(u_mres_y0) X(u_near) X(u_near_k) X(u_nmodel) X(u_normal_min) X(u_offset_of) X(u_out_size) \
    X(u_plane_tol) X(u_refine_done) X(u_refine_steps) X(u_src) X(u_srgb) X(u_subset_of) \
    X(u_subsets) X(u_tex) X(u_tile_h) X(u_tile_w) X(u_tri_count) X(u_tri_first) X(u_u) \
    X(u_use_xf) X(u_viewport) X(u_viewproj) X(u_vis) X(u_visibility) X(u_vox_inv_cell) \
    X(u_vox_origin) X(u_vox_res) X(u_vox_thin) X(u_width)
typedef enum alvis_gles_uniform_id {
#define ALVIS__X(name) ALVIS_GLES_U_##name,
    ALVIS_GLES_UNIFORMS(ALVIS__X)
#undef ALVIS__X
    ALVIS_GLES_U_COUNT
} alvis_gles_uniform_id;

/* the uniform-block bindings, set at link time */
#define ALVIS_GLES_BLOCK_MERGED 0 /* VplCompact: the merged VPLs of F */
#define ALVIS_GLES_BLOCK_POWER 1  /* VplPower: the VPL powers of the cached gather */
#define ALVIS_GLES_BLOCK_LIGHTS 2 /* Lights: every light's rectangle and sidedness */

typedef struct alvis_gles_program {
    GLuint id;
    GLint u[ALVIS_GLES_U_COUNT];
} alvis_gles_program;

/* the location of uniform NAME (an identifier, e.g. u_tile_w) in program *P */
#define ALVIS_UNI(P, NAME) ((P)->u[ALVIS_GLES_U_##NAME])

/* The scene as uploaded (scene.c): meshes, materials, lights and their GL objects. */
typedef struct alvis_gles_scene {
    GLuint vao, vbo, ibo;
    GLuint ssbo_tris;    /* per triangle 3 x vec4 world positions (w = mesh index) */
    GLuint ssbo_mesh_xf; /* per mesh mat4 transform */
    uint32_t triangle_count, vertex_count, occluder_count;
    uint32_t occluder_static; /* occluders [0, this) are static meshes', the rest dynamic's */
    uint64_t static_serial;   /* transforms of non-dynamic meshes */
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
    uint64_t geometry_bytes;
    /* the inset (core/alvis_voxel.h): ssbo_tris's positions at rest and each one's mitre
     * vector (same layout; NULL when no mesh is closed), and the depth ssbo_tris holds now */
    float *occ_rest, *occ_dirs;
    float *occ_thick; /* each mesh's mean thickness (alvis_scene_inset_dirs) */
    float occ_cell;   /* the cell ssbo_tris is inset for (0: at rest) */
} alvis_gles_scene;

/* The render targets of one size (pass_targets.c). */
typedef struct alvis_gles_targets {
    int w, h;
    GLuint fbo_g, tex_g[3], rb_depth; /* rb_depth: depth + the emitter number of each pixel */
    GLuint fbo_e, tex_e, tex_u;
    GLuint fbo_e_read, tex_vis[2]; /* visibility cache: fbo_e writes a tex_vis, fbo_e_read reads it */
    int vis_cur;                   /* the tex_vis holding the bits (refinement writes the other) */
    GLuint fbo_out, tex_out;
    GLuint fbo_f, tex_f; /* F samples at the even pixels (half resolution) */
    GLuint ssbo_flist;   /* count, dispatch size, the pixels whose F is evaluated, F's sums */
    GLuint flist_over;   /* the list's overflow: a draw-indirect command (filter_fs.glsl) */
    uint64_t flist_bytes;
    uint64_t vis2_bytes; /* of tex_vis[1] */
    /* the incremental re-march: a copy of tex_g[0] (position + normal, bit for bit) as the
     * visibility cache was written for it; valid once a frame filled it */
    GLuint tex_gprev, fbo_gprev;
    uint64_t gprev_bytes;
    int gprev_valid;
    uint64_t bytes;      /* of the targets made at the size (the memory plan's) */
    int half;            /* RGBA16F float targets (alvis_gles__targets_choose) */
    unsigned vis_format; /* of tex_vis (memplan.c: alvis_gles__vis_bits_format) */
    unsigned out_format; /* of the float targets made (the budget may take halves) */
    int half_ok;         /* RGBA16F renders: a budget may take them (targets auto) */
    int auto_float;      /* targets auto with RGBA32F and its blending too: a gather of many
                            passes takes it (memplan.c) */
    int prog_half;       /* the format the output-writing compute program was built for */
} alvis_gles_targets;

/* What the driver renders and blends (alvis_gles__target_features). */
typedef struct alvis_gles_target_features {
    int color_float; /* RGBA32F colour-renderable (EXT_color_buffer_float or 3.2) */
    int float_blend; /* RGBA32F blending (EXT_float_blend) */
    int color_half;  /* RGBA16F colour-renderable and blendable */
} alvis_gles_target_features;

/* The VPLs on the GPU (pass_light.c). */
#define ALVIS_GLES_VPL_TMP 10
#define ALVIS_GLES_POWERS_GPU 1 /* new content of a fixed-strata texture light: GPU powers */
#define ALVIS_GLES_POWERS_CPU 2 /* always the readback and core's selection */
typedef struct alvis_gles_vpls {
    GLuint ssbo, ranges;  /* records (ALVIS_VPL_FLOATS each); (light, subset) ranges + scale */
    GLuint ubo_merged;    /* merged VPLs for F, f_chunks chunks of ALVIS_GLES_F_CHUNK */
    GLuint ubo_power;     /* VPL powers for the cached gather */
    GLuint ubo_lights;    /* the lights (ALVIS_GLES_MAX_LIGHTS x 4 vec4) */
    int merged_total;     /* merged VPLs of F over all chunks */
    int subset_most;      /* the most VPLs a subset holds, over all lights */
    int power_ok;         /* ubo_power holds every VPL */
    int f_chunks;
    uint64_t bytes;       /* records, ranges, powers */
    uint64_t merged_bytes;
    int total;
    int dark;             /* VPLs of zero power this frame (fixed positions keep dark strata) */
    uint64_t hash;        /* of the VPL positions and subsets, after selection */
    double power;         /* sum of all VPL powers (0: an all-black light) */
    /* the GPU power path (fixed strata, app textures): ALVIS_GLES_POWERS_*, decided at the
     * first update (env ALVIS_VPL_POWERS=cpu: the readback path, for comparison) */
    int powers;
    GLuint members;       /* merged VPL j: first, count into the member list, then the list */
    int members_ok;       /* the list matches alvis_vpl_merge's groups of this selection */
    uint64_t gpu_updates, readbacks; /* counts (tests, measurement) */
    /* several lights: each GPU-updated light's total power (vec4 a light), read a frame later
     * (when its fence has signalled) to see whether the budget shares would move */
    GLuint totals;
    GLsync totals_fence;
    uint64_t share_moves; /* lights sent to the CPU path by it (tests) */
    /* the CPU path's working arrays, kept between updates (no heap churn per frame) */
    void *tmp[ALVIS_GLES_VPL_TMP];
    size_t tmp_cap[ALVIS_GLES_VPL_TMP];
} alvis_gles_vpls;

/* The voxel grid and the coarse classes (pass_voxels.c). */
typedef struct alvis_gles_voxels {
    GLuint ssbo;
    /* the static meshes' voxels alone (scenes with dynamic meshes): a frame where only dynamic
     * meshes moved copies them and voxelizes the dynamic triangles on top */
    GLuint ssbo_static;
    int static_valid;
    alvis_voxel_grid static_grid; /* its geometry (words unused) */
    uint64_t static_serial;
    uint64_t bytes;
    int res; /* the grid's resolution, as the memory plan chose it (0: none yet) */
    alvis_voxel_grid grid; /* words point at cpu_words (the readback for classification) */
    uint32_t *cpu_words;
    alvis_coarse_grid coarse;
    uint8_t *coarse_flags, *cell_mask;
    uint32_t *classes;
    size_t class_words;
    uint32_t cluster_count;
    double unoccluded_fraction;
    GLuint ssbo_classes;
    uint64_t class_bytes;
    /* the classification off the render thread (pass_voxels.c): the running job, the
     * voxelizations so far (a job of an older grid is discarded), classes uploaded by a
     * poll that the planner has not yet been told of */
    struct alvis_gles_classify_job *job;
    uint64_t generation;
    int classes_ready;
    int classify_mode; /* 1: background, 2: inline (env ALVIS_CLASSIFY=inline); 0: not read yet */
    /* the occupancy levels the gather marches over (pass_voxel_levels.c: its own program and
     * buffer, created and destroyed with the renderer, built after each voxelization) */
    alvis_gles_voxel_levels levels;
} alvis_gles_voxels;

/* The gather's caches (pass_gather.c). */
typedef struct alvis_gles_gather {
    GLuint kcache, fcache;   /* geometric factors: subset VPLs per pixel, merged per F sample */
    size_t kcache_cap, fcache_cap; /* floats */
    int kper, fper;          /* floats per pixel per light / per F sample */
    int vis_cache;           /* enabled (flag, visibility on, <= 32 VPLs per subset) */
    int refine_steps;        /* K of progressive refinement (0: off) */
    int passes;              /* of the last gather (llvmpipe's loop limit) */
    /* incremental re-march: the grid geometry when the cache was written (the meshes'
     * vis_transform are the transforms), this frame's swept boxes (world: the cells the moved
     * meshes' voxels can occupy), the counters the shader adds to (pairs marched again,
     * contributing pairs); the G-buffer copy the cache was written for is r->tg.tex_gprev */
    int vis_snap;
    alvis_voxel_grid vis_grid;
    int box_count;
    float box_lo[ALVIS_GLES_SWEPT_MAX][3], box_hi[ALVIS_GLES_SWEPT_MAX][3];
    GLuint ssbo_count;
} alvis_gles_gather;

/* The multiresolution gather's targets (pass_multires.c): the levels' atlases (aw x ah: level
 * L from row off[L]) and the pixels' level and need; the pixels per level of the last frame. */
typedef struct alvis_gles_multires {
    int w, h, levels, aw, ah, off[ALVIS_MULTIRES_LEVELS_MAX + 1];
    unsigned format; /* of S, U and F (the gather's) */
    GLuint tex_pos, tex_nrm, tex_need, tex_e, tex_u, tex_f, tex_lvl, tex_need0;
    GLuint fbo_pyr, fbo_lvl, fbo_need0, fbo_need, fbo_e, fbo_f;
    GLuint ssbo_count;
    /* (fragment storage buffers) the level-0 pixels to gather listed, gathered into the compact
     * tex_ce, tex_cu (a w-wide row each) and scattered to the gather's targets by fbo_scatter */
    int list;
    GLuint ssbo_list, tex_ce, tex_cu, fbo_c, fbo_scatter;
    GLuint counts[ALVIS_MULTIRES_LEVELS_MAX + 1];
    uint64_t bytes;
} alvis_gles_multires;

struct alvis_renderer {
    alvis_gles_guard guard; /* API checks' state (gles/validate.h) */
    alvis_renderer_desc desc;
    alvis_render_params p;
    char err[512];
    int fragment_ssbo, use_fragment_voxelizer;

    alvis_gles_program prog[ALVIS_GLES_P_COUNT];
    GLuint empty_vao;

    int has_scene;
    alvis_gles_scene sc;
    alvis_camera camera;
    int has_camera;
    uint64_t camera_serial, geometry_serial, light_serial; /* what changed */

    alvis_gles_plan_state st; /* what the last frames left (planner.h) */
    alvis_gles_targets tg;
    alvis_memory_plan mem; /* this size's plan (memplan.c), decided each frame */
    alvis_gles_vpls vpl;
    alvis_gles_voxels vox;
    alvis_gles_gather ga;
    alvis_gles_multires mr;
};

alvis_status alvis_gles__fail(alvis_renderer *r, alvis_status st, const char *fmt, ...);

/* programs.c: builds every program the renderer's parameters need; deletes them. */
alvis_status alvis_gles__build_programs(alvis_renderer *r);
void alvis_gles__delete_programs(alvis_renderer *r);

/* scene.c: the scene's objects and every pass's scene-dependent buffers. */
void alvis_gles__free_scene(alvis_renderer *r);
/* scene.c: the transforms and grid the visibility cache was written with (after a frame
 * that wrote it), and the boxes the meshes moved since then swept (old and new transform,
 * grown; into r->ga, merged to ALVIS_GLES_SWEPT_MAX): their count, or -1 where more than
 * occluders moved (a light's mesh, the grid's geometry) or nothing was recorded */
void alvis_gles__vis_snapshot(alvis_renderer *r);
/* A world box of mesh gm's occluder triangles under transform xf: its box's transformed
 * corners, cut to the transformed bounding sphere (a rolling ball's box corners would reach
 * far past it) */
void alvis_gles__mesh_bounds(const alvis_gles_mesh *gm, const float *xf, float lo[3], float hi[3]);
int alvis_gles__swept_boxes(alvis_renderer *r);

/* pass_targets.c */
void alvis_gles__target_features(alvis_gles_target_features *f);
alvis_status alvis_gles__targets_choose(alvis_renderer *r); /* desc.targets, at create */
/* the plan against the budget after the VPL selection; ALVIS_E_LIMIT before any allocation */
alvis_status alvis_gles__memory_decide(alvis_renderer *r, int w, int h);
uint64_t alvis_gles__mem_kept(const alvis_renderer *r, alvis_memory_item_id id);
int alvis_gles__targets_stale(const alvis_renderer *r, int w, int h);
/* *created: the targets are new (resized) */
alvis_status alvis_gles__targets_ensure(alvis_renderer *r, int w, int h, int *created);
uint64_t alvis_gles__targets_bytes(const alvis_renderer *r);
uint64_t alvis_gles__scene_bytes(const alvis_renderer *r);
/* The voxel grid's bounds at a resolution (pass_voxels.c; the memory plan's vox_bounds). */
void alvis_gles__grid_bounds(const void *r, int res, float bmin[3], float bmax[3]);
/* The grid's resolution this frame: the plan's, else desc's. */
int alvis_gles__grid_res(const alvis_renderer *r);
/* Builds program i again (programs.c), with the output format r->tg.prog_half. */
alvis_status alvis_gles__rebuild_program(alvis_renderer *r, int i);
void alvis_gles__free_targets(alvis_renderer *r);
void alvis_gles__bind_gbuffer(const alvis_gles_program *p, const alvis_renderer *r);

/* pass_light.c: selects the VPLs of the lights in the bit mask reselect again and uploads
 * them (and at the first frame); *reselected: some were; *skipped += dark strata. */
alvis_status alvis_gles__vpls_update(alvis_renderer *r, uint32_t reselect, int *reselected,
                                     uint32_t *skipped);
uint32_t alvis_gles__vpls_stale(const alvis_renderer *r);
/* the app texture's downsample into gl->small_tex (no readback) */
alvis_status alvis_gles__light_downsample(alvis_renderer *r, alvis_gles_light *gl);
/* pass_vpl_power.c: the GPU power path. eligible: every light in reselect is a fixed-strata
 * texture light whose selection stands (only its powers change); update: their powers on the
 * GPU into the records, the powers' block and the merged VPLs; members_upload: which records
 * each merged VPL sums (after a CPU selection); vpl_tmp: the CPU path's kept arrays (slot
 * < ALVIS_GLES_VPL_TMP, grown to bytes, contents undefined). */
int alvis_gles__powers_eligible(alvis_renderer *r, uint32_t reselect);
alvis_status alvis_gles__powers_update(alvis_renderer *r, uint32_t reselect);
alvis_status alvis_gles__members_upload(alvis_renderer *r);
/* (at a frame's start) the last GPU update's light totals, if the GPU has them, against the
 * budget shares core would deal: a light whose share moves gets the CPU path next */
alvis_status alvis_gles__powers_check(alvis_renderer *r);
void alvis_gles__powers_free(alvis_renderer *r);
void *alvis_gles__vpl_tmp(alvis_renderer *r, int slot, size_t bytes);
void alvis_gles__bind_vpls(const alvis_renderer *r, const alvis_gles_program *p);
void alvis_gles__bind_f_chunk(const alvis_renderer *r, const alvis_gles_program *p, int c);
void alvis_gles__vpls_free(alvis_renderer *r);
/* Light l shows light owner's content (the same material and image: one upload for both). */
void alvis_gles__light_share(alvis_renderer *r, uint32_t l, uint32_t owner);
/* Before light l's own content is set: it stops sharing, and lights sharing its content get
 * their own copy of it. */
alvis_status alvis_gles__light_unshare(alvis_renderer *r, uint32_t l);

/* pass_voxels.c */
/* mode: DYNAMIC or ALL (the planner's); *count: triangles voxelized */
alvis_status alvis_gles__voxelize(alvis_renderer *r, alvis_gles_voxelize_mode mode, uint32_t *count);
/* *dirs: the scene's mitre vectors (alvis_scene_inset_dirs, malloc'd, 3 floats a vertex), or
 * NULL when the inset is off or no mesh is closed; the meshes' thicknesses go to
 * r->sc.occ_thick */
alvis_status alvis_gles__inset_dirs(alvis_renderer *r, const alvis_scene *s, float **dirs);
int alvis_gles__voxels_static_match(const alvis_renderer *r);
/* starts the classification of the current grid on a worker thread (wait: and waits for it,
 * its classes current when it returns); poll (at the start of a frame): a finished job's
 * classes are uploaded (vox.classes_ready) or discarded (an older grid's); busy: one runs */
alvis_status alvis_gles__classify(alvis_renderer *r, int wait);
alvis_status alvis_gles__classify_poll(alvis_renderer *r);
int alvis_gles__classify_busy(const alvis_renderer *r);
void alvis_gles__voxels_free(alvis_renderer *r);
/* Testing aid: the current GPU voxel grid words (and its geometry in *grid, words = dest). */
alvis_status alvis_gles__read_voxels(alvis_renderer *r, uint32_t *dest, size_t cap,
                                     alvis_voxel_grid *grid);

/* pass_gbuffer.c */
/* returns the emissive meshes it drew (the stencil numbers) */
int alvis_gles__gbuffer_draw(alvis_renderer *r, int w, int h, int lights_only);

/* pass_gather.c */
int alvis_gles__gather_caches(alvis_renderer *r, int w, int h, int most);
int alvis_gles__gather_passes(const alvis_renderer *r, int *most, int *per_pass);
void alvis_gles__gather_draw(alvis_renderer *r, int w, int h, const alvis_gles_plan *plan);
void alvis_gles__gather_free(alvis_renderer *r);
void alvis_gles__gather_counts(alvis_renderer *r, uint64_t *remarched, uint64_t *total);
/* after a frame that wrote the visibility cache: keep its G-buffer target 0 (r->tg.tex_gprev) */
void alvis_gles__gather_keep_gbuffer(alvis_renderer *r, int w, int h);

/* the gather program p's inputs and draws into the bound framebuffer and viewport (blend_fbo:
 * where the later passes add, 0 the bound one; mres_level: pass_multires.c's level) */
void alvis_gles__gather_run(alvis_renderer *r, const alvis_gles_program *p, int w,
                            const alvis_gles_plan *plan, GLuint blend_fbo, int mres_level);

/* pass_multires.c (desc.multires > 0): prepare after the G-buffer (pyramid, levels, need);
 * gather and f after today's gather and F samples; bind: a pass program's multires inputs;
 * counts: the pixels per level of the last frame */
void alvis_gles__multires_prepare(alvis_renderer *r, int w, int h);
void alvis_gles__multires_gather(alvis_renderer *r, int w, int h, const alvis_gles_plan *plan);
void alvis_gles__multires_f(alvis_renderer *r, int w, int h);
void alvis_gles__multires_bind(const alvis_renderer *r, const alvis_gles_program *p, int level);
void alvis_gles__multires_counts(alvis_renderer *r, uint32_t *dest, int n);
void alvis_gles__multires_free(alvis_renderer *r);

/* pass_filter.c */
void alvis_gles__filter_f(alvis_renderer *r, int w, int h, alvis_gles_cache_mode fcache);
void alvis_gles__filter_draw(alvis_renderer *r, int w, int h, uint32_t *listed);

/* pass_present.c */
void alvis_gles__present(alvis_renderer *r, unsigned fb, int x, int y, int w, int h);

#endif
