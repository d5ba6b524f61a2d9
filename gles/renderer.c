/* alvis gles: the GLES 3.1 renderer of the method (see gles/alvis.h for the API).
 *
 * Per frame: light content -> VPLs (core/vpl.c on a small image: the CPU pixels themselves, or
 * a GPU downsample of the app's texture read back), interleave subsets (core) -> voxel grid
 * (fragment-stage SSBO atomics or a compute voxelizer; only when geometry changed) -> coarse
 * grid and (cell, cluster) classes (core on the CPU from a readback of the grid: it runs only
 * when geometry changed, and core is its executable specification) -> G-buffer (raster) ->
 * interleaved gather with fine marching (gather_fs.glsl) -> geometry-aware filter and
 * composite (filter_fs.glsl) -> present into the app's framebuffer (sRGB).
 * All internal images keep row 0 at the top (the projection flips y), like core's. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>
#include <cglm/cglm.h>

#include "alvis.h"
#include "alvis_voxel.h"
#include "alvis_vpl.h"
#include "gl_util.h"
#include "renderer_internal.h"

/* ------------------------------------------------------------------ helpers */

alvis_status alvis_gles__fail(alvis_renderer *r, alvis_status st, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->err, sizeof r->err, fmt, ap);
    va_end(ap);
    if (r->desc.log) r->desc.log(r->desc.log_user, r->err);
    return st;
}

static void log_line(alvis_renderer *r, const char *fmt, ...) {
    if (!r->desc.log) return;
    char line[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    r->desc.log(r->desc.log_user, line);
}

static uint64_t tex_bytes(int w, int h, int bpp) { return (uint64_t)w * (uint64_t)h * (uint64_t)bpp; }

/* ------------------------------------------------------------------ create / destroy */

void alvis_desc_params(const alvis_renderer_desc *d, int width, int height,
                       alvis_render_params *dest) {
    alvis_render_params p;
    alvis_renderer_desc zero;
    if (!d) {
        memset(&zero, 0, sizeof zero);
        d = &zero;
    }
    alvis_quality_preset(d->quality, width, height, &p);
    if (d->vpls > 0) p.vpl_budget = d->vpls;
    if (d->tile_w > 0) p.tile_w = d->tile_w;
    if (d->tile_h > 0) p.tile_h = d->tile_h;
    if (d->voxel_res > 0) p.voxel_res = d->voxel_res;
    if (d->coarse_factor > 0) p.coarse_factor = d->coarse_factor;
    if (d->flags & ALVIS_FLAG_NO_SHADOWS) p.visibility = ALVIS_VISIBILITY_NONE;
    if (d->flags & ALVIS_FLAG_NO_COARSE) p.coarse_visibility = 0;
    if (d->flags & ALVIS_FLAG_NO_FILTER) p.filter = 0;
    if (d->flags & ALVIS_FLAG_NO_NEAR_FIELD) p.near_field = 0;
    if (d->flags & ALVIS_FLAG_RATIO) p.ratio = 1;
    if (d->flags & ALVIS_FLAG_NO_RATIO) p.ratio = 0;
    if (d->flags & ALVIS_FLAG_VPL_CENTROID) p.vpl_position_mode = ALVIS_VPL_CENTROID;
    *dest = p;
}

static void resolve_params(alvis_renderer *r) {
    alvis_render_params p;
    alvis_desc_params(&r->desc, 1, 1, &p);
    /* fixed VPL positions (stratum centres): visibility does not depend on the video, so it
     * is cached per pixel */
    r->ga.vis_cache = p.vpl_position_mode == ALVIS_VPL_FIXED &&
                   p.visibility == ALVIS_VISIBILITY_VOXEL && !(r->desc.flags & ALVIS_FLAG_NO_SKIP) &&
                   (p.vpl_budget + p.tile_w * p.tile_h - 1) / (p.tile_w * p.tile_h) <= 32;
    if (p.tile_w * p.tile_h <= 1) p.filter = 0;
    r->p = p;
    r->ga.refine_steps = r->ga.vis_cache && r->desc.refine_steps >= 2 ? r->desc.refine_steps : 0;
}

alvis_status alvis_renderer_create(const alvis_renderer_desc *desc, alvis_renderer **dest) {
    if (!dest) return ALVIS_E_ARGUMENT;
    *dest = NULL;
    alvis_renderer *r = calloc(1, sizeof *r);
    if (!r) return ALVIS_E_NO_MEMORY;
    if (desc) r->desc = *desc;
    if (r->desc.refine_steps < 0 || r->desc.refine_steps > ALVIS_GLES_REFINE_MAX) {
        alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: refine_steps %d outside 0..%d",
                         r->desc.refine_steps, ALVIS_GLES_REFINE_MAX);
        free(r);
        return ALVIS_E_ARGUMENT;
    }
    const char *version = (const char *)glGetString(GL_VERSION);
    if (!version) {
        free(r);
        return ALVIS_E_GL; /* no current context */
    }
    GLint v = 0;
    glGetIntegerv(GL_MAX_FRAGMENT_SHADER_STORAGE_BLOCKS, &v);
    r->fragment_ssbo = v > 0;
    if (r->desc.voxelizer == ALVIS_VOXELIZER_FRAGMENT && !r->fragment_ssbo) {
        alvis_gles__fail(r, ALVIS_E_UNSUPPORTED,
                         "gles: the fragment voxelizer needs fragment shader storage blocks");
        alvis_status st = ALVIS_E_UNSUPPORTED;
        free(r);
        return st;
    }
    r->use_fragment_voxelizer = r->desc.voxelizer == ALVIS_VOXELIZER_FRAGMENT ||
                                (r->desc.voxelizer == ALVIS_VOXELIZER_AUTO && r->fragment_ssbo);
    resolve_params(r);
    alvis_status st = alvis_gles__build_programs(r);
    if (st != ALVIS_OK) {
        /* keep the message reachable for the caller through the log; free everything */
        alvis_renderer_destroy(r);
        return st;
    }
    glGenVertexArrays(1, &r->empty_vao);
    log_line(r, "alvis gles: %s, %s voxelizer", version,
             r->use_fragment_voxelizer ? "fragment" : "compute");
    *dest = r;
    return alvis_gles__check("gles: create", r->err, sizeof r->err);
}


void alvis_renderer_destroy(alvis_renderer *r) {
    if (!r) return;
    alvis_gles__free_scene(r);
    alvis_gles__free_targets(r);
    alvis_gles__delete_programs(r);
    glDeleteVertexArrays(1, &r->empty_vao);
    free(r);
}

const char *alvis_renderer_last_error(const alvis_renderer *r) { return r ? r->err : ""; }

uint64_t alvis_renderer_gpu_bytes(const alvis_renderer *r) {
    if (!r) return 0;
    uint64_t b = r->sc.geometry_bytes + r->vox.bytes + r->vox.class_bytes + r->vpl.bytes +
                 r->vpl.merged_bytes +
                 4 * (uint64_t)(r->ga.kcache_cap + r->ga.fcache_cap);
    /* G-buffer (3 + depth), S, U, visibility bits, output, F samples (a quarter), the list of
     * pixels whose F is evaluated (room for every pixel) */
    int w = r->tg.w, h = r->tg.h;
    b += 7 * tex_bytes(w, h, 16) + tex_bytes(w, h, 4) + tex_bytes((w + 1) / 2, (h + 1) / 2, 16);
    b += r->tg.flist_bytes;
    if (r->tg.tex_vis[1]) b += tex_bytes(w, h, 16); /* refinement's second visibility texture */
    if (r->ga.fbo_prev) b += 2 * tex_bytes(r->ga.prev_w, r->ga.prev_h, 16); /* h-incr: kept G-buffer */
    for (uint32_t i = 0; i < r->sc.light_count; i++)
        b += (r->sc.lights[i].tex_back ? 2 : 1) * tex_bytes(r->sc.lights[i].tex_w, r->sc.lights[i].tex_h, 16) +
             tex_bytes(r->sc.lights[i].small_w, r->sc.lights[i].small_h, 16);
    for (uint32_t i = 0; i < r->sc.image_count; i++) b += r->sc.image_bytes[i];
    return b;
}
