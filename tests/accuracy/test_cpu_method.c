/* Accuracy of the CPU method against the Embree reference (platform/reference.c) on the
 * generated box_shadow scene; thread-count independence of platform/cpu_mt.c.
 * With ALVIS_MEASURE_DEMO=1 it also measures data/scenes/demo.gltf at 320x180 (brute vs
 * interleaved vs reference, writes out/method_demo_*.png) and prints the numbers. */
#include <stdlib.h>

#include "alvis_cpu.h"
#include "alvis_io.h"
#include "alvis_reference.h"
#include "alvis_render.h"
#include "harness.h"

static double rel_rmse(const float *a, const float *b, int n) {
    double num = 0, den = 0;
    int i;
    for (i = 0; i < n * 3; i++) {
        num += ((double)a[i] - b[i]) * ((double)a[i] - b[i]);
        den += (double)b[i] * b[i];
    }
    return den > 0 ? sqrt(num / den) : 0.0;
}

static int compare_scene(const char *path, int W, int H, int strata, int passes, int verbose,
                         double *e_brute, double *e_ilv, float **ilv_out) {
    alvis_scene sc;
    alvis_reference_desc rd;
    alvis_render_params p;
    char err[256];
    float *ref = malloc(sizeof(float) * 3 * (size_t)W * H);
    float *a = malloc(sizeof(float) * 3 * (size_t)W * H);
    float *b = malloc(sizeof(float) * 3 * (size_t)W * H);
    int ok = 0;
    memset(&sc, 0, sizeof sc);
    if (!ref || !a || !b) goto done;
    if (alvis_scene_import(path, &sc, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        goto done;
    }
    memset(&rd, 0, sizeof rd);
    rd.width = W;
    rd.height = H;
    rd.strata = strata;
    rd.passes = passes;
    if (alvis_reference_render(&sc, &rd, ref, NULL, NULL, err, sizeof err) != ALVIS_OK) goto done;
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
    p.tile_w = p.tile_h = 1;
    if (alvis_cpu_render_mt(&sc, &p, 2, a, NULL, err, sizeof err) != ALVIS_OK) goto done;
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
    if (alvis_cpu_render_mt(&sc, &p, 2, b, NULL, err, sizeof err) != ALVIS_OK) goto done;
    *e_brute = rel_rmse(a, ref, W * H);
    *e_ilv = rel_rmse(b, ref, W * H);
    if (verbose) {
        alvis_image_write("out/method_demo_reference.png", ref, W, H, err, sizeof err);
        alvis_image_write("out/method_demo_brute.png", a, W, H, err, sizeof err);
        alvis_image_write("out/method_demo_interleaved.png", b, W, H, err, sizeof err);
        p.visibility = ALVIS_VISIBILITY_NONE;
        alvis_cpu_render_mt(&sc, &p, 2, a, NULL, err, sizeof err);
        fprintf(stderr, "  (unshadowed interleaved vs reference: %.4f)\n", rel_rmse(a, ref, W * H));
    }
    if (ilv_out) {
        /* interleaved / reference where the reference is lit (for the tile-pattern check) */
        int i;
        for (i = 0; i < W * H * 3; i++) b[i] = ref[i] > 0.02f ? b[i] / ref[i] : -1.0f;
        *ilv_out = b;
        b = NULL;
    }
    ok = 1;
done:
    if (sc.positions) alvis_scene_free(&sc);
    free(ref);
    free(a);
    free(b);
    return ok;
}

static void test_box_shadow_vs_reference(void) {
    double eb = 1, ei = 1;
    CHECK(compare_scene("data/scenes/box_shadow.gltf", 128, 96, 16, 2, 0, &eb, &ei, NULL));
    fprintf(stderr, "box_shadow 128x96: rel RMSE brute %.4f, interleaved %.4f\n", eb, ei);
    CHECK(eb < 0.05);
    CHECK(ei <= 1.5 * eb + 0.005);
}

static void test_threads_identical(void) {
    alvis_scene sc;
    alvis_render_params p;
    alvis_render_stats s1, s3;
    char err[256];
    static float a[80 * 60 * 3], b[80 * 60 * 3];
    memset(&sc, 0, sizeof sc);
    CHECK(alvis_scene_import("data/scenes/box_shadow.gltf", &sc, err, sizeof err) == ALVIS_OK);
    if (!sc.positions) return;
    alvis_quality_preset(ALVIS_QUALITY_FAST, 80, 60, &p);
    CHECK(alvis_cpu_render_mt(&sc, &p, 1, a, &s1, err, sizeof err) == ALVIS_OK);
    CHECK(alvis_cpu_render_mt(&sc, &p, 3, b, &s3, err, sizeof err) == ALVIS_OK);
    CHECK(memcmp(a, b, sizeof a) == 0);
    CHECK(s1.fine_steps == s3.fine_steps && s1.vpl_evaluations == s3.vpl_evaluations);
    p.tile_w = 0;
    CHECK(alvis_cpu_render_mt(&sc, &p, 2, a, NULL, err, sizeof err) == ALVIS_E_ARGUMENT);
    CHECK(!strcmp(err, "alvis_cpu_render_mt: invalid render parameters"));
    alvis_scene_free(&sc);
}

int main(void) {
    RUN(test_box_shadow_vs_reference);
    RUN(test_threads_identical);
    if (getenv("ALVIS_MEASURE_DEMO")) {
        double eb = 0, ei = 0;
        float *ilv = NULL;
        if (compare_scene("data/scenes/demo.gltf", 320, 180, 32, 2, 1, &eb, &ei, &ilv)) {
            /* tile pattern: per tile position mean over the image, relative to the overall */
            double m[16] = {0}, c[16] = {0}, all = 0, lo = 1e9, hi = -1e9;
            int i, j, k;
            for (j = 0; j < 180; j++)
                for (i = 0; i < 320; i++)
                    if (ilv[(j * 320 + i) * 3 + 1] >= 0) {
                        m[(j % 4) * 4 + i % 4] += ilv[(j * 320 + i) * 3 + 1];
                        c[(j % 4) * 4 + i % 4] += 1;
                    }
            for (k = 0; k < 16; k++) m[k] /= c[k] > 0 ? c[k] : 1;
            for (k = 0; k < 16; k++) all += m[k] / 16;
            for (k = 0; k < 16; k++) {
                if (m[k] / all < lo) lo = m[k] / all;
                if (m[k] / all > hi) hi = m[k] / all;
            }
            printf("demo 320x180: rel RMSE vs reference: brute (256 VPLs) %.4f, interleaved 4x4 "
                   "+ filter %.4f; per-tile-position mean of interleaved/reference %.4f..%.4f\n", eb, ei, lo, hi);
            free(ilv);
        }
    }
    TEST_MAIN_END();
}
