/* GLES renderer on llvmpipe through EGL surfaceless: voxel grids equal core's CPU voxelizer bit
 * for bit (fragment and compute paths), an unoccluded floor matches Lambert's polygon formula,
 * the app-texture light path matches the CPU-pixels path, skipping never changes the image. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_analytic.h"
#include "alvis_context.h"
#include "alvis_voxel.h"
#include "gles_vs_cpu.h"
#include "harness.h"
#include "renderer_internal.h"

static alvis_context *ctx;

/* The GLES grid equals core's of the same scene bit for bit; with the inset (the default: the
 * scene's box, sphere and pole are closed; the pole, thinner than a cell, is not moved) core's
 * voxelizer is fed alvis_scene_inset_apply's positions, with ALVIS_FLAG_NO_INSET the scene's
 * own. */
static void voxels_equal(alvis_voxelizer which, int thin, int inset) {
    static unsigned char scratch[1 << 20];
    static float dirs[TSB_MAX_VERTS * 3], moved[TSB_MAX_VERTS * 3], thick[TSB_MAX_MESHES];
    alvis_scene *s = build_scene(1, 4.0f), cs;
    CHECK(s != NULL);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxelizer = which;
    d.voxel_res = 64;
    d.flags = ALVIS_FLAG_NO_COARSE | (thin ? ALVIS_FLAG_VOXEL_THIN : ALVIS_FLAG_VOXEL_CONSERVATIVE) |
              (inset ? 0u : ALVIS_FLAG_NO_INSET);
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    float *img = render(r, 32, 24, NULL);
    CHECK(img != NULL);
    alvis_voxel_grid g, c;
    size_t cap = 1u << 22;
    uint32_t *gw = calloc(cap, 4), *cw = calloc(cap, 4);
    CHECK(alvis_gles__read_voxels(r, gw, cap, &g) == ALVIS_OK);
    CHECK(alvis_voxel_grid_setup(s->bounds_min, s->bounds_max, 64, cw, cap, &c) == ALVIS_OK);
    alvis_voxel_clear(&c);
    c.thin = thin;
    CHECK(g.thin == thin);
    cs = *s;
    if (inset) {
        uint32_t n = 0;
        CHECK(alvis_scene_inset_dirs(s, scratch, sizeof scratch, dirs, thick, &n) == ALVIS_OK && n == 3);
        alvis_scene_inset_apply(s, dirs, thick, c.cell, moved);
        cs.positions = moved;
    }
    CHECK(alvis_voxelize_triangles(&c, &cs, 0, s->triangle_count) == ALVIS_OK);
    CHECK(g.word_count == c.word_count);
    CHECK(!memcmp(g.res, c.res, sizeof g.res));
    size_t diff = 0, set = 0;
    for (size_t i = 0; i < c.word_count && i < g.word_count; i++) {
        uint32_t x = gw[i] ^ cw[i];
        while (x) { diff += x & 1u; x >>= 1; }
        uint32_t y = cw[i];
        while (y) { set += y & 1u; y >>= 1; }
    }
    printf("     %s voxelizer, %s, %s: %zu set voxels, %zu differ\n",
           which == ALVIS_VOXELIZER_FRAGMENT ? "fragment" : "compute", thin ? "thin" : "conservative",
           inset ? "inset" : "at the surface", set, diff);
    CHECK(set > 1000);
    CHECK(diff == 0);
    free(gw);
    free(cw);
    free(img);
    alvis_renderer_destroy(r);
}

static void test_voxels_fragment(void) {
    for (int i = 0; i < 4; i++) voxels_equal(ALVIS_VOXELIZER_FRAGMENT, i & 1, i >> 1);
}
static void test_voxels_compute(void) {
    for (int i = 0; i < 4; i++) voxels_equal(ALVIS_VOXELIZER_COMPUTE, i & 1, i >> 1);
}

/* Unoccluded floor: each floor pixel vs albedo/pi * L * G(light, x, n) (Lambert). The VPL
 * point term with 256 VPLs over a 1 m light 2 m away is accurate to well under 0.1%. With the
 * ratio estimator the unshadowed part is exact per pixel: bound 0.5% (float G-buffer
 * positions). The paper's filter averages the lighting over the 4x4 tile window, a blur of its
 * gradient that shrinks with resolution (measured 5% at 64x48, 2% at 160x120): bound 3% at
 * 160x120. */
static void floor_analytic(unsigned flags, int w, int h, double bound) {
    alvis_scene *s = build_scene(0, 4.0f);
    CHECK(s != NULL);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.flags = flags;
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    float *img = render(r, w, h, NULL);
    CHECK(img != NULL);
    if (!img) return;
    const alvis_light *L = &s->lights[0];
    float poly[4][3];
    for (int k = 0; k < 3; k++) {
        poly[0][k] = L->origin[k];
        poly[1][k] = L->origin[k] + L->edge_s[k];
        poly[2][k] = L->origin[k] + L->edge_s[k] + L->edge_t[k];
        poly[3][k] = L->origin[k] + L->edge_t[k];
    }
    double se = 0, sr = 0;
    int n = 0;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            float o[3], dir[3];
            alvis_camera_ray(&s->camera, w, h, i + 0.5f, j + 0.5f, o, dir);
            if (!(dir[1] < -1e-3f)) continue;
            float t = -o[1] / dir[1];
            float x[3] = {o[0] + t * dir[0], 0.0f, o[2] + t * dir[2]};
            if (fabsf(x[0]) > 1.9f || fabsf(x[2]) > 1.9f) continue;
            const float nx[3] = {0, 1, 0};
            double expect = 0.8 / 3.14159265358979 * 4.0 *
                            alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, nx);
            double got = img[((size_t)j * w + i) * 3 + 1];
            se += (got - expect) * (got - expect);
            sr += expect;
            n++;
        }
    double rel = n ? sqrt(se / n) / (sr / n) : 1.0;
    printf("     unoccluded floor, %s, %dx%d: %d pixels, relative RMSE %.4f\n",
           flags & ALVIS_FLAG_NO_RATIO ? "paper filter" : "ratio estimator", w, h, n, rel);
    CHECK(n > 500);
    CHECK(rel < bound);
    free(img);
    alvis_renderer_destroy(r);
}

static void test_floor_analytic(void) {
    floor_analytic(ALVIS_FLAG_RATIO, 64, 48, 0.005);
    floor_analytic(ALVIS_FLAG_NO_RATIO, 160, 120, 0.03);
}

/* The app's own texture (RGBA8, sRGB-encoded) gives the same image as the same content handed
 * as linear CPU pixels (the shaders' sRGB decode equals the formula up to float rounding), and
 * a uniform colour c on the light gives exactly c times the untextured image. */
static void test_app_texture(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    /* float targets: the bounds below are float rounding against the image mean, and the
     * light's own pixels (emission 4) round to 1e-3 relative in auto's RGBA16F output */
    d.targets = ALVIS_TARGETS_FLOAT;
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    float *white = render(r, 48, 36, NULL);
    int tw = 16, th = 16;
    unsigned char px[16 * 16 * 4];
    for (int i = 0; i < tw * th; i++) {
        px[i * 4 + 0] = 200;
        px[i * 4 + 1] = 120;
        px[i * 4 + 2] = 40;
        px[i * 4 + 3] = 255;
    }
    GLuint tex;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, tw, th);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, tw, th, GL_RGBA, GL_UNSIGNED_BYTE, px);
    CHECK(alvis_renderer_set_light_texture(r, 0, tex, tw, th, ALVIS_TEXTURE_SRGB) == ALVIS_OK);
    float *a = render(r, 48, 36, NULL);
    float lin[16 * 16 * 3];
    for (int i = 0; i < tw * th; i++)
        for (int c = 0; c < 3; c++) {
            double v = px[i * 4 + c] / 255.0;
            lin[i * 3 + c] = (float)(v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4));
        }
    CHECK(alvis_renderer_set_light_pixels(r, 0, lin, tw, th) == ALVIS_OK);
    float *b = render(r, 48, 36, NULL);
    CHECK(a && b);
    if (a && b) {
        double maxrel = 0, mean = 0;
        for (int i = 0; i < 48 * 36 * 3; i++) mean += b[i];
        mean /= 48 * 36 * 3;
        for (int i = 0; i < 48 * 36 * 3; i++) {
            double e = fabs(a[i] - b[i]) / (mean > 0 ? mean : 1);
            if (e > maxrel) maxrel = e;
        }
        printf("     app texture vs pixels: mean %.4f, max abs diff / mean = %.2e\n", mean, maxrel);
        CHECK(mean > 0.003);
        CHECK(maxrel < 1e-3);
        double maxc = 0;
        for (int i = 0; i < 48 * 36; i++)
            for (int c = 0; c < 3; c++) {
                size_t e = (size_t)i * 3 + (size_t)c;
                double want = white ? white[e] * lin[c] : 0;
                double dev = fabs(b[e] - want) / (mean > 0 ? mean : 1);
                if (dev > maxc) maxc = dev;
            }
        printf("     coloured light vs white light x colour: max diff / mean = %.2e\n", maxc);
        CHECK(white && maxc < 1e-3);
    }
    free(white);
    glDeleteTextures(1, &tex);
    free(a);
    free(b);
    alvis_renderer_destroy(r);
}

/* The app's GL state does not leak into the passes: with a scissor, blending, a colour mask
 * and culling left on, the frame is the same. */
static void test_app_state(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.flags = ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE; /* (classes: test_dynamic_mesh) */
    alvis_renderer *r = make(s, &d), *q = make(s, &d);
    CHECK(r && q);
    if (!r || !q) return;
    float *a = render(r, 40, 30, NULL);
    /* a second renderer, so nothing of a's frame is left in its targets */
    glEnable(GL_SCISSOR_TEST);
    glScissor(0, 0, 5, 5);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ZERO, GL_ONE);
    glColorMask(GL_FALSE, GL_TRUE, GL_FALSE, GL_FALSE);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_FRONT_AND_BACK);
    glDepthMask(GL_FALSE);
    float *b = render(q, 40, 30, NULL);
    CHECK(a && b && !memcmp(a, b, 40 * 30 * 12));
    GLboolean mask[4];
    glGetBooleanv(GL_COLOR_WRITEMASK, mask);
    CHECK(!glIsEnabled(GL_SCISSOR_TEST) && !glIsEnabled(GL_BLEND) && mask[0] && mask[3]);
    glCullFace(GL_BACK);
    free(a);
    free(b);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

/* A renderer that skips what did not change (r) and one that recomputes everything (q), with
 * the coarse classes built inline every frame (classes 1: seconds a frame at 512 voxels) or
 * without them (they only skip steps, so r, which may use its own, must equal q either way). */
static int skip_pair_classes(const alvis_scene *s, alvis_renderer **r, alvis_renderer **q,
                             int classes) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    *r = make(s, &d);
    d.flags = ALVIS_FLAG_NO_SKIP | (classes ? 0u : ALVIS_FLAG_NO_COARSE);
    *q = make(s, &d);
    CHECK(*r && *q);
    return *r && *q;
}

static int skip_pair(const alvis_scene *s, alvis_renderer **r, alvis_renderer **q) {
    return skip_pair_classes(s, r, q, 0);
}

/* Nothing changed: the second frame is the first again (reused), and with skipping disabled
 * the image is identical. */
static void test_skip_identical(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer *r, *q;
    if (!skip_pair(s, &r, &q)) return;
    alvis_frame_stats st1, st2, st3;
    float *a = render(r, 40, 30, &st1);
    float *b = render(r, 40, 30, &st2);
    float *c = render(q, 40, 30, &st3);
    CHECK(a && b && c);
    CHECK(st1.frame_reused == 0 && st1.voxelized == 1);
    CHECK(st2.frame_reused == 1);
    CHECK(st3.frame_reused == 0);
    if (a && b && c) {
        CHECK(!memcmp(a, b, 40 * 30 * 12));
        CHECK(!memcmp(a, c, 40 * 30 * 12));
    }
    /* a camera move is not skipped, and does not re-voxelize */
    alvis_camera cam = s->camera;
    cam.world[12] += 0.1f;
    CHECK(alvis_renderer_set_camera(r, &cam) == ALVIS_OK);
    float *e = render(r, 40, 30, &st2);
    CHECK(e && st2.frame_reused == 0 && st2.voxelized == 0);
    free(a);
    free(b);
    free(c);
    free(e);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

/* Bad calls get a status and a message, never a crash. */
static void test_errors(void) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    alvis_renderer *r = NULL;
    CHECK(alvis_renderer_create(&d, &r) == ALVIS_OK);
    if (!r) return;
    float px[3] = {1, 1, 1};
    CHECK(alvis_renderer_render(r, 0, 0, 0, 8, 8, NULL) == ALVIS_E_ARGUMENT);
    CHECK(strstr(alvis_renderer_last_error(r), "no scene") != NULL);
    alvis_scene *s = build_scene(0, 4.0f);
    CHECK(alvis_renderer_set_scene(r, s) == ALVIS_OK);
    CHECK(alvis_renderer_set_light_pixels(r, 5, px, 1, 1) == ALVIS_E_NOT_FOUND);
    CHECK(alvis_renderer_render(r, 0, 0, 0, 0, 8, NULL) == ALVIS_E_LIMIT);
    CHECK(alvis_renderer_render(r, 0, 0, 0, 100000, 8, NULL) == ALVIS_E_LIMIT);
    float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, NAN, 1};
    CHECK(alvis_renderer_set_mesh_transform(r, 0, m) == ALVIS_E_NON_FINITE);
    alvis_renderer_destroy(r);
}

/* The GLES image equals the core CPU renderer's (same VPLs, subsets, offsets, grid, classes):
 * tolerance justified in gles_vs_cpu.h. Both presets' paths: default (ratio estimator) and the
 * paper's filter, plus brute (1x1). */
static void test_matches_cpu(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    const unsigned flags[3] = {0, ALVIS_FLAG_NO_RATIO, ALVIS_FLAG_NO_FILTER};
    for (int c = 0; c < 3; c++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.flags = flags[c];
        d.vpls = 64;
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) return;
        float *img = render(r, 64, 48, NULL);
        CHECK(img != NULL);
        if (img) CHECK(gles_vs_cpu(s, &d, img, 64, 48, "egl"));
        free(img);
        alvis_renderer_destroy(r);
    }
    /* every VPL at every pixel with 1536 VPLs: more loop iterations than llvmpipe runs in one
     * invocation, so the gather must split into passes to stay equal to the CPU (unsplit, the
     * marches were cut short and the image departed from the CPU's: that equality is the test) */
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = 1536;
    d.tile_w = d.tile_h = 1;
    /* targets auto: this checks the split into passes, which at 512 voxels takes RGBA32F (the
     * many passes' sum in half floats drifts: bias -0.7% against the CPU; doc/design-notes.md) */
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    float *img = render(r, 32, 24, NULL);
    CHECK(img && gles_vs_cpu(s, &d, img, 32, 24, "egl, 1536 VPLs a pixel"));
    alvis_memory_plan mp; /* the passes took RGBA32F */
    CHECK(alvis_renderer_memory_plan(r, &mp) == ALVIS_OK && mp.targets == ALVIS_TARGETS_FLOAT);
    free(img);
    alvis_renderer_destroy(r);
}

/* The visibility cache is exact: a frame whose light content changed (same VPL positions)
 * reads the cached bits instead of marching, and equals a renderer that marches everything
 * (NO_SKIP) bit for bit. An all-black frame is black (no gather at all). */
static void test_vis_cache_exact(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer *r, *q;
    if (!skip_pair(s, &r, &q)) return;
    float px[8 * 8 * 3], dark[8 * 8 * 3];
    for (int i = 0; i < 64; i++)
        for (int c = 0; c < 3; c++) {
            px[i * 3 + c] = 0.2f + 0.8f * (float)((i * 7 + c * 3) % 11) / 10.0f;
            dark[i * 3 + c] = 0.0f;
        }
    alvis_frame_stats st;
    float *a0 = render(r, 40, 30, &st);
    CHECK(st.vis_cached == 0);
    CHECK(alvis_renderer_set_light_pixels(r, 0, px, 8, 8) == ALVIS_OK);
    float *a1 = render(r, 40, 30, &st);
    CHECK(st.vis_cached == 1 && st.vpls_reselected == 1);
    CHECK(alvis_renderer_set_light_pixels(q, 0, px, 8, 8) == ALVIS_OK);
    float *b1 = render(q, 40, 30, &st);
    CHECK(st.vis_cached == 0);
    CHECK(a1 && b1 && !memcmp(a1, b1, 40 * 30 * 12));
    CHECK(a0 && a1 && memcmp(a0, a1, 40 * 30 * 12)); /* the content did change the image */
    CHECK(alvis_renderer_set_light_pixels(r, 0, dark, 8, 8) == ALVIS_OK);
    float *z = render(r, 40, 30, &st);
    int nonzero = 0;
    for (int i = 0; z && i < 40 * 30 * 3; i++) nonzero += z[i] != 0.0f;
    CHECK(z && nonzero == 0);
    free(a0);
    free(a1);
    free(b1);
    free(z);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

/* A frame that marches writes the visibility cache even while the camera keeps moving, so the
 * frame after the last move is cached; with over 10% of the VPLs dark it does not (writing
 * would march them), and the next frame marches again. Every frame equals NO_SKIP. */
static void test_vis_cache_policy(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    for (int dark = 0; dark < 2; dark++) {
        alvis_renderer *r, *q;
        if (!skip_pair(s, &r, &q)) return;
        float px[2][8 * 8 * 3];
        for (int i = 0; i < 64; i++)
            for (int c = 0; c < 3; c++) {
                /* dark: the left quarter of the light black (16 of 64 texels) */
                float v = dark && i % 8 < 2 ? 0.0f : 0.3f + 0.7f * (float)((i * 3 + c) % 5) / 4.0f;
                px[0][i * 3 + c] = v;
                px[1][i * 3 + c] = v * 0.5f;
            }
        for (int f = 0; f < 4; f++) {
            alvis_frame_stats st;
            if (f < 3) { /* the camera moves on frames 0..2, then holds */
                alvis_camera cam = s->camera;
                cam.world[12] += 0.03f * (float)f;
                CHECK(alvis_renderer_set_camera(r, &cam) == ALVIS_OK);
                CHECK(alvis_renderer_set_camera(q, &cam) == ALVIS_OK);
            }
            CHECK(alvis_renderer_set_light_pixels(r, 0, px[f & 1], 8, 8) == ALVIS_OK);
            CHECK(alvis_renderer_set_light_pixels(q, 0, px[f & 1], 8, 8) == ALVIS_OK);
            float *a = render(r, 40, 30, &st), *b = render(q, 40, 30, NULL);
            CHECK(a && b && !memcmp(a, b, 40 * 30 * 12));
            /* frame 3: cached after the moving frame 2 wrote it, unless dark */
            CHECK(st.vis_cached == (f == 3 && !dark));
            free(a);
            free(b);
        }
        alvis_renderer_destroy(r);
        alvis_renderer_destroy(q);
    }
}

/* Moving geometry: every frame re-voxelizes (a dynamic mesh only its own triangles), the
 * voxel grid equals re-voxelizing everything bit for bit, classification is deferred while it
 * keeps moving (it would not pay), and each frame equals a renderer that recomputes
 * everything (with classes inline every frame for the flagged box, without for the other)
 * bit for bit; the shadow moves with the box. */
static void dynamic_mesh(int flagged) {
    alvis_scene *s = build_scene(1, 4.0f);
    /* flagged: the box is a dynamic mesh, so only its 12 triangles are voxelized again on top
     * of the static meshes' kept voxels; unflagged: moving it re-voxelizes everything */
    s->meshes[2].dynamic = flagged;
    alvis_renderer *r, *q;
    /* flagged: against a reference that classifies every frame (NO_SKIP with classes) */
    if (!skip_pair_classes(s, &r, &q, flagged)) return;
    size_t cap = 1u << 23; /* a 512-voxel grid (the presets since issue 15) is 4M words */
    uint32_t *wr = calloc(cap, 4), *wq = calloc(cap, 4);
    float *prev = NULL;
    for (int k = 0; k < 4; k++) {
        float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.15f * (float)k, 0, 0, 1};
        alvis_frame_stats st, st2;
        CHECK(alvis_renderer_set_mesh_transform(r, 2, m) == ALVIS_OK); /* the box */
        CHECK(alvis_renderer_set_mesh_transform(q, 2, m) == ALVIS_OK);
        float *a = render(r, 40, 30, &st), *b = render(q, 40, 30, &st2);
        CHECK(a && b);
        CHECK(st.voxelized == 1 && st.classify_deferred == 1 && st.classified == 0);
        CHECK(st2.classified == flagged);
        /* the first frame builds the static voxels too */
        CHECK(st.triangles_voxelized == (flagged && k > 0 ? 12u : st2.triangles_voxelized));
        if (flagged) CHECK(st2.triangles_voxelized > 12u);
        alvis_voxel_grid gr, gq;
        CHECK(wr && wq && alvis_gles__read_voxels(r, wr, cap, &gr) == ALVIS_OK &&
              alvis_gles__read_voxels(q, wq, cap, &gq) == ALVIS_OK);
        CHECK(gr.word_count == gq.word_count && !memcmp(wr, wq, gr.word_count * 4));
        if (a && b) CHECK(!memcmp(a, b, 40 * 30 * 12));
        if (prev && a) CHECK(memcmp(prev, a, 40 * 30 * 12) != 0);
        free(prev);
        free(b);
        prev = a;
    }
    /* at rest, with the camera moving (every frame marches): the third march of this
     * geometry classifies, and the image still equals the renderer that classified every
     * frame */
    for (int k = 1; k <= 3; k++) {
        alvis_frame_stats st, st2;
        alvis_camera cam = s->camera;
        cam.world[13] += 0.01f * (float)k;
        CHECK(alvis_renderer_set_camera(r, &cam) == ALVIS_OK);
        CHECK(alvis_renderer_set_camera(q, &cam) == ALVIS_OK);
        float *c = render(r, 40, 30, &st), *d = render(q, 40, 30, &st2);
        CHECK(st.voxelized == 0 && st.classified == (k == 2) && st.classify_deferred == (k < 2));
        CHECK(c && d && !memcmp(c, d, 40 * 30 * 12));
        free(c);
        free(d);
    }
    free(prev);
    free(wr);
    free(wq);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

static void test_dynamic_mesh(void) {
    dynamic_mesh(0);
    dynamic_mesh(1);
}

/* Where F cannot be interpolated, the filter lists the pixels and a compute pass evaluates F
 * there (fragment SSBOs); without them the filter evaluates it itself. Both give the same
 * image, and it has such pixels (the light's edge, the occluders' silhouettes). */
static void test_fallback_list(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.flags = ALVIS_FLAG_PROFILE; /* stats.f_listed */
    alvis_renderer *r = make(s, &d);
    d.flags |= ALVIS_FLAG_F_IN_FILTER; /* the path of a driver without fragment SSBOs */
    alvis_renderer *q = make(s, &d);
    CHECK(r && q);
    if (!r || !q) return;
    alvis_frame_stats sr, sq;
    memset(&sr, 0, sizeof sr);
    memset(&sq, 0, sizeof sq);
    float *a = render(r, 64, 48, &sr), *b = render(q, 64, 48, &sq);
    CHECK(a && b);
    if (a && b) {
        uint32_t listed = sr.f_listed;
        CHECK(sq.f_listed == 0); /* evaluated in the filter */
        double worst = 0.0;
        for (int i = 0; i < 64 * 48 * 3; i++) {
            double e = fabs((double)a[i] - b[i]) / (fabs((double)b[i]) + 1e-6);
            if (e > worst) worst = e;
        }
        printf("     %u pixels evaluate F; listed vs in the filter: max relative difference %.2g\n",
               listed, worst);
        CHECK(listed > 20 && listed < 64 * 48 / 2);
        CHECK(worst < 1e-5);
    }
    free(a);
    free(b);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

/* F's interpolation test (ALVIS_F_INTERP_MIN_WEIGHT 0.9; ALVIS_FLAG_F_STRICT the 0.99 of
 * before): under each, GLES equals the CPU path, the strict one evaluates F at more pixels
 * (the sphere's curve and the grazing floor interpolate under 0.9), and what the test changes
 * in the image is what it changes in the CPU's: the GLES difference of the two images against
 * the CPU's, within 10% of its size (0 would mean the flag does not reach the shader). */
static void test_f_interp(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    CHECK(s != NULL);
    if (!s) return;
    enum { W = 256, H = 192 };
    float *g[2] = {NULL, NULL}, *c[2] = {NULL, NULL};
    uint32_t listed[2] = {0, 0};
    for (int k = 0; k < 2; k++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.vpls = 64;
        d.flags = ALVIS_FLAG_PROFILE | (k ? ALVIS_FLAG_F_STRICT : 0u);
        /* float targets: the two images differ by F's interpolation alone, which half
         * targets' rounding (auto since issue 18) would drown in this difference test */
        d.targets = ALVIS_TARGETS_FLOAT;
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) return;
        alvis_frame_stats st;
        memset(&st, 0, sizeof st);
        g[k] = render(r, W, H, &st);
        listed[k] = st.f_listed;
        alvis_renderer_destroy(r);
        CHECK(g[k] && gles_vs_cpu(s, &d, g[k], W, H, k ? "egl, F strict" : "egl, F default"));
        alvis_render_params p;
        alvis_render_stats cs;
        char err[256];
        alvis_desc_params(&d, W, H, &p);
        CHECK(p.f_interp_strict == k);
        c[k] = malloc((size_t)W * H * 12);
        CHECK(c[k] && alvis_cpu_render_mt(s, &p, 0, c[k], &cs, err, sizeof err) == ALVIS_OK);
    }
    if (g[0] && g[1] && c[0] && c[1]) {
        double dd = 0, dc = 0;
        for (int i = 0; i < W * H * 3; i++) {
            double a = (double)g[1][i] - g[0][i], b = (double)c[1][i] - c[0][i];
            dd += fabs(a - b);
            dc += fabs(b);
        }
        printf("     F evaluated at %u pixels (strict: %u); strict - default: CPU sum %.4g, GLES "
               "off it by %.2g of that\n", listed[0], listed[1], dc, dc > 0 ? dd / dc : 0.0);
        CHECK(listed[1] > listed[0] && listed[0] > 0);
        CHECK(dc > 0 && dd <= 0.1 * dc);
    }
    for (int k = 0; k < 2; k++) {
        free(g[k]);
        free(c[k]);
    }
}

/* The G-buffer is kept while camera and geometry hold: a new light frame redraws only the
 * pixels each emissive mesh won (stencil), and the image equals drawing everything again
 * (NO_SKIP) bit for bit. The camera looks up at two lights' fronts, a box in front of one, so
 * kept pixels, redrawn lights and an occluded part of a light are all on screen. */
static void test_gbuffer_kept(void) {
    tsb_reset();
    int fl = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    int la = tsb_material(1, 1, 1, 3, 3, 3, 0), lb = tsb_material(1, 1, 1, 2, 2, 2, 0);
    int ob = tsb_material(0.6f, 0.5f, 0.4f, 0, 0, 0, 0);
    const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    tsb_quad(fl, f0, f1, f3);
    const float a0[3] = {-1.2f, 2, -0.5f}, a1[3] = {-0.2f, 2, -0.5f}, a3[3] = {-1.2f, 2, 0.5f};
    tsb_quad(la, a0, a1, a3);
    const float b0[3] = {0.2f, 2, -0.5f}, b1[3] = {1.2f, 2, -0.5f}, b3[3] = {0.2f, 2, 0.5f};
    tsb_quad(lb, b0, b1, b3);
    const float lo[3] = {-0.9f, 1.2f, 0.6f}, hi[3] = {-0.4f, 1.6f, 1.0f};
    tsb_box(ob, lo, hi);
    const float eye[3] = {0, 0.6f, 3.0f}, at[3] = {0, 1.6f, 0};
    tsb_look_at(eye, at, 1.1f);
    alvis_scene *s = tsb_finish();
    CHECK(s != NULL && s->light_count == 2);
    if (!s || s->light_count != 2) return;
    alvis_renderer *r, *q;
    if (!skip_pair(s, &r, &q)) return;
    float px[2][4 * 4 * 3];
    for (int i = 0; i < 16; i++)
        for (int c = 0; c < 3; c++) {
            px[0][i * 3 + c] = 0.1f + 0.9f * (float)((i * 5 + c) % 7) / 6.0f;
            px[1][i * 3 + c] = 0.1f + 0.9f * (float)((i * 3 + c * 2) % 5) / 4.0f;
        }
    float *prev = NULL;
    int emissive_changed = 0;
    for (int f = 0; f < 3; f++) {
        alvis_frame_stats st, sq;
        for (uint32_t l = 0; l < 2; l++) {
            CHECK(alvis_renderer_set_light_pixels(r, l, px[(f + l) & 1], 4, 4) == ALVIS_OK);
            CHECK(alvis_renderer_set_light_pixels(q, l, px[(f + l) & 1], 4, 4) == ALVIS_OK);
        }
        float *a = render(r, 48, 36, &st), *b = render(q, 48, 36, &sq);
        CHECK(a && b);
        if (!a || !b) break;
        CHECK(st.gbuffer_reused == (f > 0) && sq.gbuffer_reused == 0);
        CHECK(!memcmp(a, b, 48 * 36 * 12));
        if (prev) {
            /* the lights' own pixels show the new content (so the redraw did something) */
            for (int i = 0; i < 48 * 36 * 3; i++) emissive_changed += a[i] != prev[i] && a[i] > 1.0f;
        }
        free(prev);
        free(b);
        prev = a;
    }
    printf("     %d emissive channel values changed across the light frames\n", emissive_changed);
    CHECK(emissive_changed > 50);
    /* a camera move draws it all again */
    alvis_camera cam = s->camera;
    cam.world[12] += 0.05f; /* column-major: the translation */
    CHECK(alvis_renderer_set_camera(r, &cam) == ALVIS_OK);
    alvis_frame_stats st;
    float *c = render(r, 48, 36, &st);
    CHECK(c && st.gbuffer_reused == 0);
    free(c);
    free(prev);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

/* relative RMSE of a against b, and the ratio of their means */
static double rel_rmse(const float *a, const float *b, size_t n, double *mean_ratio) {
    double d = 0.0, e = 0.0, sa = 0.0, sb = 0.0;
    for (size_t i = 0; i < n; i++) {
        d += ((double)a[i] - b[i]) * ((double)a[i] - b[i]);
        e += (double)b[i] * b[i];
        sa += a[i];
        sb += b[i];
    }
    if (mean_ratio) *mean_ratio = sb > 0.0 ? sa / sb : 0.0;
    return e > 0.0 ? sqrt(d / e) : 0.0;
}

/* Progressive refinement (refine_steps 4): after a change each frame marches the next quarter
 * of every pixel's VPLs; the fourth frame equals the full-quality renderer (NO_SKIP) bit for
 * bit, with a new video frame every frame on the way (the refinement does not restart). The
 * partial frames are estimates, with the ratio filter (default) and with the paper's filter
 * (flags NO_RATIO: the marched VPLs' shadowed sum scaled by the subset's unshadowed share):
 * their mean brightness must stay within 4% of full quality (2x the worst measured here,
 * 1.9%; a first step without the scaling is ~4x dark) and their relative RMSE under 8% (2x the
 * worst measured, 4.1%; the demo measures under 1% at step 1 of 4, tests/bench/results.md),
 * each step closer than the first. */
static void refine_sequence(unsigned flags) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    /* the bounds were measured at 16 VPLs a subset (256, the default before issue 15); at the
     * default's 8 a step holds 2 VPLs, and with the camera moved step 2 of 4 measured 4.1%
     * against step 1's 3.6% (each step closer than the first no longer holds at that count) */
    d.vpls = 256;
    d.refine_steps = 4;
    d.flags = flags;
    alvis_renderer *r = make(s, &d);
    d.refine_steps = 0;
    /* no classes in the reference (they only skip steps; classifying inline costs seconds a
     * frame at 512 voxels): the refined frames, which may use them, must still equal it */
    d.flags = flags | ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE;
    alvis_renderer *q = make(s, &d);
    CHECK(r && q);
    if (!r || !q) {
        alvis_renderer_destroy(r);
        alvis_renderer_destroy(q);
        return;
    }
    enum { W = 48, H = 36, N = W * H * 3 };
    float px[2][8 * 8 * 3];
    for (int i = 0; i < 64; i++)
        for (int c = 0; c < 3; c++) {
            px[0][i * 3 + c] = 0.2f + 0.8f * (float)((i * 7 + c * 3) % 11) / 10.0f;
            px[1][i * 3 + c] = 0.1f + 0.9f * (float)((i * 5 + c) % 7) / 6.0f;
        }
    for (int round = 0; round < 2; round++) {
        /* round 1: after a camera move */
        if (round == 1) {
            alvis_camera cam = s->camera;
            cam.world[12] += 0.08f;
            CHECK(alvis_renderer_set_camera(r, &cam) == ALVIS_OK);
            CHECK(alvis_renderer_set_camera(q, &cam) == ALVIS_OK);
        }
        double first = 0.0;
        for (int f = 0; f < 5; f++) {
            alvis_frame_stats st;
            CHECK(alvis_renderer_set_light_pixels(r, 0, px[f & 1], 8, 8) == ALVIS_OK);
            CHECK(alvis_renderer_set_light_pixels(q, 0, px[f & 1], 8, 8) == ALVIS_OK);
            float *a = render(r, W, H, &st), *b = render(q, W, H, NULL);
            CHECK(a && b);
            if (!a || !b) {
                free(a);
                free(b);
                break;
            }
            double mr = 0.0, e = rel_rmse(a, b, N, &mr);
            printf("     %s, %s, frame %d: step %d/%d, rel RMSE vs full quality %.4f, mean "
                   "ratio %.4f\n", flags & ALVIS_FLAG_NO_RATIO ? "paper filter" : "ratio filter",
                   round ? "camera moved" : "first view", f, st.refine_done, st.refine_steps, e, mr);
            CHECK(st.refine_steps == 4 && st.refine_done == (f < 4 ? f + 1 : 4));
            CHECK(st.vis_cached == (f >= 4));
            if (f < 3) {
                CHECK(memcmp(a, b, N * 4) != 0); /* a partial frame */
                CHECK(e < 0.08 && fabs(mr - 1.0) < 0.04);
                if (f == 0) first = e;
                else CHECK(e < first);
            } else {
                CHECK(!memcmp(a, b, N * 4));
            }
            free(a);
            free(b);
        }
    }
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

/* Refinement with both filters; a nothing-changed frame is not reused before the refinement
 * converged, moving geometry restarts it, and refine_steps outside 0..32 is refused. */
static void test_refine(void) {
    refine_sequence(0);
    refine_sequence(ALVIS_FLAG_NO_RATIO);
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.refine_steps = 4;
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    alvis_frame_stats st;
    float *a = render(r, 48, 36, &st);
    CHECK(st.refine_done == 1 && st.frame_reused == 0);
    free(a);
    for (int f = 2; f <= 4; f++) {
        a = render(r, 48, 36, &st); /* nothing changed: the refinement goes on */
        CHECK(st.frame_reused == 0 && st.refine_done == f);
        free(a);
    }
    a = render(r, 48, 36, &st);
    CHECK(st.frame_reused == 1);
    free(a);
    float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.1f, 0, 0, 1};
    CHECK(alvis_renderer_set_mesh_transform(r, 2, m) == ALVIS_OK);
    a = render(r, 48, 36, &st);
    CHECK(st.voxelized == 1 && st.refine_done == 1);
    free(a);
    alvis_renderer_destroy(r);
    alvis_renderer *z = NULL;
    d.refine_steps = ALVIS_GLES_REFINE_MAX + 1;
    CHECK(alvis_renderer_create(&d, &z) == ALVIS_E_ARGUMENT && z == NULL);
    d.refine_steps = -1;
    CHECK(alvis_renderer_create(&d, &z) == ALVIS_E_ARGUMENT && z == NULL);
}

int main(void) {
    char err[256];
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        TH_NO_GL_MAIN("gles", err);
    }
    RUN(test_voxels_fragment);
    RUN(test_voxels_compute);
    RUN(test_floor_analytic);
    RUN(test_app_texture);
    RUN(test_skip_identical);
    RUN(test_errors);
    RUN(test_matches_cpu);
    RUN(test_vis_cache_exact);
    RUN(test_refine);
    RUN(test_vis_cache_policy);
    RUN(test_gbuffer_kept);
    RUN(test_fallback_list);
    RUN(test_f_interp);
    RUN(test_app_state);
    RUN(test_dynamic_mesh);
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
