/* The GLES frame planner (gles/planner.c) without a GPU: one case per row of
 * doc/design-notes.md "What each frame skips (gles)", each checking what the row says a frame
 * skips and when, against the rule written there (not against the planner's own formulas): a
 * small simulated renderer (serials that count changes, a VPL hash, the state the planner's
 * commit moves on) drives plan_frame, plan_gather and commit frame by frame. */
#include <string.h>

#include "harness.h"
#include "planner.h"

/* A simulated renderer: its serials, parameters, this frame's VPL facts, the planner state. */
typedef struct sim {
    alvis_gles_plan_state st;
    alvis_gles_plan_input in;
    alvis_gles_plan_vpls v;
    alvis_gles_plan plan;
    /* the background classification (pass_voxels.c): frames until it finishes (-1: none),
     * how long one takes (1: done by the next frame), whether its grid has been voxelized
     * since (the renderer then discards it: no classes_done) */
    int job, job_len, job_stale;
} sim;

/* a renderer after set_scene: every serial new, geometry to voxelize; one light, fixed VPLs
 * (the visibility cache on), voxel and coarse visibility, 16 VPLs a subset in one pass */
static void sim_init(sim *s) {
    memset(s, 0, sizeof *s);
    s->in.camera = s->in.geometry = s->in.light = 1;
    s->in.w = 64;
    s->in.h = 48;
    s->in.light_count = 1;
    s->in.stale_lights = 1;
    s->in.visibility = s->in.coarse = s->in.vis_cache = 1;
    s->st.geometry_dirty = s->st.classes_dirty = 1;
    s->v.most = 16;
    s->v.passes = 1;
    s->v.power_ok = 1;
    s->v.total = 256;
    s->v.hash = 100;
    s->job = -1;
    s->job_len = 1;
}

/* one frame: plan it, "render" it, commit (the G-buffer pass drew one emitter; the VPLs the
 * frame reselected are no longer stale; voxelizing cleans the geometry) */
static const alvis_gles_plan *frame(sim *s) {
    /* the frame's start polls the job: a finished one of the current grid is uploaded (and
     * stays news for the planner until a frame that is not a reuse commits it) */
    if (s->job == 0) {
        s->in.classes_done = s->in.classes_done || !s->job_stale;
        s->job = -1;
    }
    s->in.classify_busy = s->job > 0;
    alvis_gles_plan_frame(&s->st, &s->in, &s->plan);
    if (!s->plan.reuse) {
        alvis_gles_plan_gather(&s->st, &s->in, &s->v, &s->plan);
        alvis_gles_plan_commit(&s->st, &s->in, &s->v, &s->plan);
        s->st.gbuf_emitters = 1;
        s->in.stale_lights &= ~s->plan.reselect;
        s->in.classes_done = 0;
        if (s->plan.voxelize != ALVIS_GLES_VOX_NONE) s->job_stale = 1;
        if (s->plan.classify && !s->plan.classify_wait) {
            s->job = s->job_len; /* (a running one is cancelled first) */
            s->job_stale = 0;
        }
    }
    if (s->job > 0) s->job--;
    s->in.targets_new = 0;
    s->v.storage_new = 0;
    return &s->plan;
}

static void move_camera(sim *s) { s->in.camera++; }
static void move_geometry(sim *s) {
    s->in.geometry++;
    s->st.geometry_dirty = s->st.classes_dirty = 1; /* as set_mesh_transform */
}
static void new_video_frame(sim *s) {
    s->in.light++;
    s->in.stale_lights |= 1;
}

/* Row "voxelization, coarse classes": skipped while geometry is unchanged; a moved mesh
 * voxelizes again, a camera move or a new light frame does not. */
static void test_row_voxelization(void) {
    sim s;
    sim_init(&s);
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_ALL);
    move_camera(&s);
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_NONE);
    new_video_frame(&s);
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_NONE);
    move_geometry(&s);
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_ALL);
    /* NO_SKIP voxelizes every frame; no visibility never voxelizes */
    s.in.no_skip = 1;
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_ALL);
    sim_init(&s);
    s.in.visibility = 0;
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_NONE && !s.plan.classify);
}

/* Row "voxelizing the static meshes": only dynamic meshes moved and the grid held: the static
 * voxels are kept (copied, the dynamic meshes on top); a grid or static change, a scene
 * without dynamic meshes, or NO_SKIP voxelize everything. */
static void test_row_static_voxels(void) {
    sim s;
    sim_init(&s);
    s.in.has_dynamic = 1;
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_ALL); /* nothing kept yet */
    move_geometry(&s);
    s.in.static_voxels_match = 1;
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_DYNAMIC);
    move_geometry(&s);
    s.in.static_voxels_match = 0; /* the grid's bounds grew, or a static mesh moved */
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_ALL);
    move_geometry(&s);
    s.in.static_voxels_match = 1;
    s.in.has_dynamic = 0;
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_ALL);
    s.in.has_dynamic = 1;
    s.in.no_skip = 1;
    move_geometry(&s);
    CHECK(frame(&s)->voxelize == ALVIS_GLES_VOX_ALL);
}

/* Row "classification": deferred until the third full march of a geometry; cached frames
 * march nothing and do not count; a refinement step counts 1/K; classified once. */
static void test_row_classification(void) {
    sim s;
    sim_init(&s);
    s.in.vis_cache = 0; /* every frame marches in full */
    const alvis_gles_plan *p = frame(&s);
    CHECK(!p->classify && p->classify_deferred);
    move_camera(&s);
    p = frame(&s);
    CHECK(!p->classify && p->classify_deferred);
    move_camera(&s);
    p = frame(&s);
    CHECK(p->classify && !p->classify_wait && !p->classify_deferred); /* the third march starts it */
    move_camera(&s);
    p = frame(&s);
    CHECK(!p->classify && !p->classify_deferred); /* classes current (done in the background) */
    move_geometry(&s);                            /* a new geometry starts over */
    CHECK(!frame(&s)->classify);
    /* cached frames march nothing: never classified by them */
    sim_init(&s);
    frame(&s); /* marches (and writes the cache) */
    for (int i = 0; i < 6; i++) {
        new_video_frame(&s);
        p = frame(&s);
        CHECK(p->cache == ALVIS_GLES_CACHE_CACHED && !p->classify && !p->classify_deferred);
    }
    /* refinement K = 4: each step is a quarter march, so 3 full marches take 12 steps */
    sim_init(&s);
    s.in.refine_steps = 4;
    s.in.vis_cache = 1;
    int classified_at = -1;
    for (int f = 0; f < 16 && classified_at < 0; f++) {
        move_camera(&s); /* keeps refinement restarting: each frame marches one step */
        if (frame(&s)->classify) classified_at = f;
    }
    CHECK(classified_at == 11);
    /* NO_SKIP classifies every frame, and waits for it */
    sim_init(&s);
    s.in.no_skip = 1;
    CHECK(frame(&s)->classify && s.plan.classify_wait && frame(&s)->classify && s.plan.classify_wait);
    /* ALVIS_CLASSIFY=inline: the third march classifies and waits, its classes in use */
    sim_init(&s);
    s.in.vis_cache = 0;
    s.in.classify_inline = 1;
    for (int f = 0; f < 3; f++) {
        move_camera(&s);
        p = frame(&s);
    }
    CHECK(p->classify && p->classify_wait && p->use_classes);
    /* a classification of 3 frames: started once, none while it runs, then current */
    sim_init(&s);
    s.in.vis_cache = 0;
    s.job_len = 3;
    int started = 0;
    for (int f = 0; f < 6; f++) { /* started at the third, delivered at the sixth */
        move_camera(&s);
        started += frame(&s)->classify;
    }
    CHECK(started == 1 && !s.plan.classify && !s.st.classes_dirty);
    /* the geometry changes while it runs: its result is discarded; the new grid's third march
     * waits (deferred) while the old job still runs, and starts the frame after it ends */
    sim_init(&s);
    s.in.vis_cache = 0;
    s.job_len = 6;
    for (int f = 0; f < 3; f++) {
        move_camera(&s);
        frame(&s);
    }
    CHECK(s.plan.classify && s.job > 0);
    move_geometry(&s);
    int at = -1, deferred_busy = 0;
    for (int f = 0; f < 10 && at < 0; f++) {
        move_camera(&s);
        p = frame(&s);
        CHECK(!p->use_classes);
        if (p->classify) at = f;
        deferred_busy += f >= 2 && p->classify_deferred && s.in.classify_busy;
    }
    /* the old job runs until the start of the new grid's sixth frame: its third, fourth and
     * fifth are due but wait */
    CHECK(at == 5 && deferred_busy == 3);
}

/* Row "fine marches of UNOCCLUDED pairs": the gather skips them whenever the classes are
 * current (built this frame or still valid), never with stale or no classes. */
static void test_row_unoccluded_pairs(void) {
    sim s;
    sim_init(&s);
    s.in.vis_cache = 0;
    CHECK(!frame(&s)->use_classes); /* deferred: no classes yet */
    move_camera(&s);
    CHECK(!frame(&s)->use_classes);
    move_camera(&s);
    CHECK(!frame(&s)->use_classes); /* started this frame, off the render thread */
    move_camera(&s);
    CHECK(frame(&s)->use_classes);  /* uploaded at this frame's start */
    move_camera(&s);
    CHECK(frame(&s)->use_classes);
    move_geometry(&s);
    CHECK(!frame(&s)->use_classes); /* stale */
    s.in.coarse = 0;
    move_camera(&s);
    CHECK(!frame(&s)->use_classes);
}

/* Row "all marching and the VPL geometry": camera, geometry and VPL positions unchanged: a
 * new video frame reads the cache; any of the three changing marches again. */
static void test_row_visibility_cache(void) {
    sim s;
    sim_init(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    new_video_frame(&s);
    const alvis_gles_plan *p = frame(&s);
    CHECK(p->cache == ALVIS_GLES_CACHE_CACHED && p->fcache == ALVIS_GLES_CACHE_CACHED);
    CHECK(p->reselect == 1); /* the light is selected again, only visibility comes cached */
    move_camera(&s);
    CHECK(frame(&s)->cache != ALVIS_GLES_CACHE_CACHED);
    move_geometry(&s);
    CHECK(frame(&s)->cache != ALVIS_GLES_CACHE_CACHED);
    new_video_frame(&s);
    s.v.hash++; /* VPL positions moved (centroid positions, a new subset layout) */
    CHECK(frame(&s)->cache != ALVIS_GLES_CACHE_CACHED);
    /* new targets or reallocated factor caches hold nothing */
    new_video_frame(&s);
    s.in.targets_new = 1;
    CHECK(frame(&s)->cache != ALVIS_GLES_CACHE_CACHED);
    new_video_frame(&s);
    s.v.storage_new = 1;
    CHECK(frame(&s)->cache != ALVIS_GLES_CACHE_CACHED);
    /* not enabled, more than one gather pass, or powers beyond the uniform block: march */
    s.v.passes = 2;
    new_video_frame(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH);
    s.v.passes = 1;
    s.v.power_ok = 0;
    new_video_frame(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH);
    s.v.power_ok = 1;
    s.in.vis_cache = 0;
    frame(&s);
    new_video_frame(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH);
}

/* Row "multiresolution gather": its frames march (the caches hold pixels, not the levels'
 * texels) and say their levels; an unchanged frame is still reused whole. */
static void test_row_multires(void) {
    sim s;
    sim_init(&s);
    s.in.multires = 2;
    s.in.refine_steps = 4;
    const alvis_gles_plan *p = frame(&s);
    CHECK(p->multires == 2 && p->cache == ALVIS_GLES_CACHE_MARCH && p->fcache == ALVIS_GLES_CACHE_MARCH);
    CHECK(p->refine == 0 && p->refine_done == p->refine_total);
    new_video_frame(&s);
    p = frame(&s);
    CHECK(p->cache == ALVIS_GLES_CACHE_MARCH && !p->reuse);
    p = frame(&s); /* nothing changed */
    CHECK(p->reuse);
    s.in.multires = 0; /* (the same sim without it: cached) */
    new_video_frame(&s);
    frame(&s);
    new_video_frame(&s);
    CHECK(frame(&s)->cache != ALVIS_GLES_CACHE_MARCH);
}

/* Row "a second march after a change": a marching frame writes the cache even while the
 * camera keeps moving, so the first still frame is cached; not while over 10% of the VPLs
 * are dark and things keep changing. */
static void test_row_second_march(void) {
    sim s;
    sim_init(&s);
    frame(&s);
    for (int i = 0; i < 3; i++) {
        move_camera(&s);
        new_video_frame(&s);
        CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    }
    new_video_frame(&s); /* the camera comes to rest */
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_CACHED);
    /* a quarter of the light black while moving: march the lit VPLs only, write nothing */
    s.v.dark = s.v.total / 4;
    move_camera(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH);
    new_video_frame(&s); /* still: steady again, written */
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    new_video_frame(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_CACHED);
    /* exactly 10% dark still writes */
    s.v.dark = s.v.total / 10;
    s.v.total = s.v.dark * 10;
    move_camera(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
}

/* Row "VPL selection": a light whose content is unchanged keeps its VPLs; a new frame of one
 * light reselects that light only; NO_SKIP reselects every light. */
static void test_row_vpl_selection(void) {
    sim s;
    sim_init(&s);
    s.in.light_count = 3;
    s.in.stale_lights = 7;
    CHECK(frame(&s)->reselect == 7);
    move_camera(&s);
    CHECK(frame(&s)->reselect == 0);
    s.in.light++;
    s.in.stale_lights |= 2;
    CHECK(frame(&s)->reselect == 2);
    s.in.no_skip = 1;
    move_camera(&s);
    CHECK(frame(&s)->reselect == 7);
}

/* Row "the G-buffer": camera and geometry unchanged, light content new: kept (only the lights'
 * pixels redrawn); a camera or geometry change, new targets or more emitters than the stencil
 * tells apart draw it all. */
static void test_row_gbuffer(void) {
    sim s;
    sim_init(&s);
    CHECK(!frame(&s)->keep_gbuffer);
    new_video_frame(&s);
    CHECK(frame(&s)->keep_gbuffer);
    move_camera(&s);
    CHECK(!frame(&s)->keep_gbuffer);
    move_geometry(&s);
    CHECK(!frame(&s)->keep_gbuffer);
    new_video_frame(&s);
    s.in.targets_new = 1;
    CHECK(!frame(&s)->keep_gbuffer);
    new_video_frame(&s);
    s.st.gbuf_emitters = ALVIS_GLES_MAX_EMITTERS + 1;
    alvis_gles_plan_frame(&s.st, &s.in, &s.plan);
    CHECK(!s.plan.keep_gbuffer);
    s.st.gbuf_emitters = ALVIS_GLES_MAX_EMITTERS;
    alvis_gles_plan_frame(&s.st, &s.in, &s.plan);
    CHECK(s.plan.keep_gbuffer);
    s.in.no_skip = 1;
    CHECK(!frame(&s)->keep_gbuffer);
}

/* Row "the whole frame": nothing changed: the last frame again; any serial or the size
 * changing, NO_SKIP, or a refinement that has not converged render. */
static void test_row_whole_frame(void) {
    sim s;
    sim_init(&s);
    CHECK(!frame(&s)->reuse);
    CHECK(frame(&s)->reuse);
    CHECK(frame(&s)->reuse);
    move_camera(&s);
    CHECK(!frame(&s)->reuse);
    new_video_frame(&s);
    CHECK(!frame(&s)->reuse);
    move_geometry(&s);
    CHECK(!frame(&s)->reuse);
    CHECK(frame(&s)->reuse);
    s.in.w = 32;
    CHECK(!frame(&s)->reuse);
    s.in.no_skip = 1;
    CHECK(!frame(&s)->reuse);
    /* refinement: not reused before it has converged */
    sim_init(&s);
    s.in.refine_steps = 4;
    int reused_at = -1;
    for (int f = 0; f < 8 && reused_at < 0; f++)
        if (frame(&s)->reuse) reused_at = f;
    CHECK(reused_at == 4); /* steps 0..3 render, then the converged frame is reused */
}

/* Row "3/4 of the marching" (refine_steps 4): after a change frame d marches step d, the K-th
 * frame holds every step (full quality), a playing video does not restart it, a camera move
 * does; K is clamped to the VPLs per subset and K < 2 is off. */
static void test_row_refinement(void) {
    sim s;
    sim_init(&s);
    s.in.refine_steps = 4;
    for (int d = 0; d < 4; d++) {
        new_video_frame(&s);
        const alvis_gles_plan *p = frame(&s);
        CHECK(p->cache == ALVIS_GLES_CACHE_REFINE && p->refine == 4 && p->refine_step == d);
        CHECK(p->refine_done == d + 1 && p->refine_total == 4);
        /* F's factors: written by step 0, read after */
        CHECK(p->fcache == (d ? ALVIS_GLES_CACHE_CACHED : ALVIS_GLES_CACHE_MARCH_WRITE));
        CHECK(p->work == 0.25);
    }
    new_video_frame(&s);
    const alvis_gles_plan *p = frame(&s);
    CHECK(p->cache == ALVIS_GLES_CACHE_CACHED && p->refine_done == 4 && p->work == 0.0);
    move_camera(&s);
    p = frame(&s);
    CHECK(p->cache == ALVIS_GLES_CACHE_REFINE && p->refine_step == 0);
    new_video_frame(&s);
    CHECK(frame(&s)->refine_step == 1);
    /* clamped to the VPLs per subset; K = 1 is off */
    sim_init(&s);
    s.in.refine_steps = 8;
    s.v.most = 3;
    CHECK(frame(&s)->refine == 3);
    sim_init(&s);
    s.v.most = 1;
    s.in.refine_steps = 4;
    p = frame(&s);
    CHECK(p->refine == 0 && p->cache == ALVIS_GLES_CACHE_MARCH_WRITE && p->refine_total == 1);
}

/* Row "marches of pairs the moved meshes cannot change": with camera and VPL positions held and
 * the cache valid, a frame after meshes moved is incremental (and writes the cache, so a
 * second move and a still frame follow from it); F's factors are recomputed (the G-buffer
 * changed); never with stale classes. A camera move, VPLs that moved (a moving light), boxes
 * the renderer cannot give (-1), the flag off, new targets or caches, refinement: the full
 * march. */
static void test_row_incremental(void) {
    sim s;
    sim_init(&s);
    s.in.incremental = 1;
    s.in.swept = 2;
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    move_geometry(&s);
    const alvis_gles_plan *p = frame(&s);
    CHECK(p->cache == ALVIS_GLES_CACHE_INCREMENTAL && p->fcache == ALVIS_GLES_CACHE_MARCH_WRITE);
    CHECK(p->voxelize == ALVIS_GLES_VOX_ALL && !p->keep_gbuffer && !p->use_classes);
    move_geometry(&s); /* from the incremental frame's cache */
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_INCREMENTAL);
    new_video_frame(&s); /* at rest */
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_CACHED);
    s.in.swept = 0; /* moved, then back to the cache's transforms: nothing to march */
    move_geometry(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_INCREMENTAL);
    s.in.swept = 2;
    /* a quarter of the light dark while moving: still incremental (it marches only pairs the
     * move may have changed, and keeps the cache whole) */
    s.v.dark = s.v.total / 4;
    move_geometry(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_INCREMENTAL);
    s.v.dark = 0;
    /* the camera moved too; the VPLs moved (a moving light) with an occluder */
    move_geometry(&s);
    move_camera(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    move_geometry(&s);
    s.v.hash++;
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    /* the renderer cannot bound the change (a light's mesh, the grid's geometry) */
    move_geometry(&s);
    s.in.swept = -1;
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    s.in.swept = 2;
    move_geometry(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_INCREMENTAL);
    /* the flag (ALVIS_FLAG_NO_INCREMENTAL), new targets, reallocated factor caches */
    s.in.incremental = 0;
    move_geometry(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    s.in.incremental = 1;
    move_geometry(&s);
    s.in.targets_new = 1;
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    move_geometry(&s);
    s.v.storage_new = 1;
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    /* an uncached (MARCH) frame leaves no cache to start from */
    move_geometry(&s);
    s.in.vis_cache = 0;
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH);
    s.in.vis_cache = 1;
    move_geometry(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_MARCH_WRITE);
    /* current classes: the camera marches three times (and one more frame for the job);
     * then a move makes them stale */
    for (int i = 0; i < 4; i++) {
        move_camera(&s);
        frame(&s);
    }
    CHECK(s.plan.use_classes);
    new_video_frame(&s);
    move_geometry(&s);
    p = frame(&s);
    CHECK(p->cache == ALVIS_GLES_CACHE_INCREMENTAL && !p->use_classes && !p->classify);
    /* refinement keeps its own path */
    sim_init(&s);
    s.in.incremental = 1;
    s.in.swept = 2;
    s.in.refine_steps = 4;
    for (int i = 0; i < 5; i++) frame(&s);
    move_geometry(&s);
    CHECK(frame(&s)->cache == ALVIS_GLES_CACHE_REFINE);
}

int main(void) {
    RUN(test_row_voxelization);
    RUN(test_row_static_voxels);
    RUN(test_row_classification);
    RUN(test_row_unoccluded_pairs);
    RUN(test_row_visibility_cache);
    RUN(test_row_multires);
    RUN(test_row_second_march);
    RUN(test_row_vpl_selection);
    RUN(test_row_gbuffer);
    RUN(test_row_whole_frame);
    RUN(test_row_refinement);
    RUN(test_row_incremental);
    TEST_MAIN_END();
}
