/* alvis core: the coarse classification of a range of cells (alvis_coarse_classify_range): per
 * (cell, light) one descent for all its clusters where it can, the fast pair test per cluster
 * otherwise. See alvis_voxel.h. */
#include "coarse_internal.h"

#include <math.h>
#include <string.h>

/* ---- one descent for all clusters of a light ----
 * The clusters of a row (same t range) share the lines of their edges along es, so each
 * stage A axis of such an edge, edge x (line point - box corner), is the same axis with the
 * same interval (up to double rounding) for every cluster of the row, and for the row's strip
 * s in [0, 1]; likewise columns and edges along et. The light normal's interval over the
 * whole light contains each cluster's. So one descent per (cell, light) tests each node
 * against the strips' edge axes and the whole light's normal (ALVIS__NODE_MARGIN to spare)
 * and keeps a mask of the clusters whose every such axis leaves it: a node is culled for a
 * cluster only by an axis of that cluster's own set. Its occupied cells, with their masks, in
 * near-first order, are then the candidates of each cluster's flat-loop tests. */

#define ALVIS__RING 3         /* the probe's rings around C */
#define ALVIS__SHARE_CAP 1024 /* candidate cells of one descent (more: per-cluster descents) */
#define ALVIS__SHARE_K 8      /* clusters per side the shared descent takes (masks of 32 bits) */

typedef struct alvis__share {
    alvis__plane nl, row[ALVIS__SHARE_K][4], col[ALVIS__SHARE_K][4];
    int nrow[ALVIS__SHARE_K], ncol[ALVIS__SHARE_K], kx, ky, C[3], lo[3], hi[3], f;
    uint32_t rowbits[ALVIS__SHARE_K], colbits[ALVIS__SHARE_K];
    const alvis_coarse_grid *coarse;
    const alvis__pyr *pyr;
    uint32_t cell[ALVIS__SHARE_CAP], mask[ALVIS__SHARE_CAP];
    int n, overflow, ring; /* ring > 0: cells within ring of C are left out (probed) */
} alvis__share;

static void alvis__plane_get(const alvis__fast *h, int i, alvis__plane *p) {
    int k;
    for (k = 0; k < 3; k++) p->ax[k] = h->ax[i][k];
    p->lo = h->lo[i];
    p->hi = h->hi[i];
}

/* the edge axes of stage A along es (dir_t 0) or et (1) of a set-up strip */
static int alvis__strip_planes(const alvis__fast *h, int dir_t, alvis__plane *dest) {
    int i, n = 0;
    for (i = 0; i < h->nr; i++)
        if ((i & 1) == dir_t && h->aidx[i] >= 0) alvis__plane_get(h, h->aidx[i], &dest[n++]);
    return n;
}

static int alvis__plane_sep(const alvis__plane *p, const double c[3], double r) {
    double q = alvis__dot(p->ax, c);
    return q - r > p->hi + ALVIS__NODE_MARGIN || q + r < p->lo - ALVIS__NODE_MARGIN;
}

/* m less the clusters some shared axis separates the cube [c - hc, c + hc] from */
static uint32_t alvis__share_cull(const alvis__share *S, const double c[3], double hc,
                                  uint32_t m) {
    double r = hc + ALVIS__HULL_SLACK;
    int i, j;
    if (alvis__plane_sep(&S->nl, c, r)) return 0;
    for (i = 0; i < S->ky; i++)
        if (m & S->rowbits[i])
            for (j = 0; j < S->nrow[i]; j++)
                if (alvis__plane_sep(&S->row[i][j], c, r)) {
                    m &= ~S->rowbits[i];
                    break;
                }
    for (i = 0; i < S->kx && m; i++)
        if (m & S->colbits[i])
            for (j = 0; j < S->ncol[i]; j++)
                if (alvis__plane_sep(&S->col[i][j], c, r)) {
                    m &= ~S->colbits[i];
                    break;
                }
    return m;
}

static void alvis__share_cell(alvis__share *S, int X, int Y, int Z, uint32_t m) {
    const alvis_coarse_grid *co = S->coarse;
    size_t ci = ((size_t)Z * (size_t)co->res[1] + (size_t)Y) * (size_t)co->res[0] + (size_t)X;
    double cc[3];
    if (alvis__near(S->C, X, Y, Z) || !(co->flags[ci] & ALVIS_COARSE_ANY)) return;
    if (S->ring && X >= S->C[0] - S->ring && X <= S->C[0] + S->ring &&
        Y >= S->C[1] - S->ring && Y <= S->C[1] + S->ring && Z >= S->C[2] - S->ring &&
        Z <= S->C[2] + S->ring)
        return; /* tested by the ring probe */
    cc[0] = ((double)X + 0.5) * S->f;
    cc[1] = ((double)Y + 0.5) * S->f;
    cc[2] = ((double)Z + 0.5) * S->f;
    m = alvis__share_cull(S, cc, 0.5 * S->f, m);
    if (!m) return;
    if (S->n == ALVIS__SHARE_CAP) {
        S->overflow = 1;
        return;
    }
    S->cell[S->n] = (uint32_t)ci;
    S->mask[S->n++] = m;
}

static void alvis__share_node(alvis__share *S, int L, int x, int y, int z, uint32_t m) {
    double c[3], half = (double)(1 << (L - 1)) * S->f;
    int o, j, near = 0, k, n3[3];
    n3[0] = x; n3[1] = y; n3[2] = z;
    for (k = 0; k < 3; k++) {
        c[k] = ((double)n3[k] + 0.5) * (double)(1 << L) * S->f;
        if (S->C[k] >= (2 * n3[k] + 1) << (L - 1)) near |= 1 << k;
    }
    m = alvis__share_cull(S, c, half, m);
    if (!m) return;
    for (j = 0; j < 8 && !S->overflow; j++) {
        int ch[3], ok = 1;
        o = near ^ j;
        for (k = 0; k < 3; k++) {
            ch[k] = 2 * n3[k] + ((o >> k) & 1);
            if (ch[k] >= S->pyr->res[L - 1][k] || (ch[k] << (L - 1)) > S->hi[k] ||
                ((ch[k] + 1) << (L - 1)) - 1 < S->lo[k])
                ok = 0;
        }
        if (!ok) continue;
        if (L == 1)
            alvis__share_cell(S, ch[0], ch[1], ch[2], m);
        else if (alvis__pyr_occupied(S->pyr, L - 1, ch[0], ch[1], ch[2]))
            alvis__share_node(S, L - 1, ch[0], ch[1], ch[2], m);
    }
}

/* Classes of the kx * ky clusters of light l for cell c into v[] (kx, ky <= ALVIS__SHARE_K) */
static void alvis__classify_light(const alvis_voxel_grid *fine, const alvis_coarse_grid *coarse,
                                  size_t c, const alvis_light *l, int kx, int ky, float eps,
                                  const alvis__pyr *pyr, const alvis__pyr *front,
                                  const alvis__plane *behind, alvis__share *S, unsigned *v) {
    alvis__fast h;
    alvis__walk w;
    int cx, cy, k, i, q, pass, ring_n = 0;
    uint32_t all = 0, undecided;
    alvis_coarse__pair_setup(&h, &w, fine, coarse, c, l, 0.0f, 0.0f, 1.0f, 1.0f, eps, -1);
    alvis__plane_get(&h, 3, &S->nl);
    /* a cell wholly in front of the light: every cluster's normal interval starts at the
     * rectangle, so the cells front leaves out are the normal axis's to separate */
    if (front && alvis__dot(behind->ax, h.bc) - h.half >
                     behind->lo + ALVIS__FAST_MARGIN + ALVIS__NODE_MARGIN)
        pyr = front;
    for (k = 0; k < 3; k++) {
        S->C[k] = w.C[k];
        S->lo[k] = w.lo[k] > 0 ? w.lo[k] - 1 : 0; /* only a filter: each cluster's own range */
        S->hi[k] = w.hi[k] + 1;                   /* is tested on its candidates */
    }
    S->kx = kx;
    S->ky = ky;
    S->f = coarse->factor;
    S->coarse = coarse;
    S->pyr = pyr;
    S->n = 0;
    S->overflow = 0;
    for (cy = 0; cy < ky; cy++) {
        alvis_coarse__pair_setup(&h, &w, fine, coarse, c, l, 0.0f, (float)cy / (float)ky, 1.0f,
                          (float)(cy + 1) / (float)ky, eps, 0);
        S->nrow[cy] = alvis__strip_planes(&h, 0, S->row[cy]);
        S->rowbits[cy] = (uint32_t)((1u << kx) - 1u) << (cy * kx);
    }
    for (cx = 0; cx < kx; cx++) {
        alvis_coarse__pair_setup(&h, &w, fine, coarse, c, l, (float)cx / (float)kx, 0.0f,
                          (float)(cx + 1) / (float)kx, 1.0f, eps, 1);
        S->ncol[cx] = alvis__strip_planes(&h, 1, S->col[cx]);
        S->colbits[cx] = 0;
        for (cy = 0; cy < ky; cy++) S->colbits[cx] |= 1u << (cy * kx + cx);
    }
    all = kx * ky == 32 ? 0xffffffffu : (1u << (kx * ky)) - 1u;
    /* the ring probe: the cells at Chebyshev distance 2 .. ALVIS__RING from C first, where
     * most PARTIAL pairs find their witness; the descent then serves the undecided clusters */
    S->ring = 0;
    for (k = 2; k <= ALVIS__RING; k++) {
        int X, Y, Z;
        for (Z = S->C[2] - k; Z <= S->C[2] + k; Z++)
            for (Y = S->C[1] - k; Y <= S->C[1] + k; Y++)
                for (X = S->C[0] - k; X <= S->C[0] + k; X++) {
                    if (X < S->lo[0] || X > S->hi[0] || Y < S->lo[1] || Y > S->hi[1] ||
                        Z < S->lo[2] || Z > S->hi[2] || X >= coarse->res[0] ||
                        Y >= coarse->res[1] || Z >= coarse->res[2])
                        continue;
                    if (X != S->C[0] - k && X != S->C[0] + k && Y != S->C[1] - k &&
                        Y != S->C[1] + k && Z != S->C[2] - k && Z != S->C[2] + k)
                        continue; /* inside: an earlier ring */
                    alvis__share_cell(S, X, Y, Z, all);
                }
    }
    undecided = all;
    for (q = 0; q < kx * ky; q++) v[q] = ALVIS_VIS_UNOCCLUDED;
    for (pass = 0; pass < 2; pass++) {
        int first = pass ? ring_n : 0, last;
        if (pass) {
            if (!undecided) break;
            S->ring = ALVIS__RING;
            if (pyr->top == 0)
                alvis__share_cell(S, 0, 0, 0, undecided);
            else if (alvis__pyr_occupied(pyr, pyr->top, 0, 0, 0))
                alvis__share_node(S, pyr->top, 0, 0, 0, undecided);
        }
        last = S->n;
        for (cy = 0; cy < ky; cy++)
            for (cx = 0; cx < kx; cx++) {
                float s0 = (float)cx / (float)kx, t0 = (float)cy / (float)ky,
                      s1 = (float)(cx + 1) / (float)kx, t1 = (float)(cy + 1) / (float)ky;
                int partial = 0;
                q = cy * kx + cx;
                if (!((undecided >> q) & 1u)) continue;
                if (S->overflow) {
                    v[q] = alvis_coarse__pair_fast(fine, coarse, c, l, s0, t0, s1, t1, eps, pyr, NULL);
                    undecided &= ~(1u << q);
                    continue;
                }
                for (i = first; i < last && !((S->mask[i] >> q) & 1u); i++) {
                }
                if (i == last) continue; /* no candidate: nothing to set up */
                alvis_coarse__pair_setup(&h, &w, fine, coarse, c, l, s0, t0, s1, t1, eps, -1);
                for (; i < last && !partial; i++) {
                    uint32_t ci = S->cell[i];
                    if (!((S->mask[i] >> q) & 1u)) continue;
                    partial = alvis_coarse__walk_cell(&w, (int)(ci % (uint32_t)coarse->res[0]),
                                               (int)(ci / (uint32_t)coarse->res[0] %
                                                     (uint32_t)coarse->res[1]),
                                               (int)(ci / ((uint32_t)coarse->res[0] *
                                                           (uint32_t)coarse->res[1])));
                }
                if (partial) {
                    v[q] = ALVIS_VIS_PARTIAL;
                    undecided &= ~(1u << q);
                }
            }
        ring_n = S->n;
    }
}

/* The light's normal axis (as the fast test builds it) with lo = the lowest projection of its
 * pushed rectangle less the margin: the normal interval's low end for a cell in front */
static void alvis__light_plane(const alvis_voxel_grid *fine, const alvis_light *l, float eps,
                               alvis__plane *dest) {
    double O[3], es[3], et[3], nl[3], e = (double)eps * fine->inv_cell, len;
    int i, k;
    for (k = 0; k < 3; k++) { /* as alvis_coarse__pair_setup and alvis_coarse__fast_push compute them */
        O[k] = ((double)l->origin[k] - (double)fine->origin[k]) * fine->inv_cell;
        es[k] = (double)l->edge_s[k] * fine->inv_cell;
        et[k] = (double)l->edge_t[k] * fine->inv_cell;
        nl[k] = (double)l->normal[k];
    }
    len = fabs(nl[0]) + fabs(nl[1]) + fabs(nl[2]);
    for (k = 0; k < 3; k++) dest->ax[k] = len > 0 ? nl[k] / len : 0.0;
    dest->lo = 1e300;
    dest->hi = -1e300;
    for (i = 0; i < (l->two_sided ? 8 : 4); i++) {
        double side = i < 4 ? e : -e, p[3], q;
        for (k = 0; k < 3; k++)
            p[k] = O[k] + (double)(i & 1) * es[k] + (double)((i >> 1) & 1) * et[k] + side * nl[k];
        q = alvis__dot(dest->ax, p);
        if (q < dest->lo) dest->lo = q;
    }
    dest->lo -= ALVIS__FAST_MARGIN;
}


static void alvis__class_set(uint32_t *classes, size_t pair, unsigned v) {
    uint32_t sh = (uint32_t)((pair & 15) * 2);
    classes[pair >> 4] = (classes[pair >> 4] & ~(3u << sh)) | ((uint32_t)v << sh);
}

alvis_status alvis_coarse_classify_range(const alvis_voxel_grid *fine,
                                         const alvis_coarse_grid *coarse,
                                         const alvis_light *lights, uint32_t light_count,
                                         int kx, int ky, float eps, const uint8_t *cell_mask,
                                         size_t cell_begin, size_t cell_end, uint32_t *classes,
                                         size_t class_words, size_t *unoccluded) {
    uint8_t bits[ALVIS__PYR_BYTES], fbits[ALVIS__PYR_BYTES];
    alvis__pyr pyr, front;
    alvis__plane behind;
    alvis__share S;
    unsigned v[ALVIS__SHARE_K * ALVIS__SHARE_K];
    uint32_t clusters, li;
    size_t c, nu = 0;
    int share = kx <= ALVIS__SHARE_K && ky <= ALVIS__SHARE_K && kx * ky <= 32;
    if (unoccluded) *unoccluded = 0;
    if (kx < 1 || ky < 1 || !isfinite(eps) || eps < 0.0f || !coarse->flags || !fine->words ||
        cell_begin > cell_end || cell_end > coarse->cell_count)
        return ALVIS_E_ARGUMENT;
    clusters = light_count * (uint32_t)kx * (uint32_t)ky;
    if (!classes || class_words < alvis_vis_class_words(coarse->cell_count, clusters))
        return ALVIS_E_CAPACITY;
    if (cell_begin == cell_end) return ALVIS_OK;
    alvis_coarse__pyr_build(coarse, bits, sizeof bits, NULL, &pyr);
    for (li = 0; li < light_count; li++) {
        int one = share && !lights[li].two_sided;
        if (one) {
            alvis__light_plane(fine, &lights[li], eps, &behind);
            alvis_coarse__pyr_build(coarse, fbits, sizeof fbits, &behind, &front);
        }
        for (c = cell_begin; c < cell_end; c++) {
            int masked = !cell_mask || cell_mask[c], cx, cy;
            if (masked && share)
                alvis__classify_light(fine, coarse, c, &lights[li], kx, ky, eps, &pyr,
                                      one ? &front : NULL, &behind, &S, v);
            for (cy = 0; cy < ky; cy++)
                for (cx = 0; cx < kx; cx++) {
                    uint32_t k = li * (uint32_t)(kx * ky) + (uint32_t)(cy * kx + cx);
                    unsigned q = ALVIS_VIS_PARTIAL;
                    if (masked && share)
                        q = v[cy * kx + cx];
                    else if (masked)
                        q = alvis_coarse__pair_fast(fine, coarse, c, &lights[li], (float)cx / (float)kx,
                                             (float)cy / (float)ky, (float)(cx + 1) / (float)kx,
                                             (float)(cy + 1) / (float)ky, eps, &pyr, NULL);
                    if (q == ALVIS_VIS_UNOCCLUDED) nu++;
                    alvis__class_set(classes, c * clusters + k, q);
                }
        }
    }
    if (unoccluded) *unoccluded = nu;
    return ALVIS_OK;
}

alvis_status alvis_coarse_classify(const alvis_voxel_grid *fine, const alvis_coarse_grid *coarse,
                                   const alvis_light *lights, uint32_t light_count, int kx,
                                   int ky, float eps, const uint8_t *cell_mask,
                                   uint32_t *classes, size_t class_words, size_t *unoccluded) {
    return alvis_coarse_classify_range(fine, coarse, lights, light_count, kx, ky, eps, cell_mask,
                                       0, coarse->cell_count, classes, class_words, unoccluded);
}

