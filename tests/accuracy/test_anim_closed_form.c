/* Animated closed-form scenes through `alvis render` (BUILD/alvis), every frame against exact
 * truth (Lambert's polygon formula, core/alvis_analytic.h), on the CPU and the GLES backends:
 *   - data/scenes/anim_occluder.gltf: a 0.5 m plate slides under the 1 m light (LINEAR); each
 *     frame's truth is the light minus the plate's projection through the receiver, as the
 *     static closed-form scenes do; every frame must be within the static error bound, which
 *     the same scene unanimated (plate at rest, rendered in process) meets too;
 *   - data/scenes/anim_light.gltf: the light itself moves (CUBICSPLINE) and tilts (STEP); the
 *     floor must be lit where the moved light's closed form says.
 * The key values are the ones data/mkscene.c writes, evaluated here by hand (Hermite with zero
 * tangents, a step), never through core/anim.c. Also: `--frames A:B` split jobs give the frames
 * of one run, byte for byte; the Embree reference on the moved scene. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "alvis_analytic.h"
#include "alvis_cpu.h"
#include "alvis_io.h"
#include "alvis_reference.h"
#include "alvis_render.h"
#include "child.h"
#include "harness.h"

#define W 96
#define H 72
#define FRAMES 6 /* at 2 fps: t = 0, 0.5, 1, 1.5, then the 2 s loop again: 0, 0.5 */
#define PI 3.14159265358979323846
/* Today's static bound for the default preset on a shadowed closed-form floor at this size
 * (the unanimated plate measures 4.1% on the CPU, the animated frames 3.0-4.9%: voxel
 * shadows and the tile filter). */
#define STATIC_BOUND 0.06
#define LIGHT_BOUND 0.01 /* unshadowed: the ratio estimator's F is exact per pixel */

static char bin[512], dir[64];

static int run(const char *args) { return child_run(bin, args, child_path(dir, "err.txt")); }

static const float LIGHT[4][3] = {{-0.5f, 2, -0.5f}, {0.5f, 2, -0.5f}, {0.5f, 2, 0.5f}, {-0.5f, 2, 0.5f}};

/* the camera of the quad_light set-up, built here: eye (0, 3, 4.5) looking at the origin,
 * yfov 50 degrees, square pixels */
static void ray(int i, int j, double o[3], double d[3]) {
    double eye[3] = {0, 3.0, 4.5}, f[3], up[3] = {0, 1, 0}, r[3], u[3], len, th = tan(25.0 * PI / 180.0);
    double x = (2.0 * (i + 0.5) / W - 1.0) * th * (double)W / H, y = (1.0 - 2.0 * (j + 0.5) / H) * th;
    int k;
    for (k = 0; k < 3; k++) f[k] = -eye[k];
    len = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (k = 0; k < 3; k++) f[k] /= len;
    r[0] = f[1] * up[2] - f[2] * up[1]; r[1] = f[2] * up[0] - f[0] * up[2]; r[2] = f[0] * up[1] - f[1] * up[0];
    len = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (k = 0; k < 3; k++) r[k] /= len;
    u[0] = r[1] * f[2] - r[2] * f[1]; u[1] = r[2] * f[0] - r[0] * f[2]; u[2] = r[0] * f[1] - r[1] * f[0];
    for (k = 0; k < 3; k++) {
        o[k] = eye[k];
        d[k] = f[k] + x * r[k] + y * u[k];
    }
    len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (k = 0; k < 3; k++) d[k] /= len;
}

/* ray parameter where it crosses the parallelogram q0, q1, q2, q3 (or -1) */
static double hit_quad(const double o[3], const double d[3], const float q[4][3]) {
    double e1[3], e2[3], n[3], t, p[3], a, b, ee, ff, gg, det, w[3];
    int k;
    for (k = 0; k < 3; k++) { e1[k] = q[1][k] - q[0][k]; e2[k] = q[3][k] - q[0][k]; }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1]; n[1] = e1[2] * e2[0] - e1[0] * e2[2]; n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    det = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
    if (fabs(det) < 1e-12) return -1;
    t = (n[0] * (q[0][0] - o[0]) + n[1] * (q[0][1] - o[1]) + n[2] * (q[0][2] - o[2])) / det;
    for (k = 0; k < 3; k++) { p[k] = o[k] + t * d[k]; w[k] = p[k] - q[0][k]; }
    ee = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2];
    ff = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2];
    gg = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
    a = (w[0] * e1[0] + w[1] * e1[1] + w[2] * e1[2]);
    b = (w[0] * e2[0] + w[1] * e2[1] + w[2] * e2[2]);
    det = ee * gg - ff * ff;
    {
        double s = (a * gg - b * ff) / det, u = (b * ee - a * ff) / det;
        return (t > 0 && s >= -0.02 && s <= 1.02 && u >= -0.02 && u <= 1.02) ? t : -1;
    }
}

/* Expected radiance of the floor under `light` with an optional plate (NULL: none); mask says
 * which pixels are floor seen directly (not the light, not the plate, not the floor's edge). */
static void truth(const float light[4][3], const float (*plate)[3], float *dest, unsigned char *mask) {
    const float n[3] = {0, 1, 0};
    int i, j, k;
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            double o[3], d[3], t;
            float x[3], g, gc = 0.0f;
            size_t p = (size_t)j * W + i;
            ray(i, j, o, d);
            t = d[1] < 0 ? -o[1] / d[1] : -1;
            for (k = 0; k < 3; k++) x[k] = (float)(o[k] + t * d[k]);
            x[1] = 0.0f;
            mask[p] = t > 0 && fabsf(x[0]) < 1.9f && fabsf(x[2]) < 1.9f && hit_quad(o, d, light) < 0 &&
                      (!plate || hit_quad(o, d, (const float(*)[3])plate) < 0);
            g = alvis_polygon_cosine_integral(light, 4, x, n);
            if (plate) {
                float proj[4][3], cut[ALVIS_POLY_MAX][3];
                int v, m;
                for (v = 0; v < 4; v++) { /* central projection from x onto the light's plane y = 2 */
                    float f = (2.0f - x[1]) / (plate[v][1] - x[1]);
                    for (k = 0; k < 3; k++) proj[v][k] = x[k] + (plate[v][k] - x[k]) * f;
                }
                m = alvis_polygon_clip_convex(light, 4, (const float(*)[3])proj, 4, n, cut, ALVIS_POLY_MAX);
                if (m >= 3) gc = alvis_polygon_cosine_integral((const float(*)[3])cut, m, x, n);
            }
            for (k = 0; k < 3; k++) dest[p * 3 + k] = (float)(0.8 / PI * 4.0 * (g - gc));
        }
}

static double rel_rmse_masked(const float *a, const float *b, const unsigned char *m) {
    double num = 0, den = 0;
    int p, k;
    for (p = 0; p < W * H; p++)
        if (m[p])
            for (k = 0; k < 3; k++) {
                double e = (double)a[p * 3 + k] - b[p * 3 + k];
                num += e * e;
                den += (double)b[p * 3 + k] * b[p * 3 + k];
            }
    return den > 0 ? sqrt(num / den) : 1.0;
}

static void plate_at(double dx, float dest[4][3]) {
    const float base[4][3] = {{-0.25f, 1, 0.25f}, {0.25f, 1, 0.25f}, {0.25f, 1, -0.25f}, {-0.25f, 1, -0.25f}};
    int v;
    for (v = 0; v < 4; v++) {
        dest[v][0] = base[v][0] + (float)dx;
        dest[v][1] = base[v][1];
        dest[v][2] = base[v][2];
    }
}

static float expect[W * H * 3];
static unsigned char mask[W * H];

static double frame_error(const char *pattern, int k, const float light[4][3], const float (*plate)[3]) {
    char path[512], err[256];
    alvis_image img;
    double e;
    snprintf(path, sizeof path, pattern, dir, k);
    if (alvis_pfm_read(path, &img, err, sizeof err) != ALVIS_OK || img.width != W || img.height != H) {
        fprintf(stderr, "%s\n", err);
        return 1.0;
    }
    truth(light, plate, expect, mask);
    e = rel_rmse_masked(img.rgb, expect, mask);
    alvis_image_free(&img);
    return e;
}

/* the scene without its animation (plate at rest, x = 0), in process: today's static error */
static double static_error(void) {
    alvis_scene sc;
    alvis_render_params p;
    char err[256];
    float plate[4][3];
    static float img[W * H * 3];
    double e = 1.0;
    if (alvis_scene_import("data/scenes/anim_occluder.gltf", &sc, err, sizeof err) != ALVIS_OK) return 1.0;
    alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
    if (alvis_cpu_render_mt(&sc, &p, 2, img, NULL, err, sizeof err) == ALVIS_OK) {
        plate_at(0.0, plate);
        truth(LIGHT, (const float(*)[3])plate, expect, mask);
        e = rel_rmse_masked(img, expect, mask);
    }
    alvis_scene_free(&sc);
    return e;
}

static int gles_ok;

static void test_moving_occluder(void) {
    const char *backends[2] = {"cpu", "gles"};
    double e0 = static_error();
    int b, k;
    fprintf(stderr, "  anim_occluder: static (plate at rest) rel RMSE %.4f, bound %.2f\n", e0, STATIC_BOUND);
    CHECK(e0 < STATIC_BOUND);
    for (b = 0; b < 2; b++) {
        char args[1024];
        double emax = 0.0;
        if (b == 1 && !gles_ok) continue;
        snprintf(args, sizeof args,
                 "render data/scenes/anim_occluder.gltf --backend %s --size %dx%d --fps 2 "
                 "--frames 0:%d --out %s/o%s_%%04d.pfm --quiet", backends[b], W, H, FRAMES, dir, backends[b]);
        CHECK(run(args) == 0);
        for (k = 0; k < FRAMES; k++) {
            char pattern[64];
            float plate[4][3];
            double t = fmod(k / 2.0, 2.0), e; /* looped */
            plate_at(-0.8 + 1.6 * (t < 2.0 ? t / 2.0 : 1.0), plate);
            snprintf(pattern, sizeof pattern, "%%s/o%s_%%04d.pfm", backends[b]);
            e = frame_error(pattern, k, LIGHT, (const float(*)[3])plate);
            fprintf(stderr, "  anim_occluder %s frame %d (t = %.1f s, plate x = %+.2f): rel RMSE %.4f\n",
                    backends[b], k, t, plate[0][0] + 0.25, e);
            CHECK(e < STATIC_BOUND);
            if (e > emax) emax = e;
        }
        /* the shadow really moves: frame 0's truth is not frame 3's image */
        {
            float plate[4][3];
            char pattern[64];
            plate_at(-0.8, plate);
            snprintf(pattern, sizeof pattern, "%%s/o%s_%%04d.pfm", backends[b]);
            CHECK(frame_error(pattern, 3, LIGHT, (const float(*)[3])plate) > 2.0 * emax);
        }
    }
}

/* node matrix T(x(t)) * R_x(step): rest corners rotated about +X by 20 degrees once t >= 1 */
static void light_at(double t, float dest[4][3]) {
    double s = t < 2.0 ? t / 2.0 : 1.0, x = -0.8 + 1.6 * (3 * s * s - 2 * s * s * s);
    double a = t >= 1.0 ? 20.0 * PI / 180.0 : 0.0, c = cos(a), sn = sin(a);
    int v;
    for (v = 0; v < 4; v++) {
        double y = LIGHT[v][1], z = LIGHT[v][2];
        dest[v][0] = (float)(LIGHT[v][0] + x);
        dest[v][1] = (float)(c * y - sn * z);
        dest[v][2] = (float)(sn * y + c * z);
    }
}

static void test_moving_light(void) {
    const char *backends[2] = {"cpu", "gles"};
    int b, k;
    for (b = 0; b < 2; b++) {
        char args[1024], pattern[64];
        if (b == 1 && !gles_ok) continue;
        snprintf(args, sizeof args,
                 "render data/scenes/anim_light.gltf --backend %s --size %dx%d --fps 2 "
                 "--frames 0:%d --out %s/l%s_%%04d.pfm --quiet", backends[b], W, H, FRAMES, dir, backends[b]);
        CHECK(run(args) == 0);
        snprintf(pattern, sizeof pattern, "%%s/l%s_%%04d.pfm", backends[b]);
        for (k = 0; k < FRAMES; k++) {
            float light[4][3], still[4][3];
            double e, e_still;
            light_at(fmod(k / 2.0, 2.0), light); /* looped */
            light_at(0.0, still);
            e = frame_error(pattern, k, (const float(*)[3])light, NULL);
            e_still = frame_error(pattern, k, (const float(*)[3])still, NULL);
            fprintf(stderr, "  anim_light %s frame %d: rel RMSE %.4f against the moved light, %.4f against the light at rest\n",
                    backends[b], k, e, e_still);
            CHECK(e < LIGHT_BOUND);
            if (k % 4) CHECK(e_still > 10.0 * LIGHT_BOUND);
        }
    }
}

/* The Embree reference on the scene moved by the API (alvis_scene_anim_apply at t = 1.5 s: the
 * light slid and tilted): it reads the moved positions and light rectangle, so it too lights
 * the floor where the closed form says. */
static void test_reference_moved_light(void) {
    alvis_scene sc;
    alvis_scene_anim *a = NULL;
    alvis_reference_desc d;
    char err[512];
    float light[4][3];
    static float img[W * H * 3];
    double e;
    CHECK(alvis_scene_import_animated("data/scenes/anim_light.gltf", &sc, &a, err, sizeof err) == ALVIS_OK);
    if (!a) return;
    CHECK(alvis_scene_anim_apply(&sc, a, 1.5, err, sizeof err) == ALVIS_OK);
    memset(&d, 0, sizeof d);
    d.width = W;
    d.height = H;
    d.passes = 2;
    d.strata = 16;
    d.threads = 2;
    CHECK(alvis_reference_render(&sc, &d, img, NULL, NULL, err, sizeof err) == ALVIS_OK);
    light_at(1.5, light);
    truth((const float(*)[3])light, NULL, expect, mask);
    e = rel_rmse_masked(img, expect, mask);
    fprintf(stderr, "  anim_light reference at t = 1.5 s: rel RMSE %.4f\n", e);
    CHECK(e < LIGHT_BOUND);
    alvis_scene_anim_free(a);
    alvis_scene_free(&sc);
}

/* --frames 2:4 and 4:5 in separate processes are frames 2..4 of the whole run */
static void test_split_frames(void) {
    char args[1024], a[512], s[512];
    int k;
    snprintf(args, sizeof args, "render data/scenes/anim_occluder.gltf --backend cpu --size %dx%d --fps 2 "
             "--frames 2:4 --out %s/split_%%04d.pfm --quiet", W, H, dir);
    CHECK(run(args) == 0);
    snprintf(args, sizeof args, "render data/scenes/anim_occluder.gltf --backend cpu --size %dx%d --fps 2 "
             "--frames 4:5 --out %s/split_%%04d.pfm --quiet", W, H, dir);
    CHECK(run(args) == 0);
    for (k = 2; k < 5; k++) {
        snprintf(a, sizeof a, "%s/ocpu_%04d.pfm", dir, k);
        snprintf(s, sizeof s, "%s/split_%04d.pfm", dir, k);
        CHECK(child_files_equal(a, s));
    }
    snprintf(a, sizeof a, "%s/ocpu_0002.pfm", dir);
    snprintf(s, sizeof s, "%s/ocpu_0003.pfm", dir);
    CHECK(!child_files_equal(a, s));
}

int main(int argc, char **argv) {
    char cmd[1024];
    (void)argc;
    /* BUILD/tests/accuracy/test_anim_closed_form -> BUILD/alvis */
    if (!child_find_bin(argv[0], "/tests/accuracy/", bin, sizeof bin)) return 0;
    snprintf(dir, sizeof dir, "/tmp/alvis_anim_cf_XXXXXX");
    if (!mkdtemp(dir)) return 1;
    snprintf(cmd, sizeof cmd, "render data/scenes/quad_light.gltf --size 8x8 --out %s/probe.pfm --quiet", dir);
    gles_ok = run(cmd) == 0;
    if (!gles_ok) fprintf(stderr, "  (no GLES context here: the CPU backend only)\n");
    RUN(test_moving_occluder);
    RUN(test_moving_light);
    RUN(test_split_frames);
    RUN(test_reference_moved_light);
    child_rm_tree(dir);
    TEST_MAIN_END();
}
