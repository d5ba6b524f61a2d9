/* Tests the `alvis reference` and `alvis compare` commands through the built binary (found
 * next to this test: BUILD/tests/platform/<me> -> BUILD/alvis): compare's printed values
 * against hand-computed ones, the exit statuses of bad input, and that `reference` writes the
 * same image alvis_reference_render gives for the imported scene. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "alvis_bvh.h"
#include "alvis_io.h"
#include "alvis_metrics.h"
#include "alvis_reference.h"
#include "child.h"
#include "harness.h"

static char bin[512], dir[64];

static const char *in_dir(const char *name) { return child_path(dir, name); }

/* Runs "alvis ARGS" (stderr to DIR/err.txt), stdout into out; returns the exit status. */
static int run(const char *args, char *out, size_t cap) {
    char cmd[2048];
    FILE *p;
    size_t n = 0;
    int st;
    snprintf(cmd, sizeof cmd, "%s %s 2>%s", bin, args, in_dir("err.txt"));
    p = popen(cmd, "r");
    if (!p) return -1;
    if (out && cap) {
        n = fread(out, 1, cap - 1, p);
        out[n] = 0;
    } else {
        char sink[256];
        while (fread(sink, 1, sizeof sink, p) > 0) {
        }
    }
    st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int stderr_lines(char *first, size_t cap) {
    char buf[4096];
    int lines = child_read_lines(in_dir("err.txt"), buf, sizeof buf);
    size_t n = strlen(buf);
    if (lines < 0) return -1;
    if (first && cap) {
        size_t m = n < cap - 1 ? n : cap - 1;
        memcpy(first, buf, m);
        first[m] = 0;
    }
    return lines;
}

static double value_of(const char *out, const char *name) {
    char key[64];
    const char *p;
    snprintf(key, sizeof key, "%s=", name);
    for (p = out; (p = strstr(p, key)); p++)
        if (p == out || p[-1] == '\n') return strtod(p + strlen(key), NULL);
    return -12345.0;
}

static void test_compare_values(void) {
    /* the hand-computed case of tests/unit/test_metrics.c */
    const float a[6] = {1, 2, 3, 0, 0, 0}, b[6] = {1, 1, 1, 0, 0, 2}, m[6] = {1, 1, 1, 0, 0, 0};
    char out[1024], args[1024], err[256];
    CHECK(alvis_pfm_write(in_dir("a.pfm"), a, 2, 1, err, sizeof err) == ALVIS_OK);
    CHECK(alvis_pfm_write(in_dir("b.pfm"), b, 2, 1, err, sizeof err) == ALVIS_OK);
    CHECK(alvis_pfm_write(in_dir("m.pfm"), m, 2, 1, err, sizeof err) == ALVIS_OK);
    snprintf(args, sizeof args, "compare %s %s", in_dir("a.pfm"), in_dir("b.pfm"));
    CHECK(run(args, out, sizeof out) == 0);
    CHECK_NEAR(value_of(out, "rmse"), 1.224744871, 1e-8);
    CHECK_NEAR(value_of(out, "rel_rmse"), 1.469693846, 1e-8);
    CHECK_NEAR(value_of(out, "relmse"), 0.991333547, 1e-8);
    CHECK_NEAR(value_of(out, "psnr"), 4.259687323, 1e-8);
    CHECK_NEAR(value_of(out, "max_abs"), 2.0, 0);
    CHECK_NEAR(value_of(out, "bias"), 0.2, 1e-8); /* (1/6) / (5/6) */
    CHECK(strstr(out, "all_rel_rmse=") == NULL);
    CHECK_NEAR(value_of(out, "nonfinite"), 0, 0);
    CHECK_NEAR(value_of(out, "pixels"), 2, 0);
    snprintf(args, sizeof args, "compare %s %s --mask %s", in_dir("a.pfm"), in_dir("b.pfm"),
             in_dir("m.pfm"));
    CHECK(run(args, out, sizeof out) == 0);
    CHECK_NEAR(value_of(out, "rmse"), 1.290994449, 1e-8);
    CHECK_NEAR(value_of(out, "psnr"), -2.218487496, 1e-8);
    CHECK_NEAR(value_of(out, "pixels"), 1, 0);
    CHECK_NEAR(value_of(out, "bias"), 1.0, 1e-8);             /* over the mask: (3/3) / 1 */
    CHECK_NEAR(value_of(out, "all_rel_rmse"), 1.469693846, 1e-8); /* the whole image's */
    CHECK_NEAR(value_of(out, "all_bias"), 0.2, 1e-8);
    snprintf(args, sizeof args, "compare %s %s", in_dir("b.pfm"), in_dir("b.pfm"));
    CHECK(run(args, out, sizeof out) == 0);
    CHECK(strstr(out, "psnr=inf\n") != NULL);
}

static void test_compare_bad_input(void) {
    const float c[3] = {1, 1, 1};
    char args[1024], err[256], line[512];
    CHECK(alvis_pfm_write(in_dir("c.pfm"), c, 1, 1, err, sizeof err) == ALVIS_OK);
    snprintf(args, sizeof args, "compare %s %s", in_dir("a.pfm"), in_dir("c.pfm"));
    CHECK(run(args, NULL, 0) == 2); /* size mismatch */
    CHECK(stderr_lines(line, sizeof line) == 1);
    CHECK(strstr(line, "differs") != NULL);
    snprintf(args, sizeof args, "compare %s %s --mask %s", in_dir("a.pfm"), in_dir("b.pfm"),
             in_dir("c.pfm"));
    CHECK(run(args, NULL, 0) == 2); /* mask size mismatch */
    snprintf(args, sizeof args, "compare %s %s", in_dir("a.pfm"), in_dir("missing.pfm"));
    CHECK(run(args, NULL, 0) == 2);
    CHECK(stderr_lines(line, sizeof line) == 1);
    CHECK(strncmp(line, in_dir("missing.pfm"), strlen(in_dir("missing.pfm"))) == 0);
    snprintf(args, sizeof args, "compare %s", in_dir("a.pfm"));
    CHECK(run(args, NULL, 0) == 2);
    snprintf(args, sizeof args, "compare %s %s --frobnicate", in_dir("a.pfm"), in_dir("b.pfm"));
    CHECK(run(args, NULL, 0) == 2);
    snprintf(args, sizeof args, "compare %s %s --mask", in_dir("a.pfm"), in_dir("b.pfm"));
    CHECK(run(args, NULL, 0) == 2);
    CHECK(run("compare --help", NULL, 0) == 0);
}

/* a wall facing the fitted camera (+Z), a post in front of it, a panel light above facing down */
static const char obj[] =
    "mtllib t.mtl\n"
    "o wall\nv -1 0 -0.5\nv 1 0 -0.5\nv 1 1 -0.5\nv -1 1 -0.5\nvn 0 0 1\nusemtl floormat\n"
    "f 1//1 2//1 3//1 4//1\n"
    "o post\nv -0.1 0 0.1\nv 0.1 0 0.1\nv 0.1 0.8 0.1\nv -0.1 0.8 0.1\nvn 0 0 1\nusemtl floormat\n"
    "f 5//2 6//2 7//2 8//2\n"
    "o panel\nv -0.5 1.5 -0.25\nv -0.5 1.5 0.25\nv 0.5 1.5 0.25\nv 0.5 1.5 -0.25\nvn 0 -1 0\n"
    "usemtl glow\nf 12//3 11//3 10//3 9//3\n";
static const char mtl[] = "newmtl floormat\nKd 0.5 0.6 0.7\n\nnewmtl glow\nKd 0 0 0\nKe 3 2 1\n";

static void test_reference_matches_library(void) {
    char args[1024], err[512], line[512];
    FILE *f;
    alvis_scene sc;
    alvis_image im;
    alvis_reference_desc d;
    static float rgb[24 * 16 * 3];
    int i, bad = 0, nonzero = 0;
    f = fopen(in_dir("t.obj"), "w");
    if (f) { fputs(obj, f); fclose(f); }
    f = fopen(in_dir("t.mtl"), "w");
    if (f) { fputs(mtl, f); fclose(f); }
    snprintf(args, sizeof args, "reference %s --size 24x16 --out %s --spp 3 --strata 6 --threads 2",
             in_dir("t.obj"), in_dir("o.pfm"));
    CHECK(run(args, NULL, 0) == 0);
    CHECK(stderr_lines(line, sizeof line) == 1);
    CHECK(strncmp(line, "rays_per_s=", 11) == 0 && strstr(line, " rel_stderr=") != NULL);
    CHECK(alvis_image_read_linear(in_dir("o.pfm"), &im, err, sizeof err) == ALVIS_OK);
    CHECK(alvis_scene_import(in_dir("t.obj"), &sc, err, sizeof err) == ALVIS_OK);
    memset(&d, 0, sizeof d);
    d.width = 24;
    d.height = 16;
    d.passes = 3;
    d.strata = 6;
    d.threads = 1;
    CHECK(alvis_reference_render(&sc, &d, rgb, NULL, NULL, err, sizeof err) == ALVIS_OK);
    CHECK(im.width == 24 && im.height == 16 && im.rgb);
    if (im.rgb)
        for (i = 0; i < 24 * 16 * 3; i++) {
            bad += im.rgb[i] != rgb[i];
            nonzero += rgb[i] > 0.0f;
        }
    CHECK(bad == 0);
    CHECK(nonzero > 100); /* the fitted camera sees the lit floor */
    alvis_image_free(&im);
    alvis_scene_free(&sc);
    /* --mask-out: the receiver mask of the same (fitted) view, as alvis_receiver_mask gives */
    snprintf(args, sizeof args, "reference %s --size 24x16 --out %s --mask-out %s --spp 1 --quiet",
             in_dir("t.obj"), in_dir("o.pfm"), in_dir("m.pfm"));
    CHECK(run(args, NULL, 0) == 0);
    CHECK(alvis_image_read_linear(in_dir("m.pfm"), &im, err, sizeof err) == ALVIS_OK);
    CHECK(alvis_scene_import(in_dir("t.obj"), &sc, err, sizeof err) == ALVIS_OK);
    if (im.rgb && sc.positions) {
        size_t size = alvis_bvh_size(sc.triangle_count);
        void *mem = malloc(size);
        alvis_bvh bvh;
        alvis_camera cam;
        alvis_pixel_counts n;
        int ones = 0;
        alvis_camera_fit(sc.bounds_min, sc.bounds_max, &cam);
        CHECK(!sc.has_camera && mem && alvis_bvh_build(&sc, mem, size, &bvh) == ALVIS_OK);
        CHECK(alvis_receiver_mask(&bvh, &cam, 24, 16, rgb, &n) == ALVIS_OK);
        CHECK(im.width == 24 && im.height == 16 && !memcmp(im.rgb, rgb, sizeof rgb));
        for (i = 0; i < 24 * 16; i++) ones += im.rgb[i * 3] == 1.0f;
        printf("     --mask-out: %d receivers (background %d, emitter %d, unlit %d)\n", ones,
               (int)n.background, (int)n.emitter, (int)n.unlit);
        CHECK(ones == (int)n.receiver && n.receiver > 20 && n.background > 0 && n.emitter > 0);
        free(mem);
    }
    alvis_image_free(&im);
    alvis_scene_free(&sc);
    /* --quiet prints nothing; PNG output by extension */
    snprintf(args, sizeof args, "reference %s --size 8x8 --out %s --spp 1 --quiet", in_dir("t.obj"),
             in_dir("o.png"));
    CHECK(run(args, NULL, 0) == 0);
    CHECK(stderr_lines(NULL, 0) == 0);
    CHECK(access(in_dir("o.png"), F_OK) == 0);
}

static void test_reference_bad_usage(void) {
    char args[1024];
    static const char *bad[] = {"--size 0x0 --out X.pfm", "--size 8x --out X.pfm", "--out X.pfm",
                                "--size 8x8", "--size 8x8 --out X.jpg", "--size 8x8 --out X.pfm --spp",
                                "--size 8x8 --out X.pfm --spp 0", "--size 8x8 --out X.pfm --wat",
                                "--size 8x8 --out X.pfm --mask-out X.jpg",
                                "--size 8x8 --out X.pfm --mask-out"};
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char a2[512], *p;
        snprintf(a2, sizeof a2, "%s", bad[i]);
        p = strstr(a2, "X.");
        if (p) { /* put outputs into the temp dir */
            char rest[16];
            snprintf(rest, sizeof rest, "%s", p + 1);
            *p = 0;
            snprintf(args, sizeof args, "reference %s %s%s/X%s", in_dir("t.obj"), a2, dir, rest);
        } else {
            snprintf(args, sizeof args, "reference %s %s", in_dir("t.obj"), a2);
        }
        CHECK(run(args, NULL, 0) == 2);
        CHECK(stderr_lines(NULL, 0) == 1);
    }
    CHECK(access(in_dir("X.pfm"), F_OK) != 0);
    snprintf(args, sizeof args, "reference %s --size 8x8 --out %s", in_dir("none.obj"),
             in_dir("X.pfm"));
    CHECK(run(args, NULL, 0) == 2); /* unreadable scene: bad input */
    snprintf(args, sizeof args, "reference %s --size 8x8 --out %s/no/such/X.pfm", in_dir("t.obj"),
             dir);
    CHECK(run(args, NULL, 0) == 1); /* output cannot be written: other failure */
    CHECK(run("reference --help", NULL, 0) == 0);
}

int main(int argc, char **argv) {
    char *slash;
    int i;
    (void)argc;
    /* argv[0] = BUILD/tests/platform/test_cli_reference */
    snprintf(bin, sizeof bin, "%s", argv[0]);
    for (i = 0; i < 3; i++) {
        slash = strrchr(bin, '/');
        if (slash) *slash = 0;
        else snprintf(bin, sizeof bin, ".");
    }
    strncat(bin, "/alvis", sizeof bin - strlen(bin) - 1);
    snprintf(dir, sizeof dir, "/tmp/alvis_cli_XXXXXX");
    if (!mkdtemp(dir)) {
        printf("0 passed, 1 failed\n");
        return 1;
    }
    RUN(test_compare_values);
    RUN(test_compare_bad_input);
    RUN(test_reference_matches_library);
    RUN(test_reference_bad_usage);
    child_rm_tree(dir);
    TEST_MAIN_END();
}
