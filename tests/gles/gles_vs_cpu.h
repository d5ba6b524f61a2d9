/* alvis tests: the small GLES test scene, renderer helpers, and the comparison of a GLES image
 * with the core CPU renderer of the same method and parameters (shared by test_gles and
 * test_osmesa).
 *
 * Tolerance: both paths run the same VPLs (core selection), subsets, offsets, voxel grid (bit
 * for bit) and coarse classes; they differ in float evaluation order (GLSL vs C), in the
 * G-buffer (raster vs ray cast: the same pixel centre, but a silhouette pixel may hit a
 * different surface, e.g. the light instead of the floor) and in the near-field polygon
 * integral (float vs double). A march whose ray grazes a voxel corner can then flip for one
 * VPL at one pixel. So: at least 98% of pixels within 2% of the CPU value (or 1e-4
 * absolute), and the relative RMSE over all but the worst 1% of pixels (the silhouettes)
 * below 0.5%. Measured on llvmpipe: > 99.9% of pixels within 2%, trimmed RMSE ~1e-4. */
#ifndef ALVIS_TEST_GLES_VS_CPU_H
#define ALVIS_TEST_GLES_VS_CPU_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_cpu.h"
#include "scene_builder.h"

/* floor 4x4 at y=0, 1x1 light 2 m above facing down, optional box, sphere and thin pole */
static inline alvis_scene *build_scene(int occluders, float light_rgb) {
    tsb_reset();
    int fl = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    int li = tsb_material(1, 1, 1, light_rgb, light_rgb, light_rgb, 0);
    int ob = tsb_material(0.6f, 0.5f, 0.4f, 0, 0, 0, 0);
    const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    tsb_quad(fl, f0, f1, f3);
    /* facing down: CCW seen from below */
    const float l0[3] = {-0.5f, 2, -0.5f}, l1[3] = {0.5f, 2, -0.5f}, l3[3] = {-0.5f, 2, 0.5f};
    tsb_quad(li, l0, l1, l3);
    if (occluders) {
        const float lo[3] = {-0.3f, 0.6f, -0.3f}, hi[3] = {0.3f, 1.2f, 0.3f};
        tsb_box(ob, lo, hi);
        const float c[3] = {0.9f, 0.35f, 0.6f};
        tsb_sphere(ob, c, 0.35f, 16, 10);
        const float plo[3] = {-1.2f, 0.0f, 0.9f}, phi[3] = {-1.17f, 1.5f, 0.93f};
        tsb_box(ob, plo, phi); /* a pole thinner than a voxel */
    }
    const float eye[3] = {0, 3.2f, 3.8f}, at[3] = {0, 0, 0};
    tsb_look_at(eye, at, 0.9f);
    return tsb_finish();
}

static inline alvis_renderer *make(const alvis_scene *s, alvis_renderer_desc *d) {
    alvis_renderer *r = NULL;
    if (alvis_renderer_create(d, &r) != ALVIS_OK) return NULL;
    if (alvis_renderer_set_scene(r, s) != ALVIS_OK) {
        fprintf(stderr, "set_scene: %s\n", alvis_renderer_last_error(r));
        alvis_renderer_destroy(r);
        return NULL;
    }
    return r;
}

static inline float *render(alvis_renderer *r, int w, int h, alvis_frame_stats *st) {
    float *rgb = malloc((size_t)w * (size_t)h * 12);
    if (alvis_renderer_render(r, 0, 0, 0, w, h, st) != ALVIS_OK ||
        alvis_renderer_read_linear(r, rgb, (size_t)w * (size_t)h * 3) != ALVIS_OK) {
        fprintf(stderr, "render: %s\n", alvis_renderer_last_error(r));
        free(rgb);
        return NULL;
    }
    return rgb;
}


static inline int gles_vs_cpu(const alvis_scene *s, const alvis_renderer_desc *d, const float *img,
                       int w, int h, const char *what) {
    alvis_render_params p;
    alvis_desc_params(d, w, h, &p);
    float *cpu = malloc((size_t)w * (size_t)h * 12);
    char err[256];
    alvis_render_stats st;
    if (!cpu || alvis_cpu_render_mt(s, &p, 0, cpu, &st, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "cpu render failed: %s\n", err);
        free(cpu);
        return 0;
    }
    double sm = 0;
    int close = 0, n = w * h;
    double *e2 = malloc((size_t)n * sizeof(double));
    for (int i = 0; i < n; i++) {
        int ok = 1;
        e2[i] = 0;
        for (int c = 0; c < 3; c++) {
            double a = img[i * 3 + c], b = cpu[i * 3 + c];
            e2[i] += (a - b) * (a - b);
            sm += b;
            if (!(fabs(a - b) <= 0.02 * fabs(b) || fabs(a - b) <= 1e-4)) ok = 0;
        }
        close += ok;
    }
    /* drop the worst 1% (insertion into a small top list would do; a sort is simpler) */
    for (int i = 1; i < n; i++) {
        double v = e2[i];
        int j = i - 1;
        while (j >= 0 && e2[j] > v) { e2[j + 1] = e2[j]; j--; }
        e2[j + 1] = v;
    }
    int keep = n - n / 100;
    double se = 0;
    for (int i = 0; i < keep; i++) se += e2[i];
    free(e2);
    double rel = sm > 0 ? sqrt(se / (keep * 3.0)) / (sm / (n * 3.0)) : 1.0;
    double frac = (double)close / (w * h);
    printf("     %s vs cpu (tile %dx%d, ratio %d, filter %d): trimmed rel RMSE %.2e, %.2f%% of "
           "pixels within 2%%\n", what, p.tile_w, p.tile_h, p.ratio, p.filter, rel, 100 * frac);
    free(cpu);
    return rel < 0.005 && frac >= 0.98;
}
#endif
