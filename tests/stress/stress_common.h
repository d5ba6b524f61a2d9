/* alvis stress tests: shared scene generators and render/compare helpers for
 * tests/stress/test_stress.c (EGL) and tests/stress/test_stress_osmesa.c (OSMesa; the two cannot
 * share a process). Header-only, included once per program after harness.h and scene_builder.h.
 *
 * Every scene is generated here: a room (floor, back wall, a 0.6 x 0.4 light facing down at
 * height 1, optionally a box occluder) built through a similarity transform (scale S, offset O),
 * so the same room can be rendered at 1e-3 m, 1e4 m or 1e5 m away from the origin. */
#ifndef ALVIS_STRESS_COMMON_H
#define ALVIS_STRESS_COMMON_H
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_bvh.h"
#include "alvis_cpu.h"
#include "alvis_metrics.h"
#include "alvis_reference.h"
#include "alvis_vpl.h"

#define SW 48
#define SH 32
#define SN (SW * SH * 3)


static float st_ref[SN], st_gl[SN], st_cpu[SN];
static float st_mask[SN]; /* receivers of the last st_receivers / st_check */
static double st_cpu_err; /* CPU method receiver rel_rmse of the last st_check */
static double st_S = 1.0, st_O[3] = {0, 0, 0};

/* world point of room coordinates (x, y, z) */
static inline void st_p(float x, float y, float z, float dest[3]) {
    dest[0] = (float)(st_O[0] + st_S * x);
    dest[1] = (float)(st_O[1] + st_S * y);
    dest[2] = (float)(st_O[2] + st_S * z);
}

static inline int st_quad(int mat, const float a[3], const float b[3], const float c[3]) {
    float p0[3], p1[3], p3[3];
    st_p(a[0], a[1], a[2], p0);
    st_p(b[0], b[1], b[2], p1);
    st_p(c[0], c[1], c[2], p3);
    return tsb_quad(mat, p0, p1, p3);
}

static inline int st_box(int mat, float x0, float y0, float z0, float x1, float y1, float z1) {
    float lo[3], hi[3];
    st_p(x0, y0, z0, lo);
    st_p(x1, y1, z1, hi);
    return tsb_box(mat, lo, hi);
}

static inline void st_look(float ex, float ey, float ez, float tx, float ty, float tz, float yfov) {
    float e[3], t[3];
    st_p(ex, ey, ez, e);
    st_p(tx, ty, tz, t);
    tsb_look_at(e, t, yfov);
    /* the clip planes scale with the room (the GLES G-buffer clips at them; the reference
     * traces rays without clip planes) */
    tsb_scene.camera.znear = (float)(0.01 * st_S);
    tsb_scene.camera.zfar = (float)(100.0 * st_S);
}

/* Floor (4 x 4 at y = 0), back wall (z = -2), and the light: 0.6 (x) by 0.4 (z) at y = 1 facing
 * down with radiance (lr, lr, lr); camera from (0, 0.8, 2.5) towards (0, 0.2, -0.5). */
static inline int st_room(float lr) {
    static const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    static const float w0[3] = {-2, 0, -2}, w1[3] = {2, 0, -2}, w3[3] = {-2, 3, -2};
    static const float l0[3] = {-0.3f, 1, -0.7f}, l1[3] = {0.3f, 1, -0.7f}, l3[3] = {-0.3f, 1, -0.3f};
    int fm = tsb_material(0.7f, 0.7f, 0.7f, 0, 0, 0, 0);
    int wm = tsb_material(0.5f, 0.6f, 0.7f, 0, 0, 0, 0);
    int lm = tsb_material(1, 1, 1, lr, lr, lr, 0);
    st_quad(fm, f0, f1, f3);
    st_quad(wm, w0, w1, w3);
    st_quad(lm, l0, l1, l3);
    st_look(0, 0.8f, 2.5f, 0, 0.2f, -0.5f, 1.0f);
    return fm;
}

/* Reference: 4 passes, 16 x 16 strata (const lights), seed fixed. */
static inline int st_reference(const alvis_scene *sc, float *dest) {
    alvis_reference_desc d;
    char err[256] = "";
    memset(&d, 0, sizeof d);
    d.width = SW;
    d.height = SH;
    d.threads = 2;
    d.seed = 7;
    if (alvis_reference_render(sc, &d, dest, NULL, NULL, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "reference: %s\n", err);
        return 0;
    }
    return 1;
}

/* GLES renderer with the given VPL budget / voxel res (0 = preset), tile 4x4, flags. */
static inline int st_gles_desc(const alvis_scene *sc, const alvis_renderer_desc *d, float *dest) {
    alvis_renderer *r = NULL;
    alvis_status s = alvis_renderer_create(d, &r);
    int ok = 0;
    if (s != ALVIS_OK) {
        fprintf(stderr, "gles create: %s\n", alvis_status_message(s));
        return 0;
    }
    if ((s = alvis_renderer_set_scene(r, sc)) == ALVIS_OK &&
        (s = alvis_renderer_set_camera(r, &sc->camera)) == ALVIS_OK &&
        (s = alvis_renderer_render(r, 0, 0, 0, SW, SH, NULL)) == ALVIS_OK &&
        (s = alvis_renderer_read_linear(r, dest, (size_t)SW * SH * 3)) == ALVIS_OK)
        ok = 1;
    if (!ok) fprintf(stderr, "gles: %s (%s)\n", alvis_renderer_last_error(r), alvis_status_message(s));
    alvis_renderer_destroy(r);
    return ok;
}

/* Fast preset with tile 1 x 1 (every pixel gathers every VPL: no interleave/filter error, so
 * the comparison isolates the gather and the voxel visibility). voxel_res < 0: |voxel_res|
 * without coarse visibility (the coarse classification costs ~64 s at 512 on llvmpipe). */
static inline int st_gles(const alvis_scene *sc, int vpls, int voxel_res, float *dest) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.quality = ALVIS_QUALITY_FAST;
    d.vpls = vpls;
    d.tile_w = d.tile_h = 1;
    d.voxel_res = voxel_res < 0 ? -voxel_res : voxel_res;
    d.flags = ALVIS_FLAG_NO_SKIP | (voxel_res < 0 ? ALVIS_FLAG_NO_COARSE : 0u);
    return st_gles_desc(sc, &d, dest);
}

/* The CPU method (core/render_cpu.c through platform/cpu_mt.c), same parameters as st_gles. */
static inline int st_cpu_render(const alvis_scene *sc, int vpls, int voxel_res, float *dest) {
    alvis_render_params p;
    char err[256] = "";
    alvis_quality_preset(ALVIS_QUALITY_FAST, SW, SH, &p);
    if (vpls > 0) p.vpl_budget = vpls;
    p.tile_w = p.tile_h = 1;
    p.filter = 0;
    if (voxel_res) p.voxel_res = voxel_res < 0 ? -voxel_res : voxel_res;
    if (voxel_res < 0) p.coarse_visibility = 0;
    if (alvis_cpu_render_mt(sc, &p, 2, dest, NULL, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "cpu: %s\n", err);
        return 0;
    }
    return 1;
}

static inline long st_nonfinite(const float *img) {
    long n = 0;
    int i;
    for (i = 0; i < SN; i++) n += !isfinite(img[i]);
    return n;
}

static inline double st_rel(const float *a, const float *b) {
    alvis_compare_result r;
    if (alvis_image_compare(a, b, NULL, SW, SH, &r) != ALVIS_OK) return HUGE_VAL;
    return r.rel_rmse;
}

/* The receiver mask of sc at SW x SH into st_mask (alvis_receiver_mask: pixels showing a
 * non-emissive surface); returns the receiver count, -1 on failure. */
static inline long st_receivers(const alvis_scene *sc) {
    alvis_pixel_counts n;
    alvis_bvh bvh;
    size_t size = alvis_bvh_size(sc->triangle_count);
    void *mem = malloc(size ? size : 1);
    long rc = -1;
    if (mem && alvis_bvh_build(sc, mem, size, &bvh) == ALVIS_OK &&
        alvis_receiver_mask(&bvh, &sc->camera, SW, SH, st_mask, &n) == ALVIS_OK)
        rc = (long)n.receiver;
    free(mem);
    return rc;
}

/* a against the reference b over the receivers (st_mask): rel_rmse and bias */
static inline alvis_compare_result st_recv(const float *a, const float *b) {
    alvis_compare_result r;
    if (alvis_image_compare(a, b, st_mask, SW, SH, &r) != ALVIS_OK) {
        r.rel_rmse = r.bias = HUGE_VAL;
    }
    return r;
}

/* The accuracy bound every case against the reference checks: the receiver rel_rmse within
 * bound and the receiver mean within bias_bound of the reference's. An all-black receiver
 * scores rel_rmse >= 1 and bias -1 (tests/unit/test_metrics.c), so bias_bound must be < 1 and
 * no case can pass with the light missing. */
static inline void st_bound(const char *name, const char *who, alvis_compare_result e,
                            double bound, double bias_bound) {
    printf("  %-28s %-4s recv rel_rmse %.4f (bound %.2f) bias %+.4f (bound %.2f)\n", name, who,
           e.rel_rmse, bound, e.bias, bias_bound);
    CHECK(bias_bound < 1.0);
    CHECK(e.rel_rmse <= bound);
    CHECK(fabs(e.bias) <= bias_bound);
}

static inline double st_mean(const float *img) {
    double s = 0;
    int i;
    for (i = 0; i < SN; i++) s += img[i];
    return s / SN;
}

/* mean of channel 0 over rows [j0, j1), columns [i0, i1) */
static inline double st_region(const float *img, int i0, int i1, int j0, int j1) {
    double s = 0;
    int i, j, n = 0;
    for (j = j0; j < j1; j++)
        for (i = i0; i < i1; i++) s += img[(j * SW + i) * 3], n++;
    return n ? s / n : 0;
}

/* Renders sc with the reference, GLES and the CPU method, checks no non-finite pixel in any and
 * each method's receiver rel_rmse and bias against the reference within the bounds (st_bound);
 * prints the measured values. Returns GLES's receiver rel_rmse. */
static inline double st_check(const char *name, const alvis_scene *sc, int vpls, int voxel_res,
                              double bound, double bias_bound) {
    alvis_compare_result e, c;
    long n;
    CHECK(sc != NULL);
    if (!sc) return HUGE_VAL;
    n = st_receivers(sc);
    CHECK(n >= SW * SH / 8); /* every case shows a lit surface over much of the image */
    CHECK(st_reference(sc, st_ref));
    CHECK(st_gles(sc, vpls, voxel_res, st_gl));
    CHECK(st_nonfinite(st_ref) == 0);
    CHECK(st_nonfinite(st_gl) == 0);
    CHECK(st_cpu_render(sc, vpls, voxel_res, st_cpu));
    CHECK(st_nonfinite(st_cpu) == 0);
    e = st_recv(st_gl, st_ref);
    c = st_recv(st_cpu, st_ref);
    st_cpu_err = c.rel_rmse;
    printf("  %-28s %ld receivers, ref mean %.4g over them; image rel_rmse gles %.4f\n", name, n,
           e.mean_b, st_rel(st_gl, st_ref));
    st_bound(name, "gles", e, bound, bias_bound);
    st_bound(name, "cpu", c, bound, bias_bound);
    return e.rel_rmse;
}

static inline void st_begin(double scale, double ox, double oy, double oz) {
    st_S = scale;
    st_O[0] = ox;
    st_O[1] = oy;
    st_O[2] = oz;
    tsb_reset();
}

#endif
