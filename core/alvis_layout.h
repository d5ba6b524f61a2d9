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
/* Grid padding (alvis_voxel_grid_setup): one empty cell on every side of the scene's box along
 * the longest axis, and res_z rounded up to whole words (ALVIS_VOXEL_WORD_BITS slices). */
#define ALVIS_VOXEL_PAD_CELLS 1
/* Voxelization (core/voxel.c, gles/shaders/common.glsl): a triangle's voxel box (conservative)
 * or the cell's inner diamond (thin) grows by this many voxel units, so a vertex on a voxel face reaches both voxels. A float
 * literal in both languages, so the CPU and GPU grids stay equal bit for bit. */
#define ALVIS_VOXEL_SLACK 1e-3f
/* Ray end points are pushed off their surfaces by ALVIS_VOXEL_OFFSET_CELLS fine cells along
 * their normals (~sqrt(3): conservative voxels of a plane lie within sqrt(3) cells of it). */
#define ALVIS_VOXEL_OFFSET_CELLS 1.75
/* The same for the thin voxelization (alvis_voxel_grid.thin): a cell whose inner diamond meets
 * a plane of unit normal n has its centre within max_k |n_k| / 2 of the plane and reaches a
 * further sum_k |n_k| / 2, at most sqrt(6) / 2 = 1.2247 cells (n ~ (2, 1, 1)); segments hit
 * their own plane up to 1.15 cells and never from 1.20 (tests/unit/test_voxel.c). */
#ifndef ALVIS_VOXEL_OFFSET_THIN_CELLS
#define ALVIS_VOXEL_OFFSET_THIN_CELLS 1.25
#endif
#define ALVIS_VOXEL_OFFSET_CELLS_OF(thin) ((thin) ? ALVIS_VOXEL_OFFSET_THIN_CELLS : ALVIS_VOXEL_OFFSET_CELLS)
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
#define ALVIS_VPL_POSITION 0 /* 3 floats */
#define ALVIS_VPL_SUBSET 3
#define ALVIS_VPL_NORMAL 4   /* 3 floats */
#define ALVIS_VPL_LIGHT 7
#define ALVIS_VPL_POWER 8    /* 3 floats */
#define ALVIS_VPL_AREA 11
#define ALVIS_VPL_RECT 12    /* 4 floats */
#define ALVIS_VPL_CLUSTER 16
#define ALVIS_VPL_STRATUM 17

/* ---- F interpolation of the ratio estimator (core/render_cpu.c alvis__ratio_f,
 * gles/shaders/filter_fs.glsl ratio_f) ----
 * F at a pixel is interpolated from the even-pixel samples around it only where each sample
 * lies on the pixel's surface (filter weight above ALVIS_F_INTERP_MIN_WEIGHT) and the samples
 * agree (largest luminance sum at most ALVIS_F_INTERP_MAX_SPREAD times the smallest); else F
 * is evaluated there. alvis_render_params.f_interp_strict selects the stricter weight of before
 * (the _STRICT_ pair: 1.24x the evaluated pixels on the demo at 640x360, the same error to four
 * digits; a wider spread was measured and left out: doc/design-notes.md "A cheaper F"). */
#define ALVIS_F_INTERP_MIN_WEIGHT 0.9f
#define ALVIS_F_INTERP_MAX_SPREAD 1.1f
#define ALVIS_F_INTERP_STRICT_MIN_WEIGHT 0.99f
#define ALVIS_F_INTERP_STRICT_MAX_SPREAD 1.1f

/* ---- multiresolution gather (core/multires.c; doc/design-notes.md "Multiresolution gather")
 * A level-L texel (I, J) covers the 2^L x 2^L pixels from (I 2^L, J 2^L); its representative
 * point is the 2 x 2 mean of its children's (position, depth, normal renormalized), level 0
 * the pixels. It is flat when the block lies inside the image and every pixel q of the block
 * grown by one pixel on each side (clipped to the image) is a surface with
 * |n_T . (x_q - x_T)| <= ALVIS_MULTIRES_PLANE_TOL * depth_T and
 * n_T . n_q >= ALVIS_MULTIRES_NORMAL_MIN. A pixel's level is the largest L <= multires whose
 * block is flat (0 when none). */
#define ALVIS_MULTIRES_LEVELS_MAX 4
#define ALVIS_MULTIRES_PLANE_TOL 0.01f
#define ALVIS_MULTIRES_NORMAL_MIN 0.95f

#endif
