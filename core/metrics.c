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

static double alvis__dot3(const float a[3], const float b[3]) {
    return (double)a[0] * b[0] + (double)a[1] * b[1] + (double)a[2] * b[2];
}

/* 1 when some light can send x (shading normal n, facing the viewer) any light, visibility
 * aside: x on the emitting side of the light's plane (either side if two-sided) and some
 * point of its rectangle above x's tangent plane (n . (y - x) is linear over the rectangle,
 * so a corner decides). Elsewhere every renderer's gather is exactly 0. */
static int alvis__can_receive(const alvis_scene *sc, const float x[3], const float n[3]) {
    uint32_t l;
    for (l = 0; l < sc->light_count; l++) {
        const alvis_light *L = &sc->lights[l];
        float d[3];
        int k, c;
        for (k = 0; k < 3; k++) d[k] = x[k] - L->origin[k];
        {
            double h = alvis__dot3(L->normal, d);
            if (!(L->two_sided ? h != 0.0 : h > 0.0)) continue;
        }
        for (c = 0; c < 4; c++) {
            float y[3];
            for (k = 0; k < 3; k++)
                y[k] = L->origin[k] + ((c & 1) ? L->edge_s[k] : 0.0f) +
                       ((c & 2) ? L->edge_t[k] : 0.0f) - x[k];
            if (alvis__dot3(n, y) > 0.0) return 1;
        }
    }
    return 0;
}

/* The shading normal at a hit (interpolated vertex normal, or the geometric one), facing the
 * viewer; unnormalised (only signs are used). */
static void alvis__hit_normal(const alvis_scene *sc, const alvis_hit *h, const float dir[3],
                              float n[3]) {
    const uint32_t *ix = sc->indices + (size_t)h->tri * 3;
    float w0 = 1.0f - h->b1 - h->b2;
    int k;
    if (sc->normals) {
        for (k = 0; k < 3; k++)
            n[k] = w0 * sc->normals[(size_t)ix[0] * 3 + k] +
                   h->b1 * sc->normals[(size_t)ix[1] * 3 + k] +
                   h->b2 * sc->normals[(size_t)ix[2] * 3 + k];
    } else {
        const float *a = sc->positions + (size_t)ix[0] * 3, *b = sc->positions + (size_t)ix[1] * 3,
                    *c = sc->positions + (size_t)ix[2] * 3;
        float e1[3], e2[3];
        for (k = 0; k < 3; k++) { e1[k] = b[k] - a[k]; e2[k] = c[k] - a[k]; }
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    }
    if (alvis__dot3(n, dir) > 0.0)
        for (k = 0; k < 3; k++) n[k] = -n[k];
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
            float org[3], dir[3], x[3], n[3], m = 0.0f;
            float *px = mask_dest + ((size_t)j * (size_t)width + (size_t)i) * 3;
            alvis_hit h;
            int k;
            alvis_camera_ray(camera, width, height, (float)i + 0.5f, (float)j + 0.5f, org, dir);
            if (!alvis_bvh_intersect(bvh, org, dir, 0.0f, INFINITY, &h)) {
                c.background++;
            } else if (alvis_material_is_emissive(
                           &sc->materials[sc->meshes[sc->tri_mesh[h.tri]].material])) {
                c.emitter++;
            } else {
                for (k = 0; k < 3; k++) x[k] = org[k] + h.t * dir[k];
                alvis__hit_normal(sc, &h, dir, n);
                if (alvis__can_receive(sc, x, n)) {
                    c.receiver++;
                    m = 1.0f;
                } else {
                    c.unlit++;
                }
            }
            px[0] = px[1] = px[2] = m;
        }
    if (counts) *counts = c;
    return ALVIS_OK;
}
