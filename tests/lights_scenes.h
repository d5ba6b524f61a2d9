/* alvis tests: scenes with many lights (issue 19), built in memory with scene_builder.h:
 * a video wall (C x R panels sharing one material and its emissive texture, each panel's UVs
 * its crop of it; 1 x 1 is the single panel of the same total area), and a ceiling of 8 x 8
 * small lights, some of them dark. Shared by tests/accuracy/test_lights.c and
 * tests/gles/test_lights.c. */
#ifndef ALVIS_TEST_LIGHTS_SCENES_H
#define ALVIS_TEST_LIGHTS_SCENES_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "alvis_bvh.h"
#include "scene_builder.h"

#define WALL_TEX 6 /* the wall's texture is WALL_TEX x WALL_TEX texels */
#define WALL_GAIN 3.0f
static float wall_tex[WALL_TEX * WALL_TEX * 3];
static const float wall_lo[3] = {-0.9f, 0.4f, -1.0f}, wall_size[2] = {1.8f, 1.2f};

static inline void wall_texel(int x, int y, float c[3]) {
    c[0] = (float)(x + 1) / WALL_TEX;
    c[1] = (float)(y + 1) / WALL_TEX;
    c[2] = 0.2f + 0.4f * (float)((x + 2 * y) % 3);
}

/* Panel (c, r) of a cols x rows wall (row 0 on top): its quad, its UVs the crop
 * [c/cols, (c+1)/cols] x [r/rows, (r+1)/rows] of the texture. */
static inline void wall_panel(int mat, int cols, int rows, int c, int r) {
    float w = wall_size[0] / (float)cols, h = wall_size[1] / (float)rows;
    float x0 = wall_lo[0] + w * (float)c, y1 = wall_lo[1] + wall_size[1] - h * (float)r;
    const float p0[3] = {x0, y1 - h, wall_lo[2]}, p1[3] = {x0 + w, y1 - h, wall_lo[2]},
                p3[3] = {x0, y1, wall_lo[2]};
    uint32_t v = tsb_scene.vertex_count;
    tsb_quad(mat, p0, p1, p3);
    snprintf(tsb_meshes[tsb_scene.mesh_count - 1].name, ALVIS_NAME_MAX, "panel_%d_%d", c, r);
    for (uint32_t k = v; k < v + 4; k++) {
        tsb_uv[k * 2] = ((float)c + tsb_uv[k * 2]) / (float)cols;
        tsb_uv[k * 2 + 1] = ((float)r + tsb_uv[k * 2 + 1]) / (float)rows;
    }
}

/* The room: a floor 4 x 4 and a box in front of the wall; camera looking at the wall from the
 * front (look = 1) or from above onto the floor (look = 0). */
static inline alvis_scene *wall_scene(int cols, int rows, int look) {
    tsb_reset();
    for (int y = 0; y < WALL_TEX; y++)
        for (int x = 0; x < WALL_TEX; x++) wall_texel(x, y, wall_tex + (y * WALL_TEX + x) * 3);
    int img = tsb_image(WALL_TEX, WALL_TEX, wall_tex);
    int fl = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    int ob = tsb_material(0.6f, 0.5f, 0.4f, 0, 0, 0, 0);
    int wm = tsb_material(1, 1, 1, WALL_GAIN, WALL_GAIN, WALL_GAIN, 0);
    tsb_mats[wm].emissive_image = img;
    const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    tsb_quad(fl, f0, f1, f3);
    const float lo[3] = {-0.25f, 0.0f, -0.2f}, hi[3] = {0.15f, 0.5f, 0.2f};
    tsb_box(ob, lo, hi);
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < cols; c++) wall_panel(wm, cols, rows, c, r);
    const float eye0[3] = {0.3f, 3.0f, 2.6f}, at0[3] = {0, 0, 0};
    const float eye1[3] = {0.0f, 1.0f, 1.8f}, at1[3] = {0, 1.0f, -1.0f};
    tsb_look_at(look ? eye1 : eye0, look ? at1 : at0, 0.9f);
    return tsb_finish();
}

/* A ceiling of 8 x 8 lights 0.2 x 0.2 m at y = 2 facing down, each its own colour; every
 * seventh shows a black image (a dark light: no VPLs). */
static float lights_black[3];
static inline alvis_scene *ceiling_scene(void) {
    tsb_reset();
    int black = tsb_image(1, 1, lights_black);
    int fl = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    int ob = tsb_material(0.6f, 0.5f, 0.4f, 0, 0, 0, 0);
    const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    tsb_quad(fl, f0, f1, f3);
    const float lo[3] = {-0.3f, 0.0f, -0.3f}, hi[3] = {0.3f, 0.8f, 0.3f};
    tsb_box(ob, lo, hi);
    for (int k = 0; k < 64; k++) {
        int i = k % 8, j = k / 8;
        float e = 1.0f + 0.5f * (float)((k * 5) % 7);
        int m = tsb_material(1, 1, 1, e * (0.5f + 0.5f * (float)(i % 2)), e, e * (0.5f + 0.06f * (float)j), 0);
        if (k % 7 == 3) tsb_mats[m].emissive_image = black;
        float x = -1.6f + 0.4f * (float)i, z = -1.6f + 0.4f * (float)j;
        const float l0[3] = {x, 2, z}, l1[3] = {x + 0.2f, 2, z}, l3[3] = {x, 2, z + 0.2f};
        tsb_quad(m, l0, l1, l3);
    }
    const float eye[3] = {0, 3.2f, 3.8f}, at[3] = {0, 0, 0};
    tsb_look_at(eye, at, 0.9f);
    return tsb_finish();
}

/* 1 where the pixel centre's primary ray hits a non-emissive surface (a receiver), else 0
 * (background and emitter pixels are left out of the comparisons). Caller frees. */
static inline unsigned char *receiver_mask(const alvis_scene *s, int w, int h) {
    size_t sz = alvis_bvh_size(s->triangle_count);
    void *mem = malloc(sz);
    unsigned char *m = calloc((size_t)w * (size_t)h, 1);
    alvis_bvh bvh;
    if (!mem || !m || alvis_bvh_build(s, mem, sz, &bvh) != ALVIS_OK) {
        free(mem);
        free(m);
        return NULL;
    }
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            float org[3], dir[3];
            alvis_hit hit;
            alvis_camera_ray(&s->camera, w, h, (float)i + 0.5f, (float)j + 0.5f, org, dir);
            if (!alvis_bvh_intersect(&bvh, org, dir, 0.0f, INFINITY, &hit)) continue;
            const alvis_material *mt = &s->materials[s->meshes[s->tri_mesh[hit.tri]].material];
            m[(size_t)j * (size_t)w + (size_t)i] = !alvis_material_is_emissive(mt);
        }
    free(mem);
    return m;
}

/* Relative RMSE of a against b over the masked pixels (all channels). */
static inline double masked_rel_rmse(const float *a, const float *b, const unsigned char *m,
                                     int n) {
    double e = 0.0, r = 0.0;
    for (int i = 0; i < n; i++) {
        if (!m[i]) continue;
        for (int c = 0; c < 3; c++) {
            double d = (double)a[i * 3 + c] - b[i * 3 + c];
            e += d * d;
            r += (double)b[i * 3 + c] * b[i * 3 + c];
        }
    }
    return r > 0.0 ? sqrt(e / r) : (e > 0.0 ? 1.0 : 0.0);
}
/* Pixel nearest to the world point x (the camera of the scene). */
static inline int project(const alvis_scene *s, const float x[3], int w, int h, int *pi, int *pj) {
    const float *c = s->camera.world;
    float d[3] = {x[0] - c[12], x[1] - c[13], x[2] - c[14]};
    float rx = d[0] * c[0] + d[1] * c[1] + d[2] * c[2];
    float uy = d[0] * c[4] + d[1] * c[5] + d[2] * c[6];
    float fz = -(d[0] * c[8] + d[1] * c[9] + d[2] * c[10]);
    float th = tanf(0.5f * s->camera.yfov), asp = (float)w / (float)h;
    if (!(fz > 0)) return 0;
    *pi = (int)floorf((rx / (fz * th * asp) + 1.0f) * 0.5f * (float)w);
    *pj = (int)floorf((1.0f - uy / (fz * th)) * 0.5f * (float)h);
    return *pi >= 0 && *pj >= 0 && *pi < w && *pj < h;
}

/* Each panel of the wall shows its crop: at a quarter of panel (c, r) from its top-left the
 * texel (2c, 2r) of the shared texture (its crop is 2 x 2 texels; texel() gives it), times
 * the gain. */
static inline int check_crops_of(const alvis_scene *s, const float *img, int w, int h,
                                 void (*texel)(int, int, float[3]), float gain) {
    int ok = 1;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            float pw = wall_size[0] / 3, ph = wall_size[1] / 3, x[3], t[3];
            x[0] = wall_lo[0] + pw * ((float)c + 0.25f);
            x[1] = wall_lo[1] + wall_size[1] - ph * ((float)r + 0.25f);
            x[2] = wall_lo[2];
            int i, j;
            if (!project(s, x, w, h, &i, &j)) { ok = 0; continue; }
            texel(2 * c, 2 * r, t);
            const float *q = img + ((size_t)j * (size_t)w + (size_t)i) * 3;
            for (int k = 0; k < 3; k++)
                if (!(fabsf(q[k] - gain * t[k]) <= 1e-3f * gain)) {
                    fprintf(stderr, "     panel %d,%d pixel %d,%d: %g, its crop %g\n", c, r, i, j,
                            q[k], gain * t[k]);
                    ok = 0;
                }
        }
    return ok;
}

static inline int check_crops(const alvis_scene *s, const float *img, int w, int h) {
    return check_crops_of(s, img, w, h, wall_texel, WALL_GAIN);
}

#endif
