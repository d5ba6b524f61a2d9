/* Many lights (issue 19) through the GLES renderer: 64 lights (9 dark) and a 3x3 video wall
 * against the core CPU renderer (gles_vs_cpu.h's tolerance), each panel of the shared texture
 * showing its crop (the scene's image, then pixels set per material, uploaded once, then one
 * panel given its own), and a scene over the documented maximum refused with a message
 * naming it. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_context.h"
#include "alvis_vpl.h"
#include "gles_vs_cpu.h"
#include "harness.h"
#include "lights_scenes.h"

static alvis_context *ctx;

/* 128 voxels (the default before issue 15): at the presets' 512 the coarse classification of
 * 64 lights x 16 clusters, which the CPU renderer of gles_vs_cpu runs for every image, took
 * over 10 minutes of CPU before this test was stopped (the classification's scaling is
 * issue 15 item 1's; these tests are about the lights, not the grid) */
#define LIGHTS_VOXELS 128

static void versus_cpu(alvis_scene *s, int w, int h, int vpls, unsigned flags, const char *what) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = LIGHTS_VOXELS;
    d.vpls = vpls;
    d.flags = flags;
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    alvis_frame_stats st;
    float *img = render(r, w, h, &st);
    CHECK(img != NULL);
    if (img) {
        CHECK(gles_vs_cpu(s, &d, img, w, h, what));
        printf("     %s: %u VPLs\n", what, st.vpls);
    }
    free(img);
    alvis_renderer_destroy(r);
}

static void test_64_lights(void) {
    alvis_scene *s = ceiling_scene();
    CHECK(s && s->light_count == 64);
    if (!s) return;
    /* no classes (they only skip steps; inline, 64 lights x 16 clusters cost most of the run) */
    versus_cpu(s, 96, 54, 512, ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE, "64 lights");
    versus_cpu(s, 96, 54, 512, ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE | ALVIS_FLAG_NO_RATIO,
               "64 lights, no ratio");
}

/* The visibility cache with 64 lights: the bits of a pixel's subset over all lights. A frame
 * of new content on two lights (same power: the shares stay) comes from the cache and equals
 * a renderer that marches it; so does a progressive (refine 3) renderer once converged. */
static void test_64_lights_cached(void) {
    enum { W = 96, H = 54 };
    alvis_scene *s = ceiling_scene();
    CHECK(s != NULL);
    if (!s) return;
    static const float content[4 * 3] = {0.5f, 1.5f, 1, 1.5f, 0.5f, 1, 1, 1, 1, 1, 1, 1};
    for (int refine = 0; refine <= 3; refine += 3) {
        alvis_renderer_desc d, dm;
        memset(&d, 0, sizeof d);
        d.voxel_res = LIGHTS_VOXELS;
    d.voxel_res = LIGHTS_VOXELS;
        d.vpls = 512;
        d.refine_steps = refine;
        dm = d;
        dm.flags = ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE;
        dm.refine_steps = 0;
        alvis_renderer *r = make(s, &d), *rm = make(s, &dm);
        CHECK(r && rm);
        if (!r || !rm) return;
        alvis_frame_stats st;
        float *img = NULL;
        for (int f = 0; f < 1 + (refine ? refine : 1); f++) {
            free(img);
            img = render(r, W, H, &st);
        }
        CHECK(alvis_renderer_set_light_pixels(r, 0, content, 2, 2) == ALVIS_OK);
        CHECK(alvis_renderer_set_light_pixels(r, 63, content, 2, 2) == ALVIS_OK);
        CHECK(alvis_renderer_set_light_pixels(rm, 0, content, 2, 2) == ALVIS_OK);
        CHECK(alvis_renderer_set_light_pixels(rm, 63, content, 2, 2) == ALVIS_OK);
        free(img);
        img = render(r, W, H, &st);
        float *ref = render(rm, W, H, NULL);
        CHECK(st.vis_cached == 1);
        CHECK(img && ref);
        if (img && ref) {
            double e = 0, m = 0;
            for (int i = 0; i < W * H * 3; i++) {
                e = fmax(e, fabs((double)img[i] - ref[i]));
                m = fmax(m, fabs((double)ref[i]));
            }
            printf("     64 lights, refine %d: cached frame vs marched: max |diff| %.2e of %.3f\n",
                   refine, e, m);
            CHECK(e <= 1e-4 * m);
        }
        free(img);
        free(ref);
        alvis_renderer_destroy(r);
        alvis_renderer_destroy(rm);
    }
}

static void test_wall(void) {
    alvis_scene *s = wall_scene(3, 3, 0);
    CHECK(s && s->light_count == 9);
    if (!s) return;
    versus_cpu(s, 96, 54, 256, ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE, "3x3 wall");
}

/* a 256 x 256 image whose 2 x 2 blocks of 6 x 6 are wall_texel2's colours */
#define BIG 256
static void wall_texel2(int x, int y, float c[3]) {
    c[0] = 0.1f + 0.15f * (float)(x % 5);
    c[1] = 0.9f - 0.1f * (float)y;
    c[2] = 0.3f + 0.1f * (float)((x * y) % 4);
}

static void test_wall_crops(void) {
    enum { W = 160, H = 90 };
    alvis_scene *s = wall_scene(3, 3, 1);
    CHECK(s != NULL);
    if (!s) return;
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = LIGHTS_VOXELS;
    d.vpls = 64;
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    float *img = render(r, W, H, NULL);
    CHECK(img && check_crops(s, img, W, H)); /* the scene's own image, uploaded once */
    free(img);
    /* new pixels for the whole wall through its material: one upload, nine crops */
    float *big = malloc((size_t)BIG * BIG * 12);
    for (int y = 0; y < BIG; y++)
        for (int x = 0; x < BIG; x++)
            wall_texel2(x * WALL_TEX / BIG, y * WALL_TEX / BIG, big + ((size_t)y * BIG + (size_t)x) * 3);
    uint64_t before = alvis_renderer_gpu_bytes(r);
    uint32_t mat = s->meshes[s->lights[0].mesh].material;
    CHECK(alvis_renderer_set_material_light_pixels(r, mat, big, BIG, BIG) == ALVIS_OK);
    img = render(r, W, H, NULL);
    uint64_t grew = alvis_renderer_gpu_bytes(r) - before;
    printf("     wall pixels set per material: GPU memory +%.2f MB (one 256x256 RGBA32F upload: 1 MB)\n",
           (double)grew / 1048576.0);
    CHECK(grew < 2u * 1048576u); /* nine copies would be 9 MB */
    CHECK(img && check_crops_of(s, img, W, H, wall_texel2, WALL_GAIN));
    free(img);
    /* the same pixels again (a paused video): nothing to redo, the last frame is reused */
    alvis_frame_stats fst;
    CHECK(alvis_renderer_set_material_light_pixels(r, mat, big, BIG, BIG) == ALVIS_OK);
    img = render(r, W, H, &fst);
    CHECK(img && fst.frame_reused == 1);
    free(img);
    /* the centre panel gets its own content: white; the other eight keep their crops */
    float white[3] = {1, 1, 1};
    CHECK(alvis_renderer_set_light_pixels(r, 4, white, 1, 1) == ALVIS_OK);
    img = render(r, W, H, NULL);
    if (img) {
        float x[3] = {wall_lo[0] + wall_size[0] * 0.5f, wall_lo[1] + wall_size[1] * 0.5f, wall_lo[2]};
        int i, j;
        CHECK(project(s, x, W, H, &i, &j));
        CHECK(fabsf(img[((size_t)j * W + (size_t)i) * 3 + 1] - WALL_GAIN) < 1e-3f);
        x[0] -= wall_size[0] / 3; /* its left neighbour still shows the wall's pixels */
        CHECK(project(s, x, W, H, &i, &j));
        float t[3];
        wall_texel2(1, 3, t);
        CHECK(fabsf(img[((size_t)j * W + (size_t)i) * 3 + 1] - WALL_GAIN * t[1]) < 1e-3f);
    }
    CHECK(alvis_renderer_set_material_light_pixels(r, 0, big, BIG, BIG) == ALVIS_E_NOT_FOUND);
    free(img);
    free(big);
    alvis_renderer_destroy(r);
}

/* The wall's material on the app's own texture: each panel shows its crop of it (the
 * G-buffer reads the texture), the panels' VPLs come from one downsample (copied, not read back
 * nine times) and light the room as the same pixels set per material do. */
static void test_wall_app_texture(void) {
    enum { W = 160, H = 90 };
    alvis_scene *s = wall_scene(3, 3, 1);
    CHECK(s != NULL);
    if (!s) return;
    float *big = malloc((size_t)BIG * BIG * 12), *rgba = malloc((size_t)BIG * BIG * 16);
    for (int y = 0; y < BIG; y++)
        for (int x = 0; x < BIG; x++) {
            float *q = big + ((size_t)y * BIG + (size_t)x) * 3;
            wall_texel2(x * WALL_TEX / BIG, y * WALL_TEX / BIG, q);
            memcpy(rgba + ((size_t)y * BIG + (size_t)x) * 4, q, 12);
            rgba[((size_t)y * BIG + (size_t)x) * 4 + 3] = 1.0f;
        }
    GLuint tex;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, BIG, BIG);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, BIG, BIG, GL_RGBA, GL_FLOAT, rgba);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = LIGHTS_VOXELS;
    d.vpls = 256;
    alvis_renderer *ra = make(s, &d), *rp = make(s, &d);
    CHECK(ra && rp);
    uint32_t mat = s->meshes[s->lights[0].mesh].material;
    if (ra && rp) {
        CHECK(alvis_renderer_set_material_light_texture(ra, mat, tex, BIG, BIG, ALVIS_TEXTURE_LINEAR) == ALVIS_OK);
        CHECK(alvis_renderer_set_material_light_pixels(rp, mat, big, BIG, BIG) == ALVIS_OK);
        float *ia = render(ra, W, H, NULL), *ip = render(rp, W, H, NULL);
        CHECK(ia && ip);
        if (ia && ip) {
            CHECK(check_crops_of(s, ia, W, H, wall_texel2, WALL_GAIN));
            unsigned char *m = receiver_mask(s, W, H);
            double e = m ? masked_rel_rmse(ia, ip, m, W * H) : 1.0;
            printf("     wall on the app's texture vs the same pixels: receivers rel RMSE %.4f\n", e);
            CHECK(e < 0.02);
            free(m);
        }
        free(ia);
        free(ip);
    }
    alvis_renderer_destroy(ra);
    alvis_renderer_destroy(rp);
    glDeleteTextures(1, &tex);
    free(big);
    free(rgba);
}

/* one light over the maximum: refused, naming the limit */
static void test_too_many(void) {
    alvis_scene *s = ceiling_scene();
    CHECK(s != NULL);
    if (!s) return;
    int m = tsb_material(1, 1, 1, 1, 1, 1, 0);
    const float l0[3] = {1.7f, 1.9f, 1.7f}, l1[3] = {1.8f, 1.9f, 1.7f}, l3[3] = {1.7f, 1.9f, 1.8f};
    tsb_quad(m, l0, l1, l3);
    s = tsb_finish();
    CHECK(s && s->light_count == ALVIS_LIGHTS_MAX + 1);
    if (!s) return;
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = LIGHTS_VOXELS;
    alvis_renderer *r = NULL;
    CHECK(alvis_renderer_create(&d, &r) == ALVIS_OK);
    if (!r) return;
    CHECK(alvis_renderer_set_scene(r, s) == ALVIS_E_LIMIT);
    printf("     %s\n", alvis_renderer_last_error(r));
    CHECK(strstr(alvis_renderer_last_error(r), "65 lights (at most 64") != NULL);
    alvis_renderer_destroy(r);
}

int main(void) {
    char err[256];
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        printf("SKIP gles: %s\n", err);
        TEST_MAIN_END();
    }
    RUN(test_64_lights);
    RUN(test_64_lights_cached);
    RUN(test_wall);
    RUN(test_wall_crops);
    RUN(test_wall_app_texture);
    RUN(test_too_many);
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
