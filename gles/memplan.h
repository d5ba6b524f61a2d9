/* alvis gles: the memory plan (memplan.c), GL-free: the formats and bytes of every per-size
 * buffer the renderer allocates, and what a GPU budget drops. pass_targets.c and pass_gather.c
 * allocate exactly what the plan lists; alvis_renderer_gpu_bytes reports it. */
#ifndef ALVIS_GLES_MEMPLAN_H
#define ALVIS_GLES_MEMPLAN_H

#include "alvis.h"
#include "alvis_render.h"
#include "alvis_vpl.h"

/* vec4s of the merged-VPL uniform block: 3 per merged VPL, 64 KB (the GLES minimum is 16 KB: a
 * driver with less gets a shader error at create) */
#define ALVIS_GLES_COMPACT_VEC4 4096
/* merged VPLs one binding of that block holds: F sums more chunk by chunk (one draw or
 * dispatch each), which also keeps each invocation's loop well under llvmpipe's 65535
 * iterations (a merged VPL: at most 13 with the near-field integral) */
#define ALVIS_GLES_F_CHUNK (ALVIS_GLES_COMPACT_VEC4 / 3)
/* the Lights uniform block (unshadowed_lib.glsl): 4 vec4s a light for ALVIS_LIGHTS_MAX (64)
 * lights, 4 KB, a scene buffer (alvis_gles__scene_bytes) */
#define ALVIS_GLES_LIGHTS_BLOCK_BYTES (ALVIS_LIGHTS_MAX * 64)

/* GL internal formats by value (this file includes no GL header) */
#define ALVIS_GLES_FMT_RGBA32F 0x8814u
#define ALVIS_GLES_FMT_RGBA16F 0x881Au
#define ALVIS_GLES_FMT_RGBA32UI 0x8D70u
#define ALVIS_GLES_FMT_RG32UI 0x823Cu
#define ALVIS_GLES_FMT_DEPTH24_STENCIL8 0x88F0u
#define ALVIS_GLES_FMT_R8UI 0x8232u
#define ALVIS_GLES_FMT_RG8UI 0x8238u
#define ALVIS_GLES_FMT_RGBA8UI 0x8D7Cu
#define ALVIS_GLES_FMT_R16UI 0x8234u
#define ALVIS_GLES_FMT_RG16UI 0x823Au
#define ALVIS_GLES_FMT_RGBA16UI 0x8D76u
#define ALVIS_GLES_FMT_R32UI 0x8236u
/* the G-buffer's two targets (layout: shaders/common.glsl): position + octahedral normal,
 * colour + distance */
#define ALVIS_GLES_GBUF_FMT0 ALVIS_GLES_FMT_RGBA32UI
#define ALVIS_GLES_GBUF_FMT1 ALVIS_GLES_FMT_RG32UI
/* the incremental re-march's copy of G-buffer target 0: a 32-bit hash of it (gprev_fs.glsl) */
#define ALVIS_GLES_GPREV_FMT ALVIS_GLES_FMT_R32UI
/* the F-fallback list's entries with one merged-VPL chunk: one for every ALVIS_GLES_F_LIST_DIV
 * pixels less the two its header and overflow command take (2 bytes a pixel in all), at least
 * ALVIS_GLES_F_LIST_MIN, at most one a pixel (the demo lists 13% of its pixels at 320x180,
 * 8.7% at 640x360, fewer at larger sizes); when a pixel finds it full the plain filter (F
 * evaluated in the filter) draws the frame's image again (filter_fs.glsl, pass_filter.c), so
 * the image never depends on the bound */
#define ALVIS_GLES_F_LIST_DIV 8
/* llvmpipe ends every loop of an invocation after 65535 iterations in all: a gather pass holds
 * at most this many march iterations (pass_gather.c splits the subset into passes by it; the
 * plan counts the passes for the targets' format) */
#define ALVIS_GLES_GATHER_LOOP_BUDGET 48000
/* From this grid resolution the gather marches over the levels by default: measured on
 * llvmpipe (demo 320x180, 1 thread, no classes, 5 frames: CPU s, fine vs hierarchical) 128:
 * 2.1 vs 3.2, 256: 3.1 vs 3.4, 384: 4.6 vs 4.1, 512: 5.7-6.8 vs 3.8-4.4. A hierarchical step
 * costs several fine ones there (SIMD lanes run the jump arithmetic together). */
#define ALVIS_GLES_LEVELS_MIN_RES 384
/* Levels the renderer uses for desc flags and a grid resolution: 0 (the fine march) with
 * ALVIS_FLAG_FINE_MARCH or below ALVIS_GLES_LEVELS_MIN_RES without ALVIS_FLAG_HIER_MARCH, and
 * none where they would add a gather pass at vpls_per_subset (that would cost the visibility
 * cache). */
int alvis_gles_voxel_levels_wanted(unsigned flags, int voxel_res, int vpls_per_subset);
#define ALVIS_GLES_F_LIST_MIN 8192
/* with desc.multires > 0 at least one entry for every ALVIS_GLES_F_LIST_DIV_MRES pixels */
#define ALVIS_GLES_F_LIST_DIV_MRES 1

typedef struct alvis_gles_mem_input {
    alvis_render_params p; /* the resolved parameters (alvis_desc_params) */
    int w, h;
    int half;          /* RGBA16F float targets (auto on a driver that renders them) */
    int auto_float;    /* targets auto on a driver with RGBA32F and its blending: a gather of
                          ALVIS_GATHER_PASSES_FLOAT passes or more takes RGBA32F */
    int half_ok;       /* the budget may switch float targets to RGBA16F */
    int lights;        /* the scene's lights (>= 1) */
    int most;          /* VPLs of the largest subset over all lights (the visibility factors
                          per pixel) */
    int most_bound;    /* the most a subset over all lights can hold (the bits' format) */
    int merged;        /* merged VPLs over all lights (the F factors per sample) */
    int f_chunks;      /* merged-VPL chunks of F (> 1: the list keeps partial sums) */
    int vis_cache;     /* the visibility cache is enabled (fixed VPLs, <= 32 a subset) */
    int refine;        /* progressive refinement (a second copy of the bits) */
    int incremental;   /* the incremental re-march (a second copy of the bits, a G-buffer copy) */
    int list;          /* the F list exists (fragment storage buffers, ratio estimator) */
    int ssbo;          /* fragment storage buffers (the multires gather lists its pixels) */
    int keep_factors;  /* ALVIS_FLAG_KEEP_FACTORS with the cache: the factors kept per pixel */
    uint64_t scene_bytes; /* the scene's buffers but the voxel grid (planned here) */
    uint64_t budget;   /* 0: none */
    /* the voxel grid, a scene buffer the budget lowers as its last step: the resolution
     * wanted (0: no grid), its bounds at a resolution (vox_bounds, or vox_min / vox_max for
     * every resolution), copies (2: the static meshes' voxels in a buffer of their own) and
     * the occupancy levels built over it (0: none) */
    int vox_res;
    float vox_min[3], vox_max[3];
    void (*vox_bounds)(const void *ctx, int res, float lo[3], float hi[3]);
    const void *vox_ctx;
    int vox_copies;
    int vox_levels;
    int vox_unknown;   /* no scene (alvis_renderer_plan_bytes): the grid's bytes are not
                          counted, its passes are a cube's */
} alvis_gles_mem_input;

/* Fills *out: the items and their bytes, then while over the budget drops the F factors, the
 * incremental re-march's copies, the rest of the visibility cache (kept factors, refinement's
 * second bits), the F list, then plans half targets (half_ok), then lowers the voxel grid to
 * the largest resolution (ALVIS_VOXEL_RES_BUDGET_STEP steps, down to
 * ALVIS_VOXEL_RES_BUDGET_MIN) at which that sequence fits; out->fits 0 when even the lowest is
 * over (out is then the plan at the lowest). */
void alvis_gles__memplan(const alvis_gles_mem_input *in, alvis_memory_plan *out);

/* The input of the pre-create query (alvis_renderer_plan_bytes): lights square lights of equal
 * power sharing the budget. */
void alvis_gles__mem_input_from_desc(const alvis_renderer_desc *d, int w, int h, int lights,
                                     alvis_gles_mem_input *in);

/* The visibility cache's condition: fixed VPLs, voxel visibility, skipping on, <= 32 VPLs a
 * subset (renderer.c resolves it from here). */
int alvis_gles__vis_cache_enabled(const alvis_renderer_desc *d, const alvis_render_params *p);

/* The visibility bits' format: the smallest integer format holding a bit per VPL of the pixel's
 * subset over all lights (issue 19: light l's VPL j is bit jb + j, jb the subset's VPLs of the
 * lights before l): R8UI, R16UI, R32UI for up to 8, 16, 32, then RG32UI, RGBA32UI (the gather
 * keeps at most 128); R8UI when the cache is off (the gather writes them, nothing reads them). */
unsigned alvis_gles__vis_bits_format(int vis_cache, int most_bound);

/* Bytes of the voxel grid at res over lo..hi with its copies and levels (0: no grid there);
 * *res_sum: the grid's res[0] + res[1] + res[2] (the march's bound). */
uint64_t alvis_gles__voxel_bytes(const float lo[3], const float hi[3], int res, int copies,
                                 int levels, int *res_sum);

/* The gather's passes: most VPLs a subset, march_bound iterations a march (1: no grid). */
int alvis_gles__gather_pass_count(int most, int march_bound);

/* Entries of the F-fallback list at w x h with f_chunks merged-VPL chunks. */
uint64_t alvis_gles__f_list_capacity(int w, int h, int f_chunks);
/* The multiresolution gather's target bytes at w x h with `levels` levels, targets of fb bytes
 * a texel, with (ssbo 1) or without the compact list (pass_multires.c allocates exactly these) */
uint64_t alvis_gles__multires_bytes(int w, int h, int levels, int fb, int ssbo);

/* Bytes per texel of a format of the table above (0 for an unknown one). */
int alvis_gles__format_bytes(unsigned format);

#endif
