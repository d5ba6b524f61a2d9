/* What a hostile-input run found (issue 17 section 4), through the built `alvis` binary:
 * GNU --opt=value options; absurd frame counts and sizes refused up front; output paths that
 * are folders, too long, or in a missing folder refused before rendering; an input failing
 * mid-run gives one line on stderr (progress goes to a terminal only); SIGINT/SIGTERM remove
 * the run's temporaries and exit 130/143; a failed rerun leaves an earlier PNG or PFM sequence
 * byte for byte as it was; a truncated mkv exits 2 like a truncated mp4; a light video through
 * a FIFO and through stdin gives the same frames as from the file; a scene FIFO exits 2.
 * Every run goes through `timeout`, so a hang fails instead of blocking the suite. Runs from
 * the repository root (tests/run.sh does); the binary is $ALVIS_BIN, else BUILD/alvis next to
 * this program's BUILD/tests/platform/ (so check-asan runs its own build), else build/alvis. */
#define _DEFAULT_SOURCE /* usleep */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "alvis_video.h"
#include "child.h"
#include "harness.h"

#define SCENE "data/scenes/quad_light.gltf"

static char bin[512], dir[64];

static const char *in_dir(const char *name) { return child_path(dir, name); }

/* Runs "timeout 120 BIN ARGS" (printf-style args; stderr to DIR/err.txt, stdout dropped);
 * `pre` is a shell prefix ending in a pipe ("cat F | "), or "". Returns the exit status. */
static int run_pre(const char *pre, const char *fmt, ...) {
    char args[3000], cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(cmd, sizeof cmd, "%stimeout 120 %s %s >/dev/null 2>%s", pre, bin, args, in_dir("err.txt"));
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}
#define run(...) run_pre("", __VA_ARGS__)

/* stderr was exactly one line and it mentions needle */
static int one_line(const char *needle) {
    char buf[8192];
    int lines = child_read_lines(in_dir("err.txt"), buf, sizeof buf);
    if (lines < 0) return 0;
    if (lines != 1 || !strstr(buf, needle))
        fprintf(stderr, "  stderr (%d lines, want 1 with '%s'): %s", lines, needle, buf);
    return lines == 1 && strstr(buf, needle) != NULL;
}

static long file_size(const char *p) {
    struct stat st;
    return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

static void sh(const char *fmt, ...) {
    char cmd[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    if (system(cmd) != 0) fprintf(stderr, "  (command failed: %s)\n", cmd);
}

/* frame k: a flat colour that changes every frame (bright, so the floor differs visibly) */
static void flat(int64_t k, int w, int h, float *rgb, void *user) {
    int shift = user ? *(const int *)user : 0;
    for (int i = 0; i < w * h; i++)
        for (int c = 0; c < 3; c++) rgb[i * 3 + c] = (float)(((k + shift) * 37 + c * 71) % 97) / 97.0f;
}

static void make_video(const char *path, int frames, int shift) {
    char err[256];
    if (alvis_video_encode(path, 32, 18, 8.0, frames, NULL, flat, &shift, err, sizeof err) != ALVIS_OK)
        fprintf(stderr, "  cannot make %s: %s\n", path, err);
}

/* --opt=value works like --opt value, and gives the same one-line errors */
static void test_gnu_options(void) {
    CHECK(run("render " SCENE " --size=24x16 --quality=fast --out=%s --quiet", in_dir("eq.png")) == 0);
    CHECK(run("render " SCENE " --size 24x16 --quality fast --out %s --quiet", in_dir("sp.png")) == 0);
    CHECK(child_exists(in_dir("eq.png")) && child_files_equal(in_dir("eq.png"), in_dir("sp.png")));
    CHECK(run("render " SCENE " --size=0x0 --out=%s", in_dir("x.png")) == 2 && one_line("0x0"));
    CHECK(run("render " SCENE " --quiet=yes --out=%s", in_dir("x.png")) == 2 && one_line("--quiet"));
    CHECK(run("render " SCENE " --nosuch=1 --out=%s", in_dir("x.png")) == 2 && one_line("--nosuch"));
    CHECK(run("render " SCENE " --size 24x16 --out %s --stats=%s --quiet", in_dir("st.png"),
              in_dir("st.json")) == 0 && child_exists(in_dir("st.json")));
    CHECK(run("reference " SCENE " --size=16x8 --spp=1 --out=%s --quiet", in_dir("ref.pfm")) == 0);
    CHECK(run("reference " SCENE " --size=0x8 --out=%s", in_dir("x.pfm")) == 2 && one_line("0x8"));
    CHECK(run("compare %s %s --mask=%s", in_dir("ref.pfm"), in_dir("ref.pfm"), in_dir("ref.pfm")) == 0);
    CHECK(run("montage %s %s %s --columns=2", in_dir("m.png"), in_dir("ref.pfm"), in_dir("ref.pfm")) == 0);
    CHECK(child_exists(in_dir("m.png")));
    CHECK(run("montage %s %s --columns=0", in_dir("m2.png"), in_dir("ref.pfm")) == 2 && one_line("--columns"));
    CHECK(!child_exists(in_dir("x.png")) && !child_exists(in_dir("x.pfm")) &&
          !child_exists(in_dir("m2.png")));
}

/* absurd frame counts and sizes: exit 2, one line, at once, nothing written */
static void test_absurd_counts(void) {
    time_t t0 = time(NULL);
    CHECK(run("render " SCENE " --frames 2147483647 --out %s", in_dir("f%%04d.png")) == 2 &&
          one_line("2147483647"));
    CHECK(run("render " SCENE " --frames 0:2147483647 --out %s", in_dir("f%%04d.png")) == 2 &&
          one_line("2147483647"));
    CHECK(run("render " SCENE " --size 16384x16384 --out %s", in_dir("huge.png")) == 2 &&
          one_line("16384x16384"));
    CHECK(!child_exists(in_dir("huge.png")) && !child_exists(in_dir("f0000.png")));
    CHECK(time(NULL) - t0 < 30);
}

/* output paths are checked before anything renders */
static void test_output_paths(void) {
    char longname[400];
    mkdir(in_dir("sub.png"), 0755);
    mkdir(in_dir("sub.mp4"), 0755);
    mkdir(in_dir("outs"), 0755);
    CHECK(run("render " SCENE " --size 16x16 --out %s", in_dir("sub.png")) == 2 && one_line("sub.png"));
    CHECK(run("render " SCENE " --size 16x16 --out %s/", in_dir("sub.mp4")) == 2 && one_line("sub.mp4"));
    CHECK(run("render " SCENE " --size 16x16 --out %s", in_dir("sub.mp4")) == 2 && one_line("sub.mp4"));
    CHECK(child_count_entries(in_dir("sub.png")) == 0 && child_count_entries(in_dir("sub.mp4")) == 0);
    memset(longname, 'a', 300);
    longname[300] = 0;
    CHECK(run("render " SCENE " --size 16x16 --out %s/%s.png", in_dir("outs"), longname) == 2 &&
          one_line("too long"));
    /* --stats in a missing folder: refused before the video is written */
    CHECK(run("render " SCENE " --light data/video/demo.mp4 --frames 2 --size 16x16 --out %s "
              "--stats %s/nofolder/s.json", in_dir("outs/v.mp4"), dir) == 2 && one_line("nofolder"));
    CHECK(child_count_entries(in_dir("outs")) == 0);
}

/* a light that fails at frame 3: one line on stderr (no context or progress lines when
 * stderr is not a terminal); a rerun over an existing sequence that fails leaves the earlier
 * frames as they were, for PNG and PFM alike, and a failed run into an empty folder leaves
 * nothing */
static void test_mid_run_failure(void) {
    char err[256];
    mkdir(in_dir("lt"), 0755);
    mkdir(in_dir("png"), 0755);
    mkdir(in_dir("pfm"), 0755);
    mkdir(in_dir("empty"), 0755);
    int shift = 50;
    CHECK(alvis_video_encode(in_dir("lt/%02d.png"), 32, 18, 8.0, 8, NULL, flat, &shift, err, sizeof err) == ALVIS_OK);
    make_video(in_dir("good.mkv"), 8, 0);
    FILE *f = fopen(in_dir("lt/03.png"), "wb"); /* frame 3 damaged */
    if (f) {
        fputs("not a png at all, just text of some length", f);
        fclose(f);
    }
    const char *ext[2] = {"png", "pfm"};
    for (int e = 0; e < 2; e++) {
        char pat[200], keep[200];
        snprintf(pat, sizeof pat, "%s/%s/%%02d.%s", dir, ext[e], ext[e]);
        CHECK(run("render " SCENE " --light %s --size 16x16 --frames 0:8 --out %s --quiet",
                  in_dir("good.mkv"), pat) == 0);
        CHECK(child_count_entries(in_dir(ext[e])) == 8);
        snprintf(keep, sizeof keep, "cp -r %s/%s %s/keep_%s", dir, ext[e], dir, ext[e]);
        sh("%s", keep);
        /* no --quiet: the failure is still the only line */
        CHECK(run("render " SCENE " --light %s --size 16x16 --frames 0:8 --out %s",
                  in_dir("lt/%02d.png"), pat) == 2 && one_line("frame 3"));
        CHECK(child_count_entries(in_dir(ext[e])) == 8);
        for (int k = 0; k < 8; k++) {
            char a[300], b[300];
            snprintf(a, sizeof a, "%s/%s/%02d.%s", dir, ext[e], k, ext[e]);
            snprintf(b, sizeof b, "%s/keep_%s/%02d.%s", dir, ext[e], k, ext[e]);
            CHECK(child_files_equal(a, b));
        }
        snprintf(pat, sizeof pat, "%s/empty/%%02d.%s", dir, ext[e]);
        CHECK(run("render " SCENE " --light %s --size 16x16 --frames 0:8 --out %s --quiet",
                  in_dir("lt/%02d.png"), pat) == 2 && one_line("frame 3"));
        CHECK(child_count_entries(in_dir("empty")) == 0);
    }
}

/* SIGTERM / SIGINT mid-render: the temporaries are removed, the exit status is 128 + signal,
 * and an earlier output at the same path is untouched */
static void signal_case(const char *out, const char *watch, int sig, int want_entries) {
    pid_t pid = fork();
    if (pid == 0) {
        execl(bin, bin, "render", "data/scenes/demo.gltf", "--light", "data/video/demo.mp4",
              "--size", "48x28", "--quality", "fast", "--frames", "0:2000", "--out", out, "--quiet",
              (char *)NULL);
        _exit(127);
    }
    /* wait until the run has created its temporary (the hidden file or staging folder) */
    int started = 0;
    for (int i = 0; i < 600 && !started; i++) {
        DIR *d = opendir(watch);
        struct dirent *e;
        while (d && (e = readdir(d)) != NULL) started |= !strncmp(e->d_name, ".", 1) && strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
        if (d) closedir(d);
        if (!started) usleep(50000);
    }
    CHECK(started);
    usleep(300000); /* a few frames in */
    kill(pid, sig);
    int st = 0;
    waitpid(pid, &st, 0);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 128 + sig);
    CHECK(child_count_entries(watch) == want_entries);
}

static void test_signals(void) {
    mkdir(in_dir("sig"), 0755);
    signal_case(in_dir("sig/v.mp4"), in_dir("sig"), SIGTERM, 0);
    signal_case(in_dir("sig/v.mkv"), in_dir("sig"), SIGINT, 0);
    /* a sequence over an earlier frame: the earlier frame stays */
    make_video(in_dir("sig/%04d.png"), 1, 3);
    long before = file_size(in_dir("sig/0000.png"));
    sh("cp %s %s", in_dir("sig/0000.png"), in_dir("keep0000.png"));
    signal_case(in_dir("sig/%04d.png"), in_dir("sig"), SIGINT, 1);
    CHECK(file_size(in_dir("sig/0000.png")) == before &&
          child_files_equal(in_dir("sig/0000.png"), in_dir("keep0000.png")));
}

/* a truncated mkv exits 2 with one line, like a truncated mp4 */
static void test_truncated_mkv(void) {
    make_video(in_dir("full.mkv"), 200, 0);
    long n = file_size(in_dir("full.mkv"));
    sh("head -c %ld %s > %s", n * 2 / 5, in_dir("full.mkv"), in_dir("cut.mkv"));
    CHECK(run("render " SCENE " --light %s --size 16x16 --out %s --quiet", in_dir("cut.mkv"),
              in_dir("cut.mp4")) == 2 && one_line("cut.mkv"));
    CHECK(!child_exists(in_dir("cut.mp4")));
}

/* a light video through a FIFO and through stdin: the same frames as from the file */
static void test_live_light(void) {
    mkdir(in_dir("file"), 0755);
    mkdir(in_dir("stdin"), 0755);
    mkdir(in_dir("fifo"), 0755);
    mkdir(in_dir("five"), 0755);
    make_video(in_dir("src.mkv"), 12, 7);
    CHECK(run("render " SCENE " --light %s --size 16x16 --out %s/file/%%02d.pfm --quiet",
              in_dir("src.mkv"), dir) == 0);
    char pre[600];
    snprintf(pre, sizeof pre, "cat %s | ", in_dir("src.mkv"));
    CHECK(run_pre(pre, "render " SCENE " --light - --size 16x16 --out %s/stdin/%%02d.pfm --quiet", dir) == 0);
    CHECK(mkfifo(in_dir("light.fifo"), 0644) == 0);
    snprintf(pre, sizeof pre, "(cat %s > %s &) ; ", in_dir("src.mkv"), in_dir("light.fifo"));
    CHECK(run_pre(pre, "render " SCENE " --light %s --size 16x16 --out %s/fifo/%%02d.pfm --quiet",
                  in_dir("light.fifo"), dir) == 0);
    CHECK(child_count_entries(in_dir("file")) == 12 && child_count_entries(in_dir("stdin")) == 12 && child_count_entries(in_dir("fifo")) == 12);
    for (int k = 0; k < 12; k++) {
        char a[300], b[300], c[300];
        snprintf(a, sizeof a, "%s/file/%02d.pfm", dir, k);
        snprintf(b, sizeof b, "%s/stdin/%02d.pfm", dir, k);
        snprintf(c, sizeof c, "%s/fifo/%02d.pfm", dir, k);
        CHECK(child_files_equal(a, b) && child_files_equal(a, c));
    }
    CHECK(!child_files_equal(in_dir("file/00.pfm"), in_dir("file/05.pfm")));
    /* --frames bounds a live source; asking for more than it holds is an error */
    snprintf(pre, sizeof pre, "cat %s | ", in_dir("src.mkv"));
    CHECK(run_pre(pre, "render " SCENE " --light - --size 16x16 --frames 5 --out %s/five/%%02d.pfm --quiet", dir) == 0);
    CHECK(child_count_entries(in_dir("five")) == 5 && child_files_equal(in_dir("file/04.pfm"), in_dir("five/04.pfm")));
    CHECK(run_pre(pre, "render " SCENE " --light - --size 16x16 --frames 20 --out %s/five/x%%02d.pfm --quiet", dir) == 2 &&
          one_line("ended after 12 frames"));
    CHECK(child_count_entries(in_dir("five")) == 5);
}

/* a scene that is a FIFO (even with a writer): exit 2 with one line, no hang */
static void test_scene_fifo(void) {
    CHECK(mkfifo(in_dir("scene.gltf"), 0644) == 0);
    char pre[600];
    snprintf(pre, sizeof pre, "(timeout 20 cp " SCENE " %s 2>/dev/null &) ; ", in_dir("scene.gltf"));
    CHECK(run_pre(pre, "render %s --size 16x16 --out %s", in_dir("scene.gltf"), in_dir("fifo.png")) == 2 &&
          one_line("scene.gltf"));
    CHECK(!child_exists(in_dir("fifo.png")));
    sh("timeout 5 cat %s > /dev/null 2>&1 || true", in_dir("scene.gltf")); /* unblocks the writer */
}

int main(int argc, char **argv) {
    const char *b = getenv("ALVIS_BIN");
    (void)argc;
    snprintf(bin, sizeof bin, "%s", b ? b : "build/alvis");
    char *p = b ? NULL : strstr(argv[0], "/tests/platform/");
    if (p) snprintf(bin, sizeof bin, "%.*s/alvis", (int)(p - argv[0]), argv[0]);
    if (!child_exists(bin) || !child_exists(SCENE)) {
        printf("SKIP no %s or not run from the repository root\n0 passed, 0 failed\n", bin);
        return 0;
    }
    snprintf(dir, sizeof dir, "/tmp/alvis_hostile_XXXXXX");
    if (!mkdtemp(dir)) return 1;
    RUN(test_gnu_options);
    RUN(test_absurd_counts);
    RUN(test_output_paths);
    RUN(test_mid_run_failure);
    RUN(test_signals);
    RUN(test_truncated_mkv);
    RUN(test_live_light);
    RUN(test_scene_fifo);
    child_rm_tree(dir);
    TEST_MAIN_END();
}
