/* Unit tests of the multiresolution gather (core/multires.c) against independent
 * expectations: the per-pixel path (bit for bit where a pixel is at level 0), Lambert's
 * closed form on a floor, the brute-force CPU path (every pixel, every VPL) with a box, and
 * the geometry (pixels next to a depth or normal edge come from level 0). */
#include "alvis_analytic.h"
#include "alvis_render.h"
#include "harness.h"
#include "scene_builder.h"

#define WS_BYTES (48u << 20)
#define W 160
#define H 120
static unsigned char ws[WS_BYTES];
static float img_a[W * H * 3], img_b[W * H * 3], img_c[W * H * 3], expect[W * H * 3];
static unsigned char mask[W * H], level[W * H];

static const float PI = 3.14159265f;


/* Per-pixel closed form: ray / floor-plane intersection, Lambert's polygon formula. */
static void analytic_floor(const alvis_scene *sc, float *dest, unsigned char *m) {
    float poly[4][3];
    int i, j, k;
    const alvis_light *l = &sc->lights[0];
    alvis_light_point(l, 0, 0, poly[0]);
    alvis_light_point(l, 1, 0, poly[1]);
    alvis_light_point(l, 1, 1, poly[2]);
    alvis_light_point(l, 0, 1, poly[3]);
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            float o[3], d[3], x[3], n[3] = {0, 1, 0}, t;
            size_t p = (size_t)j * W + i;
            alvis_camera_ray(&sc->camera, W, H, i + 0.5f, j + 0.5f, o, d);
            t = -o[1] / d[1];
            for (k = 0; k < 3; k++) x[k] = o[k] + t * d[k];
            m[p] = d[1] < 0 && fabsf(x[0]) < 1.95f && fabsf(x[2]) < 1.95f;
            for (k = 0; k < 3; k++)
                dest[p * 3 + k] = m[p] ? 0.5f / PI * 10.0f *
                    alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n) : 0.0f;
        }
}

/* Relative RMSE and bias (mean(a - b) / mean(b)) of channel 0 over the mask. */
static double rel_rmse(const float *a, const float *b, const unsigned char *m, double *bias) {
    double num = 0, den = 0, sa = 0, sb = 0;
    int p;
    for (p = 0; p < W * H; p++)
        if (m[p]) {
            double e = a[p * 3] - b[p * 3];
            num += e * e;
            den += (double)b[p * 3] * b[p * 3];
            sa += a[p * 3];
            sb += b[p * 3];
        }
    if (bias) *bias = (sa - sb) / sb;
    return sqrt(num / den);
}

/* Renders with the staged API (what alvis_cpu_render does) and keeps each pixel's level. */
static int render_levels(const alvis_scene *sc, const alvis_render_params *p, float *rgb,
                         alvis_render_stats *st) {
    static alvis_cpu_frame f;
    memset(st, 0, sizeof *st);
    if (alvis_cpu_workspace_size(sc, p) > WS_BYTES) return 0;
    if (alvis_cpu_prepare(sc, p, ws, WS_BYTES, &f) != ALVIS_OK) return 0;
    alvis_cpu_gather_rows(&f, 0, p->height, st);
    alvis_cpu_multires_rows(&f, 0, 0, p->height, st);
    alvis_cpu_multires_rows(&f, 1, 0, p->height, st);
    alvis_cpu_composite_rows(&f, 0, p->height, rgb);
    if (p->multires > 0) memcpy(level, f.mres_level, (size_t)p->width * (size_t)p->height);
    else memset(level, 0, sizeof level);
    return 1;
}

static uint64_t sum_levels(const uint64_t *c, int from) {
    uint64_t s = 0;
    int L;
    for (L = from; L <= ALVIS_MULTIRES_LEVELS_MAX; L++) s += c[L];
    return s;
}

/* multires 0 is today's path (no multires state, counts 0); with multires, a pixel at level 0
 * is today's pixel bit for bit, and the staged API equals alvis_cpu_render; bad levels are
 * refused; the debug output is the level map. */
static void test_off_and_level0_exact(void) {
    alvis_scene *sc = tsb_floor_scene(1, 0);
    alvis_render_params p;
    alvis_render_stats st;
    int i, k, diff = 0, at0 = 0, bad_dbg = 0;
    CHECK(sc != NULL);
    if (!sc) return;
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
    CHECK(p.multires == 0);
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_a, &st) == ALVIS_OK);
    CHECK(sum_levels(st.mres_pixels, 0) == 0 && sum_levels(st.mres_gathered, 0) == 0);
    p.multires = 2;
    CHECK(render_levels(sc, &p, img_b, &st));
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_c, NULL) == ALVIS_OK);
    CHECK(!memcmp(img_b, img_c, sizeof img_b));
    for (i = 0; i < W * H; i++) {
        if (level[i] != 0) continue;
        at0++;
        for (k = 0; k < 3; k++) diff += img_a[i * 3 + k] != img_b[i * 3 + k];
    }
    fprintf(stderr, "level-0 pixels %d (incl. background), differing channels %d\n", at0, diff);
    CHECK(at0 > 0 && diff == 0);
    p.multires_debug = 1;
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_c, NULL) == ALVIS_OK);
    for (i = 0; i < W * H; i++) {
        float g = img_c[i * 3];
        int surf = img_b[i * 3] != 0.0f || level[i] > 0;
        if (surf && level[i] > 0 && g != (float)(level[i] + 1) / 3.0f) bad_dbg++;
    }
    CHECK(bad_dbg == 0);
    p.multires_debug = 0;
    p.multires = ALVIS_MULTIRES_LEVELS_MAX + 1;
    CHECK(alvis_cpu_workspace_size(sc, &p) == 0);
    p.multires = -1;
    CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_c, NULL) == ALVIS_E_ARGUMENT);
}

/* Odd image sizes (partial blocks at the right and bottom), odd tiles, 4 levels, brute force
 * (1 x 1 tile: the box is one texel wide), exact visibility, the paper's filter: finite
 * images, every surface pixel counted once, level-0 pixels equal to the per-pixel path. */
static void test_odd_configs(void) {
    alvis_scene *sc = tsb_floor_scene(1, 0);
    alvis_render_params p;
    alvis_render_stats st;
    int c, i, k;
    CHECK(sc != NULL);
    if (!sc) return;
    for (c = 0; c < 4; c++) {
        int w = 157 - 2 * c, h = 113 - c, diff = 0, nonfinite = 0, surf = 0;
        alvis_quality_preset(c == 3 ? ALVIS_QUALITY_FAST : ALVIS_QUALITY_DEFAULT, w, h, &p);
        if (c == 0) { p.tile_w = 3; p.tile_h = 2; }
        if (c == 1) p.tile_w = p.tile_h = 1;
        if (c == 2) { p.visibility = ALVIS_VISIBILITY_EXACT; p.tile_w = 5; p.tile_h = 7; }
        CHECK(alvis_cpu_render(sc, &p, ws, WS_BYTES, img_a, NULL) == ALVIS_OK);
        p.multires = ALVIS_MULTIRES_LEVELS_MAX;
        CHECK(render_levels(sc, &p, img_b, &st));
        for (i = 0; i < w * h; i++) {
            surf += img_a[i * 3] > 0.0f;
            for (k = 0; k < 3; k++) {
                nonfinite += !isfinite(img_b[i * 3 + k]);
                if (level[i] == 0) diff += img_a[i * 3 + k] != img_b[i * 3 + k];
            }
        }
        fprintf(stderr, "odd %d (%dx%d): level-0 channels differing %d, pixels per level %llu "
                "%llu %llu %llu %llu\n", c, w, h, diff,
                (unsigned long long)st.mres_pixels[0], (unsigned long long)st.mres_pixels[1],
                (unsigned long long)st.mres_pixels[2], (unsigned long long)st.mres_pixels[3],
                (unsigned long long)st.mres_pixels[4]);
        CHECK(diff == 0 && nonfinite == 0);
        CHECK(sum_levels(st.mres_pixels, 0) >= (uint64_t)surf && sum_levels(st.mres_pixels, 1) > 0);
    }
}

/* The floor under the light (no occluder): every level matches Lambert's closed form within
 * 0.5% (a tenth of today's interleaved bound, 3%: the F interpolation between texel centres
 * is what this checks), and most of the floor comes from the top level. */
static void test_floor_closed_form(void) {
    alvis_scene *sc = tsb_floor_scene(0, 0);
    alvis_render_params p;
    alvis_render_stats st;
    double e0, e, bias;
    int L;
    CHECK(sc != NULL);
    if (!sc) return;
    analytic_floor(sc, expect, mask);
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
    p.visibility = ALVIS_VISIBILITY_NONE;
    CHECK(render_levels(sc, &p, img_a, &st));
    e0 = rel_rmse(img_a, expect, mask, &bias);
    fprintf(stderr, "floor: per-pixel %.4f (bias %+.4f)\n", e0, bias);
    for (L = 1; L <= 3; L++) {
        uint64_t surf;
        p.multires = L;
        CHECK(render_levels(sc, &p, img_b, &st));
        e = rel_rmse(img_b, expect, mask, &bias);
        surf = sum_levels(st.mres_pixels, 0);
        fprintf(stderr, "floor: multires %d %.4f (bias %+.4f), pixels per level %llu %llu %llu "
                "%llu, evaluations %llu\n", L, e, bias,
                (unsigned long long)st.mres_pixels[0], (unsigned long long)st.mres_pixels[1],
                (unsigned long long)st.mres_pixels[2], (unsigned long long)st.mres_pixels[3],
                (unsigned long long)st.vpl_evaluations);
        CHECK(e < 0.005); /* measured 0.0005 / 0.0021 / 0.0010; today's test bound is 0.03 */
        CHECK(fabs(bias) < 0.002);
        CHECK(surf > 0 && st.mres_pixels[L] > surf * 8 / 10);
    }
    /* the paper's filter (no ratio estimator) blurs the irradiance itself over the window:
     * level 1 holds today's 3% bound (measured 0.0156 against 0.0205 per pixel), level 2 does
     * not (0.052), so multires wants the ratio estimator above level 1 */
    p.ratio = 0;
    p.multires = 0;
    CHECK(render_levels(sc, &p, img_a, &st));
    e0 = rel_rmse(img_a, expect, mask, &bias);
    p.multires = 1;
    CHECK(render_levels(sc, &p, img_b, &st));
    e = rel_rmse(img_b, expect, mask, &bias);
    fprintf(stderr, "floor, no ratio: per-pixel %.4f, multires 1 %.4f (bias %+.4f)\n", e0, e,
            bias);
    CHECK(e < 0.03 && fabs(bias) < 0.005);
}

/* A box over the floor (depth and normal discontinuities, a soft shadow), voxel visibility:
 * the error over the receivers against the brute-force per-pixel path (every pixel, all 256
 * VPLs) stays within a bound per level (level 1: today's interleaved error within 10%; 2:
 * 1.75x; 3: 4.5x), most flat pixels come from levels above 0, and every pixel next to a depth or normal edge comes from level 0. */
static void test_box_vs_brute(void) {
    alvis_scene *sc = tsb_floor_scene(1, 0);
    alvis_render_params p;
    alvis_render_stats st;
    static alvis_cpu_frame f;
    double e_ilv, e_mr, b_ilv, b_mr;
    uint64_t ev_ilv;
    int i, j, L, edge = 0, edge_bad = 0;
    CHECK(sc != NULL);
    if (!sc) return;
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
    p.tile_w = p.tile_h = 1; /* brute force */
    CHECK(render_levels(sc, &p, expect, &st));
    /* the receivers: surface pixels (the brute image is lit there; the light is not seen) */
    for (i = 0; i < W * H; i++) mask[i] = expect[i * 3] > 0.0f;
    p.tile_w = p.tile_h = 4;
    CHECK(render_levels(sc, &p, img_a, &st));
    ev_ilv = st.vpl_evaluations;
    e_ilv = rel_rmse(img_a, expect, mask, &b_ilv);
    fprintf(stderr, "box: interleaved %.4f (bias %+.4f) evaluations %llu\n", e_ilv, b_ilv,
            (unsigned long long)ev_ilv);
    for (L = 1; L <= 3; L++) {
        uint64_t surf;
        p.multires = L;
        CHECK(render_levels(sc, &p, img_b, &st));
        e_mr = rel_rmse(img_b, expect, mask, &b_mr);
        surf = sum_levels(st.mres_pixels, 0);
        fprintf(stderr, "box: multires %d %.4f (bias %+.4f), pixels per level %llu %llu %llu "
                "%llu, gathered %llu %llu %llu %llu, evaluations %.3fx\n", L, e_mr, b_mr,
                (unsigned long long)st.mres_pixels[0], (unsigned long long)st.mres_pixels[1],
                (unsigned long long)st.mres_pixels[2], (unsigned long long)st.mres_pixels[3],
                (unsigned long long)st.mres_gathered[0], (unsigned long long)st.mres_gathered[1],
                (unsigned long long)st.mres_gathered[2], (unsigned long long)st.mres_gathered[3],
                (double)st.vpl_evaluations / (double)ev_ilv);
        /* the coarser the level, the wider the window (tile_w 2^L pixels) that blurs the
         * visible fraction: measured 0.0192 / 0.0302 / 0.0742 against 0.0185 interleaved */
        CHECK(e_mr < (L == 1 ? 1.1 * e_ilv + 0.001 : L == 2 ? 1.75 * e_ilv : 4.5 * e_ilv));
        CHECK(fabs(b_mr) < (L == 1 ? 0.005 : L == 2 ? 0.015 : 0.035));
        CHECK(sum_levels(st.mres_pixels, 1) > surf * 7 / 10);
        CHECK(st.vpl_evaluations < ev_ilv);
    }
    /* edges: a surface pixel whose right or lower neighbour is not a surface, or is off its
     * plane by more than 5% of the depth, or turns by more than 25 degrees */
    p.multires = 3;
    CHECK(alvis_cpu_prepare(sc, &p, ws, WS_BYTES, &f) == ALVIS_OK);
    alvis_cpu_gather_rows(&f, 0, H, NULL);
    alvis_cpu_multires_rows(&f, 0, 0, H, NULL);
    alvis_cpu_multires_rows(&f, 1, 0, H, NULL);
    for (j = 0; j + 1 < H; j++)
        for (i = 0; i + 1 < W; i++) {
            const alvis_gbuffer_texel *g = &f.gbuf[j * W + i], *q[2];
            int n, is_edge = 0;
            q[0] = &f.gbuf[j * W + i + 1];
            q[1] = &f.gbuf[(j + 1) * W + i];
            if (g->kind != ALVIS_PIXEL_SURFACE) continue;
            for (n = 0; n < 2; n++) {
                float d = 0, c = 0;
                int k;
                if (q[n]->kind != ALVIS_PIXEL_SURFACE) { is_edge = 1; continue; }
                for (k = 0; k < 3; k++) {
                    d += g->normal[k] * (q[n]->position[k] - g->position[k]);
                    c += g->normal[k] * q[n]->normal[k];
                }
                if (fabsf(d) > 0.05f * g->depth || c < 0.9f) is_edge = 1;
            }
            if (!is_edge) continue;
            edge++;
            if (f.mres_level[j * W + i] != 0 || f.mres_level[j * W + i + 1] != 0 ||
                (q[1]->kind == ALVIS_PIXEL_SURFACE && f.mres_level[(j + 1) * W + i] != 0))
                edge_bad++;
        }
    fprintf(stderr, "box: edge pixels %d, not at level 0 %d\n", edge, edge_bad);
    CHECK(edge > 100 && edge_bad == 0);
}

int main(void) {
    RUN(test_off_and_level0_exact);
    RUN(test_odd_configs);
    RUN(test_floor_closed_form);
    RUN(test_box_vs_brute);
    TEST_MAIN_END();
}
