/* alvis core: what core/render_cpu.c and core/multires.c share inside the CPU renderer (not an
 * API: the names with alvis_cpu__ may change). */
#ifndef ALVIS_RENDER_CPU_INTERNAL_H
#define ALVIS_RENDER_CPU_INTERNAL_H

#include "alvis_render.h"

/* One texel of multires level L >= 1 (alvis_cpu_frame.mres). */
struct alvis_mres_texel {
    float position[3], normal[3], depth; /* representative point: 2 x 2 mean of the children */
    float S[3], U[3];                    /* the texel's subsets (tile position (I, J)) */
    float F[3];                          /* ratio estimator: every VPL unshadowed at the point */
    int state;                           /* ALVIS__MRES_* bits */
};
#define ALVIS__MRES_FLAT 1     /* the block is flat (alvis_layout.h ALVIS_MULTIRES_*) */
#define ALVIS__MRES_GATHERED 2 /* S, U (and F with the ratio estimator) are set */

/* Texels of levels 1..levels for a width x height image; first (may be NULL; levels + 1
 * entries) gets each level's first index (first[0] = 0, unused). */
size_t alvis_cpu__mres_texel_count(int width, int height, int levels, size_t *first);

/* render_cpu.c: the subsets of tile position (i, j) at receiver (x, n) into S (E) and U; the
 * per-pixel gather of today (F sample, S, U) of surface pixel (i, j); F of the ratio
 * estimator at a point; F at pixel (i, j) from the even-pixel samples (or evaluated). */
void alvis_cpu__gather_point(const alvis_cpu_frame *f, int i, int j, const float x[3],
                             const float n[3], float E[3], float U[3], alvis_render_stats *st);
/* Adds a row range's gather counters (VPL evaluations, skips, near field, steps, marches). */
void alvis_cpu__add_gather_stats(alvis_render_stats *dest, const alvis_render_stats *src);
void alvis_cpu__gather_pixel(const alvis_cpu_frame *f, int i, int j, alvis_render_stats *st);
void alvis_cpu__unshadowed_all(const alvis_cpu_frame *f, const float x[3], const float n[3],
                               float F[3]);
void alvis_cpu__ratio_f(const alvis_cpu_frame *f, int i, int j, float F[3]);

/* multires.c: the irradiance of surface pixel (i, j) whose level is above 0. */
void alvis_cpu__mres_irradiance(const alvis_cpu_frame *f, int i, int j, float E[3]);

#endif
