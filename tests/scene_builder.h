/* alvis tests: builds small scenes in memory (static storage, fixed capacities) so tests can
 * render closed-form cases without any file. Header-only; include once per test program.
 *
 *   tsb_reset();
 *   int floor = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
 *   tsb_quad(floor, p0, p1, p3);            // parallelogram p0, p1, p1 + p3 - p0, p3 (CCW)
 *   ...
 *   tsb_look_at(eye, target, yfov);
 *   alvis_scene *sc = tsb_finish();          // runs alvis_scene_finalize; NULL on failure
 */
#ifndef ALVIS_TEST_SCENE_BUILDER_H
#define ALVIS_TEST_SCENE_BUILDER_H
#include <math.h>
#include <string.h>

#include "alvis_base.h"

#define TSB_MAX_VERTS 65536
#define TSB_MAX_TRIS 65536
#define TSB_MAX_MESHES 128 /* 64 lights and their room (issue 19) */

static float tsb_pos[TSB_MAX_VERTS * 3], tsb_nrm[TSB_MAX_VERTS * 3], tsb_uv[TSB_MAX_VERTS * 2];
static uint32_t tsb_idx[TSB_MAX_TRIS * 3], tsb_trimesh[TSB_MAX_TRIS];
static alvis_mesh tsb_meshes[TSB_MAX_MESHES];
static alvis_material tsb_mats[TSB_MAX_MESHES];
static alvis_image tsb_images[8];
static alvis_light tsb_lights[TSB_MAX_MESHES];
static alvis_scene tsb_scene;
static alvis_status tsb_last_status;

static inline void tsb_reset(void) {
    memset(&tsb_scene, 0, sizeof tsb_scene);
    tsb_scene.positions = tsb_pos;
    tsb_scene.normals = tsb_nrm;
    tsb_scene.uvs = tsb_uv;
    tsb_scene.vertex_capacity = TSB_MAX_VERTS;
    tsb_scene.indices = tsb_idx;
    tsb_scene.tri_mesh = tsb_trimesh;
    tsb_scene.triangle_capacity = TSB_MAX_TRIS;
    tsb_scene.meshes = tsb_meshes;
    tsb_scene.mesh_capacity = TSB_MAX_MESHES;
    tsb_scene.materials = tsb_mats;
    tsb_scene.material_capacity = TSB_MAX_MESHES;
    tsb_scene.images = tsb_images;
    tsb_scene.image_capacity = 8;
    tsb_scene.lights = tsb_lights;
    tsb_scene.light_capacity = TSB_MAX_MESHES;
}

/* A material; emissive (er, eg, eb) > 0 makes every mesh using it an area light. */
static inline int tsb_material(float r, float g, float b, float er, float eg, float eb, int double_sided) {
    alvis_material *m = &tsb_mats[tsb_scene.material_count];
    memset(m, 0, sizeof *m);
    m->base_color[0] = r; m->base_color[1] = g; m->base_color[2] = b;
    m->emissive[0] = er; m->emissive[1] = eg; m->emissive[2] = eb;
    m->base_color_image = -1;
    m->emissive_image = -1;
    m->double_sided = double_sided;
    return (int)tsb_scene.material_count++;
}

/* Registers an image (pixels stay owned by the caller) and returns its index. */
static inline int tsb_image(int w, int h, float *rgb) {
    alvis_image *im = &tsb_images[tsb_scene.image_count];
    im->width = w; im->height = h; im->rgb = rgb;
    return (int)tsb_scene.image_count++;
}

static inline int tsb_begin_mesh(int material, const char *name) {
    alvis_mesh *m = &tsb_meshes[tsb_scene.mesh_count];
    memset(m, 0, sizeof *m);
    strncpy(m->name, name, ALVIS_NAME_MAX - 1);
    m->first_triangle = tsb_scene.triangle_count;
    m->first_vertex = tsb_scene.vertex_count;
    m->material = material;
    m->world[0] = m->world[5] = m->world[10] = m->world[15] = 1.0f;
    return (int)tsb_scene.mesh_count++;
}

static inline void tsb_end_mesh(void) {
    alvis_mesh *m = &tsb_meshes[tsb_scene.mesh_count - 1];
    m->triangle_count = tsb_scene.triangle_count - m->first_triangle;
    m->vertex_count = tsb_scene.vertex_count - m->first_vertex;
}

static inline uint32_t tsb_vertex(const float p[3], const float n[3], float u, float v) {
    uint32_t i = tsb_scene.vertex_count++;
    memcpy(tsb_pos + i * 3, p, 3 * sizeof(float));
    memcpy(tsb_nrm + i * 3, n, 3 * sizeof(float));
    tsb_uv[i * 2] = u;
    tsb_uv[i * 2 + 1] = v;
    return i;
}

static inline void tsb_tri(uint32_t a, uint32_t b, uint32_t c) {
    uint32_t t = tsb_scene.triangle_count++;
    tsb_idx[t * 3] = a; tsb_idx[t * 3 + 1] = b; tsb_idx[t * 3 + 2] = c;
}

/* Parallelogram p0, p1, p1 + p3 - p0, p3, counter-clockwise seen from its front. uv (0,0) at p3
 * and (1,1) at p1, so with p0 bottom-left and p3 top-left the image appears upright. */
static inline int tsb_quad(int material, const float p0[3], const float p1[3], const float p3[3]) {
    float p2[3], e1[3], e2[3], n[3], len;
    uint32_t a, b, c, d;
    int k, mi = tsb_begin_mesh(material, "quad");
    for (k = 0; k < 3; k++) { p2[k] = p1[k] + p3[k] - p0[k]; e1[k] = p1[k] - p0[k]; e2[k] = p3[k] - p0[k]; }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0) { n[0] /= len; n[1] /= len; n[2] /= len; }
    a = tsb_vertex(p0, n, 0, 1);
    b = tsb_vertex(p1, n, 1, 1);
    c = tsb_vertex(p2, n, 1, 0);
    d = tsb_vertex(p3, n, 0, 0);
    tsb_tri(a, b, c);
    tsb_tri(a, c, d);
    tsb_end_mesh();
    return mi;
}

/* Axis-aligned box, faces outward. */
static inline int tsb_box(int material, const float lo[3], const float hi[3]) {
    static const int f[6][4][3] = {
        {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}, {{0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {0, 0, 0}},
        {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}}, {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}},
        {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, {{1, 0, 0}, {0, 0, 0}, {0, 1, 0}, {1, 1, 0}}};
    static const float fn[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    int i, j, mi = tsb_begin_mesh(material, "box");
    for (i = 0; i < 6; i++) {
        uint32_t v[4];
        for (j = 0; j < 4; j++) {
            float p[3];
            int k;
            for (k = 0; k < 3; k++) p[k] = f[i][j][k] ? hi[k] : lo[k];
            v[j] = tsb_vertex(p, fn[i], 0, 0);
        }
        tsb_tri(v[0], v[1], v[2]);
        tsb_tri(v[0], v[2], v[3]);
    }
    tsb_end_mesh();
    return mi;
}

/* A closed hexahedron, one mesh: corner i of v is the (i & 1, i & 2, i & 4) corner of a box
 * (any affine image of one: turned boxes, slabs), each face two triangles with its own flat
 * normal, wound outward (checked against the centre, so v may come mirrored). */
static inline int tsb_hexahedron(int material, float v[8][3], const char *name) {
    static const int f[6][4] = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3}, {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
    float c[3] = {0, 0, 0};
    int i, j, k, mi = tsb_begin_mesh(material, name);
    for (i = 0; i < 8; i++)
        for (k = 0; k < 3; k++) c[k] += v[i][k] / 8.0f;
    for (i = 0; i < 6; i++) {
        const float *a = v[f[i][0]], *b = v[f[i][1]], *d = v[f[i][3]];
        float e1[3], e2[3], n[3], m[3], len, s = 0.0f;
        uint32_t q[4];
        for (k = 0; k < 3; k++) {
            e1[k] = b[k] - a[k];
            e2[k] = d[k] - a[k];
            m[k] = (a[k] + v[f[i][2]][k]) * 0.5f - c[k];
        }
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (k = 0; k < 3; k++) s += n[k] * m[k];
        if (len > 0) for (k = 0; k < 3; k++) n[k] /= s < 0.0f ? -len : len;
        for (j = 0; j < 4; j++) q[j] = tsb_vertex(v[f[i][s < 0.0f ? 3 - j : j]], n, 0, 0);
        tsb_tri(q[0], q[1], q[2]);
        tsb_tri(q[0], q[2], q[3]);
    }
    tsb_end_mesh();
    return mi;
}

/* UV sphere with smooth normals. */
static inline int tsb_sphere(int material, const float c[3], float r, int slices, int stacks) {
    int i, j, mi = tsb_begin_mesh(material, "sphere");
    uint32_t base = tsb_scene.vertex_count;
    for (j = 0; j <= stacks; j++)
        for (i = 0; i <= slices; i++) {
            float th = 3.14159265f * (float)j / (float)stacks, ph = 6.2831853f * (float)i / (float)slices;
            float n[3], p[3];
            n[0] = sinf(th) * cosf(ph); n[1] = cosf(th); n[2] = -sinf(th) * sinf(ph);
            p[0] = c[0] + r * n[0]; p[1] = c[1] + r * n[1]; p[2] = c[2] + r * n[2];
            tsb_vertex(p, n, (float)i / (float)slices, (float)j / (float)stacks);
        }
    for (j = 0; j < stacks; j++)
        for (i = 0; i < slices; i++) {
            uint32_t a = base + (uint32_t)(j * (slices + 1) + i), b = a + 1;
            uint32_t d = a + (uint32_t)(slices + 1), e = d + 1;
            if (j > 0) tsb_tri(a, d, b);
            if (j < stacks - 1) tsb_tri(b, d, e);
        }
    tsb_end_mesh();
    return mi;
}

static inline void tsb_look_at(const float eye[3], const float target[3], float yfov) {
    float f[3], r[3], u[3], len;
    float *w = tsb_scene.camera.world;
    int k;
    for (k = 0; k < 3; k++) f[k] = target[k] - eye[k];
    len = sqrtf(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (k = 0; k < 3; k++) f[k] /= len;
    /* right = f x up(0,1,0) */
    r[0] = -f[2]; r[1] = 0; r[2] = f[0];
    len = sqrtf(r[0] * r[0] + r[2] * r[2]);
    if (len < 1e-6f) { r[0] = 1; r[2] = 0; len = 1; }
    r[0] /= len; r[2] /= len;
    u[0] = r[1] * f[2] - r[2] * f[1];
    u[1] = r[2] * f[0] - r[0] * f[2];
    u[2] = r[0] * f[1] - r[1] * f[0];
    memset(w, 0, 16 * sizeof(float));
    for (k = 0; k < 3; k++) { w[k] = r[k]; w[4 + k] = u[k]; w[8 + k] = -f[k]; w[12 + k] = eye[k]; }
    w[15] = 1.0f;
    tsb_scene.camera.yfov = yfov;
    tsb_scene.camera.znear = 0.01f;
    tsb_scene.camera.zfar = 100.0f;
    tsb_scene.has_camera = 1;
}

static inline alvis_scene *tsb_finish(void) {
    tsb_last_status = alvis_scene_finalize(&tsb_scene, NULL);
    return tsb_last_status == ALVIS_OK ? &tsb_scene : NULL;
}

/* Floor 4 x 4 at y = 0 (albedo 0.5), a 1 x 1 light at height 1.5 facing down (radiance 10),
 * optional occluder box; camera above the floor looking at it, or (light_visible) low and
 * looking up at the light. The CPU renderer's and the multires tests' scene. */
static inline alvis_scene *tsb_floor_scene(int occluder, int light_visible) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    float l0[3] = {-0.5f, 1.5f, -0.5f}, l1[3] = {0.5f, 1.5f, -0.5f}, l3[3] = {-0.5f, 1.5f, 0.5f};
    float eye[3] = {0, 3.0f, 3.2f}, target[3] = {0, 0, 0};
    int mf, ml;
    tsb_reset();
    mf = tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0);
    ml = tsb_material(0, 0, 0, 10, 10, 10, 0);
    tsb_quad(mf, f0, f1, f3);
    tsb_quad(ml, l0, l1, l3); /* CCW from below: faces -y */
    if (occluder) {
        float lo[3] = {-0.3f, 0.5f, -0.3f}, hi[3] = {0.3f, 0.8f, 0.3f};
        tsb_box(mf, lo, hi);
    }
    if (light_visible) {
        eye[1] = 0.8f;
        target[1] = 1.5f;
        target[2] = -0.01f;
    }
    tsb_look_at(eye, target, 0.9f);
    return tsb_finish();
}

#endif
