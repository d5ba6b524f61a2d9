/* alvis core: image comparison metrics (the numbers `alvis compare` prints and the accuracy
 * tests and benchmarks use) and the receiver mask they are measured over. Pure computation on
 * caller-owned float RGB images; no allocation, no I/O. */
#ifndef ALVIS_METRICS_H
#define ALVIS_METRICS_H

#include <stdint.h>

#include "alvis_base.h"
#include "alvis_bvh.h"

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
 *   bias      (sum (a-b) / n) / mean_b: the mean error relative to the reference's mean (an
 *             all-black a scores exactly -1 wherever b is not all zero); if mean_b <= 0: 0
 *             when sum (a-b) == 0, else +-inf by its sign
 * With no valid value, all are 0 except psnr = +inf.
 *
 * The headline error (bench, accuracy and stress bounds) is rel_rmse and bias over the
 * receiver mask (alvis_receiver_mask): over the whole image, black background (0 = 0) and the
 * lights' own pixels (bright, and exact by construction in every renderer) dilute the error. */
typedef struct alvis_compare_result {
    double rmse, rel_rmse, relmse, psnr, max_abs, bias;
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

/* What the primary ray through each pixel centre (alvis_camera_ray) hits first, the way every
 * renderer sees the pixel:
 *   background  nothing (radiance 0)
 *   emitter     a triangle whose material emits: a light's own pixels (its radiance, or 0 from
 *               the back of a one-sided light), exact by construction
 *   unlit       any other triangle that no light can reach, visibility aside: behind every
 *               light's emitting plane, or facing away from all of its rectangle (shading
 *               normal, facing the viewer); 0 in every renderer
 *   receiver    the rest: a surface some light can light, whose radiance is what the method
 *               computes (shadowed ones included: light leaking into a shadow counts)
 * The receiver class is purely geometric (it does not depend on the reference's values). */
typedef struct alvis_pixel_counts {
    uint64_t background, emitter, unlit, receiver;
} alvis_pixel_counts;

/* Writes the receiver mask for alvis_image_compare into mask_dest (width * height * 3 floats,
 * row 0 the top row): 1 in every channel of a receiver pixel, 0 elsewhere; counts (may be NULL)
 * gets the classes' pixel counts. bvh: built over the scene the images show (alvis_bvh_build;
 * its lights extracted: alvis_scene_finalize), camera: the camera they were rendered with.
 * Triangle hits are tested as alvis_bvh_intersect does (degenerate triangles never hit; no
 * clip planes). ALVIS_E_ARGUMENT for NULL bvh, camera or mask_dest, or width/height < 1
 * (nothing written then). */
alvis_status alvis_receiver_mask(const alvis_bvh *bvh, const alvis_camera *camera, int width,
                                 int height, float *mask_dest, alvis_pixel_counts *counts);

#ifdef __cplusplus
}
#endif
#endif
