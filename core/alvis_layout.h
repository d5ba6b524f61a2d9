/* alvis: layouts and constants shared by core/ (C) and gles/shaders (GLSL ES 3.10).
 *
 * This file is included by C code and prepended to every shader, so it may only contain
 * comments, #define lines and #if/#ifndef blocks that are valid in both languages. */
#ifndef ALVIS_LAYOUT_H
#define ALVIS_LAYOUT_H

/* ---- fine bitmask voxel grid (Eisemann & Decoret 2008) ----
 * res_x x res_y x res_z voxels over an axis-aligned world box; res_z is a multiple of 32.
 * Voxel (x, y, z) covers [origin + (x,y,z) * cell, origin + (x+1,y+1,z+1) * cell).
 * Each 32-bit word holds 32 consecutive z slices of one (x, y) column:
 *   word index  ((z >> 5) * res_y + y) * res_x + x,    bit  (z & 31).
 * The grid is res_x * res_y * (res_z / 32) words. */
#define ALVIS_VOXEL_WORD_BITS 32
#define ALVIS_VOXEL_WORD_INDEX(x, y, z, rx, ry) ((((z) >> 5) * (ry) + (y)) * (rx) + (x))
#define ALVIS_VOXEL_BIT_INDEX(z) ((z) & 31)
#define ALVIS_VOXEL_RES_MIN 32
#define ALVIS_VOXEL_RES_MAX 512
/* Ray end points are pushed off their surfaces by ALVIS_VOXEL_OFFSET_CELLS fine cells along
 * their normals (~sqrt(3): conservative voxels of a plane lie within sqrt(3) cells of it). */
#define ALVIS_VOXEL_OFFSET_CELLS 1.75
/* Coarse visibility classes, 2 bits per (coarse cell, light cluster) pair, 16 pairs per
 * uint32 word: pair p is bits (p & 15) * 2 .. +1 of word p >> 4. 0 (what a cleared array
 * holds) means "march the whole segment". OCCLUDED is reserved, never produced. */
#define ALVIS_VIS_PARTIAL 0
#define ALVIS_VIS_UNOCCLUDED 1
#define ALVIS_VIS_OCCLUDED 2

/* ---- VPL record as uploaded to the GPU (std430, 20 floats = 5 vec4) ----
 *   [0..2]  position (world), [3]  subset index (interleave), as float
 *   [4..6]  unit normal,       [7]  light index, as float
 *   [8..10] RGB power (W-like: radiance * area of its rectangle), [11] area of its rectangle
 *   [12..15] its rectangle on the light: s0, t0, s1, t1
 *   [16] light cluster index (cx + kx * cy; -1 when the rectangle straddles clusters)
 *   [17] base stratum index, [18..19] 0 (reserved) */
#define ALVIS_VPL_FLOATS 20

#endif
