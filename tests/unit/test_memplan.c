/* The GL-free memory plan (gles/memplan.c): the bytes of each per-size buffer at 1920x1080
 * against the layout written out by hand (bytes a pixel of each target, the factor caches'
 * floats, the F list's bound), the issue-18 target (<= 96 bytes a pixel at default), the drop
 * order under a budget (the 128 MB kiosk case at 1080p) and the refusal. */
#include <string.h>

#include "harness.h"
#include "memplan.h"

#define PX (1920ull * 1080ull)
#define FPX (960ull * 540ull) /* the F samples: the even pixels */

/* the F list's entries with one merged-VPL chunk: an 8th of the pixels less 2 (its 32 bytes
 * of header: 2 bytes a pixel in all), at least 8192, at most one a pixel */
static void test_f_list_bound(void) {
    CHECK(alvis_gles__f_list_capacity(1920, 1080, 1) == PX / 8 - 2);
    CHECK(alvis_gles__f_list_capacity(1921, 1080, 1) == 1921ull * 1080 / 8 - 2);
    CHECK(alvis_gles__f_list_capacity(320, 240, 1) == 320 * 240 / 8 - 2);
    CHECK(alvis_gles__f_list_capacity(320, 180, 1) == 8192);
    CHECK(alvis_gles__f_list_capacity(64, 48, 1) == 64 * 48); /* never more than the pixels */
    CHECK(alvis_gles__f_list_capacity(1920, 1080, 2) == PX);  /* partial sums: every pixel */
}

static void test_default_layout(void) {
    alvis_memory_plan m;
    /* The layout at 256 VPLs (the default preset's count before issue 15 retuned the presets to
     * 512 voxels), pinned here; the presets' own counts (128 / 224 since) are checked at the
     * end. */
    alvis_renderer_desc d256;
    memset(&d256, 0, sizeof d256);
    d256.vpls = 256;
    CHECK(alvis_renderer_plan_bytes(&d256, 1920, 1080, 1, &m) == ALVIS_OK);
    /* default at 256 VPLs: tile 4 x 4 (16 a subset), ratio estimator, a 16 x 16 VPL grid merged
     * 2 x 2 (64 merged VPLs), targets auto = RGBA16F */
    CHECK(m.item[ALVIS_MEMORY_GBUFFER].bytes == (16 + 8) * PX); /* RGBA32UI + RG32UI */
    CHECK(m.item[ALVIS_MEMORY_DEPTH].bytes == 4 * PX);
    CHECK(m.item[ALVIS_MEMORY_GATHER].bytes == 2 * 8 * PX); /* S, U: RGBA16F */
    CHECK(m.item[ALVIS_MEMORY_GATHER].format == ALVIS_GLES_FMT_RGBA16F);
    CHECK(m.item[ALVIS_MEMORY_VIS_BITS].bytes == 2 * PX); /* R16UI: 16 VPLs a subset */
    /* no refinement: the incremental re-march's second bits and the hash of G-buffer target 0 */
    CHECK(m.item[ALVIS_MEMORY_VIS_BITS2].bytes == 2 * PX);
    CHECK(m.item[ALVIS_MEMORY_GBUFFER_PREV].bytes == 4 * PX);
    CHECK(m.item[ALVIS_MEMORY_GBUFFER_PREV].format == ALVIS_GLES_FMT_R32UI);
    CHECK(m.item[ALVIS_MEMORY_OUTPUT].bytes == 8 * PX);
    CHECK(m.item[ALVIS_MEMORY_F_SAMPLES].bytes == 8 * FPX);
    CHECK(m.item[ALVIS_MEMORY_F_LIST].bytes == 2 * PX); /* the bound */
    CHECK(m.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 0); /* computed again, not kept */
    CHECK(m.item[ALVIS_MEMORY_F_FACTORS].bytes == 64 * 2 * FPX); /* halves */
    uint64_t sum = 0;
    for (int i = 0; i < ALVIS_MEMORY_ITEM_COUNT; i++) sum += m.item[i].bytes;
    CHECK(m.bytes == sum && m.dropped == 0 && m.fits && m.targets == ALVIS_TARGETS_HALF);
    /* at 256 VPLs, by hand: 24 + 4 + 16 + 2 +
     * 2 + 4 + 8 + 2 (F samples) + 2 (list, its header and overflow command included) + 32 (F
     * factors) = 96 */
    CHECK(m.bytes == 96 * PX);
    CHECK(m.required == sum - m.item[ALVIS_MEMORY_F_FACTORS].bytes - m.item[ALVIS_MEMORY_F_LIST].bytes -
                            m.item[ALVIS_MEMORY_VIS_BITS2].bytes -
                            m.item[ALVIS_MEMORY_GBUFFER_PREV].bytes);
    printf("     default 1080p: %.1f bytes a pixel, %.1f MB\n", m.bytes_per_pixel, m.bytes / 1e6);
    /* float targets: S, U, the output and F in 16 bytes a texel */
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = 256;
    d.targets = ALVIS_TARGETS_FLOAT;
    alvis_memory_plan h;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_GATHER].bytes == 32 * PX && h.item[ALVIS_MEMORY_OUTPUT].bytes == 16 * PX);
    CHECK(h.item[ALVIS_MEMORY_F_SAMPLES].bytes == 16 * FPX && h.targets == ALVIS_TARGETS_FLOAT);
    CHECK(h.bytes == m.bytes + 24 * PX + 8 * FPX);
    d.targets = ALVIS_TARGETS_HALF;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK && h.bytes == m.bytes);
    /* ALVIS_FLAG_KEEP_FACTORS: a float per subset VPL kept */
    d.targets = ALVIS_TARGETS_AUTO;
    d.flags = ALVIS_FLAG_KEEP_FACTORS;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 16 * 4 * PX && h.bytes == m.bytes + 64 * PX);
    /* refinement: a second copy of the bits. Two lights share the budget (issue 19) and deal
     * into one set of subsets: the bits and the visibility factors are the subset's over all
     * lights (16 VPLs, as one light's); F's factors follow the merged VPLs of two lights of
     * 128 each: an 8 x 16 grid each (clusters 4 x 4), 4 x 8 merged, 64 in all */
    d.refine_steps = 4;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 2, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS2].bytes == 2 * PX); /* R16UI: the subset's 16 bits */
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].format == ALVIS_GLES_FMT_R16UI);
    CHECK(h.item[ALVIS_MEMORY_GBUFFER_PREV].bytes == 0);  /* refinement: no incremental */
    CHECK(h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 16 * 4 * PX);
    CHECK(h.item[ALVIS_MEMORY_F_FACTORS].bytes == 64 * 2 * FPX);
    /* 64 lights of 4 VPLs each (256): a 2 x 2 grid each, one merged VPL each; 3 lights of
     * 86, 85, 85: 8 x 8 grids (4 x 4 aligned), 16 merged each, 48 */
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 3, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_F_FACTORS].bytes == 48 * 2 * FPX);
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 64, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 16 * 4 * PX);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == 2 * PX);
    CHECK(h.item[ALVIS_MEMORY_F_FACTORS].bytes == 64 * 2 * FPX);
    /* the paper filter (fast): no F, no list, no F factors */
    memset(&d, 0, sizeof d);
    d.quality = ALVIS_QUALITY_FAST;
    d.flags = ALVIS_FLAG_KEEP_FACTORS;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(!h.item[ALVIS_MEMORY_F_SAMPLES].bytes && !h.item[ALVIS_MEMORY_F_LIST].bytes &&
          !h.item[ALVIS_MEMORY_F_FACTORS].bytes && h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 8 * 4 * PX);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == PX); /* R8UI: 8 VPLs a subset */
    /* high at 512 VPLs (its count before issue 15): 32 VPLs a subset, R32UI, with three lights
     * as with one (they share the subset) */
    d.quality = ALVIS_QUALITY_HIGH;
    d.vpls = 512;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 3, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == 4 * PX);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].format == ALVIS_GLES_FMT_R32UI);
    CHECK(h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 32 * 4 * PX);
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == 4 * PX);
    /* no visibility cache (VPL centroids): the bits only as the gather's write target */
    d.flags = ALVIS_FLAG_VPL_CENTROID | ALVIS_FLAG_KEEP_FACTORS;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == PX && !h.item[ALVIS_MEMORY_VIS_FACTORS].bytes);
    CHECK(!h.item[ALVIS_MEMORY_VIS_BITS2].bytes && !h.item[ALVIS_MEMORY_GBUFFER_PREV].bytes);
    /* ALVIS_FLAG_NO_INCREMENTAL: neither copy */
    d.flags = ALVIS_FLAG_NO_INCREMENTAL | ALVIS_FLAG_KEEP_FACTORS;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(!h.item[ALVIS_MEMORY_VIS_BITS2].bytes && !h.item[ALVIS_MEMORY_GBUFFER_PREV].bytes);
    CHECK(h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 32 * 4 * PX);
    CHECK(alvis_renderer_plan_bytes(NULL, 0, 1, 1, &h) == ALVIS_E_ARGUMENT);
    /* the presets' own counts. Default 128 VPLs: 8 a subset (R8UI bits, R8UI second bits), an
     * 8 x 16 grid merged to 32 (16 B/px of F factors): 96 - 1 - 1 - 16 = 78 bytes a pixel, the
     * issue-18 target (<= 96 bytes a pixel, <= 200 MB at 1080p) with room. High 224: 14 a subset
     * (R16UI). */
    CHECK(alvis_renderer_plan_bytes(NULL, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == PX && h.item[ALVIS_MEMORY_VIS_BITS2].bytes == PX);
    CHECK(h.item[ALVIS_MEMORY_F_FACTORS].bytes == 32 * 2 * FPX);
    CHECK(h.bytes == m.bytes - 18 * PX);
    CHECK(h.bytes_per_pixel <= 96.0 && h.bytes <= 200000000);
    printf("     default preset 1080p: %.1f bytes a pixel, %.1f MB\n", h.bytes_per_pixel, h.bytes / 1e6);
    memset(&d, 0, sizeof d);
    d.quality = ALVIS_QUALITY_HIGH;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == 2 * PX);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].format == ALVIS_GLES_FMT_R16UI);
}

static void test_budget_order(void) {
    alvis_memory_plan all, m;
    /* at 256 VPLs, the default's count when these sums were written (see test_default_layout);
     * the kiosk case at the preset's own count follows at the end */
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = 256;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &all) == ALVIS_OK);
    uint64_t ff = all.item[ALVIS_MEMORY_F_FACTORS].bytes, fl = all.item[ALVIS_MEMORY_F_LIST].bytes;
    uint64_t ic = all.item[ALVIS_MEMORY_VIS_BITS2].bytes + all.item[ALVIS_MEMORY_GBUFFER_PREV].bytes;
    CHECK(ff == 64 * 2 * FPX && ic == 6 * PX && fl == 2 * PX);
    d.gpu_budget = all.bytes;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == 0 && m.fits && m.bytes == all.bytes);
    d.gpu_budget = all.bytes - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == ALVIS_MEMORY_DROPPED_F_FACTORS && m.fits && m.bytes == all.bytes - ff);
    CHECK(m.item[ALVIS_MEMORY_F_FACTORS].dropped && !m.item[ALVIS_MEMORY_GBUFFER_PREV].dropped);
    /* then the incremental re-march's copies; the visibility cache itself (the bits) stays */
    d.gpu_budget = all.bytes - ff - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL));
    CHECK(m.item[ALVIS_MEMORY_VIS_BITS2].dropped && m.item[ALVIS_MEMORY_GBUFFER_PREV].dropped);
    CHECK(m.fits && m.bytes == all.bytes - ff - ic && m.bytes == all.required + fl);
    /* then the F list */
    d.gpu_budget = all.required + fl - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL |
                        ALVIS_MEMORY_DROPPED_F_LIST));
    CHECK(m.fits && m.bytes == all.required && m.bytes == 56 * PX);
    /* under what the size needs: refused (the targets are already halves) */
    d.gpu_budget = all.required - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(!m.fits && m.bytes == all.required && m.required == all.required);
    /* the kiosk case: default at 1080p in 128 MB (the scene's few MB on top): the F
     * factors and the incremental copies go, 58 bytes a pixel */
    d.gpu_budget = 128000000;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    printf("     default 1080p in 128 MB: %.1f MB, %.1f bytes a pixel, dropped 0x%x\n",
           m.bytes / 1e6, m.bytes_per_pixel, m.dropped);
    CHECK(m.fits && m.bytes == 56 * PX + fl && m.bytes <= 121000000);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL));
    /* kept factors (ALVIS_FLAG_KEEP_FACTORS) go with the rest of the visibility cache, after
     * the incremental copies */
    d.flags = ALVIS_FLAG_KEEP_FACTORS;
    d.gpu_budget = 0;
    alvis_memory_plan k;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &k) == ALVIS_OK);
    uint64_t vf = k.item[ALVIS_MEMORY_VIS_FACTORS].bytes;
    CHECK(vf == 64 * PX && k.bytes == all.bytes + vf && k.required == all.required);
    d.gpu_budget = k.bytes - ff - ic - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL |
                        ALVIS_MEMORY_DROPPED_VIS_CACHE));
    CHECK(m.fits && m.bytes == all.required + fl);
    /* refinement's second bits are the cache's: they go with it, not as incremental copies */
    d.refine_steps = 4;
    d.gpu_budget = 0;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &k) == ALVIS_OK);
    d.gpu_budget = k.bytes - ff - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_VIS_CACHE));
    CHECK(m.item[ALVIS_MEMORY_VIS_BITS2].dropped && m.bytes == all.required + fl);
    /* float targets (a driver without halves: targets auto takes RGBA32F there): halves are
     * the last step before refusing */
    alvis_gles_mem_input in;
    memset(&d, 0, sizeof d);
    d.vpls = 256;
    alvis_gles__mem_input_from_desc(&d, 1920, 1080, 1, &in);
    in.half = 0;
    in.half_ok = 1;
    in.budget = 0;
    alvis_gles__memplan(&in, &k);
    CHECK(k.targets == ALVIS_TARGETS_FLOAT && k.required == all.required + 24 * PX + 8 * FPX);
    in.budget = k.required - 1;
    alvis_gles__memplan(&in, &m);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL |
                        ALVIS_MEMORY_DROPPED_F_LIST | ALVIS_MEMORY_DROPPED_FLOAT_TARGETS));
    CHECK(m.fits && m.targets == ALVIS_TARGETS_HALF && m.bytes == all.required);
    /* forced float targets stay float: refused */
    d.targets = ALVIS_TARGETS_FLOAT;
    d.gpu_budget = k.required - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(!m.fits && m.targets == ALVIS_TARGETS_FLOAT);
    /* the kiosk case at the default preset's own count (128 VPLs): 78 bytes a pixel in all; in
     * 128 MB the F factors (16 B/px) go: 62 bytes a pixel, 128.6 MB would not fit, so the
     * incremental copies (1 + 4) go too: 57 */
    memset(&d, 0, sizeof d);
    d.gpu_budget = 128000000;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    printf("     default preset 1080p in 128 MB: %.1f MB, %.1f bytes a pixel, dropped 0x%x\n",
           m.bytes / 1e6, m.bytes_per_pixel, m.dropped);
    CHECK(m.fits && m.bytes <= 128000000 && m.bytes == 57 * PX);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL));
}

/* words of a grid of a x b x c voxels: a bit each, 32 along the third axis a word */
static uint64_t words3(uint64_t a, uint64_t b, uint64_t c) { return a * b * ((c + 31) / 32); }

/* The unit cube's grid at r voxels (every axis r: the longest, padding included), by hand: its
 * words, and with levels the levels' buffer (a copy of the grid, then each level halving every
 * axis, rounded up) */
static uint64_t cube_bytes(uint64_t r, int levels) {
    uint64_t fine = words3(r, r, r), lv = 0, q = r;
    for (int l = 0; l < levels; l++) {
        q = (q + 1) / 2;
        lv += words3(q, q, q);
    }
    return 4 * (fine + (levels ? fine + lv : 0));
}

/* The budget's last step: the voxel grid lowered to the largest resolution (steps of 32) at
 * which the size fits, its bytes by the formula above; refused when even 128 is over. */
static void test_grid_step(void) {
    /* by hand: 512^3 / 32 words, twice (the levels' copy), + 256^3/32 + 128^3/32 + 64^2 x 2 +
     * 32^2 + 16^2 (the levels' 5) */
    CHECK(cube_bytes(512, 5) == 4ull * (2 * 4194304 + 524288 + 65536 + 8192 + 1024 + 256));
    CHECK(cube_bytes(384, 0) == 4ull * 384 * 384 * 12);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    alvis_gles_mem_input in;
    alvis_gles__mem_input_from_desc(&d, 1920, 1080, 1, &in);
    /* the default preset: 512 voxels, marched over 5 levels (8 VPLs a subset: one pass) */
    CHECK(in.vox_res == 512 && in.vox_levels == 5 && in.vox_unknown && in.vox_copies == 1);
    int rs = 0;
    CHECK(alvis_gles__voxel_bytes(in.vox_min, in.vox_max, 512, 1, 5, &rs) == cube_bytes(512, 5));
    CHECK(rs == 3 * 512);
    /* a dynamic mesh: the static meshes' copy; no levels */
    CHECK(alvis_gles__voxel_bytes(in.vox_min, in.vox_max, 448, 2, 0, &rs) == 2 * cube_bytes(448, 0));
    /* a flat scene 4 x 2 x 4 at 512: 510 cells of 4/510 along x and z, 255 along y, a cell of
     * padding each side: 512 x 257 x 512 */
    const float flo[3] = {-2, 0, -2}, fhi[3] = {2, 2, 2};
    CHECK(alvis_gles__voxel_bytes(flo, fhi, 512, 1, 0, &rs) == 4 * words3(512, 257, 512));
    CHECK(rs == 512 + 257 + 512);
    /* without a scene (alvis_renderer_plan_bytes) the grid is not counted */
    alvis_memory_plan all, m;
    alvis_gles__memplan(&in, &all);
    CHECK(all.voxel_res == 512 && all.voxel_bytes == 0 && all.scene_bytes == 0 && all.gather_passes == 1);
    /* with the unit cube as the scene */
    in.vox_unknown = 0;
    alvis_gles__memplan(&in, &all);
    CHECK(all.voxel_res == 512 && all.voxel_bytes == cube_bytes(512, 5));
    CHECK(all.scene_bytes == all.voxel_bytes && !all.dropped && all.fits);
    /* the caches go first: room for all but a byte drops the F factors only */
    in.budget = all.bytes + all.voxel_bytes - 1;
    alvis_gles__memplan(&in, &m);
    CHECK(m.fits && m.voxel_res == 512 && m.dropped == ALVIS_MEMORY_DROPPED_F_FACTORS);
    /* every cache dropped and the grid at 384 exactly: 384 (416 and up are over) */
    in.budget = all.required + cube_bytes(384, 5);
    alvis_gles__memplan(&in, &m);
    printf("     1080p, the unit cube's grid in %.1f MB: %d voxels, %.1f MB, dropped 0x%x\n",
           in.budget / 1e6, m.voxel_res, m.voxel_bytes / 1e6, m.dropped);
    CHECK(m.fits && m.voxel_res == 384 && m.voxel_bytes == cube_bytes(384, 5));
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL |
                        ALVIS_MEMORY_DROPPED_F_LIST | ALVIS_MEMORY_DROPPED_VOXEL_RES));
    CHECK(m.bytes == all.required && m.scene_bytes == m.voxel_bytes);
    in.budget--;
    alvis_gles__memplan(&in, &m);
    CHECK(m.fits && m.voxel_res == 352 && m.voxel_bytes == cube_bytes(352, 5));
    /* the lowest grid: 128 fits to the byte, one byte less is refused (at 128) */
    in.budget = all.required + cube_bytes(128, 5);
    alvis_gles__memplan(&in, &m);
    CHECK(m.fits && m.voxel_res == ALVIS_VOXEL_RES_BUDGET_MIN && m.voxel_bytes == cube_bytes(128, 5));
    in.budget--;
    alvis_gles__memplan(&in, &m);
    CHECK(!m.fits && m.voxel_res == 128 && (m.dropped & ALVIS_MEMORY_DROPPED_VOXEL_RES));
    CHECK(m.required + m.scene_bytes == in.budget + 1);
}

/* targets auto by the gather's passes: VPLs a subset over the VPLs a pass holds
 * (ALVIS_GLES_GATHER_LOOP_BUDGET / (march bound + 32)), RGBA32F from ALVIS_GATHER_PASSES_FLOAT */
static void test_auto_passes(void) {
    /* the unit cube at 512 voxels, 5 levels: a march of 2 x (3 x 512 + 3) = 3078 iterations,
     * 48000 / 3110 = 15 VPLs a pass */
    CHECK(alvis_gles__gather_pass_count(8, 2 * (3 * 512 + 3)) == 1);
    CHECK(alvis_gles__gather_pass_count(60, 2 * (3 * 512 + 3)) == 4);
    CHECK(alvis_gles__gather_pass_count(45, 2 * (3 * 512 + 3)) == 3);
    CHECK(alvis_gles__gather_pass_count(1, 1) == 1 && alvis_gles__gather_pass_count(1000000, 100000) == 1000000);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    alvis_memory_plan m;
    /* the default preset: 8 a subset, one pass: halves */
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.gather_passes == 1 && m.targets == ALVIS_TARGETS_HALF);
    /* 960 VPLs: 60 a subset of the 4 x 4 tile; the fine march at 512 (the levels would add a
     * pass): 48000 / (1539 + 32) = 30 a pass, 2 passes, halves; 1920: 4 passes, floats (24 B/px
     * of S, U and the output more, 8 a quarter pixel of F) */
    d.vpls = 960;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.gather_passes == 2 && m.targets == ALVIS_TARGETS_HALF);
    uint64_t half_bytes = m.item[ALVIS_MEMORY_GATHER].bytes + m.item[ALVIS_MEMORY_OUTPUT].bytes;
    d.vpls = 1920;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.gather_passes == 4 && m.targets == ALVIS_TARGETS_FLOAT);
    CHECK(m.item[ALVIS_MEMORY_GATHER].format == ALVIS_GLES_FMT_RGBA32F);
    CHECK(m.item[ALVIS_MEMORY_GATHER].bytes + m.item[ALVIS_MEMORY_OUTPUT].bytes == 2 * half_bytes);
    /* forced halves stay halves; a budget takes halves back before lowering the grid */
    d.targets = ALVIS_TARGETS_HALF;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK && m.targets == ALVIS_TARGETS_HALF);
    d.targets = ALVIS_TARGETS_AUTO;
    alvis_memory_plan f;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &f) == ALVIS_OK);
    d.gpu_budget = f.required - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.fits && m.targets == ALVIS_TARGETS_HALF && (m.dropped & ALVIS_MEMORY_DROPPED_FLOAT_TARGETS));
}

int main(void) {
    RUN(test_f_list_bound);
    RUN(test_default_layout);
    RUN(test_budget_order);
    RUN(test_grid_step);
    RUN(test_auto_passes);
    TEST_MAIN_END();
}
