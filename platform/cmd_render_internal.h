/* alvis render: what the pieces of the command share (private to platform/cmd_render*.c).
 *   cmd_render.c          the entry point, the renderer and the render loop
 *   cmd_render_options.c  the options (getopt_long table, parsing and validation, --help)
 *   cmd_render_input.c    the device and its limits, the scene, the light inputs, the frames
 *   cmd_render_output.c   output checks, staging, signal cleanup, --stats and the commit */
#ifndef ALVIS_CMD_RENDER_INTERNAL_H
#define ALVIS_CMD_RENDER_INTERNAL_H

#include <stdint.h>

#include "alvis.h"
#include "alvis_context.h"
#include "alvis_io.h"
#include "alvis_video.h"

#define MAX_LIGHT_ARGS 8
/* Output frames one run may produce: 2^24 is 77 hours at 60 fps. */
#define FRAMES_MAX (1 << 24)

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
    int no_shadows, no_coarse, no_filter, no_near, no_inset, stats, quiet, no_skip, no_incremental, vpl_centroid, ratio /* 1 --ratio, -1 --no-ratio */;
    alvis_voxelizer voxelizer;
    light_arg lights[MAX_LIGHT_ARGS];
    int light_args;
    alvis_fit fit;
    double fps;
    int64_t start, frames_a, frames_b; /* output frames [a, b) */
    int frames_given;
    int light_size; /* longest side of the decoded light image */
    int refine;     /* progressive refinement steps (0: off) */
    int multires, multires_debug; /* cpu: --multires L, --multires-debug */
} options;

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
    uint64_t mres_pixels[ALVIS_MULTIRES_LEVELS_MAX + 1]; /* cpu --multires: pixels per level */
    double unocc, seconds;
    char err[512];
} job;

/* One-line errors ("alvis render: ..." on stderr; a progress line is cleared first). bad
 * prints "what: problem" and returns 2. (cmd_render.c) */
void alvis__render_say(const char *fmt, ...);
int alvis__render_bad(const char *what, const char *problem);

/* Returns 0 ok, -1 --help printed, else the exit status of a printed error.
 * (cmd_render_options.c) */
int alvis__render_parse_args(int argc, char **argv, options *o);

/* cmd_render_input.c: each returns 0 or the exit status of a printed error. */
int alvis__render_open_device(job *j);
int alvis__render_load_scene(job *j);
int alvis__render_open_lights(job *j, int64_t *video_frames, double *src_fps);
int alvis__render_frame_range(job *j, int64_t video_frames, double src_fps);

/* cmd_render_output.c */
void alvis__render_install_signals(void);
int alvis__render_check_outputs(job *j);
int alvis__render_open_output(job *j);
int alvis__render_finish(job *j);
/* Forgets the single image's temporary and aborts an open writer (removing its output). */
void alvis__render_release_output(job *j);

#endif
