/* alvis core: image comparison metrics (the numbers `alvis compare` prints and the accuracy
 * tests and benchmarks use). Pure computation on caller-owned float RGB images. */
#ifndef ALVIS_METRICS_H
#define ALVIS_METRICS_H

#include <stdint.h>

#include "alvis_base.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Metrics of image a against the reference b, over the "valid values": the 3 channels of every
 * selected pixel where both a and b are finite in all channels (n = 3 * valid pixels).
 *   rmse      sqrt(sum (a-b)^2 / n)
 *   rel_rmse  rmse / mean_b (mean of b over the valid values); if mean_b <= 0: 0 when
 *             rmse == 0, else +inf
 *   relmse    sum ((a-b)^2 / (b^2 + 0.01)) / n
 *   psnr      10 log10(peak^2 / mse), peak = max of b over the valid values, or 1 if that
 *             max is <= 0 (b all zero); +inf when mse == 0
 *   max_abs   max |a - b|
 * With no valid value, all are 0 except psnr = +inf. */
typedef struct alvis_compare_result {
    double rmse, rel_rmse, relmse, psnr, max_abs;
    double mean_b, peak;
    uint64_t pixels;      /* selected pixels (all, or the mask's non-zero ones) */
    uint64_t nonfinite;   /* selected pixels with a non-finite channel in a */
    uint64_t nonfinite_b; /* selected pixels with a non-finite channel in b (a finite) */
    uint64_t valid;       /* pixels that entered the error sums */
} alvis_compare_result;

/* a, b: width * height * 3 floats. mask: NULL (all pixels) or width * height * 3 floats, where
 * a pixel is selected if any of its channels is non-zero (NaN counts as non-zero). Returns
 * ALVIS_E_ARGUMENT for NULL a, b or dest, or width/height < 1 (dest zeroed when not NULL). */
alvis_status alvis_image_compare(const float *a, const float *b, const float *mask, int width,
                                 int height, alvis_compare_result *dest);

#ifdef __cplusplus
}
#endif
#endif
