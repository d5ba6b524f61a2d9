/* alvis core: the reference pair test of the coarse classification: the (coarse cell, light
 * cluster) pair's hull against every set fine voxel outside the near block, separating axes
 * evaluated in full (alvis_coarse_classify_pair_reference; the fast test, core/coarse_pair.c,
 * gives its classes with fewer tests). See alvis_voxel.h. */
#include "coarse_internal.h"

#include <math.h>
#include <string.h>

/* ---- box vs hull(box(C) u pushed rectangle), separating axes, fine voxel units ---- */


typedef struct alvis__hull {
    double axis[ALVIS__HULL_MAX_AXES][3];
    double l1[ALVIS__HULL_MAX_AXES]; /* |ax| + |ay| + |az| */
    double lo[ALVIS__HULL_MAX_AXES], hi[ALVIS__HULL_MAX_AXES];
    int n;
    double bmin[3], bmax[3]; /* bounding box of the hull */
} alvis__hull;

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

