/* Incremental visibility (ALVIS_GLES_CACHE_INCREMENTAL): with the camera and the VPL positions
 * held, a frame after meshes moved marches only the (pixel, VPL) pairs whose segment passes a
 * box the moved meshes swept (and every pair of a pixel they may have covered), and keeps the
 * other pairs' cached visibility. Every frame must equal a renderer that recomputes everything
 * (ALVIS_FLAG_NO_SKIP) bit for bit: objects moving on the test scene, demo_anim's ball and box
 * moved by its animation, more moved meshes than the shader's boxes (merged), a mesh moved back;
 * and where the planner must fall back to the full march (a moving light changes the VPL
 * positions; a mesh leaving the scene's bounds changes the grid; ALVIS_FLAG_NO_INCREMENTAL). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_context.h"
#include "alvis_io.h"
#include "gles_vs_cpu.h"
#include "harness.h"

static alvis_context *ctx;

/* r: the default renderer (incremental), q: NO_SKIP (everything every frame) */
static int pair(const alvis_scene *s, unsigned flags, alvis_renderer **r, alvis_renderer **q) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.flags = flags | ALVIS_FLAG_PROFILE; /* the stats' pair counters (they wait for the gather) */
    *r = make(s, &d);
    /* without classes (classifying inline every frame costs seconds at 512 voxels; classes
     * only skip steps, so r's frames, with or without them, must equal q's bit for bit) */
    d.flags = flags | ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE;
    *q = make(s, &d);
    CHECK(*r && *q);
    return *r && *q;
}

static void translate(float m[16], float x, float y, float z) {
    memset(m, 0, 64);
    m[0] = m[5] = m[10] = m[15] = 1.0f;
    m[12] = x;
    m[13] = y;
    m[14] = z;
}

/* Renders one frame on both; 1 when the images are equal bit for bit (prints the pixels that
 * differ otherwise). */
static int frame_equal(alvis_renderer *r, alvis_renderer *q, int w, int h, alvis_frame_stats *st,
                       const char *what, int k) {
    float *a = render(r, w, h, st), *b = render(q, w, h, NULL);
    int same = a && b && !memcmp(a, b, (size_t)w * (size_t)h * 12);
    if (a && b && !same) {
        int n = 0;
        double worst = 0.0;
        for (int i = 0; i < w * h * 3; i++)
            if (a[i] != b[i]) {
                n++;
                double d = fabs((double)a[i] - (double)b[i]) / (fabs((double)b[i]) + 1e-9);
                if (d > worst) worst = d;
            }
        fprintf(stderr, "     %s frame %d: %d values differ (worst relative %.3g)\n", what, k, n, worst);
    }
    free(a);
    free(b);
    return same;
}

/* The test scene's box and sphere move (both dynamic, or neither: the static voxels are
 * rebuilt then), the camera holds: from the second frame on every frame is incremental, marches
 * some pairs but far from all, and equals NO_SKIP. */
static void moving_objects(int dynamic) {
    alvis_scene *s = build_scene(1, 4.0f);
    s->meshes[2].dynamic = s->meshes[3].dynamic = dynamic;
    alvis_renderer *r, *q;
    if (!pair(s, 0, &r, &q)) return;
    for (int k = 0; k < 5; k++) {
        float m[16];
        translate(m, 0.07f * (float)k, 0.0f, -0.05f * (float)k);
        CHECK(alvis_renderer_set_mesh_transform(r, 2, m) == ALVIS_OK);
        CHECK(alvis_renderer_set_mesh_transform(q, 2, m) == ALVIS_OK);
        translate(m, -0.06f * (float)k, 0.0f, 0.0f);
        CHECK(alvis_renderer_set_mesh_transform(r, 3, m) == ALVIS_OK);
        CHECK(alvis_renderer_set_mesh_transform(q, 3, m) == ALVIS_OK);
        alvis_frame_stats st;
        CHECK(frame_equal(r, q, 96, 72, &st, dynamic ? "dynamic" : "static", k));
        CHECK(st.vis_incremental == (k > 0));
        if (k > 0) {
            CHECK(st.swept_boxes == 4u);
            CHECK(st.pairs_remarched > 0 && st.pairs_remarched * 2 < st.pairs_total);
            if (dynamic && k == 1)
                printf("     %s: %llu of %llu pairs marched again\n", "box + sphere moving",
                       (unsigned long long)st.pairs_remarched, (unsigned long long)st.pairs_total);
        }
    }
    /* at rest: the incremental frame wrote the cache, so the next frame is cached */
    alvis_frame_stats st;
    float px[4 * 4 * 3];
    for (int i = 0; i < 48; i++) px[i] = 0.5f + 0.03f * (float)i;
    CHECK(alvis_renderer_set_light_pixels(r, 0, px, 4, 4) == ALVIS_OK);
    CHECK(alvis_renderer_set_light_pixels(q, 0, px, 4, 4) == ALVIS_OK);
    CHECK(frame_equal(r, q, 96, 72, &st, "at rest", 5));
    CHECK(st.vis_cached == 1 && st.vis_incremental == 0);
    /* moved back where the cache was written two frames ago is still a move since the last
     * write (the last frame's transforms), marched against both boxes */
    float m[16];
    translate(m, 0.0f, 0.0f, 0.0f);
    CHECK(alvis_renderer_set_mesh_transform(r, 2, m) == ALVIS_OK);
    CHECK(alvis_renderer_set_mesh_transform(q, 2, m) == ALVIS_OK);
    CHECK(frame_equal(r, q, 96, 72, &st, "moved back", 6));
    CHECK(st.vis_incremental == 1 && st.swept_boxes == 2u);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

static void test_moving_objects(void) {
    moving_objects(1);
    moving_objects(0);
}

/* More moved meshes than the shader's boxes (2 each): merged, still exact. */
static void test_many_meshes(void) {
    tsb_reset();
    int fl = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    int li = tsb_material(1, 1, 1, 4, 4, 4, 0);
    int ob = tsb_material(0.6f, 0.5f, 0.4f, 0, 0, 0, 0);
    const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    tsb_quad(fl, f0, f1, f3);
    const float l0[3] = {-0.5f, 2, -0.5f}, l1[3] = {0.5f, 2, -0.5f}, l3[3] = {-0.5f, 2, 0.5f};
    tsb_quad(li, l0, l1, l3);
    for (int i = 0; i < 6; i++) {
        float x = -1.2f + 0.45f * (float)i;
        const float lo[3] = {x, 0.3f + 0.1f * (float)i, -0.2f}, hi[3] = {x + 0.2f, 0.5f + 0.1f * (float)i, 0.1f};
        tsb_box(ob, lo, hi);
    }
    const float eye[3] = {0, 3.2f, 3.8f}, at[3] = {0, 0, 0};
    tsb_look_at(eye, at, 0.9f);
    alvis_scene *s = tsb_finish();
    for (uint32_t m = 2; m < s->mesh_count; m++) s->meshes[m].dynamic = 1;
    alvis_renderer *r, *q;
    if (!pair(s, 0, &r, &q)) return;
    for (int k = 0; k < 3; k++) {
        for (uint32_t m = 2; m < s->mesh_count; m++) {
            float xf[16];
            translate(xf, 0.0f, 0.0f, 0.08f * (float)k * (float)(m % 3));
            CHECK(alvis_renderer_set_mesh_transform(r, m, xf) == ALVIS_OK);
            CHECK(alvis_renderer_set_mesh_transform(q, m, xf) == ALVIS_OK);
        }
        alvis_frame_stats st;
        CHECK(frame_equal(r, q, 96, 72, &st, "six boxes", k));
        /* frame 1 moves the four meshes with m % 3 != 0 (8 boxes), frame 2 all six (12 boxes
         * merged into 8) */
        CHECK(st.vis_incremental == (k > 0));
        if (k > 0) CHECK(st.swept_boxes == 8u);
    }
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

/* Where the planner must march everything: the light's mesh moves (VPL positions change), with
 * and without an occluder moving in the same frame; a mesh leaving the scene's bounds (the grid
 * changes); ALVIS_FLAG_NO_INCREMENTAL. Still equal to NO_SKIP. */
static void test_fallbacks(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    s->meshes[2].dynamic = 1;
    alvis_renderer *r, *q;
    if (!pair(s, 0, &r, &q)) return;
    alvis_frame_stats st;
    CHECK(frame_equal(r, q, 64, 48, &st, "light", 0));
    for (int k = 1; k < 4; k++) {
        float m[16];
        translate(m, 0.05f * (float)k, 0.0f, 0.0f);
        CHECK(alvis_renderer_set_mesh_transform(r, 1, m) == ALVIS_OK); /* the light */
        CHECK(alvis_renderer_set_mesh_transform(q, 1, m) == ALVIS_OK);
        if (k >= 2) {
            translate(m, 0.0f, 0.0f, 0.1f * (float)k);
            CHECK(alvis_renderer_set_mesh_transform(r, 2, m) == ALVIS_OK);
            CHECK(alvis_renderer_set_mesh_transform(q, 2, m) == ALVIS_OK);
        }
        CHECK(frame_equal(r, q, 64, 48, &st, "moving light", k));
        CHECK(st.vis_incremental == 0 && st.vis_cached == 0);
    }
    /* the light holds, the box moves: incremental again */
    float m[16];
    translate(m, 0.0f, 0.0f, 0.5f);
    CHECK(alvis_renderer_set_mesh_transform(r, 2, m) == ALVIS_OK);
    CHECK(alvis_renderer_set_mesh_transform(q, 2, m) == ALVIS_OK);
    CHECK(frame_equal(r, q, 64, 48, &st, "box after the light", 4));
    CHECK(st.vis_incremental == 1);
    /* the box leaves the scene's bounds (grown grid) */
    translate(m, 0.0f, 2.5f, 0.0f);
    CHECK(alvis_renderer_set_mesh_transform(r, 2, m) == ALVIS_OK);
    CHECK(alvis_renderer_set_mesh_transform(q, 2, m) == ALVIS_OK);
    CHECK(frame_equal(r, q, 64, 48, &st, "grid grown", 5));
    CHECK(st.vis_incremental == 0 && st.voxelized == 1);
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
    /* the flag keeps the full march */
    if (!pair(s, ALVIS_FLAG_NO_INCREMENTAL, &r, &q)) return;
    for (int k = 0; k < 3; k++) {
        translate(m, 0.0f, 0.0f, 0.1f * (float)k);
        CHECK(alvis_renderer_set_mesh_transform(r, 2, m) == ALVIS_OK);
        CHECK(alvis_renderer_set_mesh_transform(q, 2, m) == ALVIS_OK);
        CHECK(frame_equal(r, q, 64, 48, &st, "no incremental", k));
        CHECK(st.vis_incremental == 0);
    }
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
}

/* demo_anim (the ball rolls, the box slides) through its animation, default preset, still
 * camera: incremental and equal to NO_SKIP every frame. */
static void test_demo_anim(void) {
    alvis_scene sc;
    alvis_scene_anim *a = NULL;
    char err[256];
    if (alvis_scene_import_animated("data/scenes/demo_anim.gltf", &sc, &a, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "import: %s\n", err);
        CHECK(0);
        return;
    }
    alvis_renderer *r, *q;
    if (!pair(&sc, 0, &r, &q)) return;
    const int w = 160, h = 90;
    for (int k = 0; k < 4; k++) {
        /* the pose once, its mesh transforms to both renderers */
        CHECK(alvis_scene_anim_apply(&sc, a, 0.4 + 0.1 * k, err, sizeof err) == ALVIS_OK);
        uint32_t moved = 0;
        for (uint32_t m = 0; m < sc.mesh_count; m++) {
            const float *xf = alvis_scene_anim_mesh_delta(a, m);
            if (!xf) continue;
            moved++;
            CHECK(alvis_renderer_set_mesh_transform(r, m, xf) == ALVIS_OK);
            CHECK(alvis_renderer_set_mesh_transform(q, m, xf) == ALVIS_OK);
        }
        CHECK(moved == 2); /* the ball and the box */
        alvis_frame_stats st;
        CHECK(frame_equal(r, q, w, h, &st, "demo_anim", k));
        CHECK(st.vis_incremental == (k > 0));
        if (k > 0) {
            CHECK(st.pairs_remarched > 0 && st.pairs_remarched < st.pairs_total);
            printf("     demo_anim %dx%d frame %d: %llu of %llu pairs marched again (%.1f%%), %u boxes\n",
                   w, h, k, (unsigned long long)st.pairs_remarched, (unsigned long long)st.pairs_total,
                   100.0 * (double)st.pairs_remarched / (double)(st.pairs_total ? st.pairs_total : 1),
                   st.swept_boxes);
        }
    }
    alvis_renderer_destroy(r);
    alvis_renderer_destroy(q);
    alvis_scene_anim_free(a);
    alvis_scene_free(&sc);
}

int main(void) {
    char err[256];
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        printf("SKIP gles: %s\n", err);
        TEST_MAIN_END();
    }
    RUN(test_moving_objects);
    RUN(test_many_meshes);
    RUN(test_fallbacks);
    RUN(test_demo_anim);
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
