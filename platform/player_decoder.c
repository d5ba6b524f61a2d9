/* alvis-play: the video decoder thread. It decodes ahead into a small ring of RGBA8 (sRGB)
 * frames; the render thread takes, without ever waiting, the newest one not later than the
 * display clock. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "player_internal.h"

static uint8_t to_srgb8(const decoder *d, float v) {
    if (!(v > 0.0f)) return 0; /* also NaN */
    if (v >= 1.0f) return 255;
    return d->lut[(int)(v * 4096.0f + 0.5f)];
}

void *play_decode_main(void *arg) {
    decoder *d = arg;
    pthread_mutex_lock(&d->mu);
    while (!d->quit) {
        int s = -1;
        for (int i = 0; i < RING; i++)
            if (d->state[i] == SLOT_FREE) s = i;
        if (s < 0) {
            pthread_cond_wait(&d->cv, &d->mu);
            continue;
        }
        /* fallen behind the clock (a slow decode): jump to what is shown now */
        if (d->next < d->wanted) d->next = d->wanted;
        int64_t k = d->next++;
        d->state[s] = SLOT_BUSY;
        pthread_mutex_unlock(&d->mu);

        /* only regular files loop; a live source goes on in order until it ends */
        int64_t src = d->info.live ? k : k % d->info.frame_count;
        char err[256];
        alvis_status st = alvis_video_read(d->video, src, d->w, d->h, ALVIS_FIT_STRETCH, d->rgb,
                                           err, sizeof err);
        if (st == ALVIS_OK) {
            uint8_t *p = d->pixels[s];
            size_t n = (size_t)d->w * (size_t)d->h;
            for (size_t i = 0; i < n; i++) {
                p[i * 4 + 0] = to_srgb8(d, d->rgb[i * 3 + 0]);
                p[i * 4 + 1] = to_srgb8(d, d->rgb[i * 3 + 1]);
                p[i * 4 + 2] = to_srgb8(d, d->rgb[i * 3 + 2]);
                p[i * 4 + 3] = 255;
            }
        }
        pthread_mutex_lock(&d->mu);
        if (st == ALVIS_E_NOT_FOUND && d->info.live) {
            d->ended = 1;
            d->state[s] = SLOT_FREE;
            break;
        }
        if (st != ALVIS_OK) {
            snprintf(d->err, sizeof d->err, "%s", err);
            d->failed = 1;
            d->state[s] = SLOT_FREE;
            break;
        }
        d->seq[s] = k;
        d->state[s] = SLOT_READY;
    }
    pthread_mutex_unlock(&d->mu);
    return NULL;
}

/* Render thread: the newest ready frame with seq <= wanted, or -1. Older ready frames are
 * dropped (freed for the decoder). Never waits: the lock guards a few stores only. The
 * returned slot stays READY-but-claimed until play_release_slot. */
int play_take_frame(decoder *d, int64_t wanted) {
    int best = -1;
    pthread_mutex_lock(&d->mu);
    d->wanted = wanted;
    for (int i = 0; i < RING; i++)
        if (d->state[i] == SLOT_READY && d->seq[i] <= wanted && (best < 0 || d->seq[i] > d->seq[best]))
            best = i;
    if (best >= 0) {
        for (int i = 0; i < RING; i++)
            if (i != best && d->state[i] == SLOT_READY && d->seq[i] < d->seq[best])
                d->state[i] = SLOT_FREE;
        d->state[best] = SLOT_BUSY;
    }
    pthread_cond_signal(&d->cv);
    pthread_mutex_unlock(&d->mu);
    return best;
}

void play_release_slot(decoder *d, int s) {
    pthread_mutex_lock(&d->mu);
    d->state[s] = SLOT_FREE;
    pthread_cond_signal(&d->cv);
    pthread_mutex_unlock(&d->mu);
}

int play_decoder_open(decoder *d, const char *path, char *err, size_t errlen) {
    memset(d, 0, sizeof *d);
    alvis_status st = alvis_video_open(path, &d->video, err, errlen);
    if (st != ALVIS_OK) return st == ALVIS_E_NO_MEMORY ? 1 : 2;
    alvis_video_get_info(d->video, &d->info);
    d->w = d->info.width;
    d->h = d->info.height;
    if (d->w > LIGHT_MAX_W) {
        d->h = (int)((double)d->h * LIGHT_MAX_W / d->w + 0.5);
        d->w = LIGHT_MAX_W;
        if (d->h < 1) d->h = 1;
    }
    for (int i = 0; i <= 4096; i++) {
        double v = i / 4096.0;
        double e = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
        d->lut[i] = (uint8_t)(e * 255.0 + 0.5);
    }
    d->rgb = malloc((size_t)d->w * (size_t)d->h * 3 * sizeof(float));
    int ok = d->rgb != NULL;
    for (int i = 0; i < RING; i++) {
        d->pixels[i] = malloc((size_t)d->w * (size_t)d->h * 4);
        ok = ok && d->pixels[i];
    }
    if (!ok) {
        snprintf(err, errlen, "%s: out of memory for %dx%d frames", path, d->w, d->h);
        return 1;
    }
    pthread_mutex_init(&d->mu, NULL);
    pthread_cond_init(&d->cv, NULL);
    return 0;
}

void play_decoder_free(decoder *d) {
    free(d->rgb);
    for (int i = 0; i < RING; i++) free(d->pixels[i]);
    alvis_video_close(d->video);
}
