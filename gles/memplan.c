/* alvis gles: the memory plan (memplan.h). One table of what each size costs: pass_targets.c
 * and pass_gather.c allocate from it, alvis_renderer_gpu_bytes adds it up and the budget
 * decides on it, so the query before create and the allocation cannot disagree. GL-free. */
#include <string.h>

#include "alvis_voxel.h"
#include "alvis_vpl.h"
#include "memplan.h"
#include "validate.h"

int alvis_gles__format_bytes(unsigned format) {
    switch (format) {
    case ALVIS_GLES_FMT_RGBA32F:
    case ALVIS_GLES_FMT_RGBA32UI: return 16;
    case ALVIS_GLES_FMT_RGBA16F:
    case ALVIS_GLES_FMT_RG32UI: return 8;
    case ALVIS_GLES_FMT_DEPTH24_STENCIL8: return 4;
    case ALVIS_GLES_FMT_R8UI: return 1;
    case ALVIS_GLES_FMT_RG8UI:
    case ALVIS_GLES_FMT_R16UI: return 2;
    case ALVIS_GLES_FMT_RGBA8UI:
    case ALVIS_GLES_FMT_RG16UI:
    case ALVIS_GLES_FMT_R32UI: return 4;
    case ALVIS_GLES_FMT_RGBA16UI: return 8;
    default: return 0;
    }
}

unsigned alvis_gles__vis_bits_format(int vis_cache, int most_bound) {
    /* bit b of the pixel's subset over all lights is bit b & 31 of word b >> 5 (gather_fs) */
    if (!vis_cache || most_bound <= 8) return ALVIS_GLES_FMT_R8UI;
    if (most_bound <= 16) return ALVIS_GLES_FMT_R16UI;
    if (most_bound <= 32) return ALVIS_GLES_FMT_R32UI;
    return most_bound <= 64 ? ALVIS_GLES_FMT_RG32UI : ALVIS_GLES_FMT_RGBA32UI;
}

void alvis_desc_params(const alvis_renderer_desc *d, int width, int height,
                       alvis_render_params *dest) {
    alvis_render_params p;
    alvis_renderer_desc zero;
    if (!d) {
        memset(&zero, 0, sizeof zero);
        d = &zero;
    }
    alvis_quality_preset(d->quality, width, height, &p);
    if (d->vpls > 0) p.vpl_budget = d->vpls;
    if (d->tile_w > 0) p.tile_w = d->tile_w;
    if (d->tile_h > 0) p.tile_h = d->tile_h;
    if (d->voxel_res > 0) p.voxel_res = d->voxel_res;
    if (d->coarse_factor > 0) p.coarse_factor = d->coarse_factor;
    if (d->flags & ALVIS_FLAG_NO_SHADOWS) p.visibility = ALVIS_VISIBILITY_NONE;
    if (d->flags & ALVIS_FLAG_NO_COARSE) p.coarse_visibility = 0;
    if (d->flags & ALVIS_FLAG_VOXEL_THIN) p.voxel_thin = 1;
    if (d->flags & ALVIS_FLAG_VOXEL_CONSERVATIVE) p.voxel_thin = 0;
    if (d->flags & ALVIS_FLAG_NO_INSET) p.voxel_inset = 0;
    if (d->flags & ALVIS_FLAG_NO_NEAR_FIELD) p.near_field = 0;
    alvis_gles__apply_filter(d, &p); /* API hook: desc.filter or the deprecated flags */
    if (d->flags & ALVIS_FLAG_VPL_CENTROID) p.vpl_position_mode = ALVIS_VPL_CENTROID;
    p.multires = d->multires; /* gles/pass_multires.c */
    p.multires_debug = d->multires > 0 && d->multires_debug;
    *dest = p;
}

int alvis_gles_voxel_levels_wanted(unsigned flags, int voxel_res, int vpls_per_subset) {
    if (flags & ALVIS_FLAG_FINE_MARCH) return 0;
    if (flags & ALVIS_FLAG_HIER_MARCH) return ALVIS_VOXEL_HIER_LEVELS_DEFAULT;
    if (voxel_res < ALVIS_GLES_LEVELS_MIN_RES) return 0;
    /* The levels double the march's worst case (march_bound), so the gather's passes hold half
     * the VPLs: where that adds a pass, a static frame can no longer write the visibility cache
     * (it caches single-pass gathers only) and every frame marches again (the high preset, 32
     * VPLs a subset at 384 voxels: 2400 against ~180 ms a static 640x360 frame). Take them only
     * where the pass count stays. The grid's sum of resolutions is at most 3 (res + 31) + 3. */
    int fine = 3 * (voxel_res + 31) + 3, m = vpls_per_subset > 0 ? vpls_per_subset : 1;
    int pp_fine = ALVIS_GLES_GATHER_LOOP_BUDGET / (fine + 32);
    int pp_hier = ALVIS_GLES_GATHER_LOOP_BUDGET / (2 * fine + 32);
    if (pp_hier < 1 || (m + pp_hier - 1) / pp_hier > (m + pp_fine - 1) / pp_fine) return 0;
    return ALVIS_VOXEL_HIER_LEVELS_DEFAULT;
}

static uint64_t texels(int w, int h) { return (uint64_t)w * (uint64_t)h; }

uint64_t alvis_gles__f_list_capacity(int w, int h, int f_chunks) {
    uint64_t n = texels(w, h);
    if (f_chunks > 1) return n; /* the partial sums: every listed pixel runs every chunk */
    uint64_t cap = n / ALVIS_GLES_F_LIST_DIV > 2 ? n / ALVIS_GLES_F_LIST_DIV - 2 : 0;
    if (cap < ALVIS_GLES_F_LIST_MIN) cap = ALVIS_GLES_F_LIST_MIN;
    return cap < n ? cap : n;
}

static void item(alvis_memory_plan *m, alvis_memory_item_id id, const char *name,
                 unsigned format, uint64_t bytes, int optional) {
    alvis_memory_item *it = &m->item[id];
    it->name = name;
    it->format = format;
    it->bytes = bytes;
    it->optional = optional;
    it->dropped = 0;
}

static uint64_t sum(const alvis_memory_plan *m, int optional_too) {
    uint64_t b = 0;
    for (int i = 0; i < ALVIS_MEMORY_ITEM_COUNT; i++)
        if (!m->item[i].dropped && (optional_too || !m->item[i].optional)) b += m->item[i].bytes;
    return b;
}

static void drop(alvis_memory_plan *m, alvis_memory_item_id id) {
    if (m->item[id].bytes) m->item[id].dropped = 1;
}

/* The items at the input's counts, in half or float targets. */
static void plan_items(const alvis_gles_mem_input *in, int half, alvis_memory_plan *m) {
    memset(m, 0, sizeof *m);
    const int w = in->w, h = in->h, fw = (w + 1) / 2, fh = (h + 1) / 2;
    const unsigned ff = half ? ALVIS_GLES_FMT_RGBA16F : ALVIS_GLES_FMT_RGBA32F;
    const uint64_t fb = (uint64_t)alvis_gles__format_bytes(ff);
    const int ratio = in->p.ratio && in->p.filter && in->p.tile_w * in->p.tile_h > 1;
    m->width = w;
    m->height = h;
    m->targets = half ? ALVIS_TARGETS_HALF : ALVIS_TARGETS_FLOAT;
    m->budget = in->budget;
    m->scene_bytes = in->scene_bytes;
    item(m, ALVIS_MEMORY_GBUFFER, "gbuffer", ALVIS_GLES_GBUF_FMT0,
         (uint64_t)(alvis_gles__format_bytes(ALVIS_GLES_GBUF_FMT0) +
                    alvis_gles__format_bytes(ALVIS_GLES_GBUF_FMT1)) * texels(w, h), 0);
    item(m, ALVIS_MEMORY_DEPTH, "depth_stencil", ALVIS_GLES_FMT_DEPTH24_STENCIL8, 4 * texels(w, h), 0);
    item(m, ALVIS_MEMORY_GATHER, "gather_s_u", ff, 2 * fb * texels(w, h), 0);
    const unsigned vf = alvis_gles__vis_bits_format(in->vis_cache, in->most_bound);
    const uint64_t vb = (uint64_t)alvis_gles__format_bytes(vf);
    item(m, ALVIS_MEMORY_VIS_BITS, "vis_bits", vf, vb * texels(w, h), 0);
    /* refinement and the incremental re-march read one copy of the bits and write the other */
    const int incr = in->vis_cache && !in->refine && in->incremental;
    item(m, ALVIS_MEMORY_VIS_BITS2, "vis_bits2", vf,
         in->vis_cache && (in->refine || incr) ? vb * texels(w, h) : 0, 1);
    item(m, ALVIS_MEMORY_OUTPUT, "output", ff, fb * texels(w, h), 0);
    item(m, ALVIS_MEMORY_F_SAMPLES, "f_samples", ff, ratio ? fb * texels(fw, fh) : 0, 0);
    /* 16 bytes of count and dispatch size, 16 of the overflow's draw command, 16 an entry
     * (alvis_gles__f_list_capacity), and with more than one merged-VPL chunk 16 an entry of
     * F's partial sums */
    uint64_t fcap = alvis_gles__f_list_capacity(w, h, in->f_chunks);
    /* the multiresolution gather (pass_multires.c) evaluates F at more pixels: the level-L
     * pixels whose F the level's texels cannot interpolate, with fewer even samples to fall
     * back on */
    if (in->p.multires > 0 && fcap < texels(w, h) / ALVIS_GLES_F_LIST_DIV_MRES)
        fcap = texels(w, h) / ALVIS_GLES_F_LIST_DIV_MRES;
    item(m, ALVIS_MEMORY_F_LIST, "f_list", 0,
         ratio && in->list ? 32 + 16 * fcap * (in->f_chunks > 1 ? 2u : 1u) : 0, 1);
    /* with ALVIS_FLAG_KEEP_FACTORS a float per VPL of the pixel's subset over all lights
     * (issue 19: the lights share it); by default the frames reusing the bits compute the
     * factors again (gather_fs.glsl k_load) */
    uint64_t kf = (uint64_t)(in->most > 0 ? in->most : 1);
    item(m, ALVIS_MEMORY_VIS_FACTORS, "vis_factors", 0,
         in->vis_cache && in->keep_factors ? 4 * texels(w, h) * kf : 0, 1);
    /* the F factors: halves, a sample's first in a word of its own (unshadowed_fs.glsl) */
    uint64_t fper = (uint64_t)(in->merged > 0 ? in->merged : 1);
    item(m, ALVIS_MEMORY_F_FACTORS, "f_factors", 0,
         in->vis_cache && ratio ? 2 * texels(fw, fh) * (fper + (fper & 1)) : 0, 1);
    /* the incremental re-march: a 32-bit hash of the position + normal target the cache was
     * written for (gprev_fs.glsl; a pixel whose hash differs is marched whole) */
    item(m, ALVIS_MEMORY_GBUFFER_PREV, "gbuffer_prev", ALVIS_GLES_GPREV_FMT,
         incr ? (uint64_t)alvis_gles__format_bytes(ALVIS_GLES_GPREV_FMT) * texels(w, h) : 0, 1);
    item(m, ALVIS_MEMORY_MULTIRES, "multires", ff,
         alvis_gles__multires_bytes(w, h, in->p.multires, (int)fb, in->ssbo), 0);
}

/* pass_multires.c's targets: levels 1..L in one atlas per quantity, ceil(w / 2) texels wide
 * and the levels' heights ceil(h / 2^L) high (position and normal RGBA32F, need R8UI, S, U and
 * F in the targets' format of fb bytes), the pixels' level map (R8UI) and need (R8UI, or
 * R32UI with the list), and with the list the compact gather's S and U and the list itself
 * (4 bytes a pixel and a count). */
uint64_t alvis_gles__multires_bytes(int w, int h, int levels, int fb, int ssbo) {
    uint64_t aw = (uint64_t)((w + 1) / 2), ah = 0;
    if (levels <= 0 || w <= 0 || h <= 0) return 0;
    for (int L = 1; L <= levels; L++) ah += (uint64_t)((h + (1 << L) - 1) >> L);
    return aw * ah * (16 + 16 + 1 + 3 * (uint64_t)fb) +
           texels(w, h) * (ssbo ? 1 + 4 + 4 + 2 * (uint64_t)fb : 2) + (ssbo ? 4 : 0);
}

static int over(const alvis_gles_mem_input *in, const alvis_memory_plan *m) {
    return in->budget && sum(m, 1) + m->scene_bytes > in->budget;
}

uint64_t alvis_gles__voxel_bytes(const float lo[3], const float hi[3], int res, int copies,
                                 int levels, int *res_sum) {
    alvis_voxel_grid g;
    *res_sum = 0;
    /* as pass_voxels.c allocates: the grid's words (twice with dynamic meshes: the static
     * meshes' copy), and the levels' buffer, a copy of the grid then the levels
     * (pass_voxel_levels.c) */
    if (res <= 0 || alvis_voxel_grid_setup(lo, hi, res, NULL, 0, &g) != ALVIS_E_CAPACITY) return 0;
    *res_sum = g.res[0] + g.res[1] + g.res[2];
    uint64_t b = (uint64_t)g.word_count * 4u * (copies > 1 ? 2u : 1u);
    if (levels > 0) {
        alvis_voxel_hier hl;
        size_t hw = alvis_voxel_hier_layout(&g, levels, &hl);
        if (hw) b += ((uint64_t)hw + (uint64_t)g.word_count) * 4u;
    }
    return b;
}

int alvis_gles__gather_pass_count(int most, int march_bound) {
    /* pass_gather.c: a pass holds ALVIS_GLES_GATHER_LOOP_BUDGET iterations, a VPL a march and
     * 32 for the rest of its loop */
    int m = most > 1 ? most : 1, pp = ALVIS_GLES_GATHER_LOOP_BUDGET / (march_bound + 32);
    if (pp < 1) pp = 1;
    return (m + pp - 1) / pp;
}

/* The plan with the grid at res: the items (the targets' format by the gather's passes at
 * that grid), then the budget's drops. */
static void plan_at(const alvis_gles_mem_input *in, int res, alvis_memory_plan *m) {
    int rs = 0;
    uint64_t vb = 0;
    if (res > 0) {
        float lo[3], hi[3];
        memcpy(lo, in->vox_min, sizeof lo);
        memcpy(hi, in->vox_max, sizeof hi);
        if (in->vox_bounds) in->vox_bounds(in->vox_ctx, res, lo, hi);
        vb = alvis_gles__voxel_bytes(lo, hi, res, in->vox_copies, in->vox_levels, &rs);
    }
    /* alvis_gles_voxel_levels_march_bound: res sum + 3 a fine march, twice over the levels */
    int bound = rs > 0 ? (rs + 3) * (in->vox_levels > 0 ? 2 : 1) : 1;
    int passes = alvis_gles__gather_pass_count(in->most, bound);
    /* targets auto: many passes summed by half-float blending drift low; RGBA32F there */
    int half = in->half && !(in->auto_float && passes >= ALVIS_GATHER_PASSES_FLOAT);
    if (in->vox_unknown) vb = 0;
    plan_items(in, half, m);
    m->voxel_res = rs > 0 ? res : 0;
    m->voxel_bytes = vb;
    m->scene_bytes = in->scene_bytes + vb;
    m->gather_passes = passes;
    /* over the budget: the F factors first (F is then summed every frame), then the
     * incremental re-march's copies (a frame whose meshes moved marches every pair), then the
     * rest of the visibility cache where it has more (kept factors, refinement's second bits:
     * every frame marches), then the F list (the filter evaluates F itself, slower), then the
     * float targets for halves where the driver has them; the image is the same but for the
     * halves' rounding */
    if (over(in, m)) drop(m, ALVIS_MEMORY_F_FACTORS);
    if (over(in, m) && m->item[ALVIS_MEMORY_GBUFFER_PREV].bytes) {
        drop(m, ALVIS_MEMORY_VIS_BITS2);
        drop(m, ALVIS_MEMORY_GBUFFER_PREV);
    }
    if (over(in, m) && (m->item[ALVIS_MEMORY_VIS_FACTORS].bytes ||
                        (m->item[ALVIS_MEMORY_VIS_BITS2].bytes &&
                         !m->item[ALVIS_MEMORY_VIS_BITS2].dropped))) {
        drop(m, ALVIS_MEMORY_VIS_FACTORS);
        drop(m, ALVIS_MEMORY_VIS_BITS2);
        drop(m, ALVIS_MEMORY_GBUFFER_PREV); /* the incremental re-march reads the cache */
        m->dropped |= ALVIS_MEMORY_DROPPED_VIS_CACHE;
    }
    if (over(in, m)) drop(m, ALVIS_MEMORY_F_LIST);
    if (over(in, m) && !half && in->half_ok) {
        alvis_memory_plan f = *m;
        plan_items(in, 1, m);
        for (int i = 0; i < ALVIS_MEMORY_ITEM_COUNT; i++)
            if (f.item[i].dropped) drop(m, (alvis_memory_item_id)i);
        m->dropped = f.dropped | ALVIS_MEMORY_DROPPED_FLOAT_TARGETS;
        m->voxel_res = f.voxel_res;
        m->voxel_bytes = f.voxel_bytes;
        m->scene_bytes = f.scene_bytes;
        m->gather_passes = f.gather_passes;
    }
    if (m->item[ALVIS_MEMORY_F_FACTORS].dropped) m->dropped |= ALVIS_MEMORY_DROPPED_F_FACTORS;
    if (m->item[ALVIS_MEMORY_GBUFFER_PREV].dropped) m->dropped |= ALVIS_MEMORY_DROPPED_INCREMENTAL;
    if (m->item[ALVIS_MEMORY_F_LIST].dropped) m->dropped |= ALVIS_MEMORY_DROPPED_F_LIST;
    m->bytes = sum(m, 1);
    m->required = sum(m, 0);
    m->bytes_per_pixel = (double)m->bytes / (double)texels(in->w, in->h);
    m->fits = !in->budget || m->bytes + m->scene_bytes <= in->budget;
}

void alvis_gles__memplan(const alvis_gles_mem_input *in, alvis_memory_plan *m) {
    plan_at(in, in->vox_res, m);
    if (m->fits || in->vox_unknown || in->vox_res <= ALVIS_VOXEL_RES_BUDGET_MIN) return;
    /* the last step before refusing: the largest grid (in steps of
     * ALVIS_VOXEL_RES_BUDGET_STEP, down to ALVIS_VOXEL_RES_BUDGET_MIN) at which the sequence
     * above fits; visibility is then coarser (an occluder thinner than a cell may be missed) */
    int res = (in->vox_res - 1) / ALVIS_VOXEL_RES_BUDGET_STEP * ALVIS_VOXEL_RES_BUDGET_STEP;
    for (; res >= ALVIS_VOXEL_RES_BUDGET_MIN; res -= ALVIS_VOXEL_RES_BUDGET_STEP) {
        plan_at(in, res, m);
        if (m->fits) break;
    }
    if (m->voxel_res) m->dropped |= ALVIS_MEMORY_DROPPED_VOXEL_RES;
}

/* The VPL stratification of a light of sides ls x lt: the same search as core/vpl.c's
 * alvis__base_grid (the largest cluster-aligned grid within the budget, cells closest to
 * square), for the merged-VPL count of the pre-create plan. */
static void base_grid(float ls, float lt, int budget, int kx, int ky, int *nx, int *ny) {
    int bx = 1, by = 1;
    float best = -1.0f;
    int aligned = budget >= kx * ky;
    for (int x = 1; x <= budget; x++) {
        int y = budget / x;
        if (aligned) {
            if (x % kx) continue;
            y -= y % ky;
            if (y < ky) continue;
        }
        if (y < 1) continue;
        float q = (ls / (float)x) / (lt / (float)y);
        if (q > 1.0f) q = 1.0f / q;
        float score = (float)(x * y) * q;
        if (score > best) {
            best = score;
            bx = x;
            by = y;
        }
    }
    *nx = bx;
    *ny = by;
}

void alvis_gles__mem_input_from_desc(const alvis_renderer_desc *d, int w, int h, int lights,
                                     alvis_gles_mem_input *in) {
    alvis_renderer_desc zero;
    if (!d) {
        memset(&zero, 0, sizeof zero);
        d = &zero;
    }
    memset(in, 0, sizeof *in);
    alvis_desc_params(d, w, h, &in->p);
    const alvis_render_params *p = &in->p;
    int subsets = p->tile_w * p->tile_h > 0 ? p->tile_w * p->tile_h : 1;
    in->w = w;
    in->h = h;
    /* targets auto: RGBA16F where the driver renders them, RGBA32F for a gather of many passes
     * (a driver with both and float blending assumed here), as the renderer takes */
    in->half = d->targets != ALVIS_TARGETS_FLOAT;
    in->half_ok = d->targets == ALVIS_TARGETS_AUTO;
    in->auto_float = d->targets == ALVIS_TARGETS_AUTO;
    in->lights = lights > 0 ? lights : 1;
    in->most = in->most_bound = (p->vpl_budget + subsets - 1) / subsets;
    /* the lights share the budget (alvis_vpl_share_budget): equal powers, equal shares (the
     * remainder one each to the first); each light's grid within its share, merged 2 x 2 */
    in->merged = 0;
    for (int l = 0; l < in->lights; l++) {
        int share = p->vpl_budget / in->lights + (l < p->vpl_budget % in->lights);
        int nx = 1, ny = 1;
        if (share < 1) continue;
        base_grid(1.0f, 1.0f, share, p->cluster_x > 0 ? p->cluster_x : 1,
                  p->cluster_y > 0 ? p->cluster_y : 1, &nx, &ny);
        in->merged += ((nx + 1) / 2) * ((ny + 1) / 2); /* alvis_vpl_merge's groups */
    }
    in->f_chunks = (in->merged + ALVIS_GLES_F_CHUNK - 1) / ALVIS_GLES_F_CHUNK;
    in->vis_cache = alvis_gles__vis_cache_enabled(d, p);
    in->refine = in->vis_cache && d->refine_steps >= 2;
    in->incremental = in->vis_cache && !in->refine && !(d->flags & ALVIS_FLAG_NO_INCREMENTAL);
    in->list = 1; /* a driver without fragment storage buffers evaluates F in the filter */
    in->ssbo = 1;
    in->keep_factors = in->vis_cache && (d->flags & ALVIS_FLAG_KEEP_FACTORS);
    in->budget = d->gpu_budget;
    /* the grid: without a scene its bytes are unknown (not counted), its passes a cube's */
    if (p->visibility == ALVIS_VISIBILITY_VOXEL) {
        in->vox_res = p->voxel_res;
        in->vox_max[0] = in->vox_max[1] = in->vox_max[2] = 1.0f;
        in->vox_copies = 1;
        in->vox_levels = alvis_gles_voxel_levels_wanted(d->flags, p->voxel_res, in->most_bound);
        if (in->vox_levels > ALVIS_VOXEL_HIER_LEVELS_MAX) in->vox_levels = ALVIS_VOXEL_HIER_LEVELS_MAX;
    }
    in->vox_unknown = 1;
}

int alvis_gles__vis_cache_enabled(const alvis_renderer_desc *d, const alvis_render_params *p) {
    /* fixed VPL positions (stratum centres): visibility does not depend on the video, so it
     * is cached per pixel */
    int subsets = p->tile_w * p->tile_h > 0 ? p->tile_w * p->tile_h : 1;
    return p->vpl_position_mode == ALVIS_VPL_FIXED && p->visibility == ALVIS_VISIBILITY_VOXEL &&
           !(d->flags & ALVIS_FLAG_NO_SKIP) && (p->vpl_budget + subsets - 1) / subsets <= 32;
}

alvis_status alvis_renderer_plan_bytes(const alvis_renderer_desc *d, int w, int h, int lights,
                                       alvis_memory_plan *dest) {
    if (!dest) return ALVIS_E_ARGUMENT;
    memset(dest, 0, sizeof *dest);
    if (w < 1 || h < 1 || lights < 0) return ALVIS_E_ARGUMENT;
    alvis_gles_mem_input in;
    alvis_gles__mem_input_from_desc(d, w, h, lights, &in);
    alvis_gles__memplan(&in, dest);
    return ALVIS_OK;
}

alvis_status alvis_renderer_plan_scene(const alvis_renderer_desc *d, int w, int h,
                                       const alvis_scene *s, alvis_memory_plan *dest) {
    if (!dest) return ALVIS_E_ARGUMENT;
    memset(dest, 0, sizeof *dest);
    if (w < 1 || h < 1 || !s) return ALVIS_E_ARGUMENT;
    alvis_gles_mem_input in;
    alvis_gles__mem_input_from_desc(d, w, h, (int)s->light_count, &in);
    /* the renderer's grid at set_scene: the scene's bounds (pass_voxels.c grows them only for
     * a dynamic mesh moved outside), with the static meshes' copy where a mesh is dynamic */
    in.vox_unknown = 0;
    memcpy(in.vox_min, s->bounds_min, sizeof in.vox_min);
    memcpy(in.vox_max, s->bounds_max, sizeof in.vox_max);
    for (uint32_t m = 0; m < s->mesh_count; m++) {
        int mat = s->meshes[m].material;
        int emissive = mat >= 0 && (uint32_t)mat < s->material_count &&
                       alvis_material_is_emissive(&s->materials[mat]);
        if (s->meshes[m].dynamic && !emissive) in.vox_copies = 2;
    }
    alvis_gles__memplan(&in, dest);
    return ALVIS_OK;
}
