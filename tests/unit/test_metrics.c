/* Tests core/metrics.c against values computed by hand (in the comments). */
#include <stdlib.h>

#include "alvis_bvh.h"
#include "alvis_metrics.h"
#include "harness.h"
#include "scene_builder.h"

/* a = [1,2,3 | 0,0,0], b = [1,1,1 | 0,0,2]: d = 0,1,2,0,0,-2, sum d^2 = 9, n = 6 */
static const float A[6] = {1, 2, 3, 0, 0, 0}, B[6] = {1, 1, 1, 0, 0, 2};

static void test_compare_hand_values(void) {
    alvis_compare_result r;
    CHECK(alvis_image_compare(A, B, NULL, 2, 1, &r) == ALVIS_OK);
    CHECK(r.pixels == 2 && r.valid == 2 && r.nonfinite == 0);
    CHECK_NEAR(r.rmse, 1.224744871, 1e-9);      /* sqrt(9/6) */
    CHECK_NEAR(r.mean_b, 5.0 / 6.0, 1e-12);
    CHECK_NEAR(r.rel_rmse, 1.469693846, 1e-9);  /* 1.2247449 / (5/6) */
    /* (1/1.01 + 4/1.01 + 4/4.01) / 6 = (4.95049505 + 0.99750623) / 6 */
    CHECK_NEAR(r.relmse, 0.991333547, 1e-9);
    CHECK_NEAR(r.peak, 2.0, 0);
    CHECK_NEAR(r.psnr, 4.259687323, 1e-8);      /* 10 log10(4 / 1.5) */
    CHECK_NEAR(r.max_abs, 2.0, 0);
    CHECK_NEAR(r.bias, 0.2, 1e-12);             /* (1/6) / (5/6) */
}

static void test_compare_mask_restricts_all(void) {
    const float mask[6] = {0, 0.5f, 0, 0, 0, 0}; /* pixel 0 only */
    alvis_compare_result r;
    CHECK(alvis_image_compare(A, B, mask, 2, 1, &r) == ALVIS_OK);
    CHECK(r.pixels == 1 && r.valid == 1);
    CHECK_NEAR(r.rmse, 1.290994449, 1e-9);      /* sqrt(5/3) */
    CHECK_NEAR(r.rel_rmse, 1.290994449, 1e-9);  /* mean_b = 1 */
    CHECK_NEAR(r.relmse, 1.650165017, 1e-9);    /* 5 / 1.01 / 3 */
    CHECK_NEAR(r.psnr, -2.218487496, 1e-8);     /* peak 1: 10 log10(3/5) */
    CHECK_NEAR(r.max_abs, 2.0, 0);
    CHECK_NEAR(r.bias, 1.0, 1e-12);             /* (3/3) / 1 */
    {
        const float nanmask[6] = {0, 0, 0, NAN, 0, 0}; /* NaN selects */
        CHECK(alvis_image_compare(A, B, nanmask, 2, 1, &r) == ALVIS_OK);
        CHECK(r.pixels == 1);
        CHECK_NEAR(r.rmse, 1.154700538, 1e-9);  /* pixel 1: sqrt(4/3) */
    }
}

static void test_compare_nonfinite_pixels_counted_and_excluded(void) {
    float a[6] = {1, 2, 3, 0, INFINITY, 0}, b[6] = {1, 1, 1, 0, 0, 2};
    alvis_compare_result r;
    CHECK(alvis_image_compare(a, b, NULL, 2, 1, &r) == ALVIS_OK);
    CHECK(r.pixels == 2 && r.nonfinite == 1 && r.valid == 1);
    CHECK_NEAR(r.rmse, 1.290994449, 1e-9);      /* as if masked to pixel 0 */
    a[4] = 0;
    b[0] = NAN;                                 /* a bad reference pixel is excluded too */
    CHECK(alvis_image_compare(a, b, NULL, 2, 1, &r) == ALVIS_OK);
    CHECK(r.nonfinite == 0 && r.nonfinite_b == 1 && r.valid == 1);
    CHECK_NEAR(r.rmse, 1.154700538, 1e-9);
    CHECK(isfinite(r.psnr));
}

static void test_compare_edges(void) {
    const float z[3] = {0, 0, 0}, one[3] = {1, 1, 1}, m0[3] = {0, 0, 0};
    alvis_compare_result r;
    /* identical all-zero: peak 1 (documented), psnr +inf, rel_rmse 0 */
    CHECK(alvis_image_compare(z, z, NULL, 1, 1, &r) == ALVIS_OK);
    CHECK(r.rmse == 0 && r.rel_rmse == 0 && r.peak == 1.0 && isinf(r.psnr) && r.psnr > 0);
    /* a = 1 against b = 0: mse 1, peak 1 -> psnr 0; rel_rmse +inf; relmse 1/0.01 = 100 */
    CHECK(alvis_image_compare(one, z, NULL, 1, 1, &r) == ALVIS_OK);
    CHECK_NEAR(r.psnr, 0.0, 1e-12);
    CHECK(isinf(r.rel_rmse));
    CHECK(isinf(r.bias) && r.bias > 0);
    CHECK_NEAR(r.relmse, 100.0, 1e-9);
    CHECK(alvis_image_compare(z, one, NULL, 1, 1, &r) == ALVIS_OK); /* black against 1 */
    CHECK_NEAR(r.bias, -1.0, 0);
    /* empty mask: nothing selected */
    CHECK(alvis_image_compare(one, z, m0, 1, 1, &r) == ALVIS_OK);
    CHECK(r.pixels == 0 && r.rmse == 0 && r.max_abs == 0 && isinf(r.psnr));
    /* bad arguments */
    CHECK(alvis_image_compare(NULL, z, NULL, 1, 1, &r) == ALVIS_E_ARGUMENT);
    CHECK(alvis_image_compare(z, NULL, NULL, 1, 1, &r) == ALVIS_E_ARGUMENT);
    CHECK(alvis_image_compare(z, z, NULL, 0, 1, &r) == ALVIS_E_ARGUMENT);
    CHECK(alvis_image_compare(z, z, NULL, 1, -1, &r) == ALVIS_E_ARGUMENT);
    CHECK(alvis_image_compare(z, z, NULL, 1, 1, NULL) == ALVIS_E_ARGUMENT);
}

/* The bias and rel_rmse of an all-black image over any selection: bias exactly -1 and
 * rel_rmse = sqrt(mean b^2) / mean b >= 1, so a bound below 1 on rel_rmse or a bias bound of
 * |bias| < 1 fails a black render. b = 1, 2, 3, 4 (one pixel per channel triple, grey):
 * mean 2.5, mean b^2 7.5 -> rel_rmse sqrt(7.5) / 2.5. */
static void test_black_image_scores(void) {
    const float b[12] = {1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4};
    float a[12] = {0};
    alvis_compare_result r;
    CHECK(alvis_image_compare(a, b, NULL, 4, 1, &r) == ALVIS_OK);
    CHECK_NEAR(r.bias, -1.0, 1e-15);
    CHECK_NEAR(r.rel_rmse, 1.095445115, 1e-9);
    /* a uniform 10% over-estimate: bias 0.1, rel_rmse sqrt(mean (0.1 b)^2) / mean b */
    for (int i = 0; i < 12; i++) a[i] = 1.1f * b[i];
    CHECK(alvis_image_compare(a, b, NULL, 4, 1, &r) == ALVIS_OK);
    CHECK_NEAR(r.bias, 0.1, 1e-6);
    CHECK_NEAR(r.rel_rmse, 0.1095445115, 1e-6);
}

/* The receiver mask of a hand-made view. Camera at the origin looking down -Z, yfov 90 degrees,
 * 8 x 8 pixels: pixel (i, j) looks through (x, y, -1) with x = (i + 0.5) / 4 - 1,
 * y = 1 - (j + 0.5) / 4.
 *   quad at z = -0.5, x in [-0.75, 0], y in [-0.75, 0.75] (seen at 2x, 2y)  -> columns 0-3: in
 *     front of the light's plane but facing the camera, away from the light: unlit
 *   light, z = -1, x in [0, 0.5], y in [-1.5, 1.5], front +Z               -> columns 4-5:
 *     emitter (also where the wall lies behind it: the light is closer)
 *   wall, z = -2, x in [0, 4], y in [-4, 0] (seen at x/2, y/2)             -> columns 6-7 of
 *     rows 4-7: behind the light's plane, so a receiver of a two-sided light and unlit for a
 *     one-sided one; rows 0-3 of columns 6-7 see nothing (background)
 * Two-sided: receiver 8, unlit 32, emitter 16, background 8; one-sided: receiver 0, unlit 40. */
static void receiver_view(int two_sided, alvis_bvh *bvh, void **mem) {
    static const float r0[3] = {-0.75f, -0.75f, -0.5f}, r1[3] = {0, -0.75f, -0.5f},
                       r3[3] = {-0.75f, 0.75f, -0.5f};
    static const float l0[3] = {0, -1.5f, -1}, l1[3] = {0.5f, -1.5f, -1}, l3[3] = {0, 1.5f, -1};
    static const float w0[3] = {0, -4, -2}, w1[3] = {4, -4, -2}, w3[3] = {0, 0, -2};
    static const float eye[3] = {0, 0, 0}, at[3] = {0, 0, -1};
    alvis_scene *sc;
    tsb_reset();
    tsb_quad(tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0), r0, r1, r3);
    tsb_quad(tsb_material(1, 1, 1, 2, 2, 2, two_sided), l0, l1, l3);
    tsb_quad(tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0), w0, w1, w3);
    tsb_look_at(eye, at, 1.5707963f);
    sc = tsb_finish();
    *mem = NULL;
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(sc->light_count == 1 && sc->lights[0].two_sided == two_sided);
    *mem = malloc(alvis_bvh_size(sc->triangle_count));
    CHECK(*mem && alvis_bvh_build(sc, *mem, alvis_bvh_size(sc->triangle_count), bvh) == ALVIS_OK);
}

static void test_receiver_mask(void) {
    static float mask[8 * 8 * 3];
    alvis_pixel_counts n;
    alvis_bvh bvh;
    void *mem;
    receiver_view(1, &bvh, &mem);
    if (!mem) return;
    CHECK(alvis_receiver_mask(&bvh, &tsb_scene.camera, 8, 8, mask, &n) == ALVIS_OK);
    CHECK(n.receiver == 8 && n.unlit == 32 && n.emitter == 16 && n.background == 8);
    for (int j = 0; j < 8; j++)
        for (int i = 0; i < 8; i++) {
            float want = i >= 6 && j >= 4 ? 1.0f : 0.0f;
            const float *p = mask + (j * 8 + i) * 3;
            if (p[0] != want || p[1] != want || p[2] != want) {
                CHECK(p[0] == want && p[1] == want && p[2] == want);
                fprintf(stderr, "  at pixel (%d, %d)\n", i, j);
            }
        }
    /* the same view from behind (z = -3 looking +Z): the two-sided light is seen, and the
     * quad at z = -0.5 now faces it: a receiver */
    {
        static const float eye2[3] = {0, 0, -3}, at2[3] = {0, 0, 0};
        alvis_camera keep = tsb_scene.camera;
        tsb_look_at(eye2, at2, 1.5707963f);
        CHECK(alvis_receiver_mask(&bvh, &tsb_scene.camera, 8, 8, mask, &n) == ALVIS_OK);
        CHECK(n.emitter > 0 && n.receiver > 0 && n.receiver + n.unlit + n.emitter + n.background == 64);
        tsb_scene.camera = keep;
    }
    CHECK(alvis_receiver_mask(NULL, &tsb_scene.camera, 8, 8, mask, &n) == ALVIS_E_ARGUMENT);
    CHECK(alvis_receiver_mask(&bvh, NULL, 8, 8, mask, &n) == ALVIS_E_ARGUMENT);
    CHECK(alvis_receiver_mask(&bvh, &tsb_scene.camera, 0, 8, mask, &n) == ALVIS_E_ARGUMENT);
    CHECK(alvis_receiver_mask(&bvh, &tsb_scene.camera, 8, 8, NULL, &n) == ALVIS_E_ARGUMENT);
    CHECK(n.receiver == 0 && n.emitter == 0 && n.background == 0 && n.unlit == 0);
    free(mem);
    /* one-sided: the wall is behind the light's emitting plane */
    receiver_view(0, &bvh, &mem);
    if (!mem) return;
    CHECK(alvis_receiver_mask(&bvh, &tsb_scene.camera, 8, 8, mask, &n) == ALVIS_OK);
    CHECK(n.receiver == 0 && n.unlit == 40 && n.emitter == 16 && n.background == 8);
    free(mem);
}

int main(void) {
    RUN(test_compare_hand_values);
    RUN(test_compare_mask_restricts_all);
    RUN(test_compare_nonfinite_pixels_counted_and_excluded);
    RUN(test_compare_edges);
    RUN(test_black_image_scores);
    RUN(test_receiver_mask);
    TEST_MAIN_END();
}
