/* alvis core: VPL selection from a textured parallelogram light (see alvis_vpl.h). */
#include "alvis_vpl.h"

#include <math.h>
#include <string.h>

static float alvis__lum(const float c[3]) {
    return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
}

static float alvis__len3(const float v[3]) {
    return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* A texel value as the integral sees it: non-finite or negative channels read as 0. */
static int alvis__texel(const alvis_image *img, int x, int y, double dest[3]) {
    const float *p = img->rgb + ((size_t)y * (size_t)img->width + (size_t)x) * 3;
    int k, bad = 0;
    for (k = 0; k < 3; k++) {
        float c = p[k];
        if (!isfinite(c) || c < 0.0f) {
            dest[k] = 0.0;
            bad = 1;
        } else {
            dest[k] = c;
        }
    }
    return bad;
}

/* 1-D overlap of [a, b] (a <= b) with texel cells of an n-texel axis: cell x covers
 * [x/n, (x+1)/n), cell 0 extends to -inf and cell n-1 to +inf (clamp-to-edge). Writes the
 * index range [*x0, *x1]; weight() gives each cell's overlap length and centre. */
static void alvis__cells(double a, double b, int n, int *x0, int *x1) {
    double fa = floor(a * n), fb = floor(b * n);
    if (fa < 0) fa = 0;
    if (fb < 0) fb = 0;
    if (fa > n - 1) fa = n - 1;
    if (fb > n - 1) fb = n - 1;
    *x0 = (int)fa;
    *x1 = (int)fb;
}

static double alvis__overlap(double a, double b, int n, int x, double *mid) {
    double lo = (double)x / n, hi = (double)(x + 1) / n;
    if (x == 0) lo = -1e300;
    if (x == n - 1) hi = 1e300;
    if (lo < a) lo = a;
    if (hi > b) hi = b;
    *mid = 0.5 * (lo + hi);
    return hi > lo ? hi - lo : 0.0;
}

/* Integral of L over [s0,s1] x [t0,t1] (times the light's area: a power), plus the
 * luminance-weighted centroid in (s,t) (the rectangle centre if it emits nothing). */
static int alvis__integrate(const alvis_light *l, float s0, float t0, float s1, float t1,
                            float pw[3], float cen[2]) {
    double acc[3] = {0, 0, 0}, cs = 0, ct = 0, lw = 0;
    double ds = (double)s1 - s0, dt = (double)t1 - t0;
    double scale = (double)l->area * ds * dt;
    const alvis_image *img = l->image;
    int bad = 0, k;
    cen[0] = 0.5f * (s0 + s1);
    cen[1] = 0.5f * (t0 + t1);
    if (!img || !img->rgb || img->width <= 0 || img->height <= 0) {
        for (k = 0; k < 3; k++) pw[k] = (float)(scale * l->radiance[k]);
        return 0;
    }
    if (l->uv_s[1] == 0.0f && l->uv_t[0] == 0.0f) {
        /* axis-aligned uv map: exact separable box integral */
        double ua = l->uv_origin[0] + (double)s0 * l->uv_s[0];
        double ub = l->uv_origin[0] + (double)s1 * l->uv_s[0];
        double va = l->uv_origin[1] + (double)t0 * l->uv_t[1];
        double vb = l->uv_origin[1] + (double)t1 * l->uv_t[1];
        double du, dv, wsum = 0.0;
        int x0, x1, y0, y1, x, y;
        if (ua > ub) { double tmp = ua; ua = ub; ub = tmp; }
        if (va > vb) { double tmp = va; va = vb; vb = tmp; }
        du = ub - ua;
        dv = vb - va;
        alvis__cells(ua, ub, img->width, &x0, &x1);
        alvis__cells(va, vb, img->height, &y0, &y1);
        for (y = y0; y <= y1; y++) {
            double vm, wy = dv > 0 ? alvis__overlap(va, vb, img->height, y, &vm) : 1.0;
            if (!(dv > 0)) vm = va;
            if (wy <= 0) continue;
            for (x = x0; x <= x1; x++) {
                double um, wx = du > 0 ? alvis__overlap(ua, ub, img->width, x, &um) : 1.0;
                double c[3], w, lum;
                if (!(du > 0)) um = ua;
                if (wx <= 0) continue;
                w = wx * wy;
                bad += alvis__texel(img, x, y, c);
                for (k = 0; k < 3; k++) acc[k] += w * c[k];
                wsum += w;
                lum = w * (0.2126 * c[0] * l->radiance[0] + 0.7152 * c[1] * l->radiance[1] +
                           0.0722 * c[2] * l->radiance[2]);
                if (lum > 0) {
                    /* uv of the overlap's centre back to (s,t) */
                    double sc = l->uv_s[0] != 0.0f ? (um - l->uv_origin[0]) / l->uv_s[0]
                                                   : 0.5 * ((double)s0 + s1);
                    double tc = l->uv_t[1] != 0.0f ? (vm - l->uv_origin[1]) / l->uv_t[1]
                                                   : 0.5 * ((double)t0 + t1);
                    cs += lum * sc;
                    ct += lum * tc;
                    lw += lum;
                }
            }
        }
        for (k = 0; k < 3; k++)
            pw[k] = wsum > 0 ? (float)(scale * l->radiance[k] * acc[k] / wsum) : 0.0f;
    } else {
        /* general affine uv: 8 x 8 midpoint rule */
        int i, j;
        for (j = 0; j < 8; j++)
            for (i = 0; i < 8; i++) {
                double s = s0 + ds * (i + 0.5) / 8.0, t = t0 + dt * (j + 0.5) / 8.0, lum;
                float c[3];
                alvis_light_radiance(l, (float)s, (float)t, c);
                for (k = 0; k < 3; k++)
                    if (!isfinite(c[k]) || c[k] < 0.0f) { c[k] = 0.0f; bad++; }
                for (k = 0; k < 3; k++) acc[k] += c[k] / 64.0;
                lum = alvis__lum(c);
                cs += lum * s;
                ct += lum * t;
                lw += lum;
            }
        for (k = 0; k < 3; k++) pw[k] = (float)(l->area * ds * dt * acc[k]);
    }
    if (lw > 0) {
        double a = cs / lw, b = ct / lw;
        /* keep it inside the rectangle against rounding */
        cen[0] = (float)(a < s0 ? s0 : (a > s1 ? s1 : a));
        cen[1] = (float)(b < t0 ? t0 : (b > t1 ? t1 : b));
    }
    return bad;
}

int alvis_light_integrate(const alvis_light *light, float s0, float t0, float s1, float t1,
                          float dest_power[3]) {
    float cen[2];
    return alvis__integrate(light, s0, t0, s1, t1, dest_power, cen);
}

void alvis_light_point(const alvis_light *l, float s, float t, float dest[3]) {
    int k;
    for (k = 0; k < 3; k++) dest[k] = l->origin[k] + s * l->edge_s[k] + t * l->edge_t[k];
}

static int alvis__cluster(const float r[4], int kx, int ky) {
    int cx0 = (int)floorf(r[0] * (float)kx + 1e-4f), cx1 = (int)ceilf(r[2] * (float)kx - 1e-4f) - 1;
    int cy0 = (int)floorf(r[1] * (float)ky + 1e-4f), cy1 = (int)ceilf(r[3] * (float)ky - 1e-4f) - 1;
    if (cx0 != cx1 || cy0 != cy1 || cx0 < 0 || cy0 < 0 || cx0 >= kx || cy0 >= ky) return -1;
    return cx0 + kx * cy0;
}

/* Fills a record for rectangle r from its integral (positions from the mode). */
static int alvis__make(const alvis_light *l, const float r[4], int mode, alvis_vpl *v) {
    float cen[2];
    int bad = alvis__integrate(l, r[0], r[1], r[2], r[3], v->power, cen);
    if (mode != ALVIS_VPL_CENTROID) {
        cen[0] = 0.5f * (r[0] + r[2]);
        cen[1] = 0.5f * (r[1] + r[3]);
    }
    alvis_light_point(l, cen[0], cen[1], v->position);
    memcpy(v->normal, l->normal, sizeof v->normal);
    memcpy(v->rect, r, sizeof v->rect);
    v->area = l->area * (r[2] - r[0]) * (r[3] - r[1]);
    return bad;
}

static void alvis__base_grid(float ls, float lt, int budget, int kx, int ky, int *nx, int *ny) {
    int x, bx = 1, by = 1;
    float best = -1.0f;
    int aligned = budget >= kx * ky;
    for (x = 1; x <= budget; x++) {
        int y = budget / x;
        float q, score;
        if (aligned) {
            if (x % kx) continue;
            y -= y % ky;
            if (y < ky) continue;
        }
        if (y < 1) continue;
        q = (ls / (float)x) / (lt / (float)y);
        if (q > 1.0f) q = 1.0f / q;
        score = (float)(x * y) * q;
        if (score > best) { best = score; bx = x; by = y; }
    }
    *nx = bx;
    *ny = by;
}

alvis_status alvis_vpl_select(const alvis_light *light, const alvis_vpl_options *opt,
                              alvis_vpl *dest, int capacity, int *count,
                              alvis_vpl_stats *stats) {
    alvis_vpl_options o;
    alvis_vpl_stats st;
    float ls, lt, total_lum, thr;
    int nx, ny, i, j, n, kept, k;
    if (count) *count = 0;
    if (!light || !dest || !count) return ALVIS_E_ARGUMENT;
    memset(&o, 0, sizeof o);
    if (opt) o = *opt;
    if (o.budget == 0) o.budget = ALVIS_VPL_BUDGET_DEFAULT;
    if (o.dark_threshold == 0.0f) o.dark_threshold = ALVIS_VPL_DARK_DEFAULT;
    if (o.cluster_x <= 0) o.cluster_x = ALVIS_VPL_CLUSTER_DEFAULT;
    if (o.cluster_y <= 0) o.cluster_y = ALVIS_VPL_CLUSTER_DEFAULT;
    if (o.budget < 1 || o.budget > capacity || o.position_mode < 0 || o.position_mode > 2)
        return ALVIS_E_ARGUMENT;
    memset(&st, 0, sizeof st);
    ls = alvis__len3(light->edge_s);
    lt = alvis__len3(light->edge_t);
    if (!(light->area > 0.0f) || !isfinite(light->area) || !(ls > 0.0f) || !(lt > 0.0f) ||
        !isfinite(ls) || !isfinite(lt))
        return ALVIS_E_DEGENERATE;
    /* non-finite texels, each counted once */
    if (light->image && light->image->rgb) {
        size_t t, nt = (size_t)light->image->width * (size_t)light->image->height;
        for (t = 0; t < nt * 3; t += 3) {
            const float *p = light->image->rgb + t;
            if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]) || p[0] < 0 || p[1] < 0 ||
                p[2] < 0)
                st.nonfinite_texels++;
        }
    }
    alvis__base_grid(ls, lt, o.budget, o.cluster_x, o.cluster_y, &nx, &ny);
    st.base_x = nx;
    st.base_y = ny;
    n = 0;
    for (j = 0; j < ny; j++)
        for (i = 0; i < nx; i++) {
            alvis_vpl *v = &dest[n];
            float r[4];
            memset(v, 0, sizeof *v);
            r[0] = (float)i / (float)nx;
            r[1] = (float)j / (float)ny;
            r[2] = (float)(i + 1) / (float)nx;
            r[3] = (float)(j + 1) / (float)ny;
            alvis__make(light, r, o.position_mode, v);
            v->stratum = n;
            v->light = o.light_index;
            n++;
        }
    {
        double tp[3] = {0, 0, 0};
        for (i = 0; i < n; i++)
            for (k = 0; k < 3; k++) tp[k] += dest[i].power[k];
        for (k = 0; k < 3; k++) st.total_power[k] = (float)tp[k];
    }
    total_lum = alvis__lum(st.total_power);
    if (!(total_lum > 0.0f)) {
        if (stats) *stats = st;
        return ALVIS_OK; /* all black: no VPLs */
    }
    if (o.position_mode != ALVIS_VPL_FIXED && o.dark_threshold > 0.0f) {
        /* fold dark strata into the nearest kept one, then compact */
        int any_kept = 0;
        thr = o.dark_threshold * total_lum;
        for (i = 0; i < n; i++)
            if (alvis__lum(dest[i].power) >= thr) any_kept = 1;
        if (!any_kept) thr = 0.0f; /* evenly dim light: keep everything that emits */
        for (i = 0; i < n; i++) {
            float ci[3];
            int best = -1;
            float bd = 0.0f;
            if (alvis__lum(dest[i].power) >= thr && alvis__lum(dest[i].power) > 0.0f) continue;
            alvis_light_point(light, 0.5f * (dest[i].rect[0] + dest[i].rect[2]),
                              0.5f * (dest[i].rect[1] + dest[i].rect[3]), ci);
            for (j = 0; j < n; j++) {
                float cj[3], d;
                if (!(alvis__lum(dest[j].power) >= thr && alvis__lum(dest[j].power) > 0.0f))
                    continue;
                alvis_light_point(light, 0.5f * (dest[j].rect[0] + dest[j].rect[2]),
                                  0.5f * (dest[j].rect[1] + dest[j].rect[3]), cj);
                d = (cj[0] - ci[0]) * (cj[0] - ci[0]) + (cj[1] - ci[1]) * (cj[1] - ci[1]) +
                    (cj[2] - ci[2]) * (cj[2] - ci[2]);
                if (best < 0 || d < bd) { best = j; bd = d; }
            }
            /* area = -1 marks it dropped; its power moves to the kept neighbour */
            for (k = 0; k < 3; k++) {
                dest[best].power[k] += dest[i].power[k];
                dest[i].power[k] = 0.0f;
            }
            dest[i].area = -1.0f;
            st.dark_strata++;
        }
        kept = 0;
        for (i = 0; i < n; i++)
            if (dest[i].area > 0.0f) dest[kept++] = dest[i];
        n = kept;
        /* split the brightest with the freed budget */
        while (n < o.budget) {
            int b = 0, axis;
            float bl = -1.0f, ws, wt, r1[4], r2[4], tot[3];
            alvis_vpl h1, h2;
            for (i = 0; i < n; i++)
                if (alvis__lum(dest[i].power) > bl) { bl = alvis__lum(dest[i].power); b = i; }
            ws = (dest[b].rect[2] - dest[b].rect[0]) * ls;
            wt = (dest[b].rect[3] - dest[b].rect[1]) * lt;
            axis = ws >= wt ? 0 : 1;
            memcpy(r1, dest[b].rect, sizeof r1);
            memcpy(r2, dest[b].rect, sizeof r2);
            r1[axis + 2] = r2[axis] = 0.5f * (dest[b].rect[axis] + dest[b].rect[axis + 2]);
            if (!(r1[axis + 2] > r1[axis]) || !(r2[axis + 2] > r2[axis])) break; /* too small */
            h1 = h2 = dest[b];
            memcpy(tot, dest[b].power, sizeof tot);
            alvis__make(light, r1, o.position_mode, &h1);
            alvis__make(light, r2, o.position_mode, &h2);
            /* the parent may carry folded power: share it in proportion per channel */
            for (k = 0; k < 3; k++) {
                double sum = (double)h1.power[k] + h2.power[k];
                if (sum > 0) {
                    h1.power[k] = (float)(tot[k] * (h1.power[k] / sum));
                    h2.power[k] = tot[k] - h1.power[k];
                } else {
                    h1.power[k] = 0.5f * tot[k];
                    h2.power[k] = tot[k] - h1.power[k];
                }
            }
            dest[b] = h1;
            dest[n++] = h2;
            st.splits++;
        }
    }
    for (i = 0; i < n; i++) {
        dest[i].cluster = alvis__cluster(dest[i].rect, o.cluster_x, o.cluster_y);
        dest[i].light = o.light_index;
        dest[i].subset = 0;
    }
    *count = n;
    if (stats) *stats = st;
    return ALVIS_OK;
}

float alvis_vpl_stability(const alvis_vpl *a, int na, const alvis_vpl *b, int nb) {
    double acc = 0.0, wsum = 0.0;
    int i, j;
    if (!a || !b || na <= 0 || nb <= 0) return 0.0f;
    for (i = 0; i < nb; i++) {
        double best = -1.0, w = alvis__lum(b[i].power);
        for (j = 0; j < na; j++) {
            double d = 0.0;
            int k;
            for (k = 0; k < 3; k++) {
                double e = (double)b[i].position[k] - a[j].position[k];
                d += e * e;
            }
            if (best < 0 || d < best) best = d;
        }
        if (!(w > 0) || !(b[i].area > 0)) continue;
        acc += w * sqrt(best) / sqrt((double)b[i].area);
        wsum += w;
    }
    return wsum > 0 ? (float)(acc / wsum) : 0.0f;
}

void alvis_vpl_pack(const alvis_vpl *v, float d[ALVIS_VPL_FLOATS]) {
    int k;
    for (k = 0; k < 3; k++) {
        d[ALVIS_VPL_POSITION + k] = v->position[k];
        d[ALVIS_VPL_NORMAL + k] = v->normal[k];
        d[ALVIS_VPL_POWER + k] = v->power[k];
    }
    d[ALVIS_VPL_SUBSET] = (float)v->subset;
    d[ALVIS_VPL_LIGHT] = (float)v->light;
    d[ALVIS_VPL_AREA] = v->area;
    for (k = 0; k < 4; k++) d[ALVIS_VPL_RECT + k] = v->rect[k];
    d[ALVIS_VPL_CLUSTER] = (float)v->cluster;
    d[ALVIS_VPL_STRATUM] = (float)v->stratum;
    d[18] = d[19] = 0.0f;
}

int alvis_vpl_merge(const alvis_light *light, const alvis_vpl *v, int n, int gx, int gy,
                    alvis_vpl *dest, int cap) {
    int i, k, m = 0;
    if (!v || !dest || n <= 0 || cap <= 0) return 0;
    if (gx < 1) gx = 1;
    if (gy < 1) gy = 1;
    /* pass over the cells in order; each cell's members accumulate into one record. The
     * O(cells * n) scan keeps core heap-free and is only run when the light content changed. */
    for (k = 0; k < gx * gy && m < cap; k++) {
        alvis_vpl *d = &dest[m];
        float wsum = 0.0f, pos[3] = {0, 0, 0};
        int members = 0;
        for (i = 0; i < n; i++) {
            float cs = 0.5f * (v[i].rect[0] + v[i].rect[2]), ct = 0.5f * (v[i].rect[1] + v[i].rect[3]);
            int cx = (int)(cs * (float)gx), cy = (int)(ct * (float)gy), c;
            float w;
            if (cx < 0) cx = 0;
            if (cx >= gx) cx = gx - 1;
            if (cy < 0) cy = 0;
            if (cy >= gy) cy = gy - 1;
            if (!(cs == cs) || !(ct == ct)) cx = cy = 0;
            if (cy * gx + cx != k) continue;
            if (!members) {
                *d = v[i];
                d->subset = 0;
                d->power[0] = d->power[1] = d->power[2] = 0.0f;
                d->area = 0.0f;
            } else {
                if (v[i].rect[0] < d->rect[0]) d->rect[0] = v[i].rect[0];
                if (v[i].rect[1] < d->rect[1]) d->rect[1] = v[i].rect[1];
                if (v[i].rect[2] > d->rect[2]) d->rect[2] = v[i].rect[2];
                if (v[i].rect[3] > d->rect[3]) d->rect[3] = v[i].rect[3];
                if (v[i].cluster != d->cluster) d->cluster = -1;
            }
            members++;
            for (c = 0; c < 3; c++) d->power[c] += v[i].power[c];
            d->area += v[i].area;
            /* by area, not power: the merged position then depends on geometry alone, so a
             * renderer may cache its geometric factors while the video plays */
            w = v[i].area;
            if (w > 0.0f) {
                wsum += w;
                for (c = 0; c < 3; c++) pos[c] += w * v[i].position[c];
            }
        }
        if (!members) continue;
        if (wsum > 0.0f)
            for (i = 0; i < 3; i++) d->position[i] = pos[i] / wsum;
        else
            alvis_light_point(light, 0.5f * (d->rect[0] + d->rect[2]),
                              0.5f * (d->rect[1] + d->rect[3]), d->position);
        m++;
    }
    return m;
}

/* ---- several lights (alvis_vpl.h) ---- */

int alvis_vpl_share_budget(const alvis_light *lights, int n, int budget, int min_lit,
                           const int *prev, int *dest) {
    double total = 0.0;
    int i, lit = 0, left, m;
    if (!lights || !dest || n < 0 || budget < 0) return -1;
    if (min_lit < 1) min_lit = ALVIS_VPL_MIN_PER_LIGHT;
    /* dest holds a light's luminance power, as float bits, until the shares are dealt: the
     * caller's array is the only scratch core may use */
    for (i = 0; i < n; i++) {
        float pw[3], lum;
        const alvis_light *L = &lights[i];
        dest[i] = 0;
        if (!(L->area > 0.0f) || !isfinite(L->area)) continue;
        alvis_light_integrate(L, 0.0f, 0.0f, 1.0f, 1.0f, pw);
        lum = alvis__lum(pw);
        if (!(lum > 0.0f) || !isfinite(lum)) continue;
        memcpy(&dest[i], &lum, sizeof lum);
        total += lum;
        lit++;
    }
    if (!lit || budget == 0) {
        for (i = 0; i < n; i++) dest[i] = 0;
        return lit;
    }
    m = budget / lit < min_lit ? budget / lit : min_lit;
    left = budget - m * lit;
    if (prev) {
        /* keep last frame's shares while each stays within a factor 2 of its ideal */
        int keep = 1, sum = 0;
        for (i = 0; i < n && keep; i++) {
            float lum;
            double ideal;
            memcpy(&lum, &dest[i], sizeof lum);
            sum += prev[i];
            if (dest[i] == 0) { keep = prev[i] == 0; continue; }
            ideal = m + (double)left * lum / total;
            if (prev[i] < 1 || (double)prev[i] > 2.0 * ideal + 1.0 || 2.0 * prev[i] + 1.0 < ideal)
                keep = 0;
        }
        if (keep && sum == budget) {
            for (i = 0; i < n; i++) dest[i] = prev[i];
            return lit;
        }
    }
    {
        /* the rest in proportion to power: floors first, then the largest remainders. One
         * light at a time picks the largest remainder (O(n^2) for n <= ALVIS_LIGHTS_MAX is
         * nothing next to selection; no scratch needed). The floors and remainders are
         * recomputed from the power bits, which dest keeps until the last pass. */
        int given = 0, pass;
        double share = left > 0 ? (double)left / total : 0.0;
        for (i = 0; i < n; i++) {
            float lum;
            memcpy(&lum, &dest[i], sizeof lum);
            if (dest[i] != 0) given += (int)floor(share * lum);
        }
        /* remainders: mark the winners by the sign bit of the power (positive floats only) */
        for (pass = given; pass < left; pass++) {
            int best = -1;
            double br = -1.0;
            for (i = 0; i < n; i++) {
                float lum;
                double q, rem;
                if (dest[i] <= 0) continue; /* dark, or a winner (negative) */
                memcpy(&lum, &dest[i], sizeof lum);
                q = share * lum;
                rem = q - floor(q);
                if (rem > br) { br = rem; best = i; }
            }
            if (best < 0) break;
            dest[best] = -dest[best];
        }
        for (i = 0; i < n; i++) {
            int won = dest[i] < 0, bits = won ? -dest[i] : dest[i];
            float lum;
            if (bits == 0) { dest[i] = 0; continue; }
            memcpy(&lum, &bits, sizeof lum);
            dest[i] = m + (int)floor(share * lum) + won;
        }
    }
    {
        /* float rounding of the floors must never overspend the budget */
        int sum = 0;
        for (i = 0; i < n; i++) sum += dest[i];
        while (sum > budget) {
            int big = 0;
            for (i = 1; i < n; i++)
                if (dest[i] > dest[big]) big = i;
            dest[big]--;
            sum--;
        }
    }
    return lit;
}

static void alvis__reverse(alvis_vpl *v, int a, int b) {
    for (b--; a < b; a++, b--) {
        alvis_vpl t = v[a];
        v[a] = v[b];
        v[b] = t;
    }
}

void alvis_vpl_deal_rotate(alvis_vpl *v, int n, int offset, alvis_interleave *ilv) {
    int S, i, c;
    float pw[ALVIS_SUBSET_MAX];
    int sz[ALVIS_SUBSET_MAX];
    if (!v || !ilv || n <= 0) return;
    S = ilv->subset_count;
    if (S <= 1) return;
    offset %= S;
    if (offset < 0) offset += S;
    if (!offset) return;
    /* sorted by subset: the ones that wrap (s >= S - offset) come first */
    for (c = 0; c < n && v[c].subset < S - offset; c++) {}
    for (i = 0; i < n; i++) v[i].subset = (v[i].subset + offset) % S;
    alvis__reverse(v, 0, c);
    alvis__reverse(v, c, n);
    alvis__reverse(v, 0, n);
    for (i = 0; i < S; i++) {
        pw[(i + offset) % S] = ilv->subset_power[i];
        sz[(i + offset) % S] = ilv->subset_size[i];
    }
    memcpy(ilv->subset_power, pw, sizeof(float) * (size_t)S);
    memcpy(ilv->subset_size, sz, sizeof(int) * (size_t)S);
}
