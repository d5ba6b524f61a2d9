/* alvis gles: the frame planner (planner.h). Every skip a frame makes is decided here, from
 * the state the last frames left, the serials of what changed and the parameters; each rule
 * is a row of doc/design-notes.md "What each frame skips", tested by tests/unit/test_planner.c. */
#include <string.h>

#include "planner.h"

void alvis_gles_plan_frame(const alvis_gles_plan_state *st, const alvis_gles_plan_input *in,
                           alvis_gles_plan *plan) {
    memset(plan, 0, sizeof *plan);
    int skip = !in->no_skip;
    /* nothing changed (and any refinement has converged): the last frame again */
    plan->reuse = skip && st->frame_valid && st->frame_full && st->frame_w == in->w &&
                  st->frame_h == in->h && st->frame_camera == in->camera &&
                  st->frame_geometry == in->geometry && st->frame_light == in->light;
    if (plan->reuse) return;
    plan->multires = in->multires;
    uint32_t all = in->light_count >= 32 ? ~0u : (1u << in->light_count) - 1u;
    plan->reselect = skip ? in->stale_lights & all : all;
    if (in->visibility && (st->geometry_dirty || !skip))
        plan->voxelize = in->has_dynamic && skip && in->static_voxels_match ? ALVIS_GLES_VOX_DYNAMIC
                                                                            : ALVIS_GLES_VOX_ALL;
    /* the G-buffer depends on camera and geometry, and at the lights' pixels on light content */
    plan->keep_gbuffer = skip && !in->targets_new && st->gbuf_valid &&
                         st->gbuf_camera == in->camera && st->gbuf_geometry == in->geometry &&
                         st->gbuf_emitters <= ALVIS_GLES_MAX_EMITTERS;
}

/* The visibility cache's mode (and the refinement step) for a frame that may use it. */
static void plan_cache(const alvis_gles_plan_state *st, const alvis_gles_plan_input *in,
                       const alvis_gles_plan_vpls *v, alvis_gles_plan *plan) {
    int same = st->vis_valid && !in->targets_new && !v->storage_new &&
               st->vis_camera == in->camera && st->vis_geometry == in->geometry &&
               st->vis_vpl_hash == v->hash;
    int refine = in->refine_steps < v->most ? in->refine_steps : v->most;
    if (refine < 2) refine = 0;
    /* Only meshes moved since the cache was written: the voxels that can differ are those the
     * moved meshes occupied then or occupy now, so a pair whose march visits none of them has
     * the cached answer (the shader marches the others and writes the cache). Not with
     * refinement (its cache holds the steps marched so far). */
    if (!same && !refine && in->incremental && in->swept >= 0 && st->vis_valid && !in->targets_new &&
        !v->storage_new && st->vis_camera == in->camera && st->vis_vpl_hash == v->hash &&
        st->vis_geometry != in->geometry) {
        plan->cache = ALVIS_GLES_CACHE_INCREMENTAL;
        plan->fcache = ALVIS_GLES_CACHE_MARCH_WRITE; /* F samples: the G-buffer changed */
        return;
    }
    /* A frame that marches writes the cache, so the frame after a change (a camera cut, an
     * object coming to rest) is already cached. Writing costs the marches of the VPLs dark
     * in this frame (the bits must hold every VPL for the next video frames) and little else
     * (measured: moving frames no slower): while things keep changing and over 10% of the
     * VPLs are dark, the frame marches only the lit ones and writes nothing. */
    int steady = !st->frames_done || (st->last_camera == in->camera &&
                                      st->last_geometry == in->geometry &&
                                      st->last_vpl_hash == v->hash);
    plan->cache = same ? ALVIS_GLES_CACHE_CACHED
                  : steady || v->dark * 10 <= v->total ? ALVIS_GLES_CACHE_MARCH_WRITE
                                                       : ALVIS_GLES_CACHE_MARCH;
    if (refine) {
        /* progressive: a change restarts at step 0 (marched and written while moving, too);
         * each frame adds a step until the cache holds them all */
        int have = same ? st->refine_have : 0;
        plan->refine_step = have < refine ? have : refine;
        plan->cache = plan->refine_step < refine ? ALVIS_GLES_CACHE_REFINE : ALVIS_GLES_CACHE_CACHED;
        plan->refine = refine;
    }
    plan->fcache = plan->cache == ALVIS_GLES_CACHE_REFINE
                       ? (plan->refine_step ? ALVIS_GLES_CACHE_CACHED : ALVIS_GLES_CACHE_MARCH_WRITE)
                       : plan->cache;
}

void alvis_gles_plan_gather(const alvis_gles_plan_state *st, const alvis_gles_plan_input *in,
                            const alvis_gles_plan_vpls *v, alvis_gles_plan *plan) {
    int skip = !in->no_skip;
    plan->cache = plan->fcache = ALVIS_GLES_CACHE_MARCH;
    plan->refine = plan->refine_step = 0;
    /* the multiresolution gather marches every frame: the caches hold pixels, not its texels */
    if (in->vis_cache && v->passes <= 1 && v->power_ok && !in->multires) plan_cache(st, in, v, plan);
    /* The coarse classes only save fine-march steps (the same answers: they are only ever
     * conservative), and classifying costs about three frames' savings. So they are built
     * for the ALVIS_GLES_CLASSIFY_AFTER-th full march of this geometry (a refinement step
     * counts 1/K; the ones before march without them): a frame served by the visibility
     * cache, a single-frame render or geometry moving every frame never pays for them. */
    int vis = in->visibility;
    plan->work = !vis                                    ? 0.0
                 : plan->cache == ALVIS_GLES_CACHE_CACHED ? 0.0
                 : plan->cache == ALVIS_GLES_CACHE_REFINE ? 1.0 / (double)plan->refine
                                                          : 1.0;
    /* The classification runs on a worker thread (pass_voxels.c): the frame that starts it and
     * the ones after march without classes (the same image: classes only skip steps) until
     * its classes are uploaded at the start of a later frame (classes_done). NO_SKIP and
     * ALVIS_CLASSIFY=inline wait. */
    int voxelized = plan->voxelize != ALVIS_GLES_VOX_NONE;
    int dirty = voxelized || (st->classes_dirty && !in->classes_done);
    int pending = !voxelized && st->classes_pending && !in->classes_done;
    double marched = voxelized ? 0.0 : st->march_work;
    plan->classify = plan->classify_deferred = plan->classify_wait = 0;
    if (vis && in->coarse && (dirty || !skip) && !pending) {
        int due = !skip || (plan->work > 0.0 && marched + plan->work >= ALVIS_GLES_CLASSIFY_AFTER - 1e-9);
        int wait = !skip || in->classify_inline;
        if (due && (wait || !in->classify_busy)) {
            plan->classify = 1;
            plan->classify_wait = wait;
        } else if (plan->work > 0.0) {
            plan->classify_deferred = 1; /* (or an older grid's classification still runs) */
        }
    }
    plan->use_classes = vis && in->coarse && (plan->classify_wait || !dirty);
    /* (an incremental frame follows a move, so its classes are only current if built now) */
    if (plan->cache == ALVIS_GLES_CACHE_INCREMENTAL)
        plan->use_classes = vis && in->coarse && plan->classify_wait;
    plan->refine_total = plan->refine ? plan->refine : 1;
    plan->refine_done = !plan->refine ? 1
                        : plan->cache == ALVIS_GLES_CACHE_REFINE ? plan->refine_step + 1
                                                                 : plan->refine;
}

void alvis_gles_plan_commit(alvis_gles_plan_state *st, const alvis_gles_plan_input *in,
                            const alvis_gles_plan_vpls *v, const alvis_gles_plan *plan) {
    if (plan->reuse) return;
    if (in->classes_done) st->classes_dirty = st->classes_pending = 0;
    if (plan->voxelize != ALVIS_GLES_VOX_NONE) {
        st->geometry_dirty = 0;
        st->classes_dirty = 1;
        st->classes_pending = 0; /* a result for the old grid is discarded */
        st->march_work = 0.0;
    }
    st->gbuf_valid = 1;
    st->gbuf_camera = in->camera;
    st->gbuf_geometry = in->geometry;
    if (in->targets_new || v->storage_new) st->vis_valid = 0;
    st->last_camera = in->camera;
    st->last_geometry = in->geometry;
    st->last_vpl_hash = v->hash;
    st->frames_done++;
    if (plan->classify && plan->classify_wait) st->classes_dirty = 0;
    else if (plan->classify) st->classes_pending = 1;
    st->march_work += plan->work;
    if (plan->cache == ALVIS_GLES_CACHE_MARCH) st->vis_valid = 0; /* its bits were overwritten */
    if (plan->cache == ALVIS_GLES_CACHE_REFINE) st->refine_have = plan->refine_step + 1;
    if (plan->cache == ALVIS_GLES_CACHE_MARCH_WRITE || plan->cache == ALVIS_GLES_CACHE_REFINE ||
        plan->cache == ALVIS_GLES_CACHE_INCREMENTAL) {
        st->vis_valid = 1;
        st->vis_camera = in->camera;
        st->vis_geometry = in->geometry;
        st->vis_vpl_hash = v->hash;
    }
    st->frame_valid = 1;
    st->frame_full = plan->refine_done == plan->refine_total;
    st->frame_refine_steps = plan->refine_total;
    st->frame_w = in->w;
    st->frame_h = in->h;
    st->frame_camera = in->camera;
    st->frame_geometry = in->geometry;
    st->frame_light = in->light;
}
