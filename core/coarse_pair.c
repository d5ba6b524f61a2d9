/* alvis core: the fast pair test of the coarse classification (alvis_coarse_classify_pair): the
 * reference's axes evaluated lazily, over a descent of an occupancy pyramid of coarse cells.
 * See alvis_voxel.h and core/coarse_internal.h. */
#include "coarse_internal.h"

#include <math.h>
#include <string.h>

/* ---- fast pair test: the reference's axes and predicate, evaluated lazily ----
 * The same axis set as alvis__hull_build (so a cell or voxel is only ever rejected by an
 * axis the reference tests too), in two stages: A (world axes, light normal, rect edge x
 * (rect corner - box centre)) is built per pair; B (the rest) one axis at a time, only while
 * a candidate survives every axis built so far. Every interval is widened by
 * ALVIS__FAST_MARGIN, far above the double rounding of coordinates <= 2^10 fine units, so a
 * rejection here implies the reference's: never UNOCCLUDED where the reference is PARTIAL.
 * A pair is PARTIAL iff some candidate is a witness: an ALL cell, or a set voxel, outside the
 * near block and inside the reference's cell range, that no axis of the whole set separates
 * (a voxel or cell centred on a segment from the box centre to the pushed rectangle, or that a
 * segment from the box to the rectangle passes through, is one without the B axes). That
 * verdict does not depend on the order candidates are visited in, nor on which axes are built
 * when, so everything below only chooses an order and prunes with margins. */


/* skip: rect corners i with (i & skip) != 0 are not projected (1 for axes normal to es, 2
 * for axes normal to et: those corners project within rounding onto a projected one, far
 * inside the margin) */
void alvis_coarse__fast_push(alvis__fast *h, const double a[3], int skip) {
    double len = fabs(a[0]) + fabs(a[1]) + fabs(a[2]), *u, pc, r, lo, hi;
    int k, i;
    if (!(len > 1e-12) || h->n >= ALVIS__HULL_MAX_AXES) return; /* the reference's skip */
    u = h->ax[h->n];
    for (k = 0; k < 3; k++) u[k] = a[k] / len;
    pc = alvis__dot(u, h->bc);
    r = h->half * (fabs(u[0]) + fabs(u[1]) + fabs(u[2]));
    lo = pc - r;
    hi = pc + r;
    for (i = 0; i < h->nr; i++) {
        double p;
        if (i & skip) continue;
        p = alvis__dot(u, h->rp[i]);
        if (p < lo) lo = p;
        if (p > hi) hi = p;
    }
    h->lo[h->n] = lo - ALVIS__FAST_MARGIN;
    h->hi[h->n] = hi + ALVIS__FAST_MARGIN;
    h->n++;
}

static const double alvis__W[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

/* Corner i of the pushed rectangle(s) (s0t0, s1t0, s0t1, s1t1, then the back side) lies on
 * one edge along es (rows i = 0, 2, 4, 6 cover them all) and one along et (0, 1, 4, 5): the
 * reference's rect edge x (corner - point) axes repeat for the two corners of an edge, so one
 * corner per edge gives the same axis set. */
static int alvis__edge_corner(int dir_t, int q) {
    static const int S[4] = {0, 2, 4, 6}, T[4] = {0, 1, 4, 5};
    return dir_t ? T[q] : S[q];
}

/* Builds B axes until one more exists or the generators are exhausted. Generators, per edge
 * (nr / 2 along each direction): edge x (corner - box corner j) for the 8 corners, edge x
 * (corner - box centre) (g < n1); world axis x (rect corner - box centre); world axis x edge.
 * Built in the order n1 .. ngen - 1, then 0 .. n1 - 1: a candidate stage A leaves is almost
 * always separated by a world axis x (corner - centre) if at all (stage A holds the tightest
 * edge x (corner - box corner) of each edge), and the set once built is the same. */
static void alvis__fast_next(alvis__fast *h) {
    int before = h->n, ne = h->nr, n1 = ne * 9, n2 = n1 + h->nr * 3;
    while (h->gen < h->ngen && h->n == before) {
        int q = h->gen++, k, g = q < h->ngen - n1 ? n1 + q : q - (h->ngen - n1);
        double d[3], ax[3];
        if (g < n1) {
            int e = g / 9, j = (g % 9 + 8) % 9, dir_t = e & 1, i = alvis__edge_corner(dir_t, e >> 1);
            for (k = 0; k < 3; k++) d[k] = h->rp[i][k] - (j < 8 ? h->bcorner[j][k] : h->bc[k]);
            alvis__cross(dir_t ? h->et : h->es, d, ax);
            alvis_coarse__fast_push(h, ax, dir_t ? 2 : 1);
            continue;
        } else if (g < n2) {
            int i = (g - n1) / 3, j = (g - n1) % 3;
            for (k = 0; k < 3; k++) d[k] = h->rp[i][k] - h->bc[k];
            alvis__cross(alvis__W[j], d, ax);
        } else {
            alvis__cross(alvis__W[(g - n2) / 2], ((g - n2) & 1) ? h->et : h->es, ax);
        }
        alvis_coarse__fast_push(h, ax, 0);
    }
}

/* 1 if a built axis separates the cube [c - hc, c + hc] (grown by slack). The last
 * separating axis is tried first: neighbouring candidates tend to share it. */
static int alvis__fast_sep(alvis__fast *h, const double c[3], double hc) {
    double r = hc + ALVIS__HULL_SLACK, p;
    int i, j = h->last;
    p = alvis__dot(h->ax[j], c);
    if (p - r > h->hi[j] || p + r < h->lo[j]) return 1;
    for (i = 0; i < h->n; i++) {
        p = alvis__dot(h->ax[i], c);
        if (p - r > h->hi[i] || p + r < h->lo[i]) {
            h->last = i;
            return 1;
        }
    }
    return 0;
}

/* 1 if no axis of the whole set separates the cube (call after alvis__fast_sep said 0):
 * builds the missing B axes one at a time, stopping at the first that separates */
static int alvis__fast_touches(alvis__fast *h, const double c[3], double hc) {
    double r = hc + ALVIS__HULL_SLACK;
    while (h->gen < h->ngen) {
        int i = h->n;
        double p;
        alvis__fast_next(h);
        if (i == h->n) break;
        p = alvis__dot(h->ax[i], c);
        if (p - r > h->hi[i] || p + r < h->lo[i]) {
            h->last = i;
            return 0;
        }
    }
    return 1;
}

/* 1 if v lies on a segment from the box centre to a point well inside a pushed rectangle
 * (so inside the hull; a voxel or cell centred there touches it under any axis set) */
static int alvis__fast_inside(const alvis__fast *h, const double v[3]) {
    const double d = 1e-6;
    double dv[3], ob[3], dn, side;
    int k;
    if (!(h->det > 0)) return 0;
    for (k = 0; k < 3; k++) {
        dv[k] = v[k] - h->bc[k];
        ob[k] = h->O[k] - h->bc[k];
    }
    dn = alvis__dot(h->nl, dv);
    for (side = 1.0; side >= -1.0; side -= 2.0) {
        double hgt = alvis__dot(h->nl, ob) + side * h->e, lam, w[3], ws, wt, s, t;
        if (side < 0 && h->nr != 8) break;
        if (!(dn * hgt > 0) || fabs(dn) > fabs(hgt)) continue;
        lam = hgt / dn;
        for (k = 0; k < 3; k++) w[k] = h->bc[k] + lam * dv[k] - h->O[k] - side * h->e * h->nl[k];
        ws = alvis__dot(w, h->es);
        wt = alvis__dot(w, h->et);
        s = (h->g22 * ws - h->g12 * wt) / h->det;
        t = (h->g11 * wt - h->g12 * ws) / h->det;
        if (s >= h->s0 + d && s <= h->s1 - d && t >= h->t0 + d && t <= h->t1 - d) return 1;
    }
    return 0;
}

/* ---- the descent over the hull: an occupancy pyramid of coarse cells ----
 * Level L >= 1 has one bit per block of 2^L x 2^L x 2^L coarse cells (res_L = ceil(res_{L-1}
 * / 2), res_0 = the coarse res; top: the first level of res 1 x 1 x 1), bit set iff a cell
 * of the block is ANY. Levels below l0 are not stored (read as occupied): l0 is the finest
 * level whose bits and those above fit ALVIS__PYR_BYTES. The descent visits a node only if
 * it is occupied, meets the reference's cell range and no built axis separates its cube with
 * ALVIS__NODE_MARGIN to spare; it carries per level the axes whose slab boundary the node's
 * projection reaches (the others cannot separate anything inside it: skipped below). Children
 * go nearest C first (their octant order from C's side), so a PARTIAL pair usually exits
 * on its first few cells. Every rejection of a node, and every skip of an axis, implies the
 * flat loop's rejection of each cell and voxel inside by the very test it uses (the margin is
 * far above the double rounding of projections of coordinates <= 2^12 fine units), and the
 * cells themselves get the flat loop's tests, so the classes are the flat loop's bit for bit
 * (tests/unit/test_coarse.c checks it against a copy of that loop). */


/* Level layout over the coarse grid; returns the bits the levels [l0, top] need (l0 chosen as
 * the finest level that fits `bytes`; bytes 0: nothing stored). */
static size_t alvis__pyr_layout(const alvis_coarse_grid *c, size_t bytes, alvis__pyr *p) {
    int L, k;
    size_t total = 0;
    for (k = 0; k < 3; k++) p->res[0][k] = c->res[k];
    for (L = 0; L + 1 < ALVIS__PYR_LEVELS &&
                (p->res[L][0] > 1 || p->res[L][1] > 1 || p->res[L][2] > 1);
         L++)
        for (k = 0; k < 3; k++) p->res[L + 1][k] = (p->res[L][k] + 1) / 2;
    p->top = L;
    p->bits = NULL;
    p->l0 = p->top + 1;
    for (L = p->top; L >= 1; L--) {
        size_t n = (size_t)p->res[L][0] * (size_t)p->res[L][1] * (size_t)p->res[L][2];
        if ((total + n + 7) / 8 > bytes) break;
        total += n;
        p->l0 = L;
    }
    /* offsets from l0 up */
    total = 0;
    for (L = p->l0; L <= p->top; L++) {
        p->off[L] = total;
        total += (size_t)p->res[L][0] * (size_t)p->res[L][1] * (size_t)p->res[L][2];
    }
    return total;
}

/* behind: NULL, or a plane: cells its axis separates below lo (with ALVIS__NODE_MARGIN to
 * spare) read as empty */
void alvis_coarse__pyr_build(const alvis_coarse_grid *c, uint8_t *bits, size_t bytes,
                             const alvis__plane *behind, alvis__pyr *p) {
    size_t n = alvis__pyr_layout(c, bytes, p), i;
    int L, x, y, z, s, f = c->factor;
    if (p->l0 > p->top) return;
    memset(bits, 0, (n + 7) / 8);
    s = p->l0;
    for (z = 0; z < c->res[2]; z++)
        for (y = 0; y < c->res[1]; y++)
            for (x = 0; x < c->res[0]; x++)
                if (c->flags[((size_t)z * (size_t)c->res[1] + (size_t)y) * (size_t)c->res[0] +
                             (size_t)x] & ALVIS_COARSE_ANY) {
                    if (behind) {
                        double cc[3];
                        cc[0] = ((double)x + 0.5) * f;
                        cc[1] = ((double)y + 0.5) * f;
                        cc[2] = ((double)z + 0.5) * f;
                        if (alvis__dot(behind->ax, cc) + (0.5 * f + ALVIS__HULL_SLACK) <
                            behind->lo - ALVIS__NODE_MARGIN)
                            continue;
                    }
                    i = alvis__pyr_index(p, s, x >> s, y >> s, z >> s);
                    bits[i >> 3] = (uint8_t)(bits[i >> 3] | (1u << (i & 7)));
                }
    for (L = p->l0; L < p->top; L++)
        for (z = 0; z < p->res[L][2]; z++)
            for (y = 0; y < p->res[L][1]; y++)
                for (x = 0; x < p->res[L][0]; x++) {
                    size_t j = alvis__pyr_index(p, L, x, y, z);
                    if (!((bits[j >> 3] >> (j & 7)) & 1u)) continue;
                    i = alvis__pyr_index(p, L + 1, x >> 1, y >> 1, z >> 1);
                    bits[i >> 3] = (uint8_t)(bits[i >> 3] | (1u << (i & 7)));
                }
    p->bits = bits;
}

/* 1 if the segment [a, b] meets the cube [c - hc, c + hc] shrunk by 1e-6 (slab test): the
 * cube then meets the segment with room far above the rounding */
static int alvis__seg_cube(const double a[3], const double b[3], const double c[3], double hc) {
    double t0 = 0.0, t1 = 1.0, hs = hc - 1e-6;
    int k;
    for (k = 0; k < 3; k++) {
        double d = b[k] - a[k], lo = c[k] - hs - a[k], hi = c[k] + hs - a[k], ta, tb;
        if (d == 0.0) {
            if (lo > 0.0 || hi < 0.0) return 0;
            continue;
        }
        ta = lo / d;
        tb = hi / d;
        if (ta > tb) {
            double q = ta;
            ta = tb;
            tb = q;
        }
        if (ta > t0) t0 = ta;
        if (tb < t1) t1 = tb;
        if (t0 > t1) return 0;
    }
    return 1;
}

/* 1 if the cube [c - hc, c + hc] certainly meets the hull: a segment from the point of box(C)
 * nearest c to the middle or a corner of a pushed rectangle passes through it. Such a cube
 * meets the hull itself, so no axis separates it (each axis's interval holds the hull's
 * projection): the full set's verdict without building it. */
static int alvis__fast_certain(const alvis__fast *h, const double c[3], double hc) {
    double a[3], b[3];
    int k, i, side;
    for (k = 0; k < 3; k++) {
        double lo = h->bc[k] - h->half, hi = h->bc[k] + h->half;
        a[k] = c[k] < lo ? lo : (c[k] > hi ? hi : c[k]);
    }
    for (side = 0; side < (h->nr == 8 ? 2 : 1); side++) {
        double e = side ? -h->e : h->e;
        for (i = 0; i < 5; i++) {
            double s = i == 4 ? 0.5 * (h->s0 + h->s1) : ((i & 1) ? h->s1 : h->s0),
                   t = i == 4 ? 0.5 * (h->t0 + h->t1) : ((i & 2) ? h->t1 : h->t0);
            for (k = 0; k < 3; k++) b[k] = h->O[k] + s * h->es[k] + t * h->et[k] + e * h->nl[k];
            if (alvis__seg_cube(a, b, c, hc)) return 1;
        }
    }
    return 0;
}

/* 1 (PARTIAL) if coarse cell (X, Y, Z) is a witness: ANY, inside the range, outside C's near
 * block, not separated (the flat loop's alvis__fast_cell, with the axes the parent proved
 * unable to separate skipped) */
/* 1 if a stage A axis separates the node's cube from the hull with ALVIS__NODE_MARGIN to spare
 * (the last one that did is tried first: neighbouring nodes tend to share it) */
static int alvis__node_sep(alvis__fast *h, const double c[3], double hc) {
    double r = hc + ALVIS__HULL_SLACK, p;
    int i, j = h->last;
    p = alvis__dot(h->ax[j], c);
    if (p - r > h->hi[j] + ALVIS__NODE_MARGIN || p + r < h->lo[j] - ALVIS__NODE_MARGIN) return 1;
    for (i = 0; i < h->na; i++) {
        p = alvis__dot(h->ax[i], c);
        if (p - r > h->hi[i] + ALVIS__NODE_MARGIN || p + r < h->lo[i] - ALVIS__NODE_MARGIN) {
            h->last = i;
            return 1;
        }
    }
    return 0;
}

int alvis_coarse__walk_cell(const alvis__walk *w, int X, int Y, int Z) {
    alvis__fast *h = w->h;
    const alvis_voxel_grid *fine = w->fine;
    unsigned fl;
    double cc[3];
    int f = w->f, x, y, z, x1, y1, z0 = Z * f;
    size_t wz = (size_t)(z0 >> 5);
    if (X < w->lo[0] || X > w->hi[0] || Y < w->lo[1] || Y > w->hi[1] || Z < w->lo[2] ||
        Z > w->hi[2] || alvis__near(w->C, X, Y, Z))
        return 0;
    fl = w->coarse->flags[((size_t)Z * (size_t)w->coarse->res[1] + (size_t)Y) *
                              (size_t)w->coarse->res[0] + (size_t)X];
    if (!(fl & ALVIS_COARSE_ANY)) return 0;
    cc[0] = ((double)X + 0.5) * f;
    cc[1] = ((double)Y + 0.5) * f;
    cc[2] = ((double)Z + 0.5) * f;
    h->tests++;
    if (fl & ALVIS_COARSE_ALL) {
        if (alvis__fast_sep(h, cc, 0.5 * f)) return 0;
        return alvis__fast_inside(h, cc) || alvis__fast_certain(h, cc, 0.5 * f) ||
               alvis__fast_touches(h, cc, 0.5 * f);
    }
    /* a cell with empty voxels is a witness iff no axis separates it and one of its set
     * voxels: the voxels first (a voxel no axis separates lies in a cell no axis separates,
     * but for a tie within rounding), then the cell once, for the voxel found */
    if (alvis__fast_sep(h, cc, 0.5 * f)) return 0; /* the axes built so far, as the old loop */
    x1 = X * f + f < fine->res[0] ? X * f + f : fine->res[0];
    y1 = Y * f + f < fine->res[1] ? Y * f + f : fine->res[1];
    for (y = Y * f; y < y1; y++)
        for (x = X * f; x < x1; x++) {
            uint32_t wd = fine->words[(wz * (size_t)fine->res[1] + (size_t)y) *
                                          (size_t)fine->res[0] + (size_t)x] >>
                          (unsigned)(z0 & 31);
            for (z = z0; wd && z < z0 + f; z++, wd >>= 1) {
                double vc[3];
                if (!(wd & 1u)) continue;
                vc[0] = x + 0.5;
                vc[1] = y + 0.5;
                vc[2] = z + 0.5;
                h->tests++;
                if (alvis__fast_sep(h, vc, 0.5)) continue;
                if (alvis__fast_inside(h, vc) || alvis__fast_certain(h, vc, 0.5) ||
                    alvis__fast_touches(h, vc, 0.5))
                    return !alvis__fast_sep(h, cc, 0.5 * f) &&
                           alvis__fast_touches(h, cc, 0.5 * f);
            }
        }
    return 0;
}

/* 1 (PARTIAL) if a witness lies in node (x, y, z) of level L >= 1 (occupied, in range) */
static int alvis__walk_node(const alvis__walk *w, int L, int x, int y, int z) {
    double c[3], half = (double)(1 << (L - 1)) * w->f;
    int o, j, near = 0, k, n3[3];
    n3[0] = x; n3[1] = y; n3[2] = z;
    for (k = 0; k < 3; k++) {
        c[k] = ((double)n3[k] + 0.5) * (double)(1 << L) * w->f;
        if (w->C[k] >= (2 * n3[k] + 1) << (L - 1)) near |= 1 << k;
    }
    w->h->tests++;
    if (alvis__node_sep(w->h, c, half)) return 0;
    for (j = 0; j < 8; j++) {
        int ch[3], ok = 1;
        o = near ^ j;
        for (k = 0; k < 3; k++) {
            ch[k] = 2 * n3[k] + ((o >> k) & 1);
            /* child's cells [ch << (L-1), (ch + 1) << (L-1)) against the range */
            if (ch[k] >= w->pyr->res[L - 1][k] || (ch[k] << (L - 1)) > w->hi[k] ||
                ((ch[k] + 1) << (L - 1)) - 1 < w->lo[k])
                ok = 0;
        }
        if (!ok) continue;
        if (L == 1) {
            if (alvis_coarse__walk_cell(w, ch[0], ch[1], ch[2])) return 1;
        } else if (alvis__pyr_occupied(w->pyr, L - 1, ch[0], ch[1], ch[2]) &&
                   alvis__walk_node(w, L - 1, ch[0], ch[1], ch[2])) {
            return 1;
        }
    }
    return 0;
}

/* The fast test's state for one pair: cell c, rectangle [s0,s1] x [t0,t1] of light l; stage A
 * axes built, the reference's cell range (its hull's bounding box, a margin wider) in w */
void alvis_coarse__pair_setup(alvis__fast *h, alvis__walk *w, const alvis_voxel_grid *fine,
                              const alvis_coarse_grid *coarse, size_t c, const alvis_light *l,
                              float s0, float t0, float s1, float t1, float eps, int only) {
    double ss[2], tt[2], bmin[3], bmax[3], d[3], ax[3];
    int f = coarse->factor, k, i;
    int *C = w->C, *lo = w->lo, *hi = w->hi;
    C[0] = (int)(c % (size_t)coarse->res[0]);
    C[1] = (int)(c / (size_t)coarse->res[0] % (size_t)coarse->res[1]);
    C[2] = (int)(c / ((size_t)coarse->res[0] * (size_t)coarse->res[1]));
    h->e = (double)eps * fine->inv_cell;
    for (k = 0; k < 3; k++) {
        h->O[k] = ((double)l->origin[k] - (double)fine->origin[k]) * fine->inv_cell;
        h->es[k] = (double)l->edge_s[k] * fine->inv_cell;
        h->et[k] = (double)l->edge_t[k] * fine->inv_cell;
        h->nl[k] = (double)l->normal[k];
        h->bc[k] = ((double)C[k] + 0.5) * f;
    }
    h->half = 0.5 * f;
    for (i = 0; i < 8; i++)
        for (k = 0; k < 3; k++) h->bcorner[i][k] = (double)((C[k] + ((i >> k) & 1)) * f);
    ss[0] = s0; ss[1] = s1; tt[0] = t0; tt[1] = t1;
    h->nr = l->two_sided ? 8 : 4;
    for (i = 0; i < h->nr; i++) {
        double side = i < 4 ? h->e : -h->e;
        for (k = 0; k < 3; k++)
            h->rp[i][k] = h->O[k] + ss[i & 1] * h->es[k] + tt[(i >> 1) & 1] * h->et[k] + side * h->nl[k];
    }
    h->s0 = s0; h->s1 = s1; h->t0 = t0; h->t1 = t1;
    h->g11 = alvis__dot(h->es, h->es);
    h->g12 = alvis__dot(h->es, h->et);
    h->g22 = alvis__dot(h->et, h->et);
    h->det = h->g11 * h->g22 - h->g12 * h->g12;
    h->n = 0;
    h->tests = 0;
    if (only < 0) {
        for (k = 0; k < 3; k++) alvis_coarse__fast_push(h, alvis__W[k], 0);
        alvis_coarse__fast_push(h, h->nl, 0);
    }
    /* stage A: per rect edge the plane through it and the box corner farthest out along
     * the edge x (corner - box centre) axis, oriented away from the rectangle: a face of the
     * hull when the box is small against its distance (any choice is one of the reference's
     * axes) */
    for (i = 0; i < h->nr; i++) {
        int dir_t = i & 1, q = i >> 1, r = alvis__edge_corner(dir_t, q), j = 0;
        double out[3], sgn;
        const double *dir = dir_t ? h->et : h->es, *across = dir_t ? h->es : h->et;
        h->aidx[i] = -1;
        if (only >= 0 && dir_t != only) continue; /* a strip's planes only */
        for (k = 0; k < 3; k++) d[k] = h->rp[r][k] - h->bc[k];
        alvis__cross(dir, d, out);
        /* the rectangle spans from this edge towards +-across: out points the other way */
        sgn = alvis__dot(out, across) * ((r & (dir_t ? 1 : 2)) ? -1.0 : 1.0);
        for (k = 0; k < 3; k++)
            if ((sgn > 0 ? -out[k] : out[k]) > 0) j |= 1 << k;
        for (k = 0; k < 3; k++) d[k] = h->rp[r][k] - h->bcorner[j][k];
        alvis__cross(dir, d, ax);
        h->aidx[i] = h->n;
        alvis_coarse__fast_push(h, ax, dir_t ? 2 : 1);
        if (h->aidx[i] == h->n) h->aidx[i] = -1;
    }
    h->na = h->n;
    h->last = 0;
    h->gen = 0;
    h->ngen = h->nr * 9 + h->nr * 3 + 6;
    /* the reference's cell range (its hull's bounding box), a margin wider */
    for (k = 0; k < 3; k++) {
        bmin[k] = C[k] * f;
        bmax[k] = (C[k] + 1) * f;
        for (i = 0; i < h->nr; i++) {
            if (h->rp[i][k] < bmin[k]) bmin[k] = h->rp[i][k];
            if (h->rp[i][k] > bmax[k]) bmax[k] = h->rp[i][k];
        }
        lo[k] = (int)floor((bmin[k] - ALVIS__HULL_SLACK - ALVIS__FAST_MARGIN) / f);
        hi[k] = (int)floor((bmax[k] + ALVIS__HULL_SLACK + ALVIS__FAST_MARGIN) / f);
        if (lo[k] < 0) lo[k] = 0;
        if (hi[k] > coarse->res[k] - 1) hi[k] = coarse->res[k] - 1;
    }
    w->h = h;
    w->fine = fine;
    w->coarse = coarse;
    w->f = f;
}

/* 1 (PARTIAL) if a witness lies in the grid: the descent from the pyramid's top */
static int alvis__walk_all(const alvis__walk *w) {
    if (w->pyr->top == 0) return alvis_coarse__walk_cell(w, 0, 0, 0);
    return alvis__pyr_occupied(w->pyr, w->pyr->top, 0, 0, 0) &&
           alvis__walk_node(w, w->pyr->top, 0, 0, 0);
}

unsigned alvis_coarse__pair_fast(const alvis_voxel_grid *fine, const alvis_coarse_grid *coarse,
                                 size_t c, const alvis_light *l, float s0, float t0, float s1,
                                 float t1, float eps, const alvis__pyr *pyr, uint32_t *tests) {
    alvis__fast h;
    alvis__walk w;
    alvis__pyr flat;
    int partial;
    alvis_coarse__pair_setup(&h, &w, fine, coarse, c, l, s0, t0, s1, t1, eps, -1);
    if (!pyr) {
        alvis__pyr_layout(coarse, 0, &flat);
        pyr = &flat;
    }
    w.pyr = pyr;
    partial = alvis__walk_all(&w);
    if (tests) *tests += h.tests;
    return partial ? ALVIS_VIS_PARTIAL : ALVIS_VIS_UNOCCLUDED;
}


unsigned alvis_coarse_classify_pair(const alvis_voxel_grid *fine,
                                    const alvis_coarse_grid *coarse, size_t c,
                                    const alvis_light *l, float s0, float t0, float s1,
                                    float t1, float eps, uint32_t *tests) {
    return alvis_coarse__pair_fast(fine, coarse, c, l, s0, t0, s1, t1, eps, NULL, tests);
}

