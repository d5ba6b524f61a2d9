/* alvis install test: an embedding app on the *installed* libalvis alone (pkg-config alvis:
 * -lalvis -lGLESv2 -lm -lpthread), plus the app's own -lEGL. Built as C and as C++, out of
 * tree, by tests/install/test_install.sh. What a kiosk app does:
 *   - it creates its own GLES 3.1 context with raw EGL calls (surfaceless display, a pbuffer
 *     surface where the display has configs, else a no-config context), no alvis helper;
 *   - it builds its scene by hand in its own arrays (core scene structs, no import): a 4 x 4 m
 *     floor (albedo 0.8) under a 0.5 x 0.5 m light facing down at 1 m height;
 *   - it renders one frame into its own framebuffer object (an RGBA8 texture, sRGB-encoded
 *     output) and reads it back with glReadPixels;
 *   - every pixel whose primary ray hits the open floor (away from its edges) must be within
 *     10% of Lambert's polygon formula (nothing occludes the light there), and every pixel whose
 *     ray hits nothing must be black;
 *   - it hands create two bad descs and wants a non-OK status with *dest set to NULL.
 * Prints one line per check ("ok ..." / "FAIL ..."); the bad-desc lines are "desc-ok NAME" or
 * "desc-fail NAME ..." (the script decides how they count). Exit 0 when the render checks
 * pass, 1 when one fails, 77 when there is no EGL/GLES 3.1 here (skipped). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl31.h>

#include <alvis.h>
#include <alvis_analytic.h>

#define N 64
#define HALF 0.25f  /* light half-size, m */
#define FLOOR 2.0f  /* floor half-size, m */
#define LIGHT_Y 1.0f
#define RADIANCE 5.0f
#define ALBEDO 0.8f

/* The app's own storage for its scene: 8 vertices, 4 triangles, 2 meshes. */
static float positions[8 * 3], normals[8 * 3], uvs[8 * 2];
static uint32_t indices[4 * 3], tri_mesh[4];
static alvis_mesh meshes[2];
static alvis_material materials[2];
static alvis_light lights[2];

/* Parallelogram p0, p1, p1 + p3 - p0, p3, counter-clockwise seen from its front. */
static void add_quad(alvis_scene *s, int material, const float p0[3], const float p1[3],
                     const float p3[3]) {
    uint32_t m = s->mesh_count++, v = s->vertex_count, t = s->triangle_count;
    float e1[3], e2[3], n[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = p1[k] - p0[k];
        e2[k] = p3[k] - p0[k];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++) {
        n[k] /= len;
        positions[(v + 0) * 3 + k] = p0[k];
        positions[(v + 1) * 3 + k] = p1[k];
        positions[(v + 2) * 3 + k] = p1[k] + p3[k] - p0[k];
        positions[(v + 3) * 3 + k] = p3[k];
        for (int c = 0; c < 4; c++) normals[(v + c) * 3 + k] = n[k];
    }
    const float uv[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    memcpy(uvs + v * 2, uv, sizeof uv);
    const uint32_t idx[6] = {v, v + 1, v + 2, v, v + 2, v + 3};
    memcpy(indices + t * 3, idx, sizeof idx);
    memset(&meshes[m], 0, sizeof meshes[m]);
    snprintf(meshes[m].name, sizeof meshes[m].name, "quad%u", (unsigned)m);
    meshes[m].first_triangle = t;
    meshes[m].triangle_count = 2;
    meshes[m].first_vertex = v;
    meshes[m].vertex_count = 4;
    meshes[m].material = material;
    meshes[m].world[0] = meshes[m].world[5] = meshes[m].world[10] = meshes[m].world[15] = 1.0f;
    s->vertex_count += 4;
    s->triangle_count += 2;
}

static void look_at(alvis_camera *cam, const float eye[3], const float target[3], float yfov) {
    float f[3], r[3], u[3];
    for (int k = 0; k < 3; k++) f[k] = target[k] - eye[k];
    float len = sqrtf(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; k++) f[k] /= len;
    r[0] = -f[2]; r[1] = 0.0f; r[2] = f[0]; /* f x (0, 1, 0) */
    len = sqrtf(r[0] * r[0] + r[2] * r[2]);
    r[0] /= len; r[2] /= len;
    u[0] = r[1] * f[2] - r[2] * f[1];
    u[1] = r[2] * f[0] - r[0] * f[2];
    u[2] = r[0] * f[1] - r[1] * f[0];
    memset(cam, 0, sizeof *cam);
    for (int k = 0; k < 3; k++) {
        cam->world[k] = r[k];
        cam->world[4 + k] = u[k];
        cam->world[8 + k] = -f[k];
        cam->world[12 + k] = eye[k];
    }
    cam->world[15] = 1.0f;
    cam->yfov = yfov;
    cam->znear = 0.05f;
    cam->zfar = 100.0f;
}

static alvis_status build_scene(alvis_scene *s) {
    memset(s, 0, sizeof *s);
    s->positions = positions; s->normals = normals; s->uvs = uvs;
    s->vertex_capacity = 8;
    s->indices = indices; s->tri_mesh = tri_mesh;
    s->triangle_capacity = 4;
    s->meshes = meshes; s->mesh_capacity = 2;
    s->materials = materials; s->material_capacity = 2;
    s->lights = lights; s->light_capacity = 2;
    memset(materials, 0, sizeof materials);
    for (int m = 0; m < 2; m++) {
        materials[m].base_color_image = materials[m].emissive_image = -1;
        for (int k = 0; k < 3; k++) materials[m].base_color[k] = m == 0 ? ALBEDO : 0.0f;
        for (int k = 0; k < 3; k++) materials[m].emissive[k] = m == 1 ? RADIANCE : 0.0f;
    }
    s->material_count = 2;
    const float f0[3] = {-FLOOR, 0, FLOOR}, f1[3] = {FLOOR, 0, FLOOR}, f3[3] = {-FLOOR, 0, -FLOOR};
    add_quad(s, 0, f0, f1, f3); /* normal +y */
    const float l0[3] = {-HALF, LIGHT_Y, -HALF}, l1[3] = {HALF, LIGHT_Y, -HALF},
                l3[3] = {-HALF, LIGHT_Y, HALF};
    add_quad(s, 1, l0, l1, l3); /* normal -y: faces the floor */
    const float eye[3] = {0.0f, 1.5f, 3.0f}, target[3] = {0.0f, 0.0f, 0.0f};
    look_at(&s->camera, eye, target, 0.87f); /* 50 degrees */
    s->has_camera = 1;
    uint32_t bad = 0;
    return alvis_scene_finalize(s, &bad);
}

/* The app's context: raw EGL 1.5, no alvis code. */
static int make_context(void) {
    EGLDisplay d = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    EGLint major = 0, minor = 0, n = 0;
    if (d == EGL_NO_DISPLAY || !eglInitialize(d, &major, &minor) || !eglBindAPI(EGL_OPENGL_ES_API))
        return 0;
    const EGLint cfg_attr[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE,
                               EGL_PBUFFER_BIT, EGL_NONE};
    EGLConfig cfg = NULL;
    if (!eglChooseConfig(d, cfg_attr, &cfg, 1, &n) || n < 1) cfg = NULL; /* no-config context */
    const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 1, EGL_NONE};
    EGLContext c = eglCreateContext(d, cfg, EGL_NO_CONTEXT, ctx_attr);
    if (c == EGL_NO_CONTEXT) return 0;
    EGLSurface surf = EGL_NO_SURFACE;
    if (cfg) {
        const EGLint pb[] = {EGL_WIDTH, N, EGL_HEIGHT, N, EGL_NONE};
        surf = eglCreatePbufferSurface(d, cfg, pb);
    }
    return eglMakeCurrent(d, surf, surf, c) == EGL_TRUE;
}

static float srgb_to_linear(unsigned char v) {
    float c = v / 255.0f;
    return c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f);
}

/* Where pixel (i, j) (j = 0 top) sees: 1 the floor at least `margin` m inside its edges (hit
 * point in x), 0 nothing at all, -1 anything else (the light, a floor edge). */
static int classify(const alvis_scene *s, int i, int j, float margin, float x[3]) {
    float org[3], dir[3];
    alvis_camera_ray(&s->camera, N, N, i + 0.5f, j + 0.5f, org, dir);
    float tl = dir[1] != 0.0f ? (LIGHT_Y - org[1]) / dir[1] : -1.0f;
    if (tl > 0.0f && fabsf(org[0] + tl * dir[0]) <= HALF + 0.05f &&
        fabsf(org[2] + tl * dir[2]) <= HALF + 0.05f)
        return -1;
    float t = dir[1] < 0.0f ? -org[1] / dir[1] : -1.0f;
    if (t <= 0.0f) return 0;
    for (int k = 0; k < 3; k++) x[k] = org[k] + t * dir[k];
    float m = fmaxf(fabsf(x[0]), fabsf(x[2]));
    if (m > FLOOR + 0.3f) return 0;
    return m < FLOOR - margin ? 1 : -1;
}

static double lambert(const alvis_scene *s, const float x[3]) {
    const alvis_light *l = &s->lights[0];
    float poly[4][3];
    const float up[3] = {0.0f, 1.0f, 0.0f};
    for (int c = 0; c < 3; c++) {
        poly[0][c] = l->origin[c];
        poly[1][c] = l->origin[c] + l->edge_s[c];
        poly[2][c] = l->origin[c] + l->edge_s[c] + l->edge_t[c];
        poly[3][c] = l->origin[c] + l->edge_t[c];
    }
    return ALBEDO / 3.14159265358979 * l->radiance[0] *
           alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, up);
}

/* Renders into the app's own FBO and checks every classified pixel. */
static int render_and_check(const alvis_scene *s) {
    alvis_renderer_desc desc;
    alvis_renderer *r = NULL;
    memset(&desc, 0, sizeof desc); /* 0 = default everywhere */
    GLuint tex = 0, fbo = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, N, N);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
    if (alvis_renderer_create(&desc, &r) != ALVIS_OK || alvis_renderer_set_scene(r, s) != ALVIS_OK ||
        alvis_renderer_set_camera(r, &s->camera) != ALVIS_OK ||
        alvis_renderer_render(r, fbo, 0, 0, N, N, NULL) != ALVIS_OK) {
        printf("FAIL render: %s\n", r ? alvis_renderer_last_error(r) : "create failed");
        return 0;
    }
    static unsigned char px[N * N * 4];
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glReadPixels(0, 0, N, N, GL_RGBA, GL_UNSIGNED_BYTE, px);
    int lit = 0, dark = 0, bad = 0;
    double worst = 0.0;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            float x[3];
            int k = classify(s, i, j, 0.3f, x);
            const unsigned char *p = px + ((N - 1 - j) * N + i) * 4; /* GL rows bottom-up */
            if (k == 0) {
                dark++;
                if (p[0] > 1 || p[1] > 1 || p[2] > 1) {
                    if (bad++ < 5) printf("FAIL pixel (%d,%d) sees nothing but is %d\n", i, j, p[0]);
                }
            } else if (k == 1) {
                double want = lambert(s, x), got = srgb_to_linear(p[0]);
                double e = fabs(got - want) / want;
                lit++;
                if (e > worst) worst = e;
                if (e > 0.10 && bad++ < 5)
                    printf("FAIL pixel (%d,%d) %.4f, Lambert %.4f\n", i, j, got, want);
            }
        }
    printf("%s %d floor pixels within %.1f%% of Lambert (10%% allowed), %d background pixels "
           "black\n", bad || lit < N * N / 8 || dark < N ? "FAIL" : "ok  ", lit, 100.0 * worst, dark);
    alvis_renderer_destroy(r);
    glDeleteFramebuffers(1, &fbo);
    glDeleteTextures(1, &tex);
    return !bad && lit >= N * N / 8 && dark >= N;
}

/* A bad desc must give a non-OK status and leave *dest NULL (poisoned first, so a create that
 * never writes it shows). */
static void bad_desc(const char *what, const alvis_renderer_desc *d) {
    static int poison;
    alvis_renderer *r = (alvis_renderer *)(void *)&poison;
    alvis_status st = alvis_renderer_create(d, &r);
    if (st != ALVIS_OK && r == NULL) {
        printf("desc-ok %s: %s\n", what, alvis_status_message(st));
        return;
    }
    printf("desc-fail %s: status %s, renderer %s\n", what, alvis_status_message(st),
           r == NULL ? "NULL" : r == (alvis_renderer *)(void *)&poison ? "left unset" : "handed back");
    if (st == ALVIS_OK && r && r != (alvis_renderer *)(void *)&poison) alvis_renderer_destroy(r);
}

int main(void) {
    alvis_scene scene;
    alvis_status st = build_scene(&scene);
    if (st != ALVIS_OK || scene.light_count != 1) {
        printf("FAIL scene: %s, %u lights\n", alvis_status_message(st), (unsigned)scene.light_count);
        return 1;
    }
    if (!make_context()) {
        printf("SKIP no EGL surfaceless GLES 3.1 context (0x%x)\n", (unsigned)eglGetError());
        return 77;
    }
    printf("embed: %s (%s)\n", (const char *)glGetString(GL_VERSION),
           (const char *)glGetString(GL_RENDERER));
    int ok = render_and_check(&scene);
    /* Bad descs (issue 16: validation at create). */
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.tile_w = 9; /* the CPU path refuses it; the interleave tile caps each axis */
    d.tile_h = 4;
    bad_desc("tile_w 9", &d);
    memset(&d, 0, sizeof d);
    d.flags = ALVIS_FLAG_RATIO | ALVIS_FLAG_NO_RATIO; /* contradictory filter flags */
    bad_desc("RATIO|NO_RATIO", &d);
    return ok ? 0 : 1;
}
