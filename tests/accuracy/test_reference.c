/* Accuracy of the Embree reference renderer against closed forms (Lambert's polygon formula,
 * core/alvis_analytic.h): an unoccluded rectangle light over a floor, the same with a parallel
 * square occluder (projected through the receiver onto the light plane), a 2x2 colour-block
 * light (pins the uv orientation), the light seen directly from its front and back, and the
 * renderer's edge cases. The expected values never go through the renderer's code: hit points
 * come from intersecting the camera ray with the known planes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "alvis_analytic.h"
#include "alvis_metrics.h"
#include "alvis_reference.h"
#include "harness.h"
#include "scene_builder.h"

#define W 48
#define H 32
#define PI 3.14159265358979323846

static float img[W * H * 3], expect[W * H * 3], se[W * H * 3], img2[W * H * 3];

/* light: 0.6 (x) by 0.4 (z) at height 1, facing down; its corners as the builder's p0, p1, p3 */
static const float LP0[3] = {-0.2f, 1.0f, -0.3f}, LP1[3] = {0.4f, 1.0f, -0.3f},
                   LP3[3] = {-0.2f, 1.0f, 0.1f};
static const float ALBEDO = 0.7f, LRAD = 2.0f;

static void light_poly(float dest[4][3]) {
    int k;
    for (k = 0; k < 3; k++) {
        dest[0][k] = LP0[k];
        dest[1][k] = LP1[k];
        dest[2][k] = LP1[k] + LP3[k] - LP0[k];
        dest[3][k] = LP3[k];
    }
}

/* world point of the builder quad's uv (u, v): uv (0,0) at p3, (1,1) at p1 */
static void light_at_uv(float u, float v, float dest[3]) {
    int k;
    for (k = 0; k < 3; k++) dest[k] = LP3[k] + u * (LP1[k] - LP0[k]) + v * (LP0[k] - LP3[k]);
}

static void floor_and_camera(void) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    float eye[3] = {0, 0.5f, 0}, at[3] = {0, 0, 0};
    int fm = tsb_material(ALBEDO, ALBEDO, ALBEDO, 0, 0, 0, 0);
    tsb_quad(fm, f0, f1, f3);
    tsb_look_at(eye, at, 1.0f);
}

/* floor hit of pixel (i, j) of the test camera (all pixels hit the floor) */
static void floor_hit(const alvis_scene *sc, int i, int j, float x[3]) {
    float o[3], d[3], t;
    int k;
    alvis_camera_ray(&sc->camera, W, H, (float)i + 0.5f, (float)j + 0.5f, o, d);
    t = -o[1] / d[1];
    for (k = 0; k < 3; k++) x[k] = o[k] + t * d[k];
}

static double render(const alvis_scene *sc, int passes, int strata, float *dest,
                     alvis_reference_stats *st) {
    alvis_reference_desc d;
    char err[256] = "";
    alvis_status s;
    memset(&d, 0, sizeof d);
    d.width = W;
    d.height = H;
    d.passes = passes;
    d.strata = strata;
    d.threads = 2;
    s = alvis_reference_render(sc, &d, dest, se, st, err, sizeof err);
    CHECK(s == ALVIS_OK);
    if (s != ALVIS_OK) fprintf(stderr, "%s\n", err);
    return 0;
}

static double rel_rmse(const float *a, const float *b) {
    alvis_compare_result r;
    CHECK(alvis_image_compare(a, b, NULL, W, H, &r) == ALVIS_OK);
    CHECK(r.nonfinite == 0 && r.valid == W * H);
    return r.rel_rmse;
}

static void test_unoccluded_rectangle(void) {
    const float n[3] = {0, 1, 0};
    float poly[4][3];
    alvis_reference_stats st;
    alvis_scene *sc;
    int i, j, k;
    double rr;
    tsb_reset();
    floor_and_camera();
    tsb_quad(tsb_material(0, 0, 0, LRAD, LRAD, LRAD, 0), LP0, LP1, LP3);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    light_poly(poly);
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            float x[3], g;
            floor_hit(sc, i, j, x);
            g = alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n);
            for (k = 0; k < 3; k++) expect[(j * W + i) * 3 + k] = (float)(ALBEDO / PI * LRAD * g);
        }
    render(sc, 4, 16, img, &st);
    rr = rel_rmse(img, expect);
    CHECK(rr < 0.005);
    fprintf(stderr, "unoccluded: rel_rmse %.5f, reported rel_stderr %.5f\n", rr, st.mean_rel_stderr);
    /* every pixel: 1 primary + 4 passes x 256 strata, all unoccluded and facing */
    CHECK(st.rays == (uint64_t)W * H * (1 + 4 * 256));
    CHECK(st.passes == 4 && st.max_strata == 16);
    CHECK(st.mean_rel_stderr > 0 && st.mean_rel_stderr < 0.005);
}

static void test_square_occluder(void) {
    const float n[3] = {0, 1, 0};
    const float o0[3] = {-0.1f, 0.6f, -0.3f}, o1[3] = {0.3f, 0.6f, -0.3f}, o3[3] = {-0.1f, 0.6f, 0.1f};
    float poly[4][3], occ[4][3];
    alvis_reference_stats st;
    alvis_scene *sc;
    int i, j, k, within = 0;
    double rr;
    tsb_reset();
    floor_and_camera();
    tsb_quad(tsb_material(0, 0, 0, LRAD, LRAD, LRAD, 0), LP0, LP1, LP3);
    tsb_quad(tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0), o0, o1, o3);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    light_poly(poly);
    for (k = 0; k < 3; k++) {
        occ[0][k] = o0[k];
        occ[1][k] = o1[k];
        occ[2][k] = o1[k] + o3[k] - o0[k];
        occ[3][k] = o3[k];
    }
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            float x[3], proj[4][3], cut[ALVIS_POLY_MAX][3], g, gc = 0.0f;
            int v, m;
            floor_hit(sc, i, j, x);
            for (v = 0; v < 4; v++) { /* central projection from x onto the plane y = 1 */
                float f = (1.0f - x[1]) / (occ[v][1] - x[1]);
                for (k = 0; k < 3; k++) proj[v][k] = x[k] + (occ[v][k] - x[k]) * f;
            }
            g = alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n);
            m = alvis_polygon_clip_convex((const float(*)[3])poly, 4, (const float(*)[3])proj, 4, n,
                                          cut, ALVIS_POLY_MAX);
            if (m >= 3) gc = alvis_polygon_cosine_integral((const float(*)[3])cut, m, x, n);
            for (k = 0; k < 3; k++)
                expect[(j * W + i) * 3 + k] = (float)(ALBEDO / PI * LRAD * (g - gc));
        }
    render(sc, 8, 32, img, &st);
    rr = rel_rmse(img, expect);
    CHECK(rr < 0.01);
    fprintf(stderr, "occluder: rel_rmse %.5f, reported rel_stderr %.5f\n", rr, st.mean_rel_stderr);
    /* the reported per-pixel standard error is honest: most pixels lie within 3 of them */
    for (i = 0; i < W * H * 3; i++)
        within += fabsf(img[i] - expect[i]) <= 3.0f * se[i] + 1e-6f * expect[i] + 1e-7f;
    CHECK(within > 0.9 * W * H * 3);
    /* umbra and penumbra pixels both occur */
    {
        int umbra = 0, lit = 0;
        for (i = 0; i < W * H; i++) {
            float full = 0;
            float x[3];
            floor_hit(sc, i % W, i / W, x);
            full = (float)(ALBEDO / PI * LRAD *
                           alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n));
            umbra += expect[i * 3] < 1e-3f * full;
            lit += expect[i * 3] > 0.999f * full;
        }
        CHECK(umbra > 0 && umbra + lit < W * H);
        fprintf(stderr, "occluder: %d umbra, %d lit of %d pixels\n", umbra, lit, W * H);
    }
}

/* 2x2 texture, row 0 on top: TL red, TR green, BL blue, BR white; factor 3 */
static float quad_tex[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};

static alvis_scene *textured_light_scene(int with_floor, int double_sided) {
    int lm;
    tsb_reset();
    if (with_floor) floor_and_camera();
    lm = tsb_material(0, 0, 0, 3, 3, 3, double_sided);
    tsb_mats[lm].emissive_image = tsb_image(2, 2, quad_tex);
    tsb_quad(lm, LP0, LP1, LP3);
    return with_floor ? tsb_finish() : NULL;
}

static void test_textured_blocks(void) {
    const float n[3] = {0, 1, 0};
    alvis_reference_stats st;
    alvis_scene *sc = textured_light_scene(1, 0);
    int i, j, k, bu, bv;
    double rr;
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(sc->lights[0].image != NULL);
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            float x[3], e[3] = {0, 0, 0};
            floor_hit(sc, i, j, x);
            for (bv = 0; bv < 2; bv++)
                for (bu = 0; bu < 2; bu++) {
                    float blk[4][3], g;
                    const float *c = quad_tex + (bv * 2 + bu) * 3;
                    light_at_uv(0.5f * (float)bu, 0.5f * (float)bv, blk[0]);
                    light_at_uv(0.5f * (float)(bu + 1), 0.5f * (float)bv, blk[1]);
                    light_at_uv(0.5f * (float)(bu + 1), 0.5f * (float)(bv + 1), blk[2]);
                    light_at_uv(0.5f * (float)bu, 0.5f * (float)(bv + 1), blk[3]);
                    g = alvis_polygon_cosine_integral((const float(*)[3])blk, 4, x, n);
                    for (k = 0; k < 3; k++) e[k] += 3.0f * c[k] * g;
                }
            for (k = 0; k < 3; k++) expect[(j * W + i) * 3 + k] = (float)(ALBEDO / PI * e[k]);
        }
    render(sc, 8, 0, img, &st); /* strata 0: from the 2x2 texture -> 8x8, texel-aligned */
    CHECK(st.max_strata == 8);
    rr = rel_rmse(img, expect);
    CHECK(rr < 0.005);
    fprintf(stderr, "textured: rel_rmse %.5f, reported rel_stderr %.5f\n", rr, st.mean_rel_stderr);
}

/* Looking straight at the light: each pixel shows its texel exactly (front), or nothing from the
 * back of a one-sided light, or the mirrored texture from the back of a two-sided one. */
static void view_light(float eye_y, int double_sided, int *bad) {
    float eye[3], at[3], c[3];
    alvis_scene *sc;
    alvis_reference_stats st;
    int i, j, k;
    light_at_uv(0.5f, 0.5f, c);
    eye[0] = c[0]; eye[1] = eye_y; eye[2] = c[2];
    at[0] = c[0]; at[1] = 1.0f; at[2] = c[2];
    textured_light_scene(0, double_sided);
    tsb_look_at(eye, at, 0.8f);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    render(sc, 2, 4, img, &st);
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            float o[3], d[3], x[3], t, u, v, e[3] = {0, 0, 0};
            alvis_camera_ray(&sc->camera, W, H, (float)i + 0.5f, (float)j + 0.5f, o, d);
            t = (1.0f - o[1]) / d[1];
            for (k = 0; k < 3; k++) x[k] = o[k] + t * d[k];
            /* invert light_at_uv: u along +x over 0.6, v along -z over 0.4 from p3 */
            u = (x[0] - LP3[0]) / 0.6f;
            v = (LP3[2] - x[2]) / 0.4f;
            if (eye_y < 1.0f || double_sided) {
                const float *tx = quad_tex + ((v < 0.5f ? 0 : 1) * 2 + (u < 0.5f ? 0 : 1)) * 3;
                for (k = 0; k < 3; k++) e[k] = 3.0f * tx[k];
            }
            for (k = 0; k < 3; k++) *bad += fabsf(img[(j * W + i) * 3 + k] - e[k]) > 1e-6f;
        }
}

static void test_light_seen_directly(void) {
    int bad = 0;
    view_light(0.8f, 0, &bad); /* from below: the front */
    CHECK(bad == 0);
    bad = 0;
    view_light(1.2f, 0, &bad); /* from above: the back of a one-sided light is black */
    CHECK(bad == 0);
    bad = 0;
    view_light(1.2f, 1, &bad); /* two-sided: the same texels, seen mirrored */
    CHECK(bad == 0);
}

static void test_no_light_and_empty_scene(void) {
    alvis_reference_stats st;
    alvis_scene *sc;
    int i, nz = 0;
    tsb_reset();
    floor_and_camera();
    sc = tsb_finish();
    CHECK(sc != NULL && sc->light_count == 0);
    if (!sc) return;
    for (i = 0; i < W * H * 3; i++) img[i] = 5.0f;
    render(sc, 2, 0, img, &st);
    for (i = 0; i < W * H * 3; i++) nz += img[i] != 0.0f || se[i] != 0.0f;
    CHECK(nz == 0);
    CHECK(st.rays == (uint64_t)W * H); /* primaries only */
    CHECK(st.mean_rel_stderr == 0.0);
    tsb_reset();
    sc = tsb_finish(); /* no triangles, no camera: alvis_camera_fit, background everywhere */
    CHECK(sc != NULL);
    if (!sc) return;
    for (i = 0; i < W * H * 3; i++) img[i] = 5.0f;
    render(sc, 1, 0, img, &st);
    for (i = 0; i < W * H * 3; i++) nz += img[i] != 0.0f;
    CHECK(nz == 0);
    CHECK(st.mean_rel_stderr == -1.0); /* one pass: not estimable */
}

static void test_nan_texel_and_determinism(void) {
    alvis_reference_stats st;
    alvis_scene *sc;
    int i, bad = 0;
    quad_tex[4] = NAN; /* TR texel's green */
    sc = textured_light_scene(1, 0);
    CHECK(sc != NULL);
    if (sc) {
        render(sc, 2, 4, img, &st);
        for (i = 0; i < W * H * 3; i++) bad += !isfinite(img[i]) || !isfinite(se[i]);
        CHECK(bad == 0);
    }
    quad_tex[4] = 1.0f;
    /* the same image whatever the thread count (per-pixel RNG) */
    sc = textured_light_scene(1, 0);
    if (sc) {
        alvis_reference_desc d;
        char err[128];
        memset(&d, 0, sizeof d);
        d.width = W;
        d.height = H;
        d.passes = 2;
        d.strata = 4;
        d.threads = 1;
        CHECK(alvis_reference_render(sc, &d, img, NULL, NULL, err, sizeof err) == ALVIS_OK);
        d.threads = 3;
        CHECK(alvis_reference_render(sc, &d, img2, NULL, NULL, err, sizeof err) == ALVIS_OK);
        CHECK(memcmp(img, img2, sizeof img) == 0);
        d.seed = 7; /* and a different one under another seed */
        CHECK(alvis_reference_render(sc, &d, img2, NULL, NULL, err, sizeof err) == ALVIS_OK);
        CHECK(memcmp(img, img2, sizeof img) != 0);
    }
}

static void test_arguments_and_strata(void) {
    alvis_reference_desc d;
    char err[128] = "";
    alvis_scene *sc;
    alvis_light l;
    alvis_image im = {2, 2, quad_tex};
    int ns, nt;
    tsb_reset();
    floor_and_camera();
    sc = tsb_finish();
    memset(&d, 0, sizeof d);
    d.width = 0;
    d.height = 4;
    CHECK(alvis_reference_render(sc, &d, img, NULL, NULL, err, sizeof err) == ALVIS_E_ARGUMENT);
    CHECK(strncmp(err, "reference: ", 11) == 0);
    d.width = 4;
    CHECK(alvis_reference_render(NULL, &d, img, NULL, NULL, err, sizeof err) == ALVIS_E_ARGUMENT);
    CHECK(alvis_reference_render(sc, &d, NULL, NULL, NULL, err, sizeof err) == ALVIS_E_ARGUMENT);
    d.passes = -1;
    CHECK(alvis_reference_render(sc, &d, img, NULL, NULL, err, sizeof err) == ALVIS_E_ARGUMENT);
    /* strata selection */
    memset(&l, 0, sizeof l);
    l.uv_s[0] = 1;
    l.uv_t[1] = 1;
    alvis_reference_light_strata(&l, 0, &ns, &nt);
    CHECK(ns == ALVIS_REFERENCE_CONST_STRATA && nt == ALVIS_REFERENCE_CONST_STRATA);
    l.image = &im;
    alvis_reference_light_strata(&l, 0, &ns, &nt);
    CHECK(ns == 8 && nt == 8);
    im.width = 64;
    im.height = 36;
    alvis_reference_light_strata(&l, 0, &ns, &nt);
    CHECK(ns == 64 && nt == 36);
    im.width = 100;
    im.height = 3;
    alvis_reference_light_strata(&l, 0, &ns, &nt);
    CHECK(ns == 64 && nt == 9);
    l.uv_s[0] = 0.5f; /* the light shows half the texture's width: 50 texels */
    alvis_reference_light_strata(&l, 0, &ns, &nt);
    CHECK(ns == 50);
    l.uv_s[0] = NAN;
    alvis_reference_light_strata(&l, 0, &ns, &nt);
    CHECK(ns == 8);
    alvis_reference_light_strata(&l, 100, &ns, &nt);
    CHECK(ns == 64 && nt == 64);
    alvis_reference_light_strata(&l, 5, &ns, &nt);
    CHECK(ns == 5 && nt == 5);
}

int main(void) {
    RUN(test_unoccluded_rectangle);
    RUN(test_square_occluder);
    RUN(test_textured_blocks);
    RUN(test_light_seen_directly);
    RUN(test_no_light_and_empty_scene);
    RUN(test_nan_texel_and_determinism);
    RUN(test_arguments_and_strata);
    TEST_MAIN_END();
}
