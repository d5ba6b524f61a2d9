/* alvis platform: multi-threaded driver of the core CPU renderer (see alvis_cpu.h). Rows are
 * dealt to threads in bands of 8; every row's result depends only on shared read-only state,
 * so the image does not depend on the thread count. */
#include "alvis_cpu.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ALVIS__MT_MAX 64
#define ALVIS__BAND 8

typedef struct alvis__mt_job {
    const alvis_cpu_frame *frame;
    float *rgb;
    int index, count, phase;
    alvis_render_stats stats;
} alvis__mt_job;

static void *alvis__mt_run(void *arg) {
    alvis__mt_job *j = (alvis__mt_job *)arg;
    int h = j->frame->params.height, y;
    for (y = j->index * ALVIS__BAND; y < h; y += j->count * ALVIS__BAND) {
        int y1 = y + ALVIS__BAND < h ? y + ALVIS__BAND : h;
        if (j->phase == 0) alvis_cpu_gather_rows(j->frame, y, y1, &j->stats);
        else if (j->phase < 3) alvis_cpu_multires_rows(j->frame, j->phase - 1, y, y1, &j->stats);
        else alvis_cpu_composite_rows(j->frame, y, y1, j->rgb);
    }
    return NULL;
}

static void alvis__err(char *err, size_t errlen, const char *msg) {
    if (err && errlen) snprintf(err, errlen, "alvis_cpu_render_mt: %s", msg);
}

alvis_status alvis_cpu_render_mt(const alvis_scene *scene, const alvis_render_params *params,
                                 int threads, float *rgb_dest, alvis_render_stats *stats,
                                 char *err, size_t errlen) {
    alvis__mt_job jobs[ALVIS__MT_MAX];
    pthread_t tid[ALVIS__MT_MAX];
    alvis_cpu_frame frame;
    alvis_status st;
    size_t size;
    void *ws;
    int n, i, phase;
    uint32_t l;
    if (err && errlen) err[0] = 0;
    if (stats) memset(stats, 0, sizeof *stats);
    if (!scene || !params || !rgb_dest) {
        alvis__err(err, errlen, "NULL argument");
        return ALVIS_E_ARGUMENT;
    }
    size = alvis_cpu_workspace_size(scene, params);
    if (!size) {
        alvis__err(err, errlen, "invalid render parameters");
        return ALVIS_E_ARGUMENT;
    }
    ws = malloc(size);
    if (!ws) {
        alvis__err(err, errlen, "out of memory for the workspace");
        return ALVIS_E_NO_MEMORY;
    }
    st = alvis_cpu_prepare(scene, params, ws, size, &frame);
    if (st != ALVIS_OK) {
        char msg[128];
        snprintf(msg, sizeof msg, "prepare failed: %s", alvis_status_message(st));
        alvis__err(err, errlen, msg);
        free(ws);
        return st;
    }
    n = threads < 1 ? 1 : (threads > ALVIS__MT_MAX ? ALVIS__MT_MAX : threads);
    if (n > (params->height + ALVIS__BAND - 1) / ALVIS__BAND)
        n = (params->height + ALVIS__BAND - 1) / ALVIS__BAND;
    memset(jobs, 0, sizeof jobs);
    /* gather, the two multiresolution stages (params.multires > 0), composite */
    for (phase = 0; phase < 4; phase++) {
        int started = 0;
        if ((phase == 1 || phase == 2) && params->multires <= 0) continue;
        for (i = 0; i < n; i++) {
            jobs[i].frame = &frame;
            jobs[i].rgb = rgb_dest;
            jobs[i].index = i;
            jobs[i].count = n;
            jobs[i].phase = phase;
        }
        for (i = 1; i < n; i++) {
            if (pthread_create(&tid[i], NULL, alvis__mt_run, &jobs[i]) != 0) break;
            started = i;
        }
        /* rows of workers that failed to start run here, so the frame is always complete */
        alvis__mt_run(&jobs[0]);
        for (i = started + 1; i < n; i++) alvis__mt_run(&jobs[i]);
        for (i = 1; i <= started; i++) pthread_join(tid[i], NULL);
    }
    if (stats) {
        for (i = 0; i < n; i++) {
            stats->vpl_evaluations += jobs[i].stats.vpl_evaluations;
            stats->vpls_skipped += jobs[i].stats.vpls_skipped;
            stats->near_field += jobs[i].stats.near_field;
            stats->fine_steps += jobs[i].stats.fine_steps;
            stats->coarse_skipped += jobs[i].stats.coarse_skipped;
            stats->marches += jobs[i].stats.marches;
            for (l = 0; l <= ALVIS_MULTIRES_LEVELS_MAX; l++) {
                stats->mres_pixels[l] += jobs[i].stats.mres_pixels[l];
                stats->mres_gathered[l] += jobs[i].stats.mres_gathered[l];
            }
        }
        for (l = 0; l < scene->light_count; l++) stats->vpl_count += frame.vpl_count[l];
        stats->nonfinite_texels = frame.nonfinite_texels;
    }
    free(ws);
    return ALVIS_OK;
}
