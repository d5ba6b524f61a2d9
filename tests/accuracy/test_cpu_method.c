/* Accuracy of the CPU method against the Embree reference (platform/reference.c) on the
 * generated box_shadow scene, over the receivers (alvis_receiver_mask: rel_rmse and bias; the
 * background and the light's own pixels are exact and would let a black render pass);
 * thread-count independence of platform/cpu_mt.c.
 * With ALVIS_MEASURE_DEMO=1 it also measures data/scenes/demo.gltf at 320x180 (brute vs
 * interleaved vs reference, writes out/method_demo_*.png) and prints the numbers. */
#include <stdlib.h>

#include "alvis_bvh.h"
#include "alvis_cpu.h"
#include "alvis_io.h"
#include "alvis_metrics.h"
#include "alvis_reference.h"
#include "alvis_render.h"
#include "harness.h"

/* a against the reference b over the receivers of sc's view (the reference's camera) */
static alvis_compare_result recv_error(const alvis_scene *sc, const float *a, const float *b,
                                       int W, int H) {
    alvis_compare_result r;
    alvis_camera cam;
    alvis_bvh bvh;
    size_t size = alvis_bvh_size(sc->triangle_count);
    void *mem = malloc(size ? size : 1);
    float *mask = malloc(sizeof(float) * 3 * (size_t)W * H);
    memset(&r, 0, sizeof r);
    r.rel_rmse = r.bias = HUGE_VAL;
    if (sc->has_camera) cam = sc->camera;
    else alvis_camera_fit(sc->bounds_min, sc->bounds_max, &cam);
    if (!mem || !mask || alvis_bvh_build(sc, mem, size, &bvh) != ALVIS_OK ||
        alvis_receiver_mask(&bvh, &cam, W, H, mask, NULL) != ALVIS_OK ||
        alvis_image_compare(a, b, mask, W, H, &r) != ALVIS_OK)
        fprintf(stderr, "receiver error: failed\n");
    free(mem);
    free(mask);
    return r;
}

static int compare_scene(const char *path, int W, int H, int strata, int passes, int verbose,
                         alvis_compare_result *e_brute, alvis_compare_result *e_ilv,
                         float **ilv_out) {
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
    *e_brute = recv_error(&sc, a, ref, W, H);
    *e_ilv = recv_error(&sc, b, ref, W, H);
    if (verbose) {
        alvis_image_write("out/method_demo_reference.png", ref, W, H, err, sizeof err);
        alvis_image_write("out/method_demo_brute.png", a, W, H, err, sizeof err);
        alvis_image_write("out/method_demo_interleaved.png", b, W, H, err, sizeof err);
        p.visibility = ALVIS_VISIBILITY_NONE;
        alvis_cpu_render_mt(&sc, &p, 2, a, NULL, err, sizeof err);
        fprintf(stderr, "  (unshadowed interleaved vs reference: %.4f)\n",
                recv_error(&sc, a, ref, W, H).rel_rmse);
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

/* Bounds: 2x the measured receiver values, rounded up (measured rel_rmse / bias with the
 * default preset of 128 VPLs / 512 voxels: brute 0.032 / -0.010, interleaved 0.058 / -0.013;
 * with 256 / 128 before issue 15: 0.053 / -0.029, 0.065 / -0.032); the interleaved error
 * within 1.9x brute's + 0.005 (1.5x before: brute dropped with the finer grid while the
 * interleave now spreads half the VPLs, 8 a pixel instead of 16; interleaved itself dropped).
 * (Before: sqrt(sum d^2 / sum ref^2) over the whole image, < 0.05.) */
static void test_box_shadow_vs_reference(void) {
    alvis_compare_result eb, ei;
    eb.rel_rmse = ei.rel_rmse = eb.bias = ei.bias = 1;
    CHECK(compare_scene("data/scenes/box_shadow.gltf", 128, 96, 16, 2, 0, &eb, &ei, NULL));
    fprintf(stderr, "box_shadow 128x96 receivers: rel RMSE brute %.4f (bias %+.4f), interleaved "
            "%.4f (bias %+.4f)\n", eb.rel_rmse, eb.bias, ei.rel_rmse, ei.bias);
    CHECK(eb.rel_rmse < 0.07 && fabs(eb.bias) < 0.02);
    CHECK(ei.rel_rmse <= 1.9 * eb.rel_rmse + 0.005 && ei.rel_rmse < 0.12 && fabs(ei.bias) < 0.03);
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
        alvis_compare_result eb, ei;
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
                   "+ filter %.4f (receivers); per-tile-position mean of interleaved/reference "
                   "%.4f..%.4f\n", eb.rel_rmse, ei.rel_rmse, lo, hi);
            free(ilv);
        }
    }
    TEST_MAIN_END();
}
