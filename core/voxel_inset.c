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

static size_t alvis__inset_table_size(uint32_t tris) {
    size_t n = 16, need = (size_t)tris * 6 + 16;
    while (n < need) n <<= 1;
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
    uint32_t m, most = 0;
    size_t a, b;
    for (m = 0; m < scene->mesh_count; m++)
        if (scene->meshes[m].triangle_count > most) most = scene->meshes[m].triangle_count;
    a = alvis_mesh_closed_scratch_bytes(most);
    b = alvis__inset_table_size(most) * sizeof(alvis__inset_slot);
    return a > b ? a : b;
}

/* the slot of a snapped position (inserted when new); the table never fills (size > 2x the
 * corners) */
static alvis__inset_slot *alvis__inset_find(alvis__inset_slot *tab, size_t mask, const int64_t q[3]) {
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

/* one closed mesh's mitre vectors into dirs (its vertices) */
static void alvis__inset_mesh(const alvis_scene *sc, const alvis_mesh *m, float quantum, float sign,
                              alvis__inset_slot *tab, size_t size, float *dirs) {
    uint32_t t, end = m->first_triangle + m->triangle_count;
    size_t mask = size - 1;
    int pass, j, k;
    if (end > sc->triangle_count) end = sc->triangle_count;
    memset(tab, 0, size * sizeof *tab);
    for (pass = 0; pass < 3; pass++)
        for (t = m->first_triangle; t < end; t++) {
            int64_t q[3][3];
            float fn[3], ang[3];
            if (!alvis__inset_tri(sc, t, quantum, sign, q, fn, ang)) continue;
            for (j = 0; j < 3; j++) {
                alvis__inset_slot *s = alvis__inset_find(tab, mask, q[j]);
                float l = sqrtf(s->acc[0] * s->acc[0] + s->acc[1] * s->acc[1] + s->acc[2] * s->acc[2]);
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
}

alvis_status alvis_scene_inset_dirs(const alvis_scene *scene, void *scratch, size_t scratch_bytes,
                                    float *dirs, uint32_t *inset_meshes) {
    uint32_t mi, t;
    float quantum;
    if (inset_meshes) *inset_meshes = 0;
    if (!scene || !dirs || (scene->vertex_count && !scene->positions)) return ALVIS_E_ARGUMENT;
    memset(dirs, 0, (size_t)scene->vertex_count * 3 * sizeof(float));
    if (!scratch || scratch_bytes < alvis_inset_scratch_bytes(scene)) return ALVIS_E_CAPACITY;
    quantum = alvis__inset_quantum(scene);
    for (mi = 0; mi < scene->mesh_count; mi++) {
        const alvis_mesh *m = &scene->meshes[mi];
        uint32_t end = m->first_triangle + m->triangle_count;
        double vol = 0.0, ext = 0.0;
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
        }
        for (k = 0; k < 3; k++) ext = fmax(ext, (double)scene->bounds_max[k] - scene->bounds_min[k]);
        /* vol is 6x the signed volume; a closed mesh that encloses nothing (a double-sided
         * sheet) has no inside to move into */
        if (!(fabs(vol) > 6e-12 * ext * ext * ext)) continue;
        alvis__inset_mesh(scene, m, quantum, vol > 0.0 ? 1.0f : -1.0f, (alvis__inset_slot *)scratch,
                          alvis__inset_table_size(m->triangle_count), dirs);
        if (inset_meshes) (*inset_meshes)++;
    }
    return ALVIS_OK;
}

void alvis_inset_apply(const float *positions, const float *dirs, size_t count, float depth,
                       float *dest) {
    size_t i;
    for (i = 0; i < count; i++) dest[i] = positions[i] - depth * dirs[i];
}
