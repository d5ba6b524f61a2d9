/* alvis core: OR-reduced occupancy levels over the fine voxel grid and the hierarchical march
 * that steps over their empty blocks with the fine march's exact answer. See alvis_voxel.h
 * ("occupancy hierarchy"). gles/shaders/voxel_levels_cs.glsl builds the same words and
 * gles/shaders/common.glsl (vox_march_hier) ports the march statement by statement. */
#include "alvis_voxel.h"

#include <math.h>
#include <string.h>

size_t alvis_voxel_hier_layout(const alvis_voxel_grid *fine, int levels, alvis_voxel_hier *dest) {
    size_t off = 0;
    int L, k;
    memset(dest, 0, sizeof *dest);
    if (fine->res[0] <= 0 || fine->res[1] <= 0 || fine->res[2] <= 0) return 0;
    if (levels < 0) levels = 0;
    if (levels > ALVIS_VOXEL_HIER_LEVELS_MAX) levels = ALVIS_VOXEL_HIER_LEVELS_MAX;
    for (k = 0; k < 3; k++) dest->res[0][k] = fine->res[k];
    for (L = 1; L <= levels; L++) {
        for (k = 0; k < 3; k++) dest->res[L][k] = (dest->res[L - 1][k] + 1) / 2;
        dest->word_offset[L] = off;
        off += alvis_voxel_word_count(dest->res[L]);
    }
    dest->levels = levels;
    dest->word_count = off;
    return off;
}

/* the even bits of x packed into its low 16 bits */
static uint32_t alvis__even_bits(uint32_t x) {
    x &= 0x55555555u;
    x = (x | (x >> 1)) & 0x33333333u;
    x = (x | (x >> 2)) & 0x0f0f0f0fu;
    x = (x | (x >> 4)) & 0x00ff00ffu;
    x = (x | (x >> 8)) & 0x0000ffffu;
    return x;
}

/* word (x, y, row zw) of a level with res r, 0 outside */
static uint32_t alvis__lword(const uint32_t *w, const int r[3], int x, int y, int zw) {
    if (x >= r[0] || y >= r[1] || zw >= (r[2] + ALVIS_VOXEL_WORD_BITS - 1) / ALVIS_VOXEL_WORD_BITS)
        return 0u;
    return w[((size_t)zw * (size_t)r[1] + (size_t)y) * (size_t)r[0] + (size_t)x];
}

alvis_status alvis_voxel_hier_build(const alvis_voxel_grid *fine, int levels, uint32_t *words,
                                    size_t capacity, alvis_voxel_hier *dest) {
    size_t need;
    int L;
    if (!fine->words || fine->res[0] <= 0) {
        memset(dest, 0, sizeof *dest);
        return ALVIS_E_ARGUMENT;
    }
    need = alvis_voxel_hier_layout(fine, levels, dest);
    if (dest->levels > 0 && (!words || capacity < need)) {
        dest->levels = 0;
        return ALVIS_E_CAPACITY;
    }
    dest->words = words;
    for (L = 1; L <= dest->levels; L++) {
        const int *rb = dest->res[L - 1], *r = dest->res[L];
        const uint32_t *below = L == 1 ? fine->words : words + dest->word_offset[L - 1];
        uint32_t *out = words + dest->word_offset[L];
        int x, y, zw, nzw = (r[2] + ALVIS_VOXEL_WORD_BITS - 1) / ALVIS_VOXEL_WORD_BITS;
        for (zw = 0; zw < nzw; zw++)
            for (y = 0; y < r[1]; y++)
                for (x = 0; x < r[0]; x++) {
                    uint32_t o0 = 0u, o1 = 0u;
                    int dx, dy;
                    for (dy = 0; dy < 2; dy++)
                        for (dx = 0; dx < 2; dx++) {
                            o0 |= alvis__lword(below, rb, 2 * x + dx, 2 * y + dy, 2 * zw);
                            o1 |= alvis__lword(below, rb, 2 * x + dx, 2 * y + dy, 2 * zw + 1);
                        }
                    out[((size_t)zw * (size_t)r[1] + (size_t)y) * (size_t)r[0] + (size_t)x] =
                        alvis__even_bits(o0 | (o0 >> 1)) | (alvis__even_bits(o1 | (o1 >> 1)) << 16);
                }
    }
    return ALVIS_OK;
}

int alvis_voxel_hier_get(const alvis_voxel_grid *fine, const alvis_voxel_hier *h, int level,
                         int x, int y, int z) {
    const int *r;
    const uint32_t *w;
    if (level == 0) return alvis_voxel_get(fine, x, y, z);
    if (!h || !h->words || level < 0 || level > h->levels) return 0;
    r = h->res[level];
    if (x < 0 || y < 0 || z < 0 || x >= r[0] || y >= r[1] || z >= r[2]) return 0;
    w = h->words + h->word_offset[level];
    return (int)((w[ALVIS_VOXEL_WORD_INDEX((size_t)x, (size_t)y, (size_t)z, (size_t)r[0],
                                           (size_t)r[1])] >> ALVIS_VOXEL_BIT_INDEX(z)) & 1u);
}

/* ---------------------------------------------------------------- the march */

#define ALVIS__BIG 1.0e30f

static int alvis__clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

static int alvis__ifloor(float u) {
    float f = floorf(u);
    if (f < -1.0e6f) return -1000000;
    if (f > 1.0e6f) return 1000000;
    return (int)f;
}

/* the fine DDA's next-boundary parameter of axis k in voxel c (alvis__march's formula) */
static float alvis__tnext(const float A[3], const float D[3], const int step[3], int k, int c) {
    return ((float)(step[k] > 0 ? c + 1 : c) - A[k]) / D[k];
}

/* 1 if axis k's crossing out of voxel c comes before the event (T, m) in the fine DDA */
static int alvis__before(const float A[3], const float D[3], const int step[3], int k, int c,
                         float T, int m) {
    float tk = alvis__tnext(A, D, step, k, c);
    return tk < T || (tk == T && k < m);
}

/* alvis__march (core/voxel.c) with the jumps; setup statements identical. */
static int alvis__hmarch(const alvis_voxel_grid *g, const alvis_voxel_hier *h, const float a[3],
                         const float b[3], int box, const int lo[3], const int hi[3],
                         uint32_t *steps) {
    float A[3], D[3], t0 = 0.0f, t1 = 1.0f;
    int v[3], step[3], k, n = 0, nmax, top, lvl = 1;
    if (!h || h->levels <= 0 || !h->words)
        return box ? alvis_voxel_segment_blocked_box(g, a, b, lo, hi, steps)
                   : alvis_voxel_segment_blocked(g, a, b, steps);
    if (steps) *steps = 0;
    for (k = 0; k < 3; k++)
        if (!isfinite(a[k]) || !isfinite(b[k])) return 0;
    if (!g->words || g->res[0] <= 0 || g->res[1] <= 0 || g->res[2] <= 0) return 0;
    for (k = 0; k < 3; k++) {
        float B = (b[k] - g->origin[k]) * g->inv_cell;
        A[k] = (a[k] - g->origin[k]) * g->inv_cell;
        D[k] = B - A[k];
    }
    for (k = 0; k < 3; k++) {
        float r = (float)g->res[k];
        if (D[k] == 0.0f) {
            if (A[k] < 0.0f || A[k] >= r) return 0;
        } else {
            float ta = (0.0f - A[k]) / D[k];
            float tb = (r - A[k]) / D[k];
            t0 = fmaxf(t0, fminf(ta, tb));
            t1 = fminf(t1, fmaxf(ta, tb));
        }
    }
    if (t0 > t1) return 0;
    for (k = 0; k < 3; k++) {
        float p = A[k] + D[k] * t0;
        v[k] = alvis__clampi(alvis__ifloor(p), 0, g->res[k] - 1);
        /* (the fine DDA's tmax[k] is alvis__tnext(k, v[k]): recomputed where needed) */
        step[k] = D[k] > 0.0f ? 1 : (D[k] < 0.0f ? -1 : 0);
    }
    top = h->levels;
    /* Every iteration is the same advance out of the current block, level 0 being the voxel
     * itself (then exactly the fine DDA's step), so SIMD lanes on the GPU run one path. Each
     * iteration is a hit, a descent or an advance (advances move along the fine DDA's voxels,
     * at most res sum of them; descents at most 1 + one per advance): the fine cap doubled
     * is never reached. */
    nmax = 2 * (g->res[0] + g->res[1] + g->res[2] + 3);
    while (n < nmax) {
        int m, size, bl[3], nv[3], ok = 1, occ;
        float te[3], T;
        if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= g->res[0] || v[1] >= g->res[1] ||
            v[2] >= g->res[2])
            break;
        if (box && (v[0] < lo[0] || v[1] < lo[1] || v[2] < lo[2] || v[0] > hi[0] ||
                    v[1] > hi[1] || v[2] > hi[2]))
            break;
        n++;
        if (lvl == 0) {
            occ = (int)((g->words[ALVIS_VOXEL_WORD_INDEX((size_t)v[0], (size_t)v[1], (size_t)v[2],
                                                         (size_t)g->res[0], (size_t)g->res[1])] >>
                         ALVIS_VOXEL_BIT_INDEX(v[2])) & 1u);
        } else {
            const int *r = h->res[lvl];
            int bx = v[0] >> lvl, by = v[1] >> lvl, bz = v[2] >> lvl;
            occ = (int)((h->words[h->word_offset[lvl] +
                                  ALVIS_VOXEL_WORD_INDEX((size_t)bx, (size_t)by, (size_t)bz,
                                                         (size_t)r[0], (size_t)r[1])] >>
                         ALVIS_VOXEL_BIT_INDEX(bz)) & 1u);
        }
        if (occ) {
            if (lvl == 0) {
                if (steps) *steps = (uint32_t)n;
                return 1;
            }
            lvl--; /* occupied: look closer */
            continue;
        }
        size = 1 << lvl;
        for (k = 0; k < 3; k++) {
            bl[k] = (v[k] >> lvl) << lvl;
            /* the exit crossing is the next-boundary parameter of the block's last voxel
             * along the axis, by the fine DDA's own formula (level 0: tmax itself) */
            te[k] = step[k] != 0
                        ? alvis__tnext(A, D, step, k, step[k] > 0 ? bl[k] + size - 1 : bl[k])
                        : ALVIS__BIG;
        }
        m = 0;
        if (te[1] < te[m]) m = 1;
        if (te[2] < te[m]) m = 2;
        T = te[m];
        /* beyond the end: the fine march ends inside this empty block (level 0: the fine
         * DDA's end test, half-open voxels: a -step exactly at the end leaves the segment) */
        if (T > t1 || (T == t1 && lvl == 0 && step[m] < 0)) break;
        if (T == t1 && lvl > 0) { /* a block exit exactly at the end: decide it finer */
            lvl--;
            continue;
        }
        for (k = 0; k < 3; k++) {
            int c, cmin, cmax;
            if (k == m) {
                nv[k] = step[k] > 0 ? bl[k] + size : bl[k] - 1;
                continue;
            }
            if (step[k] == 0) {
                nv[k] = v[k];
                continue;
            }
            cmin = step[k] > 0 ? v[k] : bl[k];
            cmax = step[k] > 0 ? bl[k] + size - 1 : v[k];
            c = alvis__clampi(alvis__ifloor(A[k] + D[k] * T), cmin, cmax);
            /* the voxel whose exit crossing is the first one not before (T, m); level 0:
             * c = v[k], always verified (m is the fine DDA's argmin) */
            if (alvis__before(A, D, step, k, c, T, m) ||
                (c != v[k] && !alvis__before(A, D, step, k, c - step[k], T, m)))
                ok = 0;
            nv[k] = c;
        }
        if (!ok) { /* the estimate is off (rare): a smaller block */
            lvl--;
            continue;
        }
        if (lvl == 0) {
            if ((v[m] >> 1) != (nv[m] >> 1) && top > 0) lvl = 1; /* a new 2^3 block: try it */
        } else if (lvl < top) {
            lvl++;
        }
        for (k = 0; k < 3; k++) v[k] = nv[k];
    }
    if (steps) *steps = (uint32_t)n;
    return 0;
}

int alvis_voxel_segment_blocked_hier(const alvis_voxel_grid *fine, const alvis_voxel_hier *h,
                                     const float a[3], const float b[3], uint32_t *steps) {
    return alvis__hmarch(fine, h, a, b, 0, NULL, NULL, steps);
}

int alvis_voxel_segment_blocked_hier_box(const alvis_voxel_grid *fine,
                                         const alvis_voxel_hier *h, const float a[3],
                                         const float b[3], const int lo[3], const int hi[3],
                                         uint32_t *steps) {
    return alvis__hmarch(fine, h, a, b, 1, lo, hi, steps);
}

int alvis_voxel_visible_classified_hier(const alvis_voxel_grid *fine,
                                        const alvis_voxel_hier *h,
                                        const alvis_coarse_grid *coarse, const uint32_t *classes,
                                        uint32_t cluster_count, const float a[3],
                                        const float b[3], uint32_t cluster, uint32_t *steps) {
    int v[3], lo[3], hi[3], k, f = coarse->factor;
    if (cluster < cluster_count && coarse->flags && alvis_voxel_of_point(fine, a, v) &&
        isfinite(b[0]) && isfinite(b[1]) && isfinite(b[2])) {
        int C[3];
        size_t c;
        for (k = 0; k < 3; k++) C[k] = v[k] / f;
        c = ((size_t)C[2] * (size_t)coarse->res[1] + (size_t)C[1]) * (size_t)coarse->res[0] +
            (size_t)C[0];
        if (alvis_vis_class_get(classes, c * cluster_count + cluster) == ALVIS_VIS_UNOCCLUDED) {
            for (k = 0; k < 3; k++) {
                lo[k] = (C[k] - 1) * f;
                hi[k] = (C[k] + 2) * f - 1;
            }
            return !alvis_voxel_segment_blocked_hier_box(fine, h, a, b, lo, hi, steps);
        }
    }
    return !alvis_voxel_segment_blocked_hier(fine, h, a, b, steps);
}
