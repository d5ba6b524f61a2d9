/* alvis core: the multiresolution gather of the CPU renderer (after Nichols, Shopf and Wyman
 * 2009, "Hierarchical image-space radiosity for interactive global illumination"), the
 * specification of the GLES port (doc/design-notes.md "Multiresolution gather (core spec)").
 *
 * Level L >= 1 texel (I, J) covers the 2^L x 2^L pixels from (I 2^L, J 2^L). Stage 0 gives each
 * its representative point (the 2 x 2 mean of its children, a mip chain) and its flatness
 * (alvis_layout.h ALVIS_MULTIRES_*). A pixel's level is the largest flat L (0: none). Stage 1
 * gathers, at each level, the texels the bilateral windows of that level's pixels read (flat
 * ones only; level 0: the surface pixels today's filter and F interpolation read), each with
 * the interleave subset of its own tile position (I, J), so a tile_w x tile_h window of texels
 * holds every subset once, as today's pixel window does. The composite of a level-L pixel is
 * a sliding-box bilateral interpolation of the level's S and U (a box tile_w x tile_h texels
 * wide centred on the pixel: every subset weighs the same on a plane, and the result is
 * continuous), and F interpolated bilinearly between texel centres where that is safe. A
 * level-0 pixel is today's pixel bit for bit. */
#include <math.h>
#include <string.h>

#include "render_cpu_internal.h"

size_t alvis_cpu__mres_texel_count(int width, int height, int levels, size_t *first) {
    size_t n = 0;
    int L;
    if (first) first[0] = 0;
    for (L = 1; L <= levels; L++) {
        size_t w = ((size_t)width + ((size_t)1 << L) - 1) >> L;
        size_t h = ((size_t)height + ((size_t)1 << L) - 1) >> L;
        if (first) first[L] = n;
        n += w * h;
    }
    return n;
}

static int alvis__lw(const alvis_cpu_frame *f, int L) {
    return (f->params.width + (1 << L) - 1) >> L;
}

static int alvis__lh(const alvis_cpu_frame *f, int L) {
    return (f->params.height + (1 << L) - 1) >> L;
}

static struct alvis_mres_texel *alvis__tex(const alvis_cpu_frame *f, int L, int I, int J) {
    return f->mres + f->mres_first[L] + (size_t)J * (size_t)alvis__lw(f, L) + (size_t)I;
}

static float alvis__dot3(const float a[3], const float b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Representative point of level-L texel (I, J): level 0 the pixel; above, the mean of the four
 * children in the order (0,0), (1,0), (0,1), (1,1), the normal renormalized. 0 when a pixel of
 * the block lies outside the image or is not a surface. */
static int alvis__rep(const alvis_cpu_frame *f, int L, int I, int J, float pos[3], float nrm[3],
                      float *depth) {
    float cp[3], cn[3], cd, len;
    int c, k;
    if (L == 0) {
        const alvis_gbuffer_texel *g;
        if (I >= f->params.width || J >= f->params.height) return 0;
        g = &f->gbuf[(size_t)J * (size_t)f->params.width + (size_t)I];
        if (g->kind != ALVIS_PIXEL_SURFACE) return 0;
        memcpy(pos, g->position, sizeof cp);
        memcpy(nrm, g->normal, sizeof cn);
        *depth = g->depth;
        return 1;
    }
    for (c = 0; c < 4; c++) {
        if (!alvis__rep(f, L - 1, 2 * I + (c & 1), 2 * J + (c >> 1), cp, cn, &cd)) return 0;
        if (c == 0) {
            memcpy(pos, cp, sizeof cp);
            memcpy(nrm, cn, sizeof cn);
            *depth = cd;
            continue;
        }
        for (k = 0; k < 3; k++) {
            pos[k] += cp[k];
            nrm[k] += cn[k];
        }
        *depth += cd;
    }
    for (k = 0; k < 3; k++) pos[k] *= 0.25f;
    *depth *= 0.25f;
    len = sqrtf(alvis__dot3(nrm, nrm));
    if (!(len > 0.0f)) return 0;
    for (k = 0; k < 3; k++) nrm[k] /= len;
    return 1;
}

/* Stage 0 of one texel: representative point and flatness. The plane and normal test covers
 * the block grown by one pixel on each side (clipped to the image), so a block that only
 * touches a depth or normal edge is not flat either: the pixels on both sides of an edge are
 * gathered at level 0 (the discontinuity detection of the image-space hierarchy). */
static void alvis__classify(const alvis_cpu_frame *f, int L, int I, int J) {
    struct alvis_mres_texel *t = alvis__tex(f, L, I, J);
    int s = 1 << L, a, b, flat, a0 = I * s - 1, a1 = I * s + s, b0 = J * s - 1, b1 = J * s + s;
    memset(t, 0, sizeof *t);
    flat = alvis__rep(f, L, I, J, t->position, t->normal, &t->depth) && t->depth > 0.0f;
    if (a0 < 0) a0 = 0;
    if (b0 < 0) b0 = 0;
    if (a1 > f->params.width - 1) a1 = f->params.width - 1;
    if (b1 > f->params.height - 1) b1 = f->params.height - 1;
    for (b = b0; flat && b <= b1; b++)
        for (a = a0; flat && a <= a1; a++) {
            const alvis_gbuffer_texel *g = &f->gbuf[(size_t)b * (size_t)f->params.width + (size_t)a];
            float d[3];
            int k;
            for (k = 0; k < 3; k++) d[k] = g->position[k] - t->position[k];
            if (g->kind != ALVIS_PIXEL_SURFACE ||
                !(fabsf(alvis__dot3(t->normal, d)) <= ALVIS_MULTIRES_PLANE_TOL * t->depth) ||
                !(alvis__dot3(t->normal, g->normal) >= ALVIS_MULTIRES_NORMAL_MIN))
                flat = 0;
        }
    t->state = flat ? ALVIS__MRES_FLAT : 0;
}

/* The level a surface pixel's value comes from: the largest L whose block is flat. */
static int alvis__pixel_level(const alvis_cpu_frame *f, int i, int j) {
    int L;
    for (L = f->params.multires; L >= 1; L--)
        if (alvis__tex(f, L, i >> L, j >> L)->state & ALVIS__MRES_FLAT) return L;
    return 0;
}

/* Level-L texel (I, J) (L >= 1) is some pixels' level: flat, no flat block above it. */
static int alvis__selected(const alvis_cpu_frame *f, int L, int I, int J) {
    int M;
    if (I < 0 || J < 0 || I >= alvis__lw(f, L) || J >= alvis__lh(f, L)) return 0;
    if (!(alvis__tex(f, L, I, J)->state & ALVIS__MRES_FLAT)) return 0;
    for (M = L + 1; M <= f->params.multires; M++)
        if (alvis__tex(f, M, I >> (M - L), J >> (M - L))->state & ALVIS__MRES_FLAT) return 0;
    return 1;
}

static int alvis__selected0(const alvis_cpu_frame *f, int i, int j) {
    if (i < 0 || j < 0 || i >= f->params.width || j >= f->params.height) return 0;
    if (f->gbuf[(size_t)j * (size_t)f->params.width + (size_t)i].kind != ALVIS_PIXEL_SURFACE)
        return 0;
    return alvis__pixel_level(f, i, j) == 0;
}

/* The sliding box of a level-L pixel along one axis: pixel c of n texels, box tw texels wide
 * centred on the pixel's centre in texel units, shifted inside [-0.5, n - 0.5] (so it still
 * holds one of each tile position); [*a, *b] in texel units. */
static void alvis__box(int c, int L, int n, int tw, float *a, float *b) {
    float cx = ((float)c + 0.5f) / (float)(1 << L) - 0.5f;
    *a = cx - 0.5f * (float)tw;
    *b = cx + 0.5f * (float)tw;
    if (*b > (float)n - 0.5f) {
        *a -= *b - ((float)n - 0.5f);
        *b = (float)n - 0.5f;
    }
    if (*a < -0.5f) {
        *b += -0.5f - *a;
        *a = -0.5f;
    }
}

/* Overlap of texel K's extent [K - 0.5, K + 0.5] with the box [a, b]. */
static float alvis__overlap(int K, float a, float b) {
    float lo = (float)K - 0.5f > a ? (float)K - 0.5f : a;
    float hi = (float)K + 0.5f < b ? (float)K + 0.5f : b;
    return hi > lo ? hi - lo : 0.0f;
}

static void alvis__window_size(const alvis_cpu_frame *f, int *tw, int *th) {
    const alvis_render_params *p = &f->params;
    int filt = p->filter && p->tile_w * p->tile_h > 1;
    *tw = filt ? p->tile_w : 1;
    *th = filt ? p->tile_h : 1;
}

/* Does a pixel of level-L texel T's block read texel X (one axis)? The box moves
 * monotonically with the pixel: the union over the block is [a of its first, b of its last]. */
static int alvis__reads(int T, int X, int L, int n, int tw) {
    float a0, b0, a1, b1;
    int s = 1 << L;
    alvis__box(T * s, L, n, tw, &a0, &b0);
    alvis__box(T * s + s - 1, L, n, tw, &a1, &b1);
    return alvis__overlap(X, a0, b1) > 0.0f;
}

/* Level-L texel (I, J) (L >= 1, flat) is read by a bilateral window of a pixel of its level. */
static int alvis__needed(const alvis_cpu_frame *f, int L, int I, int J) {
    int tw, th, nw = alvis__lw(f, L), nh = alvis__lh(f, L), dI, dJ;
    alvis__window_size(f, &tw, &th);
    for (dJ = -th - 1; dJ <= th + 1; dJ++)
        for (dI = -tw - 1; dI <= tw + 1; dI++)
            if (alvis__selected(f, L, I + dI, J + dJ) && alvis__reads(I + dI, I, L, nw, tw) &&
                alvis__reads(J + dJ, J, L, nh, th))
                return 1;
    return 0;
}

/* Today's filter window start of pixel c along an axis of n pixels (render_cpu.c). */
static int alvis__win0(int c, int n, int tw) {
    int c0 = c - tw / 2;
    if (c0 > n - tw) c0 = n - tw;
    if (c0 < 0) c0 = 0;
    return c0;
}

/* Surface pixel (x, y) is read by a level-0 pixel: by today's filter window, or (an even
 * pixel) as an F sample of its interpolation. */
static int alvis__needed0(const alvis_cpu_frame *f, int x, int y) {
    const alvis_render_params *p = &f->params;
    int filt = p->filter && p->tile_w * p->tile_h > 1, tw = p->tile_w, th = p->tile_h, dx, dy;
    int fsample = filt && p->ratio && !(x & 1) && !(y & 1);
    int rx = tw > 2 ? tw : 2, ry = th > 2 ? th : 2;
    if (!filt) return alvis__selected0(f, x, y);
    for (dy = -ry; dy <= ry; dy++)
        for (dx = -rx; dx <= rx; dx++) {
            int tx = x + dx, ty = y + dy, in;
            if (!alvis__selected0(f, tx, ty)) continue;
            in = alvis__win0(tx, p->width, tw) <= x && x < alvis__win0(tx, p->width, tw) + tw &&
                 alvis__win0(ty, p->height, th) <= y && y < alvis__win0(ty, p->height, th) + th;
            if (in || (fsample && dx >= -1 && dx <= 1 && dy >= -1 && dy <= 1)) return 1;
        }
    return 0;
}

void alvis_cpu_multires_rows(const alvis_cpu_frame *f, int stage, int y0, int y1,
                             alvis_render_stats *stats) {
    const alvis_render_params *p = &f->params;
    alvis_render_stats st;
    int L, I, J, i, j, ratio_f = p->ratio && p->filter && p->tile_w * p->tile_h > 1;
    if (p->multires <= 0 || !f->mres) return;
    if (y0 < 0) y0 = 0;
    if (y1 > p->height) y1 = p->height;
    memset(&st, 0, sizeof st);
    for (L = 1; L <= p->multires; L++) {
        int s = 1 << L, nw = alvis__lw(f, L);
        for (J = (y0 + s - 1) / s; J * s < y1; J++)
            for (I = 0; I < nw; I++) {
                struct alvis_mres_texel *t;
                if (stage == 0) {
                    alvis__classify(f, L, I, J);
                    continue;
                }
                t = alvis__tex(f, L, I, J);
                if (!(t->state & ALVIS__MRES_FLAT) || !alvis__needed(f, L, I, J)) continue;
                alvis_cpu__gather_point(f, I, J, t->position, t->normal, t->S, t->U, &st);
                if (ratio_f) alvis_cpu__unshadowed_all(f, t->position, t->normal, t->F);
                t->state |= ALVIS__MRES_GATHERED;
                st.mres_gathered[L]++;
            }
    }
    if (stage == 1)
        for (j = y0; j < y1; j++)
            for (i = 0; i < p->width; i++) {
                size_t px = (size_t)j * (size_t)p->width + (size_t)i;
                int lv;
                f->mres_level[px] = 0;
                if (f->gbuf[px].kind != ALVIS_PIXEL_SURFACE) continue;
                lv = alvis__pixel_level(f, i, j);
                f->mres_level[px] = (unsigned char)lv;
                st.mres_pixels[lv]++;
                if (lv == 0 || alvis__needed0(f, i, j)) {
                    alvis_cpu__gather_pixel(f, i, j, &st);
                    st.mres_gathered[0]++;
                }
            }
    if (stats) {
        alvis_cpu__add_gather_stats(stats, &st);
        for (L = 0; L <= ALVIS_MULTIRES_LEVELS_MAX; L++) {
            stats->mres_pixels[L] += st.mres_pixels[L];
            stats->mres_gathered[L] += st.mres_gathered[L];
        }
    }
}

/* Composite of surface pixel (i, j) at level L >= 1: the bilateral sliding box over the
 * level's gathered texels (the pixel's own texel weighs 1 by geometry, as today's centre
 * pixel; the others alvis_filter_weight from the pixel), E = sum w S / sum w, or with the ratio
 * estimator E = F * min(1, sum w S / sum w U) per lit channel, F bilinear between the four
 * texel centres around the pixel where each is gathered, on the pixel's surface (weight above
 * ALVIS_F_INTERP_MIN_WEIGHT) and they agree within ALVIS_F_INTERP_MAX_SPREAD, else as a
 * level-0 pixel's (alvis_cpu__ratio_f: its even samples, or evaluated). */
void alvis_cpu__mres_irradiance(const alvis_cpu_frame *f, int i, int j, float E[3]) {
    const alvis_render_params *p = &f->params;
    const alvis_gbuffer_texel *g = &f->gbuf[(size_t)j * (size_t)p->width + (size_t)i];
    int L = f->mres_level[(size_t)j * (size_t)p->width + (size_t)i];
    int nw = alvis__lw(f, L), nh = alvis__lh(f, L), tw, th, I, J, k;
    int ratio = p->ratio && p->filter && p->tile_w * p->tile_h > 1;
    float ax, bx, ay, by, sum[3] = {0, 0, 0}, usum[3] = {0, 0, 0}, ws = 0.0f;
    alvis__window_size(f, &tw, &th);
    alvis__box(i, L, nw, tw, &ax, &bx);
    alvis__box(j, L, nh, th, &ay, &by);
    for (J = (int)floorf(ay + 0.5f); J <= (int)ceilf(by - 0.5f); J++)
        for (I = (int)floorf(ax + 0.5f); I <= (int)ceilf(bx - 0.5f); I++) {
            const struct alvis_mres_texel *t;
            float w = alvis__overlap(I, ax, bx) * alvis__overlap(J, ay, by);
            if (!(w > 0.0f) || I < 0 || J < 0 || I >= nw || J >= nh) continue;
            t = alvis__tex(f, L, I, J);
            if (!(t->state & ALVIS__MRES_GATHERED)) continue;
            if (I != i >> L || J != j >> L)
                w *= alvis_filter_weight(g->position, g->normal, g->depth, t->position, t->normal,
                                         p->filter_plane_tol, p->filter_normal_min);
            if (!(w > 0.0f)) continue;
            for (k = 0; k < 3; k++) {
                sum[k] += w * t->S[k];
                usum[k] += w * t->U[k];
            }
            ws += w;
        }
    if (!(ws > 0.0f)) { /* cannot happen: the own texel is gathered and weighs > 0 */
        E[0] = E[1] = E[2] = 0.0f;
        return;
    }
    for (k = 0; k < 3; k++) E[k] = sum[k] / ws;
    if (ratio) {
        float F[3], acc[3] = {0, 0, 0}, fw = 0.0f, lo = INFINITY, hi = 0.0f;
        float min_w = p->f_interp_strict ? ALVIS_F_INTERP_STRICT_MIN_WEIGHT
                                         : ALVIS_F_INTERP_MIN_WEIGHT;
        float spread = p->f_interp_strict ? ALVIS_F_INTERP_STRICT_MAX_SPREAD
                                          : ALVIS_F_INTERP_MAX_SPREAD;
        float cx = ((float)i + 0.5f) / (float)(1 << L) - 0.5f;
        float cy = ((float)j + 0.5f) / (float)(1 << L) - 0.5f;
        int I0 = (int)floorf(cx), J0 = (int)floorf(cy), ok = 1, c;
        for (c = 0; c < 4 && ok; c++) {
            int ti = I0 + (c & 1), tj = J0 + (c >> 1);
            float wb = ((c & 1) ? cx - (float)I0 : 1.0f - (cx - (float)I0)) *
                       ((c >> 1) ? cy - (float)J0 : 1.0f - (cy - (float)J0));
            const struct alvis_mres_texel *t;
            float w, y;
            if (!(wb > 0.0f)) continue;
            if (ti < 0 || tj < 0 || ti >= nw || tj >= nh) { ok = 0; break; }
            t = alvis__tex(f, L, ti, tj);
            if (!(t->state & ALVIS__MRES_GATHERED)) { ok = 0; break; }
            w = alvis_filter_weight(g->position, g->normal, g->depth, t->position, t->normal,
                                    p->filter_plane_tol, p->filter_normal_min);
            if (!(w > min_w)) { ok = 0; break; }
            w *= wb;
            for (k = 0; k < 3; k++) acc[k] += w * t->F[k];
            fw += w;
            y = t->F[0] + t->F[1] + t->F[2];
            lo = y < lo ? y : lo;
            hi = y > hi ? y : hi;
        }
        if (ok && fw > 0.0f && hi <= lo * spread)
            for (k = 0; k < 3; k++) F[k] = acc[k] / fw;
        else
            alvis_cpu__ratio_f(f, i, j, F);
        for (k = 0; k < 3; k++)
            if (usum[k] > 0.0f) {
                float r = sum[k] / usum[k];
                E[k] = F[k] * (r < 1.0f ? r : 1.0f);
            }
    }
}
