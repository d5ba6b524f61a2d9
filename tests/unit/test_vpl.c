/* Unit tests of core/vpl.c: power accounting, dark strata, stability, edge cases. */
#include "alvis_vpl.h"
#include "harness.h"

#define W 32
#define H 18
static float img_rgb[W * H * 3];
static alvis_image img = {W, H, img_rgb};
static alvis_vpl vpls[1024], vpls2[1024];

static alvis_light make_light(void) {
    alvis_light l;
    memset(&l, 0, sizeof l);
    l.edge_s[0] = 1.6f;
    l.edge_t[1] = 0.9f;
    l.normal[2] = 1.0f;
    l.area = 1.6f * 0.9f;
    l.uv_s[0] = 1.0f;
    l.uv_t[1] = 1.0f;
    l.radiance[0] = 2.0f; l.radiance[1] = 1.0f; l.radiance[2] = 0.5f;
    l.image = &img;
    return l;
}

/* Independent expectation: with uv covering the image exactly, the integral of L is
 * area * radiance * mean texel (texels non-finite or negative read as 0). */
static void brute_total(const alvis_light *l, double dest[3]) {
    int i, k;
    for (k = 0; k < 3; k++) dest[k] = 0;
    for (i = 0; i < W * H; i++)
        for (k = 0; k < 3; k++) {
            float c = img_rgb[i * 3 + k];
            if (isfinite(c) && c > 0) dest[k] += c;
        }
    for (k = 0; k < 3; k++) dest[k] *= (double)l->area * l->radiance[k] / (W * H);
}

static void fill_pattern(float shift) {
    int x, y;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float dx = (float)x - 10.0f - shift, dy = (float)y - 9.0f;
            float g = expf(-(dx * dx + dy * dy) / 30.0f);
            img_rgb[(y * W + x) * 3 + 0] = 0.05f + 3.0f * g;
            img_rgb[(y * W + x) * 3 + 1] = 0.02f + (float)((x * 7 + y * 3) % 5) * 0.1f;
            img_rgb[(y * W + x) * 3 + 2] = 0.3f * g;
        }
}

static void check_sum(const alvis_vpl *v, int n, const double ref[3], double tol) {
    double s[3] = {0, 0, 0};
    int i, k;
    for (i = 0; i < n; i++)
        for (k = 0; k < 3; k++) s[k] += v[i].power[k];
    for (k = 0; k < 3; k++) CHECK_NEAR(s[k] / ref[k], 1.0, tol);
}

static void test_power_sum(void) {
    alvis_light l = make_light();
    alvis_vpl_options o;
    alvis_vpl_stats st;
    double ref[3];
    float whole[3];
    int n, i, mode;
    fill_pattern(0.0f);
    brute_total(&l, ref);
    for (mode = 0; mode < 3; mode++) {
        memset(&o, 0, sizeof o);
        o.position_mode = mode;
        CHECK(alvis_vpl_select(&l, &o, vpls, 1024, &n, &st) == ALVIS_OK);
        CHECK(n > 200 && n <= 256);
        check_sum(vpls, n, ref, 1e-5);
        for (i = 0; i < 3; i++) CHECK_NEAR(st.total_power[i] / ref[i], 1.0, 1e-5);
        for (i = 0; i < n; i++) {
            /* position inside its rectangle, on the light plane */
            float s = vpls[i].position[0] / 1.6f, t = vpls[i].position[1] / 0.9f;
            CHECK(s >= vpls[i].rect[0] - 1e-5f && s <= vpls[i].rect[2] + 1e-5f);
            CHECK(t >= vpls[i].rect[1] - 1e-5f && t <= vpls[i].rect[3] + 1e-5f);
            CHECK(vpls[i].position[2] == 0.0f && vpls[i].normal[2] == 1.0f);
            CHECK_NEAR(vpls[i].area, l.area * (vpls[i].rect[2] - vpls[i].rect[0]) *
                                         (vpls[i].rect[3] - vpls[i].rect[1]), 1e-6);
        }
    }
    /* base strata near-square and cluster aligned: 16:9 with 256 -> 20 x 12 */
    CHECK(st.base_x == 20 && st.base_y == 12);
    alvis_light_integrate(&l, 0, 0, 1, 1, whole);
    for (i = 0; i < 3; i++) CHECK_NEAR(whole[i] / ref[i], 1.0, 1e-5);
    /* a sub-rectangle aligned to texels: exact texel sum */
    {
        float p[3];
        double e = 0;
        int x, y;
        alvis_light_integrate(&l, 4.0f / W, 2.0f / H, 8.0f / W, 5.0f / H, p);
        for (y = 2; y < 5; y++)
            for (x = 4; x < 8; x++) e += img_rgb[(y * W + x) * 3];
        e *= l.area * 2.0 / (W * H);
        CHECK_NEAR(p[0] / e, 1.0, 1e-5);
        /* half a texel of column 4 only */
        alvis_light_integrate(&l, 4.0f / W, 2.0f / H, 4.5f / W, 3.0f / H, p);
        CHECK_NEAR(p[0], img_rgb[(2 * W + 4) * 3] * l.area * 2.0 * 0.5 / (W * H), 1e-6);
    }
}

static void test_dark_strata(void) {
    alvis_light l = make_light();
    alvis_vpl_stats st;
    double ref[3];
    int n, i, x, y;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            for (i = 0; i < 3; i++) img_rgb[(y * W + x) * 3 + i] = x >= W / 2 ? 1.0f : 0.0f;
    brute_total(&l, ref);
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, &st) == ALVIS_OK);
    CHECK(n == 256);                     /* the dark half's budget went to the bright half */
    CHECK(st.dark_strata == 120);        /* 10 of 20 columns x 12 rows */
    CHECK(st.splits == 256 - 120);
    for (i = 0; i < n; i++) CHECK(vpls[i].rect[0] >= 0.5f);
    check_sum(vpls, n, ref, 1e-5);
    /* a faint left half (1e-6 of the right): dropped, its power folded, sum exact */
    for (y = 0; y < H; y++)
        for (x = 0; x < W / 2; x++) img_rgb[(y * W + x) * 3] = 1e-6f;
    brute_total(&l, ref);
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, &st) == ALVIS_OK);
    CHECK(st.dark_strata == 120 && n == 256);
    check_sum(vpls, n, ref, 1e-5);
}

static void test_stability(void) {
    alvis_light l = make_light();
    float worst = 0.0f, jump;
    int n1, n2, f;
    fill_pattern(0.0f);
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n1, NULL) == ALVIS_OK);
    CHECK(alvis_vpl_stability(vpls, n1, vpls, n1) == 0.0f);
    /* a blob moving 0.1 texel per frame over 20 frames: VPLs move by a small fraction of
     * their size */
    for (f = 1; f <= 20; f++) {
        float s;
        fill_pattern(0.1f * (float)f);
        CHECK(alvis_vpl_select(&l, NULL, vpls2, 1024, &n2, NULL) == ALVIS_OK);
        s = alvis_vpl_stability(vpls, n1, vpls2, n2);
        if (s > worst) worst = s;
        memcpy(vpls, vpls2, sizeof(alvis_vpl) * (size_t)n2);
        n1 = n2;
    }
    CHECK(worst < 0.1f);
    /* the measure sees a real jump: the blob moved by 8 texels */
    fill_pattern(0.0f);
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n1, NULL) == ALVIS_OK);
    fill_pattern(8.0f);
    CHECK(alvis_vpl_select(&l, NULL, vpls2, 1024, &n2, NULL) == ALVIS_OK);
    jump = alvis_vpl_stability(vpls, n1, vpls2, n2);
    CHECK(jump > 2.0f * worst);
    /* fixed mode: positions never move */
    {
        alvis_vpl_options o;
        int i, same = 1;
        memset(&o, 0, sizeof o);
        o.position_mode = ALVIS_VPL_FIXED;
        alvis_vpl_select(&l, &o, vpls, 1024, &n1, NULL);
        fill_pattern(3.0f);
        alvis_vpl_select(&l, &o, vpls2, 1024, &n2, NULL);
        CHECK(n1 == 240 && n2 == 240);
        for (i = 0; i < n1; i++)
            if (memcmp(vpls[i].position, vpls2[i].position, sizeof vpls[i].position) ||
                vpls[i].stratum != i)
                same = 0;
        CHECK(same);
        CHECK(alvis_vpl_stability(vpls, n1, vpls2, n2) == 0.0f);
    }
}

static void test_edges(void) {
    alvis_light l = make_light();
    alvis_vpl_stats st;
    double ref[3];
    int n = -1, i;
    /* black */
    memset(img_rgb, 0, sizeof img_rgb);
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, &st) == ALVIS_OK);
    CHECK(n == 0);
    /* NaN / Inf / negative texels read as 0 and are counted */
    fill_pattern(0.0f);
    img_rgb[5] = NAN;
    img_rgb[(3 * W + 7) * 3] = INFINITY;
    img_rgb[(4 * W + 9) * 3 + 1] = -1.0f;
    brute_total(&l, ref);
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, &st) == ALVIS_OK);
    CHECK(st.nonfinite_texels == 3);
    check_sum(vpls, n, ref, 1e-5);
    for (i = 0; i < n; i++)
        CHECK(isfinite(vpls[i].power[0]) && isfinite(vpls[i].power[1]) &&
              isfinite(vpls[i].power[2]) && isfinite(vpls[i].position[0]));
    /* HDR up to 1e4 */
    fill_pattern(0.0f);
    img_rgb[(9 * W + 20) * 3] = 1e4f;
    brute_total(&l, ref);
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, &st) == ALVIS_OK);
    check_sum(vpls, n, ref, 1e-5);
    /* zero area, bad arguments */
    l.area = 0.0f;
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, &st) == ALVIS_E_DEGENERATE && n == 0);
    l = make_light();
    l.edge_t[1] = 0.0f;
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, &st) == ALVIS_E_DEGENERATE);
    l = make_light();
    l.area = NAN;
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, &st) == ALVIS_E_DEGENERATE);
    l = make_light();
    CHECK(alvis_vpl_select(&l, NULL, vpls, 100, &n, &st) == ALVIS_E_ARGUMENT);
    CHECK(alvis_vpl_select(NULL, NULL, vpls, 1024, &n, &st) == ALVIS_E_ARGUMENT);
    /* no image: constant radiance, uniform strata */
    l.image = NULL;
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, &st) == ALVIS_OK);
    ref[0] = l.area * 2.0; ref[1] = l.area; ref[2] = l.area * 0.5;
    check_sum(vpls, n, ref, 1e-5);
}

static void test_clusters_and_pack(void) {
    alvis_light l = make_light();
    float rec[ALVIS_VPL_FLOATS];
    int n, i, ok = 1;
    fill_pattern(0.0f);
    CHECK(alvis_vpl_select(&l, NULL, vpls, 1024, &n, NULL) == ALVIS_OK);
    for (i = 0; i < n; i++) {
        /* independent: the cluster of the rectangle centre, and the rectangle inside it */
        float sc = 0.5f * (vpls[i].rect[0] + vpls[i].rect[2]), tc = 0.5f * (vpls[i].rect[1] + vpls[i].rect[3]);
        int cx = (int)(sc * 4), cy = (int)(tc * 4);
        if (vpls[i].cluster != cx + 4 * cy) ok = 0;
        if (vpls[i].rect[0] < cx / 4.0f - 1e-6f || vpls[i].rect[2] > (cx + 1) / 4.0f + 1e-6f) ok = 0;
        if (vpls[i].rect[1] < cy / 4.0f - 1e-6f || vpls[i].rect[3] > (cy + 1) / 4.0f + 1e-6f) ok = 0;
    }
    CHECK(ok);
    vpls[3].subset = 7;
    vpls[3].light = 2;
    alvis_vpl_pack(&vpls[3], rec);
    CHECK(rec[0] == vpls[3].position[0] && rec[3] == 7.0f && rec[6] == 1.0f && rec[7] == 2.0f);
    CHECK(rec[8] == vpls[3].power[0] && rec[11] == vpls[3].area && rec[14] == vpls[3].rect[2]);
    CHECK(rec[16] == (float)vpls[3].cluster && rec[19] == 0.0f);
}

int main(void) {
    RUN(test_power_sum);
    RUN(test_dark_strata);
    RUN(test_stability);
    RUN(test_edges);
    RUN(test_clusters_and_pack);
    TEST_MAIN_END();
}
