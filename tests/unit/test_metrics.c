/* Tests core/metrics.c against values computed by hand (in the comments). */
#include "alvis_metrics.h"
#include "harness.h"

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
    CHECK_NEAR(r.relmse, 100.0, 1e-9);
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

int main(void) {
    RUN(test_compare_hand_values);
    RUN(test_compare_mask_restricts_all);
    RUN(test_compare_nonfinite_pixels_counted_and_excluded);
    RUN(test_compare_edges);
    TEST_MAIN_END();
}
