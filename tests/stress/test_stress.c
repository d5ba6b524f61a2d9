/* Numerical stress suite: generated scenes at extreme scales, offsets and shapes, rendered by
 * the Embree reference, the GLES renderer (EGL surfaceless, llvmpipe) and the CPU method
 * (alvis_cpu_render_mt), 48 x 32, fast
 * preset (128 VPLs, 4 x 4 tiles, voxel_res 64) unless a case says otherwise. Every image must
 * be free of non-finite pixels, and each method's error against the reference over the
 * receivers (alvis_receiver_mask: pixels showing a lit surface, not background, not the light)
 * within the case's bounds: the receiver rel_rmse, and the receiver mean within a bias bound
 * of the reference's. An all-black receiver scores bias -1 and rel_rmse >= 1, and every bias
 * bound is < 1 (st_bound checks it), so no case passes with the light missing: `make
 * check-broken` builds a renderer whose gather adds nothing and expects this suite to fail.
 * (Before: the whole image's rel_rmse with bounds up to 3.9, which a black render met.)
 * Bounds: 2x the larger value measured on the development machine (Mesa 22.3.6 llvmpipe),
 * rounded up to 0.05; measured values below.
 *
 * Exact-status cases (zero-area light, NaN vertices) check the documented error codes.
 *
 * Measured receiver rel_rmse / bias vs the reference, GLES and the CPU method
 * (core/render_cpu.c) alike unless noted (tile 1 x 1 unless noted; rerun: make
 * build/tests/stress/test_stress && build/tests/stress/test_stress prints them):
 *   room 0.263 / -0.024 (GLES 4x4 + filter 0.420 / +0.002) | scale 1e-3 / 1e4 0.267 / -0.025,
 *   images equal to 1e-6 | offset 1e5 GLES 0.488 / -0.002, CPU 0.264 / -0.028 (GLES loses
 *   float precision there) | touching/crossing 0.665 / -0.227 | grazing 0.706 / -0.080 |
 *   edge-on 0.0008 / 0.000 | LED strip 0.177 / -0.023 | light < 1 voxel 0.503 / -0.045 | thin
 *   occluder 0.286 / -0.068 | occluder on receiver 0.203 / -0.017 | offscreen occluder: open
 *   room 0.0002 / 0.000, with the plank (umbra) RMSE 0.037 of the open mean | degenerate/
 *   duplicate 0.269 / -0.033 (0 vs clean) | NaN/Inf 0.0009 / 0.000 | HDR 1e4 0.210 / -0.008 |
 *   GLES 1 VPL 0.430 / -0.037 | 4096 VPLs 0.234 / -0.021 | voxel 32 0.712 / -0.105 | voxel 512
 *   (no coarse) 0.022 / -0.002.
 * Error is dominated by voxel visibility at res 64 (512: 0.022), and it is mostly too dark
 * (conservative voxels over-occlude); cases without occluders sit at ~1e-3. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "alvis_context.h"
#include "harness.h"
#include "scene_builder.h"
#include "stress_common.h"

static int have_gl;

#define NEED_GL()                                                                            \
    do {                                                                                     \
        if (!have_gl) SKIP_NO_GL("no EGL surfaceless context");                              \
    } while (0)

/* Baseline room with a box occluder. measured */
static void test_room(void) {
    alvis_renderer_desc d;
    alvis_scene *sc;
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.15f, 0.3f, -0.6f, 0.15f, 0.35f, -0.4f);
    sc = tsb_finish();
    st_check("room (tile 1x1)", sc, 0, 0, 0.55, 0.05);
    /* the default 4 x 4 interleave + filter: at 48 x 32 the tile is coarse, error larger */
    memset(&d, 0, sizeof d);
    d.quality = ALVIS_QUALITY_FAST;
    d.flags = ALVIS_FLAG_NO_SKIP;
    CHECK(st_gles_desc(sc, &d, st_gl));
    CHECK(st_nonfinite(st_gl) == 0);
    st_bound("room (tile 4x4, filter)", "gles", st_recv(st_gl, st_ref), 0.85, 0.05);
}

/* The same room at 1e-3 m and 1e4 m: radiance is scale-invariant, so each renderer's two images
 * must match each other to float tolerance (rel 1e-3: voxel/primary-ray rounding at the edge
 * pixels; measured ref 0, gles ~1e-6), and each matches its reference (measured 0.051). */
static void test_scale(void) {
    static float ref_small[SN], gl_small[SN], cpu_small[SN];
    NEED_GL();
    st_begin(1e-3, 0, 0, 0);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.15f, 0.3f, -0.6f, 0.15f, 0.35f, -0.4f);
    st_check("scale 1e-3", tsb_finish(), 0, 0, 0.55, 0.05);
    memcpy(ref_small, st_ref, sizeof st_ref);
    memcpy(gl_small, st_gl, sizeof st_gl);
    memcpy(cpu_small, st_cpu, sizeof st_cpu);
    st_begin(1e4, 0, 0, 0);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.15f, 0.3f, -0.6f, 0.15f, 0.35f, -0.4f);
    st_check("scale 1e4", tsb_finish(), 0, 0, 0.55, 0.05);
    printf("  scale 1e-3 vs 1e4: ref %.2e gles %.2e\n", st_rel(ref_small, st_ref), st_rel(gl_small, st_gl));
    CHECK(st_rel(ref_small, st_ref) <= 1e-3);
    CHECK(st_rel(gl_small, st_gl) <= 1e-3);
    printf("  scale 1e-3 vs 1e4: cpu %.2e\n", st_rel(cpu_small, st_cpu));
    CHECK(st_rel(cpu_small, st_cpu) <= 1e-3);
}

/* Room 1e5 m from the origin (float spacing there: 7.8e-3 m). Regression: the reference's
 * shadow-ray offset was 1e-4 * diagonal (6e-4 m), below the hit point's rounding there, and
 * self-shadowed random floor pixels to 0 (61 of them; GLES was right): now no pixel that is lit
 * at the origin (> 0.005) is black at 1e5 (measured 0; silhouettes move by a float step, so
 * the check skips pixels that are background in either). */
static void test_offset(void) {
    static float origin[SN];
    int i, acne = 0;
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.15f, 0.3f, -0.6f, 0.15f, 0.35f, -0.4f);
    CHECK(st_reference(tsb_finish(), origin));
    st_begin(1, 1e5, 1e5, -1e5);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.15f, 0.3f, -0.6f, 0.15f, 0.35f, -0.4f);
    st_check("offset 1e5", tsb_finish(), 0, 0, 1.00, 0.10);
    for (i = 0; i < SN; i += 3)
        acne += origin[i] > 0.005f && st_ref[i] == 0.0f && st_gl[i] > 0.0f;
    printf("  offset 1e5: reference acne pixels %d\n", acne);
    CHECK(acne == 0);
}

/* A box whose top touches the light's plane next to it and a wall that crosses the light's
 * plane through its edge: receivers at r -> 0 (near field). measured */
static void test_touching(void) {
    static const float c0[3] = {0.3f, 0, -0.9f}, c1[3] = {0.3f, 0, -0.1f}, c3[3] = {0.3f, 1.6f, -0.9f};
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.8f, 0, -0.7f, -0.3f, 1.0f, -0.3f);
    st_quad(tsb_material(0.6f, 0.5f, 0.4f, 0, 0, 0, 1), c0, c1, c3);
    st_check("touching/crossing", tsb_finish(), 0, 0, 1.35, 0.50);
}

/* Light tilted to 89 degrees from the floor, its lower edge 1 cm above it. measured */
static void test_grazing(void) {
    float c = cosf(89.0f * 3.14159265f / 180.0f), s = sinf(89.0f * 3.14159265f / 180.0f);
    float l0[3] = {-0.3f, 0.01f, -0.8f}, l1[3], l3[3];
    static const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    NEED_GL();
    st_begin(1, 0, 0, 0);
    /* front faces +z tilted towards the floor by 1 degree: edges s along x, t up and back */
    l1[0] = 0.3f; l1[1] = 0.01f; l1[2] = -0.8f;
    l3[0] = -0.3f; l3[1] = 0.01f + 0.4f * s; l3[2] = -0.8f - 0.4f * c;
    st_quad(tsb_material(0.7f, 0.7f, 0.7f, 0, 0, 0, 0), f0, f1, f3);
    st_quad(tsb_material(1, 1, 1, 3, 3, 3, 0), l0, l1, l3);
    st_look(0, 0.8f, 2.5f, 0, 0.1f, -0.5f, 1.0f);
    st_check("grazing light", tsb_finish(), 0, 0, 1.45, 0.20);
}

/* Camera exactly in the light's plane: the light is seen edge-on. measured */
static void test_edge_on(void) {
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    st_look(0, 1.0f, 2.5f, 0, 1.0f, -0.5f, 1.2f);
    st_check("light edge-on", tsb_finish(), 0, 0, 0.05, 0.05);
}

/* 1000:1 LED strip, 2 m by 2 mm, radiance 300 (about the room light's power). measured */
static void test_strip(void) {
    static const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    static const float l0[3] = {-1, 1, -0.501f}, l1[3] = {1, 1, -0.501f}, l3[3] = {-1, 1, -0.499f};
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_quad(tsb_material(0.7f, 0.7f, 0.7f, 0, 0, 0, 0), f0, f1, f3);
    st_quad(tsb_material(1, 1, 1, 300, 300, 300, 0), l0, l1, l3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.2f, 0, -0.7f, 0.2f, 0.4f, -0.3f);
    st_look(0, 0.8f, 2.5f, 0, 0.2f, -0.5f, 1.0f);
    st_check("LED strip 1000:1", tsb_finish(), 0, 0, 0.40, 0.05);
}

/* A 2 cm light (voxel 6.25 cm at res 64 over 4 m), radiance 1800. measured */
static void test_tiny_light(void) {
    static const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    static const float l0[3] = {-0.01f, 1, -0.51f}, l1[3] = {0.01f, 1, -0.51f}, l3[3] = {-0.01f, 1, -0.49f};
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_quad(tsb_material(0.7f, 0.7f, 0.7f, 0, 0, 0, 0), f0, f1, f3);
    st_quad(tsb_material(1, 1, 1, 1800, 1800, 1800, 0), l0, l1, l3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.2f, 0.4f, -0.7f, 0.2f, 0.45f, -0.3f);
    st_look(0, 0.8f, 2.5f, 0, 0.2f, -0.5f, 1.0f);
    st_check("light < 1 voxel", tsb_finish(), 0, 0, 1.05, 0.10);
}

/* A 5 mm thick plank (voxel 6.25 cm) casting a shadow: the shadow centre must be darker than
 * the unoccluded room there (voxelization conservative for thin geometry). measured */
static void test_thin_occluder(void) {
    static float open[SN];
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    CHECK(st_gles(tsb_finish(), 0, 0, open));
    st_begin(1, 0, 0, 0);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.25f, 0.5f, -0.65f, 0.25f, 0.505f, -0.35f);
    st_check("thin occluder", tsb_finish(), 0, 0, 0.60, 0.15);
    /* shadow under the plank: rows/columns from the reference's darkest floor region */
    printf("  thin occluder: shadow ref %.4f gles %.4f open %.4f\n", st_region(st_ref, 20, 28, 14, 18),
           st_region(st_gl, 20, 28, 14, 18), st_region(open, 20, 28, 14, 18));
    CHECK(st_region(st_gl, 20, 28, 14, 18) < 0.8 * st_region(open, 20, 28, 14, 18));
}

/* A box standing on the floor (occluder touching the receiver). measured */
static void test_touching_occluder(void) {
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.2f, 0, -0.6f, 0.2f, 0.3f, -0.2f);
    st_check("occluder on receiver", tsb_finish(), 0, 0, 0.45, 0.05);
}

/* An occluder above the camera's view (the camera looks down at the floor; the plank is
 * above the top of the frustum) must still shadow the floor: compare with the room without
 * it. The open room is checked against its reference like every case; with the plank the view
 * is (nearly) umbra (reference mean over the receivers 0.0012, 2% of the open room's; GLES and
 * CPU give 0 there: voxel 64 grows the plank), where a relative error is ill-conditioned, so
 * that image's receiver RMSE is bounded against the open room's receiver mean instead
 * (measured 0.037 of it). measured */
static void test_offscreen_occluder(void) {
    static float open[SN];
    static const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    static const float l0[3] = {-0.3f, 2, -0.2f}, l1[3] = {0.3f, 2, -0.2f}, l3[3] = {-0.3f, 2, 0.2f};
    alvis_compare_result e, c;
    double open_mean = 0;
    alvis_scene *sc;
    int pass;
    NEED_GL();
    for (pass = 0; pass < 2; pass++) {
        st_begin(1, 0, 0, 0);
        st_quad(tsb_material(0.7f, 0.7f, 0.7f, 0, 0, 0, 0), f0, f1, f3);
        st_quad(tsb_material(1, 1, 1, 5, 5, 5, 0), l0, l1, l3);
        if (pass) st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.3f, 1.4f, -0.3f, 0.3f, 1.45f, 0.3f);
        /* looks straight down from 1 m with a narrow fov: sees only the floor around 0 */
        st_look(0, 1.0f, 0.001f, 0, 0, 0, 0.6f);
        sc = tsb_finish();
        if (!pass) {
            st_check("offscreen occluder: open", sc, 0, 0, 0.05, 0.05);
            memcpy(open, st_gl, sizeof open);
            open_mean = st_recv(st_ref, st_ref).mean_b;
            continue;
        }
        CHECK(sc && st_receivers(sc) > 0);
        if (!sc) return;
        CHECK(st_reference(sc, st_ref));
        CHECK(st_gles(sc, 0, 0, st_gl));
        CHECK(st_cpu_render(sc, 0, 0, st_cpu));
        CHECK(st_nonfinite(st_ref) == 0 && st_nonfinite(st_gl) == 0 && st_nonfinite(st_cpu) == 0);
        e = st_recv(st_gl, st_ref);
        c = st_recv(st_cpu, st_ref);
        printf("  offscreen occluder: ref mean %.4g (open %.4g); recv rmse / open mean gles %.4f "
               "cpu %.4f (bound 0.10)\n", e.mean_b, open_mean, e.rmse / open_mean,
               c.rmse / open_mean);
        CHECK(open_mean > 0 && e.rmse <= 0.10 * open_mean && c.rmse <= 0.10 * open_mean);
    }
    printf("  offscreen occluder: centre ref %.4f gles %.4f open %.4f\n", st_region(st_ref, 16, 32, 10, 22),
           st_region(st_gl, 16, 32, 10, 22), st_region(open, 16, 32, 10, 22));
    CHECK(st_region(st_gl, 16, 32, 10, 22) < 0.5 * st_region(open, 16, 32, 10, 22));
}

/* Degenerate (zero-area, collinear) and duplicate triangles added to the room: they must not
 * change the image (measured: same error as the room). */
static void test_degenerate(void) {
    static const float o0[3] = {-0.15f, 0.4f, -0.6f}, o1[3] = {0.15f, 0.4f, -0.6f}, o3[3] = {-0.15f, 0.4f, -0.4f};
    float p[3] = {0.5f, 0.5f, 0.5f}, q[3] = {0.6f, 0.6f, 0.6f}, n[3] = {0, 1, 0};
    uint32_t a, b, c, first;
    alvis_scene *sc;
    int om;
    static float clean[SN];
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    st_quad(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 1), o0, o1, o3);
    CHECK(st_gles(tsb_finish(), 0, 0, clean));
    st_begin(1, 0, 0, 0);
    st_room(3);
    om = tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 1);
    st_quad(om, o0, o1, o3);
    /* the occluder quad again, triangle for triangle, plus zero-area ones in its mesh */
    tsb_begin_mesh(om, "junk");
    first = tsb_scene.triangle_count;
    (void)first;
    a = tsb_vertex(p, n, 0, 0);
    b = tsb_vertex(p, n, 0, 0);
    c = tsb_vertex(q, n, 0, 0);
    tsb_tri(a, a, a);
    tsb_tri(a, b, c);     /* a == b in space: zero area */
    tsb_tri(a, c, c);
    tsb_tri(tsb_scene.meshes[3].first_vertex, tsb_scene.meshes[3].first_vertex + 1,
            tsb_scene.meshes[3].first_vertex + 2);
    tsb_tri(tsb_scene.meshes[3].first_vertex, tsb_scene.meshes[3].first_vertex + 2,
            tsb_scene.meshes[3].first_vertex + 3);
    tsb_tri(7, 70000, 3); /* out of range index: collapsed by finalize */
    tsb_end_mesh();
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (sc) CHECK(sc->degenerate_triangles >= 1);
    st_check("degenerate/duplicate tris", sc, 0, 0, 0.55, 0.10);
    printf("  junk vs clean: gles %.2e\n", st_rel(st_gl, clean));
    CHECK(st_rel(st_gl, clean) <= 1e-3);
}

/* NaN and Inf vertex positions in an occluder mesh: finalize collapses those triangles; the
 * rest renders finite and close to the reference. measured */
static void test_nan_positions(void) {
    float nan_p[3], inf_p[3], n[3] = {0, 1, 0}, p[3] = {0.1f, 0.5f, -0.5f};
    uint32_t a, b, c, d;
    alvis_scene *sc;
    NEED_GL();
    nan_p[0] = nanf(""); nan_p[1] = 0.5f; nan_p[2] = -0.5f;
    inf_p[0] = 0.2f; inf_p[1] = (float)HUGE_VAL; inf_p[2] = -(float)HUGE_VAL;
    st_begin(1, 0, 0, 0);
    st_room(3);
    tsb_begin_mesh(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 1), "bad");
    a = tsb_vertex(nan_p, n, 0, 0);
    b = tsb_vertex(inf_p, n, 0, 0);
    c = tsb_vertex(p, n, 0, 0);
    d = tsb_vertex(p, nan_p, 0, 0); /* NaN normal */
    tsb_tri(a, b, c);
    tsb_tri(c, a, d);
    tsb_tri(b, c, d);
    tsb_end_mesh();
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(sc->degenerate_triangles == 3);
    CHECK(isfinite(sc->bounds_min[0]) && isfinite(sc->bounds_max[1]) && isfinite(sc->bounds_min[2]));
    st_check("NaN/Inf positions", sc, 0, 0, 0.05, 0.05);
}

/* A zero-area light: finalize reports ALVIS_E_DEGENERATE naming the mesh; VPL selection on a
 * zero-area light is ALVIS_E_DEGENERATE too. */
static void test_zero_area_light(void) {
    static const float l0[3] = {-0.3f, 1, -0.5f}, l1[3] = {0.3f, 1, -0.5f}, l3[3] = {0.0f, 1, -0.5f};
    alvis_light l;
    alvis_vpl v[4];
    alvis_vpl_options o;
    alvis_status st;
    int n = -1, i;
    uint32_t bad = 99;
    st_begin(1, 0, 0, 0);
    st_quad(tsb_material(0.7f, 0.7f, 0.7f, 0, 0, 0, 0), l0, l1, l3); /* harmless zero-area */
    st_quad(tsb_material(1, 1, 1, 3, 3, 3, 0), l0, l1, l3);
    CHECK(alvis_scene_finalize(&tsb_scene, &bad) == ALVIS_E_DEGENERATE);
    CHECK(bad == 1);
    memset(&l, 0, sizeof l);
    l.radiance[0] = l.radiance[1] = l.radiance[2] = 1;
    l.normal[1] = -1;
    l.edge_s[0] = 1; /* edge_t zero: area 0 */
    memset(&o, 0, sizeof o);
    o.budget = 4;
    CHECK(alvis_vpl_select(&l, &o, v, 4, &n, NULL) == ALVIS_E_DEGENERATE);
    CHECK(n == 0);
    /* a 1e-30 m^2 light: either degenerate or VPLs with finite, non-negative power */
    l.edge_t[2] = 1e-30f;
    l.area = 1e-30f;
    n = -1;
    st = alvis_vpl_select(&l, &o, v, 4, &n, NULL);
    printf("  1e-30 m^2 light: %s, %d VPLs\n", alvis_status_message(st), n);
    CHECK(st == ALVIS_OK || st == ALVIS_E_DEGENERATE);
    CHECK(n >= 0 && n <= 4);
    for (i = 0; i < n; i++) CHECK(isfinite(v[i].power[0]) && v[i].power[0] >= 0 && v[i].area > 0);
}

/* HDR light content: a 16 x 8 texture, 1e-2 everywhere with a 1e4 hot spot, and NaN/Inf-free
 * checks through both renderers. measured */
static void test_hdr(void) {
    static float tex[16 * 8 * 3];
    int i, lm, li;
    static const float l0[3] = {-0.3f, 1, -0.7f}, l1[3] = {0.3f, 1, -0.7f}, l3[3] = {-0.3f, 1, -0.3f};
    static const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    NEED_GL();
    for (i = 0; i < 16 * 8 * 3; i++) tex[i] = 1e-2f;
    for (i = 0; i < 3; i++) tex[(3 * 16 + 11) * 3 + i] = 1e4f;
    st_begin(1, 0, 0, 0);
    st_quad(tsb_material(0.7f, 0.7f, 0.7f, 0, 0, 0, 0), f0, f1, f3);
    li = tsb_image(16, 8, tex);
    lm = tsb_material(1, 1, 1, 1, 1, 1, 0);
    tsb_mats[lm].emissive_image = li;
    st_quad(lm, l0, l1, l3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.15f, 0.3f, -0.6f, 0.15f, 0.35f, -0.4f);
    st_look(0, 0.8f, 2.5f, 0, 0.2f, -0.5f, 1.0f);
    st_check("HDR 1e4", tsb_finish(), 0, 0, 0.45, 0.05);
}

/* All-black light frame: every non-emissive pixel exactly 0 in both renderers. */
static void test_black_frame(void) {
    static float black[8 * 8 * 3];
    alvis_renderer *r = NULL;
    alvis_renderer_desc d;
    alvis_scene *sc;
    int lm, i, nz = 0;
    static const float l0[3] = {-0.3f, 1, -0.7f}, l1[3] = {0.3f, 1, -0.7f}, l3[3] = {-0.3f, 1, -0.3f};
    static const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_quad(tsb_material(0.7f, 0.7f, 0.7f, 0, 0, 0, 0), f0, f1, f3);
    lm = tsb_material(1, 1, 1, 1, 1, 1, 0);
    tsb_mats[lm].emissive_image = tsb_image(8, 8, black);
    st_quad(lm, l0, l1, l3);
    st_look(0, 0.8f, 2.5f, 0, 0.2f, -0.5f, 1.0f);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(st_reference(sc, st_ref));
    for (i = 0; i < SN; i++) nz += st_ref[i] != 0.0f;
    CHECK(nz == 0);
    memset(&d, 0, sizeof d);
    d.quality = ALVIS_QUALITY_FAST;
    d.flags = ALVIS_FLAG_NO_SKIP;
    CHECK(alvis_renderer_create(&d, &r) == ALVIS_OK);
    if (!r) return;
    CHECK(alvis_renderer_set_scene(r, sc) == ALVIS_OK);
    CHECK(alvis_renderer_set_camera(r, &sc->camera) == ALVIS_OK);
    /* a bright frame, then the black one through set_light_pixels */
    for (i = 0; i < 8 * 8 * 3; i++) black[i] = 1.0f;
    CHECK(alvis_renderer_set_light_pixels(r, 0, black, 8, 8) == ALVIS_OK);
    CHECK(alvis_renderer_render(r, 0, 0, 0, SW, SH, NULL) == ALVIS_OK);
    memset(black, 0, sizeof black);
    CHECK(alvis_renderer_set_light_pixels(r, 0, black, 8, 8) == ALVIS_OK);
    CHECK(alvis_renderer_render(r, 0, 0, 0, SW, SH, NULL) == ALVIS_OK);
    CHECK(alvis_renderer_read_linear(r, st_gl, (size_t)SW * SH * 3) == ALVIS_OK);
    nz = 0;
    for (i = 0; i < SN; i++) nz += st_gl[i] != 0.0f;
    CHECK(nz == 0);
    CHECK(st_nonfinite(st_gl) == 0);
    alvis_renderer_destroy(r);
}

/* 1 VPL (tile 1x1: every pixel sees it) and 4096 VPLs. measured */
static void test_vpl_extremes(void) {
    alvis_renderer_desc d;
    alvis_scene *sc;
    double e;
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.15f, 0.3f, -0.6f, 0.15f, 0.35f, -0.4f);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(st_reference(sc, st_ref));
    CHECK(st_receivers(sc) > 0);
    memset(&d, 0, sizeof d);
    d.quality = ALVIS_QUALITY_FAST;
    d.flags = ALVIS_FLAG_NO_SKIP;
    d.vpls = 1;
    d.tile_w = d.tile_h = 1;
    CHECK(st_gles_desc(sc, &d, st_gl));
    CHECK(st_nonfinite(st_gl) == 0);
    st_bound("1 VPL", "gles", st_recv(st_gl, st_ref), 0.90, 0.10);
    d.vpls = 4096;
    CHECK(st_gles_desc(sc, &d, st_gl));
    CHECK(st_nonfinite(st_gl) == 0);
    /* GLES used to depart from the CPU method above ~1100 VPLs a subset (0.478 at 4096):
     * llvmpipe ends every loop of an invocation after 65535 iterations in all, which cut
     * marches short. The gather now runs in passes under that budget (gles/frame.c); GLES
     * and CPU agree again (measured 0.304 both, gles vs cpu 0.0000). Bound: 2x measured. */
    st_bound("4096 VPLs", "gles", st_recv(st_gl, st_ref), 0.50, 0.05);
    CHECK(st_cpu_render(sc, 4096, 0, st_cpu));
    CHECK(st_nonfinite(st_cpu) == 0);
    st_bound("4096 VPLs", "cpu", st_recv(st_cpu, st_ref), 0.50, 0.05);
    e = st_recv(st_gl, st_cpu).rel_rmse;
    printf("  4096 VPLs                    gles vs cpu recv rel_rmse %.4f\n", e);
    CHECK(e < 0.01);
}

/* Voxel grids at the limits 32 and 512. measured */
static void test_voxel_extremes(void) {
    alvis_scene *sc;
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    st_box(tsb_material(0.6f, 0.6f, 0.6f, 0, 0, 0, 0), -0.15f, 0.3f, -0.6f, 0.15f, 0.35f, -0.4f);
    sc = tsb_finish();
    st_check("voxel_res 32", sc, 0, ALVIS_VOXEL_RES_MIN, 1.45, 0.25);
    st_check("voxel_res 512 (no coarse)", sc, 0, -ALVIS_VOXEL_RES_MAX, 0.05, 0.05);
}

static int gl_names_in_use(void) {
    GLuint i;
    int n = 0;
    for (i = 1; i <= 1024; i++)
        n += glIsBuffer(i) + glIsTexture(i) + glIsFramebuffer(i) + glIsRenderbuffer(i) +
             glIsProgram(i) + glIsShader(i) + glIsVertexArray(i);
    return n;
}

/* Regression: destroy left the last-used (still current) program and its two shaders alive
 * in the context; now every GL object the renderer made is gone after destroy. */
static void test_destroy_releases_gl(void) {
    alvis_scene *sc;
    int before;
    NEED_GL();
    st_begin(1, 0, 0, 0);
    st_room(3);
    sc = tsb_finish();
    glUseProgram(0); /* earlier tests' renderers are gone: nothing of theirs may stay current */
    before = gl_names_in_use();
    CHECK(st_gles(sc, 0, 0, st_gl));
    CHECK(gl_names_in_use() == before);
}

int main(void) {
    alvis_context *ctx = NULL;
    char err[256] = "";
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) == ALVIS_OK)
        have_gl = 1;
    else
        fprintf(stderr, "no GL: %s\n", err);
    RUN(test_zero_area_light);
    RUN(test_room);
    RUN(test_scale);
    RUN(test_offset);
    RUN(test_touching);
    RUN(test_grazing);
    RUN(test_edge_on);
    RUN(test_strip);
    RUN(test_tiny_light);
    RUN(test_thin_occluder);
    RUN(test_touching_occluder);
    RUN(test_offscreen_occluder);
    RUN(test_degenerate);
    RUN(test_nan_positions);
    RUN(test_hdr);
    RUN(test_black_frame);
    RUN(test_vpl_extremes);
    RUN(test_voxel_extremes);
    RUN(test_destroy_releases_gl);
    if (ctx) alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
