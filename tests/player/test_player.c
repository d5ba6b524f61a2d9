/* alvis tests: the kiosk player tested like a person would use it. Starts Xvfb (Mesa
 * llvmpipe behind it), runs build/alvis-play on the demo room with the demo video, lets it
 * write two screenshots, presses space (pause) and Escape (quit) with xdotool (SIGTERM where
 * xdotool is missing), and checks: the room is lit, the screen shows the very video frame the
 * player says it showed (the frame decoded here independently, times the light's radiance,
 * over the pixels whose primary ray hits the light), the two screenshots differ as the video
 * plays, pausing makes frames reused, and Esc exits 0. Skips without Xvfb. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "alvis_base.h"
#include "alvis_io.h"
#include "alvis_video.h"
#include "harness.h"

#define W 320
#define H 180
#define SCENE "data/scenes/demo.gltf"
#define VIDEO "data/video/demo.mp4"

static char player[1100], outdir[1024], logpath[1100], shot[2][1100];
static pid_t xvfb_pid = -1, player_pid = -1;
static int player_rc = -1, have_xdotool, title_reused;
static long long shot_frame[2] = {-1, -1};
static double player_fps = -1.0;
static long long player_reused = -1;

static void sleep_ms(int ms) {
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static int on_path(const char *prog) {
    char cmd[256];
    snprintf(cmd, sizeof cmd, "command -v %s >/dev/null 2>&1", prog);
    return system(cmd) == 0;
}

static int file_exists(const char *p) {
    struct stat st;
    return stat(p, &st) == 0 && st.st_size > 0;
}

/* Waits for pid up to ms; returns the exit status, -1 on timeout, -2 killed by a signal. */
static int wait_exit(pid_t pid, int ms) {
    for (int t = 0; t <= ms; t += 20) {
        int status;
        pid_t r = waitpid(pid, &status, WNOHANG);
        if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
        sleep_ms(20);
    }
    return -1;
}

/* Runs the player with args to completion (no display needed: usage paths); returns exit
 * status and its stdout+stderr in out. */
static int run_capture(const char *args, char *out, size_t cap) {
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' %s 2>&1", player, args);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    size_t n = fread(out, 1, cap - 1, p);
    out[n] = 0;
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int start_xvfb(void) {
    int fd[2];
    if (pipe(fd) != 0) return -1;
    xvfb_pid = fork();
    if (xvfb_pid == 0) {
        close(fd[0]);
        int devnull = open("/dev/null", O_WRONLY);
        dup2(devnull, 1);
        dup2(devnull, 2);
        char fdstr[16];
        snprintf(fdstr, sizeof fdstr, "%d", fd[1]);
        execlp("Xvfb", "Xvfb", "-displayfd", fdstr, "-screen", "0", "640x480x24", "-nolisten",
               "tcp", (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    char buf[32] = "";
    ssize_t n = 0, r;
    while (n < (ssize_t)sizeof buf - 1 && (r = read(fd[0], buf + n, sizeof buf - 1 - (size_t)n)) > 0) {
        n += r;
        if (memchr(buf, '\n', (size_t)n)) break;
    }
    close(fd[0]);
    buf[n > 0 ? n : 0] = 0;
    int disp = atoi(buf);
    if (n <= 0) return -1;
    char d[32];
    snprintf(d, sizeof d, ":%d", disp);
    setenv("DISPLAY", d, 1);
    return disp;
}

static void xdo(const char *what) {
    char cmd[256];
    snprintf(cmd, sizeof cmd,
             "w=$(xdotool search --name alvis-play | head -n 1) && xdotool mousemove --window "
             "\"$w\" 40 40 && xdotool key %s",
             what);
    if (system(cmd) != 0) fprintf(stderr, "note: xdotool %s failed\n", what);
}

/* The whole session: run once, the TESTs below check its results. */
static int session(void) {
    if (start_xvfb() < 0) return -1;
    snprintf(shot[0], sizeof shot[0], "%s/shot0.png", outdir);
    snprintf(shot[1], sizeof shot[1], "%s/shot1.png", outdir);
    unlink(shot[0]);
    unlink(shot[1]);
    char prefix[1100];
    snprintf(prefix, sizeof prefix, "%s/shot", outdir);
    player_pid = fork();
    if (player_pid == 0) {
        int lf = open(logpath, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(lf, 1);
        dup2(lf, 2);
        /* GNU --opt=value and --opt value mixed: both are the same to getopt_long */
        char prefix_opt[1200];
        snprintf(prefix_opt, sizeof prefix_opt, "--screenshot-prefix=%s", prefix);
        execl(player, player, SCENE, "--light", VIDEO, "--size=320x180", "--quality", "fast",
              "--screenshot-at=1.0,2.5", prefix_opt, (char *)NULL);
        _exit(127);
    }
    /* both screenshots (or the player's death), at most 40 s */
    for (int t = 0; t < 40000 && !file_exists(shot[1]); t += 50) {
        if (waitpid(player_pid, &player_rc, WNOHANG) == player_pid) {
            player_rc = WIFEXITED(player_rc) ? WEXITSTATUS(player_rc) : -2;
            player_pid = -1;
            return 0;
        }
        sleep_ms(50);
    }
    if (have_xdotool) {
        xdo("space"); /* pause: frames from now on are reused, and the title says so */
        for (int t = 0; t < 20000 && !title_reused; t += 200) {
            title_reused = system("xdotool search --name 'alvis-play .* reused' >/dev/null 2>&1") == 0;
            if (!title_reused) sleep_ms(200);
        }
        sleep_ms(300);
        xdo("Escape");
    } else {
        kill(player_pid, SIGTERM);
    }
    player_rc = wait_exit(player_pid, 15000);
    if (player_rc == -1) {
        kill(player_pid, SIGKILL);
        waitpid(player_pid, NULL, 0);
    }
    player_pid = -1;
    return 0;
}

static void parse_log(void) {
    FILE *f = fopen(logpath, "r");
    if (!f) return;
    char line[512];
    while (fgets(line, sizeof line, f)) {
        int k;
        long long fr, frames, reused;
        double secs, fps;
        if (sscanf(line, "alvis-play: screenshot %*s at %*f s, video frame %lld", &fr) == 1)
            for (k = 0; k < 2; k++)
                if (strstr(line, k ? "/shot1.png" : "/shot0.png")) shot_frame[k] = fr;
        if (sscanf(line, "alvis-play: %lld frames in %lf s, %lf fps, %lld reused, %lf fps while",
                   &frames, &secs, &fps, &reused, &fps) == 5) {
            player_fps = fps;
            player_reused = reused;
        }
        fprintf(stderr, "player: %s", line);
    }
    fclose(f);
}

static alvis_image img[2];
static int img_ok[2];
static alvis_scene scene;
static int scene_ok;
/* per pixel: 1 where the primary ray hits the light away from its border (then uv), else 0 */
static unsigned char on_light[W * H];
static float light_uv[W * H][2];

static void build_light_mask(void) {
    const alvis_light *l = &scene.lights[0];
    /* Gram matrix of the edges, for (s,t) of a point in the light's plane */
    double ss = 0, st = 0, tt = 0;
    for (int c = 0; c < 3; c++) {
        ss += (double)l->edge_s[c] * l->edge_s[c];
        st += (double)l->edge_s[c] * l->edge_t[c];
        tt += (double)l->edge_t[c] * l->edge_t[c];
    }
    double det = ss * tt - st * st;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            float org[3], dir[3];
            alvis_camera_ray(&scene.camera, W, H, (float)i + 0.5f, (float)j + 0.5f, org, dir);
            double dn = 0, on = 0;
            for (int c = 0; c < 3; c++) {
                dn += (double)dir[c] * l->normal[c];
                on += ((double)l->origin[c] - org[c]) * l->normal[c];
            }
            on_light[j * W + i] = 0;
            if (!(dn < -1e-6) || det <= 0) continue; /* front side only */
            double tr = on / dn, ps = 0, pt = 0;
            if (tr <= 0) continue;
            for (int c = 0; c < 3; c++) {
                double d = org[c] + tr * dir[c] - l->origin[c];
                ps += d * l->edge_s[c];
                pt += d * l->edge_t[c];
            }
            double s = (tt * ps - st * pt) / det, t = (ss * pt - st * ps) / det;
            if (s < 0.06 || s > 0.94 || t < 0.06 || t > 0.94) continue;
            on_light[j * W + i] = 1;
            light_uv[j * W + i][0] = (float)(l->uv_origin[0] + s * l->uv_s[0] + t * l->uv_t[0]);
            light_uv[j * W + i][1] = (float)(l->uv_origin[1] + s * l->uv_s[1] + t * l->uv_t[1]);
        }
}

/* Fraction of on-light pixels of shot k within 0.12 (linear, every channel) of
 * min(1, radiance * video frame `frame`) (decoded here at the player's texture size, a
 * 3x3-texel neighbourhood's range accepted: the renderer filters the texture). -1 on error. */
static double screen_agreement(int k, long long frame) {
    alvis_video *v;
    char err[256];
    if (frame < 0 || alvis_video_open(VIDEO, &v, err, sizeof err) != ALVIS_OK) return -1.0;
    alvis_video_info info;
    alvis_video_get_info(v, &info);
    int vw = info.width, vh = info.height;
    if (vw > 512) {
        vh = (int)((double)vh * 512 / vw + 0.5);
        vw = 512;
    }
    float *rgb = malloc((size_t)vw * (size_t)vh * 3 * sizeof(float));
    alvis_status st = rgb ? alvis_video_read(v, frame, vw, vh, ALVIS_FIT_STRETCH, rgb, err,
                                             sizeof err)
                          : ALVIS_E_NO_MEMORY;
    alvis_video_close(v);
    if (st != ALVIS_OK) {
        free(rgb);
        return -1.0;
    }
    const float *L = scene.lights[0].radiance;
    long n = 0, good = 0;
    for (int p = 0; p < W * H; p++) {
        if (!on_light[p]) continue;
        n++;
        int ti = (int)floorf(light_uv[p][0] * (float)vw), tj = (int)floorf(light_uv[p][1] * (float)vh);
        int ok = 1;
        for (int c = 0; c < 3 && ok; c++) {
            float lo = 1e9f, hi = -1e9f;
            for (int dj = -1; dj <= 1; dj++)
                for (int di = -1; di <= 1; di++) {
                    int x = ti + di, y = tj + dj;
                    x = x < 0 ? 0 : x >= vw ? vw - 1 : x;
                    y = y < 0 ? 0 : y >= vh ? vh - 1 : y;
                    float e = L[c] * rgb[((size_t)y * (size_t)vw + (size_t)x) * 3 + (size_t)c];
                    e = e > 1.0f ? 1.0f : e;
                    lo = e < lo ? e : lo;
                    hi = e > hi ? e : hi;
                }
            float got = img[k].rgb[(size_t)p * 3 + (size_t)c];
            ok = got >= lo - 0.12f && got <= hi + 0.12f;
        }
        good += ok;
    }
    free(rgb);
    return n ? (double)good / (double)n : -1.0;
}

static void test_help_and_usage(void) {
    char out[8192];
    int rc = run_capture("--help", out, sizeof out);
    CHECK(rc == 0);
    const char *opts[] = {"--light", "--fullscreen", "--size", "--quality", "--stats",
                          "--screenshot-at", "--screenshot-prefix", "--quit-after", "--refine",
                          "--help",
                          "[1280x720]", "[default]"};
    for (size_t i = 0; i < sizeof opts / sizeof opts[0]; i++) CHECK(strstr(out, opts[i]) != NULL);
    CHECK(run_capture(SCENE, out, sizeof out) == 2); /* no --light */
    CHECK(strstr(out, "missing --light") != NULL);
    CHECK(run_capture(SCENE " --light " VIDEO " --size 12", out, sizeof out) == 2);
    CHECK(run_capture(SCENE " --light " VIDEO " --quality ultra", out, sizeof out) == 2);
    CHECK(run_capture(SCENE " --light " VIDEO " --bogus", out, sizeof out) == 2);
    CHECK(run_capture(SCENE " --light " VIDEO " --refine 1", out, sizeof out) == 2);
    CHECK(strstr(out, "--refine") != NULL);
    CHECK(run_capture(SCENE " --light no_such_video.mp4", out, sizeof out) == 2);
    CHECK(strstr(out, "no_such_video.mp4") != NULL);
    CHECK(run_capture("no_such_scene.gltf --light " VIDEO, out, sizeof out) == 2);
    CHECK(strstr(out, "no_such_scene.gltf") != NULL);
    /* --opt=value: the same one-line errors as --opt value */
    char out2[8192];
    CHECK(run_capture(SCENE " --light " VIDEO " --size 12", out, sizeof out) == 2);
    CHECK(run_capture(SCENE " --light=" VIDEO " --size=12", out2, sizeof out2) == 2);
    CHECK(!strcmp(out, out2) && strchr(out, '\n') == out + strlen(out) - 1);
    CHECK(run_capture(SCENE " --light=" VIDEO " --refine=1", out2, sizeof out2) == 2);
    CHECK(strstr(out2, "--refine") != NULL);
    CHECK(run_capture(SCENE " --light=" VIDEO " --stats=1", out2, sizeof out2) == 2);
    CHECK(strstr(out2, "--stats=1") != NULL);
    /* a scene that is not a regular file (a FIFO would block an importer): exit 2 at once */
    CHECK(run_capture("/dev/null --light " VIDEO, out2, sizeof out2) == 2);
    CHECK(strstr(out2, "/dev/null") != NULL);
}

/* a live light (the video through stdin): it plays, and a screenshot shows its frame */
static void test_live_light(void) {
    if (xvfb_pid <= 0) SKIP("no Xvfb");
    char out[8192], args[2048], path[1100];
    snprintf(path, sizeof path, "%s/live0.png", outdir);
    unlink(path);
    snprintf(args, sizeof args, SCENE " --light - --size=160x90 --quality=fast --screenshot-at=1.0 "
             "--quit-after=2.5 --screenshot-prefix=%s/live < " VIDEO, outdir);
    CHECK(run_capture(args, out, sizeof out) == 0);
    long long fr = -1;
    const char *p = strstr(out, "video frame ");
    if (p) fr = atoll(p + 12);
    CHECK(file_exists(path) && fr >= 0);
    if (fr < 0) fprintf(stderr, "player said: %s", out);
}

static void test_screenshots_written(void) {
    if (xvfb_pid < 0) SKIP("Xvfb not installed");
    CHECK(img_ok[0] && img_ok[1]);
    for (int k = 0; k < 2; k++) {
        if (!img_ok[k]) continue;
        CHECK(img[k].width == W && img[k].height == H);
        CHECK(shot_frame[k] >= 0);
    }
}

/* The room (pixels off the light) is lit: not black, not a flat clear colour. */
static void test_room_lit(void) {
    if (xvfb_pid < 0) SKIP("Xvfb not installed");
    for (int k = 0; k < 2; k++) {
        if (!img_ok[k] || img[k].width != W || img[k].height != H) {
            CHECK(0);
            continue;
        }
        double sum = 0, sum2 = 0, lit = 0, n = 0;
        for (int p = 0; p < W * H; p++) {
            if (on_light[p]) continue;
            const float *c = img[k].rgb + (size_t)p * 3;
            double y = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
            sum += y;
            sum2 += y * y;
            lit += y > 0.002;
            n++;
        }
        double mean = sum / n, var = sum2 / n - mean * mean;
        fprintf(stderr, "note: shot%d room mean %.4f sd %.4f lit %.2f\n", k, mean, sqrt(var), lit / n);
        CHECK(mean > 0.004 && mean < 0.5);
        CHECK(sqrt(var) > 0.003);
        CHECK(lit / n > 0.4);
    }
}

/* The screen shows the frame the player reported, brighter than the room. */
static void test_screen_shows_video(void) {
    if (xvfb_pid < 0) SKIP("Xvfb not installed");
    CHECK(scene_ok);
    long n = 0;
    for (int p = 0; p < W * H; p++) n += on_light[p];
    CHECK(n > 1000); /* the camera sees the screen */
    for (int k = 0; k < 2 && scene_ok; k++) {
        if (!img_ok[k]) {
            CHECK(0);
            continue;
        }
        double own = screen_agreement(k, shot_frame[k]);
        double other = screen_agreement(k, shot_frame[1 - k]);
        fprintf(stderr, "note: shot%d (frame %lld) agrees with its frame on %.3f of the screen, "
                        "with the other shot's on %.3f\n", k, shot_frame[k], own, other);
        CHECK(own > 0.8);
        CHECK(own > other);
    }
}

static void test_frames_differ(void) {
    if (xvfb_pid < 0) SKIP("Xvfb not installed");
    if (!img_ok[0] || !img_ok[1]) {
        CHECK(0);
        return;
    }
    CHECK(shot_frame[1] != shot_frame[0]);
    double ds = 0, dr = 0, ns = 0, nr = 0;
    for (int p = 0; p < W * H; p++)
        for (int c = 0; c < 3; c++) {
            double d = fabs(img[0].rgb[p * 3 + c] - img[1].rgb[p * 3 + c]);
            if (on_light[p]) ds += d, ns++;
            else dr += d, nr++;
        }
    fprintf(stderr, "note: mean |shot1 - shot0|: screen %.4f, room %.5f\n", ds / ns, dr / nr);
    CHECK(ds / ns > 0.05);
    CHECK(dr / nr > 0.0005); /* the room's light follows the video */
}

static void test_keys_pause_and_quit(void) {
    if (xvfb_pid < 0) SKIP("Xvfb not installed");
    CHECK(player_rc == 0);
    CHECK(player_fps > 0.0);
    if (!have_xdotool) SKIP("xdotool not installed (quit by SIGTERM; pause untested)");
    CHECK(title_reused);      /* the title line said "reused" after space */
    CHECK(player_reused > 0); /* space paused the video: nothing changed, frames reused */
}

int main(int argc, char **argv) {
    (void)argc;
    /* build/tests/player/test_player -> build/alvis-play */
    snprintf(outdir, sizeof outdir, "%s", argv[0]);
    char *slash = strrchr(outdir, '/');
    if (slash) *slash = 0;
    else snprintf(outdir, sizeof outdir, ".");
    snprintf(player, sizeof player, "%s/../../alvis-play", outdir);
    snprintf(logpath, sizeof logpath, "%s/player.log", outdir);
    have_xdotool = on_path("xdotool");
    char err[512];
    scene_ok = alvis_scene_import(SCENE, &scene, err, sizeof err) == ALVIS_OK &&
               scene.light_count == 1 && scene.has_camera;
    if (!scene_ok) fprintf(stderr, "note: %s\n", err);
    if (scene_ok) build_light_mask();
    if (on_path("Xvfb")) {
        if (session() != 0) {
            fprintf(stderr, "FAIL: Xvfb did not start\n");
            xvfb_pid = -1;
        }
        parse_log();
        for (int k = 0; k < 2; k++)
            img_ok[k] = alvis_image_read_linear(shot[k], &img[k], err, sizeof err) == ALVIS_OK;
    }
    RUN(test_help_and_usage);
    RUN(test_screenshots_written);
    RUN(test_room_lit);
    RUN(test_screen_shows_video);
    RUN(test_frames_differ);
    RUN(test_keys_pause_and_quit);
    RUN(test_live_light);
    if (player_fps >= 0) printf("player fps while playing: %.2f at %dx%d fast (%lld frames reused)\n", player_fps, W, H, player_reused);
    if (xvfb_pid > 0) {
        kill(xvfb_pid, SIGTERM);
        waitpid(xvfb_pid, NULL, 0);
    }
    for (int k = 0; k < 2; k++)
        if (img_ok[k]) alvis_image_free(&img[k]);
    if (scene_ok) alvis_scene_free(&scene);
    TEST_MAIN_END();
}
