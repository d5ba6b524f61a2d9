/* Unit tests of core/analytic.c against textbook closed forms. */
#include "alvis_analytic.h"
#include "harness.h"

/* A square light off to one side of a tilted receiver, against a 1000 x 1000 midpoint-rule
 * quadrature of cos cos / r^2 (an independent numerical expectation). */
static void test_against_quadrature(void) {
    float poly[4][3] = {{0.5f, -0.5f, 1}, {1.5f, -0.5f, 1}, {1.5f, 0.5f, 1}, {0.5f, 0.5f, 1.2f}};
    float x[3] = {0.1f, 0.2f, 0.0f}, n[3] = {0.3f, 0.0f, 0.953939f};
    double sum = 0.0, g;
    int i, j, N = 1000;
    poly[3][2] = 1.0f;
    for (j = 0; j < N; j++)
        for (i = 0; i < N; i++) {
            double px = 0.5 + (i + 0.5) / N, py = -0.5 + (j + 0.5) / N, pz = 1.0;
            double dx = px - x[0], dy = py - x[1], dz = pz - x[2], r2 = dx * dx + dy * dy + dz * dz;
            double cx = (dx * n[0] + dy * n[1] + dz * n[2]) / sqrt(r2), cy = dz / sqrt(r2);
            if (cx > 0) sum += cx * cy / r2 / ((double)N * N);
        }
    g = alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n);
    CHECK_NEAR(g / sum, 1.0, 1e-4);
}

static void test_square_corner_formula(void) {
    /* receiver under the corner of a w x w square at height h, parallel:
     * G = 1/2 [ w/sqrt(h^2+w^2) * atan(w/sqrt(h^2+w^2)) * 2 ] ... use the standard result
     * F = (1/2pi)(A atan(B) + B atan(A))*... with A=B=w/h: G = pi F. */
    float poly[4][3] = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    float x[3] = {0, 0, 0}, n[3] = {0, 0, 1};
    double a = 1.0, F = 1.0 / (2.0 * 3.14159265358979) *
                         (2.0 * a / sqrt(1 + a * a) * atan(a / sqrt(1 + a * a)));
    double g = alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n);
    CHECK_NEAR(g, 3.14159265358979 * F, 1e-5);
}

static void test_hemisphere_clip_and_edges(void) {
    float poly[4][3] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    float below[4][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}};
    float x[3] = {0, 0, 0}, n[3] = {0, 0, 1}, nside[3] = {1, 0, 0};
    float nanp[3][3] = {{0, 0, 1}, {NAN, 0, 1}, {0, 1, 1}};
    /* receiver touching the light inside it: the light fills the hemisphere, G = pi */
    CHECK_NEAR(alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n), 3.14159265, 1e-5);
    /* entirely below the tangent plane */
    CHECK_NEAR(alvis_polygon_cosine_integral((const float(*)[3])below, 4, x, n), 0.0, 0);
    /* receiver touching an infinite-ish light edge-on: half of it above -> pi/2 at most */
    {
        float big[4][3] = {{-1e3f, -1e3f, 1e-3f}, {1e3f, -1e3f, 1e-3f}, {1e3f, 1e3f, 1e-3f},
                           {-1e3f, 1e3f, 1e-3f}};
        double g = alvis_polygon_cosine_integral((const float(*)[3])big, 4, x, n);
        CHECK(g <= 3.1416 && g > 3.14);
        g = alvis_polygon_cosine_integral((const float(*)[3])big, 4, x, nside);
        CHECK_NEAR(g, 3.14159265 / 2, 2e-3); /* vertical receiver under a ceiling: F = 1/2 */
    }
    CHECK(alvis_polygon_cosine_integral((const float(*)[3])nanp, 3, x, n) == 0.0f);
    CHECK(alvis_polygon_cosine_integral((const float(*)[3])poly, 2, x, n) == 0.0f);
}

static void test_convex_clip(void) {
    float a[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
    float b[4][3] = {{1, 1, 0}, {1, 3, 0}, {3, 3, 0}, {3, 1, 0}}; /* other winding */
    float out[ALVIS_POLY_MAX][3], n[3] = {0, 0, 1};
    int m = alvis_polygon_clip_convex((const float(*)[3])a, 4, (const float(*)[3])b, 4, n, out,
                                      ALVIS_POLY_MAX);
    CHECK(m >= 4);
    CHECK_NEAR(alvis_polygon_area((const float(*)[3])out, m), 1.0, 1e-6);
}

int main(void) {
    RUN(test_against_quadrature);
    RUN(test_square_corner_formula);
    RUN(test_hemisphere_clip_and_edges);
    RUN(test_convex_clip);
    TEST_MAIN_END();
}
