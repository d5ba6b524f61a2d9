/* Bad input through the built command line program: truncated, malformed or hostile glTF / glb /
 * OBJ (written here from data/scenes/quad_light.gltf), unreadable images, PFM files with bad
 * headers, absurd option values. Each run must exit 2, write exactly one line to stderr that
 * names the offending file (or option), and leave no file in the output directory (outputs are
 * written whole or not at all). `render` cases run only when build/alvis has that command.
 * Runs from the repository root (tests/run.sh does); the binary is $ALVIS_BIN or build/alvis. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdint.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "child.h"
#include "harness.h"

static char tmp[256], outdir[300], bin[256];
static char gltf[8192], base_bin[304];
static size_t gltf_len;
static int have_render;

static void write_file(const char *name, const void *data, size_t n) {
    child_write_file(child_path(tmp, name), data, n);
}

static void write_str(const char *name, const char *s) { write_file(name, s, strlen(s)); }

/* Runs bin with argv (NULL-terminated), stderr captured into errbuf. Returns the exit code
 * (-1 if it did not exit normally). */
static int run(char *const argv[], char *errbuf, size_t cap) {
    char ep[600];
    pid_t pid;
    int st = 0, fd;
    ssize_t n;
    snprintf(ep, sizeof ep, "%s/stderr.txt", tmp);
    pid = fork();
    if (pid == 0) {
        fd = open(ep, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) dup2(fd, 2);
        fd = open("/dev/null", O_WRONLY);
        if (fd >= 0) dup2(fd, 1);
        execv(bin, argv);
        _exit(127);
    }
    if (pid < 0 || waitpid(pid, &st, 0) < 0) return -1;
    errbuf[0] = 0;
    fd = open(ep, O_RDONLY);
    if (fd >= 0) {
        n = read(fd, errbuf, cap - 1);
        errbuf[n > 0 ? n : 0] = 0;
        close(fd);
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* exit 2, one line naming `name`, nothing in outdir */
static void expect_bad(const char *what, char *const argv[], const char *name) {
    char e[4096];
    int rc = run(argv, e, sizeof e);
    size_t len = strlen(e);
    int lines = 0;
    size_t i;
    for (i = 0; i < len; i++) lines += e[i] == '\n';
    if (getenv("ALVIS_BAD_INPUT_VERBOSE")) fprintf(stderr, "  %-32s exit %d: %s", what, rc, e);
    if (rc != 2 || lines != 1 || e[len ? len - 1 : 0] != '\n' || !strstr(e, name) ||
        child_count_entries(outdir) != 0) {
        fprintf(stderr, "FAIL %s: %s: exit %d, %d lines, out files %d, stderr: %s\n", th_cur, what,
                rc, lines, child_count_entries(outdir), e);
        th_cur_failed = 1;
    }
}

/* build/alvis reference TMP/name --size 16x16 --out OUT/out.png */
static void reference_bad2(const char *what, const char *file, const char *name) {
    char scene[600], out[600];
    char *argv[8];
    snprintf(scene, sizeof scene, "%s/%s", tmp, file);
    snprintf(out, sizeof out, "%s/out.png", outdir);
    argv[0] = bin; argv[1] = "reference"; argv[2] = scene; argv[3] = "--size"; argv[4] = "16x16";
    argv[5] = "--out"; argv[6] = out; argv[7] = NULL;
    expect_bad(what, argv, name);
}

static void reference_bad(const char *what, const char *name) { reference_bad2(what, name, name); }

/* the quad_light glTF with `from` replaced by `to` (first occurrence), written as name */
static void gltf_variant(const char *name, const char *from, const char *to) {
    static char buf[16384];
    const char *p = strstr(gltf, from);
    size_t a;
    if (!p) {
        fprintf(stderr, "FAIL %s: variant %s: '%s' not in the base file\n", th_cur, name, from);
        th_cur_failed = 1;
        return;
    }
    a = (size_t)(p - gltf);
    memcpy(buf, gltf, a);
    snprintf(buf + a, sizeof buf - a, "%s%s", to, p + strlen(from));
    write_str(name, buf);
}

static void test_baseline(void) {
    char scene[600], out[600], e[4096];
    char *argv[8];
    int rc;
    snprintf(scene, sizeof scene, "%s/good.gltf", tmp);
    snprintf(out, sizeof out, "%s/out.png", outdir);
    argv[0] = bin; argv[1] = "reference"; argv[2] = scene; argv[3] = "--size"; argv[4] = "8x8";
    argv[5] = "--out"; argv[6] = out; argv[7] = NULL;
    rc = run(argv, e, sizeof e);
    CHECK(rc == 0);
    CHECK(child_count_entries(outdir) == 1);
    unlink(out);
}

static void test_gltf(void) {
    char half[4096];
    memcpy(half, gltf, gltf_len / 2);
    half[gltf_len / 2] = 0;
    write_str("truncated.gltf", half);
    reference_bad("truncated glTF", "truncated.gltf");
    gltf_variant("accessor.gltf", "\"count\":4,\"type\":\"VEC3\",\"min\"", "\"count\":4000,\"type\":\"VEC3\",\"min\"");
    reference_bad("accessor past its buffer view", "accessor.gltf");
    gltf_variant("huge.gltf", "\"count\":6,", "\"count\":4294967295,");
    reference_bad("huge index count", "huge.gltf");
    gltf_variant("viewoff.gltf", "\"byteOffset\":280,\"byteLength\":24", "\"byteOffset\":2800000000,\"byteLength\":24");
    reference_bad("buffer view past its buffer", "viewoff.gltf");
    gltf_variant("nobuf.gltf", "quad_light.bin", "missing.bin");
    reference_bad("missing buffer", "nobuf.gltf");
    gltf_variant("badacc.gltf", "\"indices\":3,", "\"indices\":99,");
    reference_bad("accessor index out of range", "badacc.gltf");
    gltf_variant("cyclic.gltf", "{\"name\":\"floor\",\"mesh\":0}", "{\"name\":\"floor\",\"mesh\":0,\"children\":[1]},");
    /* node 1 back to node 0: 0 -> 1 -> 0 */
    {
        static char buf[16384];
        FILE *f;
        char p[600];
        size_t n;
        snprintf(p, sizeof p, "%s/cyclic.gltf", tmp);
        f = fopen(p, "rb");
        n = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
        if (f) fclose(f);
        buf[n] = 0;
        {
            char *q = strstr(buf, "{\"name\":\"light\",\"mesh\":1}");
            if (q) {
                static char out[16384];
                size_t a = (size_t)(q - buf);
                memcpy(out, buf, a);
                snprintf(out + a, sizeof out - a, "{\"name\":\"light\",\"mesh\":1,\"children\":[0]}%s",
                         q + strlen("{\"name\":\"light\",\"mesh\":1}"));
                /* the floor's replacement left a stray comma: drop ",," */
                {
                    char *cc = strstr(out, "]},,");
                    if (cc) memmove(cc + 3, cc + 4, strlen(cc + 4) + 1);
                }
                write_str("cyclic.gltf", out);
            }
        }
    }
    reference_bad("cyclic nodes", "cyclic.gltf");
    write_str("notjson.gltf", "\x01\x02 this is not json {{{");
    reference_bad("not JSON", "notjson.gltf");
    write_str("empty.gltf", "");
    reference_bad("empty file", "empty.gltf");
}

static void test_indices_out_of_range(void) {
    char b[304];
    uint32_t big = 1000000;
    int k;
    memcpy(b, base_bin, sizeof b);
    for (k = 0; k < 6; k++) memcpy(b + 280 + 4 * k, &big, 4); /* the light's indices */
    write_file("oob.bin", b, sizeof b);
    gltf_variant("oob.gltf", "quad_light.bin", "oob.bin");
    reference_bad("indices out of range", "oob.gltf");
    write_file("short.bin", base_bin, 100);
    gltf_variant("short.gltf", "quad_light.bin", "short.bin");
    reference_bad("buffer shorter than byteLength", "short.gltf");
}

static void test_glb(void) {
    unsigned char g[64];
    uint32_t v;
    memset(g, 0, sizeof g);
    memcpy(g, "glTF", 4);
    v = 2; memcpy(g + 4, &v, 4);
    v = 0xFFFFFFF0u; memcpy(g + 8, &v, 4); /* total length far past the file */
    v = 0x7FFFFFF0u; memcpy(g + 12, &v, 4); /* JSON chunk length huge */
    memcpy(g + 16, "JSON", 4);
    write_file("hostile.glb", g, sizeof g);
    reference_bad("glb with huge chunk lengths", "hostile.glb");
    write_file("trunc.glb", g, 10);
    reference_bad("truncated glb header", "trunc.glb");
}

static void test_obj(void) {
    write_str("oob.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n");
    reference_bad("OBJ face index out of range", "oob.obj");
    write_str("garbage.obj", "v 0 0\nf a b c\nvn\n\x7f\x45\x4c\x46");
    reference_bad("malformed OBJ", "garbage.obj");
}

static void test_bad_image(void) {
    static const unsigned char png_head[16] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n',
                                               0, 0, 0, 13, 'I', 'H', 'D', 'R'};
    write_file("bad.png", png_head, sizeof png_head);
    gltf_variant("badimg.gltf", "\"emissiveFactor\":[1,1,1]",
                 "\"emissiveFactor\":[1,1,1],\"emissiveTexture\":{\"index\":0}");
    {
        /* add textures/images arrays after "materials" */
        static char buf[16384];
        FILE *f;
        char p[600];
        size_t n;
        char *q;
        snprintf(p, sizeof p, "%s/badimg.gltf", tmp);
        f = fopen(p, "rb");
        n = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
        if (f) fclose(f);
        buf[n] = 0;
        q = strstr(buf, "\"buffers\"");
        if (q) {
            static char out[16384];
            size_t a = (size_t)(q - buf);
            memcpy(out, buf, a);
            snprintf(out + a, sizeof out - a, "\"textures\":[{\"source\":0}],\"images\":[{\"uri\":\"bad.png\"}],%s", q);
            write_str("badimg.gltf", out);
        }
    }
    reference_bad2("truncated PNG texture", "badimg.gltf", "bad.png");
}

/* build/alvis compare A B with A a bad PFM: exit 2 naming A */
static void compare_bad(const char *what, const char *name, const void *data, size_t n) {
    char a[600], b[600];
    char *argv[5];
    if (data) write_file(name, data, n);
    snprintf(a, sizeof a, "%s/%s", tmp, name);
    snprintf(b, sizeof b, "%s/good.pfm", tmp);
    argv[0] = bin; argv[1] = "compare"; argv[2] = a; argv[3] = b; argv[4] = NULL;
    expect_bad(what, argv, name);
}

static void test_pfm(void) {
    static const char good[] = "PF\n1 1\n-1.0\n\0\0\x80\x3f\0\0\x80\x3f\0\0\x80\x3f";
    static const char neg[] = "PF\n-1 4\n-1.0\n";
    static const char huge[] = "PF\n100000 100000\n-1.0\n\0\0\0\0";
    static const char zero_scale[] = "PF\n1 1\n0\n\0\0\x80\x3f\0\0\x80\x3f\0\0\x80\x3f";
    static const char magic[] = "PZ\n1 1\n-1.0\n\0\0\0\0";
    static const char trunc[] = "PF\n4 4\n-1.0\n\0\0\x80\x3f";
    static const char nohead[] = "PF";
    static const char overflow[] = "PF\n99999999999999999999 1\n-1.0\n";
    write_file("good.pfm", good, sizeof good - 1);
    compare_bad("PFM negative width", "neg.pfm", neg, sizeof neg - 1);
    compare_bad("PFM huge size", "huge.pfm", huge, sizeof huge - 1);
    compare_bad("PFM zero scale", "zscale.pfm", zero_scale, sizeof zero_scale - 1);
    compare_bad("PFM wrong magic", "magic.pfm", magic, sizeof magic - 1);
    compare_bad("PFM truncated data", "trunc.pfm", trunc, sizeof trunc - 1);
    compare_bad("PFM header only", "nohead.pfm", nohead, sizeof nohead - 1);
    compare_bad("PFM size overflow", "overflow.pfm", overflow, sizeof overflow - 1);
    compare_bad("empty file", "empty.pfm", "", 0);
    compare_bad("missing file", "does_not_exist.pfm", NULL, 0);
}

static void test_options(void) {
    char scene[600], out[600];
    char *argv[10];
    static const char *const sizes[] = {"0x0", "1000000x1", "-4x4", "16", "x16", "16x16x16"};
    static const char *const spp[] = {"0", "1000000000", "-1", "1e9", "abc"};
    size_t i;
    snprintf(scene, sizeof scene, "%s/good.gltf", tmp);
    snprintf(out, sizeof out, "%s/out.png", outdir);
    for (i = 0; i < sizeof sizes / sizeof *sizes; i++) {
        argv[0] = bin; argv[1] = "reference"; argv[2] = scene; argv[3] = "--size";
        argv[4] = (char *)sizes[i]; argv[5] = "--out"; argv[6] = out; argv[7] = NULL;
        expect_bad("bad --size", argv, sizes[i]);
    }
    for (i = 0; i < sizeof spp / sizeof *spp; i++) {
        argv[0] = bin; argv[1] = "reference"; argv[2] = scene; argv[3] = "--size";
        argv[4] = "8x8"; argv[5] = "--out"; argv[6] = out; argv[7] = "--spp";
        argv[8] = (char *)spp[i]; argv[9] = NULL;
        expect_bad("bad --spp", argv, spp[i]);
    }
    argv[0] = bin; argv[1] = "reference"; argv[2] = scene; argv[3] = "--size"; argv[4] = "8x8";
    argv[5] = "--out"; argv[6] = "out.exr"; argv[7] = NULL;
    expect_bad("bad --out extension", argv, "out.exr");
}

static void test_render(void) {
    char scene[600], out[600], video[600], badpng[600];
    char *argv[12];
    static const unsigned char mp4_head[32] = {0, 0, 0, 0x20, 'f', 't', 'y', 'p', 'i', 's', 'o', 'm',
                                               0, 0, 2, 0, 'i', 's', 'o', 'm', 'i', 's', 'o', '2',
                                               'a', 'v', 'c', '1', 'm', 'p', '4', '1'};
    CHECK(have_render); /* `alvis render --help` exits 0 */
    snprintf(scene, sizeof scene, "%s/good.gltf", tmp);
    snprintf(out, sizeof out, "%s/out.png", outdir);
    snprintf(video, sizeof video, "%s/trunc.mp4", tmp);
    snprintf(badpng, sizeof badpng, "%s/bad.png", tmp);
    write_file("trunc.mp4", mp4_head, sizeof mp4_head);
    argv[0] = bin; argv[1] = "render"; argv[2] = scene; argv[3] = "--size"; argv[4] = "8x8";
    argv[5] = "--out"; argv[6] = out; argv[7] = "--light"; argv[8] = video; argv[9] = NULL;
    expect_bad("truncated video", argv, "trunc.mp4");
    argv[7] = "--vpls"; argv[8] = "1000000000";
    expect_bad("1e9 VPLs", argv, "1000000000");
    argv[7] = "--backend"; argv[8] = "cpu"; argv[4] = "0x0";
    expect_bad("render 0x0", argv, "0x0");
    argv[4] = "8x8"; argv[2] = video;
    argv[7] = "--backend"; argv[8] = "cpu";
    expect_bad("render a video as the scene", argv, "trunc.mp4");
    argv[2] = scene;
    argv[8] = "vulkan";
    expect_bad("unknown backend", argv, "vulkan");
    argv[8] = "cpu";
    argv[9] = "--voxels"; argv[10] = "1000000"; argv[11] = NULL;
    expect_bad("absurd --voxels", argv, "1000000");
    argv[9] = "--interleave"; argv[10] = "0x0";
    expect_bad("--interleave 0x0", argv, "0x0");
    argv[9] = "--light"; argv[10] = badpng;
    expect_bad("truncated PNG as --light", argv, "bad.png");
    argv[9] = "--frames"; argv[10] = "5:2";
    expect_bad("--frames 5:2", argv, "5:2");
    argv[9] = "--refine"; argv[10] = "4";
    expect_bad("--refine with the cpu backend", argv, "--refine");
    argv[8] = "gles"; argv[10] = "1";
    expect_bad("--refine 1", argv, "1");
}

static int read_into(const char *path, void *dest, size_t cap, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    *n = fread(dest, 1, cap, f);
    fclose(f);
    return 1;
}

int main(void) {
    const char *b = getenv("ALVIS_BIN");
    char e[4096];
    char *argv[4];
    size_t n = 0;
    snprintf(bin, sizeof bin, "%s", b ? b : "build/alvis");
    snprintf(tmp, sizeof tmp, "/tmp/alvis_bad_input_XXXXXX");
    if (!mkdtemp(tmp)) {
        printf("0 passed, 1 failed\n");
        return 1;
    }
    snprintf(outdir, sizeof outdir, "%s/out", tmp);
    mkdir(outdir, 0755);
    if (!read_into("data/scenes/quad_light.gltf", gltf, sizeof gltf - 1, &gltf_len) ||
        !read_into("data/scenes/quad_light.bin", base_bin, sizeof base_bin, &n) || n != 304) {
        fprintf(stderr, "FAIL: run from the repository root (data/scenes/quad_light.*)\n");
        printf("0 passed, 1 failed\n");
        return 1;
    }
    gltf[gltf_len] = 0;
    write_str("good.gltf", gltf);
    write_file("quad_light.bin", base_bin, sizeof base_bin);
    argv[0] = bin; argv[1] = "render"; argv[2] = "--help"; argv[3] = NULL;
    have_render = run(argv, e, sizeof e) == 0;
    RUN(test_baseline);
    RUN(test_gltf);
    RUN(test_indices_out_of_range);
    RUN(test_glb);
    RUN(test_obj);
    RUN(test_bad_image);
    RUN(test_pfm);
    RUN(test_options);
    RUN(test_render);
    child_rm_tree(tmp);
    TEST_MAIN_END();
}
