/* Numerical stress subset on the OSMesa backend (GL 4.5 core with ARB_ES3_1_compatibility; it
 * cannot share a process with EGL, so it is its own program). Same generated scenes and bounds
 * as tests/stress/test_stress.c (receiver rel_rmse and bias, 2x the EGL-measured values;
 * OSMesa runs the same llvmpipe rasterizer, measured values equal to the EGL ones: room
 * 0.263 / -0.024, scale 0.267 / -0.025, offset 0.488 / -0.002 (CPU 0.264 / -0.028), NaN/Inf
 * 0.0009 / 0.000, HDR 0.210 / -0.008). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "alvis_context.h"
#include "harness.h"
#include "scene_builder.h"
#include "stress_common.h"

static int have_gl;

#define NEED_GL()                                                                            \
    do {                                                                                     \
        if (!have_gl) SKIP_NO_GL("no OSMesa context");                                       \
    } while (0)

static void box(void) {
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.15f, 0.3f, -0.6f, 0.15f, 0.35f, -0.4f);
}

static void test_room(void) {
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    box();
    st_check("osmesa room", tsb_finish(), 0, 0, 0.55, 0.05);
}

/* 1e-3 vs 1e4: equal images (radiance is scale-invariant) */
static void test_scale(void) {
    static float small[SN];
    NEED_GL();
    st_begin(1e-3, 0, 0, 0);
    st_room(3);
    box();
    st_check("osmesa scale 1e-3", tsb_finish(), 0, 0, 0.55, 0.05);
    memcpy(small, st_gl, sizeof small);
    st_begin(1e4, 0, 0, 0);
    st_room(3);
    box();
    st_check("osmesa scale 1e4", tsb_finish(), 0, 0, 0.55, 0.05);
    CHECK(st_rel(small, st_gl) <= 1e-3);
}

static void test_offset(void) {
    NEED_GL();
    st_begin(1, 1e5, 1e5, -1e5);
    st_room(3);
    box();
    st_check("osmesa offset 1e5", tsb_finish(), 0, 0, 1.00, 0.10);
}

static void test_nan(void) {
    float nan_p[3], n[3] = {0, 1, 0}, p[3] = {0.1f, 0.5f, -0.5f};
    uint32_t a, b;
    alvis_scene *sc;
    NEED_GL();
    nan_p[0] = nanf(""); nan_p[1] = (float)HUGE_VAL; nan_p[2] = 0;
    st_begin(1, 0, 0, 0);
    st_room(3);
    tsb_begin_mesh(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 1), "bad");
    a = tsb_vertex(nan_p, n, 0, 0);
    b = tsb_vertex(p, n, 0, 0);
    tsb_tri(a, b, b);
    tsb_tri(b, a, a);
    tsb_end_mesh();
    sc = tsb_finish();
    CHECK(sc != NULL && sc->degenerate_triangles == 2);
    st_check("osmesa NaN/Inf", sc, 0, 0, 0.05, 0.05);
}

static void test_hdr(void) {
    static float tex[16 * 8 * 3];
    static const float l0[3] = {-0.3f, 1, -0.7f}, l1[3] = {0.3f, 1, -0.7f}, l3[3] = {-0.3f, 1, -0.3f};
    static const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    int i, lm;
    NEED_GL();
    for (i = 0; i < 16 * 8 * 3; i++) tex[i] = 1e-2f;
    for (i = 0; i < 3; i++) tex[(3 * 16 + 11) * 3 + i] = 1e4f;
    st_begin(1, 0, 0, 0);
    st_quad(tsb_material(0.7f, 0.7f, 0.7f, 0, 0, 0, 0), f0, f1, f3);
    lm = tsb_material(1, 1, 1, 1, 1, 1, 0);
    tsb_mats[lm].emissive_image = tsb_image(16, 8, tex);
    st_quad(lm, l0, l1, l3);
    box();
    st_look(0, 0.8f, 2.5f, 0, 0.2f, -0.5f, 1.0f);
    st_check("osmesa HDR 1e4", tsb_finish(), 0, 0, 0.45, 0.05);
}

int main(void) {
    alvis_context *ctx = NULL;
    char err[256] = "";
    if (alvis_context_create(ALVIS_CONTEXT_OSMESA, &ctx, err, sizeof err) == ALVIS_OK)
        have_gl = 1;
    else
        fprintf(stderr, "no OSMesa: %s\n", err);
    RUN(test_room);
    RUN(test_scale);
    RUN(test_offset);
    RUN(test_nan);
    RUN(test_hdr);
    if (ctx) alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
