/* Unit tests of core/interleave.c: partition, power balance, spread, tables. */
#include "alvis_vpl.h"
#include "harness.h"

#define W 32
#define H 18
static float img_rgb[W * H * 3];
static alvis_image img = {W, H, img_rgb};
static alvis_vpl vpls[1024];
static int scratch[2048];

static alvis_light make_light(int textured) {
    alvis_light l;
    int x, y, k;
    memset(&l, 0, sizeof l);
    l.edge_s[0] = 1.6f;
    l.edge_t[1] = 0.9f;
    l.normal[2] = 1.0f;
    l.area = 1.6f * 0.9f;
    l.uv_s[0] = 1.0f;
    l.uv_t[1] = 1.0f;
    l.radiance[0] = l.radiance[1] = l.radiance[2] = 1.0f;
    l.image = &img;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            for (k = 0; k < 3; k++)
                img_rgb[(y * W + x) * 3 + k] =
                    textured ? 0.1f + (float)((x / 4 + y / 3) % 3) + 0.05f * (float)x : 1.0f;
    return l;
}

/* Checks the partition, contiguity, balance and spread of one assignment. */
static void check_assignment(int n, int subsets, float max_ratio) {
    int seen[ALVIS_SUBSET_MAX] = {0}, i, s, q;
    alvis_interleave ilv;
    float pmin = 1e30f, pmax = 0.0f;
    int tw = subsets == 16 ? 4 : (subsets == 8 ? 4 : 1), th = subsets / tw;
    CHECK(alvis_interleave_init(tw, th, &ilv) == ALVIS_OK);
    CHECK(alvis_interleave_assign(vpls, n, scratch, &ilv) == ALVIS_OK);
    /* every VPL in exactly one subset, subsets contiguous and in order */
    for (i = 0; i < n; i++) {
        CHECK(vpls[i].subset >= 0 && vpls[i].subset < subsets);
        if (i) CHECK(vpls[i].subset >= vpls[i - 1].subset);
        seen[vpls[i].subset]++;
    }
    for (s = 0; s < subsets; s++) {
        int first, cnt;
        double p = 0;
        alvis_interleave_range(vpls, n, s, &first, &cnt);
        CHECK(cnt == seen[s] && cnt == ilv.subset_size[s]);
        for (i = first; i < first + cnt; i++)
            p += 0.2126 * vpls[i].power[0] + 0.7152 * vpls[i].power[1] + 0.0722 * vpls[i].power[2];
        CHECK_NEAR(p, ilv.subset_power[s], 1e-4 * p + 1e-9);
        if (ilv.subset_power[s] < pmin) pmin = ilv.subset_power[s];
        if (ilv.subset_power[s] > pmax) pmax = ilv.subset_power[s];
        /* spread: each quarter of the light (by rectangle centre) touched */
        if (cnt >= 4) {
            int quarter[4] = {0, 0, 0, 0};
            for (i = first; i < first + cnt; i++) {
                float sc = 0.5f * (vpls[i].rect[0] + vpls[i].rect[2]);
                float tc = 0.5f * (vpls[i].rect[1] + vpls[i].rect[3]);
                quarter[(sc >= 0.5f) + 2 * (tc >= 0.5f)] = 1;
            }
            for (q = 0; q < 4; q++) CHECK(quarter[q]);
        }
    }
    CHECK(pmin > 0 && pmax / pmin <= max_ratio);
}

static void test_uniform(void) {
    alvis_light l = make_light(0);
    alvis_vpl_options o;
    int n;
    memset(&o, 0, sizeof o);
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, NULL) == ALVIS_OK && n == 256);
    check_assignment(n, 16, 1.3f);
    o.budget = 64;
    CHECK(alvis_vpl_select(&l, &o, vpls, 1024, &n, NULL) == ALVIS_OK);
    check_assignment(n, 16, 1.6f); /* 4 per subset: still one per quarter */
}

static void test_textured(void) {
    alvis_light l = make_light(1);
    int n;
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, NULL) == ALVIS_OK && n == 256);
    check_assignment(n, 16, 1.5f);
    check_assignment(n, 8, 1.3f);
}

static void test_tables(void) {
    alvis_interleave ilv;
    int k, i, j, raster = 1, seen_s[16] = {0}, seen_o[16] = {0};
    float off[2], cell[16] = {0};
    CHECK(alvis_interleave_init(4, 4, &ilv) == ALVIS_OK && ilv.subset_count == 16);
    for (k = 0; k < 16; k++) {
        seen_s[ilv.subset_of[k]]++;
        seen_o[ilv.offset_of[k]]++;
        if (ilv.subset_of[k] != k) raster = 0;
    }
    for (k = 0; k < 16; k++) CHECK(seen_s[k] == 1 && seen_o[k] == 1); /* permutations */
    CHECK(!raster);
    /* periodic in the tile, offsets stratified: one per cell of the 4 x 4 grid */
    for (j = 0; j < 4; j++)
        for (i = 0; i < 4; i++) {
            CHECK(alvis_interleave_subset(&ilv, i, j) == alvis_interleave_subset(&ilv, i + 8, j + 4));
            alvis_interleave_offset(&ilv, i, j, off);
            CHECK(off[0] > 0 && off[0] < 1 && off[1] > 0 && off[1] < 1);
            cell[(int)(off[1] * 4) * 4 + (int)(off[0] * 4)] += 1;
        }
    for (k = 0; k < 16; k++) CHECK(cell[k] == 1);
    CHECK(alvis_interleave_init(1, 1, &ilv) == ALVIS_OK && ilv.subset_of[0] == 0);
    CHECK(alvis_interleave_init(0, 4, &ilv) == ALVIS_E_ARGUMENT);
    CHECK(alvis_interleave_init(9, 1, &ilv) == ALVIS_E_ARGUMENT);
    CHECK(alvis_interleave_init(4, 4, &ilv) == ALVIS_OK);
    CHECK(alvis_interleave_assign(vpls, -1, scratch, &ilv) == ALVIS_E_ARGUMENT);
    CHECK(alvis_interleave_assign(NULL, 0, NULL, &ilv) == ALVIS_OK);
}

int main(void) {
    RUN(test_uniform);
    RUN(test_textured);
    RUN(test_tables);
    TEST_MAIN_END();
}
