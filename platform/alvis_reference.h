/* alvis platform: the ground-truth renderer (Embree 3 ray tracing, pthreads over rows).
 *
 * It follows the shading conventions every alvis renderer shares (README / DESIGN):
 * one primary ray through each pixel centre (alvis_camera_ray), background 0; at a
 * non-emissive hit, radiance = albedo / pi * E with the shading normal flipped to face the
 * viewer, E = sum over lights of the integral of L_e(y) V(x,y) max(0,cos_x) cos_y / r^2 dA;
 * a hit on a light's mesh shows alvis_light_radiance at its (s,t) from an emitting side, 0 from
 * the back of a one-sided light. Emissive meshes do not occlude. Direct light only.
 *
 * The light integral: each light's (s,t) square is split into ns x nt strata; every pass puts
 * one jittered sample in each stratum (a per-pixel, per-pass deterministic RNG, so a render is
 * reproducible whatever the thread count) and traces an exact shadow ray to it. The pixel is
 * the mean of the passes; the spread of the passes gives its standard error.
 *
 * Shadow ray offset: the origin moves eps = 1e-4 * (scene bounds diagonal, or 1 if zero) along
 * the hit triangle's geometric normal, on the side the light sample lies, and the ray stops at
 * eps before the sample point. Samples with cos_x <= 0, a back-facing cos_y on a one-sided
 * light, or r^2 < 1e-20 contribute 0 without a ray. A non-finite contribution (e.g. a NaN
 * texel) is dropped, so the output is always finite. */
#ifndef ALVIS_REFERENCE_H
#define ALVIS_REFERENCE_H

#include <stddef.h>
#include <stdint.h>

#include "alvis_base.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ALVIS_REFERENCE_DEFAULT_PASSES 4
#define ALVIS_REFERENCE_MAX_STRATA 64  /* per side, whatever is asked */
#define ALVIS_REFERENCE_MIN_AUTO_STRATA 8
#define ALVIS_REFERENCE_CONST_STRATA 16 /* a light without a texture, strata = 0 */

/* Zero-initialise, then set what you need; 0 means the default. */
typedef struct alvis_reference_desc {
    int width, height; /* required, >= 1 */
    int passes;        /* passes (spp per stratum); 0 = ALVIS_REFERENCE_DEFAULT_PASSES */
    /* strata per side of each light; 0 = the number of texels its uv range spans along s and t,
     * raised to a multiple >= ALVIS_REFERENCE_MIN_AUTO_STRATA (so strata stay aligned with
     * texels), ALVIS_REFERENCE_CONST_STRATA for an untextured light; always capped at
     * ALVIS_REFERENCE_MAX_STRATA. */
    int strata;
    int threads;                 /* 0 = all online cores */
    uint32_t seed;               /* mixed into every pixel's RNG */
    const alvis_camera *camera;  /* NULL: the scene's camera, or alvis_camera_fit if it has none */
} alvis_reference_desc;

typedef struct alvis_reference_stats {
    uint64_t rays;          /* primary + shadow rays traced */
    double seconds;         /* wall time of the render (BVH build included) */
    double rays_per_second;
    /* over the shaded (non-emissive, non-background) pixels: the sum of the standard errors of
     * the channel mean, divided by the sum of the channel means (a ratio of means: penumbra
     * pixels near 0 do not blow it up); 0 when that sum is 0; -1 with a single pass. */
    double mean_rel_stderr;
    int passes, max_strata; /* what was actually used (max_strata: largest ns or nt) */
} alvis_reference_stats;

/* Renders the scene (finalized: lights extracted) into rgb_dest (width * height * 3 floats,
 * row 0 at the top, linear radiance). stderr_dest, if not NULL, receives the per-pixel,
 * per-channel standard error of the mean over passes (0 everywhere with one pass). stats may be
 * NULL. A scene without lights renders black (emissive-free surfaces) and is not an error.
 * Errors: ALVIS_E_ARGUMENT (NULL scene/rgb_dest, size < 1, negative passes/strata/threads),
 * ALVIS_E_NO_MEMORY, ALVIS_E_UNSUPPORTED (Embree device or scene failure); err gets one line. */
alvis_status alvis_reference_render(const alvis_scene *scene, const alvis_reference_desc *desc,
                                    float *rgb_dest, float *stderr_dest,
                                    alvis_reference_stats *stats, char *err, size_t errlen);

/* The strata counts the renderer uses for a light under desc->strata (see above). */
void alvis_reference_light_strata(const alvis_light *light, int strata, int *ns_dest,
                                  int *nt_dest);

#ifdef __cplusplus
}
#endif
#endif
