/* alvis benchmark: moving scenes (issue 14, item 6). Three sequences on the animated demo room,
 * each with its configurations interleaved frame by frame in this one process (a renderer per
 * configuration, every one getting the same state each frame), every measured frame compared
 * with the Embree reference of the same state (cached in CACHE/motion_*.pfm) over the receivers
 * (alvis_receiver_mask):
 *
 *   static   the pose of t = 0 held, camera still, the light's content changing smoothly (the
 *            demo video's content, alvis_video_demo_frame, one video frame per frame: a static
 *            room with a playing video);
 *   moving   the animation playing (t = f / fps), camera still, the video playing: incremental
 *            visibility against ALVIS_FLAG_NO_INCREMENTAL (images must be equal bit for bit);
 *   orbit    the pose of t = 0, the light content held, the camera orbiting (ORBIT_DEG per
 *            frame about the vertical through the point it looks at): every frame a full one.
 *
 * Flicker (every sequence, every configuration): the frame-to-frame differences of the
 * renderer, d_k = I_{k+1} - I_k, against the reference's, r_k = R_{k+1} - R_k, over the
 * receivers of both frames: flicker = sqrt(sum (d - r)^2 / sum r^2), pooled over the measured
 * pairs and channels. 0 is a renderer whose changes are the reference's; a renderer that never
 * changes scores 1. The reference's own noise enters r (its seed is fixed, so it is correlated
 * between frames; its size is the `ref noise` line). Not a test: it appends a report.
 *
 *   bench_motion [--scene data/scenes/demo_anim.gltf] [--size 640x360] [--warmup N]
 *                [--frames N] [--fps F] [--orbit-deg D] [--ref-strata N] [--ref-passes N]
 *                [--cache DIR] [--dump DIR] [--seqs static,moving,orbit] [--out results.md]
 * Exit 0 ok, 1 failure (or the incremental images differ), 2 usage. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "alvis.h"
#include "alvis_bvh.h"
#include "alvis_context.h"
#include "alvis_io.h"
#include "alvis_metrics.h"
#include "alvis_reference.h"
#include "alvis_video.h"

#define MAXF 16
#define MAXC 6
#define MAXM 256 /* meshes */
#define LW 160 /* the light's texture, as in bench.c */
#define LH 90
#define VIDEO_FPS 24.0
#define VIDEO_FIRST 24 /* 1.0 s into the demo video: the band sweeping, clear of the dark interval */

enum { SEQ_STATIC, SEQ_MOVING, SEQ_ORBIT, NSEQ };
static const char *seq_name[NSEQ] = {"static", "moving", "orbit"};

typedef struct cfgdef {
    const char *name;
    alvis_renderer_desc d;
} cfgdef;

static float g_light[LW * LH * 3];
static alvis_image g_light_img = {LW, LH, g_light};
static int g_w = 640, g_h = 360, g_warmup = 1, g_frames = 4, g_strata = 16, g_passes = 4;
static double g_fps = 12.0, g_orbit_deg = 1.5;
static const char *g_cache = "build/bench", *g_dump = NULL;
static uint32_t g_seed;          /* the reference's seed (0: its default) */
static double g_noise[3] = {-1, -1, -1}; /* per sequence: the reference's own flicker */

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
static double median(const double *v, int n) {
    double t[MAXF];
    memcpy(t, v, (size_t)n * sizeof *t);
    qsort(t, (size_t)n, sizeof *t, cmp_d);
    return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

static void make_cfg(const char *name, alvis_renderer_desc *d) {
    memset(d, 0, sizeof *d);
    if (!strcmp(name, "fast")) d->quality = ALVIS_QUALITY_FAST;
    else if (!strcmp(name, "high")) d->quality = ALVIS_QUALITY_HIGH;
    else if (!strcmp(name, "paper")) {
        d->tile_w = d->tile_h = 4;
        d->voxel_res = 64;
        d->filter = ALVIS_FILTER_PAPER;
    } else if (!strcmp(name, "default-full")) d->flags = ALVIS_FLAG_NO_INCREMENTAL;
    else if (!strcmp(name, "default-fstrict")) d->flags = ALVIS_FLAG_F_STRICT;
    else if (!strcmp(name, "default-mres1")) d->multires = 1; /* (gles/pass_multires.c) */
    else if (!strcmp(name, "default-mres2")) d->multires = 2;
    d->flags |= ALVIS_FLAG_PROFILE;
}

/* The camera c orbited by deg degrees about the world's vertical (y) through the point on its
 * view axis nearest the scene's centre. */
static alvis_camera orbit(const alvis_camera *c, const alvis_scene *sc, double deg) {
    alvis_camera o = *c;
    const float *m = c->world;
    float fwd[3] = {-m[8], -m[9], -m[10]}, pos[3] = {m[12], m[13], m[14]}, ctr[3], piv[3];
    float d = 0;
    for (int i = 0; i < 3; i++) ctr[i] = 0.5f * (sc->bounds_min[i] + sc->bounds_max[i]);
    for (int i = 0; i < 3; i++) d += (ctr[i] - pos[i]) * fwd[i];
    if (d < 0.1f) d = 0.1f;
    for (int i = 0; i < 3; i++) piv[i] = pos[i] + d * fwd[i];
    float a = (float)(deg * 3.14159265358979 / 180.0), ca = cosf(a), sa = sinf(a);
    for (int col = 0; col < 4; col++) { /* rotate the axes, and the position about the pivot */
        float x = m[col * 4], z = m[col * 4 + 2];
        if (col == 3) x -= piv[0], z -= piv[2];
        o.world[col * 4] = ca * x + sa * z;
        o.world[col * 4 + 2] = -sa * x + ca * z;
        if (col == 3) o.world[12] += piv[0], o.world[14] += piv[2];
    }
    return o;
}

typedef struct state {
    double t;          /* animation time */
    int64_t video;     /* demo video frame */
    alvis_camera cam;
} state;

static state seq_state(int seq, int f, const alvis_camera *base, const alvis_scene *sc) {
    state s;
    s.t = seq == SEQ_MOVING ? (double)f / g_fps : 0.0;
    s.video = VIDEO_FIRST + (seq == SEQ_ORBIT ? 0 : f);
    s.cam = seq == SEQ_ORBIT ? orbit(base, sc, g_orbit_deg * f) : *base;
    return s;
}

/* Poses the scene (and its light content) at s. */
static int pose_scene(alvis_scene *sc, alvis_scene_anim *anim, const state *s, char *err, size_t n) {
    if (alvis_scene_anim_apply(sc, anim, s->t, err, n) != ALVIS_OK) return 0;
    alvis_video_demo_frame(s->video, VIDEO_FPS, LW, LH, g_light);
    return 1;
}

/* The renderer gets the state: the meshes whose transform changed (moved[m]), the light
 * content, the camera when it changed (a set call marks its caches dirty even when equal). */
static int pose_renderer(alvis_renderer *r, const alvis_scene *sc, alvis_scene_anim *anim,
                         const state *s, const unsigned char *moved, int cam_changed) {
    for (uint32_t m = 0; m < sc->mesh_count; m++) {
        const float *xf = alvis_scene_anim_mesh_delta(anim, m);
        if (xf && moved[m] && alvis_renderer_set_mesh_transform(r, m, xf) != ALVIS_OK) return 0;
    }
    uint32_t mat = (uint32_t)sc->meshes[sc->lights[0].mesh].material;
    return alvis_renderer_set_material_light_pixels(r, mat, g_light, LW, LH) == ALVIS_OK &&
           (!cam_changed || alvis_renderer_set_camera(r, &s->cam) == ALVIS_OK);
}

/* Reference of the posed scene (cached by sequence and frame state f); 1 ok. */
static int reference(alvis_scene *sc, int seq, int f, const state *s, float *dest, double *secs,
                     int *cached, char *err, size_t n) {
    char path[1024];
    alvis_image im;
    snprintf(path, sizeof path, "%s/motion_%s_f%d_%dx%d_s%dp%d_fps%g_o%g%s.pfm", g_cache,
             seq_name[seq], f, g_w, g_h, g_strata, g_passes, g_fps, g_orbit_deg,
             g_seed ? "_seed2" : "");
    *cached = 0;
    if (alvis_pfm_read(path, &im, err, n) == ALVIS_OK) {
        int ok = im.width == g_w && im.height == g_h;
        if (ok) memcpy(dest, im.rgb, (size_t)g_w * (size_t)g_h * 12);
        alvis_image_free(&im);
        if (ok) {
            *cached = 1;
            return 1;
        }
    }
    alvis_reference_desc d;
    alvis_reference_stats rs;
    memset(&d, 0, sizeof d);
    d.width = g_w;
    d.height = g_h;
    d.strata = g_strata;
    d.passes = g_passes;
    d.camera = &s->cam;
    d.seed = g_seed;
    fprintf(stderr, "bench_motion: reference %s frame %d%s ...\n", seq_name[seq], f,
            g_seed ? " (another seed)" : "");
    if (alvis_reference_render(sc, &d, dest, NULL, &rs, err, n) != ALVIS_OK) return 0;
    *secs += rs.seconds;
    return alvis_pfm_write(path, dest, g_w, g_h, err, n) == ALVIS_OK;
}

static long receivers(const alvis_scene *sc, const alvis_camera *cam, float *mask) {
    alvis_bvh bvh;
    alvis_pixel_counts pc;
    size_t size = alvis_bvh_size(sc->triangle_count);
    void *mem = malloc(size ? size : 1);
    long rc = -1;
    if (mem && alvis_bvh_build(sc, mem, size, &bvh) == ALVIS_OK &&
        alvis_receiver_mask(&bvh, cam, g_w, g_h, mask, &pc) == ALVIS_OK)
        rc = (long)pc.receiver;
    free(mem);
    return rc;
}

static void dump_png(const char *name, const float *rgb) {
    char path[1024], err[256];
    if (!g_dump) return;
    snprintf(path, sizeof path, "%s/%s.png", g_dump, name);
    if (alvis_png_write(path, rgb, g_w, g_h, err, sizeof err) != ALVIS_OK)
        fprintf(stderr, "bench_motion: %s\n", err);
}

typedef struct result {
    double ms[MAXF], light[MAXF], vox[MAXF], coarse[MAXF], gbuf[MAXF], gather[MAXF], filter[MAXF];
    double rel[MAXF], bias[MAXF], listed[MAXF];
    double d_err, d_ref, d_test; /* flicker sums */
    int differ;          /* frames whose image differs from configuration 0's */
} result;

static float *g_img[MAXC][MAXF], *g_ref[MAXF], *g_mask[MAXF];

/* Runs sequence seq with configurations cfg[0..nc) interleaved; fills res. */
static int run_seq(int seq, const cfgdef *cfg, int nc, alvis_scene *sc, alvis_scene_anim *anim,
                   const alvis_camera *base, result *res, double *ref_secs, int *ref_cached,
                   char *err, size_t en) {
    alvis_renderer *r[MAXC] = {NULL};
    size_t px = (size_t)g_w * (size_t)g_h * 3;
    static float last_xf[MAXM][16];
    static unsigned char moved[MAXM];
    alvis_camera last_cam;
    int ok = sc->mesh_count <= MAXM;
    if (!ok) snprintf(err, en, "over %d meshes", MAXM);
    memset(&last_cam, 0, sizeof last_cam);
    memset(res, 0, sizeof *res * (size_t)nc);
    /* renderers get the imported scene (before any pose: the animation's deltas are from it) */
    for (int c = 0; ok && c < nc; c++) {
        alvis_renderer_desc d = cfg[c].d;
        ok = alvis_renderer_create(&d, &r[c]) == ALVIS_OK && alvis_renderer_set_scene(r[c], sc) == ALVIS_OK;
        if (!ok) snprintf(err, en, "%s: %s", cfg[c].name, r[c] ? alvis_renderer_last_error(r[c]) : "create failed");
    }
    for (int f = 0; ok && f < g_warmup + g_frames; f++) {
        state s = seq_state(seq, f, base, sc);
        if (!(ok = pose_scene(sc, anim, &s, err, en))) break;
        for (uint32_t m = 0; m < sc->mesh_count && m < MAXM; m++) {
            const float *xf = alvis_scene_anim_mesh_delta(anim, m);
            moved[m] = xf && (f == 0 || memcmp(xf, last_xf[m], sizeof last_xf[m]));
            if (xf) memcpy(last_xf[m], xf, sizeof last_xf[m]);
        }
        int cam_changed = f == 0 || memcmp(&s.cam, &last_cam, sizeof s.cam);
        last_cam = s.cam;
        int k = f - g_warmup;
        for (int c = 0; ok && c < nc; c++) {
            alvis_frame_stats st;
            if (!pose_renderer(r[c], sc, anim, &s, moved, cam_changed) ||
                alvis_renderer_render(r[c], 0, 0, 0, g_w, g_h, &st) != ALVIS_OK ||
                (k >= 0 && alvis_renderer_read_linear(r[c], g_img[c][k], px) != ALVIS_OK)) {
                snprintf(err, en, "%s: %s", cfg[c].name, alvis_renderer_last_error(r[c]));
                ok = 0;
                break;
            }
            if (k < 0) continue;
            res[c].ms[k] = st.ms_total;
            res[c].light[k] = st.ms_light;
            res[c].vox[k] = st.ms_voxelize;
            res[c].coarse[k] = st.ms_coarse;
            res[c].gbuf[k] = st.ms_gbuffer;
            res[c].gather[k] = st.ms_gather;
            res[c].filter[k] = st.ms_filter;
            res[c].listed[k] = st.f_listed;
        }
        if (!ok || k < 0) continue;
        if (!(ok = reference(sc, seq, f, &s, g_ref[k], ref_secs, ref_cached, err, en))) break;
        if (!(ok = receivers(sc, &s.cam, g_mask[k]) > 0)) snprintf(err, en, "no receivers");
        char name[128];
        snprintf(name, sizeof name, "%s_ref_%d", seq_name[seq], k);
        dump_png(name, g_ref[k]);
        for (int c = 0; ok && c < nc; c++) {
            alvis_compare_result cr;
            alvis_image_compare(g_img[c][k], g_ref[k], g_mask[k], g_w, g_h, &cr);
            res[c].rel[k] = cr.rel_rmse;
            res[c].bias[k] = cr.bias;
            res[c].differ += c > 0 && !memcmp(cfg[c].name, "default", 7) &&
                             !memcmp(cfg[0].name, "default", 7) && memcmp(g_img[c][k], g_img[0][k], px * 4);
            snprintf(name, sizeof name, "%s_%s_%d", seq_name[seq], cfg[c].name, k);
            dump_png(name, g_img[c][k]);
            if (k == 0) continue;
            for (size_t i = 0; i < px; i++) {
                if (g_mask[k][i] == 0.0f || g_mask[k - 1][i] == 0.0f) continue;
                double dr = (double)g_ref[k][i] - g_ref[k - 1][i];
                double dt = (double)g_img[c][k][i] - g_img[c][k - 1][i];
                res[c].d_err += (dt - dr) * (dt - dr);
                res[c].d_ref += dr * dr;
                res[c].d_test += dt * dt;
            }
        }
    }
    for (int c = 0; c < nc; c++) alvis_renderer_destroy(r[c]);
    /* the static sequence's flicker floor: the first pair's references with another seed,
     * scored as a renderer (the reference's own noise in the frame-to-frame differences) */
    if (ok && seq == SEQ_STATIC) {
        float *o2[2] = {malloc(px * 4), malloc(px * 4)};
        double de = 0, dr = 0;
        g_seed = 2;
        for (int k = 0; ok && k < 2; k++) {
            state s = seq_state(seq, g_warmup + k, base, sc);
            ok = o2[k] && pose_scene(sc, anim, &s, err, en) &&
                 reference(sc, seq, g_warmup + k, &s, o2[k], ref_secs, ref_cached, err, en);
        }
        g_seed = 0;
        for (size_t i = 0; ok && i < px; i++) {
            if (g_mask[1][i] == 0.0f || g_mask[0][i] == 0.0f) continue;
            double r0 = (double)g_ref[1][i] - g_ref[0][i], t0 = (double)o2[1][i] - o2[0][i];
            de += (t0 - r0) * (t0 - r0);
            dr += r0 * r0;
        }
        if (ok && dr > 0) g_noise[seq] = sqrt(de / dr);
        free(o2[0]);
        free(o2[1]);
    }
    return ok;
}

static double mean(const double *v, int n) {
    double s = 0;
    for (int i = 0; i < n; i++) s += v[i];
    return n ? s / n : 0;
}

static void report(FILE *o, int seq, const cfgdef *cfg, int nc, const result *res) {
    static const char *what[NSEQ] = {
        "static room (pose of t = 0, camera still), the demo video's content changing every frame",
        "moving objects (the animation at t = f / fps), camera still, video playing",
        "orbiting camera (every frame a full one), pose of t = 0, light content held"};
    fprintf(o, "\n### %s: %s\n\n", seq_name[seq], what[seq]);
    fprintf(o, "| config | ms (median) | light | voxelize | coarse | gbuffer | gather | filter | F listed | ratio "
               "| recv rel_rmse (mean) | recv bias (mean) | rel_rmse last | flicker | change / ref's |\n"
               "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    double base = median(res[0].ms, g_frames);
    for (int c = 0; c < nc; c++) {
        double fl = res[c].d_ref > 0 ? sqrt(res[c].d_err / res[c].d_ref) : 0;
        double ms = median(res[c].ms, g_frames);
        double ch = res[c].d_ref > 0 ? sqrt(res[c].d_test / res[c].d_ref) : 0;
        fprintf(o, "| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.0f | %.3f | %.4f | %+.4f | %.4f | %.3f "
                   "| %.3f |\n", cfg[c].name, ms, median(res[c].light, g_frames), median(res[c].vox, g_frames),
                median(res[c].coarse, g_frames), median(res[c].gbuf, g_frames), median(res[c].gather, g_frames),
                median(res[c].filter, g_frames), median(res[c].listed, g_frames), ms / base, mean(res[c].rel, g_frames),
                mean(res[c].bias, g_frames), res[c].rel[g_frames - 1], fl, ch);
    }
    if (g_noise[seq] >= 0) {
        fprintf(o, "\nFlicker floor: the reference with another seed scores %.3f on the first pair "
                   "(two references' noise in the differences; one reference's is about %.3f). The "
                   "renderers' flicker against the noise-free differences, sqrt(flicker^2 - "
                   "%.3f^2):", g_noise[seq], g_noise[seq] / sqrt(2.0), g_noise[seq] / sqrt(2.0));
        for (int c = 0; c < nc; c++) {
            double fl = res[c].d_ref > 0 ? sqrt(res[c].d_err / res[c].d_ref) : 0;
            double v = fl * fl - 0.5 * g_noise[seq] * g_noise[seq];
            fprintf(o, "%s %s %.3f", c ? "," : "", cfg[c].name, v > 0 ? sqrt(v) : 0.0);
        }
        fprintf(o, ".\n");
    }
    if (seq == SEQ_MOVING && nc > 1)
        fprintf(o, "\nIncremental against full re-march: images %s.\n",
                res[1].differ ? "DIFFER" : "equal bit for bit every measured frame");
}

/* A fresh import per sequence: its renderers get the imported pose (the deltas' origin). */
static int import(const char *path, alvis_scene *sc, alvis_scene_anim **anim, alvis_camera *base,
                  char *err, size_t n) {
    if (alvis_scene_import_animated(path, sc, anim, err, n) != ALVIS_OK) return 0;
    if (!*anim || sc->light_count < 1) {
        snprintf(err, n, "%s", *anim ? "no light" : "no animation");
        return 0;
    }
    for (uint32_t l = 0; l < sc->light_count; l++) /* the video on light 0's material */
        if (sc->meshes[sc->lights[l].mesh].material == sc->meshes[sc->lights[0].mesh].material)
            sc->lights[l].image = &g_light_img;
    if (sc->has_camera) *base = sc->camera;
    else alvis_camera_fit(sc->bounds_min, sc->bounds_max, base);
    return 1;
}

static int parse_list(const char *s, const char **names, int max) {
    static char buf[256];
    int n = 0;
    snprintf(buf, sizeof buf, "%s", s);
    for (char *tok = strtok(buf, ","); tok && n < max; tok = strtok(NULL, ",")) names[n++] = tok;
    return n;
}

int main(int argc, char **argv) {
    const char *scene = "data/scenes/demo_anim.gltf", *out = NULL, *seqs = "static,moving,orbit";
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!v) goto usage;
        if (!strcmp(a, "--scene")) scene = v;
        else if (!strcmp(a, "--size")) { if (sscanf(v, "%dx%d", &g_w, &g_h) != 2) goto usage; }
        else if (!strcmp(a, "--warmup")) g_warmup = atoi(v);
        else if (!strcmp(a, "--frames")) g_frames = atoi(v);
        else if (!strcmp(a, "--fps")) g_fps = atof(v);
        else if (!strcmp(a, "--orbit-deg")) g_orbit_deg = atof(v);
        else if (!strcmp(a, "--ref-strata")) g_strata = atoi(v);
        else if (!strcmp(a, "--ref-passes")) g_passes = atoi(v);
        else if (!strcmp(a, "--cache")) g_cache = v;
        else if (!strcmp(a, "--dump")) g_dump = v;
        else if (!strcmp(a, "--seqs")) seqs = v;
        else if (!strcmp(a, "--out")) out = v;
        else goto usage;
        i++;
    }
    if (g_w < 8 || g_h < 8 || g_frames < 2 || g_frames > MAXF || g_warmup < 0 || !(g_fps > 0) ||
        g_strata < 1 || g_passes < 1) {
    usage:
        fprintf(stderr, "usage: bench_motion [--scene F] [--size WxH] [--warmup N] [--frames 2..%d] "
                        "[--fps F] [--orbit-deg D] [--ref-strata N] [--ref-passes N] [--cache DIR] "
                        "[--dump DIR] [--seqs static,moving,orbit] [--out FILE]\n", MAXF);
        return 2;
    }
    char err[512];
    mkdir(g_cache, 0777);
    if (g_dump) mkdir(g_dump, 0777);
    alvis_context *ctx = NULL;
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "bench_motion: %s\n", err);
        return 1;
    }
    size_t px = (size_t)g_w * (size_t)g_h * 3;
    for (int k = 0; k < g_frames; k++) {
        g_ref[k] = malloc(px * 4);
        g_mask[k] = malloc(px * 4);
        for (int c = 0; c < MAXC; c++) g_img[c][k] = malloc(px * 4);
    }
    FILE *o = out ? fopen(out, "a") : stdout;
    if (!o) {
        fprintf(stderr, "%s: cannot open\n", out);
        return 1;
    }
    fprintf(o, "\n## Moving scenes (tests/bench/bench_motion.c)\n\n"
               "%s at %dx%d, configurations interleaved frame by frame in one process (a renderer "
               "each, %d warm-up and %d measured frames), every measured frame against the Embree "
               "reference of its state (%d strata per side, %d passes), over the receivers. ms = "
               "ms_total with ALVIS_FLAG_PROFILE; ratio = against the table's first row; F listed = the pixels whose F the fallback list evaluated "
               "(stats.f_listed). "
               "Flicker = sqrt(sum (d - r)^2 / sum r^2) over the receivers, d and r the "
               "frame-to-frame differences of the renderer and of the reference (0: the "
               "reference's changes; 1: an image that never changes); change / ref's = sqrt(sum d^2 / sum r^2) "
               "(over 1: the renderer's frames change more than the reference's). Light content: the demo "
               "video's frames (alvis_video_demo_frame at %g fps, from frame %d), %dx%d; moving: "
               "t = f / %g s; orbit: %g degrees a frame.\n",
            scene, g_w, g_h, g_warmup, g_frames, g_strata, g_passes, VIDEO_FPS, VIDEO_FIRST, LW, LH,
            g_fps, g_orbit_deg);
    const char *names[NSEQ];
    int ns = parse_list(seqs, names, NSEQ), status = 0;
    double ref_secs = 0;
    int ref_cached = 0;
    for (int q = 0; q < ns; q++) {
        int seq = -1;
        for (int k = 0; k < NSEQ; k++)
            if (!strcmp(names[q], seq_name[k])) seq = k;
        if (seq < 0) {
            fprintf(stderr, "bench_motion: unknown sequence \"%s\"\n", names[q]);
            return 2;
        }
        static const char *lists[NSEQ][MAXC] = {{"default", "default-fstrict", "fast", "high", "paper"},
                                                {"default", "default-full", "default-mres1", "fast"},
                                                {"default", "default-mres1", "default-mres2", "fast", "high"}};
        cfgdef cfg[MAXC];
        int nc = 0;
        for (; nc < MAXC && lists[seq][nc]; nc++) {
            cfg[nc].name = lists[seq][nc];
            make_cfg(cfg[nc].name, &cfg[nc].d);
        }
        result res[MAXC];
        alvis_scene sc;
        alvis_scene_anim *anim = NULL;
        alvis_camera base;
        if (!import(scene, &sc, &anim, &base, err, sizeof err)) {
            fprintf(stderr, "%s: %s\n", scene, err);
            return 2;
        }
        fprintf(stderr, "bench_motion: %s ...\n", seq_name[seq]);
        if (!run_seq(seq, cfg, nc, &sc, anim, &base, res, &ref_secs, &ref_cached, err, sizeof err)) {
            fprintf(stderr, "bench_motion: %s: %s\n", seq_name[seq], err);
            return 1;
        }
        alvis_scene_anim_free(anim);
        alvis_scene_free(&sc);
        report(o, seq, cfg, nc, res);
        if (seq == SEQ_MOVING && res[1].differ) status = 1;
        fflush(o);
    }
    fprintf(o, "\nReferences: %.1f s rendered this run (the rest cached in %s).\n", ref_secs, g_cache);
    if (out) fclose(o);
    for (int k = 0; k < g_frames; k++) {
        free(g_ref[k]);
        free(g_mask[k]);
        for (int c = 0; c < MAXC; c++) free(g_img[c][k]);
    }
    alvis_context_destroy(ctx);
    return status;
}
