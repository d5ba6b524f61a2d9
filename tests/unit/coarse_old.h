/* The coarse classification as it was before the hierarchical descent (core/coarse.c at
 * f989f5a: stage A block rejection over a flat loop of blocks of 4^3 coarse cells across the
 * hull's bounding box), kept verbatim with its names prefixed old__ so the unit test and the
 * bench can compare the new classes with the old ones bit for bit and time both in one
 * process. Include once per program, after alvis_voxel.h, math.h and string.h. */
#ifndef ALVIS_TESTS_COARSE_OLD_H
#define ALVIS_TESTS_COARSE_OLD_H

#define OLD__HULL_MAX_AXES 192
#define OLD__HULL_SLACK 1e-3 /* fine voxel units the tested boxes grow by */
static void old__cross(const double a[3], const double b[3], double d[3]) {
    d[0] = a[1] * b[2] - a[2] * b[1];
    d[1] = a[2] * b[0] - a[0] * b[2];
    d[2] = a[0] * b[1] - a[1] * b[0];
}

/* ---- fast pair test: the reference's axes and predicate, evaluated lazily ----
 * The same axis set as old__hull_build (so a cell or voxel is only ever rejected by an
 * axis the reference tests too), in two stages: A (world axes, light normal, rect edge x
 * (rect corner - box centre)) is built per pair; B (the rest) one axis at a time, only while
 * a candidate survives every axis built so far. Every interval is widened by
 * OLD__FAST_MARGIN, far above the double rounding of coordinates <= 2^10 fine units, so a
 * rejection here implies the reference's: never UNOCCLUDED where the reference is PARTIAL.
 * Candidates come from an occupancy bitmap of blocks of coarse cells (a block is rejected as
 * a whole by stage A), and a voxel whose centre lies on a segment from the box centre to the
 * pushed rectangle is inside the hull (PARTIAL without the B axes). */

#define OLD__FAST_MARGIN 1e-7
#define OLD__BLOCK_BYTES 8192 /* stack bitmap of classify_range: 65536 blocks */
#define OLD__BLOCK_CELL_WORDS 2048 /* stack per-block cell masks (4^3 cells: 2^17 cells) */

typedef struct old__fast {
    double ax[OLD__HULL_MAX_AXES][3];
    double lo[OLD__HULL_MAX_AXES], hi[OLD__HULL_MAX_AXES];
    int na, n, gen, ngen, last; /* stage A axes, axes built, next / number of B generators,
                                 * the last separating axis */
    double rp[8][3], bcorner[8][3], bc[3], half, es[3], et[3], nl[3];
    int nr;
    double O[3], e, g11, g12, g22, det, s0, s1, t0, t1; /* the inside test */
    uint32_t tests;
} old__fast;

typedef struct old__blocks {
    const uint8_t *bits; /* bit (bz * res[1] + by) * res[0] + bx: block has an ANY cell */
    const uint64_t *cells; /* NULL, or (b == 4) per block bit (z * 4 + y) * 4 + x: ANY cell */
    int b, res[3];       /* coarse cells per block per axis, blocks per axis */
} old__blocks;

static double old__dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* skip: rect corners i with (i & skip) != 0 are not projected (1 for axes normal to es, 2
 * for axes normal to et: those corners project within rounding onto a projected one, far
 * inside the margin) */
static void old__fast_push(old__fast *h, const double a[3], int skip) {
    double len = fabs(a[0]) + fabs(a[1]) + fabs(a[2]), *u, pc, r, lo, hi;
    int k, i;
    if (!(len > 1e-12) || h->n >= OLD__HULL_MAX_AXES) return; /* the reference's skip */
    u = h->ax[h->n];
    for (k = 0; k < 3; k++) u[k] = a[k] / len;
    pc = old__dot(u, h->bc);
    r = h->half * (fabs(u[0]) + fabs(u[1]) + fabs(u[2]));
    lo = pc - r;
    hi = pc + r;
    for (i = 0; i < h->nr; i++) {
        double p;
        if (i & skip) continue;
        p = old__dot(u, h->rp[i]);
        if (p < lo) lo = p;
        if (p > hi) hi = p;
    }
    h->lo[h->n] = lo - OLD__FAST_MARGIN;
    h->hi[h->n] = hi + OLD__FAST_MARGIN;
    h->n++;
}

static const double old__W[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

/* Corner i of the pushed rectangle(s) (s0t0, s1t0, s0t1, s1t1, then the back side) lies on
 * one edge along es (rows i = 0, 2, 4, 6 cover them all) and one along et (0, 1, 4, 5): the
 * reference's rect edge x (corner - point) axes repeat for the two corners of an edge, so one
 * corner per edge gives the same axis set. */
static int old__edge_corner(int dir_t, int q) {
    static const int S[4] = {0, 2, 4, 6}, T[4] = {0, 1, 4, 5};
    return dir_t ? T[q] : S[q];
}

/* Builds B axes until one more exists or the generators are exhausted. Generators, per edge
 * (nr / 2 along each direction): edge x (corner - box corner j) for the 8 corners, edge x
 * (corner - box centre); then world axis x (rect corner - box centre), world axis x edge. */
static void old__fast_next(old__fast *h) {
    int before = h->n, ne = h->nr, n1 = ne * 9, n2 = n1 + h->nr * 3;
    while (h->gen < h->ngen && h->n == before) {
        int g = h->gen++, k;
        double d[3], ax[3];
        if (g < n1) {
            int e = g / 9, j = (g % 9 + 8) % 9, dir_t = e & 1, i = old__edge_corner(dir_t, e >> 1);
            for (k = 0; k < 3; k++) d[k] = h->rp[i][k] - (j < 8 ? h->bcorner[j][k] : h->bc[k]);
            old__cross(dir_t ? h->et : h->es, d, ax);
            old__fast_push(h, ax, dir_t ? 2 : 1);
            continue;
        } else if (g < n2) {
            int i = (g - n1) / 3, j = (g - n1) % 3;
            for (k = 0; k < 3; k++) d[k] = h->rp[i][k] - h->bc[k];
            old__cross(old__W[j], d, ax);
        } else {
            old__cross(old__W[(g - n2) / 2], ((g - n2) & 1) ? h->et : h->es, ax);
        }
        old__fast_push(h, ax, 0);
    }
}

/* 1 if a built axis separates the cube [c - hc, c + hc] (grown by slack). The last
 * separating axis is tried first: neighbouring candidates tend to share it. */
static int old__fast_sep(old__fast *h, const double c[3], double hc) {
    double r = hc + OLD__HULL_SLACK, p;
    int i, j = h->last;
    p = old__dot(h->ax[j], c);
    if (p - r > h->hi[j] || p + r < h->lo[j]) return 1;
    for (i = 0; i < h->n; i++) {
        p = old__dot(h->ax[i], c);
        if (p - r > h->hi[i] || p + r < h->lo[i]) {
            h->last = i;
            return 1;
        }
    }
    return 0;
}

/* 1 if no axis of the whole set separates the cube (call after old__fast_sep said 0):
 * builds the missing B axes one at a time, stopping at the first that separates */
static int old__fast_touches(old__fast *h, const double c[3], double hc) {
    double r = hc + OLD__HULL_SLACK;
    while (h->gen < h->ngen) {
        int i = h->n;
        double p;
        old__fast_next(h);
        if (i == h->n) break;
        p = old__dot(h->ax[i], c);
        if (p - r > h->hi[i] || p + r < h->lo[i]) {
            h->last = i;
            return 0;
        }
    }
    return 1;
}

/* 1 if v lies on a segment from the box centre to a point well inside a pushed rectangle
 * (so inside the hull; a voxel or cell centred there touches it under any axis set) */
static int old__fast_inside(const old__fast *h, const double v[3]) {
    const double d = 1e-6;
    double dv[3], ob[3], dn, side;
    int k;
    if (!(h->det > 0)) return 0;
    for (k = 0; k < 3; k++) {
        dv[k] = v[k] - h->bc[k];
        ob[k] = h->O[k] - h->bc[k];
    }
    dn = old__dot(h->nl, dv);
    for (side = 1.0; side >= -1.0; side -= 2.0) {
        double hgt = old__dot(h->nl, ob) + side * h->e, lam, w[3], ws, wt, s, t;
        if (side < 0 && h->nr != 8) break;
        if (!(dn * hgt > 0) || fabs(dn) > fabs(hgt)) continue;
        lam = hgt / dn;
        for (k = 0; k < 3; k++) w[k] = h->bc[k] + lam * dv[k] - h->O[k] - side * h->e * h->nl[k];
        ws = old__dot(w, h->es);
        wt = old__dot(w, h->et);
        s = (h->g22 * ws - h->g12 * wt) / h->det;
        t = (h->g11 * wt - h->g12 * ws) / h->det;
        if (s >= h->s0 + d && s <= h->s1 - d && t >= h->t0 + d && t <= h->t1 - d) return 1;
    }
    return 0;
}

/* 1 (PARTIAL) if a set fine voxel of coarse cell (X, Y, Z), flags fl, touches the hull. The
 * caller skips empty cells and C's near block. */
static int old__fast_cell(old__fast *h, const alvis_voxel_grid *fine, int f, int X, int Y,
                            int Z, unsigned fl) {
    double cc[3];
    int x, y, z, x1, y1, z0 = Z * f;
    size_t wz = (size_t)(z0 >> 5);
    cc[0] = ((double)X + 0.5) * f;
    cc[1] = ((double)Y + 0.5) * f;
    cc[2] = ((double)Z + 0.5) * f;
    h->tests++;
    if (old__fast_sep(h, cc, 0.5 * f)) return 0;
    if ((fl & ALVIS_COARSE_ALL) && old__fast_inside(h, cc)) return 1;
    if (!old__fast_touches(h, cc, 0.5 * f)) return 0;
    if (fl & ALVIS_COARSE_ALL) return 1;
    x1 = X * f + f < fine->res[0] ? X * f + f : fine->res[0];
    y1 = Y * f + f < fine->res[1] ? Y * f + f : fine->res[1];
    for (y = Y * f; y < y1; y++)
        for (x = X * f; x < x1; x++) {
            uint32_t w = fine->words[(wz * (size_t)fine->res[1] + (size_t)y) *
                                         (size_t)fine->res[0] + (size_t)x] >>
                         (unsigned)(z0 & 31);
            for (z = z0; w && z < z0 + f; z++, w >>= 1) {
                double vc[3];
                if (!(w & 1u)) continue;
                vc[0] = x + 0.5;
                vc[1] = y + 0.5;
                vc[2] = z + 0.5;
                h->tests++;
                if (old__fast_sep(h, vc, 0.5)) continue;
                if (old__fast_inside(h, vc) || old__fast_touches(h, vc, 0.5)) return 1;
            }
        }
    return 0;
}

static int old__near(const int C[3], int X, int Y, int Z) {
    return X >= C[0] - 1 && X <= C[0] + 1 && Y >= C[1] - 1 && Y <= C[1] + 1 && Z >= C[2] - 1 &&
           Z <= C[2] + 1;
}

/* 1 (PARTIAL) if a set fine voxel of a cell in [lo, hi] outside C's near block touches */
static int old__fast_cells(old__fast *h, const alvis_voxel_grid *fine,
                             const alvis_coarse_grid *coarse, const int C[3], const int lo[3],
                             const int hi[3]) {
    int X, Y, Z;
    for (Z = lo[2]; Z <= hi[2]; Z++)
        for (Y = lo[1]; Y <= hi[1]; Y++)
            for (X = lo[0]; X <= hi[0]; X++) {
                uint8_t fl = coarse->flags[((size_t)Z * (size_t)coarse->res[1] + (size_t)Y) *
                                               (size_t)coarse->res[0] + (size_t)X];
                if (!(fl & ALVIS_COARSE_ANY) || old__near(C, X, Y, Z)) continue;
                if (old__fast_cell(h, fine, coarse->factor, X, Y, Z, fl)) return 1;
            }
    return 0;
}

/* index of the lowest set bit of m != 0 (de Bruijn multiply) */
static int old__low_bit(uint64_t m) {
    static const unsigned char T[64] = {
        0,  1,  48, 2,  57, 49, 28, 3,  61, 58, 50, 42, 38, 29, 17, 4,  62, 55, 59, 36, 53, 51,
        43, 22, 45, 39, 33, 30, 24, 18, 12, 5,  63, 47, 56, 27, 60, 41, 37, 16, 54, 35, 52, 21,
        44, 32, 23, 11, 46, 26, 40, 15, 34, 20, 31, 10, 25, 14, 19, 9,  13, 8,  7,  6};
    return T[((m & (~m + 1u)) * UINT64_C(0x03f79d71b4cb0a89)) >> 58];
}

static unsigned old__pair_fast(const alvis_voxel_grid *fine, const alvis_coarse_grid *coarse,
                                 size_t c, const alvis_light *l, float s0, float t0, float s1,
                                 float t1, float eps, const old__blocks *blocks,
                                 uint32_t *tests) {
    old__fast h;
    double ss[2], tt[2], bmin[3], bmax[3], d[3], ax[3];
    int f = coarse->factor, C[3], lo[3], hi[3], k, i, partial = 0;
    C[0] = (int)(c % (size_t)coarse->res[0]);
    C[1] = (int)(c / (size_t)coarse->res[0] % (size_t)coarse->res[1]);
    C[2] = (int)(c / ((size_t)coarse->res[0] * (size_t)coarse->res[1]));
    h.e = (double)eps * fine->inv_cell;
    for (k = 0; k < 3; k++) {
        h.O[k] = ((double)l->origin[k] - (double)fine->origin[k]) * fine->inv_cell;
        h.es[k] = (double)l->edge_s[k] * fine->inv_cell;
        h.et[k] = (double)l->edge_t[k] * fine->inv_cell;
        h.nl[k] = (double)l->normal[k];
        h.bc[k] = ((double)C[k] + 0.5) * f;
    }
    h.half = 0.5 * f;
    for (i = 0; i < 8; i++)
        for (k = 0; k < 3; k++) h.bcorner[i][k] = (double)((C[k] + ((i >> k) & 1)) * f);
    ss[0] = s0; ss[1] = s1; tt[0] = t0; tt[1] = t1;
    h.nr = l->two_sided ? 8 : 4;
    for (i = 0; i < h.nr; i++) {
        double side = i < 4 ? h.e : -h.e;
        for (k = 0; k < 3; k++)
            h.rp[i][k] = h.O[k] + ss[i & 1] * h.es[k] + tt[(i >> 1) & 1] * h.et[k] + side * h.nl[k];
    }
    h.s0 = s0; h.s1 = s1; h.t0 = t0; h.t1 = t1;
    h.g11 = old__dot(h.es, h.es);
    h.g12 = old__dot(h.es, h.et);
    h.g22 = old__dot(h.et, h.et);
    h.det = h.g11 * h.g22 - h.g12 * h.g12;
    h.n = 0;
    h.tests = 0;
    for (k = 0; k < 3; k++) old__fast_push(&h, old__W[k], 0);
    old__fast_push(&h, h.nl, 0);
    /* stage A: per rect edge the plane through it and the box corner farthest out along
     * the edge x (corner - box centre) axis, oriented away from the rectangle: a face of the
     * hull when the box is small against its distance (any choice is one of the reference's
     * axes) */
    for (i = 0; i < h.nr; i++) {
        int dir_t = i & 1, q = i >> 1, r = old__edge_corner(dir_t, q), j = 0;
        double out[3], sgn;
        const double *dir = dir_t ? h.et : h.es, *across = dir_t ? h.es : h.et;
        for (k = 0; k < 3; k++) d[k] = h.rp[r][k] - h.bc[k];
        old__cross(dir, d, out);
        /* the rectangle spans from this edge towards +-across: out points the other way */
        sgn = old__dot(out, across) * ((r & (dir_t ? 1 : 2)) ? -1.0 : 1.0);
        for (k = 0; k < 3; k++)
            if ((sgn > 0 ? -out[k] : out[k]) > 0) j |= 1 << k;
        for (k = 0; k < 3; k++) d[k] = h.rp[r][k] - h.bcorner[j][k];
        old__cross(dir, d, ax);
        old__fast_push(&h, ax, dir_t ? 2 : 1);
    }
    h.na = h.n;
    h.last = 0;
    h.gen = 0;
    h.ngen = h.nr * 9 + h.nr * 3 + 6;
    /* the reference's cell range (its hull's bounding box), a margin wider */
    for (k = 0; k < 3; k++) {
        bmin[k] = C[k] * f;
        bmax[k] = (C[k] + 1) * f;
        for (i = 0; i < h.nr; i++) {
            if (h.rp[i][k] < bmin[k]) bmin[k] = h.rp[i][k];
            if (h.rp[i][k] > bmax[k]) bmax[k] = h.rp[i][k];
        }
        lo[k] = (int)floor((bmin[k] - OLD__HULL_SLACK - OLD__FAST_MARGIN) / f);
        hi[k] = (int)floor((bmax[k] + OLD__HULL_SLACK + OLD__FAST_MARGIN) / f);
        if (lo[k] < 0) lo[k] = 0;
        if (hi[k] > coarse->res[k] - 1) hi[k] = coarse->res[k] - 1;
    }
    {
        if (!blocks) {
            partial = old__fast_cells(&h, fine, coarse, C, lo, hi);
        } else {
            int B = blocks->b, bl[3], bh[3], bx, by, bz;
            for (k = 0; k < 3; k++) {
                bl[k] = lo[k] / B;
                bh[k] = hi[k] < lo[k] ? bl[k] - 1 : hi[k] / B;
            }
            for (bz = bl[2]; bz <= bh[2] && !partial; bz++)
                for (by = bl[1]; by <= bh[1] && !partial; by++)
                    for (bx = bl[0]; bx <= bh[0] && !partial; bx++) {
                        size_t bi = ((size_t)bz * (size_t)blocks->res[1] + (size_t)by) *
                                        (size_t)blocks->res[0] + (size_t)bx;
                        double bcen[3];
                        int cl[3], ch[3], b3[3];
                        if (!((blocks->bits[bi >> 3] >> (bi & 7)) & 1u)) continue;
                        b3[0] = bx; b3[1] = by; b3[2] = bz;
                        for (k = 0; k < 3; k++) {
                            bcen[k] = ((double)b3[k] + 0.5) * B * f;
                            cl[k] = b3[k] * B > lo[k] ? b3[k] * B : lo[k];
                            ch[k] = b3[k] * B + B - 1 < hi[k] ? b3[k] * B + B - 1 : hi[k];
                        }
                        h.tests++;
                        if (old__fast_sep(&h, bcen, 0.5 * B * f)) continue;
                        if (!blocks->cells) {
                            partial = old__fast_cells(&h, fine, coarse, C, cl, ch);
                            continue;
                        }
                        {
                            uint64_t m = blocks->cells[bi];
                            while (m && !partial) {
                                int q = old__low_bit(m), X = bx * 4 + (q & 3),
                                    Y = by * 4 + ((q >> 2) & 3), Z = bz * 4 + (q >> 4);
                                m &= m - 1u;
                                if (X < cl[0] || X > ch[0] || Y < cl[1] || Y > ch[1] ||
                                    Z < cl[2] || Z > ch[2] || old__near(C, X, Y, Z))
                                    continue;
                                partial = old__fast_cell(
                                    &h, fine, f, X, Y, Z,
                                    coarse->flags[((size_t)Z * (size_t)coarse->res[1] +
                                                   (size_t)Y) * (size_t)coarse->res[0] +
                                                  (size_t)X]);
                            }
                        }
                    }
        }
    }
    if (tests) *tests += h.tests;
    return partial ? ALVIS_VIS_PARTIAL : ALVIS_VIS_UNOCCLUDED;
}

static void old__blocks_build(const alvis_coarse_grid *c, uint8_t *bits, size_t bytes,
                                uint64_t *cells, size_t cell_words, old__blocks *dest) {
    int b = 4, k, x, y, z;
    size_t n;
    for (;;) {
        n = 1;
        for (k = 0; k < 3; k++) n *= (size_t)((c->res[k] + b - 1) / b);
        if (n <= bytes * 8) break;
        b *= 2;
    }
    for (k = 0; k < 3; k++) dest->res[k] = (c->res[k] + b - 1) / b;
    dest->b = b;
    dest->bits = bits;
    dest->cells = b == 4 && n <= cell_words ? cells : NULL;
    memset(bits, 0, (n + 7) / 8);
    if (dest->cells) memset(cells, 0, n * sizeof *cells);
    for (z = 0; z < c->res[2]; z++)
        for (y = 0; y < c->res[1]; y++)
            for (x = 0; x < c->res[0]; x++)
                if (c->flags[((size_t)z * (size_t)c->res[1] + (size_t)y) * (size_t)c->res[0] +
                             (size_t)x] & ALVIS_COARSE_ANY) {
                    size_t bi = ((size_t)(z / b) * (size_t)dest->res[1] + (size_t)(y / b)) *
                                    (size_t)dest->res[0] + (size_t)(x / b);
                    bits[bi >> 3] = (uint8_t)(bits[bi >> 3] | (1u << (bi & 7)));
                    if (dest->cells)
                        cells[bi] |= UINT64_C(1) << (((z & 3) * 4 + (y & 3)) * 4 + (x & 3));
                }
}

static void old__class_set(uint32_t *classes, size_t pair, unsigned v) {
    uint32_t sh = (uint32_t)((pair & 15) * 2);
    classes[pair >> 4] = (classes[pair >> 4] & ~(3u << sh)) | ((uint32_t)v << sh);
}

static alvis_status old_coarse_classify_range(const alvis_voxel_grid *fine,
                                         const alvis_coarse_grid *coarse,
                                         const alvis_light *lights, uint32_t light_count,
                                         int kx, int ky, float eps, const uint8_t *cell_mask,
                                         size_t cell_begin, size_t cell_end, uint32_t *classes,
                                         size_t class_words, size_t *unoccluded) {
    uint8_t bits[OLD__BLOCK_BYTES];
    uint64_t cells[OLD__BLOCK_CELL_WORDS];
    old__blocks blocks;
    uint32_t clusters, li;
    size_t c, nu = 0;
    if (unoccluded) *unoccluded = 0;
    if (kx < 1 || ky < 1 || !isfinite(eps) || eps < 0.0f || !coarse->flags || !fine->words ||
        cell_begin > cell_end || cell_end > coarse->cell_count)
        return ALVIS_E_ARGUMENT;
    clusters = light_count * (uint32_t)kx * (uint32_t)ky;
    if (!classes || class_words < alvis_vis_class_words(coarse->cell_count, clusters))
        return ALVIS_E_CAPACITY;
    if (cell_begin == cell_end) return ALVIS_OK;
    old__blocks_build(coarse, bits, sizeof bits, cells, OLD__BLOCK_CELL_WORDS, &blocks);
    for (c = cell_begin; c < cell_end; c++) {
        int masked = !cell_mask || cell_mask[c];
        for (li = 0; li < light_count; li++) {
            int cx, cy;
            for (cy = 0; cy < ky; cy++)
                for (cx = 0; cx < kx; cx++) {
                    uint32_t k = li * (uint32_t)(kx * ky) + (uint32_t)(cy * kx + cx);
                    unsigned v = ALVIS_VIS_PARTIAL;
                    if (masked)
                        v = old__pair_fast(fine, coarse, c, &lights[li], (float)cx / (float)kx,
                                             (float)cy / (float)ky, (float)(cx + 1) / (float)kx,
                                             (float)(cy + 1) / (float)ky, eps, &blocks, NULL);
                    if (v == ALVIS_VIS_UNOCCLUDED) nu++;
                    old__class_set(classes, c * clusters + k, v);
                }
        }
    }
    if (unoccluded) *unoccluded = nu;
    return ALVIS_OK;
}

#endif
