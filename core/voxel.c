/* alvis core: fine bitmask voxel grid, CPU voxelizer (conservative surface + parity solid
 * fill), closed-mesh check and the fine 3D DDA march. See alvis_voxel.h. */
#include "alvis_voxel.h"

#include <math.h>
#include <string.h>

/* ---------------------------------------------------------------- grid */

size_t alvis_voxel_word_count(const int res[3]) {
    if (res[0] <= 0 || res[1] <= 0 || res[2] <= 0) return 0;
    return (size_t)res[0] * (size_t)res[1] * (size_t)((res[2] + 31) / 32);
}

alvis_status alvis_voxel_grid_setup(const float bmin[3], const float bmax[3], int resolution,
                                    uint32_t *words, size_t word_capacity,
                                    alvis_voxel_grid *dest) {
    double ext[3], e = 0.0, cell;
    int k;
    memset(dest, 0, sizeof *dest);
    for (k = 0; k < 3; k++)
        if (!isfinite(bmin[k]) || !isfinite(bmax[k])) return ALVIS_E_NON_FINITE;
    if (resolution < ALVIS_VOXEL_RES_MIN || resolution > ALVIS_VOXEL_RES_MAX)
        return ALVIS_E_ARGUMENT;
    for (k = 0; k < 3; k++) {
        if (bmin[k] > bmax[k]) return ALVIS_E_ARGUMENT;
        ext[k] = (double)bmax[k] - (double)bmin[k];
        if (ext[k] > e) e = ext[k];
    }
    if (!(e > 0.0)) return ALVIS_E_DEGENERATE;
    cell = e / (double)(resolution - 2 * ALVIS_VOXEL_PAD_CELLS);
    for (k = 0; k < 3; k++) {
        int n = (int)ceil(ext[k] / cell);
        if (n < 1) n = 1;
        if (n > resolution - 2 * ALVIS_VOXEL_PAD_CELLS) /* rounding on the longest axis */
            n = resolution - 2 * ALVIS_VOXEL_PAD_CELLS;
        dest->res[k] = n + 2 * ALVIS_VOXEL_PAD_CELLS;
    }
    dest->res[2] = (dest->res[2] + ALVIS_VOXEL_WORD_BITS - 1) / ALVIS_VOXEL_WORD_BITS * ALVIS_VOXEL_WORD_BITS;
    for (k = 0; k < 3; k++)
        dest->origin[k] = (float)(((double)bmin[k] + (double)bmax[k]) * 0.5 -
                                  (double)dest->res[k] * cell * 0.5);
    dest->cell = (float)cell;
    dest->inv_cell = 1.0f / dest->cell;
    dest->word_count = alvis_voxel_word_count(dest->res);
    if (!words || word_capacity < dest->word_count) return ALVIS_E_CAPACITY;
    dest->words = words;
    dest->word_capacity = word_capacity;
    return ALVIS_OK;
}

void alvis_voxel_clear(alvis_voxel_grid *g) {
    if (g->words && g->word_count) memset(g->words, 0, g->word_count * sizeof(uint32_t));
}

static int alvis__inside(const alvis_voxel_grid *g, int x, int y, int z) {
    return x >= 0 && y >= 0 && z >= 0 && x < g->res[0] && y < g->res[1] && z < g->res[2];
}

static size_t alvis__word(const alvis_voxel_grid *g, int x, int y, int z) {
    return ((size_t)(z >> 5) * (size_t)g->res[1] + (size_t)y) * (size_t)g->res[0] + (size_t)x;
}

int alvis_voxel_get(const alvis_voxel_grid *g, int x, int y, int z) {
    if (!g->words || !alvis__inside(g, x, y, z)) return 0;
    return (int)((g->words[alvis__word(g, x, y, z)] >> ALVIS_VOXEL_BIT_INDEX(z)) & 1u);
}

void alvis_voxel_set(alvis_voxel_grid *g, int x, int y, int z) {
    if (!g->words || !alvis__inside(g, x, y, z)) return;
    g->words[alvis__word(g, x, y, z)] |= 1u << ALVIS_VOXEL_BIT_INDEX(z);
}

/* floor of a float as int, clamped far outside any grid so the conversion is defined */
static int alvis__ifloor(float u) {
    float f = floorf(u);
    if (f < -1.0e6f) return -1000000;
    if (f > 1.0e6f) return 1000000;
    return (int)f;
}

int alvis_voxel_of_point(const alvis_voxel_grid *g, const float p[3], int dest[3]) {
    int k;
    for (k = 0; k < 3; k++)
        if (!isfinite(p[k])) {
            dest[0] = dest[1] = dest[2] = -1;
            return 0;
        }
    for (k = 0; k < 3; k++) dest[k] = alvis__ifloor((p[k] - g->origin[k]) * g->inv_cell);
    return alvis__inside(g, dest[0], dest[1], dest[2]);
}

/* ---------------------------------------------------------------- triangle / box */

static int alvis__finite3(const float *v) {
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

int alvis_tri_box_overlap(const float center[3], const float half[3], float slack,
                          const float v0[3], const float v1[3], const float v2[3]) {
    return alvis_tri_cell_overlap(center, half, slack, 0, v0, v1, v2);
}

/* support of the box (thin 0: sum h_k |a_k|) or of its inner diamond (thin 1: max h_k |a_k|) */
static float alvis__support(const float h[3], const float a[3], int thin) {
    float s0 = h[0] * fabsf(a[0]), s1 = h[1] * fabsf(a[1]), s2 = h[2] * fabsf(a[2]);
    if (thin) return fmaxf(s0, fmaxf(s1, s2));
    return s0 + s1 + s2;
}

int alvis_tri_cell_overlap(const float center[3], const float half[3], float slack, int thin,
                           const float v0[3], const float v1[3], const float v2[3]) {
    float v[3][3], e[3][3], h[3], nrm[3], vmin[3], vmax[3];
    int i, j, k;
    if (!alvis__finite3(center) || !alvis__finite3(half) || !isfinite(slack) ||
        !alvis__finite3(v0) || !alvis__finite3(v1) || !alvis__finite3(v2))
        return 0;
    for (k = 0; k < 3; k++) {
        h[k] = half[k] + slack;
        v[0][k] = v0[k] - center[k];
        v[1][k] = v1[k] - center[k];
        v[2][k] = v2[k] - center[k];
    }
    /* box face normals: the triangle's bounding box against the box */
    for (k = 0; k < 3; k++) {
        float lo = fminf(v[0][k], fminf(v[1][k], v[2][k]));
        float hi = fmaxf(v[0][k], fmaxf(v[1][k], v[2][k]));
        if (lo > h[k] || hi < -h[k]) return 0;
    }
    for (k = 0; k < 3; k++) {
        e[0][k] = v[1][k] - v[0][k];
        e[1][k] = v[2][k] - v[1][k];
        e[2][k] = v[0][k] - v[2][k];
    }
    /* nine edge x axis cross products */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            float ax[3] = {0, 0, 0}, p0, p1, p2, lo, hi, r;
            int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
            /* unit axis j cross edge i */
            ax[j1] = -e[i][j2];
            ax[j2] = e[i][j1];
            p0 = ax[0] * v[0][0] + ax[1] * v[0][1] + ax[2] * v[0][2];
            p1 = ax[0] * v[1][0] + ax[1] * v[1][1] + ax[2] * v[1][2];
            p2 = ax[0] * v[2][0] + ax[1] * v[2][1] + ax[2] * v[2][2];
            lo = fminf(p0, fminf(p1, p2));
            hi = fmaxf(p0, fmaxf(p1, p2));
            r = alvis__support(h, ax, thin);
            if (lo > r || hi < -r) return 0;
        }
    /* triangle plane */
    nrm[0] = e[0][1] * e[1][2] - e[0][2] * e[1][1];
    nrm[1] = e[0][2] * e[1][0] - e[0][0] * e[1][2];
    nrm[2] = e[0][0] * e[1][1] - e[0][1] * e[1][0];
    if (thin) {
        /* the plane against the diamond: |n . (centre - v0)| <= max_k h_k |n_k| */
        float s = nrm[0] * v[0][0] + nrm[1] * v[0][1] + nrm[2] * v[0][2];
        float r = alvis__support(h, nrm, thin);
        return !(s > r || s < -r);
    }
    for (k = 0; k < 3; k++) {
        if (nrm[k] > 0.0f) {
            vmin[k] = -h[k] - v[0][k];
            vmax[k] = h[k] - v[0][k];
        } else {
            vmin[k] = h[k] - v[0][k];
            vmax[k] = -h[k] - v[0][k];
        }
    }
    if (nrm[0] * vmin[0] + nrm[1] * vmin[1] + nrm[2] * vmin[2] > 0.0f) return 0;
    if (nrm[0] * vmax[0] + nrm[1] * vmax[1] + nrm[2] * vmax[2] < 0.0f) return 0;
    return 1;
}

/* ---------------------------------------------------------------- voxelizer */


static int alvis__tri_occludes(const alvis_scene *sc, uint32_t t) {
    uint32_t m;
    if (!sc->tri_mesh) return 1;
    m = sc->tri_mesh[t];
    if (m >= sc->mesh_count) return 1;
    if (sc->meshes[m].material >= 0 && (uint32_t)sc->meshes[m].material < sc->material_count &&
        alvis_material_is_emissive(&sc->materials[sc->meshes[m].material]))
        return 0;
    return 1;
}

/* triangle t's vertices in voxel units; 0 if an index is bad or a vertex is not finite */
static int alvis__tri_voxel_units(const alvis_voxel_grid *g, const alvis_scene *sc, uint32_t t,
                                  float u[3][3]) {
    int i, k;
    for (i = 0; i < 3; i++) {
        uint32_t vi = sc->indices[(size_t)t * 3 + (size_t)i];
        const float *p;
        if (vi >= sc->vertex_count) return 0;
        p = sc->positions + (size_t)vi * 3;
        if (!alvis__finite3(p)) return 0;
        for (k = 0; k < 3; k++) u[i][k] = (p[k] - g->origin[k]) * g->inv_cell;
    }
    return 1;
}

static int alvis__clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

static void alvis__voxelize_one(alvis_voxel_grid *g, float u[3][3]) {
    float e0[3], e1[3], n[3], d, lo[3], hi[3], nsum;
    int b0[3], b1[3], x, y, z, k;
    static const float half[3] = {0.5f, 0.5f, 0.5f};
    for (k = 0; k < 3; k++) {
        e0[k] = u[1][k] - u[0][k];
        e1[k] = u[2][k] - u[0][k];
    }
    n[0] = e0[1] * e1[2] - e0[2] * e1[1];
    n[1] = e0[2] * e1[0] - e0[0] * e1[2];
    n[2] = e0[0] * e1[1] - e0[1] * e1[0];
    if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f) return; /* zero area */
    d = n[0] * u[0][0] + n[1] * u[0][1] + n[2] * u[0][2];
    nsum = fabsf(n[0]) + fabsf(n[1]) + fabsf(n[2]);
    for (k = 0; k < 3; k++) {
        lo[k] = fminf(u[0][k], fminf(u[1][k], u[2][k]));
        hi[k] = fmaxf(u[0][k], fmaxf(u[1][k], u[2][k]));
        b0[k] = alvis__ifloor(lo[k] - ALVIS_VOXEL_SLACK);
        b1[k] = alvis__ifloor(hi[k] + ALVIS_VOXEL_SLACK);
        if (b1[k] < 0 || b0[k] >= g->res[k]) return;
        b0[k] = alvis__clampi(b0[k], 0, g->res[k] - 1);
        b1[k] = alvis__clampi(b1[k], 0, g->res[k] - 1);
    }
    for (y = b0[1]; y <= b1[1]; y++)
        for (x = b0[0]; x <= b1[0]; x++) {
            int z0 = b0[2], z1 = b1[2];
            if (fabsf(n[2]) > 1e-3f * nsum) {
                /* the plane's z range over the column square bounds the voxels to test */
                float X0 = (float)x, X1 = (float)(x + 1), Y0 = (float)y, Y1 = (float)(y + 1);
                float za = (d - n[0] * X0 - n[1] * Y0) / n[2];
                float zb = (d - n[0] * X1 - n[1] * Y0) / n[2];
                float zc = (d - n[0] * X0 - n[1] * Y1) / n[2];
                float zd = (d - n[0] * X1 - n[1] * Y1) / n[2];
                float zlo = fminf(fminf(za, zb), fminf(zc, zd)) - 0.01f;
                float zhi = fmaxf(fmaxf(za, zb), fmaxf(zc, zd)) + 0.01f;
                int c0 = alvis__ifloor(zlo), c1 = alvis__ifloor(zhi);
                if (c0 > z0) z0 = c0;
                if (c1 < z1) z1 = c1;
            }
            for (z = z0; z <= z1; z++) {
                float c[3];
                c[0] = (float)x + 0.5f;
                c[1] = (float)y + 0.5f;
                c[2] = (float)z + 0.5f;
                if (alvis_tri_cell_overlap(c, half, ALVIS_VOXEL_SLACK, g->thin, u[0], u[1], u[2]))
                    g->words[alvis__word(g, x, y, z)] |= 1u << ALVIS_VOXEL_BIT_INDEX(z);
            }
        }
}

alvis_status alvis_voxelize_triangles(alvis_voxel_grid *g, const alvis_scene *scene,
                                      uint32_t first, uint32_t count) {
    uint32_t t, end;
    if (!g->words || g->res[0] <= 0) return ALVIS_E_ARGUMENT;
    if (first >= scene->triangle_count) return ALVIS_OK;
    end = scene->triangle_count - first < count ? scene->triangle_count : first + count;
    for (t = first; t < end; t++) {
        float u[3][3];
        if (!alvis__tri_occludes(scene, t)) continue;
        if (!alvis__tri_voxel_units(g, scene, t, u)) continue;
        alvis__voxelize_one(g, u);
    }
    return ALVIS_OK;
}

/* ---- solid fill: parity along +z per column ---- */

/* Edge function of p against the edge from P to Q, evaluated with the lexicographically
 * smaller end first so the two triangles sharing an edge get exactly negated values. */
static double alvis__edge_fn(const double P[2], const double Q[2], double px, double py) {
    int swap = P[0] > Q[0] || (P[0] == Q[0] && P[1] > Q[1]);
    const double *A = swap ? Q : P, *B = swap ? P : Q;
    double w = (B[0] - A[0]) * (py - A[1]) - (B[1] - A[1]) * (px - A[0]);
    return swap ? -w : w;
}

/* top-left style ownership: of an edge and its reverse exactly one is owned */
static int alvis__edge_owned(const double P[2], const double Q[2]) {
    double dx = Q[0] - P[0], dy = Q[1] - P[1];
    return dy < 0.0 || (dy == 0.0 && dx > 0.0);
}

static void alvis__xor_above(alvis_voxel_grid *g, uint32_t *s, int x, int y, int k) {
    int w, nw = g->res[2] / 32;
    if (k < 0) k = 0;
    if (k >= g->res[2]) return;
    for (w = k >> 5; w < nw; w++) {
        uint32_t m = 0xffffffffu;
        if (w == (k >> 5)) m <<= (unsigned)(k & 31);
        s[((size_t)w * (size_t)g->res[1] + (size_t)y) * (size_t)g->res[0] + (size_t)x] ^= m;
    }
}

static void alvis__parity_tri(alvis_voxel_grid *g, uint32_t *s, double v[3][3]) {
    double P[3][2], Z[3], area, lo[2], hi[2];
    int order[3] = {0, 1, 2}, i, x, y, x0, x1, y0, y1;
    area = (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]);
    if (area == 0.0) return;
    if (area < 0.0) { order[1] = 2; order[2] = 1; }
    for (i = 0; i < 3; i++) {
        P[i][0] = v[order[i]][0];
        P[i][1] = v[order[i]][1];
        Z[i] = v[order[i]][2];
    }
    lo[0] = fmin(P[0][0], fmin(P[1][0], P[2][0]));
    hi[0] = fmax(P[0][0], fmax(P[1][0], P[2][0]));
    lo[1] = fmin(P[0][1], fmin(P[1][1], P[2][1]));
    hi[1] = fmax(P[0][1], fmax(P[1][1], P[2][1]));
    /* column centres x + 0.5 inside [lo, hi] */
    if (hi[0] < 0.0 || hi[1] < 0.0 || lo[0] > g->res[0] || lo[1] > g->res[1]) return;
    x0 = alvis__clampi((int)ceil(lo[0] - 0.5), 0, g->res[0] - 1);
    x1 = alvis__clampi((int)floor(hi[0] - 0.5), 0, g->res[0] - 1);
    y0 = alvis__clampi((int)ceil(lo[1] - 0.5), 0, g->res[1] - 1);
    y1 = alvis__clampi((int)floor(hi[1] - 0.5), 0, g->res[1] - 1);
    for (y = y0; y <= y1; y++)
        for (x = x0; x <= x1; x++) {
            double px = (double)x + 0.5, py = (double)y + 0.5, w[3], zc;
            int in = 1;
            for (i = 0; i < 3; i++) {
                const double *A = P[(i + 1) % 3], *B = P[(i + 2) % 3];
                w[i] = alvis__edge_fn(A, B, px, py); /* weight of vertex i */
                if (w[i] < 0.0 || (w[i] == 0.0 && !alvis__edge_owned(A, B))) in = 0;
            }
            if (!in) continue;
            zc = (w[0] * Z[0] + w[1] * Z[1] + w[2] * Z[2]) / (w[0] + w[1] + w[2]);
            /* flip slices whose centre k + 0.5 lies above the crossing */
            if (zc - 0.5 < -1.0) zc = -0.5;
            if (zc - 0.5 >= (double)g->res[2]) continue;
            alvis__xor_above(g, s, x, y, (int)floor(zc - 0.5) + 1);
        }
}

alvis_status alvis_voxelize_mesh_solid(alvis_voxel_grid *g, const alvis_scene *scene,
                                       uint32_t mesh, uint32_t *scratch, size_t scratch_words) {
    const alvis_mesh *m;
    uint32_t t;
    size_t i;
    if (!g->words || g->res[0] <= 0 || mesh >= scene->mesh_count) return ALVIS_E_ARGUMENT;
    if (!scratch || scratch_words < g->word_count) return ALVIS_E_CAPACITY;
    m = &scene->meshes[mesh];
    if (m->material >= 0 && (uint32_t)m->material < scene->material_count &&
        alvis_material_is_emissive(&scene->materials[m->material]))
        return ALVIS_OK;
    memset(scratch, 0, g->word_count * sizeof(uint32_t));
    for (t = m->first_triangle; t < m->first_triangle + m->triangle_count && t < scene->triangle_count; t++) {
        double v[3][3];
        int j, k, ok = 1;
        for (j = 0; j < 3 && ok; j++) {
            uint32_t vi = scene->indices[(size_t)t * 3 + (size_t)j];
            const float *p;
            if (vi >= scene->vertex_count) { ok = 0; break; }
            p = scene->positions + (size_t)vi * 3;
            if (!alvis__finite3(p)) { ok = 0; break; }
            for (k = 0; k < 3; k++)
                v[j][k] = ((double)p[k] - (double)g->origin[k]) / (double)g->cell;
        }
        if (ok) alvis__parity_tri(g, scratch, v);
    }
    for (i = 0; i < g->word_count; i++) g->words[i] |= scratch[i];
    return ALVIS_OK;
}

/* ---- closed-mesh check: signed directed-edge counts in a hash table ---- */

typedef struct alvis__edge_slot {
    uint64_t key; /* 0 = empty */
    int64_t count;
} alvis__edge_slot;

static size_t alvis__edge_table_size(uint32_t tris) {
    size_t n = 16, need = (size_t)tris * 6 + 16;
    while (n < need) n <<= 1;
    return n;
}

size_t alvis_mesh_closed_scratch_bytes(uint32_t triangle_count) {
    return alvis__edge_table_size(triangle_count) * sizeof(alvis__edge_slot);
}

static uint64_t alvis__mix(uint64_t h, uint64_t v) {
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h ^= h >> 31;
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 29;
    return h;
}

static int alvis__qless(const int64_t a[3], const int64_t b[3]) {
    if (a[0] != b[0]) return a[0] < b[0];
    if (a[1] != b[1]) return a[1] < b[1];
    return a[2] < b[2];
}

static int alvis__qeq(const int64_t a[3], const int64_t b[3]) {
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

alvis_status alvis_mesh_is_closed(const alvis_scene *scene, uint32_t mesh, float quantum,
                                  void *scratch, size_t scratch_bytes, int *dest) {
    const alvis_mesh *m;
    alvis__edge_slot *tab = (alvis__edge_slot *)scratch;
    size_t size, i, mask;
    uint32_t t, used = 0;
    *dest = 0;
    if (mesh >= scene->mesh_count || !(quantum > 0.0f) || !isfinite(quantum))
        return ALVIS_E_ARGUMENT;
    m = &scene->meshes[mesh];
    size = alvis__edge_table_size(m->triangle_count);
    if (!scratch || scratch_bytes < size * sizeof(alvis__edge_slot)) return ALVIS_E_CAPACITY;
    memset(tab, 0, size * sizeof(alvis__edge_slot));
    mask = size - 1;
    for (t = m->first_triangle; t < m->first_triangle + m->triangle_count && t < scene->triangle_count; t++) {
        int64_t q[3][3];
        int j, k;
        for (j = 0; j < 3; j++) {
            uint32_t vi = scene->indices[(size_t)t * 3 + (size_t)j];
            const float *p;
            if (vi >= scene->vertex_count) return ALVIS_E_ARGUMENT;
            p = scene->positions + (size_t)vi * 3;
            if (!alvis__finite3(p)) return ALVIS_E_NON_FINITE;
            for (k = 0; k < 3; k++) {
                double f = floor((double)p[k] / (double)quantum + 0.5);
                if (fabs(f) > 4.0e15) return ALVIS_E_ARGUMENT;
                q[j][k] = (int64_t)f;
            }
        }
        if (alvis__qeq(q[0], q[1]) || alvis__qeq(q[1], q[2]) || alvis__qeq(q[2], q[0]))
            continue; /* collapsed at this quantum: contributes no edge */
        used++;
        for (j = 0; j < 3; j++) {
            const int64_t *P = q[j], *Q = q[(j + 1) % 3];
            int fwd = alvis__qless(P, Q);
            const int64_t *A = fwd ? P : Q, *B = fwd ? Q : P;
            uint64_t h = 0x1234567ull;
            for (k = 0; k < 3; k++) h = alvis__mix(h, (uint64_t)A[k]);
            for (k = 0; k < 3; k++) h = alvis__mix(h, (uint64_t)B[k]);
            if (h == 0) h = 1;
            for (i = (size_t)h & mask;; i = (i + 1) & mask) {
                if (tab[i].key == 0) tab[i].key = h;
                if (tab[i].key == h) {
                    tab[i].count += fwd ? 1 : -1;
                    break;
                }
            }
        }
    }
    if (used == 0) return ALVIS_OK;
    for (i = 0; i < size; i++)
        if (tab[i].key != 0 && tab[i].count != 0) return ALVIS_OK;
    *dest = 1;
    return ALVIS_OK;
}

alvis_status alvis_voxelize_scene(alvis_voxel_grid *g, const alvis_scene *scene,
                                  const unsigned char *mesh_solid, uint32_t *scratch,
                                  size_t scratch_words) {
    alvis_status st;
    uint32_t m;
    if (!g->words || g->res[0] <= 0) return ALVIS_E_ARGUMENT;
    if (mesh_solid) {
        for (m = 0; m < scene->mesh_count; m++)
            if (mesh_solid[m] && (!scratch || scratch_words < g->word_count))
                return ALVIS_E_CAPACITY;
    }
    alvis_voxel_clear(g);
    st = alvis_voxelize_triangles(g, scene, 0, scene->triangle_count);
    if (st != ALVIS_OK || !mesh_solid) return st;
    for (m = 0; m < scene->mesh_count; m++) {
        if (!mesh_solid[m]) continue;
        st = alvis_voxelize_mesh_solid(g, scene, m, scratch, scratch_words);
        if (st != ALVIS_OK) return st;
    }
    return ALVIS_OK;
}

/* ---------------------------------------------------------------- fine march */

void alvis_voxel_segment_endpoints(const float x[3], const float nx[3], const float y[3],
                                   const float ny[3], float eps, float a[3], float b[3]) {
    int k;
    for (k = 0; k < 3; k++) {
        a[k] = x[k] + nx[k] * eps;
        b[k] = y[k] + ny[k] * eps;
    }
}

#define ALVIS__BIG 1.0e30f /* "never" for an axis the segment does not move along */

/* The march. GLSL port: same statements in the same order; box == 0 disables lo/hi. */
static int alvis__march(const alvis_voxel_grid *g, const float a[3], const float b[3], int box,
                        const int lo[3], const int hi[3], uint32_t *steps) {
    float A[3], D[3], tmax[3], t0 = 0.0f, t1 = 1.0f;
    int v[3], step[3], k, n = 0, nmax;
    if (steps) *steps = 0;
    for (k = 0; k < 3; k++)
        if (!isfinite(a[k]) || !isfinite(b[k])) return 0;
    if (!g->words || g->res[0] <= 0 || g->res[1] <= 0 || g->res[2] <= 0) return 0;
    for (k = 0; k < 3; k++) {
        float B = (b[k] - g->origin[k]) * g->inv_cell;
        A[k] = (a[k] - g->origin[k]) * g->inv_cell;
        D[k] = B - A[k];
    }
    /* clip to the grid box [0, res] (voxel units) */
    for (k = 0; k < 3; k++) {
        float r = (float)g->res[k];
        if (D[k] == 0.0f) {
            if (A[k] < 0.0f || A[k] >= r) return 0;
        } else {
            float ta = (0.0f - A[k]) / D[k];
            float tb = (r - A[k]) / D[k];
            t0 = fmaxf(t0, fminf(ta, tb));
            t1 = fminf(t1, fmaxf(ta, tb));
        }
    }
    if (t0 > t1) return 0;
    for (k = 0; k < 3; k++) {
        float p = A[k] + D[k] * t0; /* == A[k] when t0 == 0 */
        v[k] = alvis__clampi(alvis__ifloor(p), 0, g->res[k] - 1);
        if (D[k] > 0.0f) {
            step[k] = 1;
            tmax[k] = ((float)(v[k] + 1) - A[k]) / D[k];
        } else if (D[k] < 0.0f) {
            step[k] = -1;
            tmax[k] = ((float)v[k] - A[k]) / D[k];
        } else {
            step[k] = 0;
            tmax[k] = ALVIS__BIG;
        }
    }
    nmax = g->res[0] + g->res[1] + g->res[2] + 3;
    while (n < nmax) {
        int m;
        if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= g->res[0] || v[1] >= g->res[1] ||
            v[2] >= g->res[2])
            break;
        if (box && (v[0] < lo[0] || v[1] < lo[1] || v[2] < lo[2] || v[0] > hi[0] ||
                    v[1] > hi[1] || v[2] > hi[2]))
            break;
        n++;
        if ((g->words[alvis__word(g, v[0], v[1], v[2])] >> ALVIS_VOXEL_BIT_INDEX(v[2])) & 1u) {
            if (steps) *steps = (uint32_t)n;
            return 1;
        }
        /* smallest tmax; ties go to the lower axis */
        m = 0;
        if (tmax[1] < tmax[m]) m = 1;
        if (tmax[2] < tmax[m]) m = 2;
        /* half-open voxels: an end point on a boundary belongs to the upper voxel, so a
         * negative step exactly at t1 leaves the segment */
        if (tmax[m] > t1 || (tmax[m] == t1 && step[m] < 0)) break;
        v[m] += step[m];
        tmax[m] = ((float)(step[m] > 0 ? v[m] + 1 : v[m]) - A[m]) / D[m];
    }
    if (steps) *steps = (uint32_t)n;
    return 0;
}

int alvis_voxel_segment_blocked(const alvis_voxel_grid *g, const float a[3], const float b[3],
                                uint32_t *steps) {
    return alvis__march(g, a, b, 0, NULL, NULL, steps);
}

int alvis_voxel_segment_blocked_box(const alvis_voxel_grid *g, const float a[3],
                                    const float b[3], const int lo[3], const int hi[3],
                                    uint32_t *steps) {
    return alvis__march(g, a, b, 1, lo, hi, steps);
}
