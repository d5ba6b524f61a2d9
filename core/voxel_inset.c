/* alvis core: closed meshes voxelized half a cell inside their surface (issue 15 item 2,
 * "occluders no fatter than they are"). See alvis_voxel.h and doc/design-notes.md "Inset
 * voxels". */
#include <math.h>
#include <string.h>

#include "alvis_voxel.h"

typedef struct alvis__inset_slot {
    int64_t q[3];  /* snapped position */
    int used;
    float acc[3];  /* angle-weighted sum of the outward unit face normals */
    float minc;    /* smallest cosine between the mean normal and a face's */
} alvis__inset_slot;

/* slots for a mesh: twice its distinct positions (at most its vertices, or its corners),
 * so a probe always ends; alvis__inset_find refuses past half full */
static size_t alvis__inset_table_size(const alvis_mesh *m) {
    size_t corners = (size_t)m->triangle_count * 3, n = 16;
    size_t most = m->vertex_count > 0 && m->vertex_count < corners ? m->vertex_count : corners;
    while (n < 2 * most + 16) n <<= 1;
    return n;
}

static int alvis__inset_emissive(const alvis_scene *sc, const alvis_mesh *m) {
    return m->material >= 0 && (uint32_t)m->material < sc->material_count &&
           alvis_material_is_emissive(&sc->materials[m->material]);
}

static float alvis__inset_quantum(const alvis_scene *sc) {
    float e = 0.0f;
    int k;
    for (k = 0; k < 3; k++) e = fmaxf(e, sc->bounds_max[k] - sc->bounds_min[k]);
    return isfinite(e) && e > 0.0f ? e * 1e-6f : 1e-6f;
}

size_t alvis_inset_scratch_bytes(const alvis_scene *scene) {
    uint32_t m;
    size_t most = 0;
    for (m = 0; m < scene->mesh_count; m++) {
        size_t a = alvis_mesh_closed_scratch_bytes(scene->meshes[m].triangle_count);
        size_t b = alvis__inset_table_size(&scene->meshes[m]) * sizeof(alvis__inset_slot);
        if (a > most) most = a;
        if (b > most) most = b;
    }
    return most;
}

/* the slot of a snapped position (inserted when new); NULL when the table is half full (a
 * mesh whose triangles reach vertices outside its own range: it is then not moved) */
static alvis__inset_slot *alvis__inset_find(alvis__inset_slot *tab, size_t mask, size_t *used,
                                            const int64_t q[3]) {
    uint64_t h = 0x51ed27ull;
    size_t i;
    int k;
    for (k = 0; k < 3; k++) {
        h ^= (uint64_t)q[k] + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
        h *= 0xbf58476d1ce4e5b9ull;
        h ^= h >> 29;
    }
    for (i = (size_t)h & mask;; i = (i + 1) & mask) {
        if (!tab[i].used) {
            if (2 * (*used + 1) > mask + 1) return NULL;
            (*used)++;
            memset(&tab[i], 0, sizeof tab[i]);
            memcpy(tab[i].q, q, sizeof tab[i].q);
            tab[i].used = 1;
            tab[i].minc = 1.0f;
            return &tab[i];
        }
        if (!memcmp(tab[i].q, q, sizeof tab[i].q)) return &tab[i];
    }
}

/* corner positions snapped, the unit face normal (sign applied) and the corner angles;
 * 0 for a triangle that adds nothing (bad index, collapsed) */
static int alvis__inset_tri(const alvis_scene *sc, uint32_t t, float quantum, float sign,
                            int64_t q[3][3], float fn[3], float ang[3]) {
    const float *p[3];
    float e1[3], e2[3], len;
    int j, k;
    for (j = 0; j < 3; j++) {
        uint32_t vi = sc->indices[(size_t)t * 3 + (size_t)j];
        if (vi >= sc->vertex_count) return 0;
        p[j] = sc->positions + (size_t)vi * 3;
        for (k = 0; k < 3; k++) q[j][k] = (int64_t)floor((double)p[j][k] / (double)quantum + 0.5);
    }
    for (k = 0; k < 3; k++) {
        e1[k] = p[1][k] - p[0][k];
        e2[k] = p[2][k] - p[0][k];
    }
    fn[0] = e1[1] * e2[2] - e1[2] * e2[1];
    fn[1] = e1[2] * e2[0] - e1[0] * e2[2];
    fn[2] = e1[0] * e2[1] - e1[1] * e2[0];
    len = sqrtf(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2]);
    if (!(len > 0.0f) || !isfinite(len)) return 0;
    for (k = 0; k < 3; k++) fn[k] *= sign / len;
    for (j = 0; j < 3; j++) {
        const float *a = p[j], *b = p[(j + 1) % 3], *c = p[(j + 2) % 3];
        float u[3], w[3], lu, lw, d;
        for (k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            w[k] = c[k] - a[k];
        }
        lu = sqrtf(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        lw = sqrtf(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        d = lu > 0.0f && lw > 0.0f ? (u[0] * w[0] + u[1] * w[1] + u[2] * w[2]) / (lu * lw) : 1.0f;
        ang[j] = acosf(fmaxf(-1.0f, fminf(1.0f, d)));
    }
    return 1;
}

/* one closed mesh's mitre vectors into dirs (its vertices); 0 when its table overflowed,
 * which only pass 0 can do, before any direction is written */
static int alvis__inset_mesh(const alvis_scene *sc, const alvis_mesh *m, float quantum, float sign,
                             alvis__inset_slot *tab, size_t size, float *dirs) {
    uint32_t t, end = m->first_triangle + m->triangle_count;
    size_t mask = size - 1, used = 0;
    int pass, j, k;
    if (end > sc->triangle_count) end = sc->triangle_count;
    memset(tab, 0, size * sizeof *tab);
    for (pass = 0; pass < 3; pass++)
        for (t = m->first_triangle; t < end; t++) {
            int64_t q[3][3];
            float fn[3], ang[3];
            if (!alvis__inset_tri(sc, t, quantum, sign, q, fn, ang)) continue;
            for (j = 0; j < 3; j++) {
                alvis__inset_slot *s = alvis__inset_find(tab, mask, &used, q[j]);
                float l;
                if (!s) return 0;
                l = sqrtf(s->acc[0] * s->acc[0] + s->acc[1] * s->acc[1] + s->acc[2] * s->acc[2]);
                float *d = dirs + (size_t)sc->indices[(size_t)t * 3 + (size_t)j] * 3;
                if (pass == 0) {
                    for (k = 0; k < 3; k++) s->acc[k] += ang[j] * fn[k];
                } else if (pass == 1) {
                    float c = l > 0.0f ? (s->acc[0] * fn[0] + s->acc[1] * fn[1] + s->acc[2] * fn[2]) / l : 1.0f;
                    if (c < s->minc) s->minc = c;
                } else if (l > 0.0f && isfinite(l)) {
                    /* each incident face plane moves by depth where the faces allow it */
                    float scale = s->minc > 1.0f / ALVIS_VOXEL_INSET_MITRE_MAX
                                      ? 1.0f / s->minc : ALVIS_VOXEL_INSET_MITRE_MAX;
                    for (k = 0; k < 3; k++) d[k] = scale * s->acc[k] / l;
                }
            }
        }
    return 1;
}

alvis_status alvis_scene_inset_dirs(const alvis_scene *scene, void *scratch, size_t scratch_bytes,
                                    float *dirs, float *thickness, uint32_t *inset_meshes) {
    uint32_t mi, t;
    float quantum;
    if (inset_meshes) *inset_meshes = 0;
    if (!scene || !dirs || (scene->vertex_count && !scene->positions)) return ALVIS_E_ARGUMENT;
    memset(dirs, 0, (size_t)scene->vertex_count * 3 * sizeof(float));
    if (thickness) memset(thickness, 0, (size_t)scene->mesh_count * sizeof(float));
    if (!scratch || scratch_bytes < alvis_inset_scratch_bytes(scene)) return ALVIS_E_CAPACITY;
    quantum = alvis__inset_quantum(scene);
    for (mi = 0; mi < scene->mesh_count; mi++) {
        const alvis_mesh *m = &scene->meshes[mi];
        uint32_t end = m->first_triangle + m->triangle_count;
        double vol = 0.0, ext = 0.0, area = 0.0;
        int closed = 0, k;
        if (alvis__inset_emissive(scene, m) || m->triangle_count == 0) continue;
        if (alvis_mesh_is_closed(scene, mi, quantum, scratch, scratch_bytes, &closed) != ALVIS_OK ||
            !closed)
            continue;
        if (end > scene->triangle_count) end = scene->triangle_count;
        for (t = m->first_triangle; t < end; t++) {
            const float *p[3];
            for (k = 0; k < 3; k++) p[k] = scene->positions + (size_t)scene->indices[(size_t)t * 3 + (size_t)k] * 3;
            vol += (double)p[0][0] * ((double)p[1][1] * p[2][2] - (double)p[1][2] * p[2][1]) -
                   (double)p[0][1] * ((double)p[1][0] * p[2][2] - (double)p[1][2] * p[2][0]) +
                   (double)p[0][2] * ((double)p[1][0] * p[2][1] - (double)p[1][1] * p[2][0]);
            {
                double e1[3], e2[3], c[3];
                for (k = 0; k < 3; k++) {
                    e1[k] = (double)p[1][k] - p[0][k];
                    e2[k] = (double)p[2][k] - p[0][k];
                }
                c[0] = e1[1] * e2[2] - e1[2] * e2[1];
                c[1] = e1[2] * e2[0] - e1[0] * e2[2];
                c[2] = e1[0] * e2[1] - e1[1] * e2[0];
                area += 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
            }
        }
        for (k = 0; k < 3; k++) ext = fmax(ext, (double)scene->bounds_max[k] - scene->bounds_min[k]);
        /* vol is 6x the signed volume; a closed mesh that encloses nothing (a double-sided
         * sheet) has no inside to move into */
        if (!(fabs(vol) > 6e-12 * ext * ext * ext)) continue;
        if (!alvis__inset_mesh(scene, m, quantum, vol > 0.0 ? 1.0f : -1.0f,
                               (alvis__inset_slot *)scratch, alvis__inset_table_size(m), dirs))
            continue;
        /* mean thickness 2 V / S (a slab: its thickness; a cube: a third of its side) */
        if (thickness) thickness[mi] = (float)(fabs(vol) / 6.0 * 2.0 / area);
        if (inset_meshes) (*inset_meshes)++;
    }
    return ALVIS_OK;
}

float alvis_inset_depth(float thickness, float cell) {
    float f = (thickness / cell - ALVIS_VOXEL_INSET_THIN_CELLS) /
              (ALVIS_VOXEL_INSET_FULL_CELLS - ALVIS_VOXEL_INSET_THIN_CELLS);
    if (!(f > 0.0f)) return 0.0f;
    if (f > 1.0f) f = 1.0f;
    return ALVIS_VOXEL_INSET_CELLS * cell * f;
}

void alvis_scene_inset_apply(const alvis_scene *scene, const float *dirs, const float *thickness,
                             float cell, float *dest) {
    uint32_t mi, t;
    int j, k;
    memcpy(dest, scene->positions, (size_t)scene->vertex_count * 3 * sizeof(float));
    for (mi = 0; mi < scene->mesh_count; mi++) {
        const alvis_mesh *m = &scene->meshes[mi];
        uint32_t end = m->first_triangle + m->triangle_count;
        float depth = alvis_inset_depth(thickness[mi], cell);
        if (!(depth > 0.0f)) continue;
        if (end > scene->triangle_count) end = scene->triangle_count;
        /* through the triangles' corners: every vertex the voxelizer reads, however the mesh
         * ranges its vertices (the same value each time a vertex comes again) */
        for (t = m->first_triangle; t < end; t++)
            for (j = 0; j < 3; j++) {
                size_t v = (size_t)scene->indices[(size_t)t * 3 + (size_t)j];
                if (v >= scene->vertex_count) continue;
                for (k = 0; k < 3; k++)
                    dest[v * 3 + (size_t)k] = scene->positions[v * 3 + (size_t)k] - depth * dirs[v * 3 + (size_t)k];
            }
    }
}

