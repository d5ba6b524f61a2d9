/* alvis core: the quality presets shared by the CPU and GLES renderers (alvis_render.h). */
#include <string.h>

#include "alvis_render.h"

void alvis_quality_preset(alvis_quality q, int width, int height, alvis_render_params *d) {
    memset(d, 0, sizeof *d);
    d->width = width;
    d->height = height;
    /* fixed stratum centres: visibility then does not depend on the video, so the GLES
     * renderer caches it while geometry and camera stay (see ALVIS_FLAG_VPL_CENTROID) */
    d->vpl_position_mode = ALVIS_VPL_FIXED;
    d->tile_w = d->tile_h = 4;
    d->visibility = ALVIS_VISIBILITY_VOXEL;
    d->coarse_factor = 4;
    d->coarse_visibility = ALVIS_COARSE_CACHED;
    d->filter = 1;
    d->near_field = 1;
    d->near_k = 2.0f;
    d->filter_plane_tol = 0.02f;
    d->filter_normal_min = 0.9f;
    d->cluster_x = d->cluster_y = ALVIS_VPL_CLUSTER_DEFAULT;
    /* the ratio estimator (its F over 2 x 2 merged VPLs) costs ~1.4x a plain filtered frame on
     * llvmpipe for ~30% less error (tests/bench/results.md): default and high use it */
    d->ratio = 1;
    /* thin (6-separating) surface voxels: occluders no fatter than they are, no leak (issue 15
     * item 2; doc/design-notes.md "Thin voxels") */
    d->voxel_thin = 1;
    /* closed meshes voxelized half a cell inside their surface (issue 15 item 2;
     * doc/design-notes.md "Inset voxels"): the shadows' half-cell fattening gone. make
     * bench's inset section (GLES, demo with its video, receivers, the rotated subset dealing
     * in both): default 8.4% -1.5% -> 8.2% -0.2% at 320x180, 6.2% -1.5% -> 5.3% -0.1% at
     * 640x360; high 8.0% -1.5% -> 7.8% -0.2%, 5.9% -> 5.3%; the large scene (hall) 12.5% -3.5%
     * -> 9.6% -1.3%; the same frame time. Before both (and thin voxels above): default 9.2%
     * -1.3%, 7.2% -1.5% */
    d->voxel_inset = 1;
    /* The voxel grid is what limits accuracy, not the VPL count (issue 15). With the occupancy
     * levels a march costs about the same at 512 voxels as the fine march at 128, so default
     * and high take the finest grid and pay for it with VPLs. Measured on llvmpipe, the demo,
     * one process, configurations interleaved (tests/bench/bench_voxres.c), receiver rel_rmse /
     * bias against the reference, process CPU ms a frame (objects moving / still geometry with
     * the camera moving):
     *   320x180  default before (256 VPLs, 128 voxels, fine)  15.1% -6.1%  120 / 216 ms
     *            default now    (128 VPLs, 512 voxels, hier)   7.0% -1.4%  119 / 209 ms
     *            high before    (512 VPLs, 384 voxels, fine)   7.5% -2.5%  289 / 687 ms
     *            high now       (224 VPLs, 512 voxels, hier)   6.2% -1.7%  158 / 299 ms
     *   640x360  default before                               15.8% -6.2%  441 / 807 ms
     *            default now                                   5.9% -1.5%  419 / 782 ms
     *            high before                                   6.8% -2.4% 1068 / 2496 ms
     *            high now                                      5.0% -1.7%  524 / 1121 ms
     * More VPLs at 512 voxels buy little (320x180: 192 6.2%, 256 6.0%, 512 6.2%); high's 224
     * VPLs are 14 a subset, the most one gather pass holds over the levels at 512 voxels
     * (gles/pass_voxel_levels.c: a second pass would stop the visibility cache). The price:
     * the coarse classification (core/coarse_classify.c), done once per still geometry at its third
     * full march, grows with the grid: ~9-10 s of CPU at 512 voxels against 0.6-1.2 s at 128
     * (384: 12-14 s, which high already paid; since the classification's pyramid, 2026-12-18,
     * about half that: tests/bench/bench_coarse). Thin voxels (voxel_thin, 2026-12-18; make
     * bench's voxel-rule section, conservative -> thin interleaved): default 9.6% -1.5% -> 9.2%
     * -1.3% at 320x180, 7.7% -1.7% -> 7.2% -1.5% at 640x360; high 8.6% -> 8.1%, 6.5% -> 5.9%,
     * at the same frame time. */
    switch (q) {
    case ALVIS_QUALITY_FAST: d->vpl_budget = 128; d->voxel_res = 64; d->ratio = 0; break;
    case ALVIS_QUALITY_HIGH: d->vpl_budget = 224; d->voxel_res = 512; break;
    default: d->vpl_budget = 128; d->voxel_res = 512; break;
    }
}
