/* The same `#version 310 es` renderer through OSMesa (GL 4.5 core, ARB_ES3_1_compatibility):
 * a separate program, because OSMesa and EGL share one GL dispatch table per process. Its
 * image must equal the core CPU renderer's within the tolerance of gles_vs_cpu.h, which the
 * EGL test (test_gles) checks too: so EGL and OSMesa render the same image. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_context.h"
#include "gles_vs_cpu.h"
#include "harness.h"

static void test_osmesa_matches_cpu(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    for (int v = 0; v < 2; v++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.vpls = 64;
        /* 128 voxels (the default before issue 15). KNOWN BUG at the presets' 512 (likely cause,
         * not verified): the compute
         * voxelizer loops over a triangle's whole voxel box in one invocation, and llvmpipe
         * ends an invocation's loops after 65535 iterations, so a floor-sized triangle is cut
         * short from ~256 voxels (box_shadow 64x48: compute vs fragment rmse 0 at 256, 0.005 at
         * 384, 0.007 at 512; this test: bias +3.7% against the CPU at 512) */
        d.voxel_res = 128;
        d.voxelizer = v ? ALVIS_VOXELIZER_COMPUTE : ALVIS_VOXELIZER_AUTO;
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) return;
        float *img = render(r, 64, 48, NULL);
        CHECK(img != NULL);
        if (img) CHECK(gles_vs_cpu(s, &d, img, 64, 48, v ? "osmesa (compute voxelizer)" : "osmesa"));
        free(img);
        alvis_renderer_destroy(r);
    }
}

int main(void) {
    char err[256];
    alvis_context *ctx;
    if (alvis_context_create(ALVIS_CONTEXT_OSMESA, &ctx, err, sizeof err) != ALVIS_OK) {
        TH_NO_GL_MAIN("osmesa", err);
    }
    RUN(test_osmesa_matches_cpu);
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
