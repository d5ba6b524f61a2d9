/* alvis core: coarse visibility precompute. An OR-reduced coarse grid over the fine voxels,
 * and a conservative classification of (coarse cell, light cluster) pairs: UNOCCLUDED when no
 * set fine voxel outside the cell's 3x3x3 near block can touch any segment from the cell to
 * the cluster's pushed-off rectangle, so the gather marches only the near block. See
 * alvis_voxel.h. OCCLUDED is never produced (no criterion proven conservative here). */
#include "alvis_voxel.h"

#include <math.h>
#include <string.h>

size_t alvis_coarse_cell_count(const alvis_voxel_grid *fine, int factor) {
    size_t n = 1;
    int k;
    if (factor != 2 && factor != 4 && factor != 8) return 0;
    for (k = 0; k < 3; k++) {
        if (fine->res[k] <= 0) return 0;
        n *= (size_t)((fine->res[k] + factor - 1) / factor);
    }
    return n;
}

alvis_status alvis_coarse_build(const alvis_voxel_grid *fine, int factor, uint8_t *flags,
                                size_t capacity, alvis_coarse_grid *dest) {
    size_t count = alvis_coarse_cell_count(fine, factor);
    int cx, cy, cz, k;
    memset(dest, 0, sizeof *dest);
    if (count == 0 || !fine->words) return ALVIS_E_ARGUMENT;
    if (!flags || capacity < count) return ALVIS_E_CAPACITY;
    dest->factor = factor;
    for (k = 0; k < 3; k++) dest->res[k] = (fine->res[k] + factor - 1) / factor;
    dest->flags = flags;
    dest->cell_count = count;
    /* factor divides 32, so a cell's z slices lie in one word: one mask per cell */
    for (cz = 0; cz < dest->res[2]; cz++) {
        int z0 = cz * factor;
        uint32_t zmask = (factor == 32 ? 0xffffffffu : ((1u << (unsigned)factor) - 1u))
                         << (unsigned)(z0 & 31);
        size_t wz = (size_t)(z0 >> 5);
        for (cy = 0; cy < dest->res[1]; cy++)
            for (cx = 0; cx < dest->res[0]; cx++) {
                int x, y, any = 0, all = 1;
                int x1 = cx * factor + factor, y1 = cy * factor + factor;
                if (x1 > fine->res[0] || y1 > fine->res[1]) all = 0;
                if (x1 > fine->res[0]) x1 = fine->res[0];
                if (y1 > fine->res[1]) y1 = fine->res[1];
                for (y = cy * factor; y < y1; y++)
                    for (x = cx * factor; x < x1; x++) {
                        uint32_t w = fine->words[(wz * (size_t)fine->res[1] + (size_t)y) *
                                                     (size_t)fine->res[0] + (size_t)x] & zmask;
                        if (w) any = 1;
                        if (w != zmask) all = 0;
                    }
                flags[((size_t)cz * (size_t)dest->res[1] + (size_t)cy) * (size_t)dest->res[0] +
                      (size_t)cx] = (uint8_t)((any ? ALVIS_COARSE_ANY : 0u) |
                                              (any && all ? ALVIS_COARSE_ALL : 0u));
            }
    }
    return ALVIS_OK;
}

int alvis_light_cluster(int kx, int ky, float s, float t) {
    int cx, cy;
    float fs, ft;
    if (kx < 1 || ky < 1 || !isfinite(s) || !isfinite(t)) return 0;
    fs = floorf(s * (float)kx);
    ft = floorf(t * (float)ky);
    cx = fs < 0.0f ? 0 : (fs > (float)(kx - 1) ? kx - 1 : (int)fs);
    cy = ft < 0.0f ? 0 : (ft > (float)(ky - 1) ? ky - 1 : (int)ft);
    return cy * kx + cx;
}

void alvis_coarse_mask_near_occupied(const alvis_coarse_grid *c, uint8_t *dest) {
    int x, y, z, dx, dy, dz;
    for (z = 0; z < c->res[2]; z++)
        for (y = 0; y < c->res[1]; y++)
            for (x = 0; x < c->res[0]; x++) {
                int near = 0;
                for (dz = -1; dz <= 1 && !near; dz++)
                    for (dy = -1; dy <= 1 && !near; dy++)
                        for (dx = -1; dx <= 1 && !near; dx++) {
                            int X = x + dx, Y = y + dy, Z = z + dz;
                            if (X < 0 || Y < 0 || Z < 0 || X >= c->res[0] || Y >= c->res[1] ||
                                Z >= c->res[2])
                                continue;
                            if (c->flags[((size_t)Z * (size_t)c->res[1] + (size_t)Y) *
                                             (size_t)c->res[0] + (size_t)X] & ALVIS_COARSE_ANY)
                                near = 1;
                        }
                dest[((size_t)z * (size_t)c->res[1] + (size_t)y) * (size_t)c->res[0] +
                     (size_t)x] = (uint8_t)near;
            }
}

/* ---- box vs hull(box(C) u pushed rectangle), separating axes, fine voxel units ---- */

#define ALVIS__HULL_MAX_AXES 192
#define ALVIS__HULL_SLACK 1e-3 /* fine voxel units the tested boxes grow by */

typedef struct alvis__hull {
    double axis[ALVIS__HULL_MAX_AXES][3];
    double l1[ALVIS__HULL_MAX_AXES]; /* |ax| + |ay| + |az| */
    double lo[ALVIS__HULL_MAX_AXES], hi[ALVIS__HULL_MAX_AXES];
    int n;
    double bmin[3], bmax[3]; /* bounding box of the hull */
} alvis__hull;

static void alvis__cross(const double a[3], const double b[3], double d[3]) {
    d[0] = a[1] * b[2] - a[2] * b[1];
    d[1] = a[2] * b[0] - a[0] * b[2];
    d[2] = a[0] * b[1] - a[1] * b[0];
}

static void alvis__add_axis(alvis__hull *h, const double a[3]) {
    double len = fabs(a[0]) + fabs(a[1]) + fabs(a[2]);
    int k;
    if (!(len > 1e-12) || h->n >= ALVIS__HULL_MAX_AXES) return;
    for (k = 0; k < 3; k++) h->axis[h->n][k] = a[k] / len; /* unit l1 norm */
    h->l1[h->n] = 1.0;
    h->n++;
}

static void alvis__hull_build(alvis__hull *h, const double (*pts)[3], int npts,
                              const double (*rect)[3], int nrect, const double bc[3],
                              const double es[3], const double et[3], const double nl[3]) {
    static const double W[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    double ax[3];
    int i, j, k;
    h->n = 0;
    for (j = 0; j < 3; j++) alvis__add_axis(h, W[j]);
    alvis__add_axis(h, nl);
    /* side faces of the frustum-like hull: rectangle edge x (rect corner - box centre) */
    for (i = 0; i < nrect; i++) {
        double d[3];
        for (k = 0; k < 3; k++) d[k] = rect[i][k] - bc[k];
        alvis__cross(es, d, ax);
        alvis__add_axis(h, ax);
        alvis__cross(et, d, ax);
        alvis__add_axis(h, ax);
        for (j = 0; j < 3; j++) {
            alvis__cross(W[j], d, ax);
            alvis__add_axis(h, ax);
        }
    }
    /* side faces through box corners: rect edge x (rect corner - box corner) */
    for (i = 0; i < nrect; i++)
        for (j = 0; j < 8; j++) {
            double d[3];
            for (k = 0; k < 3; k++) d[k] = rect[i][k] - pts[j][k];
            alvis__cross(es, d, ax);
            alvis__add_axis(h, ax);
            alvis__cross(et, d, ax);
            alvis__add_axis(h, ax);
        }
    for (j = 0; j < 3; j++) {
        alvis__cross(W[j], es, ax);
        alvis__add_axis(h, ax);
        alvis__cross(W[j], et, ax);
        alvis__add_axis(h, ax);
    }
    for (i = 0; i < h->n; i++) {
        double lo = 1e300, hi = -1e300;
        for (j = 0; j < npts; j++) {
            double p = h->axis[i][0] * pts[j][0] + h->axis[i][1] * pts[j][1] +
                       h->axis[i][2] * pts[j][2];
            if (p < lo) lo = p;
            if (p > hi) hi = p;
        }
        h->lo[i] = lo;
        h->hi[i] = hi;
    }
    for (k = 0; k < 3; k++) {
        h->bmin[k] = 1e300;
        h->bmax[k] = -1e300;
        for (j = 0; j < npts; j++) {
            if (pts[j][k] < h->bmin[k]) h->bmin[k] = pts[j][k];
            if (pts[j][k] > h->bmax[k]) h->bmax[k] = pts[j][k];
        }
    }
}

/* 0 only if some axis separates the cube [c - half, c + half] (grown by slack) from the hull */
static int alvis__hull_touches(const alvis__hull *h, const double c[3], double half) {
    double r = half + ALVIS__HULL_SLACK;
    int i;
    for (i = 0; i < h->n; i++) {
        double p = h->axis[i][0] * c[0] + h->axis[i][1] * c[1] + h->axis[i][2] * c[2];
        double e = r * h->l1[i];
        if (p - e > h->hi[i] || p + e < h->lo[i]) return 0;
    }
    return 1;
}

unsigned alvis_coarse_classify_pair_reference(const alvis_voxel_grid *fine,
                                              const alvis_coarse_grid *coarse, size_t c,
                                              const alvis_light *l, float s0, float t0,
                                              float s1, float t1, float eps, uint32_t *tests) {
    alvis__hull h;
    double pts[16][3], O[3], es[3], et[3], nl[3], bc[3], e = (double)eps * fine->inv_cell;
    int f = coarse->factor, C[3], lo[3], hi[3], k, i, npts = 0, nrect, X, Y, Z;
    double ss[2], tt[2];
    uint32_t ntests = 0;
    C[0] = (int)(c % (size_t)coarse->res[0]);
    C[1] = (int)(c / (size_t)coarse->res[0] % (size_t)coarse->res[1]);
    C[2] = (int)(c / ((size_t)coarse->res[0] * (size_t)coarse->res[1]));
    for (k = 0; k < 3; k++) {
        O[k] = ((double)l->origin[k] - (double)fine->origin[k]) * fine->inv_cell;
        es[k] = (double)l->edge_s[k] * fine->inv_cell;
        et[k] = (double)l->edge_t[k] * fine->inv_cell;
        nl[k] = (double)l->normal[k];
        bc[k] = ((double)C[k] + 0.5) * f;
    }
    for (i = 0; i < 8; i++, npts++)
        for (k = 0; k < 3; k++)
            pts[npts][k] = (double)((C[k] + ((i >> k) & 1)) * f);
    ss[0] = s0; ss[1] = s1; tt[0] = t0; tt[1] = t1;
    for (i = 0; i < (l->two_sided ? 8 : 4); i++, npts++) {
        double side = i < 4 ? e : -e;
        for (k = 0; k < 3; k++)
            pts[npts][k] = O[k] + ss[i & 1] * es[k] + tt[(i >> 1) & 1] * et[k] + side * nl[k];
    }
    nrect = npts - 8;
    alvis__hull_build(&h, (const double (*)[3])pts, npts, (const double (*)[3])(pts + 8), nrect,
                      bc, es, et, nl);
    /* coarse cells overlapping the hull's bounding box, outside the near block */
    for (k = 0; k < 3; k++) {
        lo[k] = (int)floor((h.bmin[k] - ALVIS__HULL_SLACK) / f);
        hi[k] = (int)floor((h.bmax[k] + ALVIS__HULL_SLACK) / f);
        if (lo[k] < 0) lo[k] = 0;
        if (hi[k] > coarse->res[k] - 1) hi[k] = coarse->res[k] - 1;
    }
    for (Z = lo[2]; Z <= hi[2]; Z++)
        for (Y = lo[1]; Y <= hi[1]; Y++)
            for (X = lo[0]; X <= hi[0]; X++) {
                uint8_t fl = coarse->flags[((size_t)Z * (size_t)coarse->res[1] + (size_t)Y) *
                                               (size_t)coarse->res[0] + (size_t)X];
                double cc[3];
                int x, y, z;
                if (!(fl & ALVIS_COARSE_ANY)) continue;
                if (X >= C[0] - 1 && X <= C[0] + 1 && Y >= C[1] - 1 && Y <= C[1] + 1 &&
                    Z >= C[2] - 1 && Z <= C[2] + 1)
                    continue;
                cc[0] = ((double)X + 0.5) * f;
                cc[1] = ((double)Y + 0.5) * f;
                cc[2] = ((double)Z + 0.5) * f;
                ntests++;
                if (!alvis__hull_touches(&h, cc, 0.5 * f)) continue;
                if (fl & ALVIS_COARSE_ALL) {
                    if (tests) *tests += ntests;
                    return ALVIS_VIS_PARTIAL;
                }
                for (z = Z * f; z < Z * f + f; z++)
                    for (y = Y * f; y < Y * f + f; y++)
                        for (x = X * f; x < X * f + f; x++) {
                            double vc[3];
                            if (!alvis_voxel_get(fine, x, y, z)) continue;
                            vc[0] = x + 0.5;
                            vc[1] = y + 0.5;
                            vc[2] = z + 0.5;
                            ntests++;
                            if (alvis__hull_touches(&h, vc, 0.5)) {
                                if (tests) *tests += ntests;
                                return ALVIS_VIS_PARTIAL;
                            }
                        }
            }
    if (tests) *tests += ntests;
    return ALVIS_VIS_UNOCCLUDED;
}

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

static double alvis__dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* skip: rect corners i with (i & skip) != 0 are not projected (1 for axes normal to es, 2
 * for axes normal to et: those corners project within rounding onto a projected one, far
 * inside the margin) */
static void alvis__fast_push(alvis__fast *h, const double a[3], int skip) {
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
            alvis__fast_push(h, ax, dir_t ? 2 : 1);
            continue;
        } else if (g < n2) {
            int i = (g - n1) / 3, j = (g - n1) % 3;
            for (k = 0; k < 3; k++) d[k] = h->rp[i][k] - h->bc[k];
            alvis__cross(alvis__W[j], d, ax);
        } else {
            alvis__cross(alvis__W[(g - n2) / 2], ((g - n2) & 1) ? h->et : h->es, ax);
        }
        alvis__fast_push(h, ax, 0);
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

static int alvis__near(const int C[3], int X, int Y, int Z) {
    return X >= C[0] - 1 && X <= C[0] + 1 && Y >= C[1] - 1 && Y <= C[1] + 1 && Z >= C[2] - 1 &&
           Z <= C[2] + 1;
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

static size_t alvis__pyr_index(const alvis__pyr *p, int L, int x, int y, int z) {
    return p->off[L] +
           ((size_t)z * (size_t)p->res[L][1] + (size_t)y) * (size_t)p->res[L][0] + (size_t)x;
}

/* behind: NULL, or a plane: cells its axis separates below lo (with ALVIS__NODE_MARGIN to
 * spare) read as empty */
static void alvis__pyr_build(const alvis_coarse_grid *c, uint8_t *bits, size_t bytes,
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

static int alvis__pyr_occupied(const alvis__pyr *p, int L, int x, int y, int z) {
    size_t i;
    if (!p->bits || L < p->l0) return 1;
    i = alvis__pyr_index(p, L, x, y, z);
    return (p->bits[i >> 3] >> (i & 7)) & 1u;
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

static int alvis__walk_cell(const alvis__walk *w, int X, int Y, int Z) {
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
            if (alvis__walk_cell(w, ch[0], ch[1], ch[2])) return 1;
        } else if (alvis__pyr_occupied(w->pyr, L - 1, ch[0], ch[1], ch[2]) &&
                   alvis__walk_node(w, L - 1, ch[0], ch[1], ch[2])) {
            return 1;
        }
    }
    return 0;
}

/* The fast test's state for one pair: cell c, rectangle [s0,s1] x [t0,t1] of light l; stage A
 * axes built, the reference's cell range (its hull's bounding box, a margin wider) in w */
static void alvis__pair_setup(alvis__fast *h, alvis__walk *w, const alvis_voxel_grid *fine,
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
        for (k = 0; k < 3; k++) alvis__fast_push(h, alvis__W[k], 0);
        alvis__fast_push(h, h->nl, 0);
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
        alvis__fast_push(h, ax, dir_t ? 2 : 1);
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
    if (w->pyr->top == 0) return alvis__walk_cell(w, 0, 0, 0);
    return alvis__pyr_occupied(w->pyr, w->pyr->top, 0, 0, 0) &&
           alvis__walk_node(w, w->pyr->top, 0, 0, 0);
}

static unsigned alvis__pair_fast(const alvis_voxel_grid *fine, const alvis_coarse_grid *coarse,
                                 size_t c, const alvis_light *l, float s0, float t0, float s1,
                                 float t1, float eps, const alvis__pyr *pyr, uint32_t *tests) {
    alvis__fast h;
    alvis__walk w;
    alvis__pyr flat;
    int partial;
    alvis__pair_setup(&h, &w, fine, coarse, c, l, s0, t0, s1, t1, eps, -1);
    if (!pyr) {
        alvis__pyr_layout(coarse, 0, &flat);
        pyr = &flat;
    }
    w.pyr = pyr;
    partial = alvis__walk_all(&w);
    if (tests) *tests += h.tests;
    return partial ? ALVIS_VIS_PARTIAL : ALVIS_VIS_UNOCCLUDED;
}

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
    alvis__pair_setup(&h, &w, fine, coarse, c, l, 0.0f, 0.0f, 1.0f, 1.0f, eps, -1);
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
        alvis__pair_setup(&h, &w, fine, coarse, c, l, 0.0f, (float)cy / (float)ky, 1.0f,
                          (float)(cy + 1) / (float)ky, eps, 0);
        S->nrow[cy] = alvis__strip_planes(&h, 0, S->row[cy]);
        S->rowbits[cy] = (uint32_t)((1u << kx) - 1u) << (cy * kx);
    }
    for (cx = 0; cx < kx; cx++) {
        alvis__pair_setup(&h, &w, fine, coarse, c, l, (float)cx / (float)kx, 0.0f,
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
                    v[q] = alvis__pair_fast(fine, coarse, c, l, s0, t0, s1, t1, eps, pyr, NULL);
                    undecided &= ~(1u << q);
                    continue;
                }
                for (i = first; i < last && !((S->mask[i] >> q) & 1u); i++) {
                }
                if (i == last) continue; /* no candidate: nothing to set up */
                alvis__pair_setup(&h, &w, fine, coarse, c, l, s0, t0, s1, t1, eps, -1);
                for (; i < last && !partial; i++) {
                    uint32_t ci = S->cell[i];
                    if (!((S->mask[i] >> q) & 1u)) continue;
                    partial = alvis__walk_cell(&w, (int)(ci % (uint32_t)coarse->res[0]),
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
    for (k = 0; k < 3; k++) { /* as alvis__pair_setup and alvis__fast_push compute them */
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

unsigned alvis_coarse_classify_pair(const alvis_voxel_grid *fine,
                                    const alvis_coarse_grid *coarse, size_t c,
                                    const alvis_light *l, float s0, float t0, float s1,
                                    float t1, float eps, uint32_t *tests) {
    return alvis__pair_fast(fine, coarse, c, l, s0, t0, s1, t1, eps, NULL, tests);
}

size_t alvis_vis_class_words(size_t cell_count, uint32_t cluster_count) {
    return (cell_count * (size_t)cluster_count + 15) / 16;
}

unsigned alvis_vis_class_get(const uint32_t *classes, size_t pair) {
    return (unsigned)(classes[pair >> 4] >> ((pair & 15) * 2)) & 3u;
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
    alvis__pyr_build(coarse, bits, sizeof bits, NULL, &pyr);
    for (li = 0; li < light_count; li++) {
        int one = share && !lights[li].two_sided;
        if (one) {
            alvis__light_plane(fine, &lights[li], eps, &behind);
            alvis__pyr_build(coarse, fbits, sizeof fbits, &behind, &front);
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
                        q = alvis__pair_fast(fine, coarse, c, &lights[li], (float)cx / (float)kx,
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

int alvis_voxel_visible_classified(const alvis_voxel_grid *fine,
                                   const alvis_coarse_grid *coarse, const uint32_t *classes,
                                   uint32_t cluster_count, const float a[3], const float b[3],
                                   uint32_t cluster, uint32_t *steps) {
    int v[3], lo[3], hi[3], k, f = coarse->factor;
    size_t c;
    if (cluster < cluster_count && coarse->flags && alvis_voxel_of_point(fine, a, v) &&
        isfinite(b[0]) && isfinite(b[1]) && isfinite(b[2])) {
        int C[3];
        for (k = 0; k < 3; k++) C[k] = v[k] / f;
        c = ((size_t)C[2] * (size_t)coarse->res[1] + (size_t)C[1]) * (size_t)coarse->res[0] +
            (size_t)C[0];
        if (alvis_vis_class_get(classes, c * cluster_count + cluster) == ALVIS_VIS_UNOCCLUDED) {
            for (k = 0; k < 3; k++) {
                lo[k] = (C[k] - 1) * f;
                hi[k] = (C[k] + 2) * f - 1;
            }
            return !alvis_voxel_segment_blocked_box(fine, a, b, lo, hi, steps);
        }
    }
    return !alvis_voxel_segment_blocked(fine, a, b, steps);
}
