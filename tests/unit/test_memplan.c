/* The GL-free memory plan (gles/memplan.c): the bytes of each per-size buffer at 1920x1080
 * against the layout written out by hand (bytes a pixel of each target, the factor caches'
 * floats), the drop order under a budget and the refusal. */
#include <string.h>

#include "harness.h"
#include "memplan.h"

#define PX (1920ull * 1080ull)
#define FPX (960ull * 540ull) /* the F samples: the even pixels */

static void test_default_layout(void) {
    alvis_memory_plan m;
    /* The layout at the VPL counts of the presets before issue 15 (256 default, 512 high),
     * pinned here: the presets' own counts (128 / 224 since) are checked at the end. */
    alvis_renderer_desc d256;
    memset(&d256, 0, sizeof d256);
    d256.vpls = 256;
    CHECK(alvis_renderer_plan_bytes(&d256, 1920, 1080, 1, &m) == ALVIS_OK);
    /* default at 256 VPLs, tile 4 x 4 (16 a subset), ratio estimator, a 16 x 16 VPL grid merged
     * 2 x 2 (64 merged VPLs) */
    CHECK(m.item[ALVIS_MEMORY_GBUFFER].bytes == (16 + 8) * PX); /* RGBA32UI + RG32UI */
    CHECK(m.item[ALVIS_MEMORY_DEPTH].bytes == 4 * PX);
    CHECK(m.item[ALVIS_MEMORY_GATHER].bytes == 32 * PX);
    CHECK(m.item[ALVIS_MEMORY_VIS_BITS].bytes == 2 * PX); /* R16UI: 16 VPLs a subset */
    /* no refinement: the incremental re-march's second bits and copy of G-buffer target 0 */
    CHECK(m.item[ALVIS_MEMORY_VIS_BITS2].bytes == 2 * PX);
    CHECK(m.item[ALVIS_MEMORY_GBUFFER_PREV].bytes == 16 * PX);
    CHECK(m.item[ALVIS_MEMORY_OUTPUT].bytes == 16 * PX);
    CHECK(m.item[ALVIS_MEMORY_F_SAMPLES].bytes == 16 * FPX);
    CHECK(m.item[ALVIS_MEMORY_F_LIST].bytes == 16 + 16 * PX);
    CHECK(m.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 16 * 4 * PX);
    CHECK(m.item[ALVIS_MEMORY_F_FACTORS].bytes == 64 * 2 * FPX); /* halves */
    uint64_t sum = 0;
    for (int i = 0; i < ALVIS_MEMORY_ITEM_COUNT; i++) sum += m.item[i].bytes;
    CHECK(m.bytes == sum && m.dropped == 0 && m.fits);
    CHECK(m.required == sum - m.item[ALVIS_MEMORY_VIS_FACTORS].bytes -
                            m.item[ALVIS_MEMORY_F_FACTORS].bytes - m.item[ALVIS_MEMORY_F_LIST].bytes -
                            m.item[ALVIS_MEMORY_VIS_BITS2].bytes -
                            m.item[ALVIS_MEMORY_GBUFFER_PREV].bytes);
    printf("     default 1080p: %.1f bytes a pixel, %.1f MB\n", m.bytes_per_pixel, m.bytes / 1e6);
    /* half targets: S, U, the output and F in 8 bytes a texel */
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = 256;
    d.targets = ALVIS_TARGETS_HALF;
    alvis_memory_plan h;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_GATHER].bytes == 16 * PX && h.item[ALVIS_MEMORY_OUTPUT].bytes == 8 * PX);
    CHECK(h.item[ALVIS_MEMORY_F_SAMPLES].bytes == 8 * FPX);
    CHECK(h.targets == ALVIS_TARGETS_HALF && m.targets == ALVIS_TARGETS_FLOAT);
    /* refinement: a second copy of the bits. Two lights share the budget (issue 19) and deal
     * into one set of subsets: the bits and the visibility factors are the subset's over all
     * lights (16 VPLs, as one light's); F's factors follow the merged VPLs of two lights of
     * 128 each: an 8 x 16 grid each (clusters 4 x 4), 4 x 8 merged, 64 in all */
    d.targets = ALVIS_TARGETS_AUTO;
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
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(!h.item[ALVIS_MEMORY_F_SAMPLES].bytes && !h.item[ALVIS_MEMORY_F_LIST].bytes &&
          !h.item[ALVIS_MEMORY_F_FACTORS].bytes && h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 8 * 4 * PX);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == PX); /* R8UI: 8 VPLs a subset */
    /* high: 32 VPLs a subset, R32UI, with three lights as with one (they share the subset) */
    d.quality = ALVIS_QUALITY_HIGH;
    d.vpls = 512;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 3, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == 4 * PX);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].format == ALVIS_GLES_FMT_R32UI);
    CHECK(h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 32 * 4 * PX);
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == 4 * PX);
    /* no visibility cache (VPL centroids): the bits only as the gather's write target */
    d.flags = ALVIS_FLAG_VPL_CENTROID;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == PX && !h.item[ALVIS_MEMORY_VIS_FACTORS].bytes);
    CHECK(!h.item[ALVIS_MEMORY_VIS_BITS2].bytes && !h.item[ALVIS_MEMORY_GBUFFER_PREV].bytes);
    /* ALVIS_FLAG_NO_INCREMENTAL: neither copy */
    d.flags = ALVIS_FLAG_NO_INCREMENTAL;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(!h.item[ALVIS_MEMORY_VIS_BITS2].bytes && !h.item[ALVIS_MEMORY_GBUFFER_PREV].bytes);
    CHECK(h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 32 * 4 * PX);
    CHECK(alvis_renderer_plan_bytes(NULL, 0, 1, 1, &h) == ALVIS_E_ARGUMENT);
    /* the presets' own counts: default 128 VPLs (8 a subset: R8UI), high 224 (14: R16UI) */
    CHECK(alvis_renderer_plan_bytes(NULL, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == PX && h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 8 * 4 * PX);
    memset(&d, 0, sizeof d);
    d.quality = ALVIS_QUALITY_HIGH;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &h) == ALVIS_OK);
    CHECK(h.item[ALVIS_MEMORY_VIS_BITS].bytes == 2 * PX && h.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 14 * 4 * PX);
}

static void test_budget_order(void) {
    alvis_memory_plan all, m;
    CHECK(alvis_renderer_plan_bytes(NULL, 1920, 1080, 1, &all) == ALVIS_OK);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    uint64_t ff = all.item[ALVIS_MEMORY_F_FACTORS].bytes;
    d.gpu_budget = all.bytes;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == 0 && m.fits && m.bytes == all.bytes);
    d.gpu_budget = all.bytes - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == ALVIS_MEMORY_DROPPED_F_FACTORS && m.fits && m.bytes == all.bytes - ff);
    CHECK(m.item[ALVIS_MEMORY_F_FACTORS].dropped && !m.item[ALVIS_MEMORY_VIS_FACTORS].dropped);
    CHECK(!m.item[ALVIS_MEMORY_GBUFFER_PREV].dropped);
    d.gpu_budget = all.bytes - ff - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_VIS_CACHE));
    /* the incremental re-march's copies go with the cache they read */
    CHECK(m.item[ALVIS_MEMORY_VIS_BITS2].dropped && m.item[ALVIS_MEMORY_GBUFFER_PREV].dropped);
    CHECK(m.fits && m.bytes == all.required + all.item[ALVIS_MEMORY_F_LIST].bytes);
    /* then the F list */
    d.gpu_budget = all.required + all.item[ALVIS_MEMORY_F_LIST].bytes - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_VIS_CACHE |
                        ALVIS_MEMORY_DROPPED_F_LIST));
    CHECK(m.fits && m.bytes == all.required && m.targets == ALVIS_TARGETS_FLOAT);
    /* then half targets: S, U and the output at 8 bytes, F at 8 a sample */
    d.gpu_budget = all.required - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(m.dropped == (ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_VIS_CACHE |
                        ALVIS_MEMORY_DROPPED_F_LIST | ALVIS_MEMORY_DROPPED_FLOAT_TARGETS));
    CHECK(m.fits && m.targets == ALVIS_TARGETS_HALF && m.bytes == all.required - 24 * PX - 8 * FPX);
    /* the kiosk case: default at 1080p in 128 MB (the scene's few MB on top) */
    d.gpu_budget = 128000000;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    printf("     default 1080p in 128 MB: %.1f MB, %.1f bytes a pixel, dropped 0x%x\n",
           m.bytes / 1e6, m.bytes_per_pixel, m.dropped);
    CHECK(m.fits && m.bytes <= 120000000);
    /* forced float targets stay float: refused */
    d.targets = ALVIS_TARGETS_FLOAT;
    d.gpu_budget = all.required - 1;
    CHECK(alvis_renderer_plan_bytes(&d, 1920, 1080, 1, &m) == ALVIS_OK);
    CHECK(!m.fits && m.targets == ALVIS_TARGETS_FLOAT);
}

int main(void) {
    RUN(test_default_layout);
    RUN(test_budget_order);
    TEST_MAIN_END();
}
