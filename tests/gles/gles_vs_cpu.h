/* alvis tests: the small GLES test scene, renderer helpers, and the comparison of a GLES image
 * with the core CPU renderer of the same method and parameters (shared by test_gles and
 * test_osmesa).
 *
 * Tolerance: both paths run the same VPLs (core selection), subsets, offsets, voxel grid (bit
 * for bit) and coarse classes; they differ in float evaluation order (GLSL vs C), in the
 * G-buffer (raster vs ray cast: the same pixel centre, but a silhouette pixel may hit a
 * different surface, e.g. the light instead of the floor) and in the near-field polygon
 * integral (float vs double). A march whose ray grazes a voxel corner can then flip for one
 * VPL at one pixel. So, over the receivers (alvis_receiver_mask: background and the light's
 * own pixels are exact in both, and would let a black image pass): at least 98% of receiver
 * pixels within 2% of the CPU value (or 1e-4 absolute), the relative RMSE over all but the
 * worst 1% of them (the silhouettes) below 0.5%, and the receiver mean within 0.5% of the
 * CPU's (bias). Measured on llvmpipe (64x48, 1280 receivers): 100% of receivers within 2%,
 * trimmed RMSE <= 2e-6, |bias| <= 3e-5. */
#ifndef ALVIS_TEST_GLES_VS_CPU_H
#define ALVIS_TEST_GLES_VS_CPU_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_bvh.h"
#include "alvis_cpu.h"
#include "alvis_metrics.h"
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


/* the mean of img over the mean of the CPU image, over every pixel, of the last gles_vs_cpu
 * (so a uniformly darker image can be caught without rendering the CPU image again) */
static double gvc_mean_ratio;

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
    {
        double sa = 0.0, sb = 0.0;
        for (int i = 0; i < w * h * 3; i++) {
            sa += img[i];
            sb += cpu[i];
        }
        gvc_mean_ratio = sb > 0.0 ? sa / sb : 0.0;
    }
    /* the receivers of this view (the renderers' camera: the scene's) */
    size_t bsize = alvis_bvh_size(s->triangle_count);
    void *bmem = malloc(bsize ? bsize : 1);
    float *mask = malloc((size_t)w * (size_t)h * 12);
    alvis_bvh bvh;
    alvis_compare_result cr;
    if (!bmem || !mask || alvis_bvh_build(s, bmem, bsize, &bvh) != ALVIS_OK ||
        alvis_receiver_mask(&bvh, &s->camera, w, h, mask, NULL) != ALVIS_OK ||
        alvis_image_compare(img, cpu, mask, w, h, &cr) != ALVIS_OK) {
        fprintf(stderr, "receiver mask failed\n");
        free(bmem);
        free(mask);
        free(cpu);
        return 0;
    }
    double sm = 0;
    int close = 0, n = 0;
    double *e2 = malloc((size_t)w * (size_t)h * sizeof(double));
    for (int i = 0; i < w * h; i++) {
        int ok = 1;
        if (mask[i * 3] == 0.0f) continue;
        e2[n] = 0;
        for (int c = 0; c < 3; c++) {
            double a = img[i * 3 + c], b = cpu[i * 3 + c];
            e2[n] += (a - b) * (a - b);
            sm += b;
            if (!(fabs(a - b) <= 0.02 * fabs(b) || fabs(a - b) <= 1e-4)) ok = 0;
        }
        close += ok;
        n++;
    }
    free(bmem);
    free(mask);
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
    double rel = sm > 0 && keep > 0 ? sqrt(se / (keep * 3.0)) / (sm / (n * 3.0)) : 1.0;
    double frac = n > 0 ? (double)close / n : 0.0;
    printf("     %s vs cpu (tile %dx%d, ratio %d, filter %d): %d receivers, trimmed rel RMSE "
           "%.2e, %.2f%% within 2%%, bias %+.2e\n", what, p.tile_w, p.tile_h, p.ratio, p.filter,
           n, rel, 100 * frac, cr.bias);
    free(cpu);
    return n >= w * h / 8 && rel < 0.005 && frac >= 0.98 && fabs(cr.bias) < 0.005;
}
#endif
