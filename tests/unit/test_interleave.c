/* Unit tests of core/interleave.c: partition, power balance, spread, tables. */
#include "alvis_vpl.h"
#include "harness.h"

#include <stdio.h>
#include <stdlib.h>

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

/* ---- the dealing (issue 15): runs of n Morton-ordered VPLs, no lattice subsets ---- */

/* Independent Morton key of a VPL's rectangle centre: bit b of the 10-bit s cell to bit 2b,
 * of t to bit 2b + 1 (a bit loop, not core's spread). */
static unsigned morton_key(const alvis_vpl *v) {
    float s = 0.5f * (v->rect[0] + v->rect[2]), t = 0.5f * (v->rect[1] + v->rect[3]);
    unsigned is = (unsigned)(s * 1023.0f + 0.5f), it = (unsigned)(t * 1023.0f + 0.5f), k = 0;
    int b;
    for (b = 0; b < 10; b++) k |= ((is >> b) & 1u) << (2 * b) | ((it >> b) & 1u) << (2 * b + 1);
    return k;
}
static unsigned sort_keys[1024];
static int by_key(const void *a, const void *b) {
    unsigned x = sort_keys[*(const int *)a], y = sort_keys[*(const int *)b];
    return x < y ? -1 : x > y;
}

/* Every run of n consecutive VPLs in Morton order gives each subset exactly one; the last,
 * partial run gives subsets 0 .. count % n - 1 one each (so sizes are floor or ceil, the
 * ceil ones first, as alvis_vpl_deal_rotate needs). Returns how many full runs there were. */
static int check_runs(int count, int n) {
    static int order[1024];
    int i, r, runs = count / n;
    for (i = 0; i < count; i++) {
        sort_keys[i] = morton_key(&vpls[i]);
        order[i] = i;
    }
    qsort(order, (size_t)count, sizeof order[0], by_key);
    for (i = 1; i < count; i++) CHECK(sort_keys[order[i - 1]] < sort_keys[order[i]]); /* no ties */
    for (r = 0; r * n < count; r++) {
        int seen[ALVIS_SUBSET_MAX] = {0}, m = count - r * n < n ? count - r * n : n, k;
        for (k = 0; k < m; k++) seen[vpls[order[r * n + k]].subset]++;
        for (k = 0; k < n; k++) CHECK(seen[k] == (k < m));
    }
    return runs;
}

/* Stratum cells (ix, iy) of subset s on a bx x by grid, as a bitmap. */
static void subset_cells(int count, int s, int bx, int by, unsigned char *cells) {
    int i;
    memset(cells, 0, (size_t)(bx * by));
    for (i = 0; i < count; i++)
        if (vpls[i].subset == s) {
            int ix = (int)(0.5f * (vpls[i].rect[0] + vpls[i].rect[2]) * (float)bx);
            int iy = (int)(0.5f * (vpls[i].rect[1] + vpls[i].rect[3]) * (float)by);
            cells[iy * bx + ix] = 1;
        }
}

/* 1 when subset s's cells are subset 0's shifted by one (dx, dy) (not wrapped). */
static int is_translate(int count, int s, int bx, int by) {
    static unsigned char c0[4096], cs[4096];
    int dx, dy, x, y;
    subset_cells(count, 0, bx, by, c0);
    subset_cells(count, s, bx, by, cs);
    for (dy = -by + 1; dy < by; dy++)
        for (dx = -bx + 1; dx < bx; dx++) {
            int same = 1;
            for (y = 0; y < by && same; y++)
                for (x = 0; x < bx && same; x++) {
                    int x0 = x - dx, y0 = y - dy;
                    int in0 = x0 >= 0 && x0 < bx && y0 >= 0 && y0 < by && c0[y0 * bx + x0];
                    same = cs[y * bx + x] == in0;
                }
            if (same) return 1;
        }
    return 0;
}

static void test_dealing(void) {
    static const int tiles[4] = {2, 3, 4, 8}, budgets[3] = {64, 128, 224};
    alvis_vpl_options o;
    alvis_vpl_stats st;
    alvis_interleave ilv;
    int t, b, n, s, translates = 0;
    for (t = 0; t < 2; t++) {
        alvis_light l = make_light(t);
        memset(&o, 0, sizeof o);
        o.budget = 128;
        CHECK(alvis_vpl_select(&l, &o, vpls, 1024, &n, &st) == ALVIS_OK);
        CHECK(n == 128 && st.base_x == 16 && st.base_y == 8 && st.splits == 0);
        CHECK(alvis_interleave_init(4, 4, &ilv) == ALVIS_OK);
        CHECK(alvis_interleave_assign(vpls, n, scratch, &ilv) == ALVIS_OK);
        CHECK(check_runs(n, 16) == 8);
        /* r % n made every subset subset 0's stride-4 lattice shifted: 15 translates */
        for (s = 1, translates = 0; s < 16; s++) translates += is_translate(n, s, 16, 8);
        printf("     128 VPLs on 16 x 8 strata, 4 x 4 tile: %d of 15 subsets translates of "
               "subset 0\n", translates);
        CHECK(translates < 15);
        CHECK(translates <= 4);
        /* balance (max / min subset power): r % n measured 1.0 / 1.60 on these lights, the
         * rotation 1.0 / 1.50; bound: no worse than r % n */
        check_assignment(n, 16, t ? 1.61f : 1.01f);
    }
    /* every tile and budget: one each per run, sizes floor / ceil with the ceil ones first */
    for (t = 0; t < 4; t++)
        for (b = 0; b < 3; b++) {
            alvis_light l = make_light(1);
            int nn = tiles[t] * tiles[t];
            memset(&o, 0, sizeof o);
            o.budget = budgets[b];
            CHECK(alvis_vpl_select(&l, &o, vpls, 1024, &n, NULL) == ALVIS_OK && n > 0);
            CHECK(alvis_interleave_init(tiles[t], tiles[t], &ilv) == ALVIS_OK);
            CHECK(alvis_interleave_assign(vpls, n, scratch, &ilv) == ALVIS_OK);
            check_runs(n, nn);
            for (s = 0; s < nn; s++) CHECK(ilv.subset_size[s] == n / nn + (s < n % nn));
        }
}

int main(void) {
    RUN(test_uniform);
    RUN(test_textured);
    RUN(test_tables);
    RUN(test_dealing);
    TEST_MAIN_END();
}
