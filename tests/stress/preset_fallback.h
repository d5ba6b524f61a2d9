/* alvis stress programs: a weak alvis_quality_preset for builds where core/render_cpu.c (branch
 * h/method) is not merged yet and the GLES renderer's reference to it has no definition. Delete
 * this header once main defines it (the library's strong definition wins anyway). */
#ifndef ALVIS_PRESET_FALLBACK_H
#define ALVIS_PRESET_FALLBACK_H
#include <string.h>

#include "alvis_render.h"

__attribute__((weak)) void alvis_quality_preset(alvis_quality q, int width, int height,
                                                alvis_render_params *dest) {
    memset(dest, 0, sizeof *dest);
    dest->width = width;
    dest->height = height;
    dest->vpl_budget = q == ALVIS_QUALITY_FAST ? 128 : q == ALVIS_QUALITY_HIGH ? 512 : 256;
    dest->voxel_res = q == ALVIS_QUALITY_FAST ? 64 : q == ALVIS_QUALITY_HIGH ? 256 : 128;
    dest->tile_w = dest->tile_h = 4;
    dest->visibility = ALVIS_VISIBILITY_VOXEL;
    dest->coarse_factor = 4;
    dest->coarse_visibility = 1;
    dest->filter = 1;
    dest->near_field = 1;
    dest->near_k = 2.0f;
    dest->filter_plane_tol = 0.02f;
    dest->filter_normal_min = 0.9f;
    dest->cluster_x = dest->cluster_y = 4;
}

#endif
