/* glTF animation import (platform/import.c, platform/scene_anim.c) and bad animation input.
 * The test writes its own glTF: a floor and a lamp under a translated "rig" node, the lamp's
 * translation animated (LINEAR, STEP or CUBICSPLINE) from a base64 buffer, or from a .glb's BIN
 * chunk. Imported, the lamp must sit where the keys say (worked out here by hand); bad samplers,
 * times, keys and counts, and node trees assimp would recurse into 20,000 levels deep (issue 17:
 * a stack overflow), must make `alvis render` exit 2 with one line naming the file and write
 * nothing. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "alvis_io.h"
#include "child.h"
#include "harness.h"

static char bin[512], dir[64], outdir[128];

static const char *in_dir(const char *name) { return child_path(dir, name); }

static void write_file(const char *name, const void *p, size_t n) { child_write_file(in_dir(name), p, n); }

/* ---- the scene ----
 * buffer: floor positions (48), normals (48), indices (24); lamp positions, normals, indices
 * (120); key times (3 floats); key values (up to 9 VEC3) = 240 + 12 + 108 = 360 bytes. */
typedef struct anim_opts {
    const char *interp;     /* "LINEAR", "STEP", "CUBICSPLINE" */
    float times[3];
    int out_count;          /* VEC3 values the output accessor claims (3, or 9 for cubic) */
    int sampler;            /* the channel's sampler index */
    int input;              /* the sampler's input accessor (6 normally) */
    float nan_value;        /* 1: a NaN among the values */
    int target;             /* the animated node: 2 the lamp, 1 its parent "rig", 3 the camera */
} anim_opts;

static unsigned char buf[360];
static size_t buf_len = 360;

static void build_buffer(const anim_opts *o) {
    static const float floor_p[12] = {-2, 0, 2, 2, 0, 2, 2, 0, -2, -2, 0, -2};
    static const float lamp_p[12] = {-0.5f, 0, -0.5f, 0.5f, 0, -0.5f, 0.5f, 0, 0.5f, -0.5f, 0, 0.5f};
    float fn[12], ln[12], vals[27];
    uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    int i;
    for (i = 0; i < 4; i++) {
        fn[i * 3] = 0; fn[i * 3 + 1] = 1; fn[i * 3 + 2] = 0;
        ln[i * 3] = 0; ln[i * 3 + 1] = -1; ln[i * 3 + 2] = 0;
    }
    memcpy(buf + 0, floor_p, 48);
    memcpy(buf + 48, fn, 48);
    memcpy(buf + 96, idx, 24);
    memcpy(buf + 120, lamp_p, 48);
    memcpy(buf + 168, ln, 48);
    memcpy(buf + 216, idx, 24);
    memcpy(buf + 240, o->times, 12);
    memset(vals, 0, sizeof vals);
    if (!strcmp(o->interp, "CUBICSPLINE")) {
        /* per key: in-tangent 0, value, out-tangent 0 */
        vals[3] = 0; vals[4] = 2; vals[5] = 0;
        vals[12] = 1; vals[13] = 2; vals[14] = 0;
        vals[21] = 1; vals[22] = 2; vals[23] = 1;
    } else {
        vals[0] = 0; vals[1] = 2; vals[2] = 0;
        vals[3] = 1; vals[4] = 2; vals[5] = 0;
        vals[6] = 1; vals[7] = 2; vals[8] = 1;
    }
    if (o->nan_value) vals[4] = NAN;
    memcpy(buf + 252, vals, 108);
}

/* the JSON; buffer_uri NULL: a .glb's BIN chunk */
static int scene_json(char *dest, size_t cap, const anim_opts *o, const char *buffer_uri) {
    char uri[1200];
    if (buffer_uri) snprintf(uri, sizeof uri, "\"uri\":\"%s\",", buffer_uri);
    else uri[0] = 0;
    return snprintf(dest, cap,
        "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,1,3]}],"
        "\"nodes\":[{\"name\":\"floor\",\"mesh\":0},"
        "{\"name\":\"rig\",\"translation\":[0,0,0.1],\"children\":[2]},"
        "{\"name\":\"lamp\",\"mesh\":1,\"translation\":[0,2,0]},"
        "{\"name\":\"cam\",\"camera\":0,\"translation\":[0,1,5]}],"
        "\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":0.8,\"znear\":0.1,\"zfar\":100}}],"
        "\"materials\":[{\"name\":\"grey\"},{\"name\":\"glow\",\"emissiveFactor\":[1,1,1]}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1},\"indices\":2,\"material\":0}]},"
        "{\"primitives\":[{\"attributes\":{\"POSITION\":3,\"NORMAL\":4},\"indices\":5,\"material\":1}]}],"
        "\"animations\":[{\"samplers\":[{\"input\":%d,\"output\":7,\"interpolation\":\"%s\"}],"
        "\"channels\":[{\"sampler\":%d,\"target\":{\"node\":%d,\"path\":\"translation\"}}]}],"
        "\"buffers\":[{%s\"byteLength\":%zu}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":120},"
        "{\"buffer\":0,\"byteOffset\":120,\"byteLength\":120},"
        "{\"buffer\":0,\"byteOffset\":240,\"byteLength\":12},"
        "{\"buffer\":0,\"byteOffset\":252,\"byteLength\":108}],"
        "\"accessors\":["
        "{\"bufferView\":0,\"byteOffset\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"min\":[-2,0,-2],\"max\":[2,0,2]},"
        "{\"bufferView\":0,\"byteOffset\":48,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
        "{\"bufferView\":0,\"byteOffset\":96,\"componentType\":5125,\"count\":6,\"type\":\"SCALAR\"},"
        "{\"bufferView\":1,\"byteOffset\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"min\":[-0.5,0,-0.5],\"max\":[0.5,0,0.5]},"
        "{\"bufferView\":1,\"byteOffset\":48,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
        "{\"bufferView\":1,\"byteOffset\":96,\"componentType\":5125,\"count\":6,\"type\":\"SCALAR\"},"
        "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"SCALAR\",\"min\":[0],\"max\":[2]},"
        "{\"bufferView\":3,\"componentType\":5126,\"count\":%d,\"type\":\"VEC3\"}]}",
        o->input, o->interp, o->sampler, o->target, uri, buf_len, o->out_count);
}

static anim_opts good(const char *interp) {
    anim_opts o;
    memset(&o, 0, sizeof o);
    o.interp = interp;
    o.times[0] = 0.0f; o.times[1] = 1.0f; o.times[2] = 2.0f;
    o.out_count = strcmp(interp, "CUBICSPLINE") ? 3 : 9;
    o.input = 6;
    o.target = 2;
    return o;
}

static char json[16384];

static void write_gltf(const char *name, const anim_opts *o) {
    char uri[600];
    build_buffer(o);
    strcpy(uri, "data:application/octet-stream;base64,");
    child_base64(buf, buf_len, uri + strlen(uri));
    scene_json(json, sizeof json, o, uri);
    write_file(name, json, strlen(json));
}

static void write_glb(const char *name, const anim_opts *o) {
    static unsigned char glb[20000];
    uint32_t jl, total, hdr[3], ch[2];
    size_t n;
    build_buffer(o);
    scene_json(json, sizeof json, o, NULL);
    n = strlen(json);
    while (n % 4) json[n++] = ' ';
    jl = (uint32_t)n;
    total = 12 + 8 + jl + 8 + (uint32_t)buf_len;
    hdr[0] = 0x46546C67u; hdr[1] = 2; hdr[2] = total;
    memcpy(glb, hdr, 12);
    ch[0] = jl; ch[1] = 0x4E4F534Au;
    memcpy(glb + 12, ch, 8);
    memcpy(glb + 20, json, jl);
    ch[0] = (uint32_t)buf_len; ch[1] = 0x004E4942u;
    memcpy(glb + 20 + jl, ch, 8);
    memcpy(glb + 28 + jl, buf, buf_len);
    write_file(name, glb, total);
}

/* the lamp's centre after alvis_scene_anim_apply at t */
static int lamp_centre(const char *name, double t, float dest[3], int *dynamic, double *duration) {
    alvis_scene sc;
    alvis_scene_anim *a = NULL;
    char err[512];
    int k, ok = 0;
    if (alvis_scene_import_animated(in_dir(name), &sc, &a, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        return 0;
    }
    if (a && sc.light_count == 1 && alvis_scene_anim_apply(&sc, a, t, err, sizeof err) == ALVIS_OK) {
        const alvis_light *L = &sc.lights[0];
        for (k = 0; k < 3; k++) dest[k] = L->origin[k] + 0.5f * (L->edge_s[k] + L->edge_t[k]);
        *dynamic = sc.meshes[L->mesh].dynamic * 2 + sc.meshes[L->mesh == 0 ? 1 : 0].dynamic;
        *duration = alvis_scene_anim_duration(a);
        ok = 1;
    }
    alvis_scene_anim_free(a);
    alvis_scene_free(&sc);
    return ok;
}

static void check_centre(const char *name, double t, double x, double z) {
    float c[3] = {0, 0, 0};
    int dyn = -1;
    double dur = 0;
    CHECK(lamp_centre(name, t, c, &dyn, &dur));
    CHECK_NEAR(c[0], x, 1e-5);
    CHECK_NEAR(c[1], 2.0, 1e-5);
    CHECK_NEAR(c[2], z + 0.1, 1e-5); /* the rig node's offset */
    CHECK(dyn == 2);                 /* the lamp is dynamic, the floor is not */
    CHECK_NEAR(dur, 2.0, 0);
}

static void test_import_interpolations(void) {
    anim_opts o = good("LINEAR");
    write_gltf("linear.gltf", &o);
    check_centre("linear.gltf", 0.5, 0.5, 0.0);
    check_centre("linear.gltf", 1.5, 1.0, 0.5);
    check_centre("linear.gltf", 2.5, 0.5, 0.0); /* looped */
    o = good("STEP");
    write_gltf("step.gltf", &o);
    check_centre("step.gltf", 0.99, 0.0, 0.0);
    check_centre("step.gltf", 1.5, 1.0, 0.0);
    o = good("CUBICSPLINE"); /* zero tangents: x = 3 s^2 - 2 s^3 */
    write_gltf("cubic.gltf", &o);
    check_centre("cubic.gltf", 0.25, 3 * 0.0625 - 2 * 0.015625, 0.0);
    check_centre("cubic.gltf", 1.5, 1.0, 0.5);
    o = good("LINEAR");
    write_glb("linear.glb", &o); /* keys from the BIN chunk */
    check_centre("linear.glb", 0.5, 0.5, 0.0);
    /* without an animation: no anim, scene as before */
    {
        alvis_scene sc;
        alvis_scene_anim *a = (alvis_scene_anim *)&sc;
        char err[256];
        CHECK(alvis_scene_import_animated("data/scenes/quad_light.gltf", &sc, &a, err, sizeof err) == ALVIS_OK);
        CHECK(a == NULL);
        alvis_scene_free(&sc);
    }
}

/* the parent "rig" animated moves the lamp under it (rig keys + the lamp's own (0, 2, 0)); an
 * animated camera node moves the scene's camera; the demo's sphere and box are dynamic */
static void test_hierarchy_camera_demo(void) {
    anim_opts o = good("LINEAR");
    alvis_scene sc;
    alvis_scene_anim *a = NULL;
    char err[512];
    uint32_t m;
    o.target = 1;
    write_gltf("rig.gltf", &o);
    {
        float c[3] = {0, 0, 0};
        int dyn = -1;
        double dur = 0;
        CHECK(lamp_centre("rig.gltf", 0.5, c, &dyn, &dur));
        CHECK_NEAR(c[0], 0.5, 1e-5);
        CHECK_NEAR(c[1], 4.0, 1e-5);
        CHECK_NEAR(c[2], 0.0, 1e-5); /* the rig's rest offset 0.1 is replaced by the keys */
        CHECK(dyn == 2);
    }
    o.target = 3;
    write_gltf("cam.gltf", &o);
    CHECK(alvis_scene_import_animated(in_dir("cam.gltf"), &sc, &a, err, sizeof err) == ALVIS_OK);
    if (a) {
        CHECK_NEAR(sc.camera.world[12], 0.0, 1e-6); /* at rest: the node's (0, 1, 5) */
        CHECK_NEAR(sc.camera.world[14], 5.0, 1e-6);
        CHECK(alvis_scene_anim_apply(&sc, a, 1.5, err, sizeof err) == ALVIS_OK);
        CHECK_NEAR(sc.camera.world[12], 1.0, 1e-6);
        CHECK_NEAR(sc.camera.world[13], 2.0, 1e-6);
        CHECK_NEAR(sc.camera.world[14], 0.5, 1e-6);
        CHECK(sc.meshes[0].dynamic == 0 && sc.meshes[1].dynamic == 0);
        alvis_scene_anim_free(a);
        alvis_scene_free(&sc);
    }
    a = NULL;
    CHECK(alvis_scene_import_animated("data/scenes/demo_anim.gltf", &sc, &a, err, sizeof err) == ALVIS_OK);
    CHECK(a != NULL);
    if (!a) return;
    CHECK_NEAR(alvis_scene_anim_duration(a), 4.0, 0);
    CHECK(alvis_scene_anim_apply(&sc, a, 1.0, err, sizeof err) == ALVIS_OK);
    for (m = 0; m < sc.mesh_count; m++) {
        const alvis_mesh *me = &sc.meshes[m];
        int moving = !strcmp(me->name, "sphere") || !strcmp(me->name, "box_small");
        float lo = 1e30f, hi = -1e30f;
        uint32_t v;
        CHECK(me->dynamic == moving);
        for (v = me->first_vertex; v < me->first_vertex + me->vertex_count; v++) {
            if (sc.positions[v * 3] < lo) lo = sc.positions[v * 3];
            if (sc.positions[v * 3] > hi) hi = sc.positions[v * 3];
        }
        /* t = 1: the sphere half way (x = -0.6 + 0.8), the box eased half way (1.1 -> 0.3) */
        if (!strcmp(me->name, "sphere")) CHECK_NEAR(0.5 * (lo + hi), 0.2, 1e-3);
        if (!strcmp(me->name, "box_small")) CHECK_NEAR(0.5 * (lo + hi), 0.7, 1e-4);
    }
    alvis_scene_anim_free(a);
    alvis_scene_free(&sc);
}

/* `alvis render NAME --backend cpu` exits 2 with one line naming the file and `needle` */
static void expect_bad(const char *name, const char *needle) {
    char args[2048], e[4096];
    int rc, lines;
    snprintf(args, sizeof args, "render %s --backend cpu --size 8x8 --frames 0:3 --out %s/f%%04d.pfm",
             in_dir(name), outdir);
    rc = child_run(bin, args, in_dir("err.txt"));
    lines = child_read_lines(in_dir("err.txt"), e, sizeof e);
    if (lines < 0) lines = 0;
    if (rc != 2 || lines != 1 || !strstr(e, name) || !strstr(e, needle) || child_count_entries(outdir) != 0) {
        fprintf(stderr, "FAIL %s: %s: exit %d, %d lines, %d files, stderr: %s\n", th_cur, name, rc, lines,
                child_count_entries(outdir), e);
        th_cur_failed = 1;
    }
}

static void test_bad_animation(void) {
    anim_opts o = good("LINEAR");
    o.sampler = 5;
    write_gltf("bad_sampler.gltf", &o);
    expect_bad("bad_sampler.gltf", "sampler 5 out of range");
    o = good("LINEAR");
    o.times[2] = 1.0f;
    write_gltf("bad_times.gltf", &o);
    expect_bad("bad_times.gltf", "not increasing");
    o = good("LINEAR");
    o.times[0] = NAN;
    write_gltf("nan_time.gltf", &o);
    expect_bad("nan_time.gltf", "non-finite");
    o = good("STEP");
    o.nan_value = 1;
    write_gltf("nan_key.gltf", &o);
    expect_bad("nan_key.gltf", "non-finite");
    o = good("LINEAR");
    o.out_count = 2;
    write_gltf("bad_count.gltf", &o);
    expect_bad("bad_count.gltf", "2 values for 3 key times");
    o = good("CUBICSPLINE");
    o.out_count = 3;
    write_gltf("bad_cubic.gltf", &o);
    expect_bad("bad_cubic.gltf", "3 values for 3 key times");
    o = good("LINEAR");
    o.input = 42;
    write_gltf("bad_input.gltf", &o);
    expect_bad("bad_input.gltf", "accessor 42 out of range");
    o = good("LINEAR");
    o.sampler = 5;
    write_glb("bad_sampler.glb", &o);
    expect_bad("bad_sampler.glb", "sampler 5 out of range");
}

/* 20,000 nested nodes (assimp 5.2 recursed into them and crashed), as .gltf and .glb; a cycle */
static void write_chain(const char *name, int levels, int cycle, int glb) {
    size_t cap = (size_t)levels * 40 + 4096, n = 0;
    char *j = malloc(cap);
    int i;
    if (!j) return;
    n += (size_t)snprintf(j + n, cap - n, "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[");
    for (i = 0; i < levels; i++) {
        int child = i + 1 < levels ? i + 1 : (cycle ? 1 : -1);
        if (child >= 0) n += (size_t)snprintf(j + n, cap - n, "%s{\"children\":[%d]}", i ? "," : "", child);
        else n += (size_t)snprintf(j + n, cap - n, "%s{}", i ? "," : "");
    }
    n += (size_t)snprintf(j + n, cap - n, "]}");
    if (!glb) {
        write_file(name, j, n);
    } else {
        unsigned char *g = malloc(n + 32);
        uint32_t hdr[5];
        while (n % 4) j[n++] = ' ';
        hdr[0] = 0x46546C67u; hdr[1] = 2; hdr[2] = (uint32_t)(20 + n); hdr[3] = (uint32_t)n; hdr[4] = 0x4E4F534Au;
        if (g) {
            memcpy(g, hdr, 20);
            memcpy(g + 20, j, n);
            write_file(name, g, n + 20);
        }
        free(g);
    }
    free(j);
}

static void test_deep_and_cyclic_nodes(void) {
    write_chain("deep.gltf", 20000, 0, 0);
    expect_bad("deep.gltf", "deeper than 256");
    write_chain("deep.glb", 20000, 0, 1);
    expect_bad("deep.glb", "deeper than 256");
    write_chain("cycle.gltf", 50, 1, 0);
    expect_bad("cycle.gltf", "two parents");
    write_chain("ok_depth.gltf", 200, 0, 0); /* shallow enough: gets past the check to assimp */
    {
        alvis_scene sc;
        char err[512];
        alvis_status st = alvis_scene_import(in_dir("ok_depth.gltf"), &sc, err, sizeof err);
        CHECK(st != ALVIS_OK && strstr(err, "deeper") == NULL); /* fails later: no triangles */
        if (st == ALVIS_OK) alvis_scene_free(&sc);
    }
}

int main(int argc, char **argv) {
    char cmd[256];
    (void)argc;
    if (!child_find_bin(argv[0], "/tests/platform/", bin, sizeof bin)) return 0;
    snprintf(dir, sizeof dir, "/tmp/alvis_anim_in_XXXXXX");
    if (!mkdtemp(dir)) return 1;
    snprintf(outdir, sizeof outdir, "%s/out", dir);
    snprintf(cmd, sizeof cmd, "mkdir -p %s", outdir);
    if (system(cmd) != 0) return 1;
    RUN(test_import_interpolations);
    RUN(test_hierarchy_camera_demo);
    RUN(test_bad_animation);
    RUN(test_deep_and_cyclic_nodes);
    child_rm_tree(dir);
    TEST_MAIN_END();
}
