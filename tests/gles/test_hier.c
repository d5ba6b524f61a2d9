/* GLES occupancy levels and hierarchical march on llvmpipe (EGL surfaceless): the levels the
 * compute pass builds equal core's alvis_voxel_hier_build of the same grid word for word; the
 * gather's hierarchical march gives the fine march's images bit for bit (ALVIS_FLAG_FINE_MARCH
 * builds the gathers with the fine vox_march), with the coarse classes and without, at several
 * resolutions; and it stays within the usual tolerance of the CPU renderer. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_context.h"
#include "alvis_voxel.h"
#include "gles_vs_cpu.h"
#include "harness.h"
#include "renderer_internal.h"

static alvis_context *ctx;

static void levels_equal(int res, alvis_voxelizer which) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    if (!s) return;
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = res;
    d.voxelizer = which;
    d.flags = ALVIS_FLAG_NO_COARSE | ALVIS_FLAG_HIER_MARCH;
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    float *img = render(r, 32, 24, NULL);
    CHECK(img != NULL);
    size_t cap = 1u << 23;
    uint32_t *gw = calloc(cap, 4), *hw = calloc(cap, 4);
    alvis_voxel_grid g;
    alvis_voxel_hier h;
    CHECK(gw && hw && alvis_gles__read_voxels(r, gw, cap, &g) == ALVIS_OK);
    CHECK(alvis_voxel_hier_build(&g, ALVIS_VOXEL_HIER_LEVELS_DEFAULT, hw, cap, &h) == ALVIS_OK);
    /* the buffer: a copy of the fine grid (level 0), then the levels */
    CHECK(r->vox.levels.layout.levels == h.levels &&
          r->vox.levels.ssbo_words == g.word_count + h.word_count);
    size_t diff = 0, set = 0, n = g.word_count + h.word_count;
    if (r->vox.levels.ssbo && r->vox.levels.ssbo_words == n) {
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vox.levels.ssbo);
        const uint32_t *m = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0, (GLsizeiptr)(n * 4),
                                             GL_MAP_READ_BIT);
        CHECK(m != NULL);
        for (size_t i = 0; m && i < n; i++) {
            uint32_t want = i < g.word_count ? gw[i] : hw[i - g.word_count];
            uint32_t x = m[i] ^ want, y = want;
            while (x) { diff += x & 1u; x >>= 1; }
            while (y) { set += y & 1u; y >>= 1; }
        }
        if (m) glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
    }
    printf("     levels at %d (%s voxelizer): %d levels, %zu words, %zu set bits, %zu differ\n",
           res, which == ALVIS_VOXELIZER_COMPUTE ? "compute" : "auto", h.levels, h.word_count,
           set, diff);
    CHECK(set > 100);
    CHECK(diff == 0);
    free(gw);
    free(hw);
    free(img);
    alvis_renderer_destroy(r);
}

static void test_levels_equal_core(void) {
    levels_equal(64, ALVIS_VOXELIZER_AUTO);
    levels_equal(200, ALVIS_VOXELIZER_AUTO);
    levels_equal(96, ALVIS_VOXELIZER_COMPUTE);
}

/* hierarchical and fine gathers, the same image bit for bit */
static void test_images_equal_fine(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    if (!s) return;
    static const int res[] = {64, 256, 512};
    static const unsigned flags[] = {ALVIS_FLAG_NO_SKIP, ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE};
    const int W = 80, H = 60;
    for (int i = 0; i < 3; i++)
        for (int c = 0; c < 2; c++) {
            alvis_renderer_desc d;
            memset(&d, 0, sizeof d);
            d.voxel_res = res[i];
            d.flags = flags[c] | ALVIS_FLAG_HIER_MARCH;
            alvis_renderer *rh = make(s, &d);
            d.flags = flags[c] | ALVIS_FLAG_FINE_MARCH;
            alvis_renderer *rf = make(s, &d);
            CHECK(rh && rf);
            if (!rh || !rf) {
                alvis_renderer_destroy(rh);
                alvis_renderer_destroy(rf);
                continue;
            }
            CHECK(rh->vox.levels.levels > 0 && rf->vox.levels.levels == 0);
            /* with coarse visibility the classes are built for the third full march of a
             * geometry: frames 0-1 march without them, frame 2 on with them */
            int frames = c == 0 ? 3 : 1, with_classes = 0;
            for (int f = 0; f < frames; f++) {
                alvis_frame_stats sh, sf;
                float *ih = render(rh, W, H, &sh), *ifn = render(rf, W, H, &sf);
                if (c == 0 && f == 2) with_classes = !sh.classify_deferred && !sf.classify_deferred;
                CHECK(ih && ifn);
                if (ih && ifn) {
                    size_t differ = 0;
                    double sum = 0;
                    for (int k = 0; k < W * H * 3; k++) {
                        if (memcmp(&ih[k], &ifn[k], sizeof(float)) != 0) differ++;
                        sum += ifn[k];
                    }
                    printf("     voxels %d, coarse %d, frame %d: %zu of %d values differ (mean "
                           "%.4f)\n", res[i], c == 0, f, differ, W * H * 3, sum / (W * H * 3));
                    CHECK(differ == 0);
                    CHECK(sum > 0);
                }
                free(ih);
                free(ifn);
            }
            if (c == 0) CHECK(with_classes);
            alvis_renderer_destroy(rh);
            alvis_renderer_destroy(rf);
        }
}

/* the hierarchical GLES gather against the CPU renderer (which marches hierarchically too, the
 * same bits as the fine march), at a fine grid */
static void test_matches_cpu_fine_grid(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    if (!s) return;
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = 256;
    d.vpls = 64;
    d.flags = ALVIS_FLAG_HIER_MARCH;
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    float *img = render(r, 64, 48, NULL);
    CHECK(img && gles_vs_cpu(s, &d, img, 64, 48, "egl hierarchical, 256 voxels"));
    free(img);
    alvis_renderer_destroy(r);
}

/* every VPL at every pixel with 1536 VPLs over the levels: the passes are sized by the
 * hierarchical march's worst case, so no march is cut short by llvmpipe's loop budget */
static void test_loop_budget(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    if (!s) return;
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = 1536;
    d.tile_w = d.tile_h = 1;
    d.flags = ALVIS_FLAG_HIER_MARCH;
    /* targets auto: this checks the passes' sizing; over this many passes auto takes RGBA32F
     * (their sum in half floats drifts: doc/design-notes.md, GPU memory) */
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    float *img = render(r, 32, 24, NULL);
    CHECK(img && gles_vs_cpu(s, &d, img, 32, 24, "egl hierarchical, 1536 VPLs a pixel"));
    alvis_memory_plan mp; /* the passes took RGBA32F */
    CHECK(alvis_renderer_memory_plan(r, &mp) == ALVIS_OK && mp.targets == ALVIS_TARGETS_FLOAT);
    CHECK(r->ga.passes > 1);
    free(img);
    alvis_renderer_destroy(r);
}

/* the default policy: levels from ALVIS_GLES_LEVELS_MIN_RES voxels, the fine march below */
static void test_policy(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    if (!s) return;
    static const int res[] = {128, ALVIS_GLES_LEVELS_MIN_RES};
    for (int i = 0; i < 2; i++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.voxel_res = res[i];
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) continue;
        CHECK(r->vox.levels.levels == (i ? ALVIS_VOXEL_HIER_LEVELS_DEFAULT : 0));
        alvis_renderer_destroy(r);
    }
    CHECK(alvis_gles_voxel_levels_wanted(ALVIS_FLAG_HIER_MARCH, 64, 32) > 0);
    CHECK(alvis_gles_voxel_levels_wanted(ALVIS_FLAG_HIER_MARCH | ALVIS_FLAG_FINE_MARCH, 512, 16) == 0);
    /* not where the levels would add a gather pass (a static frame then cannot cache): 512
     * VPLs in 16 subsets at 384 voxels (the high preset before issue 15) */
    CHECK(alvis_gles_voxel_levels_wanted(0, ALVIS_GLES_LEVELS_MIN_RES, 16) > 0);
    CHECK(alvis_gles_voxel_levels_wanted(0, ALVIS_GLES_LEVELS_MIN_RES, 32) == 0);
    CHECK(alvis_gles_voxel_levels_wanted(0, 512, 32) == 0);
    /* the presets march over the levels: default (128 VPLs, 8 a subset) and high (224, 14)
     * at 512 voxels, one gather pass each */
    for (int q = 0; q < 2; q++) {
        alvis_renderer_desc hd;
        memset(&hd, 0, sizeof hd);
        hd.quality = q ? ALVIS_QUALITY_HIGH : ALVIS_QUALITY_DEFAULT;
        alvis_renderer *hr = make(s, &hd);
        CHECK(hr != NULL);
        if (!hr) continue;
        CHECK(hr->vox.levels.levels == ALVIS_VOXEL_HIER_LEVELS_DEFAULT);
        float *img = render(hr, 32, 24, NULL);
        CHECK(img != NULL && hr->ga.passes == 1);
        free(img);
        alvis_renderer_destroy(hr);
    }
}

/* the incremental re-march (a mesh moved under a still camera) over the levels: equal to
 * recomputing everything (ALVIS_FLAG_NO_SKIP) bit for bit. Its counter shared binding 5 with
 * the levels once (the images were garbage wherever a mesh moved at 384 voxels and more). */
static void test_incremental_over_levels(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    if (!s) return;
    const int W = 64, H = 48;
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = 160;
    d.flags = ALVIS_FLAG_HIER_MARCH | ALVIS_FLAG_PROFILE;
    alvis_renderer *r = make(s, &d);
    d.flags = ALVIS_FLAG_HIER_MARCH | ALVIS_FLAG_NO_SKIP;
    alvis_renderer *q = make(s, &d);
    CHECK(r && q);
    int incremental = 0;
    for (int f = 0; r && q && f < 4; f++) {
        float xf[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.1f * (float)f, 0, -0.05f * (float)f, 1};
        CHECK(alvis_renderer_set_mesh_transform(r, 2, xf) == ALVIS_OK);
        CHECK(alvis_renderer_set_mesh_transform(q, 2, xf) == ALVIS_OK);
        alvis_frame_stats st;
        float *a = render(r, W, H, &st), *b = render(q, W, H, NULL);
        CHECK(a && b);
        if (a && b) {
            size_t differ = 0;
            for (int k = 0; k < W * H * 3; k++) differ += memcmp(&a[k], &b[k], sizeof(float)) != 0;
            printf("     moved box, frame %d: %zu of %d values differ from NO_SKIP (incremental %d, "
                   "%llu pairs marched again)\n", f, differ, W * H * 3, st.vis_incremental,
                   (unsigned long long)st.pairs_remarched);
            CHECK(differ == 0);
            incremental += f > 0 && st.vis_incremental && st.pairs_remarched > 0;
        }
        free(a);
        free(b);
    }
    CHECK(incremental >= 2); /* the path under test ran */
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

int main(void) {
    char err[256];
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        printf("SKIP gles: %s\n", err);
        TEST_MAIN_END();
    }
    RUN(test_levels_equal_core);
    RUN(test_images_equal_fine);
    RUN(test_matches_cpu_fine_grid);
    RUN(test_loop_budget);
    RUN(test_policy);
    RUN(test_incremental_over_levels);
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
