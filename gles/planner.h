/* alvis gles: the frame planner (planner.c): what a frame does, from what the last frames
 * left, what changed since and the parameters. GL-free (core types only), so it is unit-tested
 * without a GPU (tests/unit/test_planner.c) against doc/design-notes.md "What each frame
 * skips". */
#ifndef ALVIS_GLES_PLANNER_H
#define ALVIS_GLES_PLANNER_H

#include <stdint.h>

/* What the last frames left behind: the state the planner reads and its commit updates. */
typedef struct alvis_gles_plan_state {
    /* the last frame (a reuse presents it again) */
    int frame_valid, frame_full, frame_refine_steps, frame_w, frame_h;
    uint64_t frame_camera, frame_geometry, frame_light;
    /* the G-buffer */
    int gbuf_valid, gbuf_emitters;
    uint64_t gbuf_camera, gbuf_geometry;
    /* voxels and classes */
    int geometry_dirty, classes_dirty;
    double march_work; /* full gathers marched since the last voxelization (classes pay later) */
    /* the visibility cache */
    int vis_valid;
    uint64_t vis_camera, vis_geometry, vis_vpl_hash;
    int refine_have; /* refinement steps whose bits the cache holds */
    /* the last frame's inputs (is the scene steady?) */
    uint64_t last_camera, last_geometry, last_vpl_hash;
    uint64_t frames_done;
} alvis_gles_plan_state;

#endif
