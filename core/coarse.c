/* alvis core: coarse visibility precompute. An OR-reduced coarse grid over the fine voxels,
 * and a conservative classification of (coarse cell, light cluster) pairs: UNOCCLUDED when no
 * set fine voxel outside the cell's 3x3x3 near block can touch any segment from the cell to
 * the cluster's pushed-off rectangle, so the gather marches only the near block. See
 * alvis_voxel.h. OCCLUDED is never produced (no criterion proven conservative here). */
#include "alvis_voxel.h"

#include <math.h>
#include <string.h>

size_t alvis_coarse_cell_count(const alvis_voxel_grid *fine, int factor) {
    size_t n = 1;
    int k;
    if (factor != 2 && factor != 4 && factor != 8) return 0;
    for (k = 0; k < 3; k++) {
        if (fine->res[k] <= 0) return 0;
        n *= (size_t)((fine->res[k] + factor - 1) / factor);
    }
    return n;
}

alvis_status alvis_coarse_build(const alvis_voxel_grid *fine, int factor, uint8_t *flags,
                                size_t capacity, alvis_coarse_grid *dest) {
    size_t count = alvis_coarse_cell_count(fine, factor);
    int cx, cy, cz, k;
    memset(dest, 0, sizeof *dest);
    if (count == 0 || !fine->words) return ALVIS_E_ARGUMENT;
    if (!flags || capacity < count) return ALVIS_E_CAPACITY;
    dest->factor = factor;
    for (k = 0; k < 3; k++) dest->res[k] = (fine->res[k] + factor - 1) / factor;
    dest->flags = flags;
    dest->cell_count = count;
    /* factor divides 32, so a cell's z slices lie in one word: one mask per cell */
    for (cz = 0; cz < dest->res[2]; cz++) {
        int z0 = cz * factor;
        uint32_t zmask = (factor == 32 ? 0xffffffffu : ((1u << (unsigned)factor) - 1u))
                         << (unsigned)(z0 & 31);
        size_t wz = (size_t)(z0 >> 5);
        for (cy = 0; cy < dest->res[1]; cy++)
            for (cx = 0; cx < dest->res[0]; cx++) {
                int x, y, any = 0, all = 1;
                int x1 = cx * factor + factor, y1 = cy * factor + factor;
                if (x1 > fine->res[0] || y1 > fine->res[1]) all = 0;
                if (x1 > fine->res[0]) x1 = fine->res[0];
                if (y1 > fine->res[1]) y1 = fine->res[1];
                for (y = cy * factor; y < y1; y++)
                    for (x = cx * factor; x < x1; x++) {
                        uint32_t w = fine->words[(wz * (size_t)fine->res[1] + (size_t)y) *
                                                     (size_t)fine->res[0] + (size_t)x] & zmask;
                        if (w) any = 1;
                        if (w != zmask) all = 0;
                    }
                flags[((size_t)cz * (size_t)dest->res[1] + (size_t)cy) * (size_t)dest->res[0] +
                      (size_t)cx] = (uint8_t)((any ? ALVIS_COARSE_ANY : 0u) |
                                              (any && all ? ALVIS_COARSE_ALL : 0u));
            }
    }
    return ALVIS_OK;
}

int alvis_light_cluster(int kx, int ky, float s, float t) {
    int cx, cy;
    float fs, ft;
    if (kx < 1 || ky < 1 || !isfinite(s) || !isfinite(t)) return 0;
    fs = floorf(s * (float)kx);
    ft = floorf(t * (float)ky);
    cx = fs < 0.0f ? 0 : (fs > (float)(kx - 1) ? kx - 1 : (int)fs);
    cy = ft < 0.0f ? 0 : (ft > (float)(ky - 1) ? ky - 1 : (int)ft);
    return cy * kx + cx;
}

void alvis_coarse_mask_near_occupied(const alvis_coarse_grid *c, uint8_t *dest) {
    int x, y, z, dx, dy, dz;
    for (z = 0; z < c->res[2]; z++)
        for (y = 0; y < c->res[1]; y++)
            for (x = 0; x < c->res[0]; x++) {
                int near = 0;
                for (dz = -1; dz <= 1 && !near; dz++)
                    for (dy = -1; dy <= 1 && !near; dy++)
                        for (dx = -1; dx <= 1 && !near; dx++) {
                            int X = x + dx, Y = y + dy, Z = z + dz;
                            if (X < 0 || Y < 0 || Z < 0 || X >= c->res[0] || Y >= c->res[1] ||
                                Z >= c->res[2])
                                continue;
                            if (c->flags[((size_t)Z * (size_t)c->res[1] + (size_t)Y) *
                                             (size_t)c->res[0] + (size_t)X] & ALVIS_COARSE_ANY)
                                near = 1;
                        }
                dest[((size_t)z * (size_t)c->res[1] + (size_t)y) * (size_t)c->res[0] +
                     (size_t)x] = (uint8_t)near;
            }
}

size_t alvis_vis_class_words(size_t cell_count, uint32_t cluster_count) {
    return (cell_count * (size_t)cluster_count + 15) / 16;
}

unsigned alvis_vis_class_get(const uint32_t *classes, size_t pair) {
    return (unsigned)(classes[pair >> 4] >> ((pair & 15) * 2)) & 3u;
}


int alvis_voxel_visible_classified(const alvis_voxel_grid *fine,
                                   const alvis_coarse_grid *coarse, const uint32_t *classes,
                                   uint32_t cluster_count, const float a[3], const float b[3],
                                   uint32_t cluster, uint32_t *steps) {
    int v[3], lo[3], hi[3], k, f = coarse->factor;
    size_t c;
    if (cluster < cluster_count && coarse->flags && alvis_voxel_of_point(fine, a, v) &&
        isfinite(b[0]) && isfinite(b[1]) && isfinite(b[2])) {
        int C[3];
        for (k = 0; k < 3; k++) C[k] = v[k] / f;
        c = ((size_t)C[2] * (size_t)coarse->res[1] + (size_t)C[1]) * (size_t)coarse->res[0] +
            (size_t)C[0];
        if (alvis_vis_class_get(classes, c * cluster_count + cluster) == ALVIS_VIS_UNOCCLUDED) {
            for (k = 0; k < 3; k++) {
                lo[k] = (C[k] - 1) * f;
                hi[k] = (C[k] + 2) * f - 1;
            }
            return !alvis_voxel_segment_blocked_box(fine, a, b, lo, hi, steps);
        }
    }
    return !alvis_voxel_segment_blocked(fine, a, b, steps);
}

