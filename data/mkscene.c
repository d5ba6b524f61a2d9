/* alvis data: writes the demo scene and the two small test scenes as glTF 2.0.
 *
 *   build/data/mkscene DIR     ->  DIR/demo.gltf + demo.bin + demo_testcard.png + demo_checker.png
 *                                  DIR/quad_light.gltf + .bin, DIR/box_shadow.gltf + .bin
 *                                  DIR/demo_anim.gltf + .bin (the demo with a rolling ball and a
 *                                  sliding box), DIR/anim_occluder.gltf, DIR/anim_light.gltf (+ .bin)
 *
 * Everything is generated from the numbers in this file (no randomness), so the output is the
 * same on every run. Solids are closed, wound counter-clockwise seen from outside, and carry
 * normals; room surfaces face into the room. The demo screen's KHR_materials_emissive_strength
 * is solved here, with Lambert's polygon formula, so that the floor 1.5 m in front of the
 * screen shades to FLOOR_TARGET (linear radiance) with albedo 0.6. The glTF writing itself is
 * data/gltf_doc.c. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <png.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis_analytic.h"
#include "gltf_doc.h"

#define FLOOR_TARGET 0.4 /* radiance of the floor (albedo 0.6) 1.5 m in front of the screen */

/* ---- PNG (8-bit sRGB RGB) ---- */
static int write_png(const char *path, int w, int h, const unsigned char *rgb) {
    char tmp[4200];
    FILE *f;
    png_structp png;
    png_infop info;
    int y;
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    f = fopen(tmp, "wb");
    if (!f) return 0;
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        fclose(f);
        return 0;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    for (y = 0; y < h; y++) png_write_row(png, rgb + (size_t)y * w * 3);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    if (fclose(f) != 0 || rename(tmp, path) != 0) return 0;
    return 1;
}

static double srgb_to_linear(double c) {
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

#define CARD_W 128
#define CARD_H 72

/* 16:9 test card: 75% colour bars (white, yellow, cyan, green, magenta, red, blue) over the top
 * two thirds, a black-to-white ramp below, and a red square in the top-left corner so the uv
 * orientation is visible. Returns its mean linear value (over texels and channels). */
static double make_testcard(unsigned char *px) {
    static const unsigned char bars[7][3] = {{191, 191, 191}, {191, 191, 0}, {0, 191, 191},
                                             {0, 191, 0},     {191, 0, 191}, {191, 0, 0},
                                             {0, 0, 191}};
    double sum = 0;
    int x, y, k;
    for (y = 0; y < CARD_H; y++)
        for (x = 0; x < CARD_W; x++) {
            unsigned char *p = px + ((size_t)y * CARD_W + x) * 3;
            if (y < 48) {
                int b = x * 7 / CARD_W;
                memcpy(p, bars[b], 3);
            } else {
                p[0] = p[1] = p[2] = (unsigned char)(x * 255 / (CARD_W - 1));
            }
            if (x >= 2 && x < 12 && y >= 2 && y < 12) {
                p[0] = 255;
                p[1] = 0;
                p[2] = 0;
            }
            for (k = 0; k < 3; k++) sum += srgb_to_linear(p[k] / 255.0);
        }
    return sum / (CARD_W * CARD_H * 3);
}

#define CHECK_N 8
static void make_checker(unsigned char *px) {
    static const unsigned char a[3] = {215, 200, 170}, b[3] = {70, 85, 110};
    int x, y;
    for (y = 0; y < CHECK_N; y++)
        for (x = 0; x < CHECK_N; x++) memcpy(px + (y * CHECK_N + x) * 3, ((x + y) & 1) ? b : a, 3);
}

/* ---- the scenes ---- */

/* A root node `name` showing the parallelogram p0, p1, p3 (mesh_quad) in material mat; returns
 * the node's index. */
static int add_quad(doc *d, mesh *m, const char *name, const float p0[3], const float p1[3],
                    const float p3[3], int mat) {
    mesh_reset(m);
    mesh_quad(m, p0, p1, p3, 1.0f);
    return doc_node(d, name, doc_mesh(d, name, m, mat), -1, NULL, 0, 0, NULL, 0, 1);
}

/* A root node `name` at t, turned yaw degrees about +Y, showing the box [lo, hi] in material
 * mat; returns the node's index. */
static int add_box(doc *d, mesh *m, const char *name, const float lo[3], const float hi[3], int mat,
                   const float t[3], double yaw) {
    mesh_reset(m);
    mesh_box(m, lo, hi);
    return doc_node(d, name, doc_mesh(d, name, m, mat), -1, t, yaw, 0, NULL, 0, 1);
}

/* The quad_light set-up's geometry: the 4 x 4 m floor (material mf) and the 1 x 1 m light 2 m
 * up, facing down ((p1 - p0) x (p3 - p0) = -Y; material ml). Returns the light's node. */
static int quad_light_room(doc *d, mesh *m, int mf, int ml) {
    const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    const float l0[3] = {-0.5f, 2, -0.5f}, l1[3] = {0.5f, 2, -0.5f}, l3[3] = {-0.5f, 2, 0.5f};
    add_quad(d, m, "floor", f0, f1, f3, mf);
    return add_quad(d, m, "light", l0, l1, l3, ml);
}

/* The quad_light set-up's camera: 3 m up and 4.5 m in front, looking at the origin. */
static void quad_light_camera(doc *d) {
    const float eye[3] = {0, 3.0f, 4.5f};
    double pitch = atan2(-3.0, 4.5) * 180.0 / PI;
    doc_node(d, "camera", -1, 0, eye, 0, pitch, NULL, 0, 1);
}

/* The animated demo (demo_anim.gltf): over a 4 s loop the sphere rolls 1.6 m along x and back
 * (LINEAR translation, rotation about -Z by the distance over the radius, keys every 0.25 s),
 * while the small box slides 0.8 m towards the middle and back (CUBICSPLINE, eased). */
static void demo_animation(doc *d, int sphere, int box) {
    float times[17], tv[17 * 3], rv[17 * 4], bt[3] = {0.0f, 2.0f, 4.0f}, bv[3 * 9];
    int k;
    for (k = 0; k < 17; k++) {
        float t = 0.25f * (float)k, x = t <= 2.0f ? -0.6f + 0.8f * t : 1.0f - 0.8f * (t - 2.0f);
        float th = (x + 0.6f) / 0.45f; /* rolled distance over the radius */
        times[k] = t;
        tv[k * 3] = x; tv[k * 3 + 1] = 0.45f; tv[k * 3 + 2] = 0.2f;
        rv[k * 4] = 0; rv[k * 4 + 1] = 0; rv[k * 4 + 2] = -sinf(0.5f * th); rv[k * 4 + 3] = cosf(0.5f * th);
    }
    doc_anim(d, sphere, "translation", "LINEAR", 17, times, tv);
    doc_anim(d, sphere, "rotation", "LINEAR", 17, times, rv);
    memset(bv, 0, sizeof bv);
    for (k = 0; k < 3; k++) { /* zero tangents: eased in and out at each key */
        bv[k * 9 + 3] = k == 1 ? 0.3f : 1.1f;
        bv[k * 9 + 5] = -1.4f;
    }
    doc_anim(d, box, "translation", "CUBICSPLINE", 3, bt, bv);
}

/* The demo's screens: 0 the one screen, 1 a 3 x 3 wall of the same area (one material and
 * texture, each panel its crop), 2 a lobby of 16 small screens on three walls (each its own
 * material, tinted, over the test card). 3: the one screen, and the room's floor runs on
 * outside its walls to 24 x 24 m (demo_hall: the same view in a scene three times as wide,
 * whose voxel cell is three times the demo's; issue 15's large scene). */
static void demo_screens(doc *d, mesh *m, int variant, int tex_card, double strength, float sx,
                         float sy0, float sy1, float sz);

static int demo(doc *d, mesh *m, const char *dir, int animated, int screens) {
    static const float floor_c[3] = {0.6f, 0.6f, 0.6f}, wall_c[3] = {0.7f, 0.67f, 0.6f},
                       ceil_c[3] = {0.75f, 0.75f, 0.75f}, red_c[3] = {0.7f, 0.25f, 0.2f},
                       white_c[3] = {1, 1, 1}, blue_c[3] = {0.3f, 0.45f, 0.75f},
                       pole_c[3] = {0.8f, 0.8f, 0.75f}, wood_c[3] = {0.55f, 0.38f, 0.22f},
                       black_c[3] = {0, 0, 0}, one[3] = {1, 1, 1};
    /* screen: 3.2 x 1.8 m, bottom edge 0.6 m up, 3 cm in front of the back wall (z = -3) */
    const float sz = -2.97f, sy0 = 0.6f, sy1 = 2.4f, sx = 1.6f;
    unsigned char card[CARD_W * CARD_H * 3], checker[CHECK_N * CHECK_N * 3];
    char path[4096];
    double mean, strength, G;
    int mat_floor, mat_wall, mat_ceil, mat_screen, mat_red, mat_check, mat_blue, mat_pole, mat_wood;
    int me, kids[8], leg_mesh, i, box_node, sphere_node, tex_card_i = -1;
    float t[3];
    const int hall = screens == 3;
    if (hall) screens = 0;

    mean = make_testcard(card);
    make_checker(checker);
    snprintf(path, sizeof path, "%s/demo_testcard.png", dir);
    if (!write_png(path, CARD_W, CARD_H, card)) return 0;
    snprintf(path, sizeof path, "%s/demo_checker.png", dir);
    if (!write_png(path, CHECK_N, CHECK_N, checker)) return 0;
    {
        /* irradiance factor at the floor point 1.5 m in front of the screen */
        const float poly[4][3] = {{-sx, sy0, sz}, {sx, sy0, sz}, {sx, sy1, sz}, {-sx, sy1, sz}};
        const float x[3] = {0, 0, sz + 1.5f}, nx[3] = {0, 1, 0};
        G = alvis_polygon_cosine_integral(poly, 4, x, nx);
        /* L_out = albedo / pi * strength * mean * G */
        strength = FLOOR_TARGET * PI / (0.6 * mean * G);
        strength = floor(strength * 100.0 + 0.5) / 100.0;
        printf("demo: screen G at floor = %.5f, mean test card = %.4f, emissive strength %.2f "
               "-> floor radiance %.3f\n",
               G, mean, strength, 0.6 / PI * strength * mean * G);
    }

    doc_reset(d);
    {
        int tex_card = doc_texture(d, "demo_testcard.png");
        tex_card_i = tex_card;
        int tex_check = doc_texture(d, "demo_checker.png");
        mat_floor = doc_material(d, "floor", floor_c, -1, NULL, -1, 1.0);
        mat_wall = doc_material(d, "wall", wall_c, -1, NULL, -1, 1.0);
        mat_ceil = doc_material(d, "ceiling", ceil_c, -1, NULL, -1, 1.0);
        mat_screen = screens ? -1 : doc_material(d, "screen", black_c, -1, one, tex_card, strength);
        mat_red = doc_material(d, "red", red_c, -1, NULL, -1, 1.0);
        mat_check = doc_material(d, "checker", white_c, tex_check, NULL, -1, 1.0);
        mat_blue = doc_material(d, "blue", blue_c, -1, NULL, -1, 1.0);
        mat_pole = doc_material(d, "pole", pole_c, -1, NULL, -1, 1.0);
        mat_wood = doc_material(d, "wood", wood_c, -1, NULL, -1, 1.0);
    }
    /* room: x in [-4, 4], y in [0, 3], z in [-3, 3], open at z = +3; surfaces face inward */
    {
        const float h = hall ? 3.0f : 1.0f; /* the hall's floor: x in [-12, 12], z in [-9, 15] */
        const float f0[3] = {-4 * h, 0, 3 + 12 * (h - 1) / 2}, f1[3] = {4 * h, 0, 3 + 12 * (h - 1) / 2},
                    f3[3] = {-4 * h, 0, -3 - 12 * (h - 1) / 4};
        const float b0[3] = {-4, 0, -3}, b1[3] = {4, 0, -3}, b3[3] = {-4, 3, -3};
        const float l0[3] = {-4, 0, 3}, l1[3] = {-4, 0, -3}, l3[3] = {-4, 3, 3};
        const float r0[3] = {4, 0, -3}, r1[3] = {4, 0, 3}, r3[3] = {4, 3, -3};
        const float c0[3] = {-4, 3, -3}, c1[3] = {4, 3, -3}, c3[3] = {-4, 3, 3};
        add_quad(d, m, "floor", f0, f1, f3, mat_floor);
        add_quad(d, m, "back_wall", b0, b1, b3, mat_wall);
        add_quad(d, m, "left_wall", l0, l1, l3, mat_wall);
        add_quad(d, m, "right_wall", r0, r1, r3, mat_wall);
        add_quad(d, m, "ceiling", c0, c1, c3, mat_ceil);
    }
    /* the screen, facing +Z into the room; image upright seen from the room */
    if (screens) {
        demo_screens(d, m, screens, tex_card_i, strength, sx, sy0, sy1, sz);
    } else {
        const float s0[3] = {-sx, sy0, sz}, s1[3] = {sx, sy0, sz}, s3[3] = {-sx, sy1, sz};
        add_quad(d, m, "screen", s0, s1, s3, mat_screen);
    }
    /* a large textured box, rotated 30 degrees, and a small red one */
    {
        const float lo[3] = {-0.4f, 0, -0.4f}, hi[3] = {0.4f, 0.8f, 0.4f}, at[3] = {-1.6f, 0, -0.9f};
        const float slo[3] = {-0.25f, 0, -0.25f}, shi[3] = {0.25f, 0.5f, 0.25f}, sat[3] = {1.1f, 0, -1.4f};
        add_box(d, m, "box_large", lo, hi, mat_check, at, 30.0);
        box_node = add_box(d, m, "box_small", slo, shi, mat_red, sat, 0);
    }
    /* sphere, 24 x 16 */
    {
        const float c[3] = {0, 0, 0};
        mesh_reset(m);
        mesh_sphere(m, c, 0.45f, 24, 16);
        me = doc_mesh(d, "sphere", m, mat_blue);
        t[0] = 0.1f; t[1] = 0.45f; t[2] = 0.2f;
        sphere_node = doc_node(d, "sphere", me, -1, t, 0, 0, NULL, 0, 1);
    }
    /* a thin pole, 5 cm square, 2.2 m tall */
    {
        const float lo[3] = {-0.025f, 0, -0.025f}, hi[3] = {0.025f, 2.2f, 0.025f}, at[3] = {-0.5f, 0, -1.9f};
        add_box(d, m, "pole", lo, hi, mat_pole, at, 0);
    }
    /* table: a top and four instances of one leg mesh under a rotated "table" node */
    {
        const float tlo[3] = {-0.6f, 0.72f, -0.35f}, thi[3] = {0.6f, 0.77f, 0.35f};
        const float llo[3] = {-0.025f, 0, -0.025f}, lhi[3] = {0.025f, 0.72f, 0.025f};
        static const float lx[4] = {-0.55f, 0.55f, 0.55f, -0.55f}, lz[4] = {-0.3f, -0.3f, 0.3f, 0.3f};
        char nm[32];
        mesh_reset(m);
        mesh_box(m, tlo, thi);
        me = doc_mesh(d, "table_top", m, mat_wood);
        kids[0] = doc_node(d, "table_top", me, -1, NULL, 0, 0, NULL, 0, 0);
        mesh_reset(m);
        mesh_box(m, llo, lhi);
        leg_mesh = doc_mesh(d, "table_leg", m, mat_wood);
        for (i = 0; i < 4; i++) {
            t[0] = lx[i]; t[1] = 0; t[2] = lz[i];
            snprintf(nm, sizeof nm, "table_leg_%d", i);
            kids[1 + i] = doc_node(d, nm, leg_mesh, -1, t, 0, 0, NULL, 0, 0);
            d->total_tris += 12 * (i > 0); /* instances beyond the first */
        }
        t[0] = 2.2f; t[1] = 0; t[2] = 0.3f;
        doc_node(d, "table", -1, -1, t, -15.0, 0, kids, 5, 1);
    }
    /* camera inside the room near the open front, looking at the screen and the floor */
    {
        const float eye[3] = {0, 1.6f, 2.8f}, target[3] = {0, 0.7f, -1.5f};
        double pitch = atan2(target[1] - eye[1], eye[2] - target[2]) * 180.0 / PI;
        doc_node(d, "camera", -1, 0, eye, 0, pitch, NULL, 0, 1);
    }
    if (animated) demo_animation(d, sphere_node, box_node);
    return doc_write(d, dir,
                     animated ? "demo_anim" : hall ? "demo_hall" : screens == 1 ? "demo_wall"
                                            : screens == 2 ? "demo_lobby" : "demo",
                     55.0 * PI / 180.0, 16.0 / 9.0);
}

static void demo_screens(doc *d, mesh *m, int variant, int tex_card, double strength, float sx,
                         float sy0, float sy1, float sz) {
    static const float black_c[3] = {0, 0, 0};
    char nm[32];
    int r, c, me;
    if (variant == 1) {
        /* the screen's rectangle as 3 x 3 panels: one material, so `--light screen=FILE`
         * drives the whole wall */
        static const float one[3] = {1, 1, 1};
        int mat = doc_material(d, "screen", black_c, -1, one, tex_card, strength);
        float w = 2.0f * sx / 3.0f, h = (sy1 - sy0) / 3.0f;
        for (r = 0; r < 3; r++)
            for (c = 0; c < 3; c++) {
                float x0 = -sx + w * (float)c, y1 = sy1 - h * (float)r;
                const float p0[3] = {x0, y1 - h, sz}, p1[3] = {x0 + w, y1 - h, sz}, p3[3] = {x0, y1, sz};
                mesh_reset(m);
                mesh_quad_uv(m, p0, p1, p3, (float)c / 3.0f, (float)r / 3.0f, (float)(c + 1) / 3.0f,
                             (float)(r + 1) / 3.0f);
                snprintf(nm, sizeof nm, "panel_%d_%d", c, r);
                me = doc_mesh(d, nm, m, mat);
                doc_node(d, nm, me, -1, NULL, 0, 0, NULL, 0, 1);
            }
        return;
    }
    /* lobby: 8 screens 0.9 x 0.5 m on the back wall (2 rows), 4 on each side wall, 3 cm off */
    for (int k = 0; k < 16; k++) {
        float tint[3] = {0.6f + 0.4f * (float)(k % 2), 0.6f + 0.4f * (float)((k / 2) % 2),
                         0.6f + 0.4f * (float)((k / 4) % 2)};
        float p0[3], p1[3], p3[3];
        snprintf(nm, sizeof nm, "screen_%d", k);
        int mat = doc_material(d, nm, black_c, -1, tint, tex_card, strength * 1.5);
        if (k < 8) {
            float x0 = -3.4f + 1.7f * (float)(k % 4) + 0.4f, y0 = k < 4 ? 1.6f : 0.8f;
            p0[0] = x0; p0[1] = y0; p0[2] = sz;
            p1[0] = x0 + 0.9f; p1[1] = y0; p1[2] = sz;
            p3[0] = x0; p3[1] = y0 + 0.5f; p3[2] = sz;
        } else {
            int side = k < 12 ? -1 : 1, q = (k - 8) % 4;
            float z0 = -2.2f + 1.3f * (float)q, x = (float)side * 3.97f;
            float za = side < 0 ? z0 + 0.9f : z0, zb = side < 0 ? z0 : z0 + 0.9f;
            p0[0] = x; p0[1] = 1.2f; p0[2] = za;
            p1[0] = x; p1[1] = 1.2f; p1[2] = zb;
            p3[0] = x; p3[1] = 1.7f; p3[2] = za;
        }
        add_quad(d, m, nm, p0, p1, p3, mat);
    }
}

/* Floor 4 x 4 m (albedo 0.8) under a 1 x 1 m light 2 m up facing down (radiance 4), camera
 * above and in front; with_box adds a 0.6 m box floating between them. */
static int small_scene(doc *d, mesh *m, const char *dir, const char *name, int with_box) {
    static const float grey[3] = {0.8f, 0.8f, 0.8f}, box_c[3] = {0.6f, 0.5f, 0.4f},
                       black[3] = {0, 0, 0}, one[3] = {1, 1, 1};
    int mf, ml, mb;
    doc_reset(d);
    mf = doc_material(d, "floor", grey, -1, NULL, -1, 1.0);
    ml = doc_material(d, "light", black, -1, one, -1, 4.0);
    mb = with_box ? doc_material(d, "box", box_c, -1, NULL, -1, 1.0) : -1;
    quad_light_room(d, m, mf, ml);
    if (with_box) {
        const float lo[3] = {-0.3f, 0.6f, -0.3f}, hi[3] = {0.3f, 1.2f, 0.3f};
        add_box(d, m, "box", lo, hi, mb, NULL, 0);
    }
    quad_light_camera(d);
    return doc_write(d, dir, name, 50.0 * PI / 180.0, 1.0);
}

/* Closed-form animated scenes on the quad_light set-up (4 x 4 m floor of albedo 0.8, 1 x 1 m
 * light of radiance 4 facing down 2 m up, the same camera), 2 s of animation:
 *   anim_occluder: a 0.5 x 0.5 m plate at y = 1 (facing up) slides from x = -0.8 to +0.8
 *                  (LINEAR translation, keys at 0 and 2 s);
 *   anim_light:    the light's node moves from x = -0.8 to +0.8 (CUBICSPLINE, zero tangents:
 *                  x = -0.8 + 1.6 (3 s^2 - 2 s^3), s = t / 2) and tilts 20 degrees about +X
 *                  at t = 1 s (STEP rotation about the node's origin, the floor's centre).
 * tests/accuracy/test_anim_closed_form.c works out every frame from these numbers. */
static int anim_scene(doc *d, mesh *m, const char *dir, const char *name, int moving_light) {
    static const float grey[3] = {0.8f, 0.8f, 0.8f}, plate_c[3] = {0.5f, 0.5f, 0.5f},
                       black[3] = {0, 0, 0}, one[3] = {1, 1, 1};
    const float times[2] = {0.0f, 2.0f};
    int mf, ml, node;
    doc_reset(d);
    mf = doc_material(d, "floor", grey, -1, NULL, -1, 1.0);
    ml = doc_material(d, "light", black, -1, one, -1, 4.0);
    node = quad_light_room(d, m, mf, ml);
    if (moving_light) {
        float tv[2 * 9], rv[2 * 4], h = (float)(10.0 * PI / 180.0);
        memset(tv, 0, sizeof tv);
        tv[3] = -0.8f; /* key 0 value; tangents stay 0 */
        tv[9 + 3] = 0.8f;
        doc_anim(d, node, "translation", "CUBICSPLINE", 2, times, tv);
        {
            const float rt[2] = {0.0f, 1.0f};
            rv[0] = rv[1] = rv[2] = 0; rv[3] = 1;
            rv[4] = sinf(h); rv[5] = rv[6] = 0; rv[7] = cosf(h);
            doc_anim(d, node, "rotation", "STEP", 2, rt, rv);
        }
    } else {
        const float p0[3] = {-0.25f, 1, 0.25f}, p1[3] = {0.25f, 1, 0.25f}, p3[3] = {-0.25f, 1, -0.25f};
        float tv[6] = {-0.8f, 0, 0, 0.8f, 0, 0};
        int mp = doc_material(d, "plate", plate_c, -1, NULL, -1, 1.0);
        node = add_quad(d, m, "plate", p0, p1, p3, mp);
        doc_anim(d, node, "translation", "LINEAR", 2, times, tv);
    }
    quad_light_camera(d);
    return doc_write(d, dir, name, 50.0 * PI / 180.0, 1.0);
}

/* --highpoly mode: the box_shadow set-up (4 x 4 m floor, 1 x 1 m light 2 m up facing down)
 * with a 4 x 4 grid of UV spheres of `slices` x slices/2 segments floating under the light:
 * 16 * slices * (slices - 2) sphere triangles (slices 116: 211,584), for the benchmark's
 * triangle-count scaling. Written as DIR/highpoly_SLICES.gltf + .bin. */
static int highpoly(doc *d, mesh *m, const char *dir, int slices) {
    static const float grey[3] = {0.8f, 0.8f, 0.8f}, blue[3] = {0.3f, 0.45f, 0.75f},
                       black[3] = {0, 0, 0}, one[3] = {1, 1, 1};
    int mf, ml, mb, me, i, j;
    char name[64];
    doc_reset(d);
    mf = doc_material(d, "floor", grey, -1, NULL, -1, 1.0);
    ml = doc_material(d, "light", black, -1, one, -1, 4.0);
    mb = doc_material(d, "spheres", blue, -1, NULL, -1, 1.0);
    quad_light_room(d, m, mf, ml);
    mesh_reset(m);
    for (j = 0; j < 4; j++)
        for (i = 0; i < 4; i++) {
            const float c[3] = {-0.75f + 0.5f * (float)i, 0.5f + 0.1f * (float)((i + j) % 2),
                                -0.75f + 0.5f * (float)j};
            mesh_sphere(m, c, 0.18f, slices, slices / 2);
        }
    me = doc_mesh(d, "spheres", m, mb);
    doc_node(d, "spheres", me, -1, NULL, 0, 0, NULL, 0, 1);
    quad_light_camera(d);
    snprintf(name, sizeof name, "highpoly_%d", slices);
    return doc_write(d, dir, name, 50.0 * PI / 180.0, 16.0 / 9.0);
}

int main(int argc, char **argv) {
    doc d;
    mesh m;
    int ok;
    if (argc != 2 && !(argc == 4 && !strcmp(argv[1], "--highpoly"))) {
        fprintf(stderr, "usage: mkscene DIR   (writes demo.gltf, quad_light.gltf, box_shadow.gltf, demo_anim.gltf,\n"
                        "                      demo_wall.gltf, demo_lobby.gltf, demo_hall.gltf,\n"
                        "                      anim_occluder.gltf, anim_light.gltf)\n"
                        "       mkscene --highpoly DIR SLICES   (writes DIR/highpoly_SLICES.gltf)\n");
        return 2;
    }
    memset(&d, 0, sizeof d);
    memset(&m, 0, sizeof m);
    if (argc == 4 && !strcmp(argv[1], "--highpoly")) {
        int slices = atoi(argv[3]);
        if (slices < 4 || slices > 1024) {
            fprintf(stderr, "mkscene: --highpoly: SLICES must be in 4..1024\n");
            return 2;
        }
        ok = highpoly(&d, &m, argv[2], slices);
    } else {
    ok = demo(&d, &m, argv[1], 0, 0) && small_scene(&d, &m, argv[1], "quad_light", 0) &&
         small_scene(&d, &m, argv[1], "box_shadow", 1) && demo(&d, &m, argv[1], 1, 0) &&
         demo(&d, &m, argv[1], 0, 1) && demo(&d, &m, argv[1], 0, 2) && demo(&d, &m, argv[1], 0, 3) &&
         anim_scene(&d, &m, argv[1], "anim_occluder", 0) && anim_scene(&d, &m, argv[1], "anim_light", 1);
    }
    free(m.pos); free(m.nrm); free(m.uv); free(m.idx);
    free(d.bin.p); free(d.accessors.p); free(d.views.p); free(d.meshes.p); free(d.nodes.p);
    free(d.materials.p); free(d.images.p); free(d.textures.p); free(d.samplers.p); free(d.channels.p);
    return ok ? 0 : 1;
}
