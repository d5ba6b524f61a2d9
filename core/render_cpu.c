/* alvis core: the CPU renderer of the method (see alvis_render.h): G-buffer by BVH ray casting,
 * interleaved gather with voxel visibility, geometry-aware filter, composite. Allocation-free:
 * every array lives in the caller's workspace. */
#include "alvis_render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "alvis_analytic.h"
#include "alvis_bvh.h"
#include "alvis_voxel.h"
#include "render_cpu_internal.h"

#define ALVIS__PI 3.14159265358979f

/* alvis_quality_preset: core/presets.c */

static float alvis__dot(const float a[3], const float b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

int alvis_gather_vpl(const alvis_light *light, const alvis_vpl *v, const float x[3],
                     const float n[3], int two_sided, int near_field, float near_k,
                     float dest[3]) {
    float d[3], r2, h, r, cos_x, cos_y, s;
    int k;
    dest[0] = dest[1] = dest[2] = 0.0f;
    for (k = 0; k < 3; k++) d[k] = v->position[k] - x[k];
    r2 = alvis__dot(d, d);
    if (!(r2 > 1e-12f)) return 0; /* also NaN */
    h = -alvis__dot(v->normal, d); /* ln . (x - y) */
    if (two_sided) h = fabsf(h);
    if (!(h > 0.0f)) return 0;
    r = sqrtf(r2);
    cos_x = alvis__dot(n, d) / r;
    if (!(cos_x > 0.0f)) return 0;
    cos_y = h / r;
    if (near_field && r2 < near_k * near_k * v->area) {
        float poly[4][3], g;
        const float *rc = v->rect;
        alvis_light_point(light, rc[0], rc[1], poly[0]);
        alvis_light_point(light, rc[2], rc[1], poly[1]);
        alvis_light_point(light, rc[2], rc[3], poly[2]);
        alvis_light_point(light, rc[0], rc[3], poly[3]);
        g = alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n);
        g = g / v->area; /* power * (G / area): a factor of geometry alone (gles caches it) */
        for (k = 0; k < 3; k++) dest[k] = v->power[k] * g;
        return 2;
    }
    s = cos_x * cos_y / r2;
    for (k = 0; k < 3; k++) dest[k] = v->power[k] * s;
    return 1;
}

float alvis_filter_weight(const float xp[3], const float np[3], float depth_p, const float xq[3],
                          const float nq[3], float plane_tol, float normal_min) {
    float d[3], dist, wd, c, wn;
    int k;
    if (!(depth_p > 0.0f) || !(plane_tol > 0.0f)) return 0.0f;
    for (k = 0; k < 3; k++) d[k] = xq[k] - xp[k];
    dist = fabsf(alvis__dot(np, d));
    wd = 1.0f - dist / (plane_tol * depth_p);
    if (!(wd > 0.0f)) return 0.0f;
    c = alvis__dot(np, nq);
    if (!(c > normal_min)) return 0.0f;
    wn = normal_min < 1.0f ? (c - normal_min) / (1.0f - normal_min) : 1.0f;
    if (wn > 1.0f) wn = 1.0f;
    return wd * wn;
}

/* ---- workspace ---- */

typedef struct alvis__voxel_state {
    alvis_voxel_grid grid;
    alvis_coarse_grid coarse;
    uint32_t *classes;
    uint32_t cluster_count;
    float eps;
    alvis_voxel_hier hier; /* occupancy levels (levels 0 with params.fine_march) */
} alvis__voxel_state;

typedef struct alvis__layout {
    size_t bvh, bvh_mem, vpls, vpl_count, ilv, first, scratch, gbuf, irr;
    size_t vox, words, flags, mask, classes, total;
    size_t hier, hier_words; /* occupancy levels */
    size_t word_count, cell_count, class_words;
    size_t unsh; /* per-pixel unshadowed subset sums (ratio estimator) */
    size_t fsamp; /* F of the ratio estimator at even (i, j) pixels, rgb + valid */
    size_t fvpls, fcount; /* merged VPLs for the ratio estimator's F */
    size_t mlevel, mres; /* multires: level per pixel, texels of levels 1.. */
    size_t inset_dirs, inset_pos, inset_thick, inset_scratch, inset_scratch_bytes; /* voxel_inset */
} alvis__layout;

static size_t alvis__al(size_t x) { return (x + 15) & ~(size_t)15; }

static int alvis__params_ok(const alvis_render_params *p) {
    return p->width >= 1 && p->height >= 1 && p->width <= 16384 && p->height <= 16384 &&
           p->vpl_budget >= 1 && p->vpl_budget <= 65536 && p->tile_w >= 1 &&
           p->tile_h >= 1 && p->tile_w <= ALVIS_TILE_MAX && p->tile_h <= ALVIS_TILE_MAX &&
           p->visibility >= 0 && p->visibility <= 2 && p->coarse_visibility >= 0 &&
           p->coarse_visibility <= ALVIS_COARSE_ALWAYS && p->cluster_x >= 0 && p->cluster_y >= 0 &&
           p->multires >= 0 && p->multires <= ALVIS_MULTIRES_LEVELS_MAX &&
           (p->visibility != ALVIS_VISIBILITY_VOXEL ||
            (p->voxel_res >= ALVIS_VOXEL_RES_MIN && p->voxel_res <= ALVIS_VOXEL_RES_MAX &&
             (!p->coarse_visibility || p->coarse_factor == 2 || p->coarse_factor == 4 ||
              p->coarse_factor == 8)));
}

static int alvis__layout_of(const alvis_scene *sc, const alvis_render_params *p,
                            alvis__layout *L) {
    size_t off = 0, px;
    uint32_t nl;
    memset(L, 0, sizeof *L);
    if (!sc || !p || !alvis__params_ok(p)) return 0;
    nl = sc->light_count;
    px = (size_t)p->width * (size_t)p->height;
    L->bvh = off; off = alvis__al(off + sizeof(alvis_bvh));
    L->bvh_mem = off; off = alvis__al(off + alvis_bvh_size(sc->triangle_count));
    /* one budget for all lights: each light's records follow the last one's */
    L->vpls = off; off = alvis__al(off + (size_t)p->vpl_budget * sizeof(alvis_vpl));
    L->vpl_count = off; off = alvis__al(off + (size_t)nl * sizeof(int));
    L->fvpls = off; off = alvis__al(off + (size_t)p->vpl_budget * sizeof(alvis_vpl));
    L->fcount = off; off = alvis__al(off + (size_t)nl * sizeof(int));
    L->ilv = off; off = alvis__al(off + (size_t)nl * sizeof(alvis_interleave));
    L->first = off; off = alvis__al(off + (size_t)nl * (ALVIS_SUBSET_MAX + 1) * sizeof(int));
    L->scratch = off; off = alvis__al(off + 2 * (size_t)p->vpl_budget * sizeof(int));
    L->gbuf = off; off = alvis__al(off + px * sizeof(alvis_gbuffer_texel));
    L->irr = off; off = alvis__al(off + px * 3 * sizeof(float));
    L->unsh = off; off = alvis__al(off + px * 3 * sizeof(float));
    L->fsamp = off;
    off = alvis__al(off + (size_t)((p->width + 1) / 2) * (size_t)((p->height + 1) / 2) * 4 *
                              sizeof(float));
    if (p->multires > 0) {
        L->mlevel = off; off = alvis__al(off + px);
        L->mres = off;
        off = alvis__al(off + alvis_cpu__mres_texel_count(p->width, p->height, p->multires, NULL) *
                                  sizeof(struct alvis_mres_texel));
    }
    if (p->visibility == ALVIS_VISIBILITY_VOXEL) {
        alvis_voxel_grid g;
        int kx = p->cluster_x ? p->cluster_x : ALVIS_VPL_CLUSTER_DEFAULT;
        int ky = p->cluster_y ? p->cluster_y : ALVIS_VPL_CLUSTER_DEFAULT;
        alvis_status st = alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, p->voxel_res,
                                                 NULL, 0, &g);
        if (st != ALVIS_E_CAPACITY) return 0;
        L->word_count = g.word_count;
        L->vox = off; off = alvis__al(off + sizeof(alvis__voxel_state));
        L->words = off; off = alvis__al(off + L->word_count * sizeof(uint32_t));
        if (p->voxel_inset) {
            size_t nf = (size_t)sc->vertex_count * 3 * sizeof(float);
            L->inset_dirs = off; off = alvis__al(off + nf);
            L->inset_pos = off; off = alvis__al(off + nf);
            L->inset_thick = off; off = alvis__al(off + (size_t)sc->mesh_count * sizeof(float));
            L->inset_scratch_bytes = alvis_inset_scratch_bytes(sc);
            L->inset_scratch = off; off = alvis__al(off + L->inset_scratch_bytes);
        }
        if (!p->fine_march) {
            alvis_voxel_hier hl;
            L->hier_words = alvis_voxel_hier_layout(&g, ALVIS_VOXEL_HIER_LEVELS_DEFAULT, &hl);
            L->hier = off; off = alvis__al(off + L->hier_words * sizeof(uint32_t));
        }
        if (p->coarse_visibility == ALVIS_COARSE_ALWAYS) {
            L->cell_count = alvis_coarse_cell_count(&g, p->coarse_factor);
            L->class_words = alvis_vis_class_words(L->cell_count, nl * (uint32_t)(kx * ky));
            L->flags = off; off = alvis__al(off + L->cell_count);
            L->mask = off; off = alvis__al(off + L->cell_count);
            L->classes = off; off = alvis__al(off + L->class_words * sizeof(uint32_t));
        }
    }
    L->total = off + 16; /* room to align the base */
    return 1;
}

size_t alvis_cpu_workspace_size(const alvis_scene *scene, const alvis_render_params *params) {
    alvis__layout L;
    return alvis__layout_of(scene, params, &L) ? L.total : 0;
}

alvis_status alvis_cpu_prepare(const alvis_scene *sc, const alvis_render_params *p, void *ws,
                               size_t size, alvis_cpu_frame *f) {
    alvis__layout L;
    char *base;
    uint32_t l;
    int dealt;
    size_t used, fused;
    alvis_status st;
    if (!sc || !p || !ws || !f) return ALVIS_E_ARGUMENT;
    if (!alvis__layout_of(sc, p, &L)) return ALVIS_E_ARGUMENT;
    if (size < L.total) return ALVIS_E_CAPACITY;
    if (!sc->has_camera) return ALVIS_E_NO_CAMERA;
    base = (char *)ws + ((16 - ((uintptr_t)ws & 15)) & 15);
    memset(f, 0, sizeof *f);
    f->scene = sc;
    f->params = *p;
    if (!f->params.cluster_x) f->params.cluster_x = ALVIS_VPL_CLUSTER_DEFAULT;
    if (!f->params.cluster_y) f->params.cluster_y = ALVIS_VPL_CLUSTER_DEFAULT;
    f->bvh = (alvis_bvh *)(void *)(base + L.bvh);
    f->vpls = (alvis_vpl *)(void *)(base + L.vpls);
    f->vpl_count = (int *)(void *)(base + L.vpl_count);
    f->fvpls = (alvis_vpl *)(void *)(base + L.fvpls);
    f->fvpl_count = (int *)(void *)(base + L.fcount);
    f->ilv = (alvis_interleave *)(void *)(base + L.ilv);
    f->subset_first = (int *)(void *)(base + L.first);
    f->gbuf = (alvis_gbuffer_texel *)(void *)(base + L.gbuf);
    f->irradiance = (float *)(void *)(base + L.irr);
    f->unshadowed = (float *)(void *)(base + L.unsh);
    f->f_samples = (float *)(void *)(base + L.fsamp);
    if (p->multires > 0) {
        f->mres_level = (unsigned char *)(base + L.mlevel);
        f->mres = (struct alvis_mres_texel *)(void *)(base + L.mres);
        alvis_cpu__mres_texel_count(p->width, p->height, p->multires, f->mres_first);
    }
    st = alvis_bvh_build(sc, base + L.bvh_mem, L.vpls - L.bvh_mem, f->bvh);
    if (st != ALVIS_OK) return st;
    /* one budget for all lights, shared by power (alvis_vpl_share_budget); the light count
     * parks each light's share in vpl_count until its selection overwrites it */
    if (sc->light_count > ALVIS_LIGHTS_MAX) return ALVIS_E_LIMIT;
    alvis_vpl_share_budget(sc->lights, (int)sc->light_count, p->vpl_budget, 0, NULL, f->vpl_count);
    for (l = 0, dealt = 0, used = 0, fused = 0; l < sc->light_count; l++) {
        alvis_vpl_options o;
        alvis_vpl_stats vs;
        alvis_vpl *v = f->vpls + used; /* shares sum to the budget: share <= budget - used */
        int n = 0, s, i, *first = f->subset_first + (size_t)l * (ALVIS_SUBSET_MAX + 1);
        int share = f->vpl_count[l];
        memset(&o, 0, sizeof o);
        o.budget = share > 0 ? share : 1;
        o.position_mode = p->vpl_position_mode;
        o.cluster_x = f->params.cluster_x;
        o.cluster_y = f->params.cluster_y;
        o.light_index = (int)l;
        memset(&vs, 0, sizeof vs);
        if (share <= 0 ||
            alvis_vpl_select(&sc->lights[l], &o, v, p->vpl_budget - (int)used, &n, &vs) != ALVIS_OK)
            n = 0;
        f->nonfinite_texels += vs.nonfinite_texels;
        alvis_interleave_init(p->tile_w, p->tile_h, &f->ilv[l]);
        alvis_interleave_assign(v, n, (int *)(void *)(base + L.scratch), &f->ilv[l]);
        /* the lights deal into one set of subsets: a pixel's subset follows the budget */
        alvis_vpl_deal_rotate(v, n, dealt, &f->ilv[l]);
        dealt = (dealt + n) % f->ilv[l].subset_count;
        f->vpl_count[l] = n;
        /* F of the ratio estimator reads 2 x 2 merged strata (alvis_vpl_merge) */
        f->fvpl_count[l] = alvis_vpl_merge(&sc->lights[l], v, n, (vs.base_x + 1) / 2,
                                           (vs.base_y + 1) / 2,
                                           f->fvpls + fused, p->vpl_budget - (int)fused);
        used += (size_t)n;
        fused += (size_t)f->fvpl_count[l];
        for (s = 0, i = 0; s <= ALVIS_SUBSET_MAX; s++) {
            while (i < n && v[i].subset < s) i++;
            first[s] = i;
        }
    }
    if (p->visibility == ALVIS_VISIBILITY_VOXEL) {
        alvis__voxel_state *vx = (alvis__voxel_state *)(void *)(base + L.vox);
        memset(vx, 0, sizeof *vx);
        st = alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, p->voxel_res,
                                    (uint32_t *)(void *)(base + L.words), L.word_count, &vx->grid);
        if (st != ALVIS_OK) return st;
        vx->grid.thin = p->voxel_thin != 0;
        {
            /* the voxelizer's positions: closed meshes inset (alvis_scene_inset_dirs) */
            alvis_scene moved = *sc;
            if (p->voxel_inset) {
                float *dirs = (float *)(void *)(base + L.inset_dirs);
                float *pos = (float *)(void *)(base + L.inset_pos);
                float *thick = (float *)(void *)(base + L.inset_thick);
                uint32_t insets = 0;
                st = alvis_scene_inset_dirs(sc, base + L.inset_scratch, L.inset_scratch_bytes,
                                            dirs, thick, &insets);
                if (st != ALVIS_OK) return st;
                if (insets) {
                    alvis_scene_inset_apply(sc, dirs, thick, vx->grid.cell, pos);
                    moved.positions = pos;
                }
            }
            st = alvis_voxelize_scene(&vx->grid, &moved, NULL, NULL, 0);
        }
        if (st != ALVIS_OK) return st;
        vx->eps = (float)ALVIS_VOXEL_OFFSET_CELLS_OF(vx->grid.thin) * vx->grid.cell;
        if (!p->fine_march) {
            st = alvis_voxel_hier_build(&vx->grid, ALVIS_VOXEL_HIER_LEVELS_DEFAULT,
                                        (uint32_t *)(void *)(base + L.hier), L.hier_words,
                                        &vx->hier);
            if (st != ALVIS_OK) return st;
        }
        if (p->coarse_visibility == ALVIS_COARSE_ALWAYS) {
            uint8_t *mask = (uint8_t *)(base + L.mask);
            vx->cluster_count = sc->light_count * (uint32_t)(f->params.cluster_x * f->params.cluster_y);
            vx->classes = (uint32_t *)(void *)(base + L.classes);
            st = alvis_coarse_build(&vx->grid, p->coarse_factor, (uint8_t *)(base + L.flags),
                                    L.cell_count, &vx->coarse);
            if (st != ALVIS_OK) return st;
            alvis_coarse_mask_near_occupied(&vx->coarse, mask);
            st = alvis_coarse_classify(&vx->grid, &vx->coarse, sc->lights, sc->light_count,
                                       f->params.cluster_x, f->params.cluster_y, vx->eps, mask,
                                       vx->classes, L.class_words, NULL);
            if (st != ALVIS_OK) return st;
        }
        f->voxel = vx;
    }
    return ALVIS_OK;
}

/* ---- G-buffer ---- */

static void alvis__normalize(float v[3]) {
    float l = sqrtf(alvis__dot(v, v));
    if (l > 0.0f && isfinite(l)) {
        v[0] /= l; v[1] /= l; v[2] /= l;
    } else {
        v[0] = v[1] = 0.0f; v[2] = 1.0f;
    }
}

static void alvis__shade_hit(const alvis_cpu_frame *f, const float org[3], const float dir[3],
                             const alvis_hit *h, alvis_gbuffer_texel *g) {
    const alvis_scene *sc = f->scene;
    uint32_t t = h->tri, mi = sc->tri_mesh[t];
    const uint32_t *ix = sc->indices + (size_t)t * 3;
    const alvis_material *m = &sc->materials[sc->meshes[mi].material];
    float w0 = 1.0f - h->b1 - h->b2, uv[2] = {0, 0};
    int k;
    for (k = 0; k < 3; k++) g->position[k] = org[k] + h->t * dir[k];
    g->depth = h->t;
    if (alvis_material_is_emissive(m)) {
        uint32_t l;
        g->kind = ALVIS_PIXEL_EMISSIVE;
        for (l = 0; l < sc->light_count; l++) {
            const alvis_light *L = &sc->lights[l];
            float d[3], a, b, c, ds, dt, det, s, tt;
            if (L->mesh != mi) continue;
            if (!L->two_sided && alvis__dot(dir, L->normal) >= 0.0f) break; /* back: 0 */
            for (k = 0; k < 3; k++) d[k] = g->position[k] - L->origin[k];
            a = alvis__dot(L->edge_s, L->edge_s);
            b = alvis__dot(L->edge_s, L->edge_t);
            c = alvis__dot(L->edge_t, L->edge_t);
            ds = alvis__dot(d, L->edge_s);
            dt = alvis__dot(d, L->edge_t);
            det = a * c - b * b;
            if (!(det > 0.0f)) break;
            s = (c * ds - b * dt) / det;
            tt = (a * dt - b * ds) / det;
            alvis_light_radiance(L, s, tt, g->emission);
            break;
        }
        return;
    }
    g->kind = ALVIS_PIXEL_SURFACE;
    if (sc->normals) {
        for (k = 0; k < 3; k++)
            g->normal[k] = w0 * sc->normals[(size_t)ix[0] * 3 + k] +
                           h->b1 * sc->normals[(size_t)ix[1] * 3 + k] +
                           h->b2 * sc->normals[(size_t)ix[2] * 3 + k];
    } else {
        const float *a = sc->positions + (size_t)ix[0] * 3, *b = sc->positions + (size_t)ix[1] * 3,
                    *c = sc->positions + (size_t)ix[2] * 3;
        float e1[3], e2[3];
        for (k = 0; k < 3; k++) { e1[k] = b[k] - a[k]; e2[k] = c[k] - a[k]; }
        g->normal[0] = e1[1] * e2[2] - e1[2] * e2[1];
        g->normal[1] = e1[2] * e2[0] - e1[0] * e2[2];
        g->normal[2] = e1[0] * e2[1] - e1[1] * e2[0];
    }
    alvis__normalize(g->normal);
    if (alvis__dot(g->normal, dir) > 0.0f)
        for (k = 0; k < 3; k++) g->normal[k] = -g->normal[k];
    if (sc->uvs)
        for (k = 0; k < 2; k++)
            uv[k] = w0 * sc->uvs[(size_t)ix[0] * 2 + k] + h->b1 * sc->uvs[(size_t)ix[1] * 2 + k] +
                    h->b2 * sc->uvs[(size_t)ix[2] * 2 + k];
    {
        float tex[3] = {1, 1, 1};
        if (m->base_color_image >= 0 && (uint32_t)m->base_color_image < sc->image_count)
            alvis_image_fetch(&sc->images[m->base_color_image], uv[0], uv[1], tex);
        for (k = 0; k < 3; k++) g->albedo[k] = m->base_color[k] * tex[k];
    }
}

/* ---- gather ---- */

static int alvis__visible(const alvis_cpu_frame *f, const alvis_light *L, const alvis_vpl *v,
                          const float x[3], const float n[3], const float y[3],
                          alvis_render_stats *st) {
    int k;
    if (f->params.visibility == ALVIS_VISIBILITY_EXACT) {
        const alvis_scene *sc = f->scene;
        float d[3], len, ext, o[3];
        ext = fabsf(sc->bounds_max[0] - sc->bounds_min[0]) +
              fabsf(sc->bounds_max[1] - sc->bounds_min[1]) +
              fabsf(sc->bounds_max[2] - sc->bounds_min[2]);
        for (k = 0; k < 3; k++) o[k] = x[k] + n[k] * 1e-4f * ext;
        for (k = 0; k < 3; k++) d[k] = y[k] - o[k];
        len = sqrtf(alvis__dot(d, d));
        if (!(len > 0.0f)) return 1;
        for (k = 0; k < 3; k++) d[k] /= len;
        return !alvis_bvh_occluded(f->bvh, o, d, 0.0f, len * (1.0f - 1e-5f));
    }
    if (f->params.visibility == ALVIS_VISIBILITY_VOXEL && f->voxel) {
        const alvis__voxel_state *vx = (const alvis__voxel_state *)f->voxel;
        float ny[3], a[3], b[3];
        uint32_t steps = 0;
        int vis;
        float side = L->normal[0] * (x[0] - y[0]) + L->normal[1] * (x[1] - y[1]) +
                     L->normal[2] * (x[2] - y[2]);
        for (k = 0; k < 3; k++) ny[k] = side >= 0.0f ? L->normal[k] : -L->normal[k];
        alvis_voxel_segment_endpoints(x, n, y, ny, vx->eps, a, b);
        if (f->params.coarse_visibility == ALVIS_COARSE_ALWAYS && v->cluster >= 0) {
            uint32_t cl = (uint32_t)(v->light * f->params.cluster_x * f->params.cluster_y +
                                     v->cluster);
            int c3[3];
            if (alvis_voxel_of_point(&vx->grid, a, c3)) {
                const alvis_coarse_grid *cg = &vx->coarse;
                int fc = cg->factor;
                size_t cell = ((size_t)(c3[2] / fc) * (size_t)cg->res[1] + (size_t)(c3[1] / fc)) *
                                  (size_t)cg->res[0] + (size_t)(c3[0] / fc);
                if (alvis_vis_class_get(vx->classes, cell * vx->cluster_count + cl) ==
                    ALVIS_VIS_UNOCCLUDED)
                    st->coarse_skipped++;
            }
            /* the hierarchical march (vx->hier.levels 0: the fine one), same bits */
            vis = alvis_voxel_visible_classified_hier(&vx->grid, &vx->hier, &vx->coarse,
                                                      vx->classes, vx->cluster_count, a, b,
                                                      cl, &steps);
        } else {
            vis = !alvis_voxel_segment_blocked_hier(&vx->grid, &vx->hier, a, b, &steps);
        }
        st->fine_steps += steps;
        st->marches++;
        return vis;
    }
    return 1;
}

static void alvis__unshadowed_all(const alvis_cpu_frame *f, const float x[3], const float n[3],
                                  float F[3]);

/* The subsets of tile position (i, j) (pixel, or a multires texel) at receiver (x, n): S and U
 * (see alvis_cpu_frame), each subset scaled by the subset count. */
void alvis_cpu__gather_point(const alvis_cpu_frame *f, int i, int j, const float x[3],
                             const float n[3], float E[3], float U[3], alvis_render_stats *stp) {
    const alvis_scene *sc = f->scene;
    const alvis_render_params *p = &f->params;
    alvis_render_stats st = *stp;
    uint32_t l;
    size_t vfirst;
    E[0] = E[1] = E[2] = 0.0f;
    U[0] = U[1] = U[2] = 0.0f;
            for (l = 0, vfirst = 0; l < sc->light_count; vfirst += (size_t)f->vpl_count[l], l++) {
                const alvis_light *L = &sc->lights[l];
                const alvis_interleave *ilv = &f->ilv[l];
                const alvis_vpl *v = f->vpls + vfirst; /* light l's records follow l - 1's */
                const int *first = f->subset_first + (size_t)l * (ALVIS_SUBSET_MAX + 1);
                int s = alvis_interleave_subset(ilv, i, j), q;
                float off[2] = {0.5f, 0.5f}, acc[3] = {0, 0, 0}, uacc[3] = {0, 0, 0}, scale;
                int jitter = ilv->subset_count > 1;
                if (jitter) alvis_interleave_offset(ilv, i, j, off);
                for (q = first[s]; q < first[s + 1]; q++) {
                    float c[3], yv[3];
                    int kind;
                    st.vpl_evaluations++;
                    kind = alvis_gather_vpl(L, &v[q], x, n, L->two_sided,
                                            p->near_field, p->near_k, c);
                    if (!kind || (c[0] <= 0.0f && c[1] <= 0.0f && c[2] <= 0.0f)) {
                        st.vpls_skipped++;
                        continue;
                    }
                    if (kind == 2) st.near_field++;
                    uacc[0] += c[0];
                    uacc[1] += c[1];
                    uacc[2] += c[2];
                    if (jitter)
                        alvis_light_point(L, v[q].rect[0] + off[0] * (v[q].rect[2] - v[q].rect[0]),
                                          v[q].rect[1] + off[1] * (v[q].rect[3] - v[q].rect[1]), yv);
                    else
                        memcpy(yv, v[q].position, sizeof yv);
                    if (!alvis__visible(f, L, &v[q], x, n, yv, &st)) continue;
                    acc[0] += c[0];
                    acc[1] += c[1];
                    acc[2] += c[2];
                }
                /* each subset stands for the whole light: scale by the subset count, so the
                 * filter's average over one of each subset is the all-VPL sum */
                scale = (float)ilv->subset_count;
                E[0] += acc[0] * scale;
                E[1] += acc[1] * scale;
                E[2] += acc[2] * scale;
                U[0] += uacc[0] * scale;
                U[1] += uacc[1] * scale;
                U[2] += uacc[2] * scale;
            }
    *stp = st;
}

/* Today's per-pixel gather of surface pixel (i, j): its F sample when even, S and U. */
void alvis_cpu__gather_pixel(const alvis_cpu_frame *f, int i, int j, alvis_render_stats *st) {
    const alvis_render_params *p = &f->params;
    size_t px = (size_t)j * (size_t)p->width + (size_t)i;
    const alvis_gbuffer_texel *g = &f->gbuf[px];
    if (!(i & 1) && !(j & 1) && p->ratio && p->filter && p->tile_w * p->tile_h > 1) {
        float *fs = f->f_samples +
                    ((size_t)(j / 2) * (size_t)((p->width + 1) / 2) + (size_t)(i / 2)) * 4;
        alvis__unshadowed_all(f, g->position, g->normal, fs);
        fs[3] = 1.0f;
    }
    alvis_cpu__gather_point(f, i, j, g->position, g->normal, f->irradiance + px * 3,
                            f->unshadowed + px * 3, st);
}

void alvis_cpu_gather_rows(const alvis_cpu_frame *f, int y0, int y1, alvis_render_stats *stats) {
    const alvis_scene *sc = f->scene;
    const alvis_render_params *p = &f->params;
    alvis_render_stats st;
    int i, j;
    memset(&st, 0, sizeof st);
    if (y0 < 0) y0 = 0;
    if (y1 > p->height) y1 = p->height;
    for (j = y0; j < y1; j++)
        for (i = 0; i < p->width; i++) {
            size_t px = (size_t)j * (size_t)p->width + (size_t)i;
            alvis_gbuffer_texel *g = &f->gbuf[px];
            float *E = f->irradiance + px * 3, *U = f->unshadowed + px * 3, org[3], dir[3];
            alvis_hit h;
            memset(g, 0, sizeof *g);
            E[0] = E[1] = E[2] = 0.0f;
            U[0] = U[1] = U[2] = 0.0f;
            alvis_camera_ray(&sc->camera, p->width, p->height, (float)i + 0.5f, (float)j + 0.5f,
                             org, dir);
            if (!(i & 1) && !(j & 1)) /* F sample slot of this even pixel: invalid until set */
                f->f_samples[((size_t)(j / 2) * (size_t)((p->width + 1) / 2) + (size_t)(i / 2)) * 4 + 3] = 0.0f;
            if (!alvis_bvh_intersect(f->bvh, org, dir, 0.0f, INFINITY, &h)) continue;
            alvis__shade_hit(f, org, dir, &h, g);
            if (g->kind != ALVIS_PIXEL_SURFACE) continue;
            if (p->multires > 0) continue; /* gathered by alvis_cpu_multires_rows */
            alvis_cpu__gather_pixel(f, i, j, &st);
        }
    if (stats) alvis_cpu__add_gather_stats(stats, &st);
}

void alvis_cpu__add_gather_stats(alvis_render_stats *dest, const alvis_render_stats *src) {
    dest->vpl_evaluations += src->vpl_evaluations;
    dest->vpls_skipped += src->vpls_skipped;
    dest->near_field += src->near_field;
    dest->fine_steps += src->fine_steps;
    dest->coarse_skipped += src->coarse_skipped;
    dest->marches += src->marches;
}

/* ---- filter + composite ---- */

/* F of the ratio estimator: every (2 x 2 merged) VPL of every light at x, unshadowed. */
static void alvis__unshadowed_all(const alvis_cpu_frame *f, const float x[3], const float n[3],
                                  float F[3]) {
    const alvis_scene *sc = f->scene;
    const alvis_render_params *p = &f->params;
    uint32_t l;
    int q, k;
    F[0] = F[1] = F[2] = 0.0f;
    size_t vfirst = 0;
    for (l = 0; l < sc->light_count; vfirst += (size_t)f->fvpl_count[l], l++) {
        const alvis_light *L = &sc->lights[l];
        const alvis_vpl *v = f->fvpls + vfirst;
        for (q = 0; q < f->fvpl_count[l]; q++) {
            float c[3];
            /* a merged VPL is twice the size: twice the near-field radius keeps its point term
             * as accurate as an unmerged one's (size / distance <= 1 / (2 near_k)) */
            if (!alvis_gather_vpl(L, &v[q], x, n, L->two_sided, p->near_field, 2.0f * p->near_k,
                                  c))
                continue;
            for (k = 0; k < 3; k++) F[k] += c[k];
        }
    }
}

void alvis_cpu__unshadowed_all(const alvis_cpu_frame *f, const float x[3], const float n[3],
                               float F[3]) {
    alvis__unshadowed_all(f, x, n, F);
}

/* F at pixel (i, j): computed once at the even pixels (the gather stores those samples), and
 * between them interpolated bilinearly from the samples around (2 or 4). Only where that is
 * safe: every one of those samples exists, lies on the pixel's surface (filter weight >
 * ALVIS_F_INTERP_MIN_WEIGHT, 0.9: on the plane within 0.2% of the depth, so curved and grazing
 * surfaces interpolate too) and they agree within ALVIS_F_INTERP_MAX_SPREAD (10%); otherwise
 * (edges, near the light) evaluated directly. F is smooth along a surface, so this costs about
 * a quarter of the per-pixel loop for an interpolation error (< 0.15%: a 10% spread bends by
 * at most ~1/8 of it) far below the method's (p->f_interp_strict: the 0.99 weight of before;
 * gles: unshadowed_fs, filter_fs ratio_f). */
static void alvis__ratio_f(const alvis_cpu_frame *f, int i, int j, float F[3]) {
    const alvis_render_params *p = &f->params;
    const alvis_gbuffer_texel *g = &f->gbuf[(size_t)j * (size_t)p->width + (size_t)i];
    int sw = (p->width + 1) / 2, di, dj, k;
    float acc[3] = {0, 0, 0}, ws = 0.0f, lo = INFINITY, hi = 0.0f;
    float min_w = p->f_interp_strict ? ALVIS_F_INTERP_STRICT_MIN_WEIGHT : ALVIS_F_INTERP_MIN_WEIGHT;
    float spread = p->f_interp_strict ? ALVIS_F_INTERP_STRICT_MAX_SPREAD : ALVIS_F_INTERP_MAX_SPREAD;
    int smooth, complete = 1;
    for (dj = 0; dj < 2; dj++)
        for (di = 0; di < 2; di++) {
            int qx = 2 * (i / 2) + 2 * di, qy = 2 * (j / 2) + 2 * dj;
            float bx = 1.0f - (float)abs(i - qx) * 0.5f, by = 1.0f - (float)abs(j - qy) * 0.5f;
            const float *fs;
            const alvis_gbuffer_texel *gq;
            float w;
            if (bx <= 0.0f || by <= 0.0f) continue;
            if (qx >= p->width || qy >= p->height) { complete = 0; continue; }
            fs = f->f_samples + ((size_t)(qy / 2) * (size_t)sw + (size_t)(qx / 2)) * 4;
            if (fs[3] != 1.0f) { complete = 0; continue; }
            gq = &f->gbuf[(size_t)qy * (size_t)p->width + (size_t)qx];
            w = (qx == i && qy == j) ? 1.0f
                                     : alvis_filter_weight(g->position, g->normal, g->depth,
                                                           gq->position, gq->normal,
                                                           p->filter_plane_tol,
                                                           p->filter_normal_min);
            if (!(w > min_w)) { complete = 0; continue; }
            w *= bx * by;
            for (k = 0; k < 3; k++) acc[k] += w * fs[k];
            ws += w;
            {
                float y = fs[0] + fs[1] + fs[2];
                lo = y < lo ? y : lo;
                hi = y > hi ? y : hi;
            }
        }
    /* interpolate only where F is smooth: the samples used agree within the spread (near the
     * light, or at a grazing receiver, F bends within two pixels: evaluate it there) */
    smooth = hi <= lo * spread;
    if (complete && ws > 0.0f && smooth) {
        for (k = 0; k < 3; k++) F[k] = acc[k] / ws;
        return;
    }
    alvis__unshadowed_all(f, g->position, g->normal, F);
}

void alvis_cpu__ratio_f(const alvis_cpu_frame *f, int i, int j, float F[3]) {
    alvis__ratio_f(f, i, j, F);
}

void alvis_cpu_composite_rows(const alvis_cpu_frame *f, int y0, int y1, float *rgb) {
    const alvis_render_params *p = &f->params;
    int W = p->width, H = p->height, tw = p->tile_w, th = p->tile_h, i, j, k;
    int filt = p->filter && tw * th > 1;
    if (y0 < 0) y0 = 0;
    if (y1 > H) y1 = H;
    for (j = y0; j < y1; j++)
        for (i = 0; i < W; i++) {
            size_t px = (size_t)j * (size_t)W + (size_t)i;
            const alvis_gbuffer_texel *g = &f->gbuf[px];
            float *o = rgb + px * 3, E[3];
            if (g->kind == ALVIS_PIXEL_BACKGROUND) {
                o[0] = o[1] = o[2] = 0.0f;
                continue;
            }
            if (g->kind == ALVIS_PIXEL_EMISSIVE) {
                for (k = 0; k < 3; k++) o[k] = isfinite(g->emission[k]) ? g->emission[k] : 0.0f;
                if (p->multires > 0 && p->multires_debug) o[0] = o[1] = o[2] = 0.0f;
                continue;
            }
            memcpy(E, f->irradiance + px * 3, sizeof E);
            if (p->multires > 0 && p->multires_debug) {
                o[0] = o[1] = o[2] = (float)(f->mres_level[px] + 1) / (float)(p->multires + 1);
                continue;
            }
            if (p->multires > 0 && f->mres_level[px] > 0) {
                alvis_cpu__mres_irradiance(f, i, j, E); /* core/multires.c */
            } else if (filt) {
                /* the tw x th window around the pixel, shifted inside the image so it still
                 * holds one pixel of each tile position (each subset once) */
                int i0 = i - tw / 2, j0 = j - th / 2, a, b;
                float sum[3] = {0, 0, 0}, usum[3] = {0, 0, 0}, ws = 0.0f;
                if (i0 > W - tw) i0 = W - tw;
                if (j0 > H - th) j0 = H - th;
                if (i0 < 0) i0 = 0;
                if (j0 < 0) j0 = 0;
                for (b = j0; b < j0 + th && b < H; b++)
                    for (a = i0; a < i0 + tw && a < W; a++) {
                        size_t q = (size_t)b * (size_t)W + (size_t)a;
                        const alvis_gbuffer_texel *gq = &f->gbuf[q];
                        float w;
                        if (gq->kind != ALVIS_PIXEL_SURFACE) continue;
                        w = q == px ? 1.0f
                                    : alvis_filter_weight(g->position, g->normal, g->depth,
                                                          gq->position, gq->normal,
                                                          p->filter_plane_tol,
                                                          p->filter_normal_min);
                        if (!(w > 0.0f)) continue;
                        for (k = 0; k < 3; k++) {
                            sum[k] += w * f->irradiance[q * 3 + k];
                            usum[k] += w * f->unshadowed[q * 3 + k];
                        }
                        ws += w;
                    }
                for (k = 0; k < 3; k++) E[k] = sum[k] / ws; /* ws >= 1: the pixel itself */
                if (p->ratio) {
                    /* ratio estimator: F (every VPL, unshadowed, exact per pixel) times the
                     * filtered visible fraction; a channel no subset in the window lights
                     * keeps the plain average (as gles/shaders/filter_fs.glsl) */
                    float F[3];
                    alvis__ratio_f(f, i, j, F);
                    for (k = 0; k < 3; k++)
                        if (usum[k] > 0.0f) {
                            float r = sum[k] / usum[k];
                            E[k] = F[k] * (r < 1.0f ? r : 1.0f);
                        }
                }
            }
            for (k = 0; k < 3; k++) {
                float v = g->albedo[k] / ALVIS__PI * E[k];
                o[k] = isfinite(v) ? v : 0.0f;
            }
        }
}

alvis_status alvis_cpu_render(const alvis_scene *scene, const alvis_render_params *params,
                              void *workspace, size_t size, float *rgb_dest,
                              alvis_render_stats *stats) {
    alvis_cpu_frame f;
    alvis_status st;
    uint32_t l;
    if (stats) memset(stats, 0, sizeof *stats);
    if (!rgb_dest) return ALVIS_E_ARGUMENT;
    st = alvis_cpu_prepare(scene, params, workspace, size, &f);
    if (st != ALVIS_OK) return st;
    alvis_cpu_gather_rows(&f, 0, params->height, stats);
    alvis_cpu_multires_rows(&f, 0, 0, params->height, stats);
    alvis_cpu_multires_rows(&f, 1, 0, params->height, stats);
    alvis_cpu_composite_rows(&f, 0, params->height, rgb_dest);
    if (stats) {
        for (l = 0; l < scene->light_count; l++) stats->vpl_count += f.vpl_count[l];
        stats->nonfinite_texels = f.nonfinite_texels;
    }
    return ALVIS_OK;
}
