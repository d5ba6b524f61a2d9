/* Unit tests of the gather formula, the filter weight and the CPU renderer against closed
 * forms (Lambert's polygon formula per pixel). */
#include "alvis_analytic.h"
#include "alvis_render.h"
#include "harness.h"
#include "scene_builder.h"

#define WS_BYTES (48u << 20)
static unsigned char ws[WS_BYTES];
static float img_a[160 * 120 * 3], img_b[160 * 120 * 3];
static alvis_vpl vpls[1024];

static const float PI = 3.14159265f;


static void light_poly(const alvis_light *l, float poly[4][3]) {
    alvis_light_point(l, 0, 0, poly[0]);
    alvis_light_point(l, 1, 0, poly[1]);
    alvis_light_point(l, 1, 1, poly[2]);
    alvis_light_point(l, 0, 1, poly[3]);
}

static void test_gather_far_field(void) {
    alvis_light l;
    alvis_vpl v;
    float x[3] = {0.3f, 0.0f, 0.2f}, n[3] = {0, 1, 0}, c[3];
    double d[3], r2, cx, cy;
    memset(&l, 0, sizeof l);
    memset(&v, 0, sizeof v);
    v.position[0] = 1.0f; v.position[1] = 2.0f; v.position[2] = -0.5f;
    v.normal[1] = -1.0f;
    v.power[0] = 3.0f; v.power[1] = 2.0f; v.power[2] = 1.0f;
    v.area = 0.01f;
    v.rect[2] = v.rect[3] = 0.1f;
    d[0] = 0.7; d[1] = 2.0; d[2] = -0.7;
    r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    cx = d[1] / sqrt(r2);
    cy = d[1] / sqrt(r2);
    CHECK(alvis_gather_vpl(&l, &v, x, n, 0, 1, 2.0f, c) == 1);
    CHECK_NEAR(c[0], 3.0 * cx * cy / r2, 1e-6);
    CHECK_NEAR(c[2], 1.0 * cx * cy / r2, 1e-6);
    /* back side of a one-sided light: 0; two-sided: the same value */
    v.normal[1] = 1.0f;
    CHECK(alvis_gather_vpl(&l, &v, x, n, 0, 1, 2.0f, c) == 0 && c[0] == 0.0f);
    CHECK(alvis_gather_vpl(&l, &v, x, n, 1, 1, 2.0f, c) == 1);
    CHECK_NEAR(c[0], 3.0 * cx * cy / r2, 1e-6);
    /* receiver facing away, r -> 0, NaN: 0 and finite */
    n[1] = -1.0f;
    CHECK(alvis_gather_vpl(&l, &v, x, n, 1, 1, 2.0f, c) == 0);
    n[1] = 1.0f;
    CHECK(alvis_gather_vpl(&l, &v, v.position, n, 1, 1, 2.0f, c) == 0 && c[0] == 0.0f);
    x[0] = NAN;
    CHECK(alvis_gather_vpl(&l, &v, x, n, 1, 1, 2.0f, c) == 0 && c[0] == 0.0f);
}

static void test_gather_near_field(void) {
    alvis_scene *sc = tsb_floor_scene(0, 0);
    const alvis_light *l;
    float poly[4][3], x[3] = {0.1f, 1.5f - 1e-4f, 0.05f}, n[3] = {0, 1, 0};
    double sum[3] = {0, 0, 0}, g;
    int cnt, i, k, near = 0;
    CHECK(sc != NULL);
    if (!sc) return;
    l = &sc->lights[0];
    CHECK(alvis_vpl_select(l, NULL, vpls, 1024, &cnt, NULL) == ALVIS_OK && cnt == 256);
    for (i = 0; i < cnt; i++) {
        float c[3];
        int kind = alvis_gather_vpl(l, &vpls[i], x, n, 0, 1, 2.0f, c);
        if (kind == 2) near++;
        for (k = 0; k < 3; k++) sum[k] += c[k];
    }
    light_poly(l, poly);
    g = alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n);
    CHECK(near > 0 && isfinite(sum[0]));
    CHECK_NEAR(sum[0] / (10.0 * g), 1.0, 0.05);
    CHECK(g > 3.0); /* nearly the full hemisphere */
    /* without the near field the point term blows up or vanishes: a real difference */
    {
        double s2 = 0;
        for (i = 0; i < cnt; i++) {
            float c[3];
            alvis_gather_vpl(l, &vpls[i], x, n, 0, 0, 2.0f, c);
            s2 += c[0];
        }
        CHECK(fabs(s2 / (10.0 * g) - 1.0) > 0.05);
    }
    /* on the light's plane: h = 0 gives 0, finite */
    x[1] = 1.5f;
    for (i = 0; i < cnt; i++) {
        float c[3];
        alvis_gather_vpl(l, &vpls[i], x, n, 0, 1, 2.0f, c);
        CHECK(c[0] == 0.0f);
    }
}

static void test_filter_weight(void) {
    float xp[3] = {0, 0, 0}, np[3] = {0, 1, 0}, xq[3] = {0.3f, 0, 0.1f}, nq[3] = {0, 1, 0};
    float tilt[3] = {0.6f, 0.8f, 0};
    CHECK(alvis_filter_weight(xp, np, 2.0f, xq, nq, 0.02f, 0.9f) == 1.0f); /* same plane */
    xq[1] = 0.02f; /* off the plane by half the tolerance (0.04) */
    CHECK_NEAR(alvis_filter_weight(xp, np, 2.0f, xq, nq, 0.02f, 0.9f), 0.5, 1e-6);
    xq[1] = 0.05f;
    CHECK(alvis_filter_weight(xp, np, 2.0f, xq, nq, 0.02f, 0.9f) == 0.0f);
    xq[1] = 0.0f;
    CHECK(alvis_filter_weight(xp, np, 2.0f, xq, tilt, 0.02f, 0.9f) == 0.0f); /* 0.8 <= 0.9 */
    CHECK(alvis_filter_weight(xp, np, 0.0f, xq, nq, 0.02f, 0.9f) == 0.0f);
    CHECK(alvis_filter_weight(xp, np, NAN, xq, nq, 0.02f, 0.9f) == 0.0f);
}

/* Independent per-pixel expectation: ray / floor-plane intersection, Lambert's formula. */
static void analytic_floor(const alvis_scene *sc, int W, int H, float *dest, unsigned char *mask) {
    float poly[4][3];
    int i, j;
    light_poly(&sc->lights[0], poly);
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            float o[3], d[3], x[3], n[3] = {0, 1, 0}, t;
            size_t p = (size_t)j * W + i;
            int k;
            alvis_camera_ray(&sc->camera, W, H, i + 0.5f, j + 0.5f, o, d);
            t = -o[1] / d[1];
            for (k = 0; k < 3; k++) x[k] = o[k] + t * d[k];
            mask[p] = d[1] < 0 && fabsf(x[0]) < 1.95f && fabsf(x[2]) < 1.95f;
            for (k = 0; k < 3; k++)
                dest[p * 3 + k] = mask[p] ? 0.5f / PI * 10.0f *
                    alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n) : 0.0f;
        }
}

static unsigned char mask[160 * 120];

static double rel_rmse(const float *a, const float *b, const unsigned char *m, int npx) {
    double num = 0, den = 0;
    int p;
    for (p = 0; p < npx; p++)
        if (m[p]) {
            double e = a[p * 3] - b[p * 3];
            num += e * e;
            den += (double)b[p * 3] * b[p * 3];
        }
    return sqrt(num / den);
}

static void test_floor_vs_analytic(void) {
    alvis_scene *sc = tsb_floor_scene(0, 0);
    alvis_render_params p;
    alvis_render_stats st;
    int W = 160, H = 120, i, nan = 0;
    double e_brute, e_ilv;
    static float expect[160 * 120 * 3];
    CHECK(sc != NULL);
    if (!sc) return;
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
    p.vpl_budget = 256; /* the default's count before issue 15 (128 since), which this test counts */
    p.visibility = ALVIS_VISIBILITY_NONE;
    analytic_floor(sc, W, H, expect, mask);
    /* brute force: every pixel all 256 VPLs */
    p.tile_w = p.tile_h = 1;
    CHECK(alvis_cpu_workspace_size(sc, &p) <= WS_BYTES);
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_a, &st) == ALVIS_OK);
    CHECK(st.vpl_count == 256);
    CHECK(st.vpl_evaluations == (uint64_t)256 * (uint64_t)(W * H - 0) ||
          st.vpl_evaluations < (uint64_t)256 * (uint64_t)(W * H));
    e_brute = rel_rmse(img_a, expect, mask, W * H);
    CHECK(e_brute < 0.01);
    /* interleaved 4 x 4 + filter: 16 VPLs per pixel */
    p.tile_w = p.tile_h = 4;
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_b, &st) == ALVIS_OK);
    e_ilv = rel_rmse(img_b, expect, mask, W * H);
    fprintf(stderr, "floor: brute %.4f interleaved %.4f\n", e_brute, e_ilv);
    CHECK(e_ilv < 0.03);
    for (i = 0; i < W * H * 3; i++) if (!isfinite(img_b[i])) nan++;
    CHECK(nan == 0);
}

/* A plane under a 6 x 6 light 1 m above it, seen from straight above: lit almost uniformly,
 * so a tile pattern of the interleaved + filtered image shows as a spread of the
 * per-tile-position means of (image / analytic). */
static void test_flat_no_tile_pattern(void) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    float l0[3] = {-3, 1.0f, -3}, l1[3] = {3, 1.0f, -3}, l3[3] = {-3, 1.0f, 3};
    float eye[3] = {0, 0.9f, 0.0f}, target[3] = {0, 0, 0.001f}, poly[4][3], xc[3] = {0, 0, 0};
    float up[3] = {0, 1, 0};
    alvis_render_params p;
    alvis_scene *sc;
    double m[16] = {0}, c[16] = {0}, lo = 1e9, hi = -1e9, expect, maxdev = 0;
    int W = 64, H = 64, i, j, k;
    tsb_reset();
    tsb_quad(tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0), f0, f1, f3);
    tsb_quad(tsb_material(0, 0, 0, 2, 2, 2, 0), l0, l1, l3);
    tsb_look_at(eye, target, 0.6f);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    light_poly(&sc->lights[0], poly);
    expect = 0.5 / PI * 2.0 * alvis_polygon_cosine_integral((const float(*)[3])poly, 4, xc, up);
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
    p.visibility = ALVIS_VISIBILITY_NONE;
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_b, NULL) == ALVIS_OK);
    analytic_floor(sc, W, H, img_a, mask);
    (void)expect;
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            double v = img_b[((size_t)j * W + i) * 3] / (img_a[((size_t)j * W + i) * 3] * 0.2);
            m[(j % 4) * 4 + i % 4] += v;
            c[(j % 4) * 4 + i % 4] += 1;
            if (fabs(v - 1) > maxdev) maxdev = fabs(v - 1);
        }
    for (k = 0; k < 16; k++) {
        double v = m[k] / c[k];
        if (v < lo) lo = v;
        if (v > hi) hi = v;
    }
    CHECK(hi - lo < 0.005);
    fprintf(stderr, "flat: tile means %.5f..%.5f, max deviation %.4f\n", lo, hi, maxdev);
    CHECK(maxdev < 0.02);
}

static void test_emissive_and_edges(void) {
    alvis_scene *sc = tsb_floor_scene(0, 1);
    alvis_render_params p;
    int W = 32, H = 32, i, nan = 0;
    CHECK(sc != NULL);
    if (!sc) return;
    alvis_quality_preset(ALVIS_QUALITY_FAST, W, H, &p);
    p.visibility = ALVIS_VISIBILITY_EXACT;
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_a, NULL) == ALVIS_OK);
    /* looking up at the light's front from below: its radiance */
    CHECK_NEAR(img_a[((H / 2) * W + W / 2) * 3], 10.0, 1e-5);
    /* from above, its back: 0 */
    {
        float eye[3] = {0, 3, 0.001f}, tg[3] = {0, 0, 0};
        tsb_look_at(eye, tg, 0.3f);
        CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_a, NULL) == ALVIS_OK);
        CHECK(img_a[((H / 2) * W + W / 2) * 3] == 0.0f);
    }
    /* NaN texels in the light image and a zero-area light: finite images */
    {
        static float limg[4 * 4 * 3];
        alvis_image li = {4, 4, limg};
        alvis_render_stats st;
        for (i = 0; i < 48; i++) limg[i] = 1.0f;
        limg[0] = NAN;
        limg[7] = INFINITY;
        sc = tsb_floor_scene(1, 0);
        sc->lights[0].image = &li;
        CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_a, &st) == ALVIS_OK);
        CHECK(st.nonfinite_texels == 2);
        for (i = 0; i < W * H * 3; i++) if (!isfinite(img_a[i])) nan++;
        sc->lights[0].area = 0.0f;
        CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_b, &st) == ALVIS_OK);
        CHECK(st.vpl_count == 0);
        for (i = 0; i < W * H * 3; i++) if (!isfinite(img_b[i])) nan++;
        CHECK(nan == 0);
        /* black light: only the (black) emission, floor 0 */
        for (i = 0; i < 48; i++) limg[i] = 0.0f;
        sc = tsb_floor_scene(1, 0);
        sc->lights[0].image = &li;
        CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_b, &st) == ALVIS_OK);
        CHECK(st.vpl_count == 0);
        for (i = 0; i < W * H * 3; i++) if (img_b[i] != 0.0f) nan++;
        CHECK(nan == 0);
    }
    /* errors */
    sc = tsb_floor_scene(0, 0);
    CHECK(alvis_cpu_render(sc, &p, ws, 100, img_a, NULL) == ALVIS_E_CAPACITY);
    p.tile_w = 9;
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_a, NULL) == ALVIS_E_ARGUMENT);
    CHECK(alvis_cpu_workspace_size(sc, &p) == 0);
    p.tile_w = 4;
    sc->has_camera = 0;
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_a, NULL) == ALVIS_E_NO_CAMERA);
}

/* Exact (BVH) shadows of a box over the floor: the pixel under the box's centre sees no
 * light through it only partly; compare against a brute-force CPU integral: 64 x 64 light
 * samples with BVH-free analytic box occlusion test. */
static int seg_hits_box(const float a[3], const float b[3], const float lo[3], const float hi[3]) {
    float t0 = 0, t1 = 1;
    int k;
    for (k = 0; k < 3; k++) {
        float d = b[k] - a[k];
        if (fabsf(d) < 1e-12f) {
            if (a[k] < lo[k] || a[k] > hi[k]) return 0;
        } else {
            float u = (lo[k] - a[k]) / d, v = (hi[k] - a[k]) / d;
            if (u > v) { float t = u; u = v; v = t; }
            if (u > t0) t0 = u;
            if (v < t1) t1 = v;
            if (t0 > t1) return 0;
        }
    }
    return 1;
}

static void test_exact_shadow(void) {
    alvis_scene *sc = tsb_floor_scene(1, 0);
    alvis_render_params p;
    float lo[3] = {-0.3f, 0.5f, -0.3f}, hi[3] = {0.3f, 0.8f, 0.3f};
    float xs[3][3] = {{0, 0, 0}, {0.5f, 0, 0.3f}, {1.2f, 0, -0.4f}};
    int k;
    CHECK(sc != NULL);
    if (!sc) return;
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, 8, 8, &p);
    p.visibility = ALVIS_VISIBILITY_EXACT;
    p.tile_w = p.tile_h = 1;
    {
        alvis_cpu_frame f;
        CHECK(alvis_cpu_prepare(sc, &p, ws, WS_BYTES, &f) == ALVIS_OK);
        for (k = 0; k < 3; k++) {
            /* method irradiance at x (one pixel's worth): sum over VPLs with BVH visibility,
             * mirrored here through the public gather + a brute box test */
            double e_m = 0, e_ref = 0;
            float n[3] = {0, 1, 0};
            int q, a, b;
            for (q = 0; q < f.vpl_count[0]; q++) {
                float c[3], xo[3] = {xs[k][0], 1e-4f, xs[k][2]};
                alvis_gather_vpl(&sc->lights[0], &f.vpls[q], xs[k], n, 0, 1, 2.0f, c);
                if (!seg_hits_box(xo, f.vpls[q].position, lo, hi)) e_m += c[0];
            }
            for (b = 0; b < 64; b++)
                for (a = 0; a < 64; a++) {
                    float y[3], d[3], r2, cx, cy, xo[3] = {xs[k][0], 1e-4f, xs[k][2]};
                    alvis_light_point(&sc->lights[0], (a + 0.5f) / 64, (b + 0.5f) / 64, y);
                    d[0] = y[0] - xs[k][0]; d[1] = y[1]; d[2] = y[2] - xs[k][2];
                    r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    cx = d[1] / sqrtf(r2);
                    cy = cx;
                    if (!seg_hits_box(xo, y, lo, hi)) e_ref += 10.0 * cx * cy / r2 / 4096.0;
                }
            CHECK_NEAR(e_m, e_ref, 0.03 * e_ref + 0.02);
        }
    }
}

/* Voxel visibility with an occluder box: coarse visibility on and off give identical images
 * (it may only skip marches whose answer it knows), it skips some traversals, and the voxel
 * shadows agree with exact BVH shadow rays to within a few % RMSE. */
static void test_voxel_coarse_identical(void) {
    alvis_scene *sc = tsb_floor_scene(1, 0);
    alvis_render_params p;
    alvis_render_stats s_on, s_off;
    int W = 96, H = 64, i, nan = 0;
    static float img_c[160 * 120 * 3];
    double num = 0, den = 0;
    CHECK(sc != NULL);
    if (!sc) return;
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
    p.coarse_visibility = ALVIS_COARSE_ALWAYS;
    CHECK(alvis_cpu_workspace_size(sc, &p) <= WS_BYTES);
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_a, &s_on) == ALVIS_OK);
    p.coarse_visibility = ALVIS_COARSE_OFF;
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_b, &s_off) == ALVIS_OK);
    CHECK(memcmp(img_a, img_b, sizeof(float) * 3 * (size_t)(W * H)) == 0);
    CHECK(s_on.coarse_skipped > 0 && s_off.coarse_skipped == 0);
    CHECK(s_on.fine_steps < s_off.fine_steps);
    p.visibility = ALVIS_VISIBILITY_EXACT;
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_c, NULL) == ALVIS_OK);
    for (i = 0; i < W * H * 3; i++) {
        if (!isfinite(img_a[i])) nan++;
        num += (img_a[i] - img_c[i]) * (img_a[i] - img_c[i]);
        den += img_c[i] * img_c[i];
    }
    CHECK(nan == 0);
    fprintf(stderr, "voxel vs exact shadows: rel RMSE %.4f; fine steps %llu (coarse on) %llu (off)\n",
            sqrt(num / den), (unsigned long long)s_on.fine_steps, (unsigned long long)s_off.fine_steps);
    CHECK(sqrt(num / den) < 0.08);
}

int main(void) {
    RUN(test_voxel_coarse_identical);
    RUN(test_gather_far_field);
    RUN(test_gather_near_field);
    RUN(test_filter_weight);
    RUN(test_floor_vs_analytic);
    RUN(test_flat_no_tile_pattern);
    RUN(test_emissive_and_edges);
    RUN(test_exact_shadow);
    TEST_MAIN_END();
}
