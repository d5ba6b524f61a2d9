/* alvis render: the scene (and its light's video) through the GLES renderer (EGL or OSMesa)
 * or the core CPU renderer, to PFM/PNG, a numbered frame sequence or a video.
 *
 * Order of work, so that bad input costs nothing and leaves nothing: options (getopt_long),
 * output paths, the device's size limits and a memory estimate, the scene, the light inputs,
 * the frame range; only then the renderer and the output. SIGINT/SIGTERM remove what this run
 * created (async-signal-safe) and exit 130/143. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_cmd.h"
#include "alvis_context.h"
#include "alvis_cpu.h"
#include "alvis_io.h"
#include "alvis_light_bind.h"
#include "alvis_video.h"

#define MAX_LIGHT_ARGS 8
/* Output frames one run may produce: 2^24 is 77 hours at 60 fps. */
#define FRAMES_MAX (1 << 24)
/* GPU memory the gles renderer holds per output pixel (targets, G-buffer, caches), about 260
 * bytes today, plus the CPU frame and the encoder's copy: what the memory check assumes. */
#define BYTES_PER_PIXEL_GPU 260
#define BYTES_PER_PIXEL_CPU 16

typedef struct light_arg {
    const char *name; /* NULL: the first light */
    const char *file;
    char name_buf[ALVIS_NAME_MAX];
    alvis_video *video;
    alvis_video_info info;
    int light;            /* index in the scene */
    alvis_image image;    /* the current frame, fitted to the light's texture size */
} light_arg;

typedef struct options {
    const char *scene, *out, *stats_json;
    int width, height;
    const char *backend;
    int vpls, tile_w, tile_h, voxels, coarse, threads;
    alvis_quality quality;
    double gpu_budget_mb; int targets; /* --gpu-budget MB, --targets (alvis_targets) */
    int no_shadows, no_coarse, no_filter, no_near, stats, quiet, no_skip, no_incremental, vpl_centroid, ratio /* 1 --ratio, -1 --no-ratio */;
    alvis_voxelizer voxelizer;
    light_arg lights[MAX_LIGHT_ARGS];
    int light_args;
    alvis_fit fit;
    double fps;
    int64_t start, frames_a, frames_b; /* output frames [a, b) */
    int frames_given;
    int light_size; /* longest side of the decoded light image */
    int refine;     /* progressive refinement steps (0: off) */
} options;

static int usage(FILE *f) {
    fprintf(f,
            "usage: alvis render SCENE --size WxH --out FILE [options]\n"
            "  (a value may also follow an = sign: --size=640x360)\n"
            "  SCENE              glTF (.gltf/.glb) or OBJ scene\n"
            "  --out FILE         .pfm (linear) or .png (sRGB) image; frames/%%04d.png|.pfm for\n"
            "                     a numbered sequence; .mp4/.mkv/.webm for a video\n"
            "  --size WxH         output size (default 640x360)\n"
            "  --backend B        gles (EGL, default), device, osmesa, cpu\n"
            "  --quality Q        fast | default | high (default: default)\n"
            "  --vpls N           VPL budget shared by all lights (preset: 128/256/512)\n"
            "  --interleave NxM   interleave tile; 1x1 = no interleave (preset: 4x4)\n"
            "  --voxels N         voxel grid resolution along the longest axis (preset 64/512/512)\n"
            "  --coarse N         fine voxels per coarse cell: 2, 4, 8 (preset: 4)\n"
            "  --no-shadows       visibility off (unshadowed)\n"
            "  --no-coarse        no coarse visibility classes (fine march everywhere)\n"
            "  --no-filter        no geometry-aware filter\n"
            "  --no-near-field    point-VPL term everywhere\n"
            "  --no-ratio         the paper's filter (average of shadowed sums) instead of the\n"
            "                     ratio estimator (default and high use it)\n"
            "  --ratio            the ratio estimator with any preset\n"
            "  --vpl-centroid     VPLs at the power centroid of adaptively split strata (default:\n"
            "                     fixed stratum centres, whose visibility is cached while\n"
            "                     geometry and camera stay)\n"
            "  --refine K         progressive refinement (gles): after a camera, geometry or VPL\n"
            "                     change 1/K of the marching per frame, full quality K frames\n"
            "                     later; the frames before are estimates (2..32; default off:\n"
            "                     every frame full quality)\n"
            "  --voxelizer V      auto | fragment | compute (gles; default auto)\n"
            "  --light FILE       video or image on the (first) light; NAME=FILE by light, mesh\n"
            "                     or material name (a material drives every panel that shows\n"
            "                     it: one video across a wall); repeatable. FILE may be a\n"
            "                     FIFO, - (stdin), a capture device or\n"
            "                     a URL libav opens: a live source, decoded once in order\n"
            "  --fit F            contain (default: black bars) | cover | stretch\n"
            "  --light-size N     longest side of the light image decoded per frame (default 256)\n"
            "  --fps F            output frame rate (default: the video's, else 24)\n"
            "  --start N          first output frame (default 0)\n"
            "  --frames N|A:B     N frames from --start, or output frames A..B-1 (default: the\n"
            "                     whole video, a live source until it ends, or 1; at most %d)\n"
            "  --threads N        cpu backend threads (default: all cores)\n"
            "  --stats [F.json]   per-pass times and counts on stderr; F.json: per frame\n"
            "  --no-skip          recompute everything every frame\n"
            "  --no-incremental   march every pair again when meshes moved (still camera)\n"
            "  --gpu-budget MB    most GPU memory (MB = 1e6 bytes); over it caches are dropped\n"
            "  --targets T        auto | float (RGBA32F) | half (RGBA16F) render targets\n"
            "  --quiet            no progress output (progress is shown on a terminal only)\n",
            FRAMES_MAX);
    return f == stdout ? 0 : 2;
}

/* ---- one-line errors; a progress line on the terminal is cleared first ---- */

static int progress_shown;

static void say(const char *fmt, ...) {
    va_list ap;
    if (progress_shown) {
        fputs("\r\033[K", stderr);
        progress_shown = 0;
    }
    fputs("alvis render: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static int bad(const char *what, const char *problem) {
    say("%s: %s", what, problem);
    return 2;
}

/* ---- options (getopt_long: --opt VALUE and --opt=VALUE) ---- */

static int parse_int(const char *s, long lo, long hi, int *dest) {
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi) return 0;
    *dest = (int)v;
    return 1;
}

static int parse_pair(const char *s, char sep, long lo, long hi, int *a, int *b) {
    char buf[64];
    const char *x = strchr(s, sep);
    if (!x || (size_t)(x - s) >= sizeof buf) return 0;
    memcpy(buf, s, (size_t)(x - s));
    buf[x - s] = '\0';
    return parse_int(buf, lo, hi, a) && parse_int(x + 1, lo, hi, b);
}

enum {
    OPT_OUT = 256, OPT_SIZE, OPT_BACKEND, OPT_QUALITY, OPT_VPLS, OPT_INTERLEAVE, OPT_VOXELS,
    OPT_COARSE, OPT_THREADS, OPT_VOXELIZER, OPT_LIGHT, OPT_FIT, OPT_LIGHT_SIZE, OPT_FPS,
    OPT_START, OPT_FRAMES, OPT_STATS, OPT_NO_SHADOWS, OPT_NO_COARSE, OPT_NO_FILTER,
    OPT_NO_NEAR, OPT_NO_SKIP, OPT_NO_RATIO, OPT_RATIO, OPT_CENTROID, OPT_REFINE, OPT_QUIET,
    OPT_GPU_BUDGET, OPT_TARGETS, OPT_NO_INCREMENTAL
};

static const struct option long_opts[] = {
    {"help", no_argument, NULL, 'h'},
    {"out", required_argument, NULL, OPT_OUT},
    {"size", required_argument, NULL, OPT_SIZE},
    {"backend", required_argument, NULL, OPT_BACKEND},
    {"quality", required_argument, NULL, OPT_QUALITY},
    {"vpls", required_argument, NULL, OPT_VPLS},
    {"interleave", required_argument, NULL, OPT_INTERLEAVE},
    {"voxels", required_argument, NULL, OPT_VOXELS},
    {"coarse", required_argument, NULL, OPT_COARSE},
    {"threads", required_argument, NULL, OPT_THREADS},
    {"voxelizer", required_argument, NULL, OPT_VOXELIZER},
    {"light", required_argument, NULL, OPT_LIGHT},
    {"fit", required_argument, NULL, OPT_FIT},
    {"light-size", required_argument, NULL, OPT_LIGHT_SIZE},
    {"fps", required_argument, NULL, OPT_FPS},
    {"start", required_argument, NULL, OPT_START},
    {"frames", required_argument, NULL, OPT_FRAMES},
    {"stats", optional_argument, NULL, OPT_STATS},
    {"no-shadows", no_argument, NULL, OPT_NO_SHADOWS},
    {"no-coarse", no_argument, NULL, OPT_NO_COARSE},
    {"no-filter", no_argument, NULL, OPT_NO_FILTER},
    {"no-near-field", no_argument, NULL, OPT_NO_NEAR},
    {"no-skip", no_argument, NULL, OPT_NO_SKIP},
    {"no-incremental", no_argument, NULL, OPT_NO_INCREMENTAL},
    {"no-ratio", no_argument, NULL, OPT_NO_RATIO},
    {"ratio", no_argument, NULL, OPT_RATIO},
    {"vpl-centroid", no_argument, NULL, OPT_CENTROID},
    {"refine", required_argument, NULL, OPT_REFINE},
    {"quiet", no_argument, NULL, OPT_QUIET},
    {"gpu-budget", required_argument, NULL, OPT_GPU_BUDGET},
    {"targets", required_argument, NULL, OPT_TARGETS},
    {NULL, 0, NULL, 0},
};

static int ends_with(const char *s, const char *suffix) {
    size_t n = strlen(s), k = strlen(suffix);
    return n > k && !strcmp(s + n - k, suffix);
}

static int parse_light(options *o, const char *v) {
    if (o->light_args >= MAX_LIGHT_ARGS) return bad(v, "too many --light options");
    light_arg *la = &o->lights[o->light_args++];
    const char *eq = strchr(v, '=');
    if (eq && eq != v) {
        size_t n = (size_t)(eq - v);
        if (n >= ALVIS_NAME_MAX) return bad(v, "light name too long");
        memcpy(la->name_buf, v, n);
        la->name_buf[n] = '\0';
        la->name = la->name_buf;
        la->file = eq + 1;
    } else {
        la->file = v;
    }
    return 0;
}

static int parse_frames(options *o, const char *v) {
    int x, y;
    if (strchr(v, ':')) {
        if (!parse_pair(v, ':', 0, INT_MAX, &x, &y) || y <= x)
            return bad(v, "--frames A:B wants 0 <= A < B");
        if ((int64_t)y - x > FRAMES_MAX) return bad(v, "--frames: more than 16777216 frames");
        o->frames_a = x;
        o->frames_b = y;
        o->frames_given = 2;
    } else {
        if (!parse_int(v, 1, INT_MAX, &x)) return bad(v, "--frames wants N >= 1 or A:B");
        if (x > FRAMES_MAX) return bad(v, "--frames: more than 16777216 frames");
        o->frames_b = x;
        o->frames_given = 1;
    }
    return 0;
}

/* An option with a value; returns 0 or the exit status of a printed error. */
static int set_value(options *o, int id, const char *v) {
    int s;
    switch (id) {
    case OPT_OUT: o->out = v; return 0;
    case OPT_BACKEND: o->backend = v; return 0;
    case OPT_LIGHT: return parse_light(o, v);
    case OPT_FRAMES: return parse_frames(o, v);
    case OPT_SIZE:
        return parse_pair(v, 'x', 1, 16384, &o->width, &o->height) ? 0 : bad(v, "--size wants WxH with 1 <= W, H <= 16384");
    case OPT_VPLS: return parse_int(v, 1, 65536, &o->vpls) ? 0 : bad(v, "--vpls wants 1..65536");
    case OPT_INTERLEAVE:
        return parse_pair(v, 'x', 1, ALVIS_TILE_MAX, &o->tile_w, &o->tile_h) ? 0 : bad(v, "--interleave wants NxM with 1 <= N, M <= 8");
    case OPT_VOXELS:
        return parse_int(v, ALVIS_VOXEL_RES_MIN, ALVIS_VOXEL_RES_MAX, &o->voxels) ? 0 : bad(v, "--voxels wants 32..512");
    case OPT_COARSE:
        return parse_int(v, 2, 8, &o->coarse) && (o->coarse == 2 || o->coarse == 4 || o->coarse == 8) ? 0 : bad(v, "--coarse wants 2, 4 or 8");
    case OPT_THREADS: return parse_int(v, 1, 256, &o->threads) ? 0 : bad(v, "--threads wants 1..256");
    case OPT_LIGHT_SIZE: return parse_int(v, 1, 4096, &o->light_size) ? 0 : bad(v, "--light-size wants 1..4096");
    case OPT_REFINE: return parse_int(v, 2, 32, &o->refine) ? 0 : bad(v, "--refine wants 2..32");
    case OPT_START:
        if (!parse_int(v, 0, INT_MAX, &s)) return bad(v, "--start wants a frame index >= 0");
        o->start = s;
        return 0;
    case OPT_FPS: {
        char *end;
        o->fps = strtod(v, &end);
        return end != v && !*end && o->fps > 0.0 && o->fps <= 1000.0 ? 0 : bad(v, "--fps wants a rate in (0, 1000]");
    }
    case OPT_QUALITY:
        if (!strcmp(v, "fast")) o->quality = ALVIS_QUALITY_FAST;
        else if (!strcmp(v, "default")) o->quality = ALVIS_QUALITY_DEFAULT;
        else if (!strcmp(v, "high")) o->quality = ALVIS_QUALITY_HIGH;
        else return bad(v, "--quality wants fast, default or high");
        return 0;
    case OPT_VOXELIZER:
        if (!strcmp(v, "auto")) o->voxelizer = ALVIS_VOXELIZER_AUTO;
        else if (!strcmp(v, "fragment")) o->voxelizer = ALVIS_VOXELIZER_FRAGMENT;
        else if (!strcmp(v, "compute")) o->voxelizer = ALVIS_VOXELIZER_COMPUTE;
        else return bad(v, "--voxelizer wants auto, fragment or compute");
        return 0;
    case OPT_FIT:
        if (!strcmp(v, "contain")) o->fit = ALVIS_FIT_CONTAIN;
        else if (!strcmp(v, "cover")) o->fit = ALVIS_FIT_COVER;
        else if (!strcmp(v, "stretch")) o->fit = ALVIS_FIT_STRETCH;
        else return bad(v, "--fit wants contain, cover or stretch");
        return 0;
    case OPT_GPU_BUDGET: {
        char *e;
        o->gpu_budget_mb = strtod(v, &e);
        return e != v && !*e && o->gpu_budget_mb > 0 && o->gpu_budget_mb < 1e9 ? 0 : bad(v, "--gpu-budget wants MB > 0");
    }
    case OPT_TARGETS:
        o->targets = !strcmp(v, "auto") ? 0 : !strcmp(v, "float") ? 1 : !strcmp(v, "half") ? 2 : -1;
        return o->targets >= 0 ? 0 : bad(v, "--targets wants auto, float or half");
    default: return bad("render", "internal: unhandled option");
    }
}

/* A flag; returns 1 if id is one. */
static int set_flag(options *o, int id) {
    switch (id) {
    case OPT_NO_SHADOWS: o->no_shadows = 1; return 1;
    case OPT_NO_COARSE: o->no_coarse = 1; return 1;
    case OPT_NO_FILTER: o->no_filter = 1; return 1;
    case OPT_NO_NEAR: o->no_near = 1; return 1;
    case OPT_NO_SKIP: o->no_skip = 1; return 1;
    case OPT_NO_INCREMENTAL: o->no_incremental = 1; return 1;
    case OPT_NO_RATIO: o->ratio = -1; return 1;
    case OPT_RATIO: o->ratio = 1; return 1;
    case OPT_CENTROID: o->vpl_centroid = 1; return 1;
    case OPT_QUIET: o->quiet = 1; return 1;
    default: return 0;
    }
}

/* Returns 0 ok, -1 --help printed, else the exit status of a printed error. */
static int parse_args(int argc, char **argv, options *o) {
    memset(o, 0, sizeof *o);
    o->width = 640;
    o->height = 360;
    o->backend = "gles";
    o->quality = ALVIS_QUALITY_DEFAULT;
    o->light_size = 256;
    opterr = 0;
    optind = 0; /* a full re-initialisation of GNU getopt */
    int c;
    /* '-': operands come back in order as 1; ':': a missing value comes back as ':' */
    while ((c = getopt_long(argc, argv, "-:h", long_opts, NULL)) != -1) {
        const char *a = argv[optind - 1];
        if (c == 'h') {
            usage(stdout);
            return -1;
        } else if (c == 1) {
            if (optarg[0] == '-' && optarg[1]) return bad(optarg, "unknown option (alvis render --help)");
            if (o->scene) return bad(optarg, "unexpected argument");
            o->scene = optarg;
        } else if (c == ':') {
            return bad(a, "missing value");
        } else if (c == '?') {
            if (optopt && optopt < 256) return bad(a, "unknown option (alvis render --help)");
            return bad(a, optopt ? "takes no value" : "unknown option (alvis render --help)");
        } else if (c == OPT_STATS) {
            o->stats = 1;
            if (optarg) {
                if (!ends_with(optarg, ".json")) return bad(optarg, "--stats=FILE wants a .json file");
                o->stats_json = optarg;
            } else if (optind < argc && ends_with(argv[optind], ".json")) {
                o->stats_json = argv[optind++];
            }
        } else if (!set_flag(o, c)) {
            int rc = set_value(o, c, optarg);
            if (rc) return rc;
        }
    }
    if (!o->scene) return bad("render", "no SCENE given (alvis render --help)");
    if (!o->out) return bad(o->scene, "no --out FILE given");
    return 0;
}

/* ---- what one run holds ---- */

typedef struct frame_times {
    double light, voxelize, coarse, gbuffer, gather, filter, total, wall;
    int reused, voxelized, reselected, vis_cached, classified, gbuffer_reused, deferred;
    int refine_done, refine_steps;
    unsigned strata_skipped, triangles_voxelized;
} frame_times;

typedef struct job {
    options o;
    const char *ext;
    int pattern, is_video, is_image, cpu, kind;
    alvis_scene scene;
    alvis_scene_anim *anim; /* h-anim: the scene's animation, NULL if none */
    int scene_loaded;
    alvis_context *ctx;
    alvis_renderer *ren;
    alvis_render_params params;
    alvis_video_writer *writer;
    float *rgb;
    frame_times *times; /* with --stats: one per frame rendered */
    int64_t times_cap;
    double fps;
    int64_t a, b, done; /* output frames [a, b); b is the bound of a live source's run */
    int live_any;       /* a light input is a live source: the run may end when it ends */
    uint64_t fine_steps, coarse_skipped, evaluations, marches;
    double unocc, seconds;
    char err[512];
} job;

/* ---- signals: remove what this run created, exit 128 + signal ---- */

static alvis_video_writer *volatile sig_writer;
static char sig_tmp[2][PATH_MAX]; /* the single image's and the stats file's temporaries */

static void on_signal(int sig) {
    alvis_video_writer *w = sig_writer;
    if (w) alvis_video_writer_abort_signal_safe(w);
    for (int i = 0; i < 2; i++)
        if (sig_tmp[i][0]) unlink(sig_tmp[i]);
    _exit(128 + sig);
}

static void install_signals(void) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

/* Blocks (1) or unblocks (0) SIGINT/SIGTERM around steps the handler must not interrupt:
 * opening the writer (its temporary exists before sig_writer names it) and committing it. */
static void hold_signals(int hold) {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    sigprocmask(hold ? SIG_BLOCK : SIG_UNBLOCK, &s, NULL);
}

/* ---- output paths, checked before anything is rendered ---- */

static const char *ext_of(const char *path) {
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    return dot && (!slash || dot > slash) ? dot + 1 : "";
}

/* 0 if a file can be created at path (folder exists and is writable, the name is no folder and
 * not too long, with room for a temporary name next to it), else 2 with the problem printed. */
static int check_out_path(const char *path, const char *what) {
    char dir[PATH_MAX];
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    struct stat st;
    if (strlen(path) + 32 >= PATH_MAX) return bad(path, "path too long");
    if (!*base) return bad(path, "names a folder, not a file");
    if (strlen(base) + 24 > NAME_MAX) return bad(path, "file name too long");
    if (!slash) snprintf(dir, sizeof dir, ".");
    else snprintf(dir, sizeof dir, "%.*s", slash == path ? 1 : (int)(slash - path), path);
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) return bad(path, "output folder does not exist");
    if (access(dir, W_OK | X_OK) != 0) return bad(path, "output folder is not writable");
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        say("%s: %s is an existing folder", path, what);
        return 2;
    }
    return 0;
}

static int check_outputs(job *j) {
    options *o = &j->o;
    struct stat sb;
    size_t n = strlen(o->out);
    if (!n || o->out[n - 1] == '/' || (stat(o->out, &sb) == 0 && S_ISDIR(sb.st_mode)))
        return bad(o->out, "--out names a folder, not a file");
    j->ext = ext_of(o->out);
    j->pattern = alvis_frame_pattern_valid(o->out);
    j->is_video = !j->pattern && (!strcmp(j->ext, "mp4") || !strcmp(j->ext, "mkv") || !strcmp(j->ext, "webm"));
    j->is_image = !j->pattern && (!strcmp(j->ext, "pfm") || !strcmp(j->ext, "png"));
    if (!j->pattern && !j->is_video && !j->is_image)
        return bad(o->out, "unknown output type (want .pfm, .png, a %04d pattern, .mp4, .mkv or .webm)");
    if (j->pattern && strcmp(j->ext, "pfm") && strcmp(j->ext, "png"))
        return bad(o->out, "a frame pattern must end in .png or .pfm");
    if (j->is_video && (o->width % 2 || o->height % 2))
        return bad(o->out, "video output needs an even width and height");
    if (j->pattern) {
        char first[PATH_MAX], last[PATH_MAX];
        int64_t a = o->frames_given == 2 ? o->frames_a : o->start;
        int64_t b = o->frames_given == 2 ? o->frames_b : a + (o->frames_given ? o->frames_b : 1);
        if (alvis_frame_path(o->out, a, first, sizeof first) != ALVIS_OK ||
            alvis_frame_path(o->out, o->frames_given ? b - 1 : a + FRAMES_MAX, last, sizeof last) != ALVIS_OK)
            return bad(o->out, "path too long");
        int rc = check_out_path(first, "the first frame");
        if (rc || (rc = check_out_path(last, "a frame"))) return rc;
    } else {
        int rc = check_out_path(o->out, "--out");
        if (rc) return rc;
    }
    if (o->stats_json) {
        int rc = check_out_path(o->stats_json, "--stats");
        if (rc) return rc;
    }
    return 0;
}

/* ---- the device: context, size limits, memory ---- */

static long long phys_bytes(void) {
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? (long long)pages * page : 0;
}

static int check_size(job *j) {
    options *o = &j->o;
    if (!j->cpu) {
        GLint tex = 0, rb = 0, vp[2] = {0, 0};
        glGetIntegerv(GL_MAX_TEXTURE_SIZE, &tex);
        glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &rb);
        glGetIntegerv(GL_MAX_VIEWPORT_DIMS, vp);
        while (glGetError() != GL_NO_ERROR) {
        }
        struct { const char *name; GLint v; } lim[] = {
            {"GL_MAX_TEXTURE_SIZE", tex}, {"GL_MAX_RENDERBUFFER_SIZE", rb},
            {"GL_MAX_VIEWPORT_DIMS", vp[0] < vp[1] ? vp[0] : vp[1]}};
        for (int i = 0; i < 3; i++)
            if (lim[i].v > 0 && (o->width > lim[i].v || o->height > lim[i].v)) {
                say("--size %dx%d: larger than this device's %s of %d", o->width, o->height,
                    lim[i].name, (int)lim[i].v);
                return 2;
            }
    }
    long long per = BYTES_PER_PIXEL_CPU + (j->cpu ? 0 : BYTES_PER_PIXEL_GPU);
    long long need = (long long)o->width * o->height * per, have = phys_bytes();
    if (have > 0 && need > have / 2) {
        say("--size %dx%d: needs about %.1f GB (%lld bytes a pixel), more than half of this "
            "machine's %.1f GB", o->width, o->height, need / 1e9, per, have / 1e9);
        return 2;
    }
    return 0;
}

static int open_device(job *j) {
    options *o = &j->o;
    j->cpu = !strcmp(o->backend, "cpu");
    j->kind = j->cpu ? 0 : alvis_context_kind_parse(o->backend);
    if (!j->cpu && j->kind < 0) return bad(o->backend, "--backend wants gles, egl, device, osmesa or cpu");
    if (j->cpu && o->refine) return bad("--refine", "needs a gles backend (cpu renders every frame in full)");
    if (!j->cpu) {
        alvis_status st = alvis_context_create((alvis_context_kind)j->kind, &j->ctx, j->err, sizeof j->err);
        if (st != ALVIS_OK) {
            say("%s", j->err[0] ? j->err : alvis_status_message(st));
            return 1;
        }
    }
    return check_size(j);
}

/* ---- the scene and its light inputs ---- */

static int load_scene(job *j) {
    struct stat sb;
    const char *path = j->o.scene;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
        return bad(path, S_ISDIR(sb.st_mode) ? "is a folder, not a scene file"
                                             : "not a regular file (a scene is read from a file)");
    alvis_status st = alvis_scene_import_animated(path, &j->scene, &j->anim, j->err, sizeof j->err);
    if (st != ALVIS_OK) {
        say("%s", j->err[0] ? j->err : alvis_status_message(st));
        return st == ALVIS_E_NO_MEMORY ? 1 : 2;
    }
    j->scene_loaded = 1;
    if (!j->scene.has_camera) {
        alvis_camera_fit(j->scene.bounds_min, j->scene.bounds_max, &j->scene.camera);
        j->scene.has_camera = 1;
    }
    return 0;
}

/* Decoded light image size: the light's world aspect, longest side light_size. */
static void light_image_size(const alvis_light *l, int longest, int *w, int *h) {
    double ls = sqrt((double)l->edge_s[0] * l->edge_s[0] + (double)l->edge_s[1] * l->edge_s[1] +
                     (double)l->edge_s[2] * l->edge_s[2]);
    double lt = sqrt((double)l->edge_t[0] * l->edge_t[0] + (double)l->edge_t[1] * l->edge_t[1] +
                     (double)l->edge_t[2] * l->edge_t[2]);
    /* the image's horizontal axis is the uv u direction: s if uv_s is mostly along u */
    double us = fabs(l->uv_s[0]) + fabs(l->uv_t[0]) > 0 ? fabs(l->uv_s[0]) >= fabs(l->uv_t[0]) : 1;
    double wu = us ? ls : lt, hv = us ? lt : ls;
    if (!(wu > 0) || !(hv > 0)) wu = hv = 1;
    if (wu >= hv) {
        *w = longest;
        *h = (int)fmax(1.0, floor(longest * hv / wu + 0.5));
    } else {
        *h = longest;
        *w = (int)fmax(1.0, floor(longest * wu / hv + 0.5));
    }
}

static int find_light(const alvis_scene *s, const char *name) {
    int found = -1;
    if (!name) return s->light_count ? 0 : -1;
    for (uint32_t l = 0; l < s->light_count; l++) {
        const alvis_light *li = &s->lights[l];
        const alvis_mesh *m = li->mesh < s->mesh_count ? &s->meshes[li->mesh] : NULL;
        const alvis_material *mat = m && m->material >= 0 ? &s->materials[m->material] : NULL;
        if (!strcmp(li->name, name) || (m && !strcmp(m->name, name)) || (mat && !strcmp(mat->name, name)))
            found = (int)l;
    }
    return found;
}

/* Opens the light inputs; *video_frames: the longest file's frame count, *src_fps its rate. */
static int open_lights(job *j, int64_t *video_frames, double *src_fps) {
    options *o = &j->o;
    *video_frames = 1;
    *src_fps = 0.0;
    for (int i = 0; i < o->light_args; i++) {
        light_arg *la = &o->lights[i];
        la->light = find_light(&j->scene, la->name);
        if (la->light < 0) {
            say("%s: --light %s%s%s matches no light in the scene", o->scene,
                la->name ? la->name : "", la->name ? "=" : "", la->file);
            return 2;
        }
        alvis_status st = alvis_video_open(la->file, &la->video, j->err, sizeof j->err);
        if (st != ALVIS_OK) {
            say("%s", j->err[0] ? j->err : alvis_status_message(st));
            return st == ALVIS_E_NO_MEMORY ? 1 : 2;
        }
        alvis_video_get_info(la->video, &la->info);
        int lw, lh;
        light_image_size(&j->scene.lights[la->light], o->light_size, &lw, &lh);
        /* issue 19: a material's binding decodes at its whole texture's aspect (a wall) */
        alvis_light_bind_size(&j->scene, la->name, la->light, o->light_size, &lw, &lh);
        la->image.width = lw;
        la->image.height = lh;
        la->image.rgb = malloc((size_t)lw * (size_t)lh * 3 * sizeof(float));
        if (!la->image.rgb) {
            say("%s: out of memory for a %dx%d light image", la->file, lw, lh);
            return 1;
        }
        if (la->info.live) j->live_any = 1;
        if (i == 0 || la->info.frame_count > *video_frames) {
            if (!la->info.live) *video_frames = la->info.frame_count;
            if (!(o->fps > 0)) j->fps = la->info.fps;
        }
        if (i == 0) *src_fps = la->info.fps;
    }
    if (!(j->fps > 0)) j->fps = 24.0;
    return 0;
}

/* Output frames [a, b): --frames, else the whole video at the output rate (a live source: up
 * to FRAMES_MAX, ending with the source), else one. */
static int frame_range(job *j, int64_t video_frames, double src_fps) {
    options *o = &j->o;
    if (o->frames_given == 2) {
        j->a = o->frames_a;
        j->b = o->frames_b;
    } else if (o->frames_given == 1) {
        j->a = o->start;
        j->b = o->start + o->frames_b;
    } else if (j->is_image || (!o->light_args && !j->anim)) {
        j->a = o->start;
        j->b = j->a + 1;
    } else if (j->live_any) {
        j->a = o->start;
        j->b = j->a + FRAMES_MAX;
    } else {
        j->a = o->start;
        int64_t n = o->light_args
                        ? (int64_t)floor(video_frames / (src_fps > 0 ? src_fps : j->fps) * j->fps + 1e-6)
                        : 1;
        /* h-anim: an animation plays once through (frame n would show its first pose again) */
        if (j->anim) {
            int64_t na = (int64_t)floor(alvis_scene_anim_duration(j->anim) * j->fps + 0.5);
            if (n < na) n = na;
        }
        if (n < 1) n = 1;
        if (n > FRAMES_MAX) {
            say("%s: %lld output frames: more than %d (give --frames)", o->lights[0].file, (long long)n, FRAMES_MAX);
            return 2;
        }
        j->b = j->a + n;
    }
    if (j->is_image && j->b - j->a != 1)
        return bad(j->o.out, "a single image output takes one frame (use a %04d pattern or a video)");
    return 0;
}

/* ---- renderer and output ---- */

static void log_cb(void *user, const char *line) {
    (void)user;
    if (getenv("ALVIS_VERBOSE")) fprintf(stderr, "%s\n", line);
}

static int gl_failure(job *j, alvis_status st) {
    /* a failed create hands back no renderer: the thread's last error says why */
    const char *m = alvis_renderer_last_error(j->ren);
    say("%s", m && m[0] ? m : alvis_status_message(st));
    return st == ALVIS_E_LIMIT || st == ALVIS_E_ARGUMENT ? 2 : 1;
}

static int create_renderer(job *j) {
    options *o = &j->o;
    alvis_renderer_desc desc;
    memset(&desc, 0, sizeof desc);
    desc.quality = o->quality;
    desc.vpls = o->vpls;
    desc.tile_w = o->tile_w;
    desc.tile_h = o->tile_h;
    desc.voxel_res = o->voxels;
    desc.coarse_factor = o->coarse;
    desc.voxelizer = o->voxelizer;
    desc.refine_steps = o->refine;
    desc.flags = (o->no_shadows ? ALVIS_FLAG_NO_SHADOWS : 0) | (o->no_coarse ? ALVIS_FLAG_NO_COARSE : 0) |
                 (o->no_filter ? ALVIS_FLAG_NO_FILTER : 0) | (o->no_near ? ALVIS_FLAG_NO_NEAR_FIELD : 0) |
                 (o->no_skip ? ALVIS_FLAG_NO_SKIP : 0) |
                 (o->no_incremental ? ALVIS_FLAG_NO_INCREMENTAL : 0) | (o->ratio < 0 ? ALVIS_FLAG_NO_RATIO : 0) |
                 (o->ratio > 0 ? ALVIS_FLAG_RATIO : 0) | (o->vpl_centroid ? ALVIS_FLAG_VPL_CENTROID : 0) |
                 (o->stats ? ALVIS_FLAG_PROFILE : 0);
    desc.log = log_cb;
    desc.gpu_budget = (uint64_t)(o->gpu_budget_mb * 1e6);
    desc.targets = (alvis_targets)o->targets;
    j->rgb = malloc((size_t)o->width * (size_t)o->height * 3 * sizeof(float));
    if (!j->rgb) {
        say("%s: out of memory for a %dx%d frame", o->out, o->width, o->height);
        return 1;
    }
    if (j->cpu) {
        alvis_desc_params(&desc, o->width, o->height, &j->params);
        return 0;
    }
    alvis_status st = alvis_renderer_create(&desc, &j->ren);
    if (st != ALVIS_OK) return gl_failure(j, st);
    st = alvis_renderer_set_scene(j->ren, &j->scene);
    if (st != ALVIS_OK) {
        say("%s: %s", o->scene, alvis_renderer_last_error(j->ren));
        return st == ALVIS_E_LIMIT ? 2 : 1;
    }
    st = alvis_renderer_set_camera(j->ren, &j->scene.camera);
    if (st != ALVIS_OK) {
        say("%s: %s", o->scene, alvis_renderer_last_error(j->ren));
        return 2;
    }
    return 0;
}

/* Every output but a single image goes through the writer: a video to a temporary file, a
 * frame sequence to a hidden staging folder, both put in place by close only. */
static int open_output(job *j) {
    options *o = &j->o;
    if (j->is_image) {
        snprintf(sig_tmp[0], sizeof sig_tmp[0], "%s.tmp%ld", o->out, (long)getpid());
        return 0;
    }
    alvis_video_writer_desc wd;
    memset(&wd, 0, sizeof wd);
    wd.first_index = (int)j->a;
    hold_signals(1);
    alvis_status st = alvis_video_writer_open(o->out, o->width, o->height, j->fps, &wd, &j->writer,
                                              j->err, sizeof j->err);
    sig_writer = j->writer;
    hold_signals(0);
    if (st != ALVIS_OK) {
        say("%s", j->err);
        return st == ALVIS_E_NO_MEMORY || st == ALVIS_E_IO ? 1 : 2;
    }
    return 0;
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* Progress goes to a terminal only: a file or pipe on stderr gets the errors alone. */
static void progress(const job *j, double t0) {
    if (j->o.quiet || !isatty(2)) return;
    int64_t done = j->done, total = j->b - j->a;
    double el = now_s() - t0, fps = el > 0 ? (double)done / el : 0.0;
    if (j->live_any && !j->o.frames_given) {
        fprintf(stderr, "\r%lld frames  %.2f fps ", (long long)done, fps);
    } else {
        int bar = total ? (int)(30 * done / total) : 30;
        double eta = fps > 0 ? (double)(total - done) / fps : 0.0;
        fprintf(stderr, "\r[%.*s%*s] %lld/%lld  %.2f fps  ETA %.0f s ", bar,
                "##############################", 30 - bar, "", (long long)done,
                (long long)total, fps, eta);
    }
    progress_shown = 1;
}

/* Reads each light's frame for output frame k. Returns 0, -1 when a live source ended before
 * frame k and no --frames bound was given (the run ends there), else an exit status. */
static int update_lights(job *j, int64_t k) {
    options *o = &j->o;
    for (int i = 0; i < o->light_args; i++) {
        light_arg *la = &o->lights[i];
        int64_t src = la->info.live ? alvis_video_source_frame(k, j->fps, la->info.fps, INT64_MAX, 0)
                                    : alvis_video_source_frame(k, j->fps, la->info.fps, la->info.frame_count, 1);
        if (src != alvis_video_last_index(la->video) || k == j->a) {
            alvis_status st = alvis_video_read(la->video, src, la->image.width, la->image.height,
                                               o->fit, la->image.rgb, j->err, sizeof j->err);
            if (st == ALVIS_E_NOT_FOUND && la->info.live && !o->frames_given && k > j->a) return -1;
            if (st != ALVIS_OK) {
                say("%s", j->err);
                return st == ALVIS_E_NO_MEMORY ? 1 : 2;
            }
            /* issue 19: every light of a named material, else light la->light (and the CPU
             * path's scene lights point at the image) */
            st = alvis_light_bind_frame(j->ren, &j->scene, la->name, la->light, &la->image);
            if (st != ALVIS_OK) return gl_failure(j, st);
        }
    }
    return 0;
}

static void record_stats(frame_times *ft, const alvis_frame_stats *fs) {
    ft->light = fs->ms_light;
    ft->voxelize = fs->ms_voxelize;
    ft->coarse = fs->ms_coarse;
    ft->gbuffer = fs->ms_gbuffer;
    ft->gather = fs->ms_gather;
    ft->filter = fs->ms_filter;
    ft->total = fs->ms_total;
    ft->reused = fs->frame_reused;
    ft->voxelized = fs->voxelized;
    ft->reselected = fs->vpls_reselected;
    ft->vis_cached = fs->vis_cached;
    ft->classified = fs->classified;
    ft->gbuffer_reused = fs->gbuffer_reused;
    ft->deferred = fs->classify_deferred;
    ft->refine_done = fs->refine_done;
    ft->triangles_voxelized = fs->triangles_voxelized;
    ft->refine_steps = fs->refine_steps;
    ft->strata_skipped = fs->strata_skipped;
}

/* Renders into j->rgb; ft (may be NULL) gets the frame's stats. */
static int render_frame(job *j, frame_times *ft) {
    options *o = &j->o;
    alvis_status st;
    if (j->cpu) {
        alvis_render_stats rs;
        memset(&rs, 0, sizeof rs);
        j->params.width = o->width;
        j->params.height = o->height;
        st = alvis_cpu_render_mt(&j->scene, &j->params, o->threads, j->rgb, &rs, j->err, sizeof j->err);
        if (st != ALVIS_OK) {
            say("%s: %s", o->scene, j->err[0] ? j->err : alvis_status_message(st));
            return 1;
        }
        j->fine_steps += rs.fine_steps;
        j->marches += rs.marches;
        j->coarse_skipped += rs.coarse_skipped;
        j->evaluations += rs.vpl_evaluations;
        return 0;
    }
    alvis_frame_stats fs;
    st = alvis_renderer_render(j->ren, 0, 0, 0, o->width, o->height, ft ? &fs : NULL);
    if (st == ALVIS_OK) st = alvis_renderer_read_linear(j->ren, j->rgb, (size_t)o->width * (size_t)o->height * 3);
    if (st != ALVIS_OK) return gl_failure(j, st);
    if (ft) {
        record_stats(ft, &fs);
        j->unocc = fs.coarse_unoccluded_fraction;
    }
    return 0;
}

static int write_frame(job *j) {
    options *o = &j->o;
    alvis_status st = j->writer ? alvis_video_writer_write(j->writer, j->rgb, j->err, sizeof j->err)
                                : alvis_image_write(o->out, j->rgb, o->width, o->height, j->err, sizeof j->err);
    if (st != ALVIS_OK) {
        say("%s", j->err);
        return st == ALVIS_E_ARGUMENT ? 2 : 1;
    }
    return 0;
}

/* The stats row of the next frame (grown as frames come: a live run's count is not known). */
static frame_times *next_times(job *j) {
    if (!j->o.stats) return NULL;
    if (j->done == j->times_cap) {
        int64_t cap = j->times_cap ? j->times_cap * 2 : 256;
        frame_times *n = realloc(j->times, (size_t)cap * sizeof *n);
        if (!n) return NULL;
        j->times = n;
        j->times_cap = cap;
    }
    memset(&j->times[j->done], 0, sizeof j->times[j->done]);
    return &j->times[j->done];
}

static void print_stats(const job *j);
static int write_stats_json(const job *j);

static int render_all(job *j) {
    double t0 = now_s();
    for (int64_t k = j->a; k < j->b; k++) {
        double tw = now_s();
        /* h-anim: output frame k shows animation time k / fps (looped), as the video does */
        alvis_status ast = alvis_scene_animate(&j->scene, j->anim, (double)k / j->fps, j->ren, j->err,
                                               sizeof j->err);
        if (ast != ALVIS_OK) {
            say("%s", j->err);
            return ast == ALVIS_E_NO_MEMORY || ast == ALVIS_E_GL ? 1 : 2;
        }
        int rc = update_lights(j, k);
        if (rc < 0) break; /* a live source ended */
        if (rc) return rc;
        frame_times *ft = next_times(j);
        if (j->o.stats && !ft) {
            say("%s: out of memory for the stats of %lld frames", j->o.out, (long long)j->done + 1);
            return 1;
        }
        if ((rc = render_frame(j, ft)) || (rc = write_frame(j))) return rc;
        if (ft) ft->wall = (now_s() - tw) * 1e3;
        j->done++;
        progress(j, t0);
    }
    if (progress_shown) {
        fputc('\n', stderr);
        progress_shown = 0;
    }
    j->seconds = now_s() - t0;
    return 0;
}

/* Stats, then the output put in place (a stats file that cannot be written leaves no output;
 * an output that cannot be put in place leaves no stats file). */
static int finish(job *j) {
    int rc = 0;
    if (j->o.stats) print_stats(j);
    if (j->o.stats_json && (rc = write_stats_json(j))) return rc;
    if (j->writer) {
        hold_signals(1);
        alvis_status st = alvis_video_writer_close(j->writer, j->err, sizeof j->err);
        j->writer = sig_writer = NULL;
        hold_signals(0);
        if (st != ALVIS_OK) {
            say("%s", j->err);
            if (j->o.stats_json) remove(j->o.stats_json);
            return 1;
        }
    }
    double el = j->seconds;
    if (!j->o.quiet)
        fprintf(stderr, "alvis render: wrote %s (%lld frame%s, %dx%d, %.2f s, %.2f fps)\n", j->o.out,
                (long long)j->done, j->done == 1 ? "" : "s", j->o.width, j->o.height, el,
                el > 0 ? (double)j->done / el : 0.0);
    return rc;
}

/* ---- --stats ---- */

/* frames below full quality (progressive refinement not done) */
static int refining_of(const frame_times *t, int n) {
    int c = 0;
    for (int i = 0; i < n; i++) c += t[i].refine_done < t[i].refine_steps;
    return c;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median_of(const frame_times *t, int n, size_t off) {
    double *v = malloc((size_t)(n ? n : 1) * sizeof(double));
    if (!v || n == 0) {
        free(v);
        return 0.0;
    }
    for (int i = 0; i < n; i++) v[i] = *(const double *)((const char *)&t[i] + off);
    qsort(v, (size_t)n, sizeof(double), cmp_double);
    double m = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    free(v);
    return m;
}

static int count_of(const frame_times *t, int n, size_t off) {
    int c = 0;
    for (int i = 0; i < n; i++) c += *(const int *)((const char *)&t[i] + off) != 0;
    return c;
}

static void print_stats(const job *j) {
    const frame_times *t = j->times;
    int n = (int)j->done;
    if (j->cpu) {
        fprintf(stderr, "stats: backend=cpu frame_ms=%.2f vpl_evaluations=%llu fine_steps=%llu "
                        "coarse_skipped=%llu marches=%llu steps_per_march=%.2f\n",
                median_of(t, n, offsetof(frame_times, wall)), (unsigned long long)j->evaluations,
                (unsigned long long)j->fine_steps, (unsigned long long)j->coarse_skipped,
                (unsigned long long)j->marches,
                j->marches ? (double)j->fine_steps / (double)j->marches : 0.0);
        return;
    }
    fprintf(stderr,
            "stats: backend=%s median_ms light=%.2f voxelize=%.2f coarse=%.2f gbuffer=%.2f "
            "gather=%.2f filter=%.2f total=%.2f wall=%.2f coarse_unoccluded=%.3f "
            "gpu_bytes=%llu\nstats: frames=%d reused=%d voxelized=%d classified=%d "
            "vpls_reselected=%d vis_cached=%d gbuffer_reused=%d classify_deferred=%d "
            "refining=%d\n",
            j->o.backend, median_of(t, n, offsetof(frame_times, light)),
            median_of(t, n, offsetof(frame_times, voxelize)),
            median_of(t, n, offsetof(frame_times, coarse)),
            median_of(t, n, offsetof(frame_times, gbuffer)),
            median_of(t, n, offsetof(frame_times, gather)),
            median_of(t, n, offsetof(frame_times, filter)),
            median_of(t, n, offsetof(frame_times, total)),
            median_of(t, n, offsetof(frame_times, wall)), j->unocc,
            (unsigned long long)alvis_renderer_gpu_bytes(j->ren), n,
            count_of(t, n, offsetof(frame_times, reused)),
            count_of(t, n, offsetof(frame_times, voxelized)),
            count_of(t, n, offsetof(frame_times, classified)),
            count_of(t, n, offsetof(frame_times, reselected)),
            count_of(t, n, offsetof(frame_times, vis_cached)),
            count_of(t, n, offsetof(frame_times, gbuffer_reused)),
            count_of(t, n, offsetof(frame_times, deferred)), refining_of(t, n));
}

static int write_stats_json(const job *j) {
    const char *path = j->o.stats_json;
    const frame_times *t = j->times;
    int n = (int)j->done;
    snprintf(sig_tmp[1], sizeof sig_tmp[1], "%s.part", path);
    FILE *f = fopen(sig_tmp[1], "w");
    if (!f) {
        sig_tmp[1][0] = 0;
        say("%s: cannot write: %s", path, strerror(errno));
        return 1;
    }
    fprintf(f, "{\"backend\": \"%s\", \"width\": %d, \"height\": %d, \"frames\": [\n",
            j->o.backend, j->o.width, j->o.height);
    for (int i = 0; i < n; i++)
        fprintf(f,
                "  {\"frame\": %lld, \"wall_ms\": %.3f, \"light_ms\": %.3f, \"voxelize_ms\": %.3f, "
                "\"coarse_ms\": %.3f, \"gbuffer_ms\": %.3f, \"gather_ms\": %.3f, "
                "\"filter_ms\": %.3f, \"total_ms\": %.3f, \"reused\": %d, \"voxelized\": %d, "
                "\"classified\": %d, \"classify_deferred\": %d, \"vpls_reselected\": %d, "
                "\"strata_skipped\": %u, \"vis_cached\": %d, \"gbuffer_reused\": %d, "
                "\"refine_done\": %d, \"refine_steps\": %d, \"triangles_voxelized\": %u}%s\n",
                (long long)(j->a + i), t[i].wall, t[i].light, t[i].voxelize, t[i].coarse,
                t[i].gbuffer, t[i].gather, t[i].filter, t[i].total, t[i].reused, t[i].voxelized,
                t[i].classified, t[i].deferred, t[i].reselected, t[i].strata_skipped,
                t[i].vis_cached, t[i].gbuffer_reused, t[i].refine_done, t[i].refine_steps,
                t[i].triangles_voxelized, i + 1 < n ? "," : "");
    fprintf(f, "]}\n");
    int ok = fclose(f) == 0;
    if (!ok || rename(sig_tmp[1], path) != 0) {
        int e = errno;
        remove(sig_tmp[1]);
        sig_tmp[1][0] = 0;
        say("%s: cannot write: %s", path, strerror(e));
        return 1;
    }
    sig_tmp[1][0] = 0;
    return 0;
}

/* ---- the command ---- */

static void job_free(job *j) {
    options *o = &j->o;
    if (j->writer) {
        sig_writer = NULL;
        alvis_video_writer_abort(j->writer);
    }
    for (int i = 0; i < o->light_args; i++) {
        alvis_video_close(o->lights[i].video);
        free(o->lights[i].image.rgb);
    }
    if (j->scene_loaded) {
        for (uint32_t l = 0; l < j->scene.light_count; l++) j->scene.lights[l].image = NULL;
        alvis_scene_free(&j->scene);
    }
    alvis_scene_anim_free(j->anim);
    alvis_renderer_destroy(j->ren);
    alvis_context_destroy(j->ctx);
    free(j->rgb);
    free(j->times);
}

int alvis_cmd_render(int argc, char **argv) {
    job *j = calloc(1, sizeof *j);
    if (!j) {
        say("out of memory");
        return 1;
    }
    int rc = parse_args(argc, argv, &j->o);
    if (rc) {
        free(j);
        return rc < 0 ? 0 : rc;
    }
    install_signals();
    int64_t video_frames;
    double src_fps;
    j->fps = j->o.fps;
    if (!(rc = check_outputs(j)) && !(rc = open_device(j)) && !(rc = load_scene(j)) &&
        !(rc = open_lights(j, &video_frames, &src_fps)) && !(rc = frame_range(j, video_frames, src_fps)) &&
        !(rc = create_renderer(j)) && !(rc = open_output(j))) {
        /* the context line: on a terminal, or with --stats (the run's diagnostics name the driver) */
        if (!j->o.quiet && j->ctx && (isatty(2) || j->o.stats)) say("%s", alvis_context_describe(j->ctx));
        rc = render_all(j);
        if (!rc) rc = finish(j);
    }
    sig_tmp[0][0] = 0;
    job_free(j);
    free(j);
    return rc;
}
