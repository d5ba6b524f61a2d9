/* alvis core: image comparison metrics and the receiver mask (see alvis_metrics.h). Sums in
 * double. */
#include <math.h>
#include <string.h>

#include "alvis_metrics.h"

static int alvis__finite3f(const float *p) {
    return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

alvis_status alvis_image_compare(const float *a, const float *b, const float *mask, int width,
                                 int height, alvis_compare_result *dest) {
    size_t i, n;
    double se = 0.0, rel = 0.0, sum_b = 0.0, sum_d = 0.0, max_b = -HUGE_VAL, max_abs = 0.0, nv,
           mse;
    alvis_compare_result r;
    if (dest) memset(dest, 0, sizeof *dest);
    if (!a || !b || !dest || width < 1 || height < 1) return ALVIS_E_ARGUMENT;
    memset(&r, 0, sizeof r);
    n = (size_t)width * (size_t)height;
    for (i = 0; i < n; i++) {
        const float *pa = a + i * 3, *pb = b + i * 3;
        int k;
        if (mask && mask[i * 3] == 0.0f && mask[i * 3 + 1] == 0.0f && mask[i * 3 + 2] == 0.0f)
            continue;
        r.pixels++;
        if (!alvis__finite3f(pa)) {
            r.nonfinite++;
            continue;
        }
        if (!alvis__finite3f(pb)) {
            r.nonfinite_b++;
            continue;
        }
        r.valid++;
        for (k = 0; k < 3; k++) {
            double d = (double)pa[k] - (double)pb[k], bb = pb[k];
            se += d * d;
            sum_d += d;
            rel += d * d / (bb * bb + 0.01);
            sum_b += bb;
            if (bb > max_b) max_b = bb;
            if (fabs(d) > max_abs) max_abs = fabs(d);
        }
    }
    if (r.valid == 0) {
        r.psnr = HUGE_VAL;
        r.peak = 1.0;
        *dest = r;
        return ALVIS_OK;
    }
    nv = 3.0 * (double)r.valid;
    mse = se / nv;
    r.rmse = sqrt(mse);
    r.mean_b = sum_b / nv;
    r.rel_rmse = r.mean_b > 0.0 ? r.rmse / r.mean_b : (r.rmse == 0.0 ? 0.0 : HUGE_VAL);
    r.relmse = rel / nv;
    r.peak = max_b > 0.0 ? max_b : 1.0;
    r.psnr = mse > 0.0 ? 10.0 * log10(r.peak * r.peak / mse) : HUGE_VAL;
    r.max_abs = max_abs;
    r.bias = r.mean_b > 0.0 ? sum_d / nv / r.mean_b
             : sum_d == 0.0 ? 0.0 : (sum_d > 0.0 ? HUGE_VAL : -HUGE_VAL);
    *dest = r;
    return ALVIS_OK;
}

alvis_status alvis_receiver_mask(const alvis_bvh *bvh, const alvis_camera *camera, int width,
                                 int height, float *mask_dest, alvis_pixel_counts *counts) {
    alvis_pixel_counts c;
    int i, j;
    if (counts) memset(counts, 0, sizeof *counts);
    if (!bvh || !bvh->scene || !camera || !mask_dest || width < 1 || height < 1)
        return ALVIS_E_ARGUMENT;
    memset(&c, 0, sizeof c);
    for (j = 0; j < height; j++)
        for (i = 0; i < width; i++) {
            const alvis_scene *sc = bvh->scene;
            float org[3], dir[3], m = 0.0f;
            float *px = mask_dest + ((size_t)j * (size_t)width + (size_t)i) * 3;
            alvis_hit h;
            alvis_camera_ray(camera, width, height, (float)i + 0.5f, (float)j + 0.5f, org, dir);
            if (!alvis_bvh_intersect(bvh, org, dir, 0.0f, INFINITY, &h)) {
                c.background++;
            } else if (alvis_material_is_emissive(
                           &sc->materials[sc->meshes[sc->tri_mesh[h.tri]].material])) {
                c.emitter++;
            } else {
                c.receiver++;
                m = 1.0f;
            }
            px[0] = px[1] = px[2] = m;
        }
    if (counts) *counts = c;
    return ALVIS_OK;
}
