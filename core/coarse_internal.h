/* alvis core, internal: what the coarse classification's files share (core/coarse_pair.c the
 * fast pair test over an occupancy pyramid, core/coarse_classify.c the classification of a range
 * of cells, core/coarse_reference.c the reference pair test). Not installed. */
#ifndef ALVIS_COARSE_INTERNAL_H
#define ALVIS_COARSE_INTERNAL_H
#include "alvis_voxel.h"

#include <stddef.h>
#include <stdint.h>

/* ---- the separating-axis hull test, fine voxel units (coarse_reference.c) ---- */
#define ALVIS__HULL_MAX_AXES 192
#define ALVIS__HULL_SLACK 1e-3 /* fine voxel units the tested boxes grow by */

static inline void alvis__cross(const double a[3], const double b[3], double d[3]) {
    d[0] = a[1] * b[2] - a[2] * b[1];
    d[1] = a[2] * b[0] - a[0] * b[2];
    d[2] = a[0] * b[1] - a[1] * b[0];
}

static inline double alvis__dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline int alvis__near(const int C[3], int X, int Y, int Z) {
    return X >= C[0] - 1 && X <= C[0] + 1 && Y >= C[1] - 1 && Y <= C[1] + 1 && Z >= C[2] - 1 &&
           Z <= C[2] + 1;
}

/* ---- the fast pair test's state (coarse_pair.c has its contract) ---- */
#define ALVIS__FAST_MARGIN 1e-7

typedef struct alvis__fast {
    double ax[ALVIS__HULL_MAX_AXES][3];
    double lo[ALVIS__HULL_MAX_AXES], hi[ALVIS__HULL_MAX_AXES];
    int na, n, gen, ngen, last; /* stage A axes, axes built, next / number of B generators,
                                 * the last separating axis */
    double rp[8][3], bcorner[8][3], bc[3], half, es[3], et[3], nl[3];
    int nr;
    double O[3], e, g11, g12, g22, det, s0, s1, t0, t1; /* the inside test */
    int aidx[8]; /* index of stage A edge i's axis (-1: skipped as degenerate) */
    uint32_t tests;
} alvis__fast;

#define ALVIS__PYR_BYTES 12288 /* a stack bitmap of classify_range: 98304 nodes over all levels */
#define ALVIS__PYR_LEVELS 16
#define ALVIS__NODE_MARGIN 1e-9

typedef struct alvis__plane {
    double ax[3], lo, hi;
} alvis__plane;

typedef struct alvis__pyr {
    int top, l0;                     /* levels [l0, top] stored (l0 > top: none) */
    int res[ALVIS__PYR_LEVELS][3];
    size_t off[ALVIS__PYR_LEVELS];   /* first bit of level L */
    const uint8_t *bits;             /* NULL: every node reads as occupied */
} alvis__pyr;

typedef struct alvis__walk {
    alvis__fast *h;
    const alvis_voxel_grid *fine;
    const alvis_coarse_grid *coarse;
    const alvis__pyr *pyr;
    int C[3], lo[3], hi[3], f;
} alvis__walk;

static inline size_t alvis__pyr_index(const alvis__pyr *p, int L, int x, int y, int z) {
    return p->off[L] +
           ((size_t)z * (size_t)p->res[L][1] + (size_t)y) * (size_t)p->res[L][0] + (size_t)x;
}

static inline int alvis__pyr_occupied(const alvis__pyr *p, int L, int x, int y, int z) {
    size_t i;
    if (!p->bits || L < p->l0) return 1;
    i = alvis__pyr_index(p, L, x, y, z);
    return (p->bits[i >> 3] >> (i & 7)) & 1u;
}

/* ---- coarse_pair.c, for coarse_classify.c's descent for all clusters of a light ---- */
void alvis_coarse__pair_setup(alvis__fast *h, alvis__walk *w, const alvis_voxel_grid *fine,
                              const alvis_coarse_grid *coarse, size_t c, const alvis_light *l,
                              float s0, float t0, float s1, float t1, float eps, int only);
unsigned alvis_coarse__pair_fast(const alvis_voxel_grid *fine, const alvis_coarse_grid *coarse,
                                 size_t c, const alvis_light *l, float s0, float t0, float s1,
                                 float t1, float eps, const alvis__pyr *pyr, uint32_t *tests);
void alvis_coarse__pyr_build(const alvis_coarse_grid *c, uint8_t *bits, size_t bytes,
                             const alvis__plane *behind, alvis__pyr *p);
int alvis_coarse__walk_cell(const alvis__walk *w, int X, int Y, int Z);
void alvis_coarse__fast_push(alvis__fast *h, const double a[3], int skip);

#endif
