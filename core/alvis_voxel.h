/* alvis core: the fine bitmask voxel grid, the CPU voxelizer, the fine ray march (3D DDA) and
 * the coarse visibility precompute (OR-reduced coarse grid + conservative classification of
 * (coarse cell, light cluster) pairs).
 *
 * Layout of the words: core/alvis_layout.h (32 z slices per uint32, word index
 * ((z >> 5) * ry + y) * rx + x, bit z & 31). All memory is the caller's.
 *
 * The march (alvis_voxel_segment_blocked*) is what the GLES gather ports line by line: it uses
 * only + - * / min max abs floor and comparisons, in the operation order written in voxel.c.
 *
 * Self-shadowing rule (every renderer uses it):
 *   a = x + n_x * eps,   b = y + n_y * eps,
 *   eps = ALVIS_VOXEL_OFFSET_CELLS_OF(grid.thin) * cell (1.75 conservative, 1.25 thin)
 * x, n_x: receiver point and its shading normal (flipped to the light's side by the caller);
 * y, n_y: VPL position and the light's normal toward the receiver (for a two-sided light the
 * side facing x). A conservatively voxelized plane's voxels reach at most sqrt(3) cells from
 * it, a thin one's sqrt(6)/2 (tests/unit/test_voxel.c test_offset_no_self_hit), so the
 * pushed-off ends do not start inside their own surface's voxels and the wall behind the
 * light is not hit. The segment [a, b] is then marched. */
#ifndef ALVIS_VOXEL_H
#define ALVIS_VOXEL_H

#include "alvis_base.h"
#include "alvis_layout.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- grid */

/* A fine grid. Voxel (x,y,z) covers [origin + (x,y,z)*cell, origin + (x+1,y+1,z+1)*cell).
 * World to voxel units: u = (p - origin) * inv_cell (that order, per axis). */
typedef struct alvis_voxel_grid {
    float origin[3];      /* min corner of voxel (0,0,0) */
    float cell;           /* cubic edge length, > 0 */
    float inv_cell;       /* 1.0f / cell */
    int res[3];           /* res[2] is a multiple of 32; all 0 after a failed setup */
    uint32_t *words;      /* caller-owned, word_count words used */
    size_t word_count;    /* res[0] * res[1] * res[2] / 32 */
    size_t word_capacity; /* words available at `words` */
    int thin;             /* surface rule of the voxelizer (0 after setup): 0 conservative,
                             every cell the triangle touches; 1 thin (6-separating), every cell
                             whose inner diamond it touches (alvis_tri_cell_overlap) */
} alvis_voxel_grid;

/* res[0] * res[1] * ceil(res[2] / 32); 0 if any res <= 0. */
size_t alvis_voxel_word_count(const int res[3]);

/* Fits a grid to the box [bmin, bmax]: cubic cells, cell = longest extent / (resolution - 2),
 * so the longest axis has exactly `resolution` voxels including one padding cell on each
 * side; every other axis has ceil(extent / cell) + 2 voxels (res[2] then rounded up to a
 * multiple of 32) and the box is centred in the grid, so it is padded by >= one cell on
 * every side. A flat box (zero extent on one or two axes) is fine (3 voxels there, 32 in z).
 * Always fills origin/cell/res/word_count (also when the words do not fit), then:
 *   ALVIS_E_CAPACITY  words == NULL or word_count > word_capacity (dest->words = NULL);
 *                     call with NULL first to learn the count;
 *   ALVIS_E_ARGUMENT  resolution outside [ALVIS_VOXEL_RES_MIN, ALVIS_VOXEL_RES_MAX], or
 *                     bmin > bmax on an axis;
 *   ALVIS_E_NON_FINITE a non-finite bound;
 *   ALVIS_E_DEGENERATE all extents zero (a point or empty scene).
 * On the last three *dest is zeroed (res 0, no words). The words are not cleared. */
alvis_status alvis_voxel_grid_setup(const float bmin[3], const float bmax[3], int resolution,
                                    uint32_t *words, size_t word_capacity,
                                    alvis_voxel_grid *dest);

/* Zeroes all word_count words. */
void alvis_voxel_clear(alvis_voxel_grid *g);

/* Voxel bit; coordinates outside the grid read 0 (set ignores them). */
int alvis_voxel_get(const alvis_voxel_grid *g, int x, int y, int z);
void alvis_voxel_set(alvis_voxel_grid *g, int x, int y, int z);

/* Voxel containing p (floor of voxel units; may lie outside the grid). Returns 1 if inside
 * the grid, 0 if outside or p is not finite (dest then holds -1s for non-finite p). */
int alvis_voxel_of_point(const alvis_voxel_grid *g, const float p[3], int dest[3]);

/* ---------------------------------------------------------------- voxelizer */

/* Triangle / axis-aligned box overlap (Akenine-Moller separating axis test, 13 axes), in
 * whatever units the caller uses. Touching counts as overlap; the box is grown by
 * `slack` on every side first (0 for the exact test). Degenerate triangles (a segment or a
 * point) are tested correctly as the segment/point; non-finite input returns 0. */
int alvis_tri_box_overlap(const float center[3], const float half[3], float slack,
                          const float v0[3], const float v1[3], const float v2[3]);

/* The same with thin = 0; with thin = 1 the triangle against the box's inner diamond (the
 * octahedron |x - c|_1 <= half, its vertices the face centres) on the same 13 axes, each with
 * the diamond's support max_k h_k |a_k| instead of the box's sum_k h_k |a_k|: the plane test
 * |n . (c - v0)| <= max_k h_k |n_k| and the edge tests of the three axis projections (Schwarz &
 * Seidel 2010, 6-separating). 13 of the pair's separating axes, so a diamond the triangle
 * touches always passes (a few cells near an edge pass without touching it). */
int alvis_tri_cell_overlap(const float center[3], const float half[3], float slack, int thin,
                           const float v0[3], const float v1[3], const float v2[3]);

/* Surface voxelization of triangles [first, first + count) (clamped to the scene): sets
 * every voxel that touches the triangle (box grown by 1e-3 cell, so float rounding never
 * loses a voxel: conservative), or with g->thin every voxel whose inner diamond (grown by the
 * same 1e-3) it touches (alvis_tri_cell_overlap). No leak either way: the centres of a
 * 6-connected path of cells, joined by straight lines, stay inside the cells' diamonds, so
 * such a path of empty cells never crosses a triangle; the march visits a 6-connected path
 * (doc/design-notes.md "Thin voxels"). Skips triangles of emissive meshes (they do not occlude),
 * zero-area and non-finite triangles. Does not clear. For re-voxelizing a dynamic mesh:
 * clear, then voxelize all (bits cannot be removed per triangle).
 * ALVIS_E_ARGUMENT: grid without words. */
alvis_status alvis_voxelize_triangles(alvis_voxel_grid *g, const alvis_scene *scene,
                                      uint32_t first, uint32_t count);

/* ---- inset: closed meshes voxelized inside their surface (issue 15 item 2) ----
 * A surface voxel is set wherever the surface passes through it, so a voxelized solid reaches
 * on average half a cell past its faces, and every occluder's shadow is that much too big (the
 * renderers' systematic darkening, about -1.2% mean bias on the demo's receivers at 512
 * voxels, -1.5% on the floating-box floor). The voxelizers instead take each closed mesh's
 * vertices moved inward by depth = ALVIS_VOXEL_INSET_CELLS cells along their mitre vector m:
 * the angle-weighted mean of the incident outward face normals, scaled so m . n_f = 1 for the
 * face that leans furthest from it (every incident face plane moves by the full depth; a box
 * corner's m is (1,1,1) in the box's frame), at most ALVIS_VOXEL_INSET_MITRE_MAX long (a sharp
 * tip moves less). The vertices of one position are moved together (snapped to a lattice of
 * scene extent * 1e-6), so the moved mesh stays closed, and a closed surface's thin voxels
 * separate its inside from its outside whatever its shape, so a segment between two points
 * outside the solid that had to pass through it still has to cross it: no new leak (a wall
 * thinner than twice the depth turns inside out but stays closed; the leak tests include
 * them). Open
 * meshes (planes, sheets), emissive meshes and closed meshes enclosing no volume are not moved.
 * Nor, fully, are thin ones: a solid much thinner than a cell is one voxel layer through its
 * thickness whatever is done, and moving it in only shrinks it along its plane (a plate's
 * footprint), a coin flip on the cells it then sets. The depth ramps with the mesh's mean
 * thickness tau = 2 V / S (a slab's thickness, half a square column's width, a third of a
 * cube's side): 0 below ALVIS_VOXEL_INSET_THIN_CELLS cells, the full depth from
 * ALVIS_VOXEL_INSET_FULL_CELLS, linear between (alvis_inset_depth). doc/design-notes.md
 * "Inset voxels" has the measurements. */
#define ALVIS_VOXEL_INSET_CELLS 0.5f
#define ALVIS_VOXEL_INSET_THIN_CELLS 0.25f
#define ALVIS_VOXEL_INSET_FULL_CELLS 0.75f
#define ALVIS_VOXEL_INSET_MITRE_MAX 3.0f

/* Scratch bytes alvis_scene_inset_dirs needs (the largest mesh's tables). */
size_t alvis_inset_scratch_bytes(const alvis_scene *scene);

/* dirs (3 floats per scene vertex) gets each vertex's mitre vector m (above) for the vertices
 * of closed, consistently oriented (alvis_mesh_is_closed), non-emissive meshes that enclose a
 * volume; 0 for every other vertex. thickness (mesh_count floats, may be NULL) gets each such
 * mesh's mean thickness 2 V / S in scene units, 0 for the others. *inset_meshes (may be NULL):
 * how many meshes got one. ALVIS_E_CAPACITY scratch too small (dirs zeroed); ALVIS_E_ARGUMENT
 * NULL scene or dirs. */
alvis_status alvis_scene_inset_dirs(const alvis_scene *scene, void *scratch, size_t scratch_bytes,
                                    float *dirs, float *thickness, uint32_t *inset_meshes);

/* The depth a mesh of mean thickness tau moves at cell size cell:
 * ALVIS_VOXEL_INSET_CELLS * cell * clamp((tau / cell - THIN) / (FULL - THIN), 0, 1). */
float alvis_inset_depth(float thickness, float cell);

/* dest (3 floats per scene vertex): the positions the voxelizers take, p - depth_m * dirs[v]
 * for the vertices of each mesh m's triangles (depth_m = alvis_inset_depth(thickness[m],
 * cell)), p for every other vertex; this exact expression, so every voxelizer fed the result
 * (gles/pass_voxels.c computes it the same way) sets the same voxels. */
void alvis_scene_inset_apply(const alvis_scene *scene, const float *dirs, const float *thickness,
                             float cell, float *dest);

/* Solid fill of one closed mesh: every voxel whose centre is inside the mesh (odd number of
 * crossings along +z of the triangles' xy projections, top-left fill rule on shared edges,
 * evaluated in double) is set, by XOR-ing "all slices above the crossing" into the scratch
 * grid per column and OR-ing the result into g. scratch must hold g->word_count words.
 * Surface voxels are not set here (call alvis_voxelize_triangles too). The result is only
 * meaningful for a closed mesh (alvis_mesh_is_closed). Emissive meshes are skipped.
 * ALVIS_E_CAPACITY scratch too small; ALVIS_E_ARGUMENT bad mesh index or no words. */
alvis_status alvis_voxelize_mesh_solid(alvis_voxel_grid *g, const alvis_scene *scene,
                                       uint32_t mesh, uint32_t *scratch, size_t scratch_words);

/* Scratch bytes alvis_mesh_is_closed needs for a mesh of n triangles. */
size_t alvis_mesh_closed_scratch_bytes(uint32_t triangle_count);

/* *dest = 1 if the mesh is closed and consistently oriented: every directed edge (positions
 * snapped to a lattice of `quantum`, e.g. cell / 256, so split vertices along a uv seam
 * match) is cancelled by the opposite edge of another triangle (hash of the undirected edge
 * -> signed count, in the caller's scratch). Zero-area triangles are ignored. Non-finite
 * positions or quantum <= 0: *dest = 0, ALVIS_E_NON_FINITE / ALVIS_E_ARGUMENT.
 * ALVIS_E_CAPACITY scratch too small (see alvis_mesh_closed_scratch_bytes). */
alvis_status alvis_mesh_is_closed(const alvis_scene *scene, uint32_t mesh, float quantum,
                                  void *scratch, size_t scratch_bytes, int *dest);

/* Clears g, surface-voxelizes every triangle, then solid-fills each mesh m with
 * mesh_solid[m] != 0 (mesh_solid may be NULL: surface only; scratch may then be NULL).
 * The caller decides which meshes are closed (e.g. alvis_mesh_is_closed once at load). */
alvis_status alvis_voxelize_scene(alvis_voxel_grid *g, const alvis_scene *scene,
                                  const unsigned char *mesh_solid, uint32_t *scratch,
                                  size_t scratch_words);

/* ---------------------------------------------------------------- fine march */

/* a = x + nx * eps, b = y + ny * eps (component-wise, multiply then add). */
void alvis_voxel_segment_endpoints(const float x[3], const float nx[3], const float y[3],
                                   const float ny[3], float eps, float a[3], float b[3]);

/* 1 if any set voxel lies on the closed segment [a, b], else 0. 3D DDA (Amanatides & Woo) in
 * voxel units over the part of the segment inside the grid box (slab clip; outside = empty).
 * Visits the voxel of the entry point, then steps one axis at a time (at ties the lower axis
 * first: x, y, z), so every voxel the segment passes through is visited, including the voxel
 * floor(b) when b lies exactly on a voxel boundary (half-open voxels: a step in -axis
 * exactly at the end parameter is not taken), plus at most a corner neighbour at exact ties. At most res[0] + res[1] + res[2] + 3 voxels.
 * Edges: a == b checks the one voxel containing a; any non-finite coordinate returns 0
 * (unblocked: no information, no shadow), steps 0. *steps (if not NULL) = voxels visited. */
int alvis_voxel_segment_blocked(const alvis_voxel_grid *g, const float a[3], const float b[3],
                                uint32_t *steps);

/* Same march, but stops (returning 0) at the first visited voxel outside the voxel index box
 * [lo, hi] (inclusive). The visited voxels are exactly a prefix of the full march's. */
int alvis_voxel_segment_blocked_box(const alvis_voxel_grid *g, const float a[3],
                                    const float b[3], const int lo[3], const int hi[3],
                                    uint32_t *steps);

/* ---------------------------------------------------------------- occupancy hierarchy */

/* OR-reduced occupancy levels over a fine grid (core/voxel_hier.c), for a march that steps
 * over empty blocks. Level L (1..levels) has one bit per block of 2^L x 2^L x 2^L fine voxels:
 * res_L[k] = ceil(res_{L-1}[k] / 2) (res_0 = the fine res), bit set iff any fine voxel of the
 * block inside the fine grid is set. Each level uses the fine grid's word layout with its
 * own res (word ((z >> 5) * ry + y) * rx + x, bit z & 31; ceil(res_L[2] / 32) word rows), the
 * levels one after the other in one caller-owned array from word_offset[L]. The GLES pass
 * (gles/pass_voxel_levels.c) builds the same words on the GPU. */
#define ALVIS_VOXEL_HIER_LEVELS_MAX 6
#define ALVIS_VOXEL_HIER_LEVELS_DEFAULT 5 /* blocks up to 32^3 fine voxels */

typedef struct alvis_voxel_hier {
    int levels;                                      /* 0 = none (the fine march alone) */
    int res[ALVIS_VOXEL_HIER_LEVELS_MAX + 1][3];     /* [0] = the fine res */
    size_t word_offset[ALVIS_VOXEL_HIER_LEVELS_MAX + 1]; /* [L] for L >= 1; [0] unused (0) */
    uint32_t *words;
    size_t word_count;                               /* all levels */
} alvis_voxel_hier;

/* Fills res/word_offset/word_count of `levels` levels over `fine` (levels clamped to
 * [0, ALVIS_VOXEL_HIER_LEVELS_MAX]) and returns the total word count; 0 for a fine grid
 * without res. dest->words is left NULL. */
size_t alvis_voxel_hier_layout(const alvis_voxel_grid *fine, int levels, alvis_voxel_hier *dest);

/* Builds the levels from the fine grid's words (level 1 from the fine words, level L + 1
 * from level L: each word ORs 2 x 2 columns of two words below, pairs of bits folded).
 * ALVIS_E_ARGUMENT fine grid without words; ALVIS_E_CAPACITY words NULL or capacity below
 * the layout's word count (dest->levels then 0). */
alvis_status alvis_voxel_hier_build(const alvis_voxel_grid *fine, int levels, uint32_t *words,
                                    size_t capacity, alvis_voxel_hier *dest);

/* Bit of block (x, y, z) of level L (0: the fine grid); outside reads 0. */
int alvis_voxel_hier_get(const alvis_voxel_grid *fine, const alvis_voxel_hier *h, int level,
                         int x, int y, int z);

/* The hierarchical march: returns exactly alvis_voxel_segment_blocked(fine, a, b) (the same
 * bit for every segment; h == NULL or h->levels == 0: the fine march itself). It follows the
 * fine DDA's state (voxel, per-axis next-boundary parameters, computed with the same formula)
 * but, in a voxel whose level-L block is empty, jumps to the state the fine DDA has at its
 * first voxel outside the block: the exit axis m is the smallest block-face parameter te
 * (ties: lower axis) and every other axis k has taken exactly its crossings with parameter
 * < te (or == te when k < m). The jump is taken only when te < t1 and the other axes' voxel
 * (estimated, then checked against both neighbouring crossings) verifies; te > t1 ends the
 * march unblocked (the fine march ends in the empty block); otherwise it descends or steps
 * finely. Level: starts at 1, +1 after a jump, -1 at an occupied block, back to 1 when a
 * fine step enters a new 2^3 block. *steps = loop iterations (one grid read each), at most
 * 2 * (res[0] + res[1] + res[2] + 3). */
int alvis_voxel_segment_blocked_hier(const alvis_voxel_grid *fine, const alvis_voxel_hier *h,
                                     const float a[3], const float b[3], uint32_t *steps);

/* Same, with alvis_voxel_segment_blocked_box's voxel box: returns exactly its result. */
int alvis_voxel_segment_blocked_hier_box(const alvis_voxel_grid *fine,
                                         const alvis_voxel_hier *h, const float a[3],
                                         const float b[3], const int lo[3], const int hi[3],
                                         uint32_t *steps);

/* ---------------------------------------------------------------- coarse visibility */

#define ALVIS_COARSE_ANY 1u /* some fine voxel of the cell is set */
#define ALVIS_COARSE_ALL 2u /* every fine voxel of the cell (inside the fine grid) is set */

typedef struct alvis_coarse_grid {
    int factor;        /* fine voxels per coarse cell per axis: 2, 4 or 8 */
    int res[3];        /* ceil(fine res / factor) */
    uint8_t *flags;    /* cell_count bytes, cell index (z * res[1] + y) * res[0] + x */
    size_t cell_count; /* res[0] * res[1] * res[2] */
} alvis_coarse_grid;

/* Cells a coarse grid over `fine` with this factor has (0 if factor is not 2, 4 or 8). */
size_t alvis_coarse_cell_count(const alvis_voxel_grid *fine, int factor);

/* OR-reduces the fine grid into flags (ANY / ALL per cell). Cells sticking out of the fine
 * grid count voxels outside as empty. ALVIS_E_ARGUMENT bad factor; ALVIS_E_CAPACITY
 * capacity < cell count. */
alvis_status alvis_coarse_build(const alvis_voxel_grid *fine, int factor, uint8_t *flags,
                                size_t capacity, alvis_coarse_grid *dest);

/* Cluster of (s, t) on a light split into kx x ky rectangles: cy * kx + cx with
 * cx = floor(s * kx) clamped to [0, kx-1] (likewise t); non-finite s or t gives 0. */
int alvis_light_cluster(int kx, int ky, float s, float t);

/* dest[c] = 1 for every coarse cell that is ANY or 26-adjacent to an ANY cell (where a start
 * point a = x + n eps can fall when eps <= factor cells), else 0. */
void alvis_coarse_mask_near_occupied(const alvis_coarse_grid *coarse, uint8_t *dest);

/* Class of one pair: cell index c (must be inside), cluster rectangle [s0,s1] x [t0,t1] of
 * light l, pushed off by eps (both sides if two-sided). ALVIS_VIS_UNOCCLUDED when no set
 * fine voxel outside the 3x3x3 coarse block around c may touch the convex hull of box(c)
 * and the pushed rectangle (separating-axis test, voxels grown by 1e-3 cell), else
 * ALVIS_VIS_PARTIAL. *tests (if not NULL) is increased by the box-vs-hull tests done.
 * Evaluates the reference's predicate lazily (same axes, intervals widened by 1e-7 fine
 * units): UNOCCLUDED only where alvis_coarse_classify_pair_reference is UNOCCLUDED too. */
unsigned alvis_coarse_classify_pair(const alvis_voxel_grid *fine,
                                    const alvis_coarse_grid *coarse, size_t c,
                                    const alvis_light *l, float s0, float t0, float s1,
                                    float t1, float eps, uint32_t *tests);

/* The original pair test, kept as the executable definition the fast one is checked
 * against: up to 178 separating axes built per pair, every occupied coarse cell of the hull's
 * bounding box tested (about 10x slower). Same arguments and result meaning. */
unsigned alvis_coarse_classify_pair_reference(const alvis_voxel_grid *fine,
                                              const alvis_coarse_grid *coarse, size_t c,
                                              const alvis_light *l, float s0, float t0,
                                              float s1, float t1, float eps, uint32_t *tests);

/* Words of a class array for cells x clusters pairs (2 bits each). */
size_t alvis_vis_class_words(size_t cell_count, uint32_t cluster_count);

/* Classifies every pair (c, k) with cell_mask[c] != 0 (mask NULL: all cells) for lights
 * [0, light_count) split into kx x ky clusters each: global cluster k = light * kx * ky +
 * alvis_light_cluster(...), pair index c * cluster_count + k with cluster_count =
 * light_count * kx * ky. Unmasked pairs are written PARTIAL. ALVIS_E_CAPACITY class_words
 * too small; ALVIS_E_ARGUMENT kx or ky < 1, eps not finite or < 0. *unoccluded (if not
 * NULL) = number of UNOCCLUDED pairs. */
alvis_status alvis_coarse_classify(const alvis_voxel_grid *fine, const alvis_coarse_grid *coarse,
                                   const alvis_light *lights, uint32_t light_count, int kx,
                                   int ky, float eps, const uint8_t *cell_mask,
                                   uint32_t *classes, size_t class_words, size_t *unoccluded);

/* alvis_coarse_classify restricted to the cells [cell_begin, cell_end) (pairs of other
 * cells are not written; *unoccluded counts the range's), so callers can split the cells over
 * threads. Concurrent calls write disjoint 2-bit fields, but fields share 32-bit words: split
 * at cells c where c * cluster_count is a multiple of 16. Builds per call (O(cells) each) an
 * occupancy pyramid of the coarse cells and, per one-sided light, one without the cells
 * behind the light, and descends it once per (cell, light) for all its clusters (up to 8 x 8
 * and 32 clusters; more: per cluster): about 64 KiB of stack (34 before). The classes are the
 * flat loop's over the hull's bounding box it replaced (tests/unit/coarse_old.h), bit for bit.
 * ALVIS_E_ARGUMENT also when cell_begin > cell_end or cell_end > cell_count; an empty range
 * writes nothing. */
alvis_status alvis_coarse_classify_range(const alvis_voxel_grid *fine,
                                         const alvis_coarse_grid *coarse,
                                         const alvis_light *lights, uint32_t light_count,
                                         int kx, int ky, float eps, const uint8_t *cell_mask,
                                         size_t cell_begin, size_t cell_end, uint32_t *classes,
                                         size_t class_words, size_t *unoccluded);

/* 2-bit class of pair p. */
unsigned alvis_vis_class_get(const uint32_t *classes, size_t pair);

/* The gather's visibility query: 1 if [a, b] is unblocked. C = coarse cell of a's fine
 * voxel. UNOCCLUDED pair (C, cluster): march only the prefix inside the 3x3x3 block of
 * coarse cells around C (alvis_voxel_segment_blocked_box); otherwise (PARTIAL, a outside
 * the grid, non-finite input) march all of [a, b]. Returns exactly
 * !alvis_voxel_segment_blocked(fine, a, b) when b lies in the cluster's pushed rectangle. */
int alvis_voxel_visible_classified(const alvis_voxel_grid *fine,
                                   const alvis_coarse_grid *coarse, const uint32_t *classes,
                                   uint32_t cluster_count, const float a[3], const float b[3],
                                   uint32_t cluster, uint32_t *steps);

/* alvis_voxel_visible_classified with the hierarchical marches (h may be NULL): the same
 * result for every input. */
int alvis_voxel_visible_classified_hier(const alvis_voxel_grid *fine,
                                        const alvis_voxel_hier *h,
                                        const alvis_coarse_grid *coarse, const uint32_t *classes,
                                        uint32_t cluster_count, const float a[3],
                                        const float b[3], uint32_t cluster, uint32_t *steps);

#ifdef __cplusplus
}
#endif
#endif
