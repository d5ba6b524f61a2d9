/* alvis gles: one frame (alvis_renderer_render): the planner says what it does, the passes do it. */
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "gl_util.h"
#include "renderer_internal.h"

/* Pass timing: alvis_gles__mark (gles/api.c), only with ALVIS_FLAG_PROFILE: GPU timer queries
 * where the driver has them, else glFinish-bracketed CPU time. */

/* The app's fixed-function state must not reach the passes (a scissor left on would clip
 * them, a colour mask would drop writes); render() leaves these at their defaults. */
static void default_state(void) {
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glDisable(GL_RASTERIZER_DISCARD);
    glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    glDisable(GL_SAMPLE_COVERAGE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glStencilMask(0xFFu);
}

/* What changed since the last frame, and the parameters, for the planner. */
static void plan_input(alvis_renderer *r, int w, int h, int targets_new,
                       alvis_gles_plan_input *in) {
    memset(in, 0, sizeof *in);
    if (!r->vox.classify_mode) { /* once per renderer: ALVIS_CLASSIFY=inline, the old way */
        const char *e = getenv("ALVIS_CLASSIFY");
        r->vox.classify_mode = e && !strcmp(e, "inline") ? 2 : 1;
    }
    in->classify_inline = r->vox.classify_mode == 2;
    in->camera = r->camera_serial;
    in->geometry = r->geometry_serial;
    in->light = r->light_serial;
    in->w = w;
    in->h = h;
    in->targets_new = targets_new;
    in->light_count = r->sc.light_count;
    in->stale_lights = alvis_gles__vpls_stale(r);
    in->has_dynamic = r->sc.occluder_count > r->sc.occluder_static;
    in->no_skip = (r->desc.flags & ALVIS_FLAG_NO_SKIP) != 0;
    in->visibility = r->p.visibility == ALVIS_VISIBILITY_VOXEL;
    in->coarse = r->p.coarse_visibility;
    in->vis_cache = r->ga.vis_cache;
    in->refine_steps = r->ga.refine_steps;
    in->incremental = ALVIS_GLES_INCREMENTAL(r);
    in->multires = r->p.multires > 0 ? r->p.multires : 0;
    in->swept = -1; /* (after voxelizing) */
    in->classes_done = r->vox.classes_ready;
    in->classify_busy = alvis_gles__classify_busy(r);
    /* only a frame that voxelizes asks whether the static voxels still fit */
    in->static_voxels_match = in->visibility && in->has_dynamic && !in->no_skip &&
                              r->st.geometry_dirty && alvis_gles__voxels_static_match(r);
}

/* This frame's VPLs for the cache decision (and the factor caches sized for them). */
static void plan_vpls(alvis_renderer *r, int w, int h, alvis_gles_plan_vpls *v) {
    int per_pass = 1;
    memset(v, 0, sizeof *v);
    v->most = 1;
    v->passes = alvis_gles__gather_passes(r, &v->most, &per_pass); /* most: VPLs per subset */
    if (r->ga.vis_cache && !(r->mem.dropped & ALVIS_MEMORY_DROPPED_VIS_CACHE))
        v->storage_new = alvis_gles__gather_caches(r, w, h, v->most);
    v->power_ok = r->vpl.power_ok;
    v->total = r->vpl.total;
    v->dark = r->vpl.dark;
    v->hash = r->vpl.hash;
}

/* The whole frame again: nothing changed, at the cost of the present pass. */
static alvis_status reuse_frame(alvis_renderer *r, unsigned fb, int x, int y, int w, int h,
                                int timing, double *t, alvis_frame_stats *s) {
    alvis_gles__present(r, fb, x, y, w, h);
    s->frame_reused = 1;
    s->memory_dropped = r->mem.dropped;
    s->refine_done = s->refine_steps = r->st.frame_refine_steps; /* converged */
    alvis_gles__mark(r, timing, t, &s->ms_filter);
    s->ms_total = s->ms_filter;
    alvis_gles__timing_end(r, timing, s); /* API hook: GPU times */
    s->vpls = (uint32_t)r->vpl.total;
    memcpy(s->voxel_res, r->vox.grid.res, sizeof s->voxel_res);
    return alvis_gles__check("gles: render", r->err, sizeof r->err);
}

/* The passes after the VPLs, as planned: G-buffer, classes, gather, F, filter, present. */
static alvis_status run_passes(alvis_renderer *r, const alvis_gles_plan *plan, unsigned fb,
                               int x, int y, int w, int h, int timing, double *t,
                               alvis_frame_stats *s) {
    r->st.gbuf_emitters = alvis_gles__gbuffer_draw(r, w, h, plan->keep_gbuffer);
    s->gbuffer_reused = plan->keep_gbuffer;
    if (plan->multires) alvis_gles__multires_prepare(r, w, h); /* pyramid, levels, need */
    alvis_gles__mark(r, timing, t, &s->ms_gbuffer);
    if (plan->classify) { /* started on a worker (NO_SKIP: waited for) */
        alvis_status st = alvis_gles__classify(r, plan->classify_wait);
        if (st != ALVIS_OK) return st;
    }
    s->classified = plan->classify;
    s->classify_deferred = plan->classify_deferred;
    s->coarse_unoccluded_fraction = r->vox.unoccluded_fraction;
    alvis_gles__mark(r, timing, t, &s->ms_coarse);
    if (plan->multires) alvis_gles__multires_gather(r, w, h, plan); /* the pixels and levels */
    else alvis_gles__gather_draw(r, w, h, plan);
    /* the G-buffer the cache holds, for the next incremental frame */
    if (ALVIS_GLES_INCREMENTAL(r) && r->tg.fbo_gprev &&
        (plan->cache == ALVIS_GLES_CACHE_MARCH_WRITE || plan->cache == ALVIS_GLES_CACHE_INCREMENTAL))
        alvis_gles__gather_keep_gbuffer(r, w, h);
    /* the factor cache written now is read by later frames' draws */
    if (plan->cache == ALVIS_GLES_CACHE_MARCH_WRITE || plan->cache == ALVIS_GLES_CACHE_REFINE ||
        plan->cache == ALVIS_GLES_CACHE_INCREMENTAL)
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    s->vis_cached = plan->cache == ALVIS_GLES_CACHE_CACHED;
    s->vis_incremental = plan->cache == ALVIS_GLES_CACHE_INCREMENTAL;
    if (s->vis_incremental) {
        s->swept_boxes = (uint32_t)r->ga.box_count;
        /* (reading the counters waits for the gather: ALVIS_FLAG_PROFILE only) */
        if (timing) alvis_gles__gather_counts(r, &s->pairs_remarched, &s->pairs_total);
    }
    s->refine_steps = plan->refine_total;
    s->refine_done = plan->refine_done;
    alvis_gles__mark(r, timing, t, &s->ms_gather);
    if (r->p.ratio && r->p.filter && r->p.tile_w * r->p.tile_h > 1) {
        alvis_gles__filter_f(r, w, h, plan->fcache);
        if (plan->multires) alvis_gles__multires_f(r, w, h);
        if (plan->fcache == ALVIS_GLES_CACHE_MARCH_WRITE) glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    }
    s->f_listed = 0;
    alvis_gles__filter_draw(r, w, h, timing ? &s->f_listed : NULL);
    alvis_gles__present(r, fb, x, y, w, h);
    alvis_gles__mark(r, timing, t, &s->ms_filter);
    return ALVIS_OK;
}

/* API hook: the public alvis_renderer_render (gles/api.c) checks the target, then calls this */
alvis_status alvis_gles__render(alvis_renderer *r, unsigned int framebuffer, int x, int y,
                                int w, int h, alvis_frame_stats *stats) {
    alvis_frame_stats s;
    memset(&s, 0, sizeof s);
    if (!r) return ALVIS_E_ARGUMENT;
    if (!r->has_scene) return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: no scene set");
    alvis_status st;
    GLint maxdim = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxdim);
    if (w < 1 || h < 1 || w > maxdim || h > maxdim)
        return alvis_gles__fail(r, ALVIS_E_LIMIT, "gles: size %dx%d outside 1..%d", w, h, maxdim);
    default_state();
    /* a background classification that finished: its classes uploaded (or discarded) */
    st = alvis_gles__classify_poll(r);
    /* the GPU's light totals of the last video frame, if ready: do the budget shares move? */
    if (st == ALVIS_OK) st = alvis_gles__powers_check(r);
    if (st != ALVIS_OK) return st;
    /* the targets are made (or remade) after the VPL selection, when the memory plan knows
     * this frame's counts: a budget it cannot meet refuses before anything is allocated */
    int targets_new = alvis_gles__targets_stale(r, w, h);
    /* API hook: times only with ALVIS_FLAG_PROFILE (timer queries or glFinish, gles/api.c) */
    int timing = stats != NULL && (r->desc.flags & ALVIS_FLAG_PROFILE) != 0;
    double t, t_start;
    alvis_gles__timing_begin(r, timing, &t);
    t_start = t;
    alvis_gles_plan_input in;
    alvis_gles_plan plan;
    plan_input(r, w, h, targets_new, &in);
    alvis_gles_plan_frame(&r->st, &in, &plan);
    if (plan.reuse) {
        st = reuse_frame(r, framebuffer, x, y, w, h, timing, &t, &s);
        if (stats) *stats = s;
        return st;
    }
    st = alvis_gles__vpls_update(r, plan.reselect, &s.vpls_reselected, &s.strata_skipped);
    if (st != ALVIS_OK) return st;
    s.vpls = (uint32_t)r->vpl.total;
    alvis_gles__mark(r, timing, &t, &s.ms_light);
    /* the size's plan with this frame's counts and the scene's buffers, before the grid is
     * made: the budget's last step lowers the grid's resolution; a refusal leaves the grid
     * and the targets as they were */
    st = alvis_gles__memory_decide(r, w, h);
    if (st != ALVIS_OK) return st;
    if (in.visibility && r->mem.voxel_res && r->mem.voxel_res != alvis_gles__grid_res(r)) {
        /* another resolution (the budget lowered it, or gave it back): every occluder
         * voxelized again, and the visibility cache (of the old grid) stale */
        r->vox.static_valid = 0;
        r->st.vis_valid = 0;
        plan.voxelize = ALVIS_GLES_VOX_ALL;
    }
    if (in.visibility && r->mem.voxel_res) r->vox.res = r->mem.voxel_res;
    if (plan.voxelize != ALVIS_GLES_VOX_NONE) {
        st = alvis_gles__voxelize(r, plan.voxelize, &s.triangles_voxelized);
        if (st != ALVIS_OK) return st;
        /* hook (occupancy levels): OR-reduce the new grid for the gather's march */
        st = alvis_gles_voxel_levels_build(&r->vox.levels, &r->vox.grid, r->vox.ssbo, r->err,
                                           sizeof r->err);
        if (st != ALVIS_OK) return st;
        r->vox.bytes += alvis_gles_voxel_levels_bytes(&r->vox.levels);
        s.voxelized = 1;
    }
    alvis_gles__mark(r, timing, &t, &s.ms_voxelize);
    int created = 0;
    st = alvis_gles__targets_ensure(r, w, h, &created);
    if (st != ALVIS_OK) return st;
    if (created && !in.targets_new) { /* the budget changed the formats: nothing kept */
        in.targets_new = 1;
        plan.keep_gbuffer = 0;
    }
    if (r->mem.dropped & ALVIS_MEMORY_DROPPED_VIS_CACHE) in.vis_cache = in.refine_steps = 0;
    s.memory_dropped = r->mem.dropped;
    /* the incremental re-march needs the plan's second bits and G-buffer copy, the copy filled
     * by the frame that wrote the cache */
    in.incremental = in.incremental && in.vis_cache && r->tg.gprev_valid && r->tg.tex_vis[1];
    /* what the meshes moved since the visibility cache was written swept (the grid is now
     * this frame's) */
    if (in.incremental) in.swept = alvis_gles__swept_boxes(r);
    alvis_gles_plan_vpls v;
    plan_vpls(r, w, h, &v);
    alvis_gles_plan_gather(&r->st, &in, &v, &plan);
    if (r->mem.dropped & ALVIS_MEMORY_DROPPED_F_FACTORS) plan.fcache = ALVIS_GLES_CACHE_MARCH;
    alvis_gles__mark(r, timing, &t, &s.ms_gather); /* the caches' buffers: counted with the gather */
    st = run_passes(r, &plan, framebuffer, x, y, w, h, timing, &t, &s);
    if (st != ALVIS_OK) return st;
    if (plan.multires && stats) /* (waits for the level pass) */
        alvis_gles__multires_counts(r, s.mres_pixels, (int)(sizeof s.mres_pixels / sizeof s.mres_pixels[0]));
    s.ms_total = timing ? t - t_start : 0.0;
    alvis_gles__timing_end(r, timing, &s); /* API hook: GPU times */
    memcpy(s.voxel_res, r->vox.grid.res, sizeof s.voxel_res);
    st = alvis_gles__check("gles: render", r->err, sizeof r->err);
    if (st != ALVIS_OK) return st;
    alvis_gles_plan_commit(&r->st, &in, &v, &plan);
    r->vox.classes_ready = 0; /* the planner knows */
    /* the cache now holds this frame's visibility: what later moves are measured against */
    if (plan.cache == ALVIS_GLES_CACHE_MARCH_WRITE || plan.cache == ALVIS_GLES_CACHE_REFINE ||
        plan.cache == ALVIS_GLES_CACHE_INCREMENTAL)
        alvis_gles__vis_snapshot(r);
    if (stats) *stats = s;
    return ALVIS_OK;
}
