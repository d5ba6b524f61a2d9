/* alvis-play: a kiosk player. A video plays on the scene's area light and lights the room, in
 * an SDL2 window with an OpenGL ES 3.1 context.
 *
 * This is the example an embedder copies: it uses only the public API (gles/alvis.h) and the
 * installed platform helpers (alvis_io.h for scene import, alvis_video.h for decoding), plus
 * SDL2 and GLES 3.1. Nothing here reaches into the library's internals.
 *
 * Video: a decoder thread decodes ahead into a small ring of RGBA8 (sRGB) frames; the render
 * thread picks, without ever waiting, the newest decoded frame not later than the display
 * clock, uploads it into one of two GL textures (double-buffered: the one not being read by the
 * previous frame) and hands it to the light with alvis_renderer_set_light_texture
 * (ALVIS_TEXTURE_SRGB). The clock stops while paused; then no new frame is handed over, and
 * with the camera at rest the renderer returns the previous frame (stats.frame_reused).
 * Overlay: a one-line text (fps and per-pass times) drawn with a built-in 3x5 bitmap font
 * into a small texture and blitted (no shader of our own); the same line goes to the window
 * title. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>
#include <SDL.h>

#include "alvis.h"
#include "alvis_io.h"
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

static void help(FILE *f) {
    fprintf(f,
            "usage: alvis-play SCENE --light VIDEO [options]\n"
            "Plays VIDEO on the area light of SCENE (glTF/OBJ) in a window, lighting the scene\n"
            "in real time with soft shadows (OpenGL ES 3.1 through SDL2).\n"
            "\n"
            "options (default in brackets):\n"
            "  --light VIDEO          video or image shown on the light (required); loops\n"
            "  --fullscreen           desktop-sized borderless fullscreen window [off]\n"
            "  --size WxH             window size in pixels [1280x720]\n"
            "  --quality Q            fast | default | high [default]\n"
            "  --stats                start with the overlay line shown [off]\n"
            "  --refine K             progressive refinement while orbiting: 1/K of the marching\n"
            "                         per frame, full quality K frames after the camera stops\n"
            "                         (2..32) [off]\n"
            "  --screenshot-at T,...  write the window's content to PNG files at these times\n"
            "                         (seconds since the first frame; up to 8) [none]\n"
            "  --screenshot-prefix P  screenshot file names P0.png, P1.png, ... [shot]\n"
            "  --quit-after T         quit after T seconds [0 = never]\n"
            "  -h, --help             this text\n"
            "\n"
            "keys: Esc or q quit, space pause/resume the video, arrows orbit the camera around\n"
            "the scene centre, s toggle the overlay line (fps, per-pass times in ms).\n"
            "On exit one line reports frames, seconds, fps and reused (nothing changed) frames.\n"
            "Exit status: 0 ok, 2 bad usage or input, 1 other failure.\n");
}

static int usage_error(const char *what) {
    fprintf(stderr, "alvis-play: %s (alvis-play --help for usage)\n", what);
    return 2;
}

/* Returns 0 ok, 1 --help printed, 2 error (printed). */
static int parse_options(int argc, char **argv, options *o) {
    memset(o, 0, sizeof *o);
    o->width = 1280;
    o->height = 720;
    o->quality = ALVIS_QUALITY_DEFAULT;
    o->shot_prefix = "shot";
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            help(stdout);
            return 1;
        } else if (!strcmp(a, "--fullscreen")) {
            o->fullscreen = 1;
        } else if (!strcmp(a, "--stats")) {
            o->overlay = 1;
        } else if (!strcmp(a, "--light") || !strcmp(a, "--size") || !strcmp(a, "--quality") ||
                   !strcmp(a, "--screenshot-at") || !strcmp(a, "--screenshot-prefix") ||
                   !strcmp(a, "--quit-after") || !strcmp(a, "--refine")) {
            if (!v) {
                char m[96];
                snprintf(m, sizeof m, "%s needs a value", a);
                return usage_error(m);
            }
            i++;
            if (!strcmp(a, "--light")) {
                o->light = v;
            } else if (!strcmp(a, "--size")) {
                char x;
                int w, h;
                if (sscanf(v, "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 1 || h < 1 ||
                    w > 16384 || h > 16384)
                    return usage_error("--size must be WxH, e.g. 1280x720");
                o->width = w;
                o->height = h;
            } else if (!strcmp(a, "--quality")) {
                if (!strcmp(v, "fast")) o->quality = ALVIS_QUALITY_FAST;
                else if (!strcmp(v, "default")) o->quality = ALVIS_QUALITY_DEFAULT;
                else if (!strcmp(v, "high")) o->quality = ALVIS_QUALITY_HIGH;
                else return usage_error("--quality must be fast, default or high");
            } else if (!strcmp(a, "--screenshot-at")) {
                const char *p = v;
                o->shot_count = 0;
                while (*p) {
                    char *end;
                    double t = strtod(p, &end);
                    if (end == p || !(t >= 0.0) || o->shot_count == 8 || (*end && *end != ','))
                        return usage_error("--screenshot-at must be up to 8 times T1,T2,... >= 0");
                    o->shot_at[o->shot_count++] = t;
                    p = *end ? end + 1 : end;
                }
                if (!o->shot_count) return usage_error("--screenshot-at needs a time");
            } else if (!strcmp(a, "--screenshot-prefix")) {
                o->shot_prefix = v;
            } else if (!strcmp(a, "--refine")) {
                char *end;
                long k = strtol(v, &end, 10);
                if (end == v || *end || k < 2 || k > 32)
                    return usage_error("--refine must be 2..32");
                o->refine = (int)k;
            } else {
                char *end;
                o->quit_after = strtod(v, &end);
                if (end == v || *end || !(o->quit_after >= 0.0))
                    return usage_error("--quit-after must be a number of seconds >= 0");
            }
        } else if (a[0] == '-') {
            char m[96];
            snprintf(m, sizeof m, "unknown option '%.60s'", a);
            return usage_error(m);
        } else if (!o->scene) {
            o->scene = a;
        } else {
            return usage_error("more than one SCENE");
        }
    }
    if (!o->scene) return usage_error("missing SCENE");
    if (!o->light) return usage_error("missing --light VIDEO");
    return 0;
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* ------------------------------------------------------------------ decoder thread + ring */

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
    char err[256];
    pthread_mutex_t mu;
    pthread_cond_t cv;
} decoder;

static uint8_t to_srgb8(const decoder *d, float v) {
    if (!(v > 0.0f)) return 0; /* also NaN */
    if (v >= 1.0f) return 255;
    return d->lut[(int)(v * 4096.0f + 0.5f)];
}

static void *decode_main(void *arg) {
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

        int64_t src = k % d->info.frame_count;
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
 * returned slot stays READY-but-claimed until release_slot. */
static int take_frame(decoder *d, int64_t wanted) {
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

static void release_slot(decoder *d, int s) {
    pthread_mutex_lock(&d->mu);
    d->state[s] = SLOT_FREE;
    pthread_cond_signal(&d->cv);
    pthread_mutex_unlock(&d->mu);
}

static int decoder_open(decoder *d, const char *path, char *err, size_t errlen) {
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

static void decoder_free(decoder *d) {
    free(d->rgb);
    for (int i = 0; i < RING; i++) free(d->pixels[i]);
    alvis_video_close(d->video);
}

/* ------------------------------------------------------------------ overlay text */

/* 3x5 glyphs, rows top to bottom, 3 bits each (bit 2 = left column). Lower case is drawn as
 * upper case; characters without a glyph are blank. */
static const char font_chars[] = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ.:/-=%()+,";
static const uint8_t font_rows[][5] = {
    {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
    {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 2, 2}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7},
    {2, 5, 7, 5, 5}, {6, 5, 6, 5, 6}, {7, 4, 4, 4, 7}, {6, 5, 5, 5, 6}, {7, 4, 6, 4, 7},
    {7, 4, 6, 4, 4}, {7, 4, 5, 5, 7}, {5, 5, 7, 5, 5}, {7, 2, 2, 2, 7}, {1, 1, 1, 5, 7},
    {5, 5, 6, 5, 5}, {4, 4, 4, 4, 7}, {5, 7, 7, 5, 5}, {6, 5, 5, 5, 5}, {7, 5, 5, 5, 7},
    {7, 5, 7, 4, 4}, {7, 5, 5, 7, 1}, {6, 5, 6, 5, 5}, {7, 4, 7, 1, 7}, {7, 2, 2, 2, 2},
    {5, 5, 5, 5, 7}, {5, 5, 5, 5, 2}, {5, 5, 7, 7, 5}, {5, 5, 2, 5, 5}, {5, 5, 2, 2, 2},
    {7, 1, 2, 4, 7}, {0, 0, 0, 0, 2}, {0, 2, 0, 2, 0}, {1, 1, 2, 4, 4}, {0, 0, 7, 0, 0},
    {0, 7, 0, 7, 0}, {5, 1, 2, 4, 5}, {1, 2, 2, 2, 1}, {4, 2, 2, 2, 4}, {0, 2, 7, 2, 0},
    {0, 0, 0, 2, 4},
};

typedef struct overlay {
    GLuint tex, fbo;
    int w, h; /* texture size in pixels: 4 per character (glyph + gap) by 7 rows */
    uint8_t px[OVERLAY_MAX * 4 * 7 * 4];
} overlay;

static void overlay_init(overlay *ov) {
    ov->w = OVERLAY_MAX * 4;
    ov->h = 7;
    glGenTextures(1, &ov->tex);
    glBindTexture(GL_TEXTURE_2D, ov->tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, ov->w, ov->h);
    glGenFramebuffers(1, &ov->fbo);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ov->fbo);
    glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, ov->tex, 0);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
}

/* Draws text at the top-left of the default framebuffer (fb_w x fb_h), scaled by `scale`. */
static void overlay_draw(overlay *ov, const char *text, int fb_w, int fb_h, int scale) {
    int n = (int)strlen(text);
    if (n > OVERLAY_MAX) n = OVERLAY_MAX;
    int tw = n * 4 + 1;
    memset(ov->px, 0, sizeof ov->px);
    for (int c = 0; c < n; c++) {
        char ch = text[c];
        if (ch >= 'a' && ch <= 'z') ch = (char)(ch - 'a' + 'A');
        const char *f = ch ? strchr(font_chars, ch) : NULL;
        if (!f) continue;
        const uint8_t *g = font_rows[f - font_chars];
        for (int row = 0; row < 5; row++)
            for (int col = 0; col < 3; col++) {
                if (!(g[row] & (4 >> col))) continue;
                /* texture row 0 is the bottom in GL: glyph row 0 (top) goes to row 5 */
                size_t o = ((size_t)(5 - row) * (size_t)ov->w + (size_t)(c * 4 + 1 + col)) * 4;
                ov->px[o] = ov->px[o + 1] = ov->px[o + 2] = 255;
            }
    }
    for (int i = 0; i < ov->w * ov->h; i++) ov->px[i * 4 + 3] = 255;
    glBindTexture(GL_TEXTURE_2D, ov->tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, ov->w, ov->h, GL_RGBA, GL_UNSIGNED_BYTE, ov->px);
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ov->fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    int dw = tw * scale, dh = ov->h * scale;
    if (dw > fb_w) dw = fb_w;
    glBlitFramebuffer(0, 0, dw / scale, ov->h, 0, fb_h - dh, dw, fb_h, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

/* ------------------------------------------------------------------ screenshots, camera */

/* Reads the default framebuffer's back buffer (what the next swap shows) and writes it as PNG
 * (whole or not at all: alvis_png_write renames a temporary file). */
static int screenshot(const char *path, int w, int h, char *err, size_t errlen) {
    uint8_t *px = malloc((size_t)w * (size_t)h * 4);
    float *rgb = malloc((size_t)w * (size_t)h * 3 * sizeof(float));
    float lut[256];
    if (!px || !rgb) {
        free(px);
        free(rgb);
        snprintf(err, errlen, "%.200s: out of memory", path);
        return 1;
    }
    for (int i = 0; i < 256; i++) {
        double e = i / 255.0;
        lut[i] = (float)(e <= 0.04045 ? e / 12.92 : pow((e + 0.055) / 1.055, 2.4));
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px);
    for (int j = 0; j < h; j++) /* GL row 0 is the bottom; images keep row 0 at the top */
        for (int i = 0; i < w; i++)
            for (int c = 0; c < 3; c++)
                rgb[((size_t)j * (size_t)w + (size_t)i) * 3 + (size_t)c] =
                    lut[px[((size_t)(h - 1 - j) * (size_t)w + (size_t)i) * 4 + (size_t)c]];
    alvis_status st = alvis_png_write(path, rgb, w, h, err, errlen);
    free(px);
    free(rgb);
    return st == ALVIS_OK ? 0 : 1;
}

/* 4x4 column-major helpers (plain C: the player is the example, keep it dependency-light). */
static void mat4_mul(const float a[16], const float b[16], float dest[16]) {
    float r[16];
    for (int c = 0; c < 4; c++)
        for (int rw = 0; rw < 4; rw++) {
            float s = 0.0f;
            for (int k = 0; k < 4; k++) s += a[k * 4 + rw] * b[c * 4 + k];
            r[c * 4 + rw] = s;
        }
    memcpy(dest, r, sizeof r);
}

/* Rotation by angle about the unit axis through point p. */
static void mat4_rotate_about(const float p[3], const float axis[3], float angle, float dest[16]) {
    float c = cosf(angle), s = sinf(angle), t = 1.0f - c;
    float x = axis[0], y = axis[1], z = axis[2];
    float r[9] = {t * x * x + c,     t * x * y + s * z, t * x * z - s * y,
                  t * x * y - s * z, t * y * y + c,     t * y * z + s * x,
                  t * x * z + s * y, t * y * z - s * x, t * z * z + c};
    memset(dest, 0, 16 * sizeof(float));
    for (int col = 0; col < 3; col++)
        for (int row = 0; row < 3; row++) dest[col * 4 + row] = r[col * 3 + row];
    dest[15] = 1.0f;
    for (int row = 0; row < 3; row++) /* translation p - R p */
        dest[12 + row] = p[row] - (r[row] * p[0] + r[3 + row] * p[1] + r[6 + row] * p[2]);
}

/* Orbit: yaw about world +Y, then pitch about the original camera's right axis, both through
 * the centre. */
static void orbit_camera(const alvis_camera *base, const float centre[3], float yaw, float pitch,
                         alvis_camera *dest) {
    float right[3] = {base->world[0], base->world[1], base->world[2]};
    float len = sqrtf(right[0] * right[0] + right[1] * right[1] + right[2] * right[2]);
    float up[3] = {0.0f, 1.0f, 0.0f}, ry[16], rp[16];
    *dest = *base;
    if (len > 0.0f)
        for (int i = 0; i < 3; i++) right[i] /= len;
    mat4_rotate_about(centre, up, yaw, ry);
    mat4_rotate_about(centre, right, pitch, rp);
    mat4_mul(rp, base->world, dest->world);
    mat4_mul(ry, dest->world, dest->world);
}

/* ------------------------------------------------------------------ main */

typedef struct app {
    options o;
    SDL_Window *win;
    SDL_GLContext gl;
    alvis_scene scene;
    int scene_loaded;
    alvis_scene_anim *anim; /* h-anim: the scene's animation, NULL if none */
    alvis_renderer *r;
    decoder dec;
    int dec_open, thread_started;
    pthread_t thread;
    GLuint light_tex[2];
    int light_cur;
    overlay ov;
} app;

static int run(app *a) {
    char err[512] = "";
    options *o = &a->o;
    int rc;

    alvis_status st = alvis_scene_import_animated(o->scene, &a->scene, &a->anim, err, sizeof err);
    if (st != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        return st == ALVIS_E_NO_MEMORY ? 1 : 2;
    }
    a->scene_loaded = 1;
    if (a->scene.light_count == 0) {
        fprintf(stderr, "%s: scene has no emissive primitive (no light to play the video on)\n",
                o->scene);
        return 2;
    }
    if (!a->scene.has_camera)
        alvis_camera_fit(a->scene.bounds_min, a->scene.bounds_max, &a->scene.camera);
    rc = decoder_open(&a->dec, o->light, err, sizeof err);
    a->dec_open = a->dec.video != NULL;
    if (rc) {
        fprintf(stderr, "%s\n", err);
        return rc;
    }

    SDL_SetHint(SDL_HINT_VIDEO_X11_FORCE_EGL, "1"); /* GLES through EGL, as libGLESv2 expects */
    if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_EVENTS) != 0) {
        fprintf(stderr, "alvis-play: SDL_Init: %s\n", SDL_GetError());
        return 1;
    }
    SDL_GL_SetAttribute(SDL_GL_CONTEXT_PROFILE_MASK, SDL_GL_CONTEXT_PROFILE_ES);
    SDL_GL_SetAttribute(SDL_GL_CONTEXT_MAJOR_VERSION, 3);
    SDL_GL_SetAttribute(SDL_GL_CONTEXT_MINOR_VERSION, 1);
    SDL_GL_SetAttribute(SDL_GL_DOUBLEBUFFER, 1);
    SDL_GL_SetAttribute(SDL_GL_DEPTH_SIZE, 0);
    Uint32 flags = SDL_WINDOW_OPENGL | SDL_WINDOW_ALLOW_HIGHDPI |
                   (o->fullscreen ? SDL_WINDOW_FULLSCREEN_DESKTOP : 0);
    a->win = SDL_CreateWindow("alvis-play", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED,
                              o->width, o->height, flags);
    if (!a->win) {
        fprintf(stderr, "alvis-play: cannot open a window: %s\n", SDL_GetError());
        return 1;
    }
    a->gl = SDL_GL_CreateContext(a->win);
    if (!a->gl) {
        fprintf(stderr,
                "alvis-play: no OpenGL ES 3.1 context (%s); the renderer needs GLES 3.1 "
                "(Mesa: llvmpipe or a GPU driver with ES 3.1)\n",
                SDL_GetError());
        return 1;
    }
    SDL_GL_MakeCurrent(a->win, a->gl);
    SDL_GL_SetSwapInterval(1);
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 31) {
        fprintf(stderr, "alvis-play: got OpenGL ES %d.%d, the renderer needs 3.1 (%s)\n", major,
                minor, (const char *)glGetString(GL_VERSION));
        return 1;
    }

    alvis_renderer_desc desc;
    memset(&desc, 0, sizeof desc);
    desc.quality = o->quality;
    desc.refine_steps = o->refine;
    if ((st = alvis_renderer_create(&desc, &a->r)) != ALVIS_OK) {
        fprintf(stderr, "alvis-play: renderer: %s\n",
                a->r ? alvis_renderer_last_error(a->r) : alvis_status_message(st));
        return 1;
    }
    if ((st = alvis_renderer_set_scene(a->r, &a->scene)) != ALVIS_OK) {
        fprintf(stderr, "%s: %s\n", o->scene, alvis_renderer_last_error(a->r));
        return st == ALVIS_E_NO_MEMORY || st == ALVIS_E_GL ? 1 : 2;
    }

    glGenTextures(2, a->light_tex);
    for (int i = 0; i < 2; i++) {
        glBindTexture(GL_TEXTURE_2D, a->light_tex[i]);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, a->dec.w, a->dec.h);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    overlay_init(&a->ov);
    if (pthread_create(&a->thread, NULL, decode_main, &a->dec) != 0) {
        fprintf(stderr, "alvis-play: cannot start the decoder thread\n");
        return 1;
    }
    a->thread_started = 1;

    float centre[3];
    for (int i = 0; i < 3; i++) centre[i] = 0.5f * (a->scene.bounds_min[i] + a->scene.bounds_max[i]);
    const alvis_camera base = a->scene.camera;
    float yaw = 0.0f, pitch = 0.0f;
    int camera_dirty = 1, paused = 0, overlay_on = o->overlay, shots_done = 0, have_light = 0;
    double t0 = now_s(), video_clock = 0.0, last = t0, fps = 0.0, fps_t = t0;
    int64_t frames = 0, reused = 0, fps_frames = 0, shown_seq = -1;
    double busy_s = 0.0; /* time in loop iterations that rendered (not reused) */
    double title_t = -1.0;
    int title_reused = -1;
    alvis_frame_stats stats;
    memset(&stats, 0, sizeof stats);
    char line[OVERLAY_MAX + 1] = "";

    for (;;) {
        SDL_Event ev;
        int quit = 0;
        while (SDL_PollEvent(&ev)) {
            if (ev.type == SDL_QUIT) quit = 1;
            if (ev.type != SDL_KEYDOWN) continue;
            switch (ev.key.keysym.sym) {
            case SDLK_ESCAPE:
            case SDLK_q: quit = 1; break;
            case SDLK_SPACE: paused = !paused; break;
            case SDLK_s: overlay_on = !overlay_on; break;
            case SDLK_LEFT: yaw -= 0.0872665f; camera_dirty = 1; break;
            case SDLK_RIGHT: yaw += 0.0872665f; camera_dirty = 1; break;
            case SDLK_UP: pitch -= 0.0872665f; camera_dirty = 1; break;
            case SDLK_DOWN: pitch += 0.0872665f; camera_dirty = 1; break;
            default: break;
            }
            if (pitch > 1.4f) pitch = 1.4f;
            if (pitch < -1.4f) pitch = -1.4f;
        }
        double t = now_s();
        if (quit || (o->quit_after > 0.0 && t - t0 >= o->quit_after)) break;
        if (!paused) video_clock += t - last;
        last = t;

        if (camera_dirty) {
            alvis_camera cam;
            orbit_camera(&base, centre, yaw, pitch, &cam);
            if ((st = alvis_renderer_set_camera(a->r, &cam)) != ALVIS_OK) {
                fprintf(stderr, "alvis-play: camera: %s\n", alvis_renderer_last_error(a->r));
                return 1;
            }
            camera_dirty = 0;
        }

        /* the frame the display clock shows; the first one is waited for (nothing to show) */
        int64_t wanted = (int64_t)floor(video_clock * a->dec.info.fps + 1e-6);
        int slot;
        do {
            slot = take_frame(&a->dec, wanted);
            if (slot < 0 && !have_light) {
                pthread_mutex_lock(&a->dec.mu);
                int failed = a->dec.failed;
                pthread_mutex_unlock(&a->dec.mu);
                if (failed) break;
                SDL_Delay(1);
            }
        } while (slot < 0 && !have_light);
        if (slot >= 0 && a->dec.seq[slot] != shown_seq) {
            int next = a->light_cur ^ 1; /* not the texture the previous frame read */
            glBindTexture(GL_TEXTURE_2D, a->light_tex[next]);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, a->dec.w, a->dec.h, GL_RGBA, GL_UNSIGNED_BYTE,
                            a->dec.pixels[slot]);
            shown_seq = a->dec.seq[slot];
            a->light_cur = next;
            st = alvis_renderer_set_light_texture(a->r, 0, a->light_tex[next], a->dec.w, a->dec.h,
                                                  ALVIS_TEXTURE_SRGB);
            if (st != ALVIS_OK) {
                fprintf(stderr, "alvis-play: light: %s\n", alvis_renderer_last_error(a->r));
                return 1;
            }
            have_light = 1;
        }
        if (slot >= 0) release_slot(&a->dec, slot);
        pthread_mutex_lock(&a->dec.mu);
        int failed = a->dec.failed;
        if (failed) memcpy(err, a->dec.err, sizeof a->dec.err);
        pthread_mutex_unlock(&a->dec.mu);
        if (failed) {
            fprintf(stderr, "%s\n", err);
            return 2;
        }

        int fw = 0, fh = 0;
        SDL_GL_GetDrawableSize(a->win, &fw, &fh);
        if (fw < 1 || fh < 1) {
            SDL_Delay(10);
            continue;
        }
        /* h-anim: the animation on the wall clock, looping (an animated camera overrides the
         * arrow keys' orbit) */
        if ((st = alvis_scene_animate(&a->scene, a->anim, t - t0, a->r, err, sizeof err)) != ALVIS_OK) {
            fprintf(stderr, "alvis-play: %s\n", err);
            return st == ALVIS_E_NO_MEMORY || st == ALVIS_E_GL ? 1 : 2;
        }
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        if ((st = alvis_renderer_render(a->r, 0, 0, 0, fw, fh, &stats)) != ALVIS_OK) {
            fprintf(stderr, "alvis-play: render: %s\n", alvis_renderer_last_error(a->r));
            return 1;
        }
        frames++;
        fps_frames++;
        reused += stats.frame_reused;
        if (t - fps_t >= 0.5) {
            fps = (double)fps_frames / (t - fps_t);
            fps_frames = 0;
            fps_t = t;
        }
        snprintf(line, sizeof line,
                 "%.1f fps  light %.1f vox %.1f coarse %.1f gbuf %.1f gather %.1f filter %.1f "
                 "total %.1f ms  vpls %u%s%s%s",
                 fps, stats.ms_light, stats.ms_voxelize, stats.ms_coarse, stats.ms_gbuffer,
                 stats.ms_gather, stats.ms_filter, stats.ms_total, (unsigned)stats.vpls,
                 stats.frame_reused ? "  reused" : "", paused ? "  paused" : "",
                 stats.refine_done < stats.refine_steps ? "  refining" : "");
        if (overlay_on) {
            int scale = fh >= 720 ? 3 : 2;
            overlay_draw(&a->ov, line, fw, fh, scale);
        }
        /* the title carries the same line: at most 4 updates a second, and at once when the
         * frame starts or stops being reused */
        if (t - title_t >= 0.25 || stats.frame_reused != title_reused) {
            char title[OVERLAY_MAX + 16];
            snprintf(title, sizeof title, "alvis-play  %s", line);
            SDL_SetWindowTitle(a->win, title);
            title_t = t;
            title_reused = stats.frame_reused;
        }
        while (shots_done < o->shot_count && t - t0 >= o->shot_at[shots_done]) {
            char path[1024];
            snprintf(path, sizeof path, "%s%d.png", o->shot_prefix, shots_done);
            if (screenshot(path, fw, fh, err, sizeof err)) {
                fprintf(stderr, "%s\n", err);
                return 1;
            }
            printf("alvis-play: screenshot %s at %.2f s, video frame %lld, %dx%d\n", path, t - t0,
                   (long long)(shown_seq % a->dec.info.frame_count), fw, fh);
            fflush(stdout);
            shots_done++;
        }
        GLenum e = glGetError();
        if (e != GL_NO_ERROR) {
            fprintf(stderr, "alvis-play: GL error 0x%x\n", (unsigned)e);
            return 1;
        }
        SDL_GL_SwapWindow(a->win);
        if (!stats.frame_reused) busy_s += now_s() - t;
        else SDL_Delay(5); /* nothing changed: don't spin */
    }
    double secs = now_s() - t0;
    printf("alvis-play: %lld frames in %.2f s, %.2f fps, %lld reused, %.2f fps while playing\n",
           (long long)frames, secs, secs > 0.0 ? (double)frames / secs : 0.0, (long long)reused,
           busy_s > 0.0 ? (double)(frames - reused) / busy_s : 0.0);
    return 0;
}

int main(int argc, char **argv) {
    app *a = calloc(1, sizeof *a);
    if (!a) return 1;
    int rc = parse_options(argc, argv, &a->o);
    if (rc == 1) rc = 0;
    else if (rc == 0) rc = run(a);
    if (a->thread_started) {
        pthread_mutex_lock(&a->dec.mu);
        a->dec.quit = 1;
        pthread_cond_signal(&a->dec.cv);
        pthread_mutex_unlock(&a->dec.mu);
        pthread_join(a->thread, NULL);
    }
    if (a->r) alvis_renderer_destroy(a->r);
    if (a->gl) {
        glDeleteTextures(2, a->light_tex);
        glDeleteTextures(1, &a->ov.tex);
        glDeleteFramebuffers(1, &a->ov.fbo);
        SDL_GL_DeleteContext(a->gl);
    }
    if (a->win) SDL_DestroyWindow(a->win);
    if (a->win || a->gl) SDL_Quit();
    if (a->dec_open) decoder_free(&a->dec);
    if (a->scene_loaded) alvis_scene_free(&a->scene);
    alvis_scene_anim_free(a->anim);
    free(a);
    return rc;
}
