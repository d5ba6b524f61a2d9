/* alvis install test: a tiny out-of-tree program on both libraries, built as C and as C++
 * against the staged install with only `pkg-config --cflags --libs alvis-platform` (which
 * brings alvis). Imports SCENE and creates an alvis surfaceless context (libalvis-platform;
 * tests/install/embed.c does without both, on libalvis alone), renders
 * one frame of SCENE (quad_light.gltf: a square light over a floor) and checks the pixels near
 * the image centre against Lambert's polygon formula (the floor there is unoccluded).
 * Prints "hello: centre X expected Y" and exits 0 when they agree within 10%. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <alvis.h>
#include <alvis_analytic.h>
#include <alvis_context.h>
#include <alvis_io.h>

#define N 64

int main(int argc, char **argv) {
    char err[512] = "";
    alvis_scene scene;
    alvis_context *ctx = NULL;
    alvis_renderer *r = NULL;
    alvis_renderer_desc desc;
    float *rgb = (float *)malloc(N * N * 3 * sizeof(float));
    if (argc != 2 || !rgb) return 2;
    if (alvis_scene_import(argv[1], &scene, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "hello: no context: %s\n", err);
        return 77; /* no GL here: the script counts it as skipped */
    }
    memset(&desc, 0, sizeof desc); /* 0 = default everywhere */
    desc.flags = ALVIS_FLAG_LINEAR_OUTPUT;
    if (alvis_renderer_create(&desc, &r) != ALVIS_OK || alvis_renderer_set_scene(r, &scene) != ALVIS_OK ||
        alvis_renderer_set_camera(r, &scene.camera) != ALVIS_OK ||
        alvis_renderer_render(r, 0, 0, 0, N, N, NULL) != ALVIS_OK ||
        alvis_renderer_read_linear(r, rgb) != ALVIS_OK) {
        fprintf(stderr, "hello: render: %s\n", r ? alvis_renderer_last_error(r) : "create failed");
        return 1;
    }
    /* the pixel at the centre: its ray hits the floor (y = 0) */
    float org[3], dir[3];
    alvis_camera_ray(&scene.camera, N, N, N / 2 + 0.5f, N / 2 + 0.5f, org, dir);
    float t = -org[1] / dir[1];
    float x[3] = {org[0] + t * dir[0], org[1] + t * dir[1], org[2] + t * dir[2]};
    float up[3] = {0.0f, 1.0f, 0.0f};
    const alvis_light *l = &scene.lights[0];
    float poly[4][3];
    for (int c = 0; c < 3; c++) {
        poly[0][c] = l->origin[c];
        poly[1][c] = l->origin[c] + l->edge_s[c];
        poly[2][c] = l->origin[c] + l->edge_s[c] + l->edge_t[c];
        poly[3][c] = l->origin[c] + l->edge_t[c];
    }
    float g = alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, up);
    const alvis_material *m = &scene.materials[scene.meshes[0].material];
    double expected = m->base_color[0] / 3.14159265358979 * l->radiance[0] * g;
    double got = rgb[((N / 2) * N + N / 2) * 3 + 0];
    printf("hello: centre %.5f expected %.5f (%s)\n", got, expected, alvis_context_describe(ctx));
    int ok = expected > 0.0 && fabs(got - expected) <= 0.1 * expected;
    alvis_renderer_destroy(r);
    alvis_context_destroy(ctx);
    alvis_scene_free(&scene);
    free(rgb);
    return ok ? 0 : 1;
}
