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
    alvis_gles__set_thread_error(r->err); /* API hook: alvis_renderer_last_error(NULL) */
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


/* ------------------------------------------------------------------ create / destroy */

/* alvis_desc_params: memplan.c (GL-free) */

static void resolve_params(alvis_renderer *r) {
    alvis_render_params p;
    alvis_desc_params(&r->desc, 1, 1, &p);
    /* fixed VPL positions (stratum centres): visibility does not depend on the video, so it
     * is cached per pixel */
    r->ga.vis_cache = alvis_gles__vis_cache_enabled(&r->desc, &p);
    if (p.tile_w * p.tile_h <= 1) p.filter = 0;
    r->p = p;
    r->ga.refine_steps = r->ga.vis_cache && r->desc.refine_steps >= 2 ? r->desc.refine_steps : 0;
}

/* API hook: the public alvis_renderer_create (gles/api.c) validates, then calls this. */
alvis_status alvis_gles__create(const alvis_renderer_desc *desc, alvis_renderer **dest) {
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
    /* hook (occupancy levels): the pass's program, where the gather marches over levels (its
     * level count also picks the gathers' march in build_programs) */
    alvis_status st = alvis_gles_voxel_levels_create(
        &r->vox.levels, alvis_gles_voxel_levels_wanted(
            r->desc.flags, r->p.voxel_res,
            (r->p.vpl_budget + r->p.tile_w * r->p.tile_h - 1) / (r->p.tile_w * r->p.tile_h)), r->err,
        sizeof r->err);
    if (st != ALVIS_OK) {
        if (r->desc.log) r->desc.log(r->desc.log_user, r->err);
        alvis_gles__set_thread_error(r->err); /* API hook: create's message survives */
        alvis_gles__destroy(r);
        return st;
    }
    st = alvis_gles__targets_choose(r);
    if (st == ALVIS_OK) st = alvis_gles__build_programs(r);
    if (st != ALVIS_OK) {
        /* keep the message reachable for the caller through the log; free everything */
        alvis_gles__destroy(r);
        return st;
    }
    glGenVertexArrays(1, &r->empty_vao);
    log_line(r, "alvis gles: %s, %s voxelizer", version,
             r->use_fragment_voxelizer ? "fragment" : "compute");
    *dest = r;
    return alvis_gles__check("gles: create", r->err, sizeof r->err);
}


void alvis_gles__destroy(alvis_renderer *r) { /* API hook: wrapped in gles/api.c */
    if (!r) return;
    alvis_gles__free_scene(r);
    alvis_gles__free_targets(r);
    alvis_gles__multires_free(r);
    alvis_gles__delete_programs(r);
    alvis_gles_voxel_levels_destroy(&r->vox.levels); /* hook (occupancy levels) */
    glDeleteVertexArrays(1, &r->empty_vao);
    free(r);
}

uint64_t alvis_gles__gpu_bytes(const alvis_renderer *r) { /* API hook: wrapped in gles/api.c */
    if (!r) return 0;
    /* the scene's buffers, and the size's targets and caches as the memory plan allocated */
    return alvis_gles__scene_bytes(r) + alvis_gles__targets_bytes(r);
}

alvis_status alvis_renderer_memory_plan(const alvis_renderer *r, alvis_memory_plan *dest) {
    if (!r || !dest) return ALVIS_E_ARGUMENT;
    *dest = r->mem;
    dest->scene_bytes = alvis_gles__scene_bytes(r); /* now (the coarse classes come later) */
    return r->mem.width > 0 ? ALVIS_OK : ALVIS_E_NOT_FOUND;
}
