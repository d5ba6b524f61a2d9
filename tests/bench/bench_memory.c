/* alvis memory benchmark (`make bench`, tests/bench/run.sh; issue 18): the memory column of the
 * bench for every configuration and size. Per (size, configuration) one `alvis render` child
 * renders the demo lit by its video (the kiosk case: a playing video), and the parent takes
 * the child's peak RSS from wait4's rusage (ru_maxrss: the whole process, llvmpipe's copies of
 * the GPU memory included) and its GPU bytes from the --stats line (alvis_renderer_gpu_bytes).
 * The GPU bytes a pixel are the memory plan's (alvis_renderer_plan_bytes: the per-size state
 * without the scene's buffers). Not a test: it writes a markdown table (appends with --append).
 *
 *   bench_memory --alvis BUILD/alvis [--scene data/scenes/demo.gltf] [--light data/video/demo.mp4]
 *                [--sizes 640x360,1280x720,1920x1080] [--configs default,fast,...]
 *                [--frames N] [--tmp DIR] [--append] --out FILE.md
 *
 * The configurations are bench.c's, as `alvis render` options. Exit 0 ok, 2 usage, 1 failure. */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "alvis.h"

#define MAXARG 24

typedef struct mcfg {
    const char *name;
    const char *opts[6]; /* alvis render options, NULL-terminated */
    alvis_quality q;
    unsigned flags;
    int tile; /* 0: the preset's */
    int voxels;
} mcfg;

/* bench.c's configurations (make_cfg), as CLI options and as a desc for the plan */
static const mcfg cfgs[] = {
    {"brute", {"--interleave", "1x1", "--no-coarse", "--no-filter", NULL}, ALVIS_QUALITY_DEFAULT,
     ALVIS_FLAG_NO_COARSE | ALVIS_FLAG_NO_FILTER, 1, 0},
    {"paper", {"--interleave", "4x4", "--voxels", "64", "--no-ratio", NULL}, ALVIS_QUALITY_DEFAULT,
     ALVIS_FLAG_NO_RATIO, 4, 64},
    {"fast", {"--quality", "fast", NULL}, ALVIS_QUALITY_FAST, 0, 0, 0},
    {"default", {NULL}, ALVIS_QUALITY_DEFAULT, 0, 0, 0},
    {"high", {"--quality", "high", NULL}, ALVIS_QUALITY_HIGH, 0, 0, 0},
    {"default-ratio", {"--ratio", NULL}, ALVIS_QUALITY_DEFAULT, ALVIS_FLAG_RATIO, 0, 0},
    {"high-noratio", {"--quality", "high", "--no-ratio", NULL}, ALVIS_QUALITY_HIGH,
     ALVIS_FLAG_NO_RATIO, 0, 0},
    {"unshadowed", {"--no-shadows", NULL}, ALVIS_QUALITY_DEFAULT, ALVIS_FLAG_NO_SHADOWS, 0, 0},
    {"default-float", {"--targets", "float", NULL}, ALVIS_QUALITY_DEFAULT, 0, 0, 0},
};
#define NCFG ((int)(sizeof cfgs / sizeof cfgs[0]))

static const mcfg *find_cfg(const char *name) {
    for (int i = 0; i < NCFG; i++)
        if (!strcmp(cfgs[i].name, name)) return &cfgs[i];
    return NULL;
}

/* Runs argv as a child, its stdout and stderr into a pipe; *gpu_bytes from the stats line,
 * *rss_kb from wait4. 0 on success. */
static int run_child(char *const argv[], unsigned long long *gpu_bytes, long *rss_kb,
                     double *wall_s) {
    int fd[2];
    if (pipe(fd)) return -1;
    struct timeval t0, t1;
    gettimeofday(&t0, NULL);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        dup2(fd[1], 1);
        dup2(fd[1], 2);
        close(fd[0]);
        close(fd[1]);
        execv(argv[0], argv);
        _exit(127);
    }
    close(fd[1]);
    FILE *f = fdopen(fd[0], "r");
    char line[4096];
    *gpu_bytes = 0;
    while (f && fgets(line, sizeof line, f)) {
        const char *g = strstr(line, "gpu_bytes=");
        if (g) *gpu_bytes = strtoull(g + 10, NULL, 10);
        if (strstr(line, "error") || strstr(line, "alvis render:")) fputs(line, stderr);
    }
    if (f) fclose(f);
    int status = 0;
    struct rusage ru;
    memset(&ru, 0, sizeof ru);
    if (wait4(pid, &status, 0, &ru) != pid) return -1;
    gettimeofday(&t1, NULL);
    *wall_s = (double)(t1.tv_sec - t0.tv_sec) + 1e-6 * (double)(t1.tv_usec - t0.tv_usec);
    *rss_kb = ru.ru_maxrss;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
}

static int usage(void) {
    fprintf(stderr, "usage: bench_memory --alvis PATH [--scene F] [--light F] [--sizes WxH,...] "
                    "[--configs A,B,...] [--frames N] [--tmp DIR] [--append] --out FILE.md\n");
    return 2;
}

int main(int argc, char **argv) {
    const char *alvis = NULL, *scene = "data/scenes/demo.gltf", *light = "data/video/demo.mp4";
    const char *out = NULL, *tmp = "/tmp";
    char sizes[256] = "640x360,1280x720,1920x1080";
    char configs[512] = "brute,paper,fast,default,high,default-ratio,high-noratio,unshadowed,"
                        "default-float";
    int frames = 3, append = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--append")) {
            append = 1;
            continue;
        }
        if (!v) return usage();
        if (!strcmp(a, "--alvis")) alvis = v;
        else if (!strcmp(a, "--scene")) scene = v;
        else if (!strcmp(a, "--light")) light = v;
        else if (!strcmp(a, "--out")) out = v;
        else if (!strcmp(a, "--tmp")) tmp = v;
        else if (!strcmp(a, "--sizes")) snprintf(sizes, sizeof sizes, "%s", v);
        else if (!strcmp(a, "--configs")) snprintf(configs, sizeof configs, "%s", v);
        else if (!strcmp(a, "--frames")) frames = atoi(v);
        else return usage();
        i++;
    }
    if (!alvis || !out || frames < 1) return usage();
    FILE *o = fopen(out, append ? "a" : "w");
    if (!o) {
        fprintf(stderr, "bench_memory: cannot write %s\n", out);
        return 1;
    }
    fprintf(o, "\n## Memory (issue 18)\n\n");
    fprintf(o, "%s lit by %s, %d frames a run, one `alvis render` process per configuration and "
               "size (so each peak is its own). GPU MB: alvis_renderer_gpu_bytes after the last "
               "frame (MB: 1e6 bytes throughout; the scene's buffers included); B/px: the memory plan's "
               "per-size bytes a pixel (alvis_renderer_plan_bytes, without the scene); peak RSS: "
               "the child's ru_maxrss (wait4), the whole process: on llvmpipe the GPU memory is "
               "host memory, so it is in there too.\n\n",
            scene, light, frames);
    fprintf(o, "| size | config | GPU MB | B/px | peak RSS MB | wall s |\n|---|---|---:|---:|---:|---:|\n");
    int fails = 0;
    char *sv = sizes, *ssave = NULL;
    for (char *size = strtok_r(sv, ",", &ssave); size; size = strtok_r(NULL, ",", &ssave)) {
        int w = 0, h = 0;
        if (sscanf(size, "%dx%d", &w, &h) != 2 || w < 1 || h < 1) {
            fprintf(stderr, "bench_memory: --sizes: bad size %s\n", size);
            fclose(o);
            return 2;
        }
        char cbuf[512], *csave = NULL;
        snprintf(cbuf, sizeof cbuf, "%s", configs);
        for (char *cn = strtok_r(cbuf, ",", &csave); cn; cn = strtok_r(NULL, ",", &csave)) {
            const mcfg *c = find_cfg(cn);
            if (!c) {
                fprintf(stderr, "bench_memory: --configs: unknown configuration %s\n", cn);
                fclose(o);
                return 2;
            }
            char fr[16], outp[512];
            snprintf(fr, sizeof fr, "%d", frames);
            snprintf(outp, sizeof outp, "%s/bench_memory_%%04d.pfm", tmp);
            char *av[MAXARG];
            int n = 0;
            av[n++] = (char *)alvis;
            av[n++] = "render";
            av[n++] = (char *)scene;
            av[n++] = "--light";
            av[n++] = (char *)light;
            av[n++] = "--size";
            av[n++] = size;
            av[n++] = "--frames";
            av[n++] = fr;
            av[n++] = "--out";
            av[n++] = outp;
            av[n++] = "--stats";
            av[n++] = "--quiet";
            for (int k = 0; c->opts[k] && n < MAXARG - 1; k++) av[n++] = (char *)c->opts[k];
            av[n] = NULL;
            unsigned long long gpu = 0;
            long rss = 0;
            double wall = 0;
            fprintf(stderr, "bench_memory: %s %s ...\n", size, cn);
            int rc = run_child(av, &gpu, &rss, &wall);
            alvis_renderer_desc d;
            memset(&d, 0, sizeof d);
            d.quality = c->q;
            d.flags = c->flags;
            d.tile_w = d.tile_h = c->tile;
            d.voxel_res = c->voxels;
            if (!strcmp(cn, "default-float")) d.targets = ALVIS_TARGETS_FLOAT;
            alvis_memory_plan m;
            double bpp = alvis_renderer_plan_bytes(&d, w, h, 1, &m) == ALVIS_OK ? m.bytes_per_pixel : 0;
            if (rc) {
                fails++;
                fprintf(o, "| %s | %s | failed | %.1f | %.1f | %.1f |\n", size, cn, bpp,
                        (double)rss * 1024.0 / 1e6, wall);
            } else {
                fprintf(o, "| %s | %s | %.1f | %.1f | %.1f | %.1f |\n", size, cn, (double)gpu / 1e6,
                        bpp, (double)rss * 1024.0 / 1e6, wall);
            }
            fflush(o);
        }
    }
    fclose(o);
    fprintf(stderr, "bench_memory: wrote %s\n", out);
    return fails ? 1 : 0;
}
