/* alvis tests: scene import (platform/import.c). The test writes its own small glTF (.gltf with
 * an external buffer and texture, .glb, base64-embedded) and OBJ/MTL files into a temp dir,
 * with content whose imported values are worked out here by hand: a nested, rotated and scaled
 * node, material factors, KHR_materials_emissive_strength, the light's corners, the camera. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "alvis_io.h"
#include "child.h"
#include "harness.h"

static char tmpdir[256];
static float lamp_sx = 2.0f; /* the lamp node's x scale; negative mirrors it */

static void path_in(char *dest, size_t cap, const char *name) {
    snprintf(dest, cap, "%s/%s", tmpdir, name);
}

static void write_file(const char *name, const void *p, size_t n) {
    char path[400];
    path_in(path, sizeof path, name);
    child_write_file(path, p, n);
}

/* ---- the test scene's binary buffer ----
 * mesh 0 "floor": 4x4 m quad at y = 0 facing +Y; mesh 1 "lamp": unit quad in its local xz plane
 * facing -Y, uv (0,0) (1,0) (1,1) (0,1) at a, b, c, d. Each mesh: POSITION (48 bytes), NORMAL
 * (48), TEXCOORD_0 (32), indices uint32 (24) = 152 bytes. */
static unsigned char buf[304];
static const float floor_p[12] = {-2, 0, 2, 2, 0, 2, 2, 0, -2, -2, 0, -2};
static const float lamp_p[12] = {-0.5f, 0, -0.5f, 0.5f, 0, -0.5f, 0.5f, 0, 0.5f, -0.5f, 0, 0.5f};
static const float lamp_uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};

static void build_buffer(float lamp_bump) {
    float fn[12], ln[12], fuv[8] = {0, 1, 1, 1, 1, 0, 0, 0}, lp[12];
    uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    int i;
    for (i = 0; i < 4; i++) {
        fn[i * 3] = 0; fn[i * 3 + 1] = 1; fn[i * 3 + 2] = 0;
        ln[i * 3] = 0; ln[i * 3 + 1] = -1; ln[i * 3 + 2] = 0;
    }
    memcpy(lp, lamp_p, sizeof lp);
    lp[7] += lamp_bump; /* vertex c off the plane */
    memcpy(buf + 0, floor_p, 48);
    memcpy(buf + 48, fn, 48);
    memcpy(buf + 96, fuv, 32);
    memcpy(buf + 128, idx, 24);
    memcpy(buf + 152, lp, 48);
    memcpy(buf + 200, ln, 48);
    memcpy(buf + 248, lamp_uv, 32);
    memcpy(buf + 280, idx, 24);
}

/* 2x2 sRGB PNG: row 0 = red-ish, green-ish; row 1 = blue-ish, grey */
static const unsigned char tex_px[12] = {200, 10, 20, 30, 180, 40, 5, 15, 220, 128, 128, 128};
typedef struct membuf { unsigned char *p; size_t n, cap; } membuf;
static void mb_write(png_structp png, png_bytep d, png_size_t len) {
    membuf *m = (membuf *)png_get_io_ptr(png);
    if (m->n + len > m->cap) { m->cap = (m->n + len) * 2; m->p = (unsigned char *)realloc(m->p, m->cap); }
    memcpy(m->p + m->n, d, len);
    m->n += len;
}
static void mb_flush(png_structp png) { (void)png; }
static membuf tex_png(void) {
    membuf m = {NULL, 0, 0};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) { png_destroy_write_struct(&png, &info); m.n = 0; return m; }
    png_set_write_fn(png, &m, mb_write, mb_flush);
    png_set_IHDR(png, info, 2, 2, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_write_row(png, tex_px);
    png_write_row(png, tex_px + 6);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return m;
}

static double eotf(double v) { return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4); }

/* The glTF JSON. buffer_uri NULL: no uri (.glb). image_uri: the floor's baseColorTexture and
 * lamp's emissiveTexture, NULL for none. */
static int gltf_json(char *dest, size_t cap, const char *buffer_uri, const char *image_uri) {
    char bufdecl[2048], images[1024] = "", floor_tex[128] = "", lamp_tex[128] = "";
    const char *acc_fmt = "{\"bufferView\":%d,\"componentType\":%d,\"count\":%d,\"type\":\"%s\"%s}";
    char accessors[2048] = "", views[2048] = "";
    int i;
    if (buffer_uri)
        snprintf(bufdecl, sizeof bufdecl, "{\"byteLength\":304,\"uri\":\"%s\"}", buffer_uri);
    else
        snprintf(bufdecl, sizeof bufdecl, "{\"byteLength\":304}");
    if (image_uri) {
        snprintf(images, sizeof images,
                 ",\"images\":[{\"uri\":\"%s\"}],\"textures\":[{\"source\":0}]", image_uri);
        snprintf(floor_tex, sizeof floor_tex, ",\"baseColorTexture\":{\"index\":0}");
        snprintf(lamp_tex, sizeof lamp_tex, ",\"emissiveTexture\":{\"index\":0}");
    }
    for (i = 0; i < 8; i++) {
        static const int off[4] = {0, 48, 96, 128}, len[4] = {48, 48, 32, 24};
        int m = i / 4, k = i % 4;
        char tmp[400];
        snprintf(tmp, sizeof tmp, "%s{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":%d}", i ? "," : "",
                 m * 152 + off[k], len[k]);
        strcat(views, tmp);
        snprintf(tmp, sizeof tmp, acc_fmt, i, k == 3 ? 5125 : 5126, k == 3 ? 6 : 4,
                 k == 2 ? "VEC2" : (k == 3 ? "SCALAR" : "VEC3"),
                 k == 0 ? (m == 0 ? ",\"min\":[-2,0,-2],\"max\":[2,0,2]"
                                  : ",\"min\":[-0.5,0,-0.5],\"max\":[0.5,0.3,0.5]")
                        : "");
        if (i) strcat(accessors, ",");
        strcat(accessors, tmp);
    }
    return snprintf(
        dest, cap,
        "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_materials_emissive_strength\"],"
        "\"scene\":0,\"scenes\":[{\"nodes\":[0,1,3]}],"
        "\"nodes\":[{\"name\":\"floor\",\"mesh\":0},"
        "{\"name\":\"parent\",\"translation\":[0,2,0],\"rotation\":[0,0.70710678,0,0.70710678],\"children\":[2]},"
        "{\"name\":\"lamp\",\"mesh\":1,\"translation\":[1,0,0],\"scale\":[%g,1,1]},"
        "{\"name\":\"rig\",\"translation\":[0,1,0],\"rotation\":[0,0.70710678,0,0.70710678],\"children\":[4]},"
        "{\"name\":\"cam\",\"camera\":0,\"translation\":[0,0,5]}],"
        "\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":0.9,\"aspectRatio\":1.5,\"znear\":0.1,\"zfar\":50}}],"
        "\"meshes\":[{\"name\":\"floor_mesh\",\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TEXCOORD_0\":2},\"indices\":3,\"material\":0}]},"
        "{\"name\":\"lamp_mesh\",\"primitives\":[{\"attributes\":{\"POSITION\":4,\"NORMAL\":5,\"TEXCOORD_0\":6},\"indices\":7,\"material\":1}]}],"
        "\"materials\":[{\"name\":\"grey\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.5,0.6,0.7,1]%s}},"
        "{\"name\":\"light\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0,0,0,1]},\"emissiveFactor\":[1,0.5,0.25]%s,"
        "\"extensions\":{\"KHR_materials_emissive_strength\":{\"emissiveStrength\":4}}}]"
        "%s,\"buffers\":[%s],\"bufferViews\":[%s],\"accessors\":[%s]}",
        (double)lamp_sx, floor_tex, lamp_tex, images, bufdecl, views, accessors);
}

/* The lamp's local point p through scale (2,1,1), translation (1,0,0), rotation 90 deg about
 * +Y ((x,y,z) -> (z,y,-x)), translation (0,2,0): its world position. */
static void lamp_world(const float *p, float *dest) {
    float x = lamp_sx * p[0] + 1.0f, y = p[1], z = p[2];
    dest[0] = z;
    dest[1] = y + 2.0f;
    dest[2] = -x;
}

static void check_scene_a(const alvis_scene *s, int textured) {
    uint32_t lm = 0, fl = 0, i;
    float a[3], b[3], d[3];
    CHECK(s->vertex_count == 8);
    CHECK(s->triangle_count == 4);
    CHECK(s->mesh_count == 2);
    for (i = 0; i < s->mesh_count; i++) {
        if (!strcmp(s->meshes[i].name, "lamp")) lm = i;
        if (!strcmp(s->meshes[i].name, "floor")) fl = i;
    }
    CHECK(!strcmp(s->meshes[lm].name, "lamp") && !strcmp(s->meshes[fl].name, "floor"));
    if (s->mesh_count != 2) return;
    /* nested node transform on a vertex: the lamp's vertex a (uv (0,0)) */
    lamp_world(lamp_p, a);
    lamp_world(lamp_p + 3, b);
    lamp_world(lamp_p + 9, d);
    {
        const alvis_mesh *m = &s->meshes[lm];
        int found = 0;
        for (i = m->first_vertex; i < m->first_vertex + m->vertex_count; i++) {
            const float *p = s->positions + i * 3, *uv = s->uvs + i * 2, *n = s->normals + i * 3;
            if (fabsf(uv[0]) < 1e-6f && fabsf(uv[1]) < 1e-6f) {
                found = 1;
                CHECK_NEAR(p[0], a[0], 1e-5); CHECK_NEAR(p[1], a[1], 1e-5); CHECK_NEAR(p[2], a[2], 1e-5);
                CHECK_NEAR(n[0], 0, 1e-5); CHECK_NEAR(n[1], -1, 1e-5); CHECK_NEAR(n[2], 0, 1e-5);
            }
        }
        CHECK(found);
        CHECK_NEAR(m->world[12], 0.0, 1e-6);
        CHECK_NEAR(m->world[13], 2.0, 1e-6);
        CHECK_NEAR(m->world[14], -1.0, 1e-6); /* child translation (1,0,0) rotated to (0,0,-1) */
    }
    /* materials */
    {
        const alvis_material *g = &s->materials[s->meshes[fl].material];
        const alvis_material *l = &s->materials[s->meshes[lm].material];
        CHECK(!strcmp(g->name, "grey"));
        CHECK_NEAR(g->base_color[0], 0.5, 1e-6); CHECK_NEAR(g->base_color[1], 0.6, 1e-6);
        CHECK_NEAR(g->base_color[2], 0.7, 1e-6);
        CHECK(g->emissive[0] == 0 && g->emissive[1] == 0 && g->emissive[2] == 0);
        CHECK(!strcmp(l->name, "light"));
        CHECK_NEAR(l->emissive[0], 4.0, 1e-6); /* emissiveFactor x emissiveStrength 4 */
        CHECK_NEAR(l->emissive[1], 2.0, 1e-6);
        CHECK_NEAR(l->emissive[2], 1.0, 1e-6);
        CHECK(g->double_sided == 0 && l->double_sided == 0);
        if (textured) {
            CHECK(g->base_color_image >= 0 && g->base_color_image == l->emissive_image);
            CHECK(s->image_count == 1);
            if (s->image_count == 1) {
                const alvis_image *im = &s->images[0];
                CHECK(im->width == 2 && im->height == 2);
                if (im->rgb)
                    for (i = 0; i < 12; i++) CHECK_NEAR(im->rgb[i], eotf(tex_px[i] / 255.0), 1e-6);
            }
        } else {
            CHECK(g->base_color_image == -1 && l->emissive_image == -1);
        }
    }
    /* the light: origin at uv (0,0), edges along uv s and t */
    CHECK(s->light_count == 1);
    if (s->light_count == 1) {
        const alvis_light *L = &s->lights[0];
        int k;
        CHECK(L->mesh == lm);
        CHECK(!strcmp(L->name, "lamp"));
        for (k = 0; k < 3; k++) {
            CHECK_NEAR(L->origin[k], a[k], 1e-5);
            CHECK_NEAR(L->edge_s[k], b[k] - a[k], 1e-5);
            CHECK_NEAR(L->edge_t[k], d[k] - a[k], 1e-5);
        }
        CHECK_NEAR(L->normal[0], 0, 1e-6); CHECK_NEAR(L->normal[1], -1, 1e-6); CHECK_NEAR(L->normal[2], 0, 1e-6);
        CHECK_NEAR(L->area, 2.0, 1e-5);
        CHECK_NEAR(L->radiance[0], 4.0, 1e-6);
        CHECK(L->two_sided == 0);
        CHECK((L->image != NULL) == (textured != 0));
    }
    /* camera: node "cam" at (0,0,5) under "rig" (rotated 90 deg about +Y, at (0,1,0)):
     * world position (5,1,0), looking down -X */
    CHECK(s->has_camera == 1);
    CHECK_NEAR(s->camera.yfov, 0.9, 1e-5);
    CHECK_NEAR(s->camera.znear, 0.1, 1e-6);
    CHECK_NEAR(s->camera.zfar, 50, 1e-4);
    CHECK_NEAR(s->camera.world[12], 5, 1e-5);
    CHECK_NEAR(s->camera.world[13], 1, 1e-5);
    CHECK_NEAR(s->camera.world[14], 0, 1e-5);
    {
        float org[3], dir[3];
        alvis_camera_ray(&s->camera, 2, 2, 1.0f, 1.0f, org, dir);
        CHECK_NEAR(dir[0], -1, 1e-5); CHECK_NEAR(dir[1], 0, 1e-5); CHECK_NEAR(dir[2], 0, 1e-5);
    }
    /* bounds: floor and lamp */
    CHECK_NEAR(s->bounds_min[0], -2, 1e-5); CHECK_NEAR(s->bounds_max[1], 2, 1e-5);
    CHECK_NEAR(s->bounds_min[2], -2, 1e-5);
}

static char json[16384];

static void test_gltf_external(void) {
    alvis_scene s;
    char path[400], err[512];
    membuf png = tex_png();
    build_buffer(0);
    write_file("a.bin", buf, sizeof buf);
    write_file("tex.png", png.p, png.n);
    free(png.p);
    gltf_json(json, sizeof json, "a.bin", "tex.png");
    write_file("a.gltf", json, strlen(json));
    path_in(path, sizeof path, "a.gltf");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_OK);
    if (err[0]) fprintf(stderr, "%s\n", err);
    check_scene_a(&s, 1);
    alvis_scene_free(&s);
    CHECK(s.positions == NULL && s.triangle_count == 0);
}

static void test_glb(void) {
    alvis_scene s;
    char path[400], err[512];
    unsigned char *glb;
    uint32_t jl, total, hdr[3], ch[2];
    FILE *f;
    build_buffer(0);
    gltf_json(json, sizeof json, NULL, NULL);
    jl = (uint32_t)strlen(json);
    while (jl % 4) json[jl++] = ' ';
    json[jl] = 0;
    total = 12 + 8 + jl + 8 + (uint32_t)sizeof buf;
    glb = (unsigned char *)malloc(total);
    memcpy(hdr, "glTF", 4);
    hdr[1] = 2;
    hdr[2] = total;
    memcpy(glb, hdr, 12);
    ch[0] = jl;
    ch[1] = 0x4E4F534Au;
    memcpy(glb + 12, ch, 8);
    memcpy(glb + 20, json, jl);
    ch[0] = (uint32_t)sizeof buf;
    ch[1] = 0x004E4942u;
    memcpy(glb + 20 + jl, ch, 8);
    memcpy(glb + 28 + jl, buf, sizeof buf);
    path_in(path, sizeof path, "a.glb");
    f = fopen(path, "wb");
    if (f) { fwrite(glb, 1, total, f); fclose(f); }
    free(glb);
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_OK);
    if (err[0]) fprintf(stderr, "%s\n", err);
    check_scene_a(&s, 0);
    alvis_scene_free(&s);
}

static void test_gltf_embedded(void) {
    alvis_scene s;
    char path[400], err[512];
    static char buf_uri[1024], img_uri[4096];
    membuf png = tex_png();
    build_buffer(0);
    strcpy(buf_uri, "data:application/octet-stream;base64,");
    child_base64(buf, sizeof buf, buf_uri + strlen(buf_uri));
    strcpy(img_uri, "data:image/png;base64,");
    child_base64(png.p, png.n, img_uri + strlen(img_uri));
    free(png.p);
    gltf_json(json, sizeof json, buf_uri, img_uri);
    write_file("emb.gltf", json, strlen(json));
    path_in(path, sizeof path, "emb.gltf");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_OK);
    if (err[0]) fprintf(stderr, "%s\n", err);
    check_scene_a(&s, 1);
    alvis_scene_free(&s);
}

static void test_obj_mtl(void) {
    static const char obj[] =
        "mtllib t.mtl\n"
        "o ground\nv -1 0 1\nv 1 0 1\nv 1 0 -1\nv -1 0 -1\nvn 0 1 0\nusemtl floormat\n"
        "f 1//1 2//1 3//1 4//1\n"
        "o panel\nv -0.5 2 -0.25\nv -0.5 2 0.25\nv 0.5 2 0.25\nv 0.5 2 -0.25\nvn 0 -1 0\n"
        "usemtl glow\nf 8//2 7//2 6//2 5//2\n";
    static const char mtl[] = "newmtl floormat\nKd 0.2 0.4 0.6\n\nnewmtl glow\nKd 0 0 0\nKe 3 2 1\n";
    alvis_scene s;
    char path[400], err[512];
    uint32_t i, fl = 99, pa = 99;
    write_file("t.obj", obj, sizeof obj - 1);
    write_file("t.mtl", mtl, sizeof mtl - 1);
    path_in(path, sizeof path, "t.obj");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_OK);
    if (err[0]) fprintf(stderr, "%s\n", err);
    CHECK(s.triangle_count == 4);
    CHECK(s.has_camera == 0);
    for (i = 0; i < s.mesh_count; i++) {
        if (!strcmp(s.meshes[i].name, "ground")) fl = i;
        if (!strcmp(s.meshes[i].name, "panel")) pa = i;
    }
    CHECK(fl < s.mesh_count && pa < s.mesh_count);
    if (fl < s.mesh_count && pa < s.mesh_count) {
        const alvis_material *g = &s.materials[s.meshes[fl].material];
        const alvis_material *l = &s.materials[s.meshes[pa].material];
        CHECK_NEAR(g->base_color[0], 0.2, 1e-6); CHECK_NEAR(g->base_color[1], 0.4, 1e-6);
        CHECK_NEAR(g->base_color[2], 0.6, 1e-6);
        CHECK(!alvis_material_is_emissive(g));
        CHECK_NEAR(l->emissive[0], 3, 1e-6); CHECK_NEAR(l->emissive[1], 2, 1e-6);
        CHECK_NEAR(l->emissive[2], 1, 1e-6);
    }
    CHECK(s.light_count == 1);
    if (s.light_count == 1) {
        CHECK(s.lights[0].mesh == pa);
        CHECK_NEAR(s.lights[0].area, 0.5, 1e-5);
        CHECK_NEAR(s.lights[0].normal[1], -1, 1e-5);
        CHECK_NEAR(s.lights[0].origin[1], 2, 1e-5);
    }
    alvis_scene_free(&s);
}

/* A mirroring node (scale -2 in x) keeps the lamp's front face and normal facing down: the
 * winding is flipped along with the geometry, as glTF specifies for a negative determinant. */
static void test_mirrored_node(void) {
    alvis_scene s;
    char path[400], err[512];
    lamp_sx = -2.0f;
    build_buffer(0);
    write_file("m.bin", buf, sizeof buf);
    gltf_json(json, sizeof json, "m.bin", NULL);
    write_file("m.gltf", json, strlen(json));
    lamp_sx = 2.0f;
    path_in(path, sizeof path, "m.gltf");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_OK);
    if (err[0]) fprintf(stderr, "%s\n", err);
    CHECK(s.light_count == 1);
    if (s.light_count == 1) {
        const alvis_light *L = &s.lights[0];
        float a[3], b[3], d[3];
        int k;
        lamp_sx = -2.0f;
        lamp_world(lamp_p, a);
        lamp_world(lamp_p + 3, b);
        lamp_world(lamp_p + 9, d);
        lamp_sx = 2.0f;
        CHECK_NEAR(L->normal[1], -1, 1e-6);
        CHECK_NEAR(L->area, 2.0, 1e-5);
        for (k = 0; k < 3; k++) {
            CHECK_NEAR(L->origin[k], a[k], 1e-5);
            CHECK_NEAR(L->edge_s[k], b[k] - a[k], 1e-5);
            CHECK_NEAR(L->edge_t[k], d[k] - a[k], 1e-5);
        }
        for (k = 0; k < 4; k++) CHECK_NEAR(s.normals[(s.meshes[L->mesh].first_vertex + k) * 3 + 1], -1, 1e-6);
    }
    alvis_scene_free(&s);
}

static void test_missing_file(void) {
    alvis_scene s;
    char path[400], err[512];
    path_in(path, sizeof path, "nope.gltf");
    memset(&s, 0x5A, sizeof s);
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_E_IO);
    CHECK(strstr(err, path) == err);
    CHECK(strchr(err, '\n') == NULL);
    CHECK(s.positions == NULL && s.triangle_count == 0 && s.lights == NULL);
}

static void test_malformed(void) {
    static const char bad[] = "{ \"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {{{ not json";
    static const char empty[] = "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
                                "\"nodes\":[{\"name\":\"n\"}]}";
    alvis_scene s;
    char path[400], err[512];
    alvis_status st;
    write_file("bad.gltf", bad, sizeof bad - 1);
    path_in(path, sizeof path, "bad.gltf");
    st = alvis_scene_import(path, &s, err, sizeof err);
    CHECK(st == ALVIS_E_PARSE);
    CHECK(strstr(err, path) == err);
    CHECK(strchr(err, '\n') == NULL);
    CHECK(s.positions == NULL && s.mesh_count == 0);
    /* a valid glTF without geometry */
    write_file("empty.gltf", empty, sizeof empty - 1);
    path_in(path, sizeof path, "empty.gltf");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_E_PARSE);
    CHECK(strstr(err, "no triangles") != NULL);
    if (!strstr(err, "no triangles")) fprintf(stderr, "%s\n", err);
    CHECK(s.positions == NULL);
    /* a .glb that ends inside its header */
    write_file("short.glb", "glTF\2\0\0\0", 8);
    path_in(path, sizeof path, "short.glb");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_E_PARSE);
    CHECK(s.positions == NULL);
    /* a buffer shorter than its declared byteLength */
    build_buffer(0);
    write_file("shortbuf.bin", buf, 100);
    gltf_json(json, sizeof json, "shortbuf.bin", NULL);
    write_file("shortbuf.gltf", json, strlen(json));
    path_in(path, sizeof path, "shortbuf.gltf");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_E_PARSE);
    CHECK(strstr(err, "shortbuf.bin") != NULL);
    CHECK(s.positions == NULL);
    /* a buffer file that is not there */
    gltf_json(json, sizeof json, "gone.bin", NULL);
    write_file("gone.gltf", json, strlen(json));
    path_in(path, sizeof path, "gone.gltf");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_E_IO);
    CHECK(strstr(err, "gone.bin") != NULL);
    CHECK(s.positions == NULL);
}

static void test_non_planar_light(void) {
    alvis_scene s;
    char path[400], err[512];
    build_buffer(0.3f);
    write_file("np.bin", buf, sizeof buf);
    gltf_json(json, sizeof json, "np.bin", NULL);
    write_file("np.gltf", json, strlen(json));
    path_in(path, sizeof path, "np.gltf");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_E_NOT_PLANAR);
    CHECK(strstr(err, path) == err);
    CHECK(strstr(err, "'lamp'") != NULL);
    CHECK(strstr(err, "not planar") != NULL);
    CHECK(s.positions == NULL && s.lights == NULL);
}

static void test_missing_texture(void) {
    alvis_scene s;
    char path[400], err[512];
    build_buffer(0);
    write_file("mt.bin", buf, sizeof buf);
    gltf_json(json, sizeof json, "mt.bin", "no_such_texture.png");
    write_file("mt.gltf", json, strlen(json));
    path_in(path, sizeof path, "mt.gltf");
    CHECK(alvis_scene_import(path, &s, err, sizeof err) == ALVIS_E_IO);
    CHECK(strstr(err, "no_such_texture.png") != NULL);
    CHECK(s.positions == NULL && s.images == NULL);
}

/* Solid meshes of the committed demo scene: every edge is shared by exactly two triangles (by
 * position, so uv seams do not count) and the signed volume is positive (outward winding). */
static void check_closed(const alvis_scene *s, uint32_t mi, double volume) {
    const alvis_mesh *m = &s->meshes[mi];
    uint32_t t, u, e, f, open = 0;
    double vol = 0;
    for (t = m->first_triangle; t < m->first_triangle + m->triangle_count; t++) {
        const uint32_t *ix = s->indices + t * 3;
        const float *a = s->positions + ix[0] * 3, *b = s->positions + ix[1] * 3, *c = s->positions + ix[2] * 3;
        vol += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
        for (e = 0; e < 3; e++) {
            const float *p = s->positions + ix[e] * 3, *q = s->positions + ix[(e + 1) % 3] * 3;
            int twins = 0;
            for (u = m->first_triangle; u < m->first_triangle + m->triangle_count; u++)
                for (f = 0; f < 3; f++) {
                    const float *p2 = s->positions + s->indices[u * 3 + f] * 3;
                    const float *q2 = s->positions + s->indices[u * 3 + (f + 1) % 3] * 3;
                    /* the opposite half-edge: q -> p */
                    if (fabsf(p2[0] - q[0]) + fabsf(p2[1] - q[1]) + fabsf(p2[2] - q[2]) < 1e-5f &&
                        fabsf(q2[0] - p[0]) + fabsf(q2[1] - p[1]) + fabsf(q2[2] - p[2]) < 1e-5f)
                        twins++;
                }
            if (twins != 1) open++;
        }
    }
    if (open) fprintf(stderr, "mesh %s: %u unmatched half-edges\n", m->name, open);
    CHECK(open == 0);
    CHECK_NEAR(vol, volume, 0.02 * volume);
}

static void test_demo_scene(void) {
    alvis_scene s;
    char err[512];
    uint32_t i, screen = 99, floor_m = 99;
    CHECK(alvis_scene_import("data/scenes/demo.gltf", &s, err, sizeof err) == ALVIS_OK);
    if (err[0]) fprintf(stderr, "%s\n", err);
    CHECK(s.triangle_count > 500 && s.triangle_count < 20000);
    CHECK(s.light_count == 1);
    for (i = 0; i < s.mesh_count; i++) {
        const char *n = s.meshes[i].name;
        if (!strcmp(n, "screen")) screen = i;
        if (!strcmp(n, "floor")) floor_m = i;
        if (!strcmp(n, "box_large")) check_closed(&s, i, 0.8 * 0.8 * 0.8);
        if (!strcmp(n, "box_small")) check_closed(&s, i, 0.5 * 0.5 * 0.5);
        if (!strcmp(n, "pole")) check_closed(&s, i, 0.05 * 0.05 * 2.2);
        if (!strcmp(n, "table_top")) check_closed(&s, i, 1.2 * 0.05 * 0.7);
        if (!strncmp(n, "table_leg_", 10)) check_closed(&s, i, 0.05 * 0.05 * 0.72);
        /* a 24 x 16 UV sphere of radius 0.45 has a little less volume than the ball */
        if (!strcmp(n, "sphere")) check_closed(&s, i, 4.0 / 3.0 * 3.14159265 * 0.45 * 0.45 * 0.45 * 0.96);
    }
    CHECK(screen < s.mesh_count && floor_m < s.mesh_count);
    if (s.light_count == 1 && screen < s.mesh_count) {
        const alvis_light *L = &s.lights[0];
        const alvis_material *mt = &s.materials[s.meshes[screen].material];
        float x[3] = {0, 0, -1.47f}, E[3] = {0, 0, 0};
        int a, b, k, N = 64;
        CHECK(!strcmp(mt->name, "screen"));
        CHECK(L->mesh == screen);
        CHECK_NEAR(L->area, 3.2 * 1.8, 1e-4);
        CHECK_NEAR(L->normal[2], 1, 1e-6);
        /* uv (0,0) = the image's top-left at the screen's top-left seen from the room */
        CHECK_NEAR(L->origin[0], -1.6, 1e-5); CHECK_NEAR(L->origin[1], 2.4, 1e-5);
        CHECK_NEAR(L->origin[2], -2.97, 1e-5);
        CHECK_NEAR(L->edge_s[0], 3.2, 1e-5); CHECK_NEAR(L->edge_t[1], -1.8, 1e-5);
        CHECK(L->image != NULL && L->image->width == 128 && L->image->height == 72);
        /* the test card's red corner marker sits at uv (0.05, 0.1) */
        if (L->image) {
            float c[3];
            alvis_light_radiance(L, 0.05f, 0.1f, c);
            CHECK(c[0] > 10.0f * (c[1] + 1e-3f) && c[2] < 1e-3f);
        }
        /* floor radiance 1.5 m in front of the screen by brute force over the light
         * (nothing occludes that point): albedo 0.6 / pi * E, aimed at ~0.4 */
        for (a = 0; a < N; a++)
            for (b = 0; b < N; b++) {
                float sp = (a + 0.5f) / N, tp = (b + 0.5f) / N, y[3], d[3], r2, cx, cy, Le[3];
                for (k = 0; k < 3; k++) { y[k] = L->origin[k] + sp * L->edge_s[k] + tp * L->edge_t[k]; d[k] = x[k] - y[k]; }
                r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                cy = (d[0] * L->normal[0] + d[1] * L->normal[1] + d[2] * L->normal[2]) / sqrtf(r2);
                cx = -d[1] / sqrtf(r2);
                if (cy <= 0 || cx <= 0) continue;
                alvis_light_radiance(L, sp, tp, Le);
                for (k = 0; k < 3; k++) E[k] += Le[k] * cx * cy / r2 * L->area / (float)(N * N);
            }
        {
            const alvis_material *fm = &s.materials[s.meshes[floor_m].material];
            double Lo = fm->base_color[1] / 3.14159265 * (E[0] + E[1] + E[2]) / 3.0;
            CHECK_NEAR(fm->base_color[1], 0.6, 1e-6);
            CHECK(Lo > 0.2 && Lo < 0.6);
            CHECK_NEAR(Lo, 0.4, 0.05);
        }
    }
    /* one textured non-emissive material (the checker) */
    {
        int textured = 0;
        for (i = 0; i < s.material_count; i++)
            if (s.materials[i].base_color_image >= 0) textured++;
        CHECK(textured == 1);
    }
    CHECK(s.has_camera);
    CHECK_NEAR(s.camera.yfov, 55.0 * 3.14159265 / 180.0, 1e-5);
    CHECK_NEAR(s.camera.world[12], 0, 1e-5); CHECK_NEAR(s.camera.world[13], 1.6, 1e-5);
    CHECK_NEAR(s.camera.world[14], 2.8, 1e-5);
    {
        float org[3], dir[3], want[3] = {0, 0.7f - 1.6f, -1.5f - 2.8f}, len;
        len = sqrtf(want[1] * want[1] + want[2] * want[2]);
        alvis_camera_ray(&s.camera, 16, 9, 8.0f, 4.5f, org, dir);
        CHECK_NEAR(dir[0], 0, 1e-5); CHECK_NEAR(dir[1], want[1] / len, 1e-5);
        CHECK_NEAR(dir[2], want[2] / len, 1e-5);
    }
    alvis_scene_free(&s);
}

/* The small committed test scenes: one light each, the box scene has one more solid. */
static void test_small_scenes(void) {
    alvis_scene s;
    char err[512];
    CHECK(alvis_scene_import("data/scenes/quad_light.gltf", &s, err, sizeof err) == ALVIS_OK);
    CHECK(s.triangle_count == 4 && s.light_count == 1 && s.has_camera);
    if (s.light_count == 1) {
        CHECK_NEAR(s.lights[0].normal[1], -1, 1e-6);
        CHECK_NEAR(s.lights[0].area, 1, 1e-5);
        CHECK_NEAR(s.lights[0].radiance[0], 4, 1e-6);
        CHECK_NEAR(s.lights[0].origin[1], 2, 1e-6);
        CHECK(s.lights[0].image == NULL);
    }
    alvis_scene_free(&s);
    CHECK(alvis_scene_import("data/scenes/box_shadow.gltf", &s, err, sizeof err) == ALVIS_OK);
    CHECK(s.triangle_count == 16 && s.light_count == 1 && s.mesh_count == 3);
    if (s.mesh_count == 3) check_closed(&s, 2, 0.6 * 0.6 * 0.6);
    alvis_scene_free(&s);
}

int main(void) {
    snprintf(tmpdir, sizeof tmpdir, "/tmp/alvis_test_import_XXXXXX");
    if (!mkdtemp(tmpdir)) {
        printf("0 passed, 1 failed\n");
        return 1;
    }
    RUN(test_gltf_external);
    RUN(test_glb);
    RUN(test_gltf_embedded);
    RUN(test_obj_mtl);
    RUN(test_mirrored_node);
    RUN(test_missing_file);
    RUN(test_malformed);
    RUN(test_non_planar_light);
    RUN(test_missing_texture);
    RUN(test_demo_scene);
    RUN(test_small_scenes);
    child_rm_tree(tmpdir);
    TEST_MAIN_END();
}
