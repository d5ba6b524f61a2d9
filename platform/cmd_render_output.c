/* alvis render: the output. Paths are checked before anything is rendered; every output but a
 * single image goes through the video writer (a video to a temporary file, a frame sequence to
 * a hidden staging folder), put in place by close only; SIGINT/SIGTERM remove what this run
 * created (async-signal-safe) and exit 128 + signal. Also --stats (stderr and F.json). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cmd_render_internal.h"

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

void alvis__render_install_signals(void) {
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
    if (strlen(path) + 32 >= PATH_MAX) return alvis__render_bad(path, "path too long");
    if (!*base) return alvis__render_bad(path, "names a folder, not a file");
    if (strlen(base) + 24 > NAME_MAX) return alvis__render_bad(path, "file name too long");
    if (!slash) snprintf(dir, sizeof dir, ".");
    else snprintf(dir, sizeof dir, "%.*s", slash == path ? 1 : (int)(slash - path), path);
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) return alvis__render_bad(path, "output folder does not exist");
    if (access(dir, W_OK | X_OK) != 0) return alvis__render_bad(path, "output folder is not writable");
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        alvis__render_say("%s: %s is an existing folder", path, what);
        return 2;
    }
    return 0;
}

int alvis__render_check_outputs(job *j) {
    options *o = &j->o;
    struct stat sb;
    size_t n = strlen(o->out);
    if (!n || o->out[n - 1] == '/' || (stat(o->out, &sb) == 0 && S_ISDIR(sb.st_mode)))
        return alvis__render_bad(o->out, "--out names a folder, not a file");
    j->ext = ext_of(o->out);
    j->pattern = alvis_frame_pattern_valid(o->out);
    j->is_video = !j->pattern && (!strcmp(j->ext, "mp4") || !strcmp(j->ext, "mkv") || !strcmp(j->ext, "webm"));
    j->is_image = !j->pattern && (!strcmp(j->ext, "pfm") || !strcmp(j->ext, "png"));
    if (!j->pattern && !j->is_video && !j->is_image)
        return alvis__render_bad(o->out, "unknown output type (want .pfm, .png, a %04d pattern, .mp4, .mkv or .webm)");
    if (j->pattern && strcmp(j->ext, "pfm") && strcmp(j->ext, "png"))
        return alvis__render_bad(o->out, "a frame pattern must end in .png or .pfm");
    if (j->is_video && (o->width % 2 || o->height % 2))
        return alvis__render_bad(o->out, "video output needs an even width and height");
    if (j->pattern) {
        char first[PATH_MAX], last[PATH_MAX];
        int64_t a = o->frames_given == 2 ? o->frames_a : o->start;
        int64_t b = o->frames_given == 2 ? o->frames_b : a + (o->frames_given ? o->frames_b : 1);
        if (alvis_frame_path(o->out, a, first, sizeof first) != ALVIS_OK ||
            alvis_frame_path(o->out, o->frames_given ? b - 1 : a + FRAMES_MAX, last, sizeof last) != ALVIS_OK)
            return alvis__render_bad(o->out, "path too long");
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

/* Every output but a single image goes through the writer: a video to a temporary file, a
 * frame sequence to a hidden staging folder, both put in place by close only. */
int alvis__render_open_output(job *j) {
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
        alvis__render_say("%s", j->err);
        return st == ALVIS_E_NO_MEMORY || st == ALVIS_E_IO ? 1 : 2;
    }
    return 0;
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

/* The last frame's memory plan: what --gpu-budget dropped, the voxel grid and the targets. */
static void print_memory(const job *j) {
    alvis_memory_plan m;
    if (!j->ren || alvis_renderer_memory_plan(j->ren, &m) != ALVIS_OK) return;
    static const struct { unsigned bit; const char *name; } drops[] = {
        {ALVIS_MEMORY_DROPPED_F_FACTORS, "f_factors"}, {ALVIS_MEMORY_DROPPED_INCREMENTAL, "incremental"},
        {ALVIS_MEMORY_DROPPED_VIS_CACHE, "vis_cache"}, {ALVIS_MEMORY_DROPPED_F_LIST, "f_list"},
        {ALVIS_MEMORY_DROPPED_FLOAT_TARGETS, "float_targets"}, {ALVIS_MEMORY_DROPPED_VOXEL_RES, "voxel_res"}};
    fprintf(stderr, "stats: memory size_bytes=%llu bytes_per_pixel=%.1f scene_bytes=%llu "
            "budget=%llu targets=%s gather_passes=%d voxel_res=%d voxel_bytes=%llu dropped=",
            (unsigned long long)m.bytes, m.bytes_per_pixel, (unsigned long long)m.scene_bytes,
            (unsigned long long)m.budget, m.targets == ALVIS_TARGETS_FLOAT ? "float" : "half",
            m.gather_passes, m.voxel_res, (unsigned long long)m.voxel_bytes);
    int any = 0;
    for (size_t i = 0; i < sizeof drops / sizeof drops[0]; i++)
        if (m.dropped & drops[i].bit) fprintf(stderr, "%s%s", any++ ? "," : "", drops[i].name);
    fprintf(stderr, "%s\n", any ? "" : "none");
}

static int count_of(const frame_times *t, int n, size_t off) {
    int c = 0;
    for (int i = 0; i < n; i++) c += *(const int *)((const char *)&t[i] + off) != 0;
    return c;
}

static void print_multires(const job *j) {
    if (j->o.multires > 0) { /* surface pixels per level, summed over the frames */
        fprintf(stderr, "stats: multires_pixels_per_level=");
        for (int l = 0; l <= j->o.multires; l++)
            fprintf(stderr, "%s%llu", l ? "/" : "", (unsigned long long)j->mres_pixels[l]);
        fprintf(stderr, "\n");
    }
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
        print_multires(j);
        return;
    }
/* a field's median over the frames, the frames where a flag field is set */
#define MEDIAN(field) median_of(t, n, offsetof(frame_times, field))
#define COUNT(field) count_of(t, n, offsetof(frame_times, field))
    fprintf(stderr,
            "stats: backend=%s median_ms light=%.2f voxelize=%.2f coarse=%.2f gbuffer=%.2f "
            "gather=%.2f filter=%.2f total=%.2f wall=%.2f coarse_unoccluded=%.3f "
            "gpu_bytes=%llu\nstats: frames=%d reused=%d voxelized=%d classified=%d "
            "vpls_reselected=%d vis_cached=%d gbuffer_reused=%d classify_deferred=%d "
            "refining=%d\n",
            j->o.backend, MEDIAN(light), MEDIAN(voxelize), MEDIAN(coarse), MEDIAN(gbuffer),
            MEDIAN(gather), MEDIAN(filter), MEDIAN(total), MEDIAN(wall), j->unocc,
            (unsigned long long)alvis_renderer_gpu_bytes(j->ren), n, COUNT(reused), COUNT(voxelized),
            COUNT(classified), COUNT(reselected), COUNT(vis_cached), COUNT(gbuffer_reused),
            COUNT(deferred), refining_of(t, n));
    print_multires(j);
#undef MEDIAN
#undef COUNT
    print_memory(j);
}

static int write_stats_json(const job *j) {
    const char *path = j->o.stats_json;
    const frame_times *t = j->times;
    int n = (int)j->done;
    snprintf(sig_tmp[1], sizeof sig_tmp[1], "%s.part", path);
    FILE *f = fopen(sig_tmp[1], "w");
    if (!f) {
        sig_tmp[1][0] = 0;
        alvis__render_say("%s: cannot write: %s", path, strerror(errno));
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
        alvis__render_say("%s: cannot write: %s", path, strerror(e));
        return 1;
    }
    sig_tmp[1][0] = 0;
    return 0;
}

/* ---- the end of a run ---- */

/* Stats, then the output put in place (a stats file that cannot be written leaves no output;
 * an output that cannot be put in place leaves no stats file). */
int alvis__render_finish(job *j) {
    int rc = 0;
    if (j->o.stats) print_stats(j);
    if (j->o.stats_json && (rc = write_stats_json(j))) return rc;
    if (j->writer) {
        hold_signals(1);
        alvis_status st = alvis_video_writer_close(j->writer, j->err, sizeof j->err);
        j->writer = sig_writer = NULL;
        hold_signals(0);
        if (st != ALVIS_OK) {
            alvis__render_say("%s", j->err);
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

void alvis__render_release_output(job *j) {
    sig_tmp[0][0] = 0;
    if (j->writer) {
        sig_writer = NULL;
        alvis_video_writer_abort(j->writer);
    }
}
