/* alvis gles: the occupancy-levels pass. After each voxelization a compute pass OR-reduces the
 * fine grid into the levels of core's alvis_voxel_hier (same words), which the gather's
 * hierarchical march (common.glsl, vox_march_hier) reads at SSBO binding 5, after a copy of
 * the fine grid (level 0) in the same buffer.
 * Interface: create (program) -> build (after every voxelization) -> bind (per gather
 * program) -> destroy. Owns its program and buffer (the renderer holds it in r->vox.levels;
 * create / destroy run with the renderer's, build after pass_voxels.c's voxelization). */
#ifndef ALVIS_PASS_VOXEL_LEVELS_H
#define ALVIS_PASS_VOXEL_LEVELS_H

#include <GLES3/gl31.h>

#include "alvis_voxel.h"
#include "memplan.h"

/* the fine grid's binding (gather: Voxels, binding 2): the levels' buffer starts with a copy of
 * the fine grid, so the hierarchical gather reads both from it; binding 5 is the incremental
 * re-march's counter (a levels binding of 5 made the two overlap: wrong images whenever a
 * mesh moved under a still camera at 384 voxels and more) */
#define ALVIS_GLES_VOXEL_LEVELS_BINDING 2
/* ALVIS_GLES_LEVELS_MIN_RES, alvis_gles_voxel_levels_wanted: memplan.h (GL-free: the memory
 * plan counts the levels) */


typedef struct alvis_gles_voxel_levels {
    int levels;              /* wanted; 0: none (the gather marches the fine grid alone) */
    GLuint prog;             /* voxel_levels_cs */
    /* its uniform locations, resolved at create */
    GLint u_from_fine, u_res_below, u_res, u_off_below, u_off;
    GLuint ssbo;             /* all levels (a dummy word when there are none) */
    size_t ssbo_words;       /* fine_words (a copy of the fine grid: level 0), then the levels */
    size_t fine_words;
    alvis_voxel_hier layout; /* of the last build (words NULL); layout.levels 0 before */
} alvis_gles_voxel_levels;

/* levels 0 makes every later call a no-op but bind (which then sets u_hier_levels 0). */
alvis_status alvis_gles_voxel_levels_create(alvis_gles_voxel_levels *vl, int levels, char *err,
                                            size_t errlen);

/* Builds the levels of `grid` (its res; the words are on the GPU in fine_ssbo). */
alvis_status alvis_gles_voxel_levels_build(alvis_gles_voxel_levels *vl,
                                           const alvis_voxel_grid *grid, GLuint fine_ssbo,
                                           char *err, size_t errlen);

/* Binds the levels buffer and sets u_hier_levels / u_hier_res / u_hier_off of the program in
 * use, at its locations (the program table's, resolved at link time; loc_levels < 0: a
 * program without the march, nothing is set). */
void alvis_gles_voxel_levels_bind(const alvis_gles_voxel_levels *vl, GLint loc_levels,
                                  GLint loc_res, GLint loc_off);

/* Worst-case loop iterations of one march over grid (llvmpipe's loop budget). */
int alvis_gles_voxel_levels_march_bound(const alvis_gles_voxel_levels *vl,
                                        const alvis_voxel_grid *grid);

/* GPU bytes held. */
size_t alvis_gles_voxel_levels_bytes(const alvis_gles_voxel_levels *vl);

void alvis_gles_voxel_levels_destroy(alvis_gles_voxel_levels *vl);

#endif
