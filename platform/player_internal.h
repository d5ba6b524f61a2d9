/* alvis-play: what the pieces of the player share (private to platform/player*.c).
 *   player.c          main: inputs, the window, the renderer and the main loop
 *   player_options.c  the options (getopt_long) and --help
 *   player_decoder.c  the decoder thread and its ring of RGBA8 frames
 *   player_view.c     the overlay text, screenshots and the orbit camera */
#ifndef ALVIS_PLAYER_INTERNAL_H
#define ALVIS_PLAYER_INTERNAL_H

#include <pthread.h>
#include <stdint.h>
#include <stdio.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_video.h"

#define RING 4            /* decoded frames in flight */
#define LIGHT_MAX_W 512   /* light textures are at most this wide (VPLs read a 64x36 copy) */
#define OVERLAY_MAX 160   /* characters in the overlay line */

/* ------------------------------------------------------------------ options */

typedef struct options {
    const char *scene, *light;
    int fullscreen;
    int width, height;
    alvis_quality quality;
    double shot_at[8];
    int shot_count;
    const char *shot_prefix;
    double quit_after; /* seconds; 0: run until quit */
    int overlay;
    int refine; /* progressive refinement steps (0: off) */
} options;

typedef enum slot_state { SLOT_FREE = 0, SLOT_BUSY, SLOT_READY } slot_state;

typedef struct decoder {
    alvis_video *video;
    alvis_video_info info;
    int w, h;            /* light texture size */
    float *rgb;          /* decoder scratch, w * h * 3 linear floats */
    uint8_t lut[4097];   /* linear [0,1] in 1/4096 steps to sRGB bytes */
    uint8_t *pixels[RING]; /* w * h * 4 bytes each (RGBA8, sRGB) */
    int64_t seq[RING];   /* unwrapped frame number the slot holds */
    slot_state state[RING];
    int64_t next;        /* unwrapped frame number the decoder reads next */
    int64_t wanted;      /* what the display clock shows now (written by the render thread) */
    int quit, failed;
    int ended; /* a live source ended: the last frame stays on the light */
    char err[256];
    pthread_mutex_t mu;
    pthread_cond_t cv;
} decoder;

typedef struct overlay {
    GLuint tex, fbo;
    int w, h; /* texture size in pixels: 4 per character (glyph + gap) by 7 rows */
    uint8_t px[OVERLAY_MAX * 4 * 7 * 4];
} overlay;

/* player_options.c: 0 ok, 1 --help printed, 2 error (printed). */
int play_parse_options(int argc, char **argv, options *o);

/* player_decoder.c */
/* Opens path and sizes the ring; 0, else 1 (out of memory) or 2 (bad input) with err set. */
int play_decoder_open(decoder *d, const char *path, char *err, size_t errlen);
void play_decoder_free(decoder *d);
/* The decoder thread (arg: the decoder). */
void *play_decode_main(void *arg);
/* Render thread: the newest ready frame with seq <= wanted, or -1 (see player_decoder.c). */
int play_take_frame(decoder *d, int64_t wanted);
void play_release_slot(decoder *d, int s);

/* player_view.c */
void play_overlay_init(overlay *ov);
/* Draws text at the top-left of the default framebuffer (fb_w x fb_h), scaled by `scale`. */
void play_overlay_draw(overlay *ov, const char *text, int fb_w, int fb_h, int scale);
/* The back buffer as a PNG at path; 0, else 1 with err set. */
int play_screenshot(const char *path, int w, int h, char *err, size_t errlen);
/* Orbit of base about centre: yaw about world +Y, then pitch about its right axis. */
void play_orbit_camera(const alvis_camera *base, const float centre[3], float yaw, float pitch,
                       alvis_camera *dest);

#endif
