/* alvis render: the scene (and its light's video) through the GLES renderer (EGL or OSMesa)
 * or the core CPU renderer, to PFM/PNG, a numbered frame sequence or a video.
 *
 * Order of work, so that bad input costs nothing and leaves nothing: options (getopt_long),
 * output paths, the device's size limits and a memory estimate, the scene, the light inputs,
 * the frame range; only then the renderer and the output. SIGINT/SIGTERM remove what this run
 * created (async-signal-safe) and exit 130/143.
 *
 * The pieces: cmd_render.c (this file: the renderer and the render loop), cmd_render_options.c,
 * cmd_render_input.c, cmd_render_output.c; cmd_render_internal.h says what each holds. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "alvis_cmd.h"
#include "alvis_cpu.h"
#include "alvis_light_bind.h"
#include "cmd_render_internal.h"

/* ---- one-line errors; a progress line on the terminal is cleared first ---- */

static int progress_shown;

void alvis__render_say(const char *fmt, ...) {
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

int alvis__render_bad(const char *what, const char *problem) {
    alvis__render_say("%s: %s", what, problem);
    return 2;
}

/* ---- the renderer ---- */

static void log_cb(void *user, const char *line) {
    (void)user;
    if (getenv("ALVIS_VERBOSE")) fprintf(stderr, "%s\n", line);
}

static int gl_failure(job *j, alvis_status st) {
    /* a failed create hands back no renderer: the thread's last error says why */
    const char *m = alvis_renderer_last_error(j->ren);
    alvis__render_say("%s", m && m[0] ? m : alvis_status_message(st));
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
                 (o->stats ? ALVIS_FLAG_PROFILE : 0) | (o->no_inset ? ALVIS_FLAG_NO_INSET : 0);
    desc.log = log_cb;
    desc.gpu_budget = (uint64_t)(o->gpu_budget_mb * 1e6);
    desc.targets = (alvis_targets)o->targets;
    desc.multires = o->multires; /* core/multires.c, gles/pass_multires.c */
    desc.multires_debug = o->multires_debug;
    j->rgb = malloc((size_t)o->width * (size_t)o->height * 3 * sizeof(float));
    if (!j->rgb) {
        alvis__render_say("%s: out of memory for a %dx%d frame", o->out, o->width, o->height);
        return 1;
    }
    if (j->cpu) {
        alvis_desc_params(&desc, o->width, o->height, &j->params);
        /* the CPU renderer prepares every frame from scratch, so its classes serve one frame:
         * it classifies only when --coarse asks (ALVIS_COARSE_ALWAYS, alvis_render.h) */
        if (o->coarse > 0 && j->params.coarse_visibility) j->params.coarse_visibility = ALVIS_COARSE_ALWAYS;
        return 0;
    }
    alvis_status st = alvis_renderer_create(&desc, &j->ren);
    if (st != ALVIS_OK) return gl_failure(j, st);
    st = alvis_renderer_set_scene(j->ren, &j->scene);
    if (st != ALVIS_OK) {
        alvis__render_say("%s: %s", o->scene, alvis_renderer_last_error(j->ren));
        return st == ALVIS_E_LIMIT ? 2 : 1;
    }
    st = alvis_renderer_set_camera(j->ren, &j->scene.camera);
    if (st != ALVIS_OK) {
        alvis__render_say("%s: %s", o->scene, alvis_renderer_last_error(j->ren));
        return 2;
    }
    return 0;
}

/* ---- the render loop ---- */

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
                alvis__render_say("%s", j->err);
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
            alvis__render_say("%s: %s", o->scene, j->err[0] ? j->err : alvis_status_message(st));
            return 1;
        }
        j->fine_steps += rs.fine_steps;
        j->marches += rs.marches;
        j->coarse_skipped += rs.coarse_skipped;
        j->evaluations += rs.vpl_evaluations;
        for (int l = 0; l <= ALVIS_MULTIRES_LEVELS_MAX; l++) j->mres_pixels[l] += rs.mres_pixels[l];
        return 0;
    }
    alvis_frame_stats fs;
    st = alvis_renderer_render(j->ren, 0, 0, 0, o->width, o->height, ft ? &fs : NULL);
    if (st == ALVIS_OK) st = alvis_renderer_read_linear(j->ren, j->rgb, (size_t)o->width * (size_t)o->height * 3);
    if (st != ALVIS_OK) return gl_failure(j, st);
    if (ft) {
        record_stats(ft, &fs);
        j->unocc = fs.coarse_unoccluded_fraction;
        for (int l = 0; l <= ALVIS_MULTIRES_LEVELS_MAX; l++) j->mres_pixels[l] += fs.mres_pixels[l];
    }
    return 0;
}

static int write_frame(job *j) {
    options *o = &j->o;
    alvis_status st = j->writer ? alvis_video_writer_write(j->writer, j->rgb, j->err, sizeof j->err)
                                : alvis_image_write(o->out, j->rgb, o->width, o->height, j->err, sizeof j->err);
    if (st != ALVIS_OK) {
        alvis__render_say("%s", j->err);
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

static int render_all(job *j) {
    double t0 = now_s();
    for (int64_t k = j->a; k < j->b; k++) {
        double tw = now_s();
        /* h-anim: output frame k shows animation time k / fps (looped), as the video does */
        alvis_status ast = alvis_scene_animate(&j->scene, j->anim, (double)k / j->fps, j->ren, j->err,
                                               sizeof j->err);
        if (ast != ALVIS_OK) {
            alvis__render_say("%s", j->err);
            return ast == ALVIS_E_NO_MEMORY || ast == ALVIS_E_GL ? 1 : 2;
        }
        int rc = update_lights(j, k);
        if (rc < 0) break; /* a live source ended */
        if (rc) return rc;
        frame_times *ft = next_times(j);
        if (j->o.stats && !ft) {
            alvis__render_say("%s: out of memory for the stats of %lld frames", j->o.out, (long long)j->done + 1);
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

/* ---- the command ---- */

static void job_free(job *j) {
    options *o = &j->o;
    alvis__render_release_output(j);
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
        alvis__render_say("out of memory");
        return 1;
    }
    int rc = alvis__render_parse_args(argc, argv, &j->o);
    if (rc) {
        free(j);
        return rc < 0 ? 0 : rc;
    }
    alvis__render_install_signals();
    int64_t video_frames;
    double src_fps;
    j->fps = j->o.fps;
    if (!(rc = alvis__render_check_outputs(j)) && !(rc = alvis__render_open_device(j)) &&
        !(rc = alvis__render_load_scene(j)) && !(rc = alvis__render_open_lights(j, &video_frames, &src_fps)) &&
        !(rc = alvis__render_frame_range(j, video_frames, src_fps)) && !(rc = create_renderer(j)) &&
        !(rc = alvis__render_open_output(j))) {
        /* the context line: on a terminal, or with --stats (the run's diagnostics name the driver) */
        if (!j->o.quiet && j->ctx && (isatty(2) || j->o.stats)) alvis__render_say("%s", alvis_context_describe(j->ctx));
        rc = render_all(j);
        if (!rc) rc = alvis__render_finish(j);
    }
    job_free(j);
    free(j);
    return rc;
}
