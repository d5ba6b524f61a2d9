/* alvis core: median-split BVH over the scene's triangles (see alvis_bvh.h). */
#include "alvis_bvh.h"

#include <math.h>
#include <string.h>

size_t alvis_bvh_size(uint32_t tri_count) {
    size_t nodes = tri_count ? 2 * (size_t)tri_count : 1;
    return nodes * sizeof(alvis_bvh_node) + (size_t)tri_count * sizeof(uint32_t) +
           (size_t)tri_count * 3 * sizeof(float) + 16;
}

static const float *alvis__v(const alvis_scene *s, uint32_t t, int k) {
    return s->positions + (size_t)s->indices[(size_t)t * 3 + k] * 3;
}

static void alvis__bounds(const alvis_bvh *b, uint32_t first, uint32_t count, alvis_bvh_node *n) {
    uint32_t i;
    int k, c;
    for (c = 0; c < 3; c++) {
        n->lo[c] = INFINITY;
        n->hi[c] = -INFINITY;
    }
    for (i = first; i < first + count; i++)
        for (k = 0; k < 3; k++) {
            const float *p = alvis__v(b->scene, b->tris[i], k);
            for (c = 0; c < 3; c++) {
                if (p[c] < n->lo[c]) n->lo[c] = p[c];
                if (p[c] > n->hi[c]) n->hi[c] = p[c];
            }
        }
}

/* quickselect (Lomuto) on tris[lo, hi) by centroid axis so element mid is in place */
static void alvis__select(uint32_t *tris, const float *cen, int axis, uint32_t lo, uint32_t hi,
                          uint32_t mid) {
    while (hi > lo + 1) {
        uint32_t pi = lo + (hi - lo) / 2, store = lo, i, t;
        float pv;
        t = tris[pi]; tris[pi] = tris[hi - 1]; tris[hi - 1] = t;
        pv = cen[(size_t)tris[hi - 1] * 3 + axis];
        for (i = lo; i + 1 < hi; i++)
            if (cen[(size_t)tris[i] * 3 + axis] < pv) {
                t = tris[i]; tris[i] = tris[store]; tris[store] = t;
                store++;
            }
        t = tris[store]; tris[store] = tris[hi - 1]; tris[hi - 1] = t;
        if (mid == store) return;
        if (mid < store) hi = store;
        else lo = store + 1;
    }
}

alvis_status alvis_bvh_build(const alvis_scene *scene, void *mem, size_t size, alvis_bvh *dest) {
    uint32_t T, i;
    float *cen;
    struct { uint32_t node, first, count; } stack[ALVIS_BVH_STACK];
    int sp = 0;
    char *p = (char *)mem;
    if (!scene || !mem || !dest) return ALVIS_E_ARGUMENT;
    T = scene->triangle_count;
    if (size < alvis_bvh_size(T)) return ALVIS_E_CAPACITY;
    memset(dest, 0, sizeof *dest);
    dest->scene = scene;
    dest->nodes = (alvis_bvh_node *)(void *)p;
    p += (T ? 2 * (size_t)T : 1) * sizeof(alvis_bvh_node);
    dest->tris = (uint32_t *)(void *)p;
    p += (size_t)T * sizeof(uint32_t);
    cen = (float *)(void *)p;
    dest->tri_count = T;
    if (T == 0) return ALVIS_OK;
    for (i = 0; i < T; i++) {
        int c;
        dest->tris[i] = i;
        for (c = 0; c < 3; c++)
            cen[(size_t)i * 3 + c] = (alvis__v(scene, i, 0)[c] + alvis__v(scene, i, 1)[c] +
                                      alvis__v(scene, i, 2)[c]) / 3.0f;
    }
    dest->node_count = 1;
    stack[sp].node = 0; stack[sp].first = 0; stack[sp].count = T; sp++;
    while (sp > 0) {
        uint32_t nd, first, count, half;
        alvis_bvh_node *n;
        float clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
        int axis = 0, c;
        sp--;
        nd = stack[sp].node; first = stack[sp].first; count = stack[sp].count;
        n = &dest->nodes[nd];
        alvis__bounds(dest, first, count, n);
        if (count <= ALVIS_BVH_LEAF_MAX || sp + 2 > ALVIS_BVH_STACK) {
            n->first = first;
            n->count = count;
            continue;
        }
        for (i = first; i < first + count; i++)
            for (c = 0; c < 3; c++) {
                float v = cen[(size_t)dest->tris[i] * 3 + c];
                if (v < clo[c]) clo[c] = v;
                if (v > chi[c]) chi[c] = v;
            }
        for (c = 1; c < 3; c++)
            if (chi[c] - clo[c] > chi[axis] - clo[axis]) axis = c;
        half = count / 2;
        alvis__select(dest->tris, cen, axis, first, first + count, first + half);
        n->first = dest->node_count;
        n->count = 0;
        dest->node_count += 2;
        stack[sp].node = n->first; stack[sp].first = first; stack[sp].count = half; sp++;
        stack[sp].node = n->first + 1; stack[sp].first = first + half; stack[sp].count = count - half; sp++;
    }
    return ALVIS_OK;
}

static int alvis__box(const alvis_bvh_node *n, const float org[3], const float inv[3], float tmin,
                      float tmax) {
    int c;
    for (c = 0; c < 3; c++) {
        float t0 = (n->lo[c] - org[c]) * inv[c], t1 = (n->hi[c] - org[c]) * inv[c];
        if (t0 > t1) { float t = t0; t0 = t1; t1 = t; }
        if (t0 > tmin) tmin = t0;
        if (t1 < tmax) tmax = t1;
        if (!(tmin <= tmax)) return 0; /* NaN (0 * inf) also rejects... */
    }
    return 1;
}

/* Moller-Trumbore, double-sided. */
static int alvis__tri(const alvis_scene *s, uint32_t t, const float o[3], const float d[3],
                      float *tt, float *b1, float *b2) {
    const float *a = alvis__v(s, t, 0), *b = alvis__v(s, t, 1), *c = alvis__v(s, t, 2);
    float e1[3], e2[3], pv[3], tv[3], qv[3], det, inv, u, v;
    int k;
    for (k = 0; k < 3; k++) { e1[k] = b[k] - a[k]; e2[k] = c[k] - a[k]; tv[k] = o[k] - a[k]; }
    pv[0] = d[1] * e2[2] - d[2] * e2[1];
    pv[1] = d[2] * e2[0] - d[0] * e2[2];
    pv[2] = d[0] * e2[1] - d[1] * e2[0];
    det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
    if (!(fabsf(det) > 1e-20f)) return 0;
    inv = 1.0f / det;
    u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) * inv;
    if (!(u >= 0.0f && u <= 1.0f)) return 0;
    qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
    qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
    qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
    v = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) * inv;
    if (!(v >= 0.0f && u + v <= 1.0f)) return 0;
    *tt = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) * inv;
    *b1 = u;
    *b2 = v;
    return 1;
}

static int alvis__trace(const alvis_bvh *bvh, const float org[3], const float dir[3], float tmin,
                        float tmax, int any, alvis_hit *dest) {
    uint32_t stack[ALVIS_BVH_STACK];
    int sp = 0, hit = 0, c;
    float inv[3];
    const alvis_scene *s = bvh->scene;
    if (!bvh->tri_count) return 0;
    for (c = 0; c < 3; c++) {
        if (!isfinite(org[c]) || !isfinite(dir[c])) return 0;
        inv[c] = dir[c] != 0.0f ? 1.0f / dir[c] : (dir[c] >= 0 ? 1e30f : -1e30f);
    }
    stack[sp++] = 0;
    while (sp > 0) {
        const alvis_bvh_node *n = &bvh->nodes[stack[--sp]];
        if (!alvis__box(n, org, inv, tmin, tmax)) continue;
        if (n->count) {
            uint32_t i;
            for (i = n->first; i < n->first + n->count; i++) {
                uint32_t t = bvh->tris[i];
                float tt, b1, b2;
                if (!alvis__tri(s, t, org, dir, &tt, &b1, &b2)) continue;
                if (!(tt > tmin && tt < tmax)) continue;
                if (any) {
                    const alvis_material *m = &s->materials[s->meshes[s->tri_mesh[t]].material];
                    if (alvis_material_is_emissive(m)) continue;
                    return 1;
                }
                tmax = tt;
                hit = 1;
                dest->t = tt;
                dest->b1 = b1;
                dest->b2 = b2;
                dest->tri = t;
            }
        } else if (sp + 2 <= ALVIS_BVH_STACK) {
            stack[sp++] = n->first;
            stack[sp++] = n->first + 1;
        }
    }
    return hit;
}

int alvis_bvh_intersect(const alvis_bvh *bvh, const float org[3], const float dir[3],
                        float tmin, float tmax, alvis_hit *dest) {
    if (!bvh || !dest) return 0;
    return alvis__trace(bvh, org, dir, tmin, tmax, 0, dest);
}

int alvis_bvh_occluded(const alvis_bvh *bvh, const float org[3], const float dir[3], float tmin,
                       float tmax) {
    alvis_hit h;
    if (!bvh) return 0;
    return alvis__trace(bvh, org, dir, tmin, tmax, 1, &h);
}
