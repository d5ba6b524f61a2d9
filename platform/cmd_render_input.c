/* alvis render: the inputs, checked before a renderer exists: the device (context, size
 * limits, a memory estimate), the scene, the light inputs and the output frame range. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <GLES3/gl31.h>

#include "alvis_light_bind.h"
#include "cmd_render_internal.h"

/* GPU memory the gles renderer holds per output pixel (targets, G-buffer, caches), about 260
 * bytes today, plus the CPU frame and the encoder's copy: what the memory check assumes. */
#define BYTES_PER_PIXEL_GPU 260
#define BYTES_PER_PIXEL_CPU 16

/* ---- the device: context, size limits, memory ---- */

static long long phys_bytes(void) {
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? (long long)pages * page : 0;
}

static int check_size(job *j) {
    options *o = &j->o;
    if (!j->cpu) {
        GLint tex = 0, rb = 0, vp[2] = {0, 0};
        glGetIntegerv(GL_MAX_TEXTURE_SIZE, &tex);
        glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &rb);
        glGetIntegerv(GL_MAX_VIEWPORT_DIMS, vp);
        while (glGetError() != GL_NO_ERROR) {
        }
        struct { const char *name; GLint v; } lim[] = {
            {"GL_MAX_TEXTURE_SIZE", tex}, {"GL_MAX_RENDERBUFFER_SIZE", rb},
            {"GL_MAX_VIEWPORT_DIMS", vp[0] < vp[1] ? vp[0] : vp[1]}};
        for (int i = 0; i < 3; i++)
            if (lim[i].v > 0 && (o->width > lim[i].v || o->height > lim[i].v)) {
                alvis__render_say("--size %dx%d: larger than this device's %s of %d", o->width, o->height,
                                  lim[i].name, (int)lim[i].v);
                return 2;
            }
    }
    long long per = BYTES_PER_PIXEL_CPU + (j->cpu ? 0 : BYTES_PER_PIXEL_GPU);
    long long need = (long long)o->width * o->height * per, have = phys_bytes();
    if (have > 0 && need > have / 2) {
        alvis__render_say("--size %dx%d: needs about %.1f GB (%lld bytes a pixel), more than half of this "
                          "machine's %.1f GB", o->width, o->height, need / 1e9, per, have / 1e9);
        return 2;
    }
    return 0;
}

int alvis__render_open_device(job *j) {
    options *o = &j->o;
    j->cpu = !strcmp(o->backend, "cpu");
    j->kind = j->cpu ? 0 : alvis_context_kind_parse(o->backend);
    if (!j->cpu && j->kind < 0) return alvis__render_bad(o->backend, "--backend wants gles, egl, device, osmesa or cpu");
    if (j->cpu && o->refine) return alvis__render_bad("--refine", "needs a gles backend (cpu renders every frame in full)");
    if (!j->cpu) {
        alvis_status st = alvis_context_create((alvis_context_kind)j->kind, &j->ctx, j->err, sizeof j->err);
        if (st != ALVIS_OK) {
            alvis__render_say("%s", j->err[0] ? j->err : alvis_status_message(st));
            return 1;
        }
    }
    return check_size(j);
}

/* ---- the scene and its light inputs ---- */

int alvis__render_load_scene(job *j) {
    struct stat sb;
    const char *path = j->o.scene;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
        return alvis__render_bad(path, S_ISDIR(sb.st_mode) ? "is a folder, not a scene file"
                                             : "not a regular file (a scene is read from a file)");
    alvis_status st = alvis_scene_import_animated(path, &j->scene, &j->anim, j->err, sizeof j->err);
    if (st != ALVIS_OK) {
        alvis__render_say("%s", j->err[0] ? j->err : alvis_status_message(st));
        return st == ALVIS_E_NO_MEMORY ? 1 : 2;
    }
    j->scene_loaded = 1;
    if (!j->scene.has_camera) {
        alvis_camera_fit(j->scene.bounds_min, j->scene.bounds_max, &j->scene.camera);
        j->scene.has_camera = 1;
    }
    return 0;
}

/* Decoded light image size: the light's world aspect, longest side light_size. */
static void light_image_size(const alvis_light *l, int longest, int *w, int *h) {
    double ls = sqrt((double)l->edge_s[0] * l->edge_s[0] + (double)l->edge_s[1] * l->edge_s[1] +
                     (double)l->edge_s[2] * l->edge_s[2]);
    double lt = sqrt((double)l->edge_t[0] * l->edge_t[0] + (double)l->edge_t[1] * l->edge_t[1] +
                     (double)l->edge_t[2] * l->edge_t[2]);
    /* the image's horizontal axis is the uv u direction: s if uv_s is mostly along u */
    double us = fabs(l->uv_s[0]) + fabs(l->uv_t[0]) > 0 ? fabs(l->uv_s[0]) >= fabs(l->uv_t[0]) : 1;
    double wu = us ? ls : lt, hv = us ? lt : ls;
    if (!(wu > 0) || !(hv > 0)) wu = hv = 1;
    if (wu >= hv) {
        *w = longest;
        *h = (int)fmax(1.0, floor(longest * hv / wu + 0.5));
    } else {
        *h = longest;
        *w = (int)fmax(1.0, floor(longest * wu / hv + 0.5));
    }
}

static int find_light(const alvis_scene *s, const char *name) {
    int found = -1;
    if (!name) return s->light_count ? 0 : -1;
    for (uint32_t l = 0; l < s->light_count; l++) {
        const alvis_light *li = &s->lights[l];
        const alvis_mesh *m = li->mesh < s->mesh_count ? &s->meshes[li->mesh] : NULL;
        const alvis_material *mat = m && m->material >= 0 ? &s->materials[m->material] : NULL;
        if (!strcmp(li->name, name) || (m && !strcmp(m->name, name)) || (mat && !strcmp(mat->name, name)))
            found = (int)l;
    }
    return found;
}

/* Opens the light inputs; *video_frames: the longest file's frame count, *src_fps its rate. */
int alvis__render_open_lights(job *j, int64_t *video_frames, double *src_fps) {
    options *o = &j->o;
    *video_frames = 1;
    *src_fps = 0.0;
    for (int i = 0; i < o->light_args; i++) {
        light_arg *la = &o->lights[i];
        la->light = find_light(&j->scene, la->name);
        if (la->light < 0) {
            alvis__render_say("%s: --light %s%s%s matches no light in the scene", o->scene,
                              la->name ? la->name : "", la->name ? "=" : "", la->file);
            return 2;
        }
        alvis_status st = alvis_video_open(la->file, &la->video, j->err, sizeof j->err);
        if (st != ALVIS_OK) {
            alvis__render_say("%s", j->err[0] ? j->err : alvis_status_message(st));
            return st == ALVIS_E_NO_MEMORY ? 1 : 2;
        }
        alvis_video_get_info(la->video, &la->info);
        int lw, lh;
        light_image_size(&j->scene.lights[la->light], o->light_size, &lw, &lh);
        /* issue 19: a material's binding decodes at its whole texture's aspect (a wall) */
        alvis_light_bind_size(&j->scene, la->name, la->light, o->light_size, &lw, &lh);
        la->image.width = lw;
        la->image.height = lh;
        la->image.rgb = malloc((size_t)lw * (size_t)lh * 3 * sizeof(float));
        if (!la->image.rgb) {
            alvis__render_say("%s: out of memory for a %dx%d light image", la->file, lw, lh);
            return 1;
        }
        if (la->info.live) j->live_any = 1;
        if (i == 0 || la->info.frame_count > *video_frames) {
            if (!la->info.live) *video_frames = la->info.frame_count;
            if (!(o->fps > 0)) j->fps = la->info.fps;
        }
        if (i == 0) *src_fps = la->info.fps;
    }
    if (!(j->fps > 0)) j->fps = 24.0;
    return 0;
}

/* Output frames [a, b): --frames, else the whole video at the output rate (a live source: up
 * to FRAMES_MAX, ending with the source), else one. */
int alvis__render_frame_range(job *j, int64_t video_frames, double src_fps) {
    options *o = &j->o;
    if (o->frames_given == 2) {
        j->a = o->frames_a;
        j->b = o->frames_b;
    } else if (o->frames_given == 1) {
        j->a = o->start;
        j->b = o->start + o->frames_b;
    } else if (j->is_image || (!o->light_args && !j->anim)) {
        j->a = o->start;
        j->b = j->a + 1;
    } else if (j->live_any) {
        j->a = o->start;
        j->b = j->a + FRAMES_MAX;
    } else {
        j->a = o->start;
        int64_t n = o->light_args
                        ? (int64_t)floor(video_frames / (src_fps > 0 ? src_fps : j->fps) * j->fps + 1e-6)
                        : 1;
        /* h-anim: an animation plays once through (frame n would show its first pose again) */
        if (j->anim) {
            int64_t na = (int64_t)floor(alvis_scene_anim_duration(j->anim) * j->fps + 0.5);
            if (n < na) n = na;
        }
        if (n < 1) n = 1;
        if (n > FRAMES_MAX) {
            alvis__render_say("%s: %lld output frames: more than %d (give --frames)", o->lights[0].file, (long long)n, FRAMES_MAX);
            return 2;
        }
        j->b = j->a + n;
    }
    if (j->is_image && j->b - j->a != 1)
        return alvis__render_bad(j->o.out, "a single image output takes one frame (use a %04d pattern or a video)");
    return 0;
}
