/* `alvis render` end to end through the built binary (BUILD/alvis next to BUILD/tests/...):
 * a generated video of solid colours on the light makes the floor follow the colour of the
 * exact frame; two processes over --frames A:B and B:C write the same PFMs, byte for byte, as
 * one run over A:C; video output; and each bad input exits 2 with one line naming the file,
 * leaving no output. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "alvis_io.h"
#include "alvis_video.h"
#include "child.h"
#include "harness.h"

static char bin[512], dir[64];

static const char *in_dir(const char *name) { return child_path(dir, name); }

/* runs alvis with args (stderr to DIR/err.txt); returns the exit status */
static int run(const char *args) { return child_run(bin, args, in_dir("err.txt")); }

/* number of lines on stderr and whether the first mentions `needle` */
static int err_mentions(const char *needle) {
    char buf[4096];
    int lines = child_read_lines(in_dir("err.txt"), buf, sizeof buf);
    if (lines < 0) return 0;
    if (lines != 1) fprintf(stderr, "stderr had %d lines: %s", lines, buf);
    return lines == 1 && strstr(buf, needle) != NULL;
}

static const float colours[4][3] = {{0.8f, 0.05f, 0.05f}, {0.05f, 0.8f, 0.05f},
                                    {0.05f, 0.05f, 0.8f}, {0.7f, 0.7f, 0.7f}};

static void solid(int64_t k, int w, int h, float *rgb, void *user) {
    (void)user;
    for (int i = 0; i < w * h; i++)
        for (int c = 0; c < 3; c++) rgb[i * 3 + c] = colours[(k / 2) % 4][c];
}

/* frames k = 0..7 of a 4 fps video: colour k / 2; the floor's mean colour must follow */
static void test_colour_follows(void) {
    char err[256], args[1024];
    CHECK(alvis_video_encode(in_dir("solid.mp4"), 64, 36, 4.0, 8, NULL, solid, NULL, err,
                             sizeof err) == ALVIS_OK);
    snprintf(args, sizeof args,
             "render data/scenes/quad_light.gltf --light %s --size 48x32 --quality fast "
             "--frames 0:8 --out %s/c%%02d.pfm --quiet",
             in_dir("solid.mp4"), dir);
    CHECK(run(args) == 0);
    for (int k = 0; k < 8; k += 2) {
        char name[64];
        snprintf(name, sizeof name, "c%02d.pfm", k);
        alvis_image img;
        if (alvis_pfm_read(in_dir(name), &img, err, sizeof err) != ALVIS_OK) {
            CHECK(0);
            continue;
        }
        double m[3] = {0, 0, 0};
        for (int i = 0; i < img.width * img.height; i++)
            for (int c = 0; c < 3; c++) m[c] += img.rgb[i * 3 + c];
        const float *want = colours[(k / 2) % 4];
        double sm = m[0] + m[1] + m[2], sw = want[0] + want[1] + want[2];
        for (int c = 0; c < 3; c++) {
            /* the floor's colour balance is the light's: within 0.02 of the normalised colour
             * (h264 4:2:0 of a solid frame is near-exact; see test_video) */
            CHECK(sm > 0 && fabs(m[c] / sm - want[c] / sw) < 0.02);
        }
        alvis_image_free(&img);
    }
}

static void test_frame_split(void) {
    char args[1024];
    snprintf(args, sizeof args,
             "render data/scenes/demo.gltf --light data/video/demo.mp4 --size 48x28 --quality fast "
             "--frames 10:14 --out %s/w%%04d.pfm --quiet", dir);
    CHECK(run(args) == 0);
    snprintf(args, sizeof args,
             "render data/scenes/demo.gltf --light data/video/demo.mp4 --size 48x28 --quality fast "
             "--frames 10:12 --out %s/s%%04d.pfm --quiet", dir);
    CHECK(run(args) == 0);
    snprintf(args, sizeof args,
             "render data/scenes/demo.gltf --light data/video/demo.mp4 --size 48x28 --quality fast "
             "--frames 12:14 --out %s/s%%04d.pfm --quiet", dir);
    CHECK(run(args) == 0);
    for (int k = 10; k < 14; k++) {
        char a[32], b[32];
        snprintf(a, sizeof a, "w%04d.pfm", k);
        snprintf(b, sizeof b, "s%04d.pfm", k);
        CHECK(child_exists(in_dir(a)));
        CHECK(child_files_equal(in_dir(a), in_dir(b)));
    }
    /* the frames differ as the video plays */
    CHECK(!child_files_equal(in_dir("w0010.pfm"), in_dir("w0013.pfm")));
}

static void test_video_out(void) {
    char args[1024];
    snprintf(args, sizeof args,
             "render data/scenes/demo.gltf --light data/video/demo.mp4 --size 48x28 --quality fast "
             "--frames 0:6 --out %s/clip.mp4 --quiet --stats %s/stats.json", dir, dir);
    CHECK(run(args) == 0);
    alvis_video *v = NULL;
    char err[256];
    CHECK(alvis_video_open(in_dir("clip.mp4"), &v, err, sizeof err) == ALVIS_OK);
    if (v) {
        alvis_video_info info;
        alvis_video_get_info(v, &info);
        CHECK(info.frame_count == 6);
        CHECK(info.width == 48 && info.height == 28);
        alvis_video_close(v);
    }
    CHECK(child_exists(in_dir("stats.json")));
}

static void test_bad_input(void) {
    char args[1024];
    /* a missing scene */
    CHECK(run("render /nonexistent/scene.gltf --size 8x8 --out /tmp/x.png") == 2);
    CHECK(err_mentions("/nonexistent/scene.gltf"));
    /* a missing video */
    snprintf(args, sizeof args, "render data/scenes/quad_light.gltf --light %s --size 8x8 --out %s",
             in_dir("none.mp4"), in_dir("bad1.png"));
    CHECK(run(args) == 2);
    CHECK(err_mentions("none.mp4"));
    CHECK(!child_exists(in_dir("bad1.png")));
    /* a truncated video */
    FILE *f = fopen(in_dir("solid.mp4"), "rb"), *g = fopen(in_dir("trunc.mp4"), "wb");
    char buf[512];
    size_t n = f ? fread(buf, 1, sizeof buf, f) : 0;
    if (g) fwrite(buf, 1, n, g);
    if (f) fclose(f);
    if (g) fclose(g);
    snprintf(args, sizeof args, "render data/scenes/quad_light.gltf --light %s --size 8x8 --out %s",
             in_dir("trunc.mp4"), in_dir("bad2.png"));
    CHECK(run(args) == 2);
    CHECK(err_mentions("trunc.mp4"));
    CHECK(!child_exists(in_dir("bad2.png")));
    /* a zero-frame "video" (not a media file) */
    g = fopen(in_dir("empty.mkv"), "wb");
    if (g) fclose(g);
    snprintf(args, sizeof args, "render data/scenes/quad_light.gltf --light %s --size 8x8 --out %s",
             in_dir("empty.mkv"), in_dir("bad3.png"));
    CHECK(run(args) == 2);
    CHECK(err_mentions("empty.mkv"));
    /* a light name that matches nothing */
    snprintf(args, sizeof args,
             "render data/scenes/demo.gltf --light nosuchlight=data/video/demo.mp4 --size 8x8 --out %s",
             in_dir("bad4.png"));
    CHECK(run(args) == 2);
    CHECK(err_mentions("nosuchlight"));
    CHECK(!child_exists(in_dir("bad4.png")));
    /* an output folder that does not exist */
    CHECK(run("render data/scenes/quad_light.gltf --size 8x8 --out /nonexistent/dir/x.mp4") == 2);
    CHECK(err_mentions("/nonexistent/dir/x.mp4"));
    /* absurd options */
    CHECK(run("render data/scenes/quad_light.gltf --size 0x0 --out /tmp/x.png") == 2);
    CHECK(err_mentions("0x0"));
    CHECK(run("render data/scenes/quad_light.gltf --vpls 1000000000 --out /tmp/x.png") == 2);
    CHECK(err_mentions("1000000000"));
    CHECK(run("render data/scenes/quad_light.gltf --size 8x8 --out x.txt") == 2);
    CHECK(err_mentions("x.txt"));
}

int main(int argc, char **argv) {
    (void)argc;
    /* BUILD/tests/platform/test_render_cli -> BUILD/alvis */
    if (!child_find_bin(argv[0], "/tests/platform/", bin, sizeof bin)) return 0;
    snprintf(dir, sizeof dir, "/tmp/alvis_render_cli_XXXXXX");
    if (!mkdtemp(dir)) return 1;
    RUN(test_colour_follows);
    RUN(test_frame_split);
    RUN(test_video_out);
    RUN(test_bad_input);
    child_rm_tree(dir);
    TEST_MAIN_END();
}
