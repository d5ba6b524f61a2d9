/* alvis render: the options (getopt_long: --opt VALUE and --opt=VALUE), their ranges and
 * --help. Nothing is opened here: a bad option costs nothing. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd_render_internal.h"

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
            "  --vpls N           VPL budget shared by all lights (preset: 128/128/224)\n"
            "  --interleave NxM   interleave tile; 1x1 = no interleave (preset: 4x4)\n"
            "  --voxels N         voxel grid resolution along the longest axis (preset 64/512/512)\n"
            "  --coarse N         fine voxels per coarse cell: 2, 4, 8 (preset: 4); the cpu\n"
            "                     backend classifies only when given (every frame anew)\n"
            "  --no-shadows       visibility off (unshadowed)\n"
            "  --no-coarse        no coarse visibility classes (fine march everywhere)\n"
            "  --no-filter        no geometry-aware filter\n"
            "  --no-near-field    point-VPL term everywhere\n"
            "  --no-inset         voxelize closed meshes at their surface (default: half a\n"
            "                     voxel inside it, so shadows are not too big)\n"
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
            "  --multires L       multiresolution gather over L levels (1..4; default 0 off)\n"
            "  --multires-debug   show each pixel's multires level as grey (L+1)/(levels+1)\n"
            "  --stats [F.json]   per-pass times and counts on stderr; F.json: per frame\n"
            "  --no-skip          recompute everything every frame\n"
            "  --no-incremental   march every pair again when meshes moved (still camera)\n"
            "  --gpu-budget MB    most GPU memory (MB = 1e6 bytes); over it caches are dropped,\n"
            "                     then the voxel grid lowered (--stats: what was dropped)\n"
            "  --targets T        auto | float (RGBA32F) | half (RGBA16F) render targets\n"
            "  --quiet            no progress output (progress is shown on a terminal only)\n",
            FRAMES_MAX);
    return f == stdout ? 0 : 2;
}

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
    OPT_GPU_BUDGET, OPT_TARGETS, OPT_NO_INCREMENTAL, OPT_MULTIRES, OPT_MULTIRES_DEBUG,
    OPT_NO_INSET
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
    {"no-inset", no_argument, NULL, OPT_NO_INSET},
    {"no-skip", no_argument, NULL, OPT_NO_SKIP},
    {"no-incremental", no_argument, NULL, OPT_NO_INCREMENTAL},
    {"no-ratio", no_argument, NULL, OPT_NO_RATIO},
    {"ratio", no_argument, NULL, OPT_RATIO},
    {"vpl-centroid", no_argument, NULL, OPT_CENTROID},
    {"refine", required_argument, NULL, OPT_REFINE},
    {"quiet", no_argument, NULL, OPT_QUIET},
    {"gpu-budget", required_argument, NULL, OPT_GPU_BUDGET},
    {"targets", required_argument, NULL, OPT_TARGETS},
    {"multires", required_argument, NULL, OPT_MULTIRES},
    {"multires-debug", no_argument, NULL, OPT_MULTIRES_DEBUG},
    {NULL, 0, NULL, 0},
};

static int ends_with(const char *s, const char *suffix) {
    size_t n = strlen(s), k = strlen(suffix);
    return n > k && !strcmp(s + n - k, suffix);
}

static int parse_light(options *o, const char *v) {
    if (o->light_args >= MAX_LIGHT_ARGS) return alvis__render_bad(v, "too many --light options");
    light_arg *la = &o->lights[o->light_args++];
    const char *eq = strchr(v, '=');
    if (eq && eq != v) {
        size_t n = (size_t)(eq - v);
        if (n >= ALVIS_NAME_MAX) return alvis__render_bad(v, "light name too long");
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
            return alvis__render_bad(v, "--frames A:B wants 0 <= A < B");
        if ((int64_t)y - x > FRAMES_MAX) return alvis__render_bad(v, "--frames: more than 16777216 frames");
        o->frames_a = x;
        o->frames_b = y;
        o->frames_given = 2;
    } else {
        if (!parse_int(v, 1, INT_MAX, &x)) return alvis__render_bad(v, "--frames wants N >= 1 or A:B");
        if (x > FRAMES_MAX) return alvis__render_bad(v, "--frames: more than 16777216 frames");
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
        return parse_pair(v, 'x', 1, 16384, &o->width, &o->height) ? 0 : alvis__render_bad(v, "--size wants WxH with 1 <= W, H <= 16384");
    case OPT_VPLS: return parse_int(v, 1, 65536, &o->vpls) ? 0 : alvis__render_bad(v, "--vpls wants 1..65536");
    case OPT_INTERLEAVE:
        return parse_pair(v, 'x', 1, ALVIS_TILE_MAX, &o->tile_w, &o->tile_h) ? 0 : alvis__render_bad(v, "--interleave wants NxM with 1 <= N, M <= 8");
    case OPT_VOXELS:
        return parse_int(v, ALVIS_VOXEL_RES_MIN, ALVIS_VOXEL_RES_MAX, &o->voxels) ? 0 : alvis__render_bad(v, "--voxels wants 32..512");
    case OPT_COARSE:
        return parse_int(v, 2, 8, &o->coarse) && (o->coarse == 2 || o->coarse == 4 || o->coarse == 8) ? 0 : alvis__render_bad(v, "--coarse wants 2, 4 or 8");
    case OPT_MULTIRES:
        return parse_int(v, 0, ALVIS_MULTIRES_LEVELS_MAX, &o->multires) ? 0 : alvis__render_bad(v, "--multires wants 0..4");
    case OPT_THREADS: return parse_int(v, 1, 256, &o->threads) ? 0 : alvis__render_bad(v, "--threads wants 1..256");
    case OPT_LIGHT_SIZE: return parse_int(v, 1, 4096, &o->light_size) ? 0 : alvis__render_bad(v, "--light-size wants 1..4096");
    case OPT_REFINE: return parse_int(v, 2, 32, &o->refine) ? 0 : alvis__render_bad(v, "--refine wants 2..32");
    case OPT_START:
        if (!parse_int(v, 0, INT_MAX, &s)) return alvis__render_bad(v, "--start wants a frame index >= 0");
        o->start = s;
        return 0;
    case OPT_FPS: {
        char *end;
        o->fps = strtod(v, &end);
        return end != v && !*end && o->fps > 0.0 && o->fps <= 1000.0 ? 0 : alvis__render_bad(v, "--fps wants a rate in (0, 1000]");
    }
    case OPT_QUALITY:
        if (!strcmp(v, "fast")) o->quality = ALVIS_QUALITY_FAST;
        else if (!strcmp(v, "default")) o->quality = ALVIS_QUALITY_DEFAULT;
        else if (!strcmp(v, "high")) o->quality = ALVIS_QUALITY_HIGH;
        else return alvis__render_bad(v, "--quality wants fast, default or high");
        return 0;
    case OPT_VOXELIZER:
        if (!strcmp(v, "auto")) o->voxelizer = ALVIS_VOXELIZER_AUTO;
        else if (!strcmp(v, "fragment")) o->voxelizer = ALVIS_VOXELIZER_FRAGMENT;
        else if (!strcmp(v, "compute")) o->voxelizer = ALVIS_VOXELIZER_COMPUTE;
        else return alvis__render_bad(v, "--voxelizer wants auto, fragment or compute");
        return 0;
    case OPT_FIT:
        if (!strcmp(v, "contain")) o->fit = ALVIS_FIT_CONTAIN;
        else if (!strcmp(v, "cover")) o->fit = ALVIS_FIT_COVER;
        else if (!strcmp(v, "stretch")) o->fit = ALVIS_FIT_STRETCH;
        else return alvis__render_bad(v, "--fit wants contain, cover or stretch");
        return 0;
    case OPT_GPU_BUDGET: {
        char *e;
        o->gpu_budget_mb = strtod(v, &e);
        return e != v && !*e && o->gpu_budget_mb > 0 && o->gpu_budget_mb < 1e9 ? 0 : alvis__render_bad(v, "--gpu-budget wants MB > 0");
    }
    case OPT_TARGETS:
        o->targets = !strcmp(v, "auto") ? 0 : !strcmp(v, "float") ? 1 : !strcmp(v, "half") ? 2 : -1;
        return o->targets >= 0 ? 0 : alvis__render_bad(v, "--targets wants auto, float or half");
    default: return alvis__render_bad("render", "internal: unhandled option");
    }
}

/* A flag; returns 1 if id is one. */
static int set_flag(options *o, int id) {
    switch (id) {
    case OPT_NO_SHADOWS: o->no_shadows = 1; return 1;
    case OPT_NO_COARSE: o->no_coarse = 1; return 1;
    case OPT_NO_FILTER: o->no_filter = 1; return 1;
    case OPT_NO_NEAR: o->no_near = 1; return 1;
    case OPT_NO_INSET: o->no_inset = 1; return 1;
    case OPT_NO_SKIP: o->no_skip = 1; return 1;
    case OPT_NO_INCREMENTAL: o->no_incremental = 1; return 1;
    case OPT_NO_RATIO: o->ratio = -1; return 1;
    case OPT_RATIO: o->ratio = 1; return 1;
    case OPT_CENTROID: o->vpl_centroid = 1; return 1;
    case OPT_QUIET: o->quiet = 1; return 1;
    case OPT_MULTIRES_DEBUG: o->multires_debug = 1; return 1;
    default: return 0;
    }
}

/* Returns 0 ok, -1 --help printed, else the exit status of a printed error. */
int alvis__render_parse_args(int argc, char **argv, options *o) {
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
            if (optarg[0] == '-' && optarg[1]) return alvis__render_bad(optarg, "unknown option (alvis render --help)");
            if (o->scene) return alvis__render_bad(optarg, "unexpected argument");
            o->scene = optarg;
        } else if (c == ':') {
            return alvis__render_bad(a, "missing value");
        } else if (c == '?') {
            if (optopt && optopt < 256) return alvis__render_bad(a, "unknown option (alvis render --help)");
            return alvis__render_bad(a, optopt ? "takes no value" : "unknown option (alvis render --help)");
        } else if (c == OPT_STATS) {
            o->stats = 1;
            if (optarg) {
                if (!ends_with(optarg, ".json")) return alvis__render_bad(optarg, "--stats=FILE wants a .json file");
                o->stats_json = optarg;
            } else if (optind < argc && ends_with(argv[optind], ".json")) {
                o->stats_json = argv[optind++];
            }
        } else if (!set_flag(o, c)) {
            int rc = set_value(o, c, optarg);
            if (rc) return rc;
        }
    }
    if (!o->scene) return alvis__render_bad("render", "no SCENE given (alvis render --help)");
    if (!o->out) return alvis__render_bad(o->scene, "no --out FILE given");
    return 0;
}
