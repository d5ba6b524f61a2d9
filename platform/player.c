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
 * title.
 *
 * The pieces: player.c (this file: main, the window and the loop), player_options.c,
 * player_decoder.c, player_view.c; player_internal.h says what each holds. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include <GLES3/gl31.h>
#include <SDL.h>

#include "alvis.h"
#include "alvis_io.h"
#include "alvis_video.h"
#include "player_internal.h"

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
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

/* The scene (a regular file) and the light's decoder. */
static int load_inputs(app *a, char *err, size_t errlen) {
    options *o = &a->o;
    struct stat sb;
    if (stat(o->scene, &sb) == 0 && !S_ISREG(sb.st_mode)) {
        fprintf(stderr, "%s: not a regular file (a scene is read from a file)\n", o->scene);
        return 2;
    }
    alvis_status st = alvis_scene_import_animated(o->scene, &a->scene, &a->anim, err, errlen);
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
    int rc = play_decoder_open(&a->dec, o->light, err, errlen);
    a->dec_open = a->dec.video != NULL;
    if (rc) fprintf(stderr, "%s\n", err);
    return rc;
}

/* The SDL window and its GLES 3.1 context. */
static int open_window(app *a) {
    options *o = &a->o;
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
    return 0;
}

/* The renderer, the light textures, the overlay and the decoder thread. */
static int start_renderer(app *a) {
    options *o = &a->o;
    alvis_renderer_desc desc;
    alvis_status st;
    memset(&desc, 0, sizeof desc);
    desc.quality = o->quality;
    desc.refine_steps = o->refine;
    desc.flags = o->overlay ? ALVIS_FLAG_PROFILE : 0; /* pass times for --stats (s later: 0 ms) */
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
    play_overlay_init(&a->ov);
    if (pthread_create(&a->thread, NULL, play_decode_main, &a->dec) != 0) {
        fprintf(stderr, "alvis-play: cannot start the decoder thread\n");
        return 1;
    }
    a->thread_started = 1;
    return 0;
}

/* What the main loop carries from frame to frame. */
typedef struct loop_state {
    float centre[3];
    alvis_camera base;
    float yaw, pitch;
    int camera_dirty, paused, overlay_on, shots_done, have_light, quit;
    double t0, t, video_clock, last, fps, fps_t, busy_s, title_t;
    int64_t frames, reused, fps_frames, shown_seq;
    int title_reused;
    alvis_frame_stats stats;
    char line[OVERLAY_MAX + 1];
} loop_state;

static void handle_events(loop_state *ls) {
    SDL_Event ev;
    while (SDL_PollEvent(&ev)) {
        if (ev.type == SDL_QUIT) ls->quit = 1;
        if (ev.type != SDL_KEYDOWN) continue;
        switch (ev.key.keysym.sym) {
        case SDLK_ESCAPE:
        case SDLK_q: ls->quit = 1; break;
        case SDLK_SPACE: ls->paused = !ls->paused; break;
        case SDLK_s: ls->overlay_on = !ls->overlay_on; break;
        case SDLK_LEFT: ls->yaw -= 0.0872665f; ls->camera_dirty = 1; break;
        case SDLK_RIGHT: ls->yaw += 0.0872665f; ls->camera_dirty = 1; break;
        case SDLK_UP: ls->pitch -= 0.0872665f; ls->camera_dirty = 1; break;
        case SDLK_DOWN: ls->pitch += 0.0872665f; ls->camera_dirty = 1; break;
        default: break;
        }
        if (ls->pitch > 1.4f) ls->pitch = 1.4f;
        if (ls->pitch < -1.4f) ls->pitch = -1.4f;
    }
}

/* Hands the newest decoded frame the display clock shows to the light (the first one is
 * waited for: nothing to show before). Returns 0, or the exit status of a printed error. */
static int update_light(app *a, loop_state *ls) {
    int64_t wanted = (int64_t)floor(ls->video_clock * a->dec.info.fps + 1e-6);
    int slot, failed, ended;
    do {
        slot = play_take_frame(&a->dec, wanted);
        pthread_mutex_lock(&a->dec.mu);
        failed = a->dec.failed;
        ended = a->dec.ended;
        pthread_mutex_unlock(&a->dec.mu);
        if (slot < 0 && !ls->have_light && !failed && !ended) SDL_Delay(1);
    } while (slot < 0 && !ls->have_light && !failed && !ended);
    if (slot >= 0 && a->dec.seq[slot] != ls->shown_seq) {
        int next = a->light_cur ^ 1; /* not the texture the previous frame read */
        glBindTexture(GL_TEXTURE_2D, a->light_tex[next]);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, a->dec.w, a->dec.h, GL_RGBA, GL_UNSIGNED_BYTE,
                        a->dec.pixels[slot]);
        ls->shown_seq = a->dec.seq[slot];
        a->light_cur = next;
        alvis_status st = alvis_renderer_set_light_texture(a->r, 0, a->light_tex[next], a->dec.w,
                                                           a->dec.h, ALVIS_TEXTURE_SRGB);
        if (st != ALVIS_OK) {
            fprintf(stderr, "alvis-play: light: %s\n", alvis_renderer_last_error(a->r));
            return 1;
        }
        ls->have_light = 1;
    }
    if (slot >= 0) play_release_slot(&a->dec, slot);
    pthread_mutex_lock(&a->dec.mu);
    failed = a->dec.failed;
    ended = a->dec.ended && !ls->have_light;
    pthread_mutex_unlock(&a->dec.mu);
    if (failed) {
        fprintf(stderr, "%s\n", a->dec.err);
        return 2;
    }
    if (ended) {
        fprintf(stderr, "%s: ended before its first frame\n", a->o.light);
        return 2;
    }
    return 0;
}

/* The overlay line, the window title (at most 4 updates a second, and at once when the frame
 * starts or stops being reused) and the screenshots due. */
static int present_extras(app *a, loop_state *ls, int fw, int fh) {
    const alvis_frame_stats *s = &ls->stats;
    char err[512];
    snprintf(ls->line, sizeof ls->line,
             "%.1f fps  light %.1f vox %.1f coarse %.1f gbuf %.1f gather %.1f filter %.1f "
             "total %.1f ms  vpls %u%s%s%s",
             ls->fps, s->ms_light, s->ms_voxelize, s->ms_coarse, s->ms_gbuffer, s->ms_gather,
             s->ms_filter, s->ms_total, (unsigned)s->vpls, s->frame_reused ? "  reused" : "",
             ls->paused ? "  paused" : "", s->refine_done < s->refine_steps ? "  refining" : "");
    if (ls->overlay_on) play_overlay_draw(&a->ov, ls->line, fw, fh, fh >= 720 ? 3 : 2);
    if (ls->t - ls->title_t >= 0.25 || s->frame_reused != ls->title_reused) {
        char title[OVERLAY_MAX + 16];
        snprintf(title, sizeof title, "alvis-play  %s", ls->line);
        SDL_SetWindowTitle(a->win, title);
        ls->title_t = ls->t;
        ls->title_reused = s->frame_reused;
    }
    const options *o = &a->o;
    while (ls->shots_done < o->shot_count && ls->t - ls->t0 >= o->shot_at[ls->shots_done]) {
        char path[1024];
        snprintf(path, sizeof path, "%s%d.png", o->shot_prefix, ls->shots_done);
        if (play_screenshot(path, fw, fh, err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        int64_t shown = a->dec.info.live ? ls->shown_seq : ls->shown_seq % a->dec.info.frame_count;
        printf("alvis-play: screenshot %s at %.2f s, video frame %lld, %dx%d\n", path,
               ls->t - ls->t0, (long long)shown, fw, fh);
        fflush(stdout);
        ls->shots_done++;
    }
    return 0;
}

/* One iteration of the main loop: events, camera, light, render, extras, swap. Returns 0 to
 * go on, -1 to quit, or an exit status. */
static int loop_step(app *a, loop_state *ls) {
    alvis_status st;
    handle_events(ls);
    ls->t = now_s();
    if (ls->quit || (a->o.quit_after > 0.0 && ls->t - ls->t0 >= a->o.quit_after)) return -1;
    if (!ls->paused) ls->video_clock += ls->t - ls->last;
    ls->last = ls->t;
    if (ls->camera_dirty) {
        alvis_camera cam;
        play_orbit_camera(&ls->base, ls->centre, ls->yaw, ls->pitch, &cam);
        if ((st = alvis_renderer_set_camera(a->r, &cam)) != ALVIS_OK) {
            fprintf(stderr, "alvis-play: camera: %s\n", alvis_renderer_last_error(a->r));
            return 1;
        }
        ls->camera_dirty = 0;
    }
    int rc = update_light(a, ls);
    if (rc) return rc;
    int fw = 0, fh = 0;
    SDL_GL_GetDrawableSize(a->win, &fw, &fh);
    if (fw < 1 || fh < 1) {
        SDL_Delay(10);
        return 0;
    }
    /* h-anim: the animation on the wall clock, looping (an animated camera overrides the
     * arrow keys' orbit) */
    char aerr[512] = "";
    if ((st = alvis_scene_animate(&a->scene, a->anim, ls->t - ls->t0, a->r, aerr, sizeof aerr)) != ALVIS_OK) {
        fprintf(stderr, "alvis-play: %s\n", aerr);
        return st == ALVIS_E_NO_MEMORY || st == ALVIS_E_GL ? 1 : 2;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if ((st = alvis_renderer_render(a->r, 0, 0, 0, fw, fh, &ls->stats)) != ALVIS_OK) {
        fprintf(stderr, "alvis-play: render: %s\n", alvis_renderer_last_error(a->r));
        return 1;
    }
    ls->frames++;
    ls->fps_frames++;
    ls->reused += ls->stats.frame_reused;
    if (ls->t - ls->fps_t >= 0.5) {
        ls->fps = (double)ls->fps_frames / (ls->t - ls->fps_t);
        ls->fps_frames = 0;
        ls->fps_t = ls->t;
    }
    if ((rc = present_extras(a, ls, fw, fh))) return rc;
    GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        fprintf(stderr, "alvis-play: GL error 0x%x\n", (unsigned)e);
        return 1;
    }
    SDL_GL_SwapWindow(a->win);
    if (!ls->stats.frame_reused) ls->busy_s += now_s() - ls->t;
    else SDL_Delay(5); /* nothing changed: don't spin */
    return 0;
}

static int run(app *a) {
    char err[512] = "";
    int rc;
    if ((rc = load_inputs(a, err, sizeof err)) || (rc = open_window(a)) || (rc = start_renderer(a)))
        return rc;
    loop_state *ls = calloc(1, sizeof *ls);
    if (!ls) {
        fprintf(stderr, "alvis-play: out of memory\n");
        return 1;
    }
    for (int i = 0; i < 3; i++) ls->centre[i] = 0.5f * (a->scene.bounds_min[i] + a->scene.bounds_max[i]);
    ls->base = a->scene.camera;
    ls->camera_dirty = 1;
    ls->overlay_on = a->o.overlay;
    ls->t0 = ls->last = ls->fps_t = now_s();
    ls->shown_seq = -1;
    ls->title_t = -1.0;
    ls->title_reused = -1;
    while ((rc = loop_step(a, ls)) == 0) {
    }
    if (rc < 0) {
        double secs = now_s() - ls->t0;
        printf("alvis-play: %lld frames in %.2f s, %.2f fps, %lld reused, %.2f fps while playing\n",
               (long long)ls->frames, secs, secs > 0.0 ? (double)ls->frames / secs : 0.0,
               (long long)ls->reused,
               ls->busy_s > 0.0 ? (double)(ls->frames - ls->reused) / ls->busy_s : 0.0);
        rc = 0;
    }
    free(ls);
    return rc;
}

int main(int argc, char **argv) {
    app *a = calloc(1, sizeof *a);
    if (!a) return 1;
    int rc = play_parse_options(argc, argv, &a->o);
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
    if (a->dec_open) play_decoder_free(&a->dec);
    if (a->scene_loaded) alvis_scene_free(&a->scene);
    alvis_scene_anim_free(a->anim);
    free(a);
    return rc;
}
