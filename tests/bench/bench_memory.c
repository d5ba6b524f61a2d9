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
    double budget_mb; /* --gpu-budget (0: none); its image is compared with `default`'s */
} mcfg;

/* bench.c's configurations (make_cfg), as CLI options and as a desc for the plan */
static const mcfg cfgs[] = {
    {"brute", {"--interleave", "1x1", "--no-coarse", "--no-filter", NULL}, ALVIS_QUALITY_DEFAULT,
     ALVIS_FLAG_NO_COARSE | ALVIS_FLAG_NO_FILTER, 1, 0, 0},
    {"paper", {"--interleave", "4x4", "--voxels", "64", "--no-ratio", NULL}, ALVIS_QUALITY_DEFAULT,
     ALVIS_FLAG_NO_RATIO, 4, 64, 0},
    {"fast", {"--quality", "fast", NULL}, ALVIS_QUALITY_FAST, 0, 0, 0, 0},
    {"default", {NULL}, ALVIS_QUALITY_DEFAULT, 0, 0, 0, 0},
    {"high", {"--quality", "high", NULL}, ALVIS_QUALITY_HIGH, 0, 0, 0, 0},
    {"default-ratio", {"--ratio", NULL}, ALVIS_QUALITY_DEFAULT, ALVIS_FLAG_RATIO, 0, 0, 0},
    {"high-noratio", {"--quality", "high", "--no-ratio", NULL}, ALVIS_QUALITY_HIGH,
     ALVIS_FLAG_NO_RATIO, 0, 0, 0},
    {"unshadowed", {"--no-shadows", NULL}, ALVIS_QUALITY_DEFAULT, ALVIS_FLAG_NO_SHADOWS, 0, 0, 0},
    {"default-float", {"--targets", "float", NULL}, ALVIS_QUALITY_DEFAULT, 0, 0, 0, 0},
    /* the kiosk case (issue 18): the default in 128 MB, after `default` (its reference) */
    {"default-128mb", {"--gpu-budget", "128", NULL}, ALVIS_QUALITY_DEFAULT, 0, 0, 0, 128},
    /* under the demo's 1080p with every cache dropped at 512 voxels: the grid lowered */
    {"default-120mb", {"--gpu-budget", "120", NULL}, ALVIS_QUALITY_DEFAULT, 0, 0, 0, 120},
};
#define NCFG ((int)(sizeof cfgs / sizeof cfgs[0]))

static const mcfg *find_cfg(const char *name) {
    for (int i = 0; i < NCFG; i++)
        if (!strcmp(cfgs[i].name, name)) return &cfgs[i];
    return NULL;
}

/* The child's `stats: memory` line's fields (cmd_render_output.c print_memory) and the
 * compare's numbers. */
static char mem_line[4096], cmp_line[4096];

/* Runs argv as a child, its stdout and stderr into a pipe; *gpu_bytes from the stats line,
 * *rss_kb from wait4, the memory line into mem_line, a compare's output into cmp_line. 0 on
 * success. */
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
    mem_line[0] = cmp_line[0] = 0;
    while (f && fgets(line, sizeof line, f)) {
        if (!strncmp(line, "stats: memory ", 14)) snprintf(mem_line, sizeof mem_line, "%s", line);
        size_t used = strlen(cmp_line); /* (compare prints a key=value a line) */
        if (used + strlen(line) < sizeof cmp_line) memcpy(cmp_line + used, line, strlen(line) + 1);
        const char *g = strstr(line, "gpu_bytes=");
        if (g) *gpu_bytes = strtoull(g + 10, NULL, 10);
        if (strstr(line, "error") || strstr(line, "alvis render:") || strstr(line, "alvis compare:"))
            fputs(line, stderr);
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

/* field=value of a `key=value ...` line, as text ("" when absent) */
static void field(const char *line, const char *key, char *dest, size_t cap) {
    const char *p = strstr(line, key);
    size_t n = 0;
    if (p) {
        p += strlen(key);
        while (p[n] && p[n] != ' ' && p[n] != '\n' && n + 1 < cap) n++;
        memcpy(dest, p, n);
    }
    dest[n] = 0;
}

/* The budget row's image against `default`'s (its last frames) over the receivers (the mask of
 * `alvis reference --mask-out`, made once a size): "rel_rmse / bias", or "-". */
static void against_default(const char *alvis, const char *scene, const char *tmp, const char *size,
                            int frames, const char *cfg, char *dest, size_t cap) {
    char mask[512], ref[512], a[512], b[512];
    snprintf(mask, sizeof mask, "%s/bench_memory_mask_%s.pfm", tmp, size);
    snprintf(ref, sizeof ref, "%s/bench_memory_ref_%s.pfm", tmp, size);
    snprintf(a, sizeof a, "%s/bench_memory_%s_%04d.pfm", tmp, cfg, frames - 1);
    snprintf(b, sizeof b, "%s/bench_memory_default_%04d.pfm", tmp, frames - 1);
    snprintf(dest, cap, "-");
    unsigned long long g;
    long rss;
    double wall;
    if (access(mask, R_OK)) {
        char *av[] = {(char *)alvis, "reference", (char *)scene, "--size", (char *)size, "--out", ref,
                      "--spp", "1", "--strata", "8", "--mask-out", mask, "--quiet", NULL};
        if (run_child(av, &g, &rss, &wall)) return;
    }
    char *cv[] = {(char *)alvis, "compare", a, b, "--mask", mask, NULL};
    if (run_child(cv, &g, &rss, &wall) || !strstr(cmp_line, "rel_rmse=")) return;
    char rr[64], bi[64];
    field(cmp_line, "rel_rmse=", rr, sizeof rr);
    field(cmp_line, "bias=", bi, sizeof bi); /* (the first: all_bias follows) */
    snprintf(dest, cap, "%s / %s", rr, bi);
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
                        "default-float,default-128mb,default-120mb";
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
               "host memory, so it is in there too. Dropped (--gpu-budget): the caches the budget "
               "left out and the voxel grid's resolution (`stats: memory`); vs default: the "
               "budget row's last frame against `default`'s over the receivers (`alvis compare "
               "--mask`), rel_rmse / bias.\n\n",
            scene, light, frames);
    fprintf(o, "| size | config | GPU MB | B/px | peak RSS MB | wall s | dropped | vs default |\n"
               "|---|---|---:|---:|---:|---:|---|---|\n");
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
            snprintf(outp, sizeof outp, "%s/bench_memory_%s_%%04d.pfm", tmp, cn);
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
            d.gpu_budget = (uint64_t)(c->budget_mb * 1e6);
            alvis_memory_plan m;
            /* (a budget's per-size bytes are the renderer's: the plan before create does not
             * know the scene's grid) */
            double bpp = alvis_renderer_plan_bytes(&d, w, h, 1, &m) == ALVIS_OK ? m.bytes_per_pixel : 0;
            char dropped[128] = "-", vres[16], vsd[256] = "-";
            field(mem_line, "dropped=", dropped, sizeof dropped);
            field(mem_line, "voxel_res=", vres, sizeof vres);
            if (c->budget_mb > 0) {
                char bp[32];
                field(mem_line, "bytes_per_pixel=", bp, sizeof bp);
                if (bp[0]) bpp = atof(bp);
                size_t l = strlen(dropped);
                snprintf(dropped + l, sizeof dropped - l, ", grid %s voxels", vres);
                if (!rc) against_default(alvis, scene, tmp, size, frames, cn, vsd, sizeof vsd);
            }
            if (rc) {
                fails++;
                fprintf(o, "| %s | %s | failed | %.1f | %.1f | %.1f | %s | - |\n", size, cn, bpp,
                        (double)rss * 1024.0 / 1e6, wall, dropped);
            } else {
                fprintf(o, "| %s | %s | %.1f | %.1f | %.1f | %.1f | %s | %s |\n", size, cn,
                        (double)gpu / 1e6, bpp, (double)rss * 1024.0 / 1e6, wall, dropped, vsd);
            }
            fflush(o);
        }
    }
    fclose(o);
    fprintf(stderr, "bench_memory: wrote %s\n", out);
    return fails ? 1 : 0;
}
