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
    d->coarse_visibility = 1;
    d->filter = 1;
    d->near_field = 1;
    d->near_k = 2.0f;
    d->filter_plane_tol = 0.02f;
    d->filter_normal_min = 0.9f;
    d->cluster_x = d->cluster_y = ALVIS_VPL_CLUSTER_DEFAULT;
    /* the ratio estimator (its F over 2 x 2 merged VPLs) costs ~1.4x a plain filtered frame on
     * llvmpipe for ~30% less error (tests/bench/results.md): default and high use it */
    d->ratio = 1;
    switch (q) {
    case ALVIS_QUALITY_FAST: d->vpl_budget = 128; d->voxel_res = 64; d->ratio = 0; break;
    /* high: the voxel grid is what limits accuracy (demo at 320x180: 256 -> 1.2%, 384 -> 1.0%,
     * 512 -> 0.8% relative RMSE); 384 keeps the first frame's classification in seconds */
    case ALVIS_QUALITY_HIGH: d->vpl_budget = 512; d->voxel_res = 384; break;
    default: d->vpl_budget = 256; d->voxel_res = 128; break;
    }
}
