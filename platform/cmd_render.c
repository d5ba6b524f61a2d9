/* alvis render: the scene (and its light's video) through the GLES renderer (EGL or OSMesa)
 * or the core CPU renderer, to PFM/PNG, a numbered frame sequence or a video. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "alvis.h"
#include "alvis_cmd.h"
#include "alvis_context.h"
#include "alvis_cpu.h"
#include "alvis_io.h"
#include "alvis_light_bind.h"
#include "alvis_video.h"

#define MAX_LIGHT_ARGS 8

typedef struct light_arg {
    const char *name; /* NULL: the first light */
    const char *file;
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
    int no_shadows, no_coarse, no_filter, no_near, stats, quiet, no_skip, vpl_centroid, ratio /* 1 --ratio, -1 --no-ratio */;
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
            "  SCENE              glTF (.gltf/.glb) or OBJ scene\n"
            "  --out FILE         .pfm (linear) or .png (sRGB) image; frames/%%04d.png|.pfm for\n"
            "                     a numbered sequence; .mp4/.mkv/.webm for a video\n"
            "  --size WxH         output size (default 640x360)\n"
            "  --backend B        gles (EGL, default), device, osmesa, cpu\n"
            "  --quality Q        fast | default | high (default: default)\n"
            "  --vpls N           VPL budget per light (preset: 128/256/512)\n"
            "  --interleave NxM   interleave tile; 1x1 = no interleave (preset: 4x4)\n"
            "  --voxels N         voxel grid resolution along the longest axis (preset 64/128/384)\n"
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
            "  --light FILE       video or image on the (first) light; NAME=FILE by light name;\n"
            "                     repeatable\n"
            "  --fit F            contain (default: black bars) | cover | stretch\n"
            "  --light-size N     longest side of the light image decoded per frame (default 256)\n"
            "  --fps F            output frame rate (default: the video's, else 24)\n"
            "  --start N          first output frame (default 0)\n"
            "  --frames N|A:B     N frames from --start, or output frames A..B-1 (default: the\n"
            "                     whole video, or 1)\n"
            "  --threads N        cpu backend threads (default: all cores)\n"
            "  --stats [F.json]   per-pass times and counts on stderr; F.json: per frame\n"
            "  --no-skip          recompute everything every frame\n"
            "  --quiet            no progress output\n");
    return f == stdout ? 0 : 2;
}

static int bad(const char *what, const char *problem) {
    fprintf(stderr, "alvis render: %s: %s\n", what, problem);
    return 2;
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

static int parse_args(int argc, char **argv, options *o) {
    memset(o, 0, sizeof *o);
    o->width = 640;
    o->height = 360;
    o->backend = "gles";
    o->quality = ALVIS_QUALITY_DEFAULT;
    o->light_size = 256;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
#define NEED() if (!v) return bad(a, "missing value"); i++
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return -1; }
        else if (!strcmp(a, "--out")) { NEED(); o->out = v; }
        else if (!strcmp(a, "--size")) {
            NEED();
            if (!parse_pair(v, 'x', 1, 16384, &o->width, &o->height))
                return bad(v, "--size wants WxH with 1 <= W, H <= 16384");
        } else if (!strcmp(a, "--backend")) { NEED(); o->backend = v; }
        else if (!strcmp(a, "--quality")) {
            NEED();
            if (!strcmp(v, "fast")) o->quality = ALVIS_QUALITY_FAST;
            else if (!strcmp(v, "default")) o->quality = ALVIS_QUALITY_DEFAULT;
            else if (!strcmp(v, "high")) o->quality = ALVIS_QUALITY_HIGH;
            else return bad(v, "--quality wants fast, default or high");
        } else if (!strcmp(a, "--vpls")) {
            NEED();
            if (!parse_int(v, 1, 65536, &o->vpls)) return bad(v, "--vpls wants 1..65536");
        } else if (!strcmp(a, "--interleave")) {
            NEED();
            if (!parse_pair(v, 'x', 1, ALVIS_TILE_MAX, &o->tile_w, &o->tile_h))
                return bad(v, "--interleave wants NxM with 1 <= N, M <= 8");
        } else if (!strcmp(a, "--voxels")) {
            NEED();
            if (!parse_int(v, ALVIS_VOXEL_RES_MIN, ALVIS_VOXEL_RES_MAX, &o->voxels))
                return bad(v, "--voxels wants 32..512");
        } else if (!strcmp(a, "--coarse")) {
            NEED();
            if (!parse_int(v, 2, 8, &o->coarse) || (o->coarse != 2 && o->coarse != 4 && o->coarse != 8))
                return bad(v, "--coarse wants 2, 4 or 8");
        } else if (!strcmp(a, "--threads")) {
            NEED();
            if (!parse_int(v, 1, 256, &o->threads)) return bad(v, "--threads wants 1..256");
        } else if (!strcmp(a, "--voxelizer")) {
            NEED();
            if (!strcmp(v, "auto")) o->voxelizer = ALVIS_VOXELIZER_AUTO;
            else if (!strcmp(v, "fragment")) o->voxelizer = ALVIS_VOXELIZER_FRAGMENT;
            else if (!strcmp(v, "compute")) o->voxelizer = ALVIS_VOXELIZER_COMPUTE;
            else return bad(v, "--voxelizer wants auto, fragment or compute");
        } else if (!strcmp(a, "--light")) {
            NEED();
            if (o->light_args >= MAX_LIGHT_ARGS) return bad(v, "too many --light options");
            light_arg *la = &o->lights[o->light_args++];
            const char *eq = strchr(v, '=');
            if (eq && eq != v) {
                static char names[MAX_LIGHT_ARGS][ALVIS_NAME_MAX];
                size_t n = (size_t)(eq - v);
                if (n >= ALVIS_NAME_MAX) return bad(v, "light name too long");
                memcpy(names[o->light_args - 1], v, n);
                names[o->light_args - 1][n] = '\0';
                la->name = names[o->light_args - 1];
                la->file = eq + 1;
            } else {
                la->file = v;
            }
        } else if (!strcmp(a, "--fit")) {
            NEED();
            if (!strcmp(v, "contain")) o->fit = ALVIS_FIT_CONTAIN;
            else if (!strcmp(v, "cover")) o->fit = ALVIS_FIT_COVER;
            else if (!strcmp(v, "stretch")) o->fit = ALVIS_FIT_STRETCH;
            else return bad(v, "--fit wants contain, cover or stretch");
        } else if (!strcmp(a, "--light-size")) {
            NEED();
            if (!parse_int(v, 1, 4096, &o->light_size)) return bad(v, "--light-size wants 1..4096");
        } else if (!strcmp(a, "--fps")) {
            NEED();
            char *end;
            o->fps = strtod(v, &end);
            if (*end || !(o->fps > 0.0) || o->fps > 1000.0) return bad(v, "--fps wants a rate in (0, 1000]");
        } else if (!strcmp(a, "--start")) {
            NEED();
            int s;
            if (!parse_int(v, 0, INT_MAX, &s)) return bad(v, "--start wants a frame index >= 0");
            o->start = s;
        } else if (!strcmp(a, "--frames")) {
            NEED();
            int x, y;
            if (strchr(v, ':')) {
                if (!parse_pair(v, ':', 0, INT_MAX, &x, &y) || y <= x)
                    return bad(v, "--frames A:B wants 0 <= A < B");
                o->frames_a = x;
                o->frames_b = y;
                o->frames_given = 2;
            } else {
                if (!parse_int(v, 1, INT_MAX, &x)) return bad(v, "--frames wants N >= 1 or A:B");
                o->frames_b = x;
                o->frames_given = 1;
            }
        } else if (!strcmp(a, "--stats")) {
            o->stats = 1;
            if (v && strlen(v) > 5 && !strcmp(v + strlen(v) - 5, ".json")) { o->stats_json = v; i++; }
        } else if (!strcmp(a, "--no-shadows")) o->no_shadows = 1;
        else if (!strcmp(a, "--no-coarse")) o->no_coarse = 1;
        else if (!strcmp(a, "--no-filter")) o->no_filter = 1;
        else if (!strcmp(a, "--no-near-field")) o->no_near = 1;
        else if (!strcmp(a, "--no-skip")) o->no_skip = 1;
        else if (!strcmp(a, "--no-ratio")) o->ratio = -1;
        else if (!strcmp(a, "--ratio")) o->ratio = 1;
        else if (!strcmp(a, "--vpl-centroid")) o->vpl_centroid = 1;
        else if (!strcmp(a, "--refine")) {
            NEED();
            if (!parse_int(v, 2, 32, &o->refine)) return bad(v, "--refine wants 2..32");
        }
        else if (!strcmp(a, "--quiet")) o->quiet = 1;
        else if (a[0] == '-' && a[1]) return bad(a, "unknown option (alvis render --help)");
        else if (!o->scene) o->scene = a;
        else return bad(a, "unexpected argument");
#undef NEED
    }
    if (!o->scene) return bad("render", "no SCENE given (alvis render --help)");
    if (!o->out) return bad(o->scene, "no --out FILE given");
    return 0;
}

static const char *ext_of(const char *path) {
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    return dot && (!slash || dot > slash) ? dot + 1 : "";
}

static int folder_exists(const char *path) {
    char dir[PATH_MAX];
    const char *slash = strrchr(path, '/');
    if (!slash) return 1;
    size_t n = (size_t)(slash - path);
    if (n == 0) return 1;
    if (n >= sizeof dir) return 0;
    memcpy(dir, path, n);
    dir[n] = '\0';
    struct stat st;
    return stat(dir, &st) == 0 && S_ISDIR(st.st_mode);
}

typedef struct frame_times {
    double light, voxelize, coarse, gbuffer, gather, filter, total, wall;
    int reused, voxelized, reselected, vis_cached, classified, gbuffer_reused, deferred;
    int refine_done, refine_steps;
    unsigned strata_skipped, triangles_voxelized;
} frame_times;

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

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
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

static void progress(const options *o, int64_t done, int64_t total, double t0) {
    if (o->quiet) return;
    double el = now_s() - t0, fps = el > 0 ? (double)done / el : 0.0;
    double eta = fps > 0 ? (double)(total - done) / fps : 0.0;
    if (isatty(2)) {
        int bar = total ? (int)(30 * done / total) : 30;
        fprintf(stderr, "\r[%.*s%*s] %lld/%lld  %.2f fps  ETA %.0f s ", bar,
                "##############################", 30 - bar, "", (long long)done,
                (long long)total, fps, eta);
        if (done == total) fputc('\n', stderr);
    } else if (done == total || done % 10 == 0) {
        fprintf(stderr, "alvis render: frame %lld/%lld, %.2f fps\n", (long long)done,
                (long long)total, fps);
    }
}

static void log_cb(void *user, const char *line) {
    (void)user;
    if (getenv("ALVIS_VERBOSE")) fprintf(stderr, "%s\n", line);
}

int alvis_cmd_render(int argc, char **argv) {
    options o;
    int rc = parse_args(argc, argv, &o);
    if (rc) return rc < 0 ? 0 : rc;
    char err[512] = "";
    const char *ext = ext_of(o.out);
    int pattern = alvis_frame_pattern_valid(o.out);
    int is_video = !pattern && (!strcmp(ext, "mp4") || !strcmp(ext, "mkv") || !strcmp(ext, "webm"));
    int is_image = !pattern && (!strcmp(ext, "pfm") || !strcmp(ext, "png"));
    if (!pattern && !is_video && !is_image)
        return bad(o.out, "unknown output type (want .pfm, .png, a %04d pattern, .mp4, .mkv or .webm)");
    if (pattern && strcmp(ext, "pfm") && strcmp(ext, "png"))
        return bad(o.out, "a frame pattern must end in .png or .pfm");
    if (!folder_exists(o.out)) return bad(o.out, "output folder does not exist");
    if (is_video && (o.width % 2 || o.height % 2))
        return bad(o.out, "video output needs an even width and height");
    int cpu = !strcmp(o.backend, "cpu");
    int kind = cpu ? 0 : alvis_context_kind_parse(o.backend);
    if (!cpu && kind < 0) return bad(o.backend, "--backend wants gles, egl, device, osmesa or cpu");
    if (cpu && o.refine) return bad("--refine", "needs a gles backend (cpu renders every frame in full)");

    alvis_scene scene;
    alvis_scene_anim *anim = NULL; /* h-anim: the scene's animation, NULL if none */
    alvis_status st = alvis_scene_import_animated(o.scene, &scene, &anim, err, sizeof err);
    if (st != ALVIS_OK) {
        fprintf(stderr, "alvis render: %s\n", err[0] ? err : alvis_status_message(st));
        return st == ALVIS_E_NO_MEMORY ? 1 : 2;
    }
    if (!scene.has_camera) {
        alvis_camera_fit(scene.bounds_min, scene.bounds_max, &scene.camera);
        scene.has_camera = 1;
    }
    int exit_code = 1;
    alvis_context *ctx = NULL;
    alvis_renderer *ren = NULL;
    alvis_video_writer *writer = NULL;
    float *rgb = NULL;
    frame_times *times = NULL;
    int64_t nframes = 0;
    /* lights from videos/images */
    double fps = o.fps;
    int64_t video_frames = 1;
    for (int i = 0; i < o.light_args; i++) {
        light_arg *la = &o.lights[i];
        la->light = -1;
        if (!la->name) {
            la->light = scene.light_count ? 0 : -1;
        } else {
            for (uint32_t l = 0; l < scene.light_count; l++) {
                const alvis_light *li = &scene.lights[l];
                const alvis_mesh *m = li->mesh < scene.mesh_count ? &scene.meshes[li->mesh] : NULL;
                const alvis_material *mat = m && m->material >= 0 ? &scene.materials[m->material] : NULL;
                if (!strcmp(li->name, la->name) || (m && !strcmp(m->name, la->name)) ||
                    (mat && !strcmp(mat->name, la->name)))
                    la->light = (int)l;
            }
        }
        if (la->light < 0) {
            fprintf(stderr, "alvis render: %s: --light %s%s%s matches no light in the scene\n",
                    o.scene, la->name ? la->name : "", la->name ? "=" : "", la->file);
            exit_code = 2;
            goto done;
        }
        st = alvis_video_open(la->file, &la->video, err, sizeof err);
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis render: %s\n", err[0] ? err : alvis_status_message(st));
            exit_code = st == ALVIS_E_NO_MEMORY ? 1 : 2;
            goto done;
        }
        alvis_video_get_info(la->video, &la->info);
        int lw, lh;
        light_image_size(&scene.lights[la->light], o.light_size, &lw, &lh);
        alvis_light_bind_size(&scene, la->name, la->light, o.light_size, &lw, &lh); /* issue 19: a wall's whole texture */
        la->image.width = lw;
        la->image.height = lh;
        la->image.rgb = malloc((size_t)lw * (size_t)lh * 3 * sizeof(float));
        if (!la->image.rgb) goto done;
        if (i == 0 || la->info.frame_count > video_frames) {
            video_frames = la->info.frame_count;
            if (!(o.fps > 0)) fps = la->info.fps;
        }
    }
    if (!(fps > 0)) fps = 24.0;
    int64_t a, b;
    if (o.frames_given == 2) {
        a = o.frames_a;
        b = o.frames_b;
    } else if (o.frames_given == 1) {
        a = o.start;
        b = o.start + o.frames_b;
    } else {
        a = o.start;
        /* the whole video at the output rate, or one frame */
        int64_t n = o.light_args ? (int64_t)floor(video_frames / (o.lights[0].info.fps > 0 ? o.lights[0].info.fps : fps) * fps + 1e-6) : 1;
        /* h-anim: an animation plays once through (frame n would show its first pose again) */
        if (anim && n < (int64_t)floor(alvis_scene_anim_duration(anim) * fps + 0.5))
            n = (int64_t)floor(alvis_scene_anim_duration(anim) * fps + 0.5);
        if (n < 1) n = 1;
        b = a + (is_image ? 1 : n);
        if (b <= a) b = a + 1;
    }
    nframes = b - a;
    if (is_image && nframes != 1) {
        bad(o.out, "a single image output takes one frame (use a %04d pattern or a video)");
        exit_code = 2;
        goto done;
    }
    rgb = malloc((size_t)o.width * (size_t)o.height * 3 * sizeof(float));
    times = calloc((size_t)nframes, sizeof *times);
    if (!rgb || !times) goto done;

    alvis_renderer_desc desc;
    memset(&desc, 0, sizeof desc);
    desc.quality = o.quality;
    desc.vpls = o.vpls;
    desc.tile_w = o.tile_w;
    desc.tile_h = o.tile_h;
    desc.voxel_res = o.voxels;
    desc.coarse_factor = o.coarse;
    desc.voxelizer = o.voxelizer;
    desc.refine_steps = o.refine;
    desc.flags = (o.no_shadows ? ALVIS_FLAG_NO_SHADOWS : 0) | (o.no_coarse ? ALVIS_FLAG_NO_COARSE : 0) |
                 (o.no_filter ? ALVIS_FLAG_NO_FILTER : 0) | (o.no_near ? ALVIS_FLAG_NO_NEAR_FIELD : 0) |
                 (o.no_skip ? ALVIS_FLAG_NO_SKIP : 0) | (o.ratio < 0 ? ALVIS_FLAG_NO_RATIO : 0) | (o.ratio > 0 ? ALVIS_FLAG_RATIO : 0) |
                 (o.vpl_centroid ? ALVIS_FLAG_VPL_CENTROID : 0);
    desc.log = log_cb;
    alvis_render_params params;
    if (cpu) {
        alvis_desc_params(&desc, o.width, o.height, &params);
    } else {
        st = alvis_context_create((alvis_context_kind)kind, &ctx, err, sizeof err);
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis render: %s\n", err);
            goto done;
        }
        st = alvis_renderer_create(&desc, &ren);
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis render: %s\n", alvis_status_message(st));
            goto done;
        }
        st = alvis_renderer_set_scene(ren, &scene);
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis render: %s: %s\n", o.scene, alvis_renderer_last_error(ren));
            exit_code = st == ALVIS_E_LIMIT ? 2 : 1;
            goto done;
        }
        st = alvis_renderer_set_camera(ren, &scene.camera);
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis render: %s: %s\n", o.scene, alvis_renderer_last_error(ren));
            exit_code = 2;
            goto done;
        }
    }
    int pfm_seq = pattern && !strcmp(ext, "pfm");
    if (is_video || (pattern && !pfm_seq)) {
        alvis_video_writer_desc wd;
        memset(&wd, 0, sizeof wd);
        wd.first_index = (int)a;
        st = alvis_video_writer_open(o.out, o.width, o.height, fps, &wd, &writer, err, sizeof err);
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis render: %s\n", err);
            exit_code = st == ALVIS_E_NO_MEMORY || st == ALVIS_E_IO ? 1 : 2;
            goto done;
        }
    }
    if (!o.quiet && ctx) fprintf(stderr, "alvis render: %s\n", alvis_context_describe(ctx));
    double t0 = now_s();
    uint64_t fine_steps = 0, coarse_skipped = 0, evaluations = 0;
    double unocc = 0.0;
    for (int64_t k = a; k < b; k++) {
        frame_times *ft = &times[k - a];
        double tw = now_s();
        /* h-anim: output frame k shows animation time k / fps (looped), as the video does */
        st = alvis_scene_animate(&scene, anim, (double)k / fps, ren, err, sizeof err);
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis render: %s\n", err);
            exit_code = st == ALVIS_E_NO_MEMORY || st == ALVIS_E_GL ? 1 : 2;
            goto done;
        }
        for (int i = 0; i < o.light_args; i++) {
            light_arg *la = &o.lights[i];
            int64_t src = alvis_video_source_frame(k, fps, la->info.fps, la->info.frame_count, 1);
            if (src != alvis_video_last_index(la->video) || k == a) {
                st = alvis_video_read(la->video, src, la->image.width, la->image.height, o.fit,
                                      la->image.rgb, err, sizeof err);
                if (st != ALVIS_OK) {
                    fprintf(stderr, "alvis render: %s\n", err);
                    exit_code = 2;
                    goto done;
                }
                if ((st = alvis_light_bind_frame(ren, &scene, la->name, la->light, &la->image)) != ALVIS_OK) goto gl_fail; /* issue 19 */
            }
        }
        if (cpu) {
            alvis_render_stats rs;
            memset(&rs, 0, sizeof rs);
            params.width = o.width;
            params.height = o.height;
            st = alvis_cpu_render_mt(&scene, &params, o.threads, rgb, &rs, err, sizeof err);
            if (st != ALVIS_OK) {
                fprintf(stderr, "alvis render: %s: %s\n", o.scene, err[0] ? err : alvis_status_message(st));
                goto done;
            }
            fine_steps += rs.fine_steps;
            coarse_skipped += rs.coarse_skipped;
            evaluations += rs.vpl_evaluations;
        } else {
            alvis_frame_stats fs;
            st = alvis_renderer_render(ren, 0, 0, 0, o.width, o.height, o.stats ? &fs : NULL);
            if (st != ALVIS_OK) goto gl_fail;
            st = alvis_renderer_read_linear(ren, rgb);
            if (st != ALVIS_OK) goto gl_fail;
            if (o.stats) {
                ft->light = fs.ms_light;
                ft->voxelize = fs.ms_voxelize;
                ft->coarse = fs.ms_coarse;
                ft->gbuffer = fs.ms_gbuffer;
                ft->gather = fs.ms_gather;
                ft->filter = fs.ms_filter;
                ft->total = fs.ms_total;
                ft->reused = fs.frame_reused;
                ft->voxelized = fs.voxelized;
                ft->reselected = fs.vpls_reselected;
                ft->vis_cached = fs.vis_cached;
                ft->classified = fs.classified;
                ft->gbuffer_reused = fs.gbuffer_reused;
                ft->deferred = fs.classify_deferred;
                ft->refine_done = fs.refine_done;
                ft->triangles_voxelized = fs.triangles_voxelized;
                ft->refine_steps = fs.refine_steps;
                ft->strata_skipped = fs.strata_skipped;
                unocc = fs.coarse_unoccluded_fraction;
            }
        }
        if (writer) {
            st = alvis_video_writer_write(writer, rgb, err, sizeof err);
        } else if (pfm_seq) {
            char path[PATH_MAX];
            st = alvis_frame_path(o.out, k, path, sizeof path);
            if (st == ALVIS_OK) st = alvis_image_write(path, rgb, o.width, o.height, err, sizeof err);
            else snprintf(err, sizeof err, "%s: bad frame pattern", o.out);
        } else {
            st = alvis_image_write(o.out, rgb, o.width, o.height, err, sizeof err);
        }
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis render: %s\n", err);
            goto done;
        }
        ft->wall = (now_s() - tw) * 1e3;
        progress(&o, k - a + 1, nframes, t0);
    }
    if (writer) {
        st = alvis_video_writer_close(writer, err, sizeof err);
        writer = NULL;
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis render: %s\n", err);
            goto done;
        }
    }
    double el = now_s() - t0;
    if (!o.quiet)
        fprintf(stderr, "alvis render: wrote %s (%lld frame%s, %dx%d, %.2f s, %.2f fps)\n", o.out,
                (long long)nframes, nframes == 1 ? "" : "s", o.width, o.height, el,
                el > 0 ? (double)nframes / el : 0.0);
    if (o.stats) {
        int n = (int)nframes;
        if (cpu)
            fprintf(stderr, "stats: backend=cpu frame_ms=%.2f vpl_evaluations=%llu fine_steps=%llu "
                            "coarse_skipped=%llu\n",
                    median_of(times, n, offsetof(frame_times, wall)), (unsigned long long)evaluations,
                    (unsigned long long)fine_steps, (unsigned long long)coarse_skipped);
        else
            fprintf(stderr,
                    "stats: backend=%s median_ms light=%.2f voxelize=%.2f coarse=%.2f gbuffer=%.2f "
                    "gather=%.2f filter=%.2f total=%.2f wall=%.2f coarse_unoccluded=%.3f "
                    "gpu_bytes=%llu\nstats: frames=%d reused=%d voxelized=%d classified=%d "
                    "vpls_reselected=%d vis_cached=%d gbuffer_reused=%d classify_deferred=%d "
                    "refining=%d\n",
                    o.backend, median_of(times, n, offsetof(frame_times, light)),
                    median_of(times, n, offsetof(frame_times, voxelize)),
                    median_of(times, n, offsetof(frame_times, coarse)),
                    median_of(times, n, offsetof(frame_times, gbuffer)),
                    median_of(times, n, offsetof(frame_times, gather)),
                    median_of(times, n, offsetof(frame_times, filter)),
                    median_of(times, n, offsetof(frame_times, total)),
                    median_of(times, n, offsetof(frame_times, wall)), unocc,
                    (unsigned long long)alvis_renderer_gpu_bytes(ren), n,
                    count_of(times, n, offsetof(frame_times, reused)),
                    count_of(times, n, offsetof(frame_times, voxelized)),
                    count_of(times, n, offsetof(frame_times, classified)),
                    count_of(times, n, offsetof(frame_times, reselected)),
                    count_of(times, n, offsetof(frame_times, vis_cached)),
                    count_of(times, n, offsetof(frame_times, gbuffer_reused)),
                    count_of(times, n, offsetof(frame_times, deferred)), refining_of(times, n));
        if (o.stats_json) {
            char tmp[PATH_MAX];
            snprintf(tmp, sizeof tmp, "%s.part", o.stats_json);
            FILE *f = fopen(tmp, "w");
            if (!f) {
                fprintf(stderr, "alvis render: %s: cannot write\n", o.stats_json);
                goto done;
            }
            fprintf(f, "{\"backend\": \"%s\", \"width\": %d, \"height\": %d, \"frames\": [\n",
                    o.backend, o.width, o.height);
            for (int i = 0; i < n; i++)
                fprintf(f,
                        "  {\"frame\": %lld, \"wall_ms\": %.3f, \"light_ms\": %.3f, \"voxelize_ms\": %.3f, "
                        "\"coarse_ms\": %.3f, \"gbuffer_ms\": %.3f, \"gather_ms\": %.3f, "
                        "\"filter_ms\": %.3f, \"total_ms\": %.3f, \"reused\": %d, \"voxelized\": %d, "
                        "\"classified\": %d, \"classify_deferred\": %d, \"vpls_reselected\": %d, "
                        "\"strata_skipped\": %u, \"vis_cached\": %d, \"gbuffer_reused\": %d, "
                        "\"refine_done\": %d, \"refine_steps\": %d, \"triangles_voxelized\": %u}%s\n",
                        (long long)(a + i), times[i].wall, times[i].light, times[i].voxelize,
                        times[i].coarse, times[i].gbuffer, times[i].gather, times[i].filter,
                        times[i].total, times[i].reused, times[i].voxelized, times[i].classified,
                        times[i].deferred, times[i].reselected, times[i].strata_skipped,
                        times[i].vis_cached, times[i].gbuffer_reused, times[i].refine_done,
                        times[i].refine_steps, times[i].triangles_voxelized, i + 1 < n ? "," : "");
            fprintf(f, "]}\n");
            if (fclose(f) != 0 || rename(tmp, o.stats_json) != 0) {
                remove(tmp);
                fprintf(stderr, "alvis render: %s: cannot write\n", o.stats_json);
                goto done;
            }
        }
    }
    exit_code = 0;
    goto done;
gl_fail:
    fprintf(stderr, "alvis render: %s\n", ren ? alvis_renderer_last_error(ren) : alvis_status_message(st));
    exit_code = st == ALVIS_E_LIMIT || st == ALVIS_E_ARGUMENT ? 2 : 1;
done:
    if (writer) alvis_video_writer_abort(writer);
    for (int i = 0; i < o.light_args; i++) {
        alvis_video_close(o.lights[i].video);
        free(o.lights[i].image.rgb);
    }
    for (uint32_t l = 0; l < scene.light_count; l++) scene.lights[l].image = NULL;
    alvis_renderer_destroy(ren);
    alvis_context_destroy(ctx);
    alvis_scene_free(&scene);
    alvis_scene_anim_free(anim);
    free(rgb);
    free(times);
    return exit_code;
}
