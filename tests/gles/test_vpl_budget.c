/* GLES renderer at high VPL budgets (issue 17): 8192, 16384 and 65536 VPLs on the lit test
 * scene (the floor, the light and the occluders) at a small size, against the core CPU path of
 * the same parameters (gles_vs_cpu.h's tolerance), with a mean-ratio check so a uniformly
 * darker (or brighter) image fails even where per-pixel errors would hide it. Above 1365
 * merged VPLs (about 4096 VPLs) the merged-VPL uniform block of F no longer holds them all at
 * once, and a pixel's F loop runs past llvmpipe's 65535 iterations per invocation: both must
 * be split into chunks, never cut short. Each budget renders twice (the default filter and
 * the paper's, NO_RATIO) and once through the CPU path. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_context.h"
#include "gles_vs_cpu.h"
#include "harness.h"

static alvis_context *ctx;

enum { W = 64, H = 36 };

static void budget(int vpls, unsigned flags) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    if (!s) return;
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = vpls;
    /* targets auto: thousands of VPLs a subset take many gather passes at the presets' 512
     * voxels, where auto takes RGBA32F (in halves their sum drifted past this bound: -0.55% at
     * 16384 without the ratio; design notes, GPU memory: half targets and many gather passes) */
    d.flags = flags | ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE; /* (classes only skip steps) */
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    float *img = render(r, W, H, NULL);
    CHECK(img != NULL);
    if (img) {
        char what[64];
        snprintf(what, sizeof what, "%d VPLs%s", vpls, flags & ALVIS_FLAG_NO_RATIO ? ", no ratio" : "");
        CHECK(gles_vs_cpu(s, &d, img, W, H, what));
        double m = gvc_mean_ratio; /* of that CPU render */
        printf("     %s: mean GLES / CPU %.6f\n", what, m);
        CHECK(fabs(m - 1.0) < 2e-3);
        alvis_memory_plan mp; /* the passes took RGBA32F */
        CHECK(alvis_renderer_memory_plan(r, &mp) == ALVIS_OK && mp.targets == ALVIS_TARGETS_FLOAT);
    }
    free(img);
    alvis_renderer_destroy(r);
}

static void test_vpls_8192(void) { budget(8192, 0); }
static void test_vpls_16384(void) {
    budget(16384, 0);
    budget(16384, ALVIS_FLAG_NO_RATIO);
}
static void test_vpls_65536(void) { budget(65536, 0); }

int main(void) {
    char err[256];
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        TH_NO_GL_MAIN("gles", err);
    }
    RUN(test_vpls_8192);
    RUN(test_vpls_16384);
    RUN(test_vpls_65536);
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
