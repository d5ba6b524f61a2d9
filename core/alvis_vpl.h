/* alvis core: virtual point lights (VPLs) from a textured parallelogram light, and the
 * interleave patterns that split them into per-pixel subsets.
 *
 * VPL selection (core/vpl.c) stratifies the light's (s,t) square, integrates the light's image
 * exactly over each stratum (box integral of the nearest-clamped texels it overlaps), drops
 * strata that emit (almost) nothing and spends their budget splitting the brightest strata.
 * Interleaving (core/interleave.c) deals the VPLs into tile_w * tile_h subsets that each cover
 * the whole light; a pixel picks its subset and its visibility offset from its position in the
 * tile. Both are shared with gles/: the GPU uploads alvis_vpl_pack records and the two tables
 * of alvis_interleave. No heap: the caller passes every array. */
#ifndef ALVIS_VPL_H
#define ALVIS_VPL_H

#include "alvis_base.h"
#include "alvis_layout.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ALVIS_VPL_BUDGET_DEFAULT 256
#define ALVIS_VPL_CLUSTER_DEFAULT 4     /* clusters per side of the (s,t) square: 4 x 4 */
#define ALVIS_VPL_DARK_DEFAULT 1e-4f    /* stratum dark if its power < this * total power */
#define ALVIS_TILE_MAX 8                /* interleave tiles up to 8 x 8 */
#define ALVIS_SUBSET_MAX (ALVIS_TILE_MAX * ALVIS_TILE_MAX)

typedef struct alvis_vpl {
    float position[3]; /* world; inside its rectangle (see alvis_vpl_position_mode) */
    float normal[3];   /* the light's unit front normal */
    float power[3];    /* integral of L over its rectangle = L_avg * area (linear RGB) */
    float area;        /* world area of its rectangle, m^2 (> 0) */
    float rect[4];     /* its rectangle on the light: s0, t0, s1, t1 (s0 < s1, t0 < t1) */
    int cluster;       /* cluster cx + kx * cy of the kx x ky cluster grid containing rect, or
                          -1 when rect straddles clusters (coarse visibility not usable) */
    int subset;        /* interleave subset (alvis_interleave_assign), 0 before */
    int light;         /* index of the light in the scene */
    int stratum;       /* index of its base stratum (stable from frame to frame) */
} alvis_vpl;

typedef enum alvis_vpl_position_mode {
    /* default: the power-weighted centroid of L (luminance) over its rectangle; the rectangle
     * centre when the rectangle emits nothing */
    ALVIS_VPL_CENTROID = 0,
    ALVIS_VPL_CENTER = 1, /* the rectangle centre */
    /* fixed stratification: every base stratum becomes one VPL at its centre, dark ones
     * included (power may be 0), no splitting; only powers change between frames (for a
     * visibility cache). VPL k is always stratum k. */
    ALVIS_VPL_FIXED = 2
} alvis_vpl_position_mode;

/* Zero-initialised = defaults. */
typedef struct alvis_vpl_options {
    int budget;           /* most VPLs to produce; 0: ALVIS_VPL_BUDGET_DEFAULT */
    int position_mode;    /* alvis_vpl_position_mode */
    float dark_threshold; /* 0: ALVIS_VPL_DARK_DEFAULT; < 0: keep every stratum */
    int cluster_x, cluster_y; /* cluster grid; 0: ALVIS_VPL_CLUSTER_DEFAULT */
    int light_index;      /* copied into each record */
} alvis_vpl_options;

typedef struct alvis_vpl_stats {
    int base_x, base_y;      /* the base stratification (strata near-square in world) */
    int dark_strata;         /* base strata dropped (their power folded, see below) */
    int splits;              /* strata split with the freed budget */
    int nonfinite_texels;    /* NaN / Inf / negative texels read as 0 (counted once each) */
    float total_power[3];    /* integral of L over the whole light */
} alvis_vpl_stats;

/* Selects up to budget VPLs (<= capacity) for one light into dest; *count gets the number.
 *
 * Base stratification: base_x * base_y <= budget strata with base_x a multiple of cluster_x
 * and base_y of cluster_y when budget allows (so each VPL lies in one cluster), chosen so a
 * stratum's world shape is as square as possible. A stratum's power is the exact area-weighted
 * integral of the texels it overlaps (when the uv map is axis-aligned, as the importer's lights
 * are; otherwise an 8 x 8 midpoint rule per stratum).
 * Dark strata (luminance power < dark_threshold * total luminance power) make no VPL; their
 * power is added to the kept VPL whose rectangle centre is nearest (world distance; ties: the
 * lower index), so sum of VPL powers == total power (per channel, to float rounding). Their
 * slots go to splitting, one at a time, the VPL of largest luminance power in half across its
 * longer world side (each half re-integrated exactly) until the budget is used.
 *
 * Edges: an all-black light (total luminance power 0) gives *count = 0 and ALVIS_OK. Zero or
 * non-finite area: ALVIS_E_DEGENERATE. Non-finite or negative texels are read as 0 and counted
 * in stats. budget > capacity or NULL pointers: ALVIS_E_ARGUMENT. stats may be NULL. */
alvis_status alvis_vpl_select(const alvis_light *light, const alvis_vpl_options *opt,
                              alvis_vpl *dest, int capacity, int *count,
                              alvis_vpl_stats *stats);

/* Exact integral of L over the light's (s,t) rectangle [s0,s1] x [t0,t1] (box integral of the
 * nearest-clamped image; multiplied by the light's area and radiance factor). Non-finite texels
 * read as 0. Returns the number of such texels met (counting repeats). */
int alvis_light_integrate(const alvis_light *light, float s0, float t0, float s1, float t1,
                          float dest_power[3]);

/* Point on the light: origin + s edge_s + t edge_t. */
void alvis_light_point(const alvis_light *light, float s, float t, float dest[3]);

/* Temporal stability measure between two VPL sets of one light: for each VPL of b, the world
 * distance to the nearest VPL of a divided by sqrt(area of its rectangle), averaged over b's
 * VPLs weighted by their luminance power. 0 for identical sets; about 1 means VPLs jump by a
 * stratum. Returns 0 when either set is empty. */
float alvis_vpl_stability(const alvis_vpl *a, int na, const alvis_vpl *b, int nb);

/* Coarser VPLs for the ratio estimator's unshadowed term F (alvis_render.h): the VPLs are
 * grouped by the cell of a gx x gy grid over the light's (s,t) square that holds their
 * rectangle's centre (with the base stratification halved, 2 x 2 strata per group), and each
 * group becomes one VPL: power and area summed, rectangle the group's bounding rectangle,
 * position the area-weighted mean of the members' (independent of the light content, so
 * geometric factors of merged VPLs can be cached while a video plays), normal, light and cluster of the first member, subset 0. Writes at
 * most cap records (groups beyond are dropped: cap >= gx * gy avoids that) and returns the
 * count; the total power is preserved exactly (to float rounding). gx, gy < 1: 1. */
int alvis_vpl_merge(const alvis_light *light, const alvis_vpl *v, int n, int gx, int gy,
                    alvis_vpl *dest, int cap);

/* GPU record (ALVIS_VPL_FLOATS floats, layout in core/alvis_layout.h). */
void alvis_vpl_pack(const alvis_vpl *v, float dest[ALVIS_VPL_FLOATS]);

/* ---- interleaved sampling (core/interleave.c) ---- */

typedef struct alvis_interleave {
    int tile_w, tile_h;   /* 1..ALVIS_TILE_MAX; 1 x 1 = no interleave */
    int subset_count;     /* tile_w * tile_h */
    /* pixel (i, j) has tile position k = (j % tile_h) * tile_w + (i % tile_w);
     * its subset is subset_of[k] and its offset index offset_of[k] (two fixed permutations
     * from a seeded Fisher-Yates shuffle, not raster order; identity for 1 x 1) */
    int subset_of[ALVIS_SUBSET_MAX];
    int offset_of[ALVIS_SUBSET_MAX];
    float subset_power[ALVIS_SUBSET_MAX]; /* luminance power of each subset */
    int subset_size[ALVIS_SUBSET_MAX];
} alvis_interleave;

/* Sets up the tables for a tile_w x tile_h tile (ALVIS_E_ARGUMENT outside 1..ALVIS_TILE_MAX). */
alvis_status alvis_interleave_init(int tile_w, int tile_h, alvis_interleave *dest);

/* Deals the VPLs into subsets: VPLs ordered by the Morton code of their rectangle centre on a
 * 2^10 x 2^10 grid over (s,t) (ties: index) are cut into runs of n = subset_count consecutive
 * ones; member k of full run r gets subset (k + a r) % n, a = the least integer >= 7 coprime
 * to n (taken mod n: 7 for the 2x2, 3x3, 4x4 and 8x8 tiles), and the members of the last,
 * partial run (count % n of them) get subsets 0, 1, ... in order. So every subset has exactly
 * one VPL out of each full run, which spreads it over the light (any quarter holding >= 2n - 1
 * VPLs holds a whole run, so every subset touches it) and balances power (neighbouring VPLs
 * have similar power); the subset sizes are floor(count / n) + (s < count % n), as
 * alvis_vpl_deal_rotate needs.
 * The rotation is there because plain r % n (a = 0) makes each subset one lattice (128 VPLs
 * on 16 x 8 strata, 4 x 4 tile: stride 4 in s and t, all subsets translates of it), which
 * aliases with structured light content (colour bars); with a coprime the subset's member
 * walks through every position of the runs over n runs (doc/design-notes.md, "Subset
 * dealing": measured 0.066 -> 0.061 rel_rmse on the demo). Sorts vpls in place by (subset,
 * Morton rank) so each subset is one contiguous range; scratch holds 2 * count ints. Fills
 * ilv's subset_power, subset_size and each record's subset. Returns ALVIS_E_ARGUMENT on NULL
 * or count < 0. */
alvis_status alvis_interleave_assign(alvis_vpl *vpls, int count, int *scratch,
                                     alvis_interleave *ilv);

/* First index and count of a subset in an array sorted by alvis_interleave_assign. */
void alvis_interleave_range(const alvis_vpl *vpls, int count, int subset, int *first, int *n);

/* The per-pixel offset: (ox, oy) in (0,1)^2, the centre of cell offset_of[k] of a
 * tile_w x tile_h grid: ox = (o % tile_w + 0.5) / tile_w, oy = (o / tile_w + 0.5) / tile_h.
 * The gather moves each VPL's VISIBILITY endpoint (never its shading position) to
 * P(s0 + ox (s1 - s0), t0 + oy (t1 - t0)) on its rectangle, so the tile samples each VPL's
 * visibility at tile_w * tile_h stratified points. For a 1 x 1 tile the endpoint is the VPL's
 * position (no offset). */
void alvis_interleave_offset(const alvis_interleave *ilv, int i, int j, float dest[2]);

/* The pixel's subset (subset_of[k]). */
int alvis_interleave_subset(const alvis_interleave *ilv, int i, int j);

/* ---- several lights: one budget (issue 19) ---- */

#define ALVIS_LIGHTS_MAX 64          /* the documented most lights a scene may have */
#define ALVIS_VPL_MIN_PER_LIGHT 4    /* the least VPLs a lit light gets (budget allowing) */

/* Shares one VPL budget among n lights: each light's power is its exact box integral over the
 * whole light (alvis_light_integrate over [0,1]^2, luminance); a dark or degenerate light
 * (power 0, non-finite, zero area) gets 0; every lit light gets min_lit first (fewer when
 * budget < min_lit * lit: budget / lit each, at least 1 while budget lasts, brightest first),
 * and what is left is dealt in proportion to power (largest remainder, ties: the lower index),
 * so the shares sum to budget whenever one light is lit. min_lit < 1: ALVIS_VPL_MIN_PER_LIGHT.
 * prev (may be NULL): the shares of the last frame; kept as they are when they still sum to
 * budget, give every lit light >= 1 and no dark light any, and each lit light's share is within
 * a factor 2 of the new one (so a playing video keeps each light's fixed strata, and a
 * visibility cache, until the balance of power really moves). dest gets n ints; returns the
 * number of lit lights, or -1 on NULL pointers, n < 0 or budget < 0. */
int alvis_vpl_share_budget(const alvis_light *lights, int n, int budget, int min_lit,
                           const int *prev, int *dest);

/* Deals the VPLs of several lights into one set of subsets: after alvis_interleave_assign,
 * light l's subsets are turned by offset (the VPL count of the lights before it, mod the
 * subset count), subset s becoming (s + offset) % subset_count, the array rotated so each
 * subset stays one contiguous range and ilv's subset_power / subset_size turned with them.
 * So a pixel's subset, summed over the lights, holds floor or ceil(total / subset_count) VPLs
 * however few each light has: the cost follows the budget, not the light count. */
void alvis_vpl_deal_rotate(alvis_vpl *vpls, int count, int offset, alvis_interleave *ilv);

#ifdef __cplusplus
}
#endif
#endif
