/* alvis gles: the frame planner (planner.c): what a frame does, as plan = f(last state, what
 * changed, params). GL-free (no GL or core headers), so tests/unit/test_planner.c runs it
 * without a GPU, one case per row of doc/design-notes.md "What each frame skips".
 *
 * A frame plans in two steps, because the cache decision needs this frame's VPLs:
 *   alvis_gles_plan_frame   reuse the last frame? which lights' VPLs to select again,
 *                           what to voxelize, keep the G-buffer? (before the VPL upload)
 *   alvis_gles_plan_gather  the visibility-cache mode, the refinement step, classify?
 *                           (after the VPL upload: VPL counts, hash, dark VPLs)
 * and alvis_gles_plan_commit moves the state on once the frame rendered. render() (frame.c)
 * only executes the plan. */
#ifndef ALVIS_GLES_PLANNER_H
#define ALVIS_GLES_PLANNER_H

#include <stdint.h>

/* emissive meshes the G-buffer's stencil can tell apart (more: no light-only redraw) */
#define ALVIS_GLES_MAX_EMITTERS 255
/* the full march of one geometry that classifies first (classifying costs about three
 * marches' savings: llvmpipe ~300 ms against ~100 ms saved per full march of the demo) */
#define ALVIS_GLES_CLASSIFY_AFTER 3.0

/* How the gather treats visibility (the shader's u_cache takes these values). */
typedef enum alvis_gles_cache_mode {
    ALVIS_GLES_CACHE_MARCH = 0,       /* march every VPL; the cache is left (and invalid) */
    ALVIS_GLES_CACHE_MARCH_WRITE = 1, /* march every VPL and write the visibility cache */
    ALVIS_GLES_CACHE_CACHED = 2,      /* read the cache: no marching, power x cached factor */
    ALVIS_GLES_CACHE_REFINE = 3,      /* steps < refine_step from the cache, step refine_step
                                         marched and added to it */
    ALVIS_GLES_CACHE_INCREMENTAL = 4  /* only meshes moved since the cache was written (camera,
                                         VPL positions and the grid's geometry held): the pairs
                                         whose segment passes a box they swept, and every pair
                                         of a pixel whose G-buffer they may have changed, are
                                         marched and written; the rest keep their cached bits */
} alvis_gles_cache_mode;

typedef enum alvis_gles_voxelize_mode {
    ALVIS_GLES_VOX_NONE = 0,    /* the grid is kept */
    ALVIS_GLES_VOX_DYNAMIC = 1, /* the kept static voxels copied, dynamic meshes on top */
    ALVIS_GLES_VOX_ALL = 2      /* every occluder (the static voxels rebuilt too) */
} alvis_gles_voxelize_mode;

/* What the last frames left behind: read by the planner, moved on by its commit (and
 * invalidated by scene changes: scene.c sets geometry_dirty and clears frame_valid). */
typedef struct alvis_gles_plan_state {
    /* the last frame (a reuse presents it again) */
    int frame_valid, frame_full, frame_refine_steps, frame_w, frame_h;
    uint64_t frame_camera, frame_geometry, frame_light;
    /* the G-buffer (gbuf_emitters: the emissive meshes it drew, set by the pass) */
    int gbuf_valid, gbuf_emitters;
    uint64_t gbuf_camera, gbuf_geometry;
    /* voxels and classes */
    int geometry_dirty, classes_dirty;
    int classes_pending; /* a classification of this grid runs off the render thread */
    double march_work; /* full gathers marched since the last voxelization (classes pay later) */
    /* the visibility cache */
    int vis_valid;
    uint64_t vis_camera, vis_geometry, vis_vpl_hash;
    int refine_have; /* refinement steps whose bits the cache holds */
    /* the last frame's inputs (is the scene steady?) */
    uint64_t last_camera, last_geometry, last_vpl_hash;
    uint64_t frames_done;
} alvis_gles_plan_state;

/* What changed and the parameters. */
typedef struct alvis_gles_plan_input {
    uint64_t camera, geometry, light; /* the serials now (each change counts one up) */
    int w, h;
    int targets_new;         /* the render targets were (re)created: no G-buffer, no cache */
    uint32_t light_count;
    uint32_t stale_lights;   /* bit l: light l's content changed since its VPLs were selected */
    int has_dynamic;         /* the scene has dynamic meshes (their voxels go on top) */
    int static_voxels_match; /* the kept static voxels fit this grid and the static transforms */
    int classes_done;        /* the background classification of the current grid finished and
                                its classes were uploaded (before this frame's passes) */
    int classify_busy;       /* a classification (of an older grid) still runs */
    int classify_inline;     /* wait for every classification (ALVIS_CLASSIFY=inline: the old
                                behaviour, for comparison) */
    /* parameters */
    int no_skip;             /* ALVIS_FLAG_NO_SKIP: do everything every frame */
    int visibility;          /* voxel visibility on */
    int coarse;              /* coarse classes on */
    int vis_cache;           /* the visibility cache is enabled (fixed VPLs, <= 32 a subset) */
    int refine_steps;        /* K of progressive refinement (0: off) */
    int incremental;         /* incremental re-march allowed (not ALVIS_FLAG_NO_INCREMENTAL) */
    int multires;            /* levels of the multiresolution gather (0: off) */
    /* (set after voxelizing) the boxes the meshes moved since the visibility cache was written
     * swept, as the shader gets them (merged to fit); -1 where that is not all that changed
     * for visibility: a light's mesh moved, the grid's geometry changed, no snapshot */
    int swept;
} alvis_gles_plan_input;

/* This frame's VPLs (after the upload). */
typedef struct alvis_gles_plan_vpls {
    int most;         /* VPLs per subset */
    int passes;       /* gather passes (the cache holds single-pass frames only) */
    int power_ok;     /* the power uniform block holds every VPL */
    int total, dark;  /* VPLs, of which zero power */
    uint64_t hash;    /* of positions and subsets: what visibility depends on */
    int storage_new;  /* the factor caches were reallocated or resized (their content is gone) */
} alvis_gles_plan_vpls;

typedef struct alvis_gles_plan {
    /* alvis_gles_plan_frame */
    int reuse;            /* present the last frame again, nothing else */
    uint32_t reselect;    /* bit l: select light l's VPLs again */
    alvis_gles_voxelize_mode voxelize;
    int keep_gbuffer;     /* redraw only the lights' pixels (stencil) */
    int multires;         /* levels of the multiresolution gather (pass_multires.c; 0: off) */
    /* alvis_gles_plan_gather */
    alvis_gles_cache_mode cache;
    alvis_gles_cache_mode fcache; /* the F samples' factor cache: MARCH, MARCH_WRITE or CACHED */
    int refine;           /* K of this frame (0: off) */
    int refine_step;      /* the step this frame marches (REFINE), steps the cache holds */
    int classify;         /* start building the coarse classes (on a worker thread; frames march
                             without them until they are done) */
    int classify_wait;    /* ... and wait for them: this frame uses them (NO_SKIP) */
    int classify_deferred;
    int use_classes;      /* the gather skips UNOCCLUDED pairs (classes current) */
    double work;          /* full marches this frame does (classification's budget) */
    int refine_done, refine_total; /* the stats: steps done of steps */
} alvis_gles_plan;

void alvis_gles_plan_frame(const alvis_gles_plan_state *st, const alvis_gles_plan_input *in,
                           alvis_gles_plan *plan);
void alvis_gles_plan_gather(const alvis_gles_plan_state *st, const alvis_gles_plan_input *in,
                            const alvis_gles_plan_vpls *v, alvis_gles_plan *plan);
/* The state after the planned frame rendered (gbuf_emitters is the G-buffer pass's). */
void alvis_gles_plan_commit(alvis_gles_plan_state *st, const alvis_gles_plan_input *in,
                            const alvis_gles_plan_vpls *v, const alvis_gles_plan *plan);

#endif
