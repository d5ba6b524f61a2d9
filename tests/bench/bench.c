/* alvis benchmark driver (`make bench`, tests/bench/run.sh): run time against error for the
 * GLES renderer's configurations, against the Embree reference, in one process so that the
 * ratios hold on a noisy machine. Not a test: no pass/fail, it writes a report.
 *
 *   bench [--context surfaceless|device|osmesa|auto] [--sizes 320x180,640x360]
 *         [--configs brute,paper,...,default-float,default-keep,default-before] [--scenes demo,dynamic,highpoly,quad_light,box_shadow,wall,lobby,hall]
 *         [--warmup N] [--frames N] [--ref-strata N] [--ref-passes N] [--no-scaling]
 *         [--no-skiprows] [--cache DIR] [--highpoly-dir DIR] [--title TEXT] --out results.md
 *
 * Per scene and size: the reference of the last measured frame's state (cached in
 * CACHE/ref_<scene>_<W>x<H>.pfm), then per configuration a fresh renderer, WARMUP frames, FRAMES
 * measured frames (stats != NULL: glFinish-bracketed pass times; the configurations other than
 * brute interleaved frame by frame), medians, GPU bytes, and the metrics of the last frame
 * against the reference: the headline error is rel_rmse and bias over the receivers (pixels
 * showing a surface a light can reach: alvis_receiver_mask, a ray per pixel through the same
 * state), the whole image's rel_rmse beside it. Also CACHE/pareto.dat for gnuplot.
 * Exit 0 ok, 2 usage, 1 failure. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <time.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_bvh.h"
#include "alvis_context.h"
#include "alvis_io.h"
#include "alvis_metrics.h"
#include "alvis_reference.h"
#include "alvis_video.h"

#define MAXF 64
#define MAXCFG 16 /* configurations (--configs) */
#define LIGHT_W 160 /* video frames are read at this size (the light's texture) */
#define LIGHT_H 90

/* ---- configurations ---- */
typedef struct cfg {
    const char *name;
    alvis_renderer_desc d;
} cfg;

static int make_cfg(const char *name, alvis_renderer_desc *d) {
    memset(d, 0, sizeof *d);
    if (!strcmp(name, "brute")) {
        d->tile_w = d->tile_h = 1;
        d->flags = ALVIS_FLAG_NO_COARSE | ALVIS_FLAG_NO_FILTER;
    } else if (!strcmp(name, "paper")) {
        d->tile_w = d->tile_h = 4;
        d->voxel_res = 64;
        d->flags = ALVIS_FLAG_NO_RATIO;
    } else if (!strcmp(name, "fast")) {
        d->quality = ALVIS_QUALITY_FAST;
    } else if (!strcmp(name, "default")) {
    } else if (!strcmp(name, "high")) {
        d->quality = ALVIS_QUALITY_HIGH;
    } else if (!strcmp(name, "default-ratio")) {
        d->flags = ALVIS_FLAG_RATIO;
    } else if (!strcmp(name, "high-noratio")) {
        d->quality = ALVIS_QUALITY_HIGH;
        d->flags = ALVIS_FLAG_NO_RATIO;
    } else if (!strcmp(name, "unshadowed")) {
        d->flags = ALVIS_FLAG_NO_SHADOWS;
    } else if (!strcmp(name, "default-float")) { /* issue 18: RGBA32F targets (auto: RGBA16F) */
        d->targets = ALVIS_TARGETS_FLOAT;
    } else if (!strcmp(name, "default-keep")) { /* issue 18: the visibility factors kept */
        d->flags = ALVIS_FLAG_KEEP_FACTORS;
    } else if (!strcmp(name, "default-before")) { /* issue 18: both, as before it */
        d->targets = ALVIS_TARGETS_FLOAT;
        d->flags = ALVIS_FLAG_KEEP_FACTORS;
    } else if (!strcmp(name, "default-thin") || !strcmp(name, "high-thin")) {
        /* issue 15 item 2: the voxelizer's surface rule, either way */
        d->quality = name[0] == 'h' ? ALVIS_QUALITY_HIGH : ALVIS_QUALITY_DEFAULT;
        d->flags = ALVIS_FLAG_VOXEL_THIN;
    } else if (!strcmp(name, "default-noinset") || !strcmp(name, "high-noinset")) {
        /* issue 15 item 2: closed meshes voxelized at their surface, as before the inset */
        d->quality = name[0] == 'h' ? ALVIS_QUALITY_HIGH : ALVIS_QUALITY_DEFAULT;
        d->flags = ALVIS_FLAG_NO_INSET;
    } else if (!strcmp(name, "default-conservative") || !strcmp(name, "high-conservative")) {
        d->quality = name[0] == 'h' ? ALVIS_QUALITY_HIGH : ALVIS_QUALITY_DEFAULT;
        d->flags = ALVIS_FLAG_VOXEL_CONSERVATIVE;
    } else if (!strcmp(name, "default-dec15") || !strcmp(name, "high-dec15")) {
        /* the presets as they stood on 2026-12-15 (before the memory, F-interpolation and
         * 512-voxel work), for before/after ratios in one run: default 256 VPLs at 128 voxels,
         * high 512 at 384; RGBA32F targets, the visibility factors kept, the strict F test */
        int high = name[0] == 'h';
        d->quality = high ? ALVIS_QUALITY_HIGH : ALVIS_QUALITY_DEFAULT;
        d->vpls = high ? 512 : 256;
        d->voxel_res = high ? 384 : 128;
        d->targets = ALVIS_TARGETS_FLOAT;
        d->flags = ALVIS_FLAG_KEEP_FACTORS | ALVIS_FLAG_F_STRICT | ALVIS_FLAG_NO_INSET;
    } else
        return 0;
    d->flags |= ALVIS_FLAG_PROFILE; /* the tables are pass times */
    return 1;
}

/* ---- scenes ---- */
enum { KIND_VIDEO, KIND_DYNAMIC, KIND_STATIC };

typedef struct bscene {
    const char *name, *path;
    int kind;
    alvis_scene sc;
    alvis_camera cam;
    int moved[2];            /* dynamic: mesh indices moved every frame */
    float *orig_pos;         /* dynamic: the imported positions (restored after a reference) */
} bscene;

static alvis_video *g_video;
static int64_t g_video_frames;
static float g_light_rgb[LIGHT_W * LIGHT_H * 3];
static alvis_image g_light_img = {LIGHT_W, LIGHT_H, g_light_rgb};
static int g_warmup = 2, g_frames = 5;

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static int64_t video_index(int f) { return (30 + 5 * (int64_t)f) % g_video_frames; }

static void move_xf(int which, int f, float dest[16]) {
    float a = 0.45f * (float)f;
    memset(dest, 0, 64);
    dest[0] = dest[5] = dest[10] = dest[15] = 1;
    if (which == 0) { /* the sphere circles on the floor */
        dest[12] = 0.5f * sinf(a);
        dest[14] = 0.35f * cosf(a) - 0.35f;
    } else { /* the small box slides along x */
        dest[12] = -0.6f * (1.0f - cosf(0.7f * a));
    }
}

/* Per-frame state: light content (video), object positions (dynamic), camera jiggle (static:
 * the camera's y moved by one float ulp on alternate frames so the renderer sees a change and renders in full). */
static alvis_status apply_state(bscene *s, alvis_renderer *r, int f, char *err, size_t n) {
    alvis_status st = ALVIS_OK;
    if (s->kind == KIND_VIDEO || s->kind == KIND_DYNAMIC) {
        st = alvis_video_read(g_video, video_index(f), LIGHT_W, LIGHT_H, ALVIS_FIT_STRETCH,
                              g_light_rgb, err, n);
        if (st != ALVIS_OK) return st;
        /* issue 19: the video on light 0's material (the demo's one screen, every panel of
         * the wall) */
        if (r) st = alvis_renderer_set_material_light_pixels(
                   r, (uint32_t)s->sc.meshes[s->sc.lights[0].mesh].material, g_light_rgb, LIGHT_W, LIGHT_H);
    }
    if (s->kind == KIND_DYNAMIC && r) {
        for (int k = 0; k < 2 && st == ALVIS_OK; k++) {
            float xf[16];
            move_xf(k, f, xf);
            st = alvis_renderer_set_mesh_transform(r, (uint32_t)s->moved[k], xf);
        }
    }
    if (s->kind == KIND_STATIC && r) {
        alvis_camera c = s->cam;
        if (f % 2) c.world[13] = nextafterf(c.world[13], INFINITY);
        st = alvis_renderer_set_camera(r, &c);
    }
    if (st != ALVIS_OK && r) snprintf(err, n, "renderer: %s", alvis_renderer_last_error(r));
    return st;
}

/* Positions of the moved meshes at frame f (translation only: normals unchanged). */
static void place_dynamic(bscene *s, int f) {
    memcpy(s->sc.positions, s->orig_pos, (size_t)s->sc.vertex_count * 12);
    if (f < 0) return;
    for (int k = 0; k < 2; k++) {
        const alvis_mesh *m = &s->sc.meshes[s->moved[k]];
        float xf[16];
        move_xf(k, f, xf);
        for (uint32_t v = m->first_vertex; v < m->first_vertex + m->vertex_count; v++)
            for (int c = 0; c < 3; c++) s->sc.positions[v * 3 + (uint32_t)c] += xf[12 + c];
    }
}

static int find_mesh(const alvis_scene *sc, const char *name) {
    for (uint32_t i = 0; i < sc->mesh_count; i++)
        if (!strcmp(sc->meshes[i].name, name)) return (int)i;
    return -1;
}

static int load_scene(bscene *s, char *err, size_t n) {
    if (alvis_scene_import(s->path, &s->sc, err, n) != ALVIS_OK) return 0;
    if (s->sc.has_camera)
        s->cam = s->sc.camera;
    else
        alvis_camera_fit(s->sc.bounds_min, s->sc.bounds_max, &s->cam);
    if (s->kind == KIND_VIDEO || s->kind == KIND_DYNAMIC) {
        if (s->sc.light_count < 1) {
            snprintf(err, n, "%s: no light", s->path);
            return 0;
        }
        for (uint32_t l = 0; l < s->sc.light_count; l++) /* issue 19: light 0's material */
            if (s->sc.meshes[s->sc.lights[l].mesh].material == s->sc.meshes[s->sc.lights[0].mesh].material)
                s->sc.lights[l].image = &g_light_img;
    }
    if (s->kind == KIND_DYNAMIC) {
        s->moved[0] = find_mesh(&s->sc, "sphere");
        s->moved[1] = find_mesh(&s->sc, "box_small");
        if (s->moved[0] < 0 || s->moved[1] < 0) {
            snprintf(err, n, "%s: no meshes \"sphere\" and \"box_small\" to move", s->path);
            return 0;
        }
        s->sc.meshes[s->moved[0]].dynamic = s->sc.meshes[s->moved[1]].dynamic = 1;
        s->orig_pos = malloc((size_t)s->sc.vertex_count * 12);
        if (!s->orig_pos) return 0;
        memcpy(s->orig_pos, s->sc.positions, (size_t)s->sc.vertex_count * 12);
    }
    return 1;
}

/* ---- reference (cached) ---- */
static int g_ref_strata = 16, g_ref_passes = 4;
static const char *g_cache = "build/bench";
static const char *g_dump = NULL; /* --dump DIR: PNGs of the last frames and references */

typedef struct refinfo {
    double seconds, rel_stderr;
    int cached;
} refinfo;

static int reference(bscene *s, int w, int h, float *dest, refinfo *ri, char *err, size_t n) {
    char path[1024];
    int last = g_warmup + g_frames - 1;
    alvis_image im;
    memset(ri, 0, sizeof *ri);
    snprintf(path, sizeof path, "%s/ref_%s_%dx%d_f%d_s%dp%d.pfm", g_cache, s->name, w, h, last,
             g_ref_strata, g_ref_passes);
    if (alvis_pfm_read(path, &im, err, n) == ALVIS_OK) {
        if (im.width == w && im.height == h) {
            memcpy(dest, im.rgb, (size_t)w * (size_t)h * 12);
            alvis_image_free(&im);
            ri->cached = 1;
            ri->rel_stderr = -1;
            /* the stats of the render that made it, if kept */
            snprintf(path + strlen(path) - 4, 8, ".txt");
            FILE *f = fopen(path, "r");
            if (f) {
                if (fscanf(f, "%lf %lf", &ri->seconds, &ri->rel_stderr) != 2) ri->rel_stderr = -1;
                fclose(f);
            }
            return 1;
        }
        alvis_image_free(&im);
    }
    if (apply_state(s, NULL, last, err, n) != ALVIS_OK) return 0;
    if (s->kind == KIND_DYNAMIC) place_dynamic(s, last);
    alvis_reference_desc d;
    alvis_reference_stats rs;
    memset(&d, 0, sizeof d);
    d.width = w;
    d.height = h;
    d.strata = g_ref_strata;
    d.passes = g_ref_passes;
    d.camera = &s->cam;
    fprintf(stderr, "bench: reference %s %dx%d (strata %d, passes %d) ...\n", s->name, w, h,
            g_ref_strata, g_ref_passes);
    alvis_status st = alvis_reference_render(&s->sc, &d, dest, NULL, &rs, err, n);
    if (s->kind == KIND_DYNAMIC) place_dynamic(s, -1);
    if (st != ALVIS_OK) return 0;
    ri->seconds = rs.seconds;
    ri->rel_stderr = rs.mean_rel_stderr;
    fprintf(stderr, "bench:   %.1f s, %.2f Mrays/s, mean rel stderr %.4f\n", rs.seconds,
            rs.rays_per_second * 1e-6, rs.mean_rel_stderr);
    if (alvis_pfm_write(path, dest, w, h, err, n) != ALVIS_OK) return 0;
    snprintf(path + strlen(path) - 4, 8, ".txt");
    FILE *f = fopen(path, "w");
    if (f) {
        fprintf(f, "%.3f %.6f\n", rs.seconds, rs.mean_rel_stderr);
        fclose(f);
    }
    return 1;
}

/* The receiver mask (alvis_receiver_mask) of scene s seen from cam in the geometry of frame
 * state f (dynamic: the moved meshes placed as for the reference), into mask; returns the
 * receiver count, -1 on failure. */
static long receiver_mask(bscene *s, const alvis_camera *cam, int f, int w, int h, float *mask) {
    alvis_pixel_counts n;
    alvis_bvh bvh;
    size_t size = alvis_bvh_size(s->sc.triangle_count);
    void *mem = malloc(size ? size : 1);
    long rc = -1;
    if (s->kind == KIND_DYNAMIC) place_dynamic(s, f);
    if (mem && alvis_bvh_build(&s->sc, mem, size, &bvh) == ALVIS_OK &&
        alvis_receiver_mask(&bvh, cam, w, h, mask, &n) == ALVIS_OK)
        rc = (long)n.receiver;
    if (s->kind == KIND_DYNAMIC) place_dynamic(s, -1);
    free(mem);
    return rc;
}

/* ---- one measured run ---- */
typedef struct run {
    double ms, light, vox, coarse, gbuf, gather, filter; /* medians */
    double gpu_mb, gpu_bpp; /* alvis_renderer_gpu_bytes; the plan's per-size bytes a pixel */
    unsigned f_listed; /* the most pixels a frame's F list held (ALVIS_FLAG_PROFILE) */
    int vpls, voxelized, classified, reselected, reused, gpu_timers, vis_cached, gbuf_kept;
    alvis_compare_result recv, all, shadow; /* receivers (headline), whole image, shadows */
    int shadow_pixels;
} run;

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}
static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* One measured configuration of measure_set: scene, desc, mode (0: a new frame state every
 * frame; 1: after one full frame, frames with nothing changed), image of the last frame (may
 * be NULL), the result. */
typedef struct mjob {
    bscene *s;
    alvis_renderer_desc d;
    int mode;
    float *img;
    run *dest;
} mjob;

/* Renders warmup + frames frames of every job at w x h, frame states first .. first + warmup +
 * frames - 1, interleaved (frame f of each job in turn, a renderer each), so jobs compared in
 * one table see the same load on a shared machine. */
static int measure_set(mjob *jobs, int n, int w, int h, int first, int warmup, int frames,
                       char *err, size_t en) {
    enum { MAXJ = MAXCFG };
    alvis_renderer *r[MAXJ] = {NULL};
    static double v[MAXJ][7][MAXF];
    alvis_frame_stats fs;
    int ok = n >= 1 && n <= MAXJ;
    if (frames > MAXF) frames = MAXF;
    for (int j = 0; ok && j < n; j++) {
        memset(jobs[j].dest, 0, sizeof *jobs[j].dest);
        if (alvis_renderer_create(&jobs[j].d, &r[j]) != ALVIS_OK) {
            snprintf(err, en, "renderer create: %s", r[j] ? alvis_renderer_last_error(r[j]) : "failed");
            ok = 0;
            break;
        }
        alvis_status st = alvis_renderer_set_scene(r[j], &jobs[j].s->sc);
        if (st == ALVIS_OK) st = alvis_renderer_set_camera(r[j], &jobs[j].s->cam);
        if (st != ALVIS_OK) {
            snprintf(err, en, "renderer: %s", alvis_renderer_last_error(r[j]));
            ok = 0;
        }
    }
    for (int f = 0; ok && f < warmup + frames; f++)
        for (int j = 0; ok && j < n; j++) {
            run *dest = jobs[j].dest;
            if (jobs[j].mode == 0 || f == 0) {
                if (apply_state(jobs[j].s, r[j], first + f, err, en) != ALVIS_OK) {
                    ok = 0;
                    break;
                }
            }
            if (alvis_renderer_render(r[j], 0, 0, 0, w, h, &fs) != ALVIS_OK) {
                snprintf(err, en, "renderer: %s", alvis_renderer_last_error(r[j]));
                ok = 0;
                break;
            }
            if (f < warmup) continue;
            int k = f - warmup;
            v[j][0][k] = fs.ms_total;
            v[j][1][k] = fs.ms_light;
            v[j][2][k] = fs.ms_voxelize;
            v[j][3][k] = fs.ms_coarse;
            v[j][4][k] = fs.ms_gbuffer;
            v[j][5][k] = fs.ms_gather;
            v[j][6][k] = fs.ms_filter;
            dest->voxelized += fs.voxelized;
            dest->classified += fs.classified;
            dest->reselected += fs.vpls_reselected;
            dest->reused += fs.frame_reused;
            dest->vis_cached += fs.vis_cached;
            dest->gbuf_kept += fs.gbuffer_reused;
            dest->vpls = (int)fs.vpls;
            dest->gpu_timers = fs.gpu_timers;
            if (fs.f_listed > dest->f_listed) dest->f_listed = fs.f_listed;
        }
    for (int j = 0; ok && j < n; j++) {
        run *dest = jobs[j].dest;
        if (jobs[j].img && alvis_renderer_read_linear(r[j], jobs[j].img, (size_t)w * (size_t)h * 3) != ALVIS_OK) {
            snprintf(err, en, "renderer: %s", alvis_renderer_last_error(r[j]));
            ok = 0;
            break;
        }
        dest->ms = median(v[j][0], frames);
        dest->light = median(v[j][1], frames);
        dest->vox = median(v[j][2], frames);
        dest->coarse = median(v[j][3], frames);
        dest->gbuf = median(v[j][4], frames);
        dest->gather = median(v[j][5], frames);
        dest->filter = median(v[j][6], frames);
        dest->gpu_mb = (double)alvis_renderer_gpu_bytes(r[j]) / (1024.0 * 1024.0);
        alvis_memory_plan mp;
        dest->gpu_bpp = alvis_renderer_memory_plan(r[j], &mp) == ALVIS_OK ? mp.bytes_per_pixel : 0.0;
        fprintf(stderr, "bench:   job %d: F list held up to %u pixels (%.2f%% of %dx%d)\n", j,
                dest->f_listed, 100.0 * dest->f_listed / ((double)w * h), w, h);
    }
    for (int j = 0; j < n && j < MAXJ; j++) alvis_renderer_destroy(r[j]);
    return ok;
}

/* Renders warmup + frames frames of scene s with desc d at w x h; image of the last into img
 * (may be NULL); frame states first .. first + warmup + frames - 1. mode 1: after one full
 * frame, `frames` frames with nothing changed. */
static int measure(bscene *s, const alvis_renderer_desc *d, int w, int h, int first, int warmup,
                   int frames, int mode, float *img, run *dest, char *err, size_t n) {
    mjob j = {s, *d, mode, img, dest};
    return measure_set(&j, 1, w, h, first, warmup, frames, err, n);
}

/* ---- report ---- */
static FILE *g_out, *g_dat;

static void fmt_num(char *b, size_t n, double x, const char *f) {
    if (isinf(x)) snprintf(b, n, "inf");
    else snprintf(b, n, f, x);
}

typedef struct row {
    const char *cfg;
    run r;
} row;

/* Pareto front (min time, min receiver rel_rmse) among rows[0..n). */
static int on_front(const row *rows, int n, int i) {
    for (int j = 0; j < n; j++) {
        if (j == i) continue;
        if (rows[j].r.ms <= rows[i].r.ms && rows[j].r.recv.rel_rmse <= rows[i].r.recv.rel_rmse &&
            (rows[j].r.ms < rows[i].r.ms || rows[j].r.recv.rel_rmse < rows[i].r.recv.rel_rmse))
            return 0;
    }
    return 1;
}

static void shadow_mask(const float *ref, const float *unsh, int w, int h, float *mask,
                        int *count) {
    int c = 0;
    for (int i = 0; i < w * h; i++) {
        float a = ref[i * 3] + ref[i * 3 + 1] + ref[i * 3 + 2];
        float u = unsh[i * 3] + unsh[i * 3 + 1] + unsh[i * 3 + 2];
        int m = u > 1e-6f && a < 0.7f * u;
        mask[i * 3] = mask[i * 3 + 1] = mask[i * 3 + 2] = (float)m;
        c += m;
    }
    *count = c;
}

static void table(bscene *s, int w, int h, row *rows, int n, const refinfo *ri, long receivers) {
    int brute = -1, unsh = -1;
    for (int i = 0; i < n; i++) {
        if (!strcmp(rows[i].cfg, "brute")) brute = i;
        if (!strcmp(rows[i].cfg, "unshadowed")) unsh = i;
    }
    fprintf(g_out, "\n### %s, %dx%d (%u triangles)\n\n", s->name, w, h, s->sc.triangle_count);
    if (ri->rel_stderr >= 0)
        fprintf(g_out, "Reference: %d strata per side, %d passes, mean rel stderr %.4f%s.\n\n",
                g_ref_strata, g_ref_passes, ri->rel_stderr, ri->cached ? " (cached)" : "");
    fprintf(g_out, "| config | median ms | light | voxelize | coarse | gbuffer | gather | filter "
                   "| GPU MB | B/px | recv rel_rmse | recv bias | rel_rmse (image) | relmse | psnr dB "
                   "| rel_rmse shadow | time / brute | time / unshadowed | error / brute "
                   "| Pareto |\n");
    fprintf(g_out, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:"
                   "|---:|---:|---:|:-:|\n");
    for (int i = 0; i < n; i++) {
        const run *r = &rows[i].r;
        char psnr[32], tb[32] = "-", tu[32] = "-", eb[32] = "-", sh[32] = "-", rr[32], rb[32];
        fmt_num(psnr, sizeof psnr, r->all.psnr, "%.2f");
        fmt_num(rr, sizeof rr, r->recv.rel_rmse, "%.4f");
        fmt_num(rb, sizeof rb, r->recv.bias, "%+.4f");
        if (brute >= 0) {
            snprintf(tb, sizeof tb, "%.3f", r->ms / rows[brute].r.ms);
            if (rows[brute].r.recv.rel_rmse > 0)
                snprintf(eb, sizeof eb, "%.2f", r->recv.rel_rmse / rows[brute].r.recv.rel_rmse);
        }
        if (unsh >= 0) snprintf(tu, sizeof tu, "%.2f", r->ms / rows[unsh].r.ms);
        if (r->shadow_pixels > 0) fmt_num(sh, sizeof sh, r->shadow.rel_rmse, "%.4f");
        fprintf(g_out,
                "| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %s | %s | %.4f "
                "| %.5f | %s | %s | %s | %s | %s | %s |\n",
                rows[i].cfg, r->ms, r->light, r->vox, r->coarse, r->gbuf, r->gather, r->filter,
                r->gpu_mb, r->gpu_bpp, rr, rb, r->all.rel_rmse, r->all.relmse, psnr, sh, tb, tu, eb,
                on_front(rows, n, i) ? "yes" : "");
        /* columns: scene size config median_ms recv_rel_rmse on_front recv_bias rel_rmse */
        if (g_dat)
            fprintf(g_dat, "%s %dx%d %s %.4f %.6f %d %.6f %.6f\n", s->name, w, h, rows[i].cfg,
                    r->ms, r->recv.rel_rmse, on_front(rows, n, i), r->recv.bias,
                    r->all.rel_rmse);
    }
    fprintf(g_out, "\nReceivers: %ld pixels (surfaces some light can reach; background, the "
                   "lights' own pixels and surfaces facing away from every light left out).\n",
            receivers);
    if (n && rows[0].r.shadow_pixels >= 0 && unsh >= 0)
        fprintf(g_out, "\nShadow mask: %d pixels where the reference is < 70%% of the unshadowed "
                       "render.\n",
                rows[0].r.shadow_pixels);
    fflush(g_out);
}

/* least-squares slope of log y against log x */
static double slope(const double *x, const double *y, int n) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) {
        double a = log(x[i]), b = log(y[i]);
        sx += a;
        sy += b;
        sxx += a * a;
        sxy += a * b;
    }
    double den = n * sxx - sx * sx;
    return den != 0 ? (n * sxy - sx * sy) / den : NAN;
}

static int split(char *s, char **out, int max) {
    int n = 0;
    for (char *t = strtok(s, ","); t && n < max; t = strtok(NULL, ",")) out[n++] = t;
    return n;
}

static void usage(void) {
    fprintf(stderr, "usage: bench [--context KIND] [--sizes WxH,...] [--configs A,B,...] "
                    "[--scenes A,B,...] [--warmup N] [--frames N] [--ref-strata N] "
                    "[--ref-passes N] [--no-scaling] [--no-skiprows] [--cache DIR] [--dump DIR] "
                    "[--highpoly-dir DIR] [--title TEXT] --out FILE\n");
}

int main(int argc, char **argv) {
    char err[512] = "", sizes_s[256] = "320x180,640x360",
         cfgs_s[256] = "brute,paper,fast,default,high,default-ratio,high-noratio,unshadowed",
         scenes_s[256] = "demo,dynamic,highpoly,quad_light,box_shadow,wall,lobby";
    const char *out_path = NULL, *ctx_name = "surfaceless", *hp_dir = "build/bench/scenes",
               *title = "alvis benchmark";
    int scaling = 1, skiprows = 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--no-scaling")) { scaling = 0; continue; }
        if (!strcmp(a, "--no-skiprows")) { skiprows = 0; continue; }
        if (!v) { usage(); return 2; }
        i++;
        if (!strcmp(a, "--out")) out_path = v;
        else if (!strcmp(a, "--context")) ctx_name = v;
        else if (!strcmp(a, "--sizes")) snprintf(sizes_s, sizeof sizes_s, "%s", v);
        else if (!strcmp(a, "--configs")) snprintf(cfgs_s, sizeof cfgs_s, "%s", v);
        else if (!strcmp(a, "--scenes")) snprintf(scenes_s, sizeof scenes_s, "%s", v);
        else if (!strcmp(a, "--warmup")) g_warmup = atoi(v);
        else if (!strcmp(a, "--frames")) g_frames = atoi(v);
        else if (!strcmp(a, "--ref-strata")) g_ref_strata = atoi(v);
        else if (!strcmp(a, "--ref-passes")) g_ref_passes = atoi(v);
        else if (!strcmp(a, "--cache")) g_cache = v;
        else if (!strcmp(a, "--dump")) g_dump = v;
        else if (!strcmp(a, "--highpoly-dir")) hp_dir = v;
        else if (!strcmp(a, "--title")) title = v;
        else { usage(); return 2; }
    }
    if (!out_path || g_warmup < 0 || g_frames < 1 || g_frames > MAXF || g_ref_strata < 1 ||
        g_ref_passes < 2) {
        usage();
        return 2;
    }
    int kind = alvis_context_kind_parse(ctx_name);
    if (kind < 0) { usage(); return 2; }
    char *size_v[8], *cfg_v[MAXCFG], *scene_v[8];
    int nsize = split(sizes_s, size_v, 8), ncfg = split(cfgs_s, cfg_v, MAXCFG),
        nscene = split(scenes_s, scene_v, 8);
    int ws[8], hs[8];
    for (int i = 0; i < nsize; i++)
        if (sscanf(size_v[i], "%dx%d", &ws[i], &hs[i]) != 2 || ws[i] < 1 || hs[i] < 1) {
            usage();
            return 2;
        }
    cfg cfgs[MAXCFG];
    for (int i = 0; i < ncfg; i++) {
        cfgs[i].name = cfg_v[i];
        if (!make_cfg(cfg_v[i], &cfgs[i].d)) {
            fprintf(stderr, "bench: unknown configuration %s\n", cfg_v[i]);
            return 2;
        }
    }
    mkdir(g_cache, 0777);

    alvis_context *ctx = NULL;
    if (alvis_context_create((alvis_context_kind)kind, &ctx, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "bench: %s\n", err);
        return 1;
    }
    if (alvis_video_open("data/video/demo.mp4", &g_video, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "bench: %s\n", err);
        return 1;
    }
    {
        alvis_video_info vi;
        alvis_video_get_info(g_video, &vi);
        g_video_frames = vi.frame_count;
    }
    static char hp_path[1024];
    snprintf(hp_path, sizeof hp_path, "%s/highpoly_116.gltf", hp_dir);
    bscene all[8] = {
        {"demo", "data/scenes/demo.gltf", KIND_VIDEO, {0}, {{0}, 0, 0, 0}, {0, 0}, NULL},
        {"dynamic", "data/scenes/demo.gltf", KIND_DYNAMIC, {0}, {{0}, 0, 0, 0}, {0, 0}, NULL},
        {"highpoly", hp_path, KIND_STATIC, {0}, {{0}, 0, 0, 0}, {0, 0}, NULL},
        {"quad_light", "data/scenes/quad_light.gltf", KIND_STATIC, {0}, {{0}, 0, 0, 0}, {0, 0}, NULL},
        {"box_shadow", "data/scenes/box_shadow.gltf", KIND_STATIC, {0}, {{0}, 0, 0, 0}, {0, 0}, NULL},
        /* issue 19: the demo's screen as a 3x3 wall (one video across it), 16 screens */
        {"wall", "data/scenes/demo_wall.gltf", KIND_VIDEO, {0}, {{0}, 0, 0, 0}, {0, 0}, NULL},
        {"lobby", "data/scenes/demo_lobby.gltf", KIND_VIDEO, {0}, {{0}, 0, 0, 0}, {0, 0}, NULL},
        /* issue 15: the demo's view in a scene three times as wide (its floor runs on to 24 m
         * outside the walls): the voxel cell three times the demo's */
        {"hall", "data/scenes/demo_hall.gltf", KIND_VIDEO, {0}, {{0}, 0, 0, 0}, {0, 0}, NULL},
    };
    bscene *scenes[8];
    for (int i = 0; i < nscene; i++) {
        scenes[i] = NULL;
        for (int j = 0; j < (int)(sizeof all / sizeof all[0]); j++)
            if (!strcmp(scene_v[i], all[j].name)) scenes[i] = &all[j];
        if (!scenes[i]) {
            fprintf(stderr, "bench: unknown scene %s\n", scene_v[i]);
            return 2;
        }
        if (!load_scene(scenes[i], err, sizeof err)) {
            fprintf(stderr, "bench: %s\n", err);
            return 1;
        }
    }

    char tmp_path[1100];
    snprintf(tmp_path, sizeof tmp_path, "%s.tmp", out_path);
    g_out = fopen(tmp_path, "w");
    char dat_path[1100];
    snprintf(dat_path, sizeof dat_path, "%s/pareto.dat", g_cache);
    g_dat = fopen(dat_path, "w");
    if (!g_out || !g_dat) {
        fprintf(stderr, "bench: %s: cannot write\n", g_out ? dat_path : tmp_path);
        return 1;
    }
    {
        struct utsname u;
        char cpu[256] = "unknown CPU", line[512], date[64];
        FILE *f = fopen("/proc/cpuinfo", "r");
        int cores = 0;
        while (f && fgets(line, sizeof line, f)) {
            if (!strncmp(line, "model name", 10)) {
                char *c = strchr(line, ':');
                if (c) {
                    snprintf(cpu, sizeof cpu, "%s", c + 2);
                    cpu[strcspn(cpu, "\n")] = 0;
                }
                cores++;
            }
        }
        if (f) fclose(f);
        time_t t = time(NULL);
        strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", gmtime(&t));
        uname(&u);
        fprintf(g_out, "# %s\n\nGenerated by `make bench` (tests/bench/bench.c via tests/bench/run.sh)"
                       " on %s.\n\n", title, date);
        fprintf(g_out, "- Machine: %s, %d logical CPUs, %s %s\n", cpu, cores, u.sysname, u.release);
        fprintf(g_out, "- Driver: %s\n", alvis_context_describe(ctx));
        fprintf(g_out, "- Frames: %d warm-up + %d measured per configuration (a fresh renderer "
                       "each; per scene and size every configuration but brute rendered "
                       "interleaved, a frame of each in turn, so their times share the machine's "
                       "load; brute alone, 2 frames); times are medians of glFinish-bracketed "
                       "wall time (ms); GPU MB from alvis_renderer_gpu_bytes (MiB, the scene's buffers "
                       "included), B/px the memory plan's per-size bytes a pixel "
                       "(alvis_renderer_memory_plan); peak RSS per configuration in the memory "
                       "table (bench_memory).\n", g_warmup,
                g_frames);
        fprintf(g_out, "- Errors: the last measured frame against the Embree reference of the same "
                       "state (alvis_image_compare). Headline: recv rel_rmse and recv bias "
                       "(mean(test - ref) / mean(ref)) over the receivers, the pixels whose "
                       "primary ray hits a surface some light can reach (alvis_receiver_mask; "
                       "background, the lights' own pixels and surfaces facing away from every "
                       "light, all exact in every renderer, left out); "
                       "rel_rmse (image), relmse and psnr over the whole image; rel_rmse shadow = "
                       "over the pixels where the reference is < 70%% of the unshadowed render.\n");
        fprintf(g_out, "- Scenes: demo = demo.gltf with data/video/demo.mp4 on the screen (%dx%d "
                       "light texture, a new video frame every frame); dynamic = the same with "
                       "the sphere and the small box moved every frame; highpoly = "
                       "`mkscene --highpoly DIR 116`; quad_light, box_shadow = the closed-form "
                       "scenes (static: the camera is re-set every frame so each frame renders "
                       "in full, voxel grid cached).\n",
                LIGHT_W, LIGHT_H);
        fprintf(g_out, "- Configurations: brute = tile 1x1, NO_COARSE, NO_FILTER; paper = tile "
                       "4x4, voxel_res 64, coarse, NO_RATIO; fast/default/high = the presets "
                       "(core/alvis_render.h: the ratio estimator in default and high); default-ratio = default + "
                       "RATIO; high-noratio = high + NO_RATIO; unshadowed = "
                       "NO_SHADOWS.\n");
        fflush(g_out);
    }

    size_t maxpix = 0;
    for (int i = 0; i < nsize; i++)
        if ((size_t)ws[i] * (size_t)hs[i] > maxpix) maxpix = (size_t)ws[i] * (size_t)hs[i];
    float *ref = malloc(maxpix * 12), *mask = malloc(maxpix * 12), *rmask = malloc(maxpix * 12);
    float **imgs = malloc(sizeof(float *) * (size_t)ncfg);
    row *rows = malloc(sizeof(row) * (size_t)ncfg);
    if (!ref || !mask || !rmask || !imgs || !rows) return 1;
    for (int c = 0; c < ncfg; c++) {
        imgs[c] = malloc(maxpix * 12);
        if (!imgs[c]) return 1;
    }
    double t_start = now_ms();
    fprintf(g_out, "\n## Run time against error\n");
    for (int si = 0; si < nscene; si++) {
        bscene *s = scenes[si];
        for (int zi = 0; zi < nsize; zi++) {
            int w = ws[zi], h = hs[zi], unsh = -1;
            refinfo ri;
            err[0] = 0;
            if (!reference(s, w, h, ref, &ri, err, sizeof err)) {
                fprintf(stderr, "bench: reference %s: %s\n", s->name, err);
                return 1;
            }
            long receivers = receiver_mask(s, &s->cam, g_warmup + g_frames - 1, w, h, rmask);
            if (receivers < 0) {
                fprintf(stderr, "bench: receiver mask %s: out of memory\n", s->name);
                return 1;
            }
            /* brute (slow: fewer measured frames, the same last state) alone, then every other
             * configuration interleaved, a frame of each in turn, so their times compare under
             * the same machine load */
            mjob jobs[MAXCFG];
            int nj = 0;
            for (int c = 0; c < ncfg; c++) {
                rows[c].cfg = cfgs[c].name;
                err[0] = 0;
                if (!strcmp(cfgs[c].name, "brute")) {
                    fprintf(stderr, "bench: %s %dx%d brute ...", s->name, w, h);
                    int nf = g_frames > 2 ? 2 : g_frames;
                    int nw = nf < g_frames && g_warmup > 1 ? 1 : g_warmup;
                    if (!measure(s, &cfgs[c].d, w, h, g_warmup + g_frames - nf - nw, nw, nf, 0,
                                 imgs[c], &rows[c].r, err, sizeof err)) {
                        fprintf(stderr, "\nbench: %s brute: %s\n", s->name, err);
                        return 1;
                    }
                    fprintf(stderr, " %.1f ms\n", rows[c].r.ms);
                } else {
                    mjob j = {s, cfgs[c].d, 0, imgs[c], &rows[c].r};
                    jobs[nj++] = j;
                }
            }
            fprintf(stderr, "bench: %s %dx%d, %d configurations interleaved ...", s->name, w, h, nj);
            if (nj && !measure_set(jobs, nj, w, h, 0, g_warmup, g_frames, err, sizeof err)) {
                fprintf(stderr, "\nbench: %s: %s\n", s->name, err);
                return 1;
            }
            fprintf(stderr, " done\n");
            for (int c = 0; c < ncfg; c++) {
                if (g_dump) {
                    char p[1200];
                    snprintf(p, sizeof p, "%s/%s_%dx%d_%s.png", g_dump, s->name, w, h,
                             cfgs[c].name);
                    alvis_png_write(p, imgs[c], w, h, err, sizeof err);
                    snprintf(p, sizeof p, "%s/%s_%dx%d_ref.png", g_dump, s->name, w, h);
                    alvis_png_write(p, ref, w, h, err, sizeof err);
                }
                alvis_image_compare(imgs[c], ref, NULL, w, h, &rows[c].r.all);
                alvis_image_compare(imgs[c], ref, rmask, w, h, &rows[c].r.recv);
                if (!strcmp(cfgs[c].name, "unshadowed")) unsh = c;
            }
            int cnt = -1;
            if (unsh >= 0) shadow_mask(ref, imgs[unsh], w, h, mask, &cnt);
            for (int c = 0; c < ncfg; c++) {
                rows[c].r.shadow_pixels = cnt;
                if (cnt > 0) alvis_image_compare(imgs[c], ref, mask, w, h, &rows[c].r.shadow);
            }
            table(s, w, h, rows, ncfg, &ri, receivers);
        }
    }

    bscene *demo = NULL, *dyn = NULL;
    for (int i = 0; i < nscene; i++) {
        if (!strcmp(scenes[i]->name, "demo")) demo = scenes[i];
        if (!strcmp(scenes[i]->name, "dynamic")) dyn = scenes[i];
    }
    if (skiprows && demo && dyn) {
        /* issue 7: skipping work that did not change, in one run */
        int w = ws[nsize - 1], h = hs[nsize - 1];
        alvis_renderer_desc d;
        run rs[5];
        make_cfg("default", &d);
        fprintf(stderr, "bench: skip rows at %dx%d ...\n", w, h);
        /* more frames than the other tables: these are ratios of medians on a noisy machine */
        int nf = g_frames < 7 ? 7 : g_frames;
        if (nf > MAXF) nf = MAXF;
        alvis_renderer_desc dn = d;
        dn.flags |= ALVIS_FLAG_NO_SKIP;
        /* rows 1-3 interleaved frame by frame, rows 4-5 likewise: a ratio within a group is
         * of frames rendered under the same load */
        mjob g1[3] = {{demo, d, 0, NULL, &rs[0]}, {demo, dn, 0, NULL, &rs[1]},
                      {dyn, d, 0, NULL, &rs[2]}};
        mjob g2[2] = {{demo, d, 1, NULL, &rs[3]}, {demo, dn, 1, NULL, &rs[4]}};
        int ok = measure_set(g1, 3, w, h, 0, g_warmup, nf, err, sizeof err) &&
                 measure_set(g2, 2, w, h, 0, 1, nf, err, sizeof err);
        if (!ok) {
            fprintf(stderr, "bench: skip rows: %s\n", err);
            return 1;
        }
        static const char *names[5] = {
            "static geometry, playing video (grid, classes, visibility and G-buffer cached; VPLs reselected)",
            "the same with NO_SKIP (everything recomputed)",
            "dynamic path (two objects moved every frame, video playing)",
            "nothing changed (frame_reused)",
            "nothing changed with NO_SKIP (a full frame)"};
        fprintf(g_out, "\n## Skipping unchanged work (issue 7), default config, %dx%d, demo scene\n\n",
                w, h);
        fprintf(g_out, "Counts are over the %d measured frames (the nothing-changed rows: after "
                       "one full frame, %d renders with no change). Rows 1-3 are rendered "
                       "interleaved, a frame of each in turn (a renderer each), and rows 4-5 "
                       "likewise, so the ratios compare frames under the same machine load.\n\n",
                nf, nf);
        fprintf(g_out, "| case | median ms | light | voxelize | coarse | gbuffer | gather | filter | "
                       "voxelized | classified | VPLs reselected | vis cached | G-buffer kept | "
                       "frame_reused | time / row 2 |\n");
        fprintf(g_out, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        for (int i = 0; i < 5; i++) {
            const run *r = &rs[i];
            double base = i < 3 ? rs[1].ms : rs[4].ms;
            fprintf(g_out, "| %d. %s | %.2f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %d | %d | "
                           "%d | %d | %d | %d | %.3f |\n",
                    i + 1, names[i], r->ms, r->light, r->vox, r->coarse, r->gbuf, r->gather,
                    r->filter, r->voxelized, r->classified, r->reselected, r->vis_cached,
                    r->gbuf_kept, r->reused, r->ms / base);
        }
        fprintf(g_out, "\n(time / row 2 for rows 1-3; rows 4-5 against row 5.)\n\n");
        fprintf(g_out, "Static scene with a playing video against the dynamic path: %.2fx cheaper "
                       "per frame (row 3 / row 1; target 5x). Nothing changed: %.3f%% of a full "
                       "frame (row 4 / row 5; target under 1%%).\n",
                rs[2].ms / rs[0].ms, 100.0 * rs[3].ms / rs[4].ms);
        fflush(g_out);
    }

    if (skiprows && demo && dyn) {
        /* issue 7: progressive refinement against full quality, in one run */
        int w = ws[nsize - 1], h = hs[nsize - 1];
        size_t np = (size_t)w * (size_t)h;
        enum { K = 4, REPS = 3 };
        alvis_renderer_desc d;
        refinfo ri;
        run rf[2];
        float *img2 = malloc(np * 12);
        if (!img2 || !reference(dyn, w, h, ref, &ri, err, sizeof err)) {
            fprintf(stderr, "bench: refine rows: %s\n", img2 ? err : "out of memory");
            return 1;
        }
        fprintf(stderr, "bench: refine rows at %dx%d ...\n", w, h);
        make_cfg("default", &d);
        alvis_renderer_desc dk = d;
        dk.refine_steps = K;
        mjob g[2] = {{dyn, d, 0, imgs[0], &rf[0]}, {dyn, dk, 0, img2, &rf[1]}};
        int ok = measure_set(g, 2, w, h, 0, g_warmup, g_frames, err, sizeof err);
        d = dk;
        alvis_compare_result e_full, e_ref, e_vs;
        if (ok && receiver_mask(dyn, &dyn->cam, g_warmup + g_frames - 1, w, h, rmask) < 0) {
            snprintf(err, sizeof err, "receiver mask: out of memory");
            ok = 0;
        }
        if (ok) {
            alvis_image_compare(imgs[0], ref, rmask, w, h, &e_full);
            alvis_image_compare(img2, ref, rmask, w, h, &e_ref);
            alvis_image_compare(img2, imgs[0], rmask, w, h, &e_vs);
        }
        /* the static demo with its video playing: after a camera move, frame by frame, a
         * refining renderer against a full-quality one (each frame's image compared); REPS
         * moves, medians per frame */
        double tr[K + 1][REPS], tq[K + 1][REPS], er[K + 1][REPS];
        int step[K + 1] = {0};
        alvis_renderer *rr = NULL, *rq = NULL;
        alvis_renderer_desc dq;
        make_cfg("default", &dq);
        if (ok && (alvis_renderer_create(&d, &rr) != ALVIS_OK ||
                   alvis_renderer_create(&dq, &rq) != ALVIS_OK ||
                   alvis_renderer_set_scene(rr, &demo->sc) != ALVIS_OK ||
                   alvis_renderer_set_scene(rq, &demo->sc) != ALVIS_OK)) {
            snprintf(err, sizeof err, "renderer: %s", rr ? alvis_renderer_last_error(rr) : "create");
            ok = 0;
        }
        int fno = 0;
        for (int rep = -1; ok && rep < REPS; rep++) { /* rep -1: warm-up (every program once) */
            alvis_camera c = demo->cam;
            c.world[12] += 0.02f * (float)(rep + 1);
            ok = alvis_renderer_set_camera(rr, &c) == ALVIS_OK &&
                 alvis_renderer_set_camera(rq, &c) == ALVIS_OK &&
                 (rep < 0 || receiver_mask(demo, &c, 0, w, h, rmask) >= 0);
            for (int f = 0; ok && f <= K; f++, fno++) {
                alvis_frame_stats sr, sq;
                ok = apply_state(demo, rr, fno, err, sizeof err) == ALVIS_OK &&
                     apply_state(demo, rq, fno, err, sizeof err) == ALVIS_OK &&
                     alvis_renderer_render(rr, 0, 0, 0, w, h, &sr) == ALVIS_OK &&
                     alvis_renderer_render(rq, 0, 0, 0, w, h, &sq) == ALVIS_OK &&
                     alvis_renderer_read_linear(rr, img2, np * 3) == ALVIS_OK &&
                     alvis_renderer_read_linear(rq, imgs[0], np * 3) == ALVIS_OK;
                if (!ok || rep < 0) continue;
                alvis_compare_result cr;
                alvis_image_compare(img2, imgs[0], rmask, w, h, &cr);
                tr[f][rep] = sr.ms_total;
                tq[f][rep] = sq.ms_total;
                er[f][rep] = cr.rel_rmse;
                step[f] = sr.refine_done;
            }
        }
        if (ok) {
            fprintf(g_out, "\n## Progressive refinement (issue 7), default config, %dx%d\n\n", w, h);
            fprintf(g_out, "refine_steps %d: a frame after a camera, geometry or VPL-position change "
                           "marches a quarter of each pixel's VPLs, each later frame the next "
                           "quarter; frame %d equals full quality bit for bit. Dynamic scene "
                           "(objects moving every frame, so every frame is a step-1 frame), "
                           "medians of %d frames, the two rendered interleaved:\n\n", K, K,
                    g_frames);
            fprintf(g_out, "| case | median ms | gather | recv rel_rmse vs reference | recv bias "
                           "| recv rel_rmse vs full quality | time / full quality |\n"
                           "|---|---:|---:|---:|---:|---:|---:|\n");
            fprintf(g_out, "| full quality every frame | %.1f | %.1f | %.4f | %+.4f | 0 | 1.000 |\n",
                    rf[0].ms, rf[0].gather, e_full.rel_rmse, e_full.bias);
            fprintf(g_out, "| refine_steps %d (step 1 of %d) | %.1f | %.1f | %.4f | %+.4f | %.4f "
                           "| %.3f |\n",
                    K, K, rf[1].ms, rf[1].gather, e_ref.rel_rmse, e_ref.bias, e_vs.rel_rmse,
                    rf[1].ms / rf[0].ms);
            fprintf(g_out, "\nStatic demo with its video playing (a new video frame every frame), "
                           "after a camera move: medians over %d moves.\n\n", REPS);
            fprintf(g_out, "| frame after the move | refining: ms | step | recv rel_rmse vs full "
                           "quality | full quality: ms |\n|---:|---:|---:|---:|---:|\n");
            for (int f = 0; f <= K; f++)
                fprintf(g_out, "| %d | %.1f | %d/%d | %.4f | %.1f |\n", f + 1, median(tr[f], REPS),
                        step[f], K, median(er[f], REPS), median(tq[f], REPS));
            fflush(g_out);
        }
        alvis_renderer_destroy(rr);
        alvis_renderer_destroy(rq);
        free(img2);
        if (!ok) {
            fprintf(stderr, "bench: refine rows: %s\n", err);
            return 1;
        }
    }

    if (skiprows) {
        /* issue 7: a small mesh moving over a high-polygon static scene, the static meshes'
         * voxels kept (the moving mesh flagged dynamic) against re-voxelizing everything (not
         * flagged), interleaved frame by frame */
        bscene hp;
        char p[1100];
        memset(&hp, 0, sizeof hp);
        snprintf(p, sizeof p, "%s/highpoly_116.gltf", hp_dir);
        hp.name = "highpoly";
        hp.path = p;
        hp.kind = KIND_STATIC;
        int floor_mesh = -1;
        if (!load_scene(&hp, err, sizeof err) || (floor_mesh = find_mesh(&hp.sc, "floor")) < 0) {
            fprintf(stderr, "bench: kept-voxel rows: %s (skipped)\n", floor_mesh < 0 ? "no floor" : err);
        } else {
            enum { NF = 5 };
            alvis_renderer *rv[2] = {NULL, NULL};
            double vt[2][NF], vv[2][NF];
            uint32_t tris[2] = {0, 0};
            int ok = 1, same = 1;
            float *im[2] = {malloc((size_t)320 * 180 * 12), malloc((size_t)320 * 180 * 12)};
            alvis_renderer_desc d;
            make_cfg("default", &d);
            for (int k = 0; k < 2 && ok; k++) {
                hp.sc.meshes[floor_mesh].dynamic = k;
                ok = im[k] && alvis_renderer_create(&d, &rv[k]) == ALVIS_OK &&
                     alvis_renderer_set_scene(rv[k], &hp.sc) == ALVIS_OK &&
                     alvis_renderer_set_camera(rv[k], &hp.cam) == ALVIS_OK;
            }
            fprintf(stderr, "bench: kept-voxel rows (%u triangles) ...\n", hp.sc.triangle_count);
            for (int f = 0; ok && f < 1 + NF; f++)
                for (int k = 0; ok && k < 2; k++) {
                    /* the floor lifted by 1..3 cm: inside the scene's bounds */
                    float xf[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0.01f * (float)(1 + f % 3), 0, 1};
                    alvis_frame_stats fs;
                    ok = alvis_renderer_set_mesh_transform(rv[k], (uint32_t)floor_mesh, xf) == ALVIS_OK &&
                         alvis_renderer_render(rv[k], 0, 0, 0, 320, 180, &fs) == ALVIS_OK &&
                         alvis_renderer_read_linear(rv[k], im[k], (size_t)320 * 180 * 3) == ALVIS_OK;
                    if (!ok || f == 0) continue;
                    vt[k][f - 1] = fs.ms_total;
                    vv[k][f - 1] = fs.ms_voxelize;
                    tris[k] = fs.triangles_voxelized;
                    if (k == 1) same = same && !memcmp(im[0], im[1], (size_t)320 * 180 * 12);
                }
            if (ok) {
                fprintf(g_out, "\n## Static voxels kept under a moving mesh (issue 7), default "
                               "config, 320x180, highpoly_116\n\n%u triangles; the 2-triangle "
                               "floor lifted by 1-3 cm every frame (inside the scene's bounds, so "
                               "the grid holds), %d frames each, the two rendered interleaved. "
                               "Images identical: %s.\n\n",
                        hp.sc.triangle_count, NF, same ? "yes" : "NO");
                fprintf(g_out, "| case | median ms | voxelize | triangles voxelized | time / row 1 "
                               "|\n|---|---:|---:|---:|---:|\n");
                double t0 = median(vt[0], NF), v0 = median(vv[0], NF);
                double t1 = median(vt[1], NF), v1 = median(vv[1], NF);
                fprintf(g_out, "| floor not flagged dynamic (the whole grid re-voxelized) | %.1f | "
                               "%.1f | %u | 1.000 |\n", t0, v0, tris[0]);
                fprintf(g_out, "| floor flagged dynamic (static voxels copied, the floor on top) "
                               "| %.1f | %.1f | %u | %.3f |\n", t1, v1, tris[1], t1 / t0);
                fflush(g_out);
            }
            for (int k = 0; k < 2; k++) {
                alvis_renderer_destroy(rv[k]);
                free(im[k]);
            }
            alvis_scene_free(&hp.sc);
            if (!ok) {
                fprintf(stderr, "bench: kept-voxel rows: renderer failed\n");
                return 1;
            }
        }
    }

    if (scaling && dyn) {
        /* exponents: frame time ~ x^k, least-squares on log-log; default config, dynamic scene
         * (voxelization and classification every frame), fewer frames per point */
        int fr = g_frames < 2 ? g_frames : 2;
        double x[8], y[8];
        run r;
        alvis_renderer_desc d;
        fprintf(g_out, "\n## Scaling (default config unless noted; exponent k of time ~ x^k, a "
                       "least-squares fit of log time on log x; %d frames per point)\n\n", fr);
        fprintf(g_out, "| variable | points (x: median ms) | exponent |\n|---|---|---:|\n");
        struct { const char *name; int n; int v[6]; } ser[3] = {
            {"pixels (dynamic scene; 160x90 .. 640x360)", 3, {160, 320, 640}},
            {"VPLs per light (dynamic, 320x180)", 4, {64, 128, 256, 512}},
            {"voxel_res (dynamic, 320x180; voxels ~ res^3)", 3, {32, 64, 128}},
        };
        for (int k = 0; k < 3; k++) {
            char pts[512] = "";
            for (int i = 0; i < ser[k].n; i++) {
                int w = 320, h = 180;
                make_cfg("default", &d);
                if (k == 0) {
                    w = ser[k].v[i];
                    h = w * 9 / 16;
                    x[i] = (double)w * h;
                } else if (k == 1) {
                    d.vpls = ser[k].v[i];
                    x[i] = d.vpls;
                } else {
                    d.voxel_res = ser[k].v[i];
                    x[i] = d.voxel_res;
                }
                fprintf(stderr, "bench: scaling %s %d ...\n", ser[k].name, ser[k].v[i]);
                if (!measure(dyn, &d, w, h, 0, 1, fr, 0, NULL, &r, err, sizeof err)) {
                    fprintf(stderr, "bench: scaling: %s\n", err);
                    return 1;
                }
                y[i] = r.ms;
                snprintf(pts + strlen(pts), sizeof pts - strlen(pts), "%s%.0f: %.1f",
                         i ? ", " : "", x[i], y[i]);
            }
            fprintf(g_out, "| %s | %s | %.2f |\n", ser[k].name, pts, slope(x, y, ser[k].n));
            fflush(g_out);
        }
        /* triangles: highpoly scenes of growing tessellation, NO_SKIP so the voxelization
         * (and everything else) runs every frame */
        {
            static const int sl[3] = {28, 58, 116};
            char pts[512] = "";
            int n = 0;
            for (int i = 0; i < 3; i++) {
                bscene hp;
                char p[1100];
                memset(&hp, 0, sizeof hp);
                snprintf(p, sizeof p, "%s/highpoly_%d.gltf", hp_dir, sl[i]);
                hp.name = "highpoly";
                hp.path = p;
                hp.kind = KIND_STATIC;
                if (!load_scene(&hp, err, sizeof err)) {
                    fprintf(stderr, "bench: scaling: %s (skipped)\n", err);
                    continue;
                }
                make_cfg("default", &d);
                d.flags |= ALVIS_FLAG_NO_SKIP;
                fprintf(stderr, "bench: scaling triangles %u ...\n", hp.sc.triangle_count);
                if (!measure(&hp, &d, 320, 180, 0, 1, fr, 0, NULL, &r, err, sizeof err)) {
                    fprintf(stderr, "bench: scaling: %s\n", err);
                    return 1;
                }
                x[n] = hp.sc.triangle_count;
                y[n] = r.ms;
                snprintf(pts + strlen(pts), sizeof pts - strlen(pts), "%s%.0f: %.1f (vox %.1f, "
                         "gbuf %.1f)", n ? ", " : "", x[n], y[n], r.vox, r.gbuf);
                n++;
                alvis_scene_free(&hp.sc);
            }
            if (n >= 2)
                fprintf(g_out, "| triangles (highpoly_{28,58,116}, 320x180, NO_SKIP) | %s | %.2f |\n",
                        pts, slope(x, y, n));
        }
    }
    fprintf(g_out, "\nBenchmark wall time: %.0f s (references included unless cached).\n",
            (now_ms() - t_start) * 1e-3);
    fclose(g_dat);
    if (fclose(g_out) != 0 || rename(tmp_path, out_path) != 0) {
        fprintf(stderr, "bench: %s: cannot write\n", out_path);
        return 1;
    }
    fprintf(stderr, "bench: wrote %s and %s\n", out_path, dat_path);
    for (int c = 0; c < ncfg; c++) free(imgs[c]);
    free(imgs);
    free(rows);
    free(ref);
    free(mask);
    free(rmask);
    for (int i = 0; i < nscene; i++) {
        free(scenes[i]->orig_pos);
        alvis_scene_free(&scenes[i]->sc);
    }
    alvis_video_close(g_video);
    alvis_context_destroy(ctx);
    return 0;
}
