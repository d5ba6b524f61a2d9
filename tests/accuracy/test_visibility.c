/* Voxel visibility against closed forms (issue 15), and light leaks.
 *
 * Closed-form floors: a 4 m floor at 192x128 under a 1.0 x 0.6 m rectangular light 2 m up
 * (plain, or a 4x2 colour-block texture), with a floating box (0.6 m cube, 0.6-1.2 m up), a
 * box standing 2 cm above the floor (the contact case), or the floating box turned about two
 * axes (slanted faces, where conservative voxels are fattest; it is also rendered with
 * conservative voxels, which must be darker and further off). The truth per floor pixel is Lambert's
 * polygon formula (core/alvis_analytic.h) of each texel minus that of the texel clipped to the
 * box's silhouette seen from the pixel (the convex hull of the box's corners projected from
 * the pixel onto the light's plane): exact for a convex occluder between the floor and the
 * light. Pixel hits come from intersecting the camera ray with the known planes; the error
 * (rel_rmse and bias of alvis_image_compare) is over the floor pixels seen directly (the box
 * and the light's back masked out), for the CPU renderer (the specification; the GLES
 * renderer equals it, tests/gles/test_gles.c, test_hier.c) at the default and high presets.
 *
 * Bounds: today's values (the table below, measured by this test) with a margin, so a
 * regression fails; the targets are rel_rmse <= 2.0% at default, <= 1.0% at high
 * (printed as "target met" / "target missed", not asserted: the VPLs' share alone is more) and
 * |bias| <= 0.5% (asserted).
 *
 * Leak tests: a closed room (six walls) with the camera inside and the light outside above
 * the ceiling gives exactly 0 at every pixel: zero-thickness walls, walls one voxel thick
 * (boxes of one cell), and the room turned by odd angles with the light beside it, so the
 * rays cross the walls at grazing angles, also to the cube diagonals; CPU and GLES (fine and
 * hierarchical march), at 128 voxels and the presets' 512, with thin and with conservative
 * voxels. The same room with the ceiling left out must be lit (so the test can fail); a thin
 * rule made too thin (the diamond halved) lights every turned room. The rooms of closed slabs
 * (each wall one closed mesh, 0.2 to 2 cells thick) are the inset's (core/alvis_voxel.h): the
 * slabs half a cell thick or more are moved into themselves (a quarter cell at 0.5, half a
 * cell from 0.75, so the one-cell ones turn inside out; the 0.2-cell ones, too thin, are not),
 * and no light may get through. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_analytic.h"
#include "alvis_context.h"
#include "alvis_cpu.h"
#include "alvis_metrics.h"
#include "alvis_render.h"
#include "alvis_voxel.h"
#include "harness.h"
#include "scene_builder.h"

#define W 192
#define H 128
#define PI 3.14159265358979323846
#define ALBEDO 0.8f
#define LRAD 4.0f
#define TEX_W 4
#define TEX_H 2

static float img[W * H * 3], expect[W * H * 3], mask[W * H * 3];
/* 4x2 texture, row 0 on top (uv (0,0) at the builder's p3): colour blocks of unequal power */
static float tex[TEX_W * TEX_H * 3] = {1.0f, 0.2f, 0.2f, 0.3f, 1.0f, 0.3f, 0.2f, 0.2f, 1.0f, 1.0f, 1.0f, 1.0f,
                                       0.1f, 0.1f, 0.1f, 1.0f, 1.0f, 0.2f, 0.6f, 0.3f, 1.0f, 0.4f, 0.8f, 0.8f};

/* light 1.0 (x) by 0.6 (z) at y = 2 facing down (CCW seen from below) */
static const float LP0[3] = {-0.5f, 2.0f, -0.3f}, LP1[3] = {0.5f, 2.0f, -0.3f}, LP3[3] = {-0.5f, 2.0f, 0.3f};

static void light_at_uv(float u, float v, float dest[3]) {
    for (int k = 0; k < 3; k++) dest[k] = LP3[k] + u * (LP1[k] - LP0[k]) + v * (LP0[k] - LP3[k]);
}

typedef struct {
    const char *name;
    float lo[3], hi[3];
    float rot[2]; /* turned about its centre: rot[0] radians about y, then rot[1] about x */
} box_case;

#define NBOX 3
static const box_case BOXES[NBOX] = {
    {"floating box", {-0.3f, 0.6f, -0.3f}, {0.3f, 1.2f, 0.3f}, {0, 0}},
    {"box 2 cm above the floor", {-0.25f, 0.02f, -0.25f}, {0.25f, 0.5f, 0.25f}, {0, 0}},
    /* slanted faces: what a conservative voxelization fattens most (up to sqrt(3) cells) */
    {"turned floating box", {-0.3f, 0.6f, -0.3f}, {0.3f, 1.2f, 0.3f}, {0.52f, 0.61f}},
};

/* a point of the box's frame to the world (inverse = 0) or back (1); dir: no translation */
static void box_turn(const box_case *b, const float in[3], int inverse, int dir, float out[3]) {
    float c[3], q[3], cy = cosf(b->rot[0]), sy = sinf(b->rot[0]), cx = cosf(b->rot[1]), sx = sinf(b->rot[1]);
    for (int k = 0; k < 3; k++) {
        c[k] = dir ? 0.0f : 0.5f * (b->lo[k] + b->hi[k]);
        q[k] = in[k] - c[k];
    }
    if (!inverse) {
        float x1 = cy * q[0] + sy * q[2], z1 = -sy * q[0] + cy * q[2];
        out[0] = x1; out[1] = cx * q[1] - sx * z1; out[2] = sx * q[1] + cx * z1;
    } else {
        float y1 = cx * q[1] + sx * q[2], z1 = -sx * q[1] + cx * q[2];
        out[0] = cy * q[0] - sy * z1; out[1] = y1; out[2] = sy * q[0] + cy * z1;
    }
    for (int k = 0; k < 3; k++) out[k] += c[k];
}

static void box_corner(const box_case *b, int c, float out[3]) {
    float q[3] = {c & 1 ? b->hi[0] : b->lo[0], c & 2 ? b->hi[1] : b->lo[1], c & 4 ? b->hi[2] : b->lo[2]};
    box_turn(b, q, 0, 0, out);
}

static alvis_scene *floor_scene(const box_case *b, int textured) {
    tsb_reset();
    int fl = tsb_material(ALBEDO, ALBEDO, ALBEDO, 0, 0, 0, 0);
    int li = tsb_material(1, 1, 1, LRAD, LRAD, LRAD, 0);
    int ob = tsb_material(0.6f, 0.5f, 0.4f, 0, 0, 0, 0);
    if (textured) tsb_mats[li].emissive_image = tsb_image(TEX_W, TEX_H, tex);
    const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    tsb_quad(fl, f0, f1, f3);
    tsb_quad(li, LP0, LP1, LP3);
    if (b->rot[0] == 0.0f && b->rot[1] == 0.0f) {
        tsb_box(ob, b->lo, b->hi);
    } else { /* the turned corners, one closed mesh (as an imported box is: the inset moves it) */
        float v[8][3];
        for (int c = 0; c < 8; c++) box_corner(b, c, v[c]);
        tsb_hexahedron(ob, v, "turned box");
    }
    const float eye[3] = {0, 3.2f, 3.8f}, at[3] = {0, 0, 0};
    tsb_look_at(eye, at, 0.9f);
    return tsb_finish();
}

/* does the ray o + t d (t > 0) hit the box before tmax? (slabs) */
static int ray_box(const float o[3], const float d[3], const float lo[3], const float hi[3], float tmax) {
    float t0 = 0.0f, t1 = tmax;
    for (int k = 0; k < 3; k++) {
        float a = (lo[k] - o[k]) / d[k], c = (hi[k] - o[k]) / d[k];
        if (a > c) { float s = a; a = c; c = s; }
        if (a > t0) t0 = a;
        if (c < t1) t1 = c;
    }
    return t0 <= t1;
}

/* convex hull (x, z) of n points at y = yl, counter-clockwise; returns the count */
static int hull_xz(float (*p)[3], int n, float (*dest)[3], float yl) {
    int i, j, k = 0;
    for (i = 1; i < n; i++) /* sort by x, then z (insertion) */
        for (j = i; j > 0 && (p[j][0] < p[j - 1][0] || (p[j][0] == p[j - 1][0] && p[j][2] < p[j - 1][2])); j--) {
            float t[3];
            memcpy(t, p[j], sizeof t); memcpy(p[j], p[j - 1], sizeof t); memcpy(p[j - 1], t, sizeof t);
        }
#define CROSS(a, b, c) (((b)[0] - (a)[0]) * ((c)[2] - (a)[2]) - ((b)[2] - (a)[2]) * ((c)[0] - (a)[0]))
    for (i = 0; i < n; i++) { /* lower chain */
        while (k >= 2 && CROSS(dest[k - 2], dest[k - 1], p[i]) <= 0) k--;
        memcpy(dest[k++], p[i], sizeof p[i]);
    }
    for (i = n - 2, j = k + 1; i >= 0; i--) { /* upper chain */
        while (k >= j && CROSS(dest[k - 2], dest[k - 1], p[i]) <= 0) k--;
        memcpy(dest[k++], p[i], sizeof p[i]);
    }
#undef CROSS
    for (i = 0; i < k - 1; i++) dest[i][1] = yl;
    return k - 1;
}

/* the floor's exact radiance (expect) and the mask of floor pixels seen directly */
static void truth(const alvis_scene *sc, const box_case *b, int textured) {
    const float n[3] = {0, 1, 0};
    int tw = textured ? TEX_W : 1, th = textured ? TEX_H : 1;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            float o[3], d[3], x[3], t, e[3] = {0, 0, 0};
            size_t p = (size_t)j * W + i;
            alvis_camera_ray(&sc->camera, W, H, (float)i + 0.5f, (float)j + 0.5f, o, d);
            t = d[1] < 0 ? -o[1] / d[1] : -1.0f;
            for (int k = 0; k < 3; k++) x[k] = o[k] + t * d[k];
            x[1] = 0.0f;
            /* the light's plane crossing (the camera is above it: its back hides the floor) */
            float tl = (2.0f - o[1]) / d[1], lx = o[0] + tl * d[0], lz = o[2] + tl * d[2], ob[3], db[3];
            box_turn(b, o, 1, 0, ob); /* the camera ray in the box's frame */
            box_turn(b, d, 1, 1, db);
            int on = t > 0 && fabsf(x[0]) < 1.95f && fabsf(x[2]) < 1.95f &&
                     !(fabsf(lx) <= 0.51f && fabsf(lz) <= 0.31f) && !ray_box(ob, db, b->lo, b->hi, t);
            float corners[8][3], sil[9][3];
            int ns;
            for (int c = 0; c < 8; c++) { /* central projection from x onto y = 2 */
                float q[3];
                box_corner(b, c, q);
                float f = (2.0f - x[1]) / (q[1] - x[1]);
                for (int k = 0; k < 3; k++) corners[c][k] = x[k] + (q[k] - x[k]) * f;
            }
            ns = hull_xz(corners, 8, sil, 2.0f);
            for (int bv = 0; bv < th; bv++)
                for (int bu = 0; bu < tw; bu++) {
                    float blk[4][3], cut[ALVIS_POLY_MAX][3], g, gc = 0.0f;
                    const float *col = textured ? tex + (bv * TEX_W + bu) * 3 : NULL;
                    light_at_uv((float)bu / tw, (float)bv / th, blk[0]);
                    light_at_uv((float)(bu + 1) / tw, (float)bv / th, blk[1]);
                    light_at_uv((float)(bu + 1) / tw, (float)(bv + 1) / th, blk[2]);
                    light_at_uv((float)bu / tw, (float)(bv + 1) / th, blk[3]);
                    g = alvis_polygon_cosine_integral((const float(*)[3])blk, 4, x, n);
                    int m = alvis_polygon_clip_convex((const float(*)[3])blk, 4, (const float(*)[3])sil, ns,
                                                      n, cut, ALVIS_POLY_MAX);
                    if (m >= 3) gc = alvis_polygon_cosine_integral((const float(*)[3])cut, m, x, n);
                    for (int k = 0; k < 3; k++) e[k] += LRAD * (col ? col[k] : 1.0f) * (g - gc);
                }
            for (int k = 0; k < 3; k++) {
                expect[p * 3 + k] = (float)(ALBEDO / PI * e[k]);
                mask[p * 3 + k] = on ? 1.0f : 0.0f;
            }
        }
}

/* Today's values (CPU renderer, 2 threads; rel_rmse / bias over the floor), the bounds are
 * these plus a margin: rel_rmse * 1.15 + 0.002, |bias| + 0.003 on the measured side.
 * Measured 2026-12-18, before and after the presets moved to 512 voxels (issue 15 item 4):
 *
 *   | floor under        | light    | default before | default now  | high before | high now    |
 *   |                    |          | 256 VPLs, 128  | 128 VPLs, 512 | 512, 384   | 224, 512    |
 *   | floating box       | plain    | 7.3% -3.8%     | 4.7% -1.6%   | 3.6% -1.3%  | 4.3% -1.6%  |
 *   | floating box       | textured | 7.8% -3.8%     | 5.3% -1.6%   | 3.8% -1.3%  | 4.7% -1.6%  |
 *   | box 2 cm above     | plain    | 3.2% -0.1%     | 4.0% -0.1%   | 3.4% -0.1%  | 3.8% -0.1%  |
 *   | box 2 cm above     | textured | 3.4% -0.1%     | 4.4% -0.1%   | 3.6% -0.1%  | 4.1% -0.1%  |
 *   | exact shadow rays, default: floating 2.9% / 3.2% before, 3.7% / 4.2% now (fewer VPLs);  |
 *   | contact 3.3% / 3.5% before, 4.0% / 4.4% now                                             |
 *
 * "exact shadow rays": the default preset with ALVIS_VISIBILITY_EXACT (BVH shadow rays), the
 * error that is not the voxels' (VPLs, interleave, filter). It bounds what any voxel change can
 * reach on these floors, so the 2.0% / 1.0% targets need the VPL side too. The bias is
 * the voxels' (fattened occluders: too dark). The presets' halved VPL counts show here where
 * the demo does not (demo 320x180 receivers: default 15.1% -> 7.0%, high 7.5% -> 6.2%): the
 * default's contact floor and every high floor lose 0.4-1 point to VPL noise, so those
 * bounds were loosened with the presets (the exact-ray rows show the cause); the default's
 * floating-box floors, where the voxels' fattening dominated, tightened (7.3% -> 4.7%).
 *
 * Thin voxels with the 1.25-cell end offset (issue 15 item 2, the presets since), against
 * conservative ones with 1.75 (default / high, plain light; textured alike):
 *
 *   | floor under         | conservative, 1.75        | thin, 1.25                |
 *   | floating box        | 4.73% -1.57% / 4.30% -1.59% | 4.72% -1.54% / 4.29% -1.57% |
 *   | box 2 cm above      | 4.04% -0.11% / 3.84% -0.11% | 3.91% -0.13% / 3.79% -0.11% |
 *   | turned floating box | 4.23% -1.39% / 4.28% -1.42% | 3.81% -1.08% / 3.87% -1.05% |
 *
 * The unturned boxes' faces are axis-aligned, where both rules set the same cells (the plane's
 * own layer): only the offset moves them (the contact floor). What bias is left is the cells'
 * size (a face fills its whole cell), not their count.
 *
 * The inset (closed meshes voxelized half a cell inside their surface, core/alvis_voxel.h; the
 * presets since), thin voxels, default / high:
 *
 *   | floor under         | light    | at the surface               | inset half a cell            |
 *   | floating box        | plain    | 4.72% -1.54% / 4.29% -1.57%  | 3.78% +0.26% / 3.03% +0.15%  |
 *   | floating box        | textured | 5.31% -1.53% / 4.71% -1.59%  | 4.30% +0.25% / 3.34% +0.09%  |
 *   | box 2 cm above      | both     | unchanged (its faces' cells do not move: at +-0.25 m they
 *   |                     |          | sit 0.1 and 0.87 into their cells)                          |
 *   | turned floating box | plain    | 3.81% -1.08% / 3.87% -1.05%  | 3.24% -0.26% / 3.30% -0.24%  |
 *   | turned floating box | textured | 4.27% -1.10% / 4.18% -1.08%  | 3.63% -0.32% / 3.56% -0.29%  |
 *
 * (the turned box was 6 open quads before, which the inset does not move; it is one closed
 * mesh now, as an imported box is). Then the subset dealing's rotated runs (core/interleave.c,
 * doc/design-notes.md "Subset dealing"), the exact shadow rays' error (VPLs and filter) and
 * the voxels' together, default / high:
 *
 *   | floor under         | light    | exact rays    | voxels, default / high       |
 *   | floating box        | plain    | 2.63% -0.19%  | 2.67% -0.10% / 2.62% +0.06%  |
 *   | floating box        | textured | 3.13% -0.16%  | 3.18% -0.07% / 2.75% +0.05%  |
 *   | box 2 cm above      | plain    | 3.59% -0.12%  | 3.56% -0.13% / 3.47% -0.11%  |
 *   | box 2 cm above      | textured | 3.78% -0.10%  | 3.75% -0.10% / 3.64% -0.09%  |
 *   | turned floating box | plain    | 3.65% -0.20%  | 3.62% -0.18% / 3.44% -0.21%  |
 *   | turned floating box | textured | 3.99% -0.24%  | 3.97% -0.20% / 3.72% -0.26%  |
 *
 * The voxels now add nothing measurable to the exact rays' error: what is left on these floors
 * is the VPLs' and the filter's, and every floor's bias is within the issue's +-0.5% (asserted).
 * (The dealing lowered the exact-ray error of the unturned floors by 0.4-1.1 points and raised
 * the turned box's by 0.4, under every rotation measured.) The bounds are these values with the
 * margin; the turned box's rose from the inset-only values (3.24% / 3.63%), which were never
 * a committed bound, and stay under the values before the session (3.81% / 4.27%). */
typedef struct {
    double rel, bias;
} measured;
static const measured TODAY[NBOX][2][2] = {
    /* [box][textured][high] */
    {{{0.0267, -0.0010}, {0.0262, +0.0006}}, {{0.0318, -0.0007}, {0.0275, +0.0005}}},
    {{{0.0356, -0.0013}, {0.0347, -0.0011}}, {{0.0375, -0.0010}, {0.0364, -0.0009}}},
    {{{0.0362, -0.0018}, {0.0344, -0.0021}}, {{0.0397, -0.0020}, {0.0372, -0.0026}}},
};

#define EXACT_BOUND 0.05 /* measured 0.026-0.040 (128 VPLs, the rotated dealing) */
static void test_closed_form_floors(void) {
    for (int b = 0; b < NBOX; b++)
        for (int tx = 0; tx < 2; tx++) {
            alvis_scene *sc = floor_scene(&BOXES[b], tx);
            CHECK(sc != NULL);
            if (!sc) continue;
            truth(sc, &BOXES[b], tx);
            {
                /* the closed form checked: the same method with exact shadow rays (the BVH)
                 * leaves only the VPL/filter error */
                alvis_render_params p;
                alvis_compare_result r;
                char err[256] = "";
                alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
                p.visibility = ALVIS_VISIBILITY_EXACT;
                CHECK(alvis_cpu_render_mt(sc, &p, 2, img, NULL, err, sizeof err) == ALVIS_OK);
                CHECK(alvis_image_compare(img, expect, mask, W, H, &r) == ALVIS_OK);
                printf("     %s, %s light, default with exact shadow rays: rel_rmse %.4f bias %+.4f\n",
                       BOXES[b].name, tx ? "textured" : "plain", r.rel_rmse, r.bias);
                CHECK(r.rel_rmse < EXACT_BOUND && fabs(r.bias) < 0.005);
            }
            for (int q = 0; q < 2; q++) {
                alvis_render_params p;
                alvis_compare_result r;
                char err[256] = "";
                alvis_quality_preset(q ? ALVIS_QUALITY_HIGH : ALVIS_QUALITY_DEFAULT, W, H, &p);
                CHECK(alvis_cpu_render_mt(sc, &p, 2, img, NULL, err, sizeof err) == ALVIS_OK);
                CHECK(alvis_image_compare(img, expect, mask, W, H, &r) == ALVIS_OK);
                CHECK(r.pixels > (uint64_t)(W * H / 4) && r.valid == r.pixels);
                const measured *m = &TODAY[b][tx][q];
                double target = q ? 0.010 : 0.020;
                int met = r.rel_rmse <= target && fabs(r.bias) <= 0.005;
                printf("     %s, %s light, %s (%d voxels): rel_rmse %.4f bias %+.4f over %llu "
                       "floor pixels (issue 15 target <= %.3f, |bias| <= 0.005: %s)\n",
                       BOXES[b].name, tx ? "textured" : "plain", q ? "high" : "default",
                       p.voxel_res, r.rel_rmse, r.bias, (unsigned long long)r.pixels, target,
                       met ? "target met" : "target missed");
                CHECK(r.rel_rmse <= m->rel * 1.15 + 0.002);
                CHECK(r.bias <= (m->bias > 0 ? m->bias : 0) + 0.003 &&
                      r.bias >= (m->bias < 0 ? m->bias : 0) - 0.003);
                CHECK(fabs(r.bias) <= 0.005); /* the bias target, met since the inset */
                if (BOXES[b].rot[0] != 0.0f && p.voxel_thin) {
                    /* the same with the conservative voxels: fatter, so darker */
                    alvis_compare_result rc;
                    p.voxel_thin = 0;
                    CHECK(alvis_cpu_render_mt(sc, &p, 2, img, NULL, err, sizeof err) == ALVIS_OK);
                    CHECK(alvis_image_compare(img, expect, mask, W, H, &rc) == ALVIS_OK);
                    printf("       conservative voxels instead: rel_rmse %.4f bias %+.4f\n",
                           rc.rel_rmse, rc.bias);
                    CHECK(rc.bias < r.bias && r.rel_rmse < rc.rel_rmse);
                }
            }
        }
}

/* ---- leaks ---- */

/* A closed room: floor, ceiling and four walls, each either a zero-thickness quad or a box
 * `thick` thick (outside the room's inner faces), the whole turned by rot (radians about y,
 * then about x) around the room's centre. The light (1 x 1 m, facing down) sits `lift` above
 * the ceiling, shifted by `side` along x (the turned room then sees it at grazing angles).
 * ceiling = 0 leaves the ceiling out (the control: light reaches the floor). */
static void rot_point(const float in[3], const float rot[2], const float c[3], float out[3]) {
    float x = in[0] - c[0], y = in[1] - c[1], z = in[2] - c[2];
    float x1 = cosf(rot[0]) * x + sinf(rot[0]) * z, z1 = -sinf(rot[0]) * x + cosf(rot[0]) * z;
    float y2 = cosf(rot[1]) * y - sinf(rot[1]) * z1, z2 = sinf(rot[1]) * y + cosf(rot[1]) * z1;
    out[0] = x1 + c[0]; out[1] = y2 + c[1]; out[2] = z2 + c[2];
}

static void quad_rot(int m, const float a[3], const float b[3], const float d[3], const float rot[2],
                     const float c[3]) {
    float ra[3], rb[3], rd[3];
    rot_point(a, rot, c, ra); rot_point(b, rot, c, rb); rot_point(d, rot, c, rd);
    tsb_quad(m, ra, rb, rd);
}

/* a slab: the 6 faces of the box lo..hi, turned; closed: one closed mesh (which the inset
 * moves half a cell into itself, core/alvis_voxel.h), else 6 open quads */
static int slabs_closed;
static void slab_rot(int m, const float lo[3], const float hi[3], const float rot[2], const float c[3]) {
    float v[8][3];
    for (int i = 0; i < 8; i++) {
        float q[3] = {i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]};
        rot_point(q, rot, c, v[i]);
    }
    if (slabs_closed) {
        tsb_hexahedron(m, v, "slab");
        return;
    }
    /* faces as (p0, p1, p3) of the builder's parallelogram; outward by construction */
    tsb_quad(m, v[1], v[3], v[5]); tsb_quad(m, v[4], v[6], v[0]);
    tsb_quad(m, v[2], v[6], v[3]); tsb_quad(m, v[0], v[1], v[4]);
    tsb_quad(m, v[4], v[5], v[6]); tsb_quad(m, v[1], v[0], v[3]);
}

static alvis_scene *room_scene(float thick, const float rot[2], float lift, float side, int ceiling) {
    tsb_reset();
    int wm = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 1);
    int li = tsb_material(1, 1, 1, 6.0f, 6.0f, 6.0f, 0);
    const float c[3] = {0, 1, 0}; /* room: x, z in [-1, 1], y in [0, 2] */
    if (thick <= 0.0f) {
        const float P[8][3] = {{-1, 0, -1}, {1, 0, -1}, {-1, 2, -1}, {1, 2, -1},
                               {-1, 0, 1}, {1, 0, 1}, {-1, 2, 1}, {1, 2, 1}};
        /* inward-facing quads (two-sided material: orientation does not matter) */
        quad_rot(wm, P[4], P[5], P[0], rot, c);             /* floor */
        if (ceiling) quad_rot(wm, P[2], P[3], P[6], rot, c); /* ceiling */
        quad_rot(wm, P[0], P[1], P[2], rot, c);             /* z = -1 */
        quad_rot(wm, P[5], P[4], P[7], rot, c);             /* z = +1 */
        quad_rot(wm, P[4], P[0], P[6], rot, c);             /* x = -1 */
        quad_rot(wm, P[1], P[5], P[3], rot, c);             /* x = +1 */
    } else {
        float t = thick;
        const float S[6][2][3] = {
            {{-1 - t, -t, -1 - t}, {1 + t, 0, 1 + t}},    /* floor */
            {{-1 - t, 2, -1 - t}, {1 + t, 2 + t, 1 + t}}, /* ceiling */
            {{-1 - t, 0, -1 - t}, {1 + t, 2, -1}},        /* z = -1 */
            {{-1 - t, 0, 1}, {1 + t, 2, 1 + t}},          /* z = +1 */
            {{-1 - t, 0, -1}, {-1, 2, 1}},                /* x = -1 */
            {{1, 0, -1}, {1 + t, 2, 1}},                  /* x = +1 */
        };
        for (int s = 0; s < 6; s++)
            if (s != 1 || ceiling) slab_rot(wm, S[s][0], S[s][1], rot, c);
    }
    /* the light: facing down, above the (unturned) ceiling */
    float y = 2.0f + lift;
    float l0[3] = {side - 0.5f, y, -0.5f}, l1[3] = {side + 0.5f, y, -0.5f}, l3[3] = {side - 0.5f, y, 0.5f};
    tsb_quad(li, l0, l1, l3);
    /* the camera inside, looking down at the floor and a wall (turned with the room) */
    float eye0[3] = {0.2f, 1.3f, 0.6f}, at0[3] = {-0.3f, 0.0f, -0.5f}, eye[3], at[3];
    rot_point(eye0, rot, c, eye);
    rot_point(at0, rot, c, at);
    tsb_look_at(eye, at, 1.2f);
    return tsb_finish();
}

#define LW 64
#define LH 48
static float limg[LW * LH * 3];

static double max_value(const float *a, int n) {
    double m = 0;
    for (int i = 0; i < n; i++)
        if (!(a[i] <= m)) m = isfinite(a[i]) ? a[i] : 1e30;
    return m;
}

typedef struct {
    const char *name;
    float thick_cells; /* wall thickness in voxels at the grid's resolution (0: a plane) */
    float rot[2], lift, side;
    int closed; /* each slab one closed mesh: the inset moves it half a cell inward (a wall
                   thinner than a cell turns inside out) */
} leak_case;

/* thickness of one voxel: the grid's cell is the longest extent / (res - 2) */
static float one_cell(int res, float extent) { return extent / (float)(res - 2); }

static const leak_case LEAKS[] = {
    {"planar walls", 0.0f, {0.0f, 0.0f}, 0.3f, 0.0f, 0},
    {"walls one voxel thick", 1.0f, {0.0f, 0.0f}, 0.3f, 0.0f, 0},
    {"planar walls, turned, light at a grazing angle", 0.0f, {0.61f, 0.23f}, 0.25f, 2.1f, 0},
    {"walls one voxel thick, turned, grazing", 1.0f, {0.37f, 0.11f}, 0.2f, 2.3f, 0},
    /* turned so the walls' normals lie along cube diagonals ((1,1,1)-like and (2,1,1)-like:
     * where a thin voxelization is thinnest against the march's steps) */
    {"planar walls, turned to the diagonals, grazing", 0.0f, {0.785f, 0.615f}, 0.25f, 2.2f, 0},
    {"walls one voxel thick, turned to the diagonals, grazing", 1.0f, {0.4636f, 0.4205f}, 0.2f, 2.3f, 0},
    {"closed slabs a fifth of a voxel thick (not moved)", 0.2f, {0.0f, 0.0f}, 0.3f, 0.0f, 1},
    {"closed slabs half a voxel thick", 0.5f, {0.0f, 0.0f}, 0.3f, 0.0f, 1},
    {"closed slabs one voxel thick", 1.0f, {0.0f, 0.0f}, 0.3f, 0.0f, 1},
    {"closed slabs half a voxel thick, turned, grazing", 0.5f, {0.61f, 0.23f}, 0.25f, 2.1f, 1},
    {"closed slabs one voxel thick, turned, grazing", 1.0f, {0.37f, 0.11f}, 0.2f, 2.3f, 1},
    {"closed slabs two voxels thick, turned, grazing", 2.0f, {0.61f, 0.23f}, 0.25f, 2.1f, 1},
    {"closed slabs half a voxel thick, turned to the diagonals, grazing", 0.5f, {0.785f, 0.615f}, 0.25f, 2.2f, 1},
    {"closed slabs one voxel thick, turned to the diagonals, grazing", 1.0f, {0.4636f, 0.4205f}, 0.2f, 2.3f, 1},
};

static alvis_context *ctx;

static void leak_one(const leak_case *lc, int res, int thin, int ceiling, int *lit_control) {
    /* the extent the grid is fitted to: the room's turned box and the light, about 2.2-3.5 m;
     * a cell's size from the finished scene's bounds */
    alvis_scene *sc = room_scene(0.0f, lc->rot, lc->lift, lc->side, ceiling);
    if (!sc) { CHECK(0); return; }
    float ext = 0;
    for (int k = 0; k < 3; k++)
        if (sc->bounds_max[k] - sc->bounds_min[k] > ext) ext = sc->bounds_max[k] - sc->bounds_min[k];
    slabs_closed = lc->closed;
    if (lc->thick_cells > 0) sc = room_scene(lc->thick_cells * one_cell(res, ext), lc->rot, lc->lift, lc->side, ceiling);
    slabs_closed = 0;
    if (!sc) { CHECK(0); return; }
    if (lc->closed) {
        /* the inset is what these rooms test: every slab must be one it moves */
        static unsigned char scratch[1 << 16];
        static float dirs[4096 * 3], thick[TSB_MAX_MESHES];
        uint32_t insets = 0, moved = 0;
        CHECK(sc->vertex_count <= 4096 && alvis_inset_scratch_bytes(sc) <= sizeof scratch);
        CHECK(alvis_scene_inset_dirs(sc, scratch, sizeof scratch, dirs, thick, &insets) == ALVIS_OK);
        CHECK(insets == (uint32_t)(ceiling ? 6 : 5));
        /* the slabs a quarter cell thick or more are moved (in part below 0.75, and those of a
         * cell turned inside out: alvis_inset_depth) */
        alvis_voxel_grid g;
        CHECK(alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, res, NULL, 0, &g) == ALVIS_E_CAPACITY);
        for (uint32_t m = 0; m < sc->mesh_count; m++)
            moved += alvis_inset_depth(thick[m], g.cell) > 0.0f;
        CHECK(moved == (lc->thick_cells >= 0.5f ? insets : 0u));
    }
    alvis_render_params p;
    char err[256] = "";
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, LW, LH, &p);
    p.voxel_res = res;
    p.voxel_thin = thin;
    CHECK(alvis_cpu_render_mt(sc, &p, 2, limg, NULL, err, sizeof err) == ALVIS_OK);
    double cpu = max_value(limg, LW * LH * 3), gl[2] = {-1, -1}, unshadowed;
    /* the control: without visibility the light reaches what the camera sees */
    p.visibility = ALVIS_VISIBILITY_NONE;
    CHECK(alvis_cpu_render_mt(sc, &p, 2, limg, NULL, err, sizeof err) == ALVIS_OK);
    unshadowed = max_value(limg, LW * LH * 3);
    CHECK(unshadowed > 0.05);
    for (int f = 0; ctx && f < 2; f++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.voxel_res = res;
        d.flags = (f ? ALVIS_FLAG_HIER_MARCH : ALVIS_FLAG_FINE_MARCH) |
                  (thin ? ALVIS_FLAG_VOXEL_THIN : ALVIS_FLAG_VOXEL_CONSERVATIVE);
        alvis_renderer *r = NULL;
        if (alvis_renderer_create(&d, &r) != ALVIS_OK || alvis_renderer_set_scene(r, sc) != ALVIS_OK ||
            alvis_renderer_render(r, 0, 0, 0, LW, LH, NULL) != ALVIS_OK ||
            alvis_renderer_read_linear(r, limg, (size_t)LW * LH * 3) != ALVIS_OK) {
            fprintf(stderr, "gles: %s\n", r ? alvis_renderer_last_error(r) : "create failed");
            CHECK(0);
        } else {
            gl[f] = max_value(limg, LW * LH * 3);
        }
        alvis_renderer_destroy(r);
    }
    printf("     %s%s, %d voxels, %s: max radiance cpu %.3g, gles fine %.3g, hierarchical %.3g "
           "(unshadowed %.3g)\n", lc->name, ceiling ? "" : " (no ceiling: control)", res,
           thin ? "thin" : "conservative", cpu, gl[0], gl[1], unshadowed);
    if (ceiling) {
        CHECK(cpu == 0.0);
        CHECK(!ctx || (gl[0] == 0.0 && gl[1] == 0.0));
    } else {
        *lit_control += cpu > 0.01 && (!ctx || (gl[0] > 0.01 && gl[1] > 0.01));
    }
}

static void test_closed_room_no_leak(void) {
    static const int res[] = {128, 512};
    int lit = 0, controls = 0;
    for (int thin = 0; thin < 2; thin++)
        for (size_t i = 0; i < sizeof LEAKS / sizeof LEAKS[0]; i++)
            for (int r = 0; r < 2; r++) {
                leak_one(&LEAKS[i], res[r], thin, 1, &lit);
                /* the control without the ceiling: the unturned rooms (the turned ones see the
                 * light through a wall) */
                if (r == 0 && LEAKS[i].rot[0] == 0.0f) {
                    leak_one(&LEAKS[i], res[r], thin, 0, &lit);
                    controls++;
                }
            }
    CHECK(controls == 10 && lit == controls);
}

int main(void) {
    char err[256];
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        printf("     (no GL context: %s; leak tests on the CPU renderer only)\n", err);
        ctx = NULL;
    }
    RUN(test_closed_form_floors);
    RUN(test_closed_room_no_leak);
    if (ctx) alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
