/* alvis core: the method's render parameters, quality presets, the per-pixel gather and the
 * geometry-aware filter (shared formulas: gles/ ports them to GLSL), and the allocation-free
 * CPU renderer of the whole method (core/render_cpu.c), the executable specification.
 *
 * Frame: VPLs per light (alvis_vpl_select) -> subsets (alvis_interleave_assign) -> G-buffer by
 * ray casting (core/bvh.c) -> gather of each pixel's subset with voxel visibility -> filter of
 * the irradiance over the tile window -> radiance = albedo / pi * E_filtered, emissive pixels
 * show their emission, background 0. Linear RGB float, row 0 the top row. */
#ifndef ALVIS_RENDER_H
#define ALVIS_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "alvis_base.h"
#include "alvis_layout.h"
#include "alvis_vpl.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum alvis_quality {
    ALVIS_QUALITY_DEFAULT = 0, /* 0 so that a zeroed desc means the default preset */
    ALVIS_QUALITY_FAST = 1,
    ALVIS_QUALITY_HIGH = 2
} alvis_quality;

typedef enum alvis_visibility_mode {
    ALVIS_VISIBILITY_NONE = 0,  /* unshadowed: V = 1 */
    ALVIS_VISIBILITY_VOXEL = 1, /* the method: bitmask voxel march (core/alvis_voxel.h) */
    ALVIS_VISIBILITY_EXACT = 2  /* shadow rays through the BVH (testing aid; non-emissive occluders) */
} alvis_visibility_mode;

/* When the coarse classification (core/coarse_classify.c) runs. It never changes a visibility bit, only
 * how many fine steps find it, and it pays only where its classes serve many frames: measured
 * on the CPU renderer (demo 320x180, default preset otherwise, one frame, 2 threads), a frame
 * that classifies costs 2.0x one that does not at 128 voxels, 6.1x at 256 and 17x at 512,
 * for 37-44% fewer march steps. */
typedef enum alvis_coarse_mode {
    ALVIS_COARSE_OFF = 0,
    ALVIS_COARSE_CACHED = 1, /* every preset: where classes are kept between frames (the GLES
                                renderer classifies once per still geometry, on a worker);
                                the CPU renderer, which prepares every frame from scratch,
                                does not classify */
    ALVIS_COARSE_ALWAYS = 2  /* the CPU renderer classifies every frame too (its tests, and
                                `alvis render --backend cpu --coarse N`) */
} alvis_coarse_mode;

typedef struct alvis_render_params {
    int width, height;        /* pixels, >= 1 */
    int vpl_budget;           /* VPLs of all lights together, shared by power (alvis_vpl_share_budget) */
    int vpl_position_mode;    /* alvis_vpl_position_mode */
    int tile_w, tile_h;       /* interleave tile; 1 x 1 = brute force (every pixel, all VPLs) */
    int visibility;           /* alvis_visibility_mode */
    int voxel_res;            /* fine grid cells along the scene's longest axis */
    int voxel_thin;           /* 1: thin (6-separating) surface voxels, alvis_voxel_grid.thin;
                                 0: conservative (every cell a triangle touches) */
    int voxel_inset;          /* 1: closed meshes voxelized up to ALVIS_VOXEL_INSET_CELLS
                                 inside their surface (alvis_scene_inset_dirs,
                                 alvis_inset_depth: occluders no fatter than they are); 0: at
                                 their surface */
    int coarse_factor;        /* fine cells per coarse cell per axis */
    int coarse_visibility;    /* alvis_coarse_mode: skip fine marches the coarse classes
                                 decide (the same bits as marching them) */
    int filter;               /* 1: geometry-aware filter over the tile window */
    int near_field;           /* 1: exact rectangle integral close to a VPL */
    float near_k;             /* near field when r < near_k * sqrt(VPL area) */
    float filter_plane_tol;   /* filter: weight 0 when |n_p . (x_q - x_p)| >= tol * depth_p */
    float filter_normal_min;  /* filter: weight 0 when n_p . n_q <= this */
    int cluster_x, cluster_y; /* light clusters for coarse visibility */
    int ratio;                /* 1: ratio estimator in the filter (beyond the paper): the
                                 filter averages only the visible fraction, E = F * sum w S /
                                 sum w U, F = every VPL unshadowed at the pixel, S / U = the
                                 subset's shadowed / unshadowed sums; 0: E = sum w S / sum w */
    int fine_march;           /* 1: march the fine grid alone; 0: over the occupancy levels
                                 (alvis_voxel_segment_blocked_hier: the same visibility bits,
                                 fewer steps) */
    int f_interp_strict;      /* ratio estimator: 1 interpolates F between its even-pixel
                                 samples under the stricter test of before
                                 (ALVIS_F_INTERP_STRICT_*, more pixels evaluated); 0 (every
                                 preset): ALVIS_F_INTERP_MIN_WEIGHT / _MAX_SPREAD */
    int multires;             /* multiresolution gather (core/multires.c): levels above the
                                 pixels, 0..ALVIS_MULTIRES_LEVELS_MAX; 0 (every preset): off,
                                 today's per-pixel path bit for bit. A pixel is gathered at the
                                 coarsest level L whose 2^L x 2^L block is flat
                                 (ALVIS_MULTIRES_PLANE_TOL / _NORMAL_MIN) and upsampled
                                 bilaterally (doc/design-notes.md "Multiresolution gather") */
    int multires_debug;       /* 1 (with multires): the output shows the level each surface
                                 pixel came from as grey (level + 1) / (multires + 1);
                                 background and emissive pixels 0 */
} alvis_render_params;

/* Presets (shared with gles/), all with VPLs at fixed stratum centres (ALVIS_VPL_FIXED),
 * visibility voxel over the occupancy levels with thin voxels (voxel_thin 1), coarse
 * visibility ALVIS_COARSE_CACHED, filter and near field on, near_k 2, filter_plane_tol 0.02,
 * filter_normal_min 0.9, clusters 4 x 4:
 *   fast:    128 VPLs, tile 4 x 4 ( 8 VPLs per pixel), voxel_res 64,  coarse 4, paper filter
 *   default: 128 VPLs, tile 4 x 4 ( 8 VPLs per pixel), voxel_res 512, coarse 4, ratio estimator
 *   high:    224 VPLs, tile 4 x 4 (14 VPLs per pixel), voxel_res 512, coarse 4, ratio estimator
 * (chosen with tests/bench/results.md; the measurements are in core/presets.c)
 * width and height are copied into dest. Unknown quality: default. */
void alvis_quality_preset(alvis_quality q, int width, int height, alvis_render_params *dest);

typedef struct alvis_render_stats {
    uint64_t vpl_evaluations;  /* (pixel, VPL) pairs considered */
    uint64_t vpls_skipped;     /* pairs skipped before visibility: back-facing or zero power */
    uint64_t near_field;       /* pairs evaluated with the exact rectangle integral */
    uint64_t fine_steps;       /* voxel march steps (loop iterations, one grid read each) */
    uint64_t coarse_skipped;   /* fine traversals skipped by coarse visibility */
    uint64_t marches;          /* voxel marches run (fine_steps / marches: steps per ray) */
    int vpl_count;             /* VPLs over all lights */
    int nonfinite_texels;      /* light texels read as 0 */
    /* multiresolution gather (params.multires > 0; else all 0): surface pixels whose value
     * came from level L (sum: the surface pixels), and the level-L texels gathered (level 0:
     * pixels), the flat ones and the halo that the bilateral windows read */
    uint64_t mres_pixels[ALVIS_MULTIRES_LEVELS_MAX + 1];
    uint64_t mres_gathered[ALVIS_MULTIRES_LEVELS_MAX + 1];
} alvis_render_stats;

/* ---- the gather formula (one VPL at one receiver; shared with GLSL) ----
 * Receiver x, unit normal n (facing the viewer). With d = y - x (y = v->position),
 *   r2 = d.d;  if r2 <= 1e-12: contribution 0 (guard)
 *   h = ln . (x - y)   (signed height of x over the light plane, ln = v->normal);
 *       one-sided light: h <= 0 gives 0; two-sided: h = |h|
 *   r = sqrt(r2);  cos_x = (n . d) / r;  cos_x <= 0 gives 0
 *   cos_y = h / r
 *   far field (r2 >= near_k^2 * area, or near field off):
 *       dest = power * (cos_x * cos_y / r2)      [scalar first, then times each channel]
 *   near field: dest = power * (G / area), G = alvis_polygon_cosine_integral of the rectangle
 *       P(s0,t0), P(s1,t0), P(s1,t1), P(s0,t1) at (x, n)  (finite for x on the light)
 * No visibility here: the caller multiplies by V. Returns 0 when the contribution is 0 (the
 * renderer counts those as skipped), 1 for the far field, 2 for the near field. NaN input gives
 * a 0 contribution. */
int alvis_gather_vpl(const alvis_light *light, const alvis_vpl *v, const float x[3],
                     const float n[3], int two_sided, int near_field, float near_k,
                     float dest[3]);

/* Filter weight of neighbour q for pixel p (shared with GLSL):
 *   w = max(0, 1 - |n_p . (x_q - x_p)| / (plane_tol * depth_p)) *
 *       (n_p . n_q > normal_min ? (n_p . n_q - normal_min) / (1 - normal_min) : 0)
 * The plane distance (not the raw depth difference) keeps a flat region's weights all 1, so a
 * tile window on a plane mixes every subset equally (no tile pattern). depth_p <= 0 or NaN
 * gives 0 (and the caller always gives the centre pixel weight 1). */
float alvis_filter_weight(const float xp[3], const float np[3], float depth_p, const float xq[3],
                          const float nq[3], float plane_tol, float normal_min);

/* ---- the CPU renderer ---- */

/* Pixel classes in the G-buffer. */
#define ALVIS_PIXEL_BACKGROUND 0
#define ALVIS_PIXEL_SURFACE 1
#define ALVIS_PIXEL_EMISSIVE 2

typedef struct alvis_gbuffer_texel {
    float position[3], normal[3], albedo[3];
    float depth;      /* distance along the primary ray */
    float emission[3];/* emissive pixels: radiance shown */
    int kind;         /* ALVIS_PIXEL_* */
} alvis_gbuffer_texel;

/* State of one frame; points into the caller's workspace. Read-only after alvis_cpu_prepare
 * except the per-row outputs (rows never overlap between threads). */
typedef struct alvis_cpu_frame {
    const alvis_scene *scene;
    alvis_render_params params;
    struct alvis_bvh *bvh;
    void *voxel; /* the voxel grid (alvis_voxel.h), NULL without voxel visibility */
    alvis_vpl *vpls;        /* per light: vpl_count[l] records after those of lights < l */
    int *vpl_count;
    alvis_vpl *fvpls;       /* per light: the VPLs merged 2 x 2 for F (ratio estimator) */
    int *fvpl_count;
    alvis_interleave *ilv;  /* per light */
    int *subset_first;      /* per light: ALVIS_SUBSET_MAX + 1 starts into that light's VPLs */
    alvis_gbuffer_texel *gbuf;
    float *irradiance;      /* width * height * 3: shadowed subset sums S */
    float *unshadowed;      /* width * height * 3: the same subsets unshadowed, U */
    float *f_samples;       /* ceil(w/2) * ceil(h/2) * 4: F at even pixels, rgb + valid */
    int nonfinite_texels;
    /* multiresolution gather (params.multires > 0, else NULL): the level each pixel's value
     * comes from (width * height), the texels of levels 1..multires (level L at
     * mres + mres_first[L], ceil(w / 2^L) * ceil(h / 2^L) of them, row-major) */
    unsigned char *mres_level;
    struct alvis_mres_texel *mres;
    size_t mres_first[ALVIS_MULTIRES_LEVELS_MAX + 1];
} alvis_cpu_frame;

/* Workspace bytes for a scene and params (0 when params are invalid). */
size_t alvis_cpu_workspace_size(const alvis_scene *scene, const alvis_render_params *params);

/* Builds everything shared by all rows: BVH, voxel grid, VPLs, subsets. ALVIS_E_ARGUMENT for bad
 * params or NULL, ALVIS_E_CAPACITY when size < alvis_cpu_workspace_size, ALVIS_E_NO_CAMERA. A
 * light whose selection fails (zero area) contributes nothing. */
alvis_status alvis_cpu_prepare(const alvis_scene *scene, const alvis_render_params *params,
                               void *workspace, size_t size, alvis_cpu_frame *dest);

/* G-buffer and gather for rows [y0, y1). stats (may be NULL) is added to, not cleared. With
 * params.multires > 0 only the G-buffer: the gather is alvis_cpu_multires_rows. */
void alvis_cpu_gather_rows(const alvis_cpu_frame *f, int y0, int y1, alvis_render_stats *stats);

/* Multiresolution gather (params.multires > 0; else nothing), after every row's
 * alvis_cpu_gather_rows, in two stages each over all rows before the next: stage 0 builds the
 * representative point and the flatness of each texel whose top row is in [y0, y1); stage 1
 * picks the levels, gathers the texels (and pixels) whose top row is in [y0, y1) that a
 * bilateral window reads, and counts into stats (may be NULL; added to). */
void alvis_cpu_multires_rows(const alvis_cpu_frame *f, int stage, int y0, int y1,
                             alvis_render_stats *stats);

/* Filter and composite rows [y0, y1) into rgb_dest (width * height * 3); needs every row's
 * gather done (the window reaches tile_h rows around; with multires, both multires stages). */
void alvis_cpu_composite_rows(const alvis_cpu_frame *f, int y0, int y1, float *rgb_dest);

/* Whole frame on one thread: prepare, gather, composite. stats may be NULL (it is cleared). */
alvis_status alvis_cpu_render(const alvis_scene *scene, const alvis_render_params *params,
                              void *workspace, size_t size, float *rgb_dest,
                              alvis_render_stats *stats);

#ifdef __cplusplus
}
#endif
#endif
