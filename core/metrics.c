/* alvis core: image comparison metrics (see alvis_metrics.h). Sums in double. */
#include <math.h>
#include <string.h>

#include "alvis_metrics.h"

static int alvis__finite3f(const float *p) {
    return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

alvis_status alvis_image_compare(const float *a, const float *b, const float *mask, int width,
                                 int height, alvis_compare_result *dest) {
    size_t i, n;
    double se = 0.0, rel = 0.0, sum_b = 0.0, max_b = -HUGE_VAL, max_abs = 0.0, nv, mse;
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
    *dest = r;
    return ALVIS_OK;
}
