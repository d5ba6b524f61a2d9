/* Unit tests: voxel grid setup, triangle/box overlap, CPU voxelizer (against dense sampling and
 * a double-precision point-triangle distance), solid fill, closed-mesh check, the thin rule
 * (sampling, one cell per column, 6-separation of closed meshes against the solid fill, the
 * self-shadow offsets), fine march (against double-precision slab tests of every set voxel)
 * and its edge cases. */
#include "alvis_voxel.h"
#include "harness.h"
#include "scene_builder.h"

#include <stdint.h>

static uint32_t words_a[512 * 512 * 16];
static uint32_t words_b[512 * 512 * 16];

static uint32_t rng_state = 12345u;
static double rnd(void) { /* [0, 1) */
    rng_state = rng_state * 1664525u + 1013904223u;
    return (double)(rng_state >> 8) / 16777216.0;
}

/* ---------------------------------------------------------------- helpers (double) */

static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* distance from p to triangle abc (Ericson, closest point on triangle) */
static double point_tri_dist(const double p[3], const double a[3], const double b[3],
                             const double c[3]) {
    double ab[3], ac[3], ap[3], bp[3], cp[3], q[3], d1, d2, d3, d4, d5, d6, va, vb, vc, v, w,
        den, r[3];
    int k;
    for (k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k]; ac[k] = c[k] - a[k]; ap[k] = p[k] - a[k];
        bp[k] = p[k] - b[k]; cp[k] = p[k] - c[k];
    }
    d1 = dot3(ab, ap); d2 = dot3(ac, ap);
    if (d1 <= 0 && d2 <= 0) { for (k = 0; k < 3; k++) q[k] = a[k]; goto done; }
    d3 = dot3(ab, bp); d4 = dot3(ac, bp);
    if (d3 >= 0 && d4 <= d3) { for (k = 0; k < 3; k++) q[k] = b[k]; goto done; }
    vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        v = d1 / (d1 - d3);
        for (k = 0; k < 3; k++) q[k] = a[k] + v * ab[k];
        goto done;
    }
    d5 = dot3(ab, cp); d6 = dot3(ac, cp);
    if (d6 >= 0 && d5 <= d6) { for (k = 0; k < 3; k++) q[k] = c[k]; goto done; }
    vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        w = d2 / (d2 - d6);
        for (k = 0; k < 3; k++) q[k] = a[k] + w * ac[k];
        goto done;
    }
    va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (k = 0; k < 3; k++) q[k] = b[k] + w * (c[k] - b[k]);
        goto done;
    }
    den = 1.0 / (va + vb + vc);
    v = vb * den; w = vc * den;
    for (k = 0; k < 3; k++) q[k] = a[k] + ab[k] * v + ac[k] * w;
done:
    for (k = 0; k < 3; k++) r[k] = p[k] - q[k];
    return sqrt(dot3(r, r));
}

/* does segment A->B (voxel units) meet box [lo, hi]? slab test in double */
static int seg_box(const double A[3], const double B[3], const double lo[3], const double hi[3]) {
    double t0 = 0, t1 = 1;
    int k;
    for (k = 0; k < 3; k++) {
        double d = B[k] - A[k];
        if (d == 0) {
            if (A[k] < lo[k] || A[k] > hi[k]) return 0;
        } else {
            double ta = (lo[k] - A[k]) / d, tb = (hi[k] - A[k]) / d;
            if (ta > tb) { double s = ta; ta = tb; tb = s; }
            if (ta > t0) t0 = ta;
            if (tb < t1) t1 = tb;
        }
    }
    return t0 <= t1;
}

static alvis_voxel_grid unit_grid(void) { /* bounds [0,30]^3 at 32: cell 1, origin -1 */
    alvis_voxel_grid g;
    float lo[3] = {0, 0, 0}, hi[3] = {30, 30, 30};
    alvis_voxel_grid_setup(lo, hi, 32, words_a, sizeof words_a / 4, &g);
    alvis_voxel_clear(&g);
    return g;
}

/* ---------------------------------------------------------------- grid */

static void test_setup(void) {
    alvis_voxel_grid g;
    float lo[3] = {0, 0, 0}, hi[3] = {1, 0.5f, 0.25f};
    alvis_status st = alvis_voxel_grid_setup(lo, hi, 64, words_a, sizeof words_a / 4, &g);
    CHECK(st == ALVIS_OK);
    CHECK_NEAR(g.cell, 1.0 / 62.0, 1e-7);
    CHECK(g.res[0] == 64);
    CHECK(g.res[1] == 33); /* ceil(31) + 2 */
    CHECK(g.res[2] == 32); /* ceil(15.5) + 2 = 18 -> 32 */
    CHECK(g.word_count == (size_t)64 * 33);
    /* padded by at least one cell on every side */
    CHECK(g.origin[0] <= -g.cell * 0.999f);
    CHECK(g.origin[1] + g.cell <= 0.0f + 1e-6f);
    CHECK(g.origin[1] + (float)(g.res[1] - 1) * g.cell >= 0.5f - 1e-6f);
    CHECK(g.origin[2] + (float)(g.res[2] - 1) * g.cell >= 0.25f);
    CHECK_NEAR(g.inv_cell, 62.0, 1e-4);
}

static void test_setup_edges(void) {
    alvis_voxel_grid g;
    float lo[3] = {0, 0, 0}, hi[3] = {2, 0, 0}, nan3[3] = {0, NAN, 0}, pt[3] = {1, 1, 1};
    /* flat: zero extent on two axes gives 3 voxels there (32 in z) */
    CHECK(alvis_voxel_grid_setup(lo, hi, 32, words_a, sizeof words_a / 4, &g) == ALVIS_OK);
    CHECK(g.res[0] == 32 && g.res[1] == 3 && g.res[2] == 32);
    CHECK(g.origin[1] < 0.0f && g.origin[1] + 3 * g.cell > 0.0f);
    /* capacity: count still reported */
    CHECK(alvis_voxel_grid_setup(lo, hi, 32, NULL, 0, &g) == ALVIS_E_CAPACITY);
    CHECK(g.word_count == (size_t)32 * 3 && g.words == NULL);
    CHECK(alvis_voxel_grid_setup(lo, hi, 32, words_a, 95, &g) == ALVIS_E_CAPACITY);
    CHECK(alvis_voxel_grid_setup(lo, nan3, 32, words_a, sizeof words_a / 4, &g) == ALVIS_E_NON_FINITE);
    CHECK(g.res[0] == 0 && g.word_count == 0);
    CHECK(alvis_voxel_grid_setup(pt, pt, 32, words_a, sizeof words_a / 4, &g) == ALVIS_E_DEGENERATE);
    CHECK(g.res[0] == 0);
    CHECK(alvis_voxel_grid_setup(lo, hi, 31, words_a, sizeof words_a / 4, &g) == ALVIS_E_ARGUMENT);
    CHECK(alvis_voxel_grid_setup(lo, hi, 513, words_a, sizeof words_a / 4, &g) == ALVIS_E_ARGUMENT);
    CHECK(alvis_voxel_grid_setup(hi, lo, 32, words_a, sizeof words_a / 4, &g) == ALVIS_E_ARGUMENT);
    {
        int r[3] = {4, 5, 33}, z[3] = {4, 0, 32};
        CHECK(alvis_voxel_word_count(r) == 4 * 5 * 2);
        CHECK(alvis_voxel_word_count(z) == 0);
    }
}

static void test_layout(void) {
    alvis_voxel_grid g;
    int v[3];
    float p[3] = {4.5f, 2.0f, 35.0f - 1.0f}, q[3] = {NAN, 0, 0}, lo[3] = {0, 0, 0}, hi[3] = {30, 30, 62};
    CHECK(alvis_voxel_grid_setup(lo, hi, 64, words_a, sizeof words_a / 4, &g) == ALVIS_OK);
    CHECK(g.res[0] == 32 && g.res[1] == 32 && g.res[2] == 64 && g.cell == 1.0f);
    alvis_voxel_clear(&g);
    alvis_voxel_set(&g, 5, 3, 35);
    CHECK(g.words[ALVIS_VOXEL_WORD_INDEX(5, 3, 35, 32, 32)] == (1u << 3));
    CHECK(alvis_voxel_get(&g, 5, 3, 35) == 1);
    CHECK(alvis_voxel_get(&g, 5, 3, 34) == 0);
    CHECK(alvis_voxel_get(&g, -1, 3, 35) == 0);
    CHECK(alvis_voxel_get(&g, 5, 3, 64) == 0);
    alvis_voxel_set(&g, 99, 0, 0); /* ignored */
    CHECK(alvis_voxel_of_point(&g, p, v) == 1);
    CHECK(v[0] == 5 && v[1] == 3 && v[2] == 35);
    CHECK(alvis_voxel_of_point(&g, q, v) == 0 && v[0] == -1);
    p[0] = -1.5f;
    CHECK(alvis_voxel_of_point(&g, p, v) == 0 && v[0] == -1);
}

/* ---------------------------------------------------------------- triangle / box */

static void test_tri_box(void) {
    float c[3] = {0, 0, 0}, h[3] = {0.5f, 0.5f, 0.5f};
    float a[3] = {-1, -1, 0}, b[3] = {1, -1, 0}, d[3] = {0, 1, 0};
    float f0[3] = {0.5f, -1, -1}, f1[3] = {0.5f, 1, -1}, f2[3] = {0.5f, 0, 1};
    /* corner cut: AABBs and plane overlap, an edge axis separates */
    float e0[3] = {0.9f, 0.9f, -2}, e1[3] = {0.9f, 0.9f, 2}, e2[3] = {2, 0.2f, 0};
    float n0[3] = {NAN, 0, 0};
    CHECK(alvis_tri_box_overlap(c, h, 0, a, b, d) == 1);
    CHECK(alvis_tri_box_overlap(c, h, 0, f0, f1, f2) == 1); /* touches the +x face */
    f0[0] = f1[0] = f2[0] = 0.5001f;
    CHECK(alvis_tri_box_overlap(c, h, 0, f0, f1, f2) == 0);
    CHECK(alvis_tri_box_overlap(c, h, 0.001f, f0, f1, f2) == 1);
    CHECK(alvis_tri_box_overlap(c, h, 0, e0, e1, e2) == 0);
    CHECK(alvis_tri_box_overlap(c, h, 0, n0, b, d) == 0);
    /* degenerate triangle = segment through the box */
    CHECK(alvis_tri_box_overlap(c, h, 0, a, a, d) == 1);
    e2[0] = 0.9f; e2[1] = 0.9f;
    CHECK(alvis_tri_box_overlap(c, h, 0, e0, e1, e2) == 0);
}

/* every sampled point's voxel set; set voxels within sqrt(3)/2 of the triangle; unset voxels
 * farther than 1/2 from it */
static int check_surface(const alvis_voxel_grid *g, const float *p0, const float *p1,
                         const float *p2) {
    double u[3][3];
    int i, j, k, bad = 0;
    const float *p[3] = {p0, p1, p2};
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++) u[i][k] = ((double)p[i][k] - g->origin[k]) / g->cell;
    for (i = 0; i <= 64; i++)
        for (j = 0; j <= 64 - i; j++) {
            double s = i / 64.0, t = j / 64.0, q[3];
            int v[3];
            for (k = 0; k < 3; k++) {
                q[k] = u[0][k] + s * (u[1][k] - u[0][k]) + t * (u[2][k] - u[0][k]);
                v[k] = (int)floor(q[k]);
            }
            if (!alvis_voxel_get(g, v[0], v[1], v[2])) bad++;
        }
    {
        int lo[3], hi[3], x, y, z;
        for (k = 0; k < 3; k++) {
            lo[k] = (int)floor(fmin(u[0][k], fmin(u[1][k], u[2][k]))) - 2;
            hi[k] = (int)floor(fmax(u[0][k], fmax(u[1][k], u[2][k]))) + 2;
        }
        for (z = lo[2]; z <= hi[2]; z++)
            for (y = lo[1]; y <= hi[1]; y++)
                for (x = lo[0]; x <= hi[0]; x++) {
                    double c[3] = {x + 0.5, y + 0.5, z + 0.5};
                    double dd = point_tri_dist(c, u[0], u[1], u[2]);
                    if (x < 0 || y < 0 || z < 0 || x >= g->res[0] || y >= g->res[1] || z >= g->res[2])
                        continue;
                    if (alvis_voxel_get(g, x, y, z)) {
                        if (dd > 0.8661) bad++;
                    } else if (dd <= 0.5) {
                        bad++;
                    }
                }
    }
    return bad;
}

/* A scene of the one triangle p (a white diffuse mesh "tri"). */
static alvis_scene *one_triangle(float p[3][3]) {
    float nn[3] = {0, 1, 0};
    int i;
    tsb_reset();
    tsb_begin_mesh(tsb_material(1, 1, 1, 0, 0, 0, 0), "tri");
    for (i = 0; i < 3; i++) tsb_vertex(p[i], nn, 0, 0);
    tsb_tri(0, 1, 2);
    tsb_end_mesh();
    return tsb_finish();
}

static void test_voxelize_random_triangles(void) {
    int n, bad = 0;
    for (n = 0; n < 60; n++) {
        alvis_scene *sc;
        alvis_voxel_grid g;
        float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
        float p[3][3];
        int i, k;
        for (i = 0; i < 3; i++) {
            for (k = 0; k < 3; k++) p[i][k] = (float)rnd();
            if (n % 3 == 1) p[i][1] = 0.37f; /* axis-aligned plane */
            if (n % 3 == 2 && i == 2) for (k = 0; k < 3; k++) p[2][k] = p[0][k] + 0.01f * (float)rnd();
        }
        sc = one_triangle(p);
        CHECK(sc != NULL);
        if (!sc) return;
        CHECK(alvis_voxel_grid_setup(lo, hi, 32 + (n % 4) * 16, words_a, sizeof words_a / 4, &g) == ALVIS_OK);
        CHECK(alvis_voxelize_scene(&g, sc, NULL, NULL, 0) == ALVIS_OK);
        bad += check_surface(&g, p[0], p[1], p[2]);
    }
    CHECK(bad == 0);
}

static void test_voxelize_skips(void) {
    alvis_scene *sc;
    alvis_voxel_grid g;
    float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    float a[3] = {-0.5f, 0, -0.5f}, b[3] = {0.5f, 0, -0.5f}, c[3] = {-0.5f, 0, 0.5f};
    size_t i, n = 0;
    int em;
    tsb_reset();
    em = tsb_material(1, 1, 1, 5, 5, 5, 0);
    tsb_quad(em, a, b, c);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(alvis_voxel_grid_setup(lo, hi, 32, words_a, sizeof words_a / 4, &g) == ALVIS_OK);
    CHECK(alvis_voxelize_scene(&g, sc, NULL, NULL, 0) == ALVIS_OK);
    for (i = 0; i < g.word_count; i++) n += g.words[i] != 0;
    CHECK(n == 0); /* the light does not occlude */
    /* a non-finite vertex is skipped, the other triangle still voxelized */
    tsb_reset();
    em = tsb_material(1, 1, 1, 0, 0, 0, 0);
    tsb_quad(em, a, b, c);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    sc->positions[0] = NAN; /* vertex 0 is in both triangles */
    CHECK(alvis_voxelize_triangles(&g, sc, 0, 2) == ALVIS_OK);
    for (i = 0, n = 0; i < g.word_count; i++) n += g.words[i] != 0;
    CHECK(n == 0);
    sc->positions[0] = a[0];
    CHECK(alvis_voxelize_triangles(&g, sc, 1, 100) == ALVIS_OK); /* clamped range */
    for (i = 0, n = 0; i < g.word_count; i++) n += g.words[i] != 0;
    CHECK(n > 0);
    CHECK(check_surface(&g, sc->positions + 3 * sc->indices[3], sc->positions + 3 * sc->indices[4],
                        sc->positions + 3 * sc->indices[5]) == 0);
    {
        alvis_voxel_grid z;
        memset(&z, 0, sizeof z);
        CHECK(alvis_voxelize_triangles(&z, sc, 0, 2) == ALVIS_E_ARGUMENT);
    }
}

/* ---------------------------------------------------------------- closed check and solid fill */

static unsigned char edge_scratch[1 << 22];

static void test_closed(void) {
    alvis_scene *sc;
    float lo[3] = {0, 0, 0}, hi[3] = {1, 2, 3}, c[3] = {0, 0, 0};
    float q0[3] = {0, 0, 0}, q1[3] = {1, 0, 0}, q3[3] = {0, 1, 0};
    int m, bx, sp, qd, closed;
    tsb_reset();
    m = tsb_material(1, 1, 1, 0, 0, 0, 0);
    bx = tsb_box(m, lo, hi);
    sp = tsb_sphere(m, c, 1.0f, 24, 12);
    qd = tsb_quad(m, q0, q1, q3);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(alvis_mesh_is_closed(sc, (uint32_t)bx, 1e-4f, edge_scratch, sizeof edge_scratch, &closed) == ALVIS_OK);
    CHECK(closed == 1);
    CHECK(alvis_mesh_is_closed(sc, (uint32_t)sp, 1e-4f, edge_scratch, sizeof edge_scratch, &closed) == ALVIS_OK);
    CHECK(closed == 1);
    CHECK(alvis_mesh_is_closed(sc, (uint32_t)qd, 1e-4f, edge_scratch, sizeof edge_scratch, &closed) == ALVIS_OK);
    CHECK(closed == 0);
    CHECK(alvis_mesh_is_closed(sc, (uint32_t)bx, 1e-4f, edge_scratch, 16, &closed) == ALVIS_E_CAPACITY);
    CHECK(alvis_mesh_is_closed(sc, (uint32_t)bx, 0.0f, edge_scratch, sizeof edge_scratch, &closed) == ALVIS_E_ARGUMENT);
    CHECK(alvis_mesh_is_closed(sc, 99, 1e-4f, edge_scratch, sizeof edge_scratch, &closed) == ALVIS_E_ARGUMENT);
    CHECK(alvis_mesh_closed_scratch_bytes(12) >= 12 * 3 * 2 * 16);
    /* box with a face removed is open; with one face flipped it is not consistently oriented */
    sc->meshes[bx].triangle_count -= 2;
    CHECK(alvis_mesh_is_closed(sc, (uint32_t)bx, 1e-4f, edge_scratch, sizeof edge_scratch, &closed) == ALVIS_OK);
    CHECK(closed == 0);
    sc->meshes[bx].triangle_count += 2;
    {
        uint32_t t = sc->indices[1];
        sc->indices[1] = sc->indices[2];
        sc->indices[2] = t;
        t = sc->indices[4];
        sc->indices[4] = sc->indices[5];
        sc->indices[5] = t;
    }
    CHECK(alvis_mesh_is_closed(sc, (uint32_t)bx, 1e-4f, edge_scratch, sizeof edge_scratch, &closed) == ALVIS_OK);
    CHECK(closed == 0);
}

static double box_dist_out(const double p[3], const double lo[3], const double hi[3]) {
    double d2 = 0;
    int k;
    for (k = 0; k < 3; k++) {
        double d = p[k] < lo[k] ? lo[k] - p[k] : (p[k] > hi[k] ? p[k] - hi[k] : 0);
        d2 += d * d;
    }
    return sqrt(d2);
}

static double box_depth_in(const double p[3], const double lo[3], const double hi[3]) {
    double m = 1e30;
    int k;
    for (k = 0; k < 3; k++) {
        m = fmin(m, p[k] - lo[k]);
        m = fmin(m, hi[k] - p[k]);
    }
    return m;
}

static void test_solid_fill(void) {
    alvis_scene *sc;
    alvis_voxel_grid g;
    float lo[3] = {-0.9f, -0.3f, -0.7f}, hi[3] = {0.5f, 0.8f, 0.6f}, c[3] = {1.6f, 0.1f, 0.2f};
    float blo[3] = {-1, -1, -1}, bhi[3] = {2.5f, 1.2f, 1.2f};
    double r = 0.55, inside_bad = 0, outside_bad = 0, filled = 0;
    unsigned char solid[2] = {1, 1};
    int m, x, y, z;
    tsb_reset();
    m = tsb_material(1, 1, 1, 0, 0, 0, 0);
    tsb_box(m, lo, hi);
    tsb_sphere(m, c, (float)r, 32, 16);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(alvis_voxel_grid_setup(blo, bhi, 96, words_a, sizeof words_a / 4, &g) == ALVIS_OK);
    CHECK(alvis_voxelize_scene(&g, sc, solid, words_b, 10) == ALVIS_E_CAPACITY);
    CHECK(alvis_voxelize_scene(&g, sc, solid, words_b, sizeof words_b / 4) == ALVIS_OK);
    for (z = 0; z < g.res[2]; z++)
        for (y = 0; y < g.res[1]; y++)
            for (x = 0; x < g.res[0]; x++) {
                double p[3], dl[3], dh[3], ds, cell = g.cell;
                int k, set = alvis_voxel_get(&g, x, y, z);
                p[0] = g.origin[0] + (x + 0.5) * cell;
                p[1] = g.origin[1] + (y + 0.5) * cell;
                p[2] = g.origin[2] + (z + 0.5) * cell;
                for (k = 0; k < 3; k++) { dl[k] = lo[k]; dh[k] = hi[k]; }
                ds = sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) +
                          (p[2] - c[2]) * (p[2] - c[2]));
                if (box_depth_in(p, dl, dh) > 1e-6 || ds < r * 0.95) {
                    if (!set) inside_bad++;
                    filled++;
                } else if (box_dist_out(p, dl, dh) > 0.8661 * cell && ds > r + 0.8661 * cell) {
                    if (set) outside_bad++;
                }
            }
    CHECK(alvis_voxelize_mesh_solid(&g, sc, 2, words_b, sizeof words_b / 4) == ALVIS_E_ARGUMENT);
    CHECK(alvis_voxelize_mesh_solid(&g, sc, 0, words_b, 5) == ALVIS_E_CAPACITY);
    CHECK(alvis_voxelize_mesh_solid(&g, sc, 0, NULL, 0) == ALVIS_E_CAPACITY);
    CHECK(filled > 1000);
    CHECK(inside_bad == 0);
    CHECK(outside_bad == 0);
}

/* ---------------------------------------------------------------- thin voxels */

/* Thin rule against sampling: every cell whose inner diamond holds a sampled point of the
 * triangle (|q - c|_1 < 0.499) is set; every thin cell is a conservative cell; thin has fewer. */
static void test_thin_random_triangles(void) {
    int n, bad = 0, superset_bad = 0;
    size_t thin_set = 0, cons_set = 0;
    for (n = 0; n < 60; n++) {
        alvis_scene *sc;
        alvis_voxel_grid g, c;
        float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1}, p[3][3];
        double u[3][3];
        int i, j, k, res = 32 + (n % 4) * 16;
        size_t w;
        for (i = 0; i < 3; i++) {
            for (k = 0; k < 3; k++) p[i][k] = (float)rnd();
            if (n % 3 == 1) p[i][1] = 0.37f;
        }
        sc = one_triangle(p);
        CHECK(sc != NULL);
        if (!sc) return;
        CHECK(alvis_voxel_grid_setup(lo, hi, res, words_a, sizeof words_a / 4, &g) == ALVIS_OK);
        CHECK(alvis_voxel_grid_setup(lo, hi, res, words_b, sizeof words_b / 4, &c) == ALVIS_OK);
        CHECK(g.thin == 0);
        g.thin = 1;
        CHECK(alvis_voxelize_scene(&g, sc, NULL, NULL, 0) == ALVIS_OK);
        CHECK(alvis_voxelize_scene(&c, sc, NULL, NULL, 0) == ALVIS_OK);
        for (w = 0; w < g.word_count; w++) {
            uint32_t t = words_a[w], s = words_b[w];
            if (t & ~s) superset_bad++;
            for (; t; t &= t - 1) thin_set++;
            for (; s; s &= s - 1) cons_set++;
        }
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++) u[i][k] = ((double)p[i][k] - g.origin[k]) / g.cell;
        for (i = 0; i <= 96; i++)
            for (j = 0; j <= 96 - i; j++) {
                double s = i / 96.0, t = j / 96.0, q[3];
                int v[3], dx, dy, dz;
                for (k = 0; k < 3; k++) {
                    q[k] = u[0][k] + s * (u[1][k] - u[0][k]) + t * (u[2][k] - u[0][k]);
                    v[k] = (int)floor(q[k]);
                }
                for (dz = -1; dz <= 1; dz++)
                    for (dy = -1; dy <= 1; dy++)
                        for (dx = -1; dx <= 1; dx++) {
                            double l1 = fabs(v[0] + dx + 0.5 - q[0]) + fabs(v[1] + dy + 0.5 - q[1]) +
                                        fabs(v[2] + dz + 0.5 - q[2]);
                            if (l1 < 0.499 && !alvis_voxel_get(&g, v[0] + dx, v[1] + dy, v[2] + dz))
                                bad++;
                        }
            }
    }
    printf("     60 triangles: %zu thin cells, %zu conservative (%.2fx)\n", thin_set, cons_set,
           (double)cons_set / (double)(thin_set ? thin_set : 1));
    CHECK(bad == 0);
    CHECK(superset_bad == 0);
    CHECK(thin_set * 5 < cons_set * 4);
}

/* A large slanted triangle, thin: one cell per column of its dominant axis, the cell holding
 * the plane at the column's centre (columns with the plane within 0.01 of a cell face are
 * skipped, as are columns within 2 cells of the triangle's projected edges). */
static void test_thin_plane_columns(void) {
    int n, bad = 0, checked = 0;
    for (n = 0; n < 12; n++) {
        alvis_scene *sc;
        alvis_voxel_grid g = unit_grid();
        double nr[3], len = 0, c0[3] = {15.2, 14.7, 15.4};
        float p[3][3];
        int i, k, dom = 0, a1, a2, x, y;
        for (k = 0; k < 3; k++) { nr[k] = rnd() * 2.0 - 1.0; len += nr[k] * nr[k]; }
        for (k = 0; k < 3; k++) nr[k] /= sqrt(len);
        for (k = 1; k < 3; k++) if (fabs(nr[k]) > fabs(nr[dom])) dom = k;
        a1 = (dom + 1) % 3;
        a2 = (dom + 2) % 3;
        /* a triangle in the plane through c0 whose dominant projection covers [-5, 35]^2 */
        {
            double q[3][2] = {{-10, -10}, {80, -10}, {-10, 80}};
            for (i = 0; i < 3; i++) {
                double pt[3];
                pt[a1] = q[i][0];
                pt[a2] = q[i][1];
                pt[dom] = c0[dom] - (nr[a1] * (pt[a1] - c0[a1]) + nr[a2] * (pt[a2] - c0[a2])) / nr[dom];
                for (k = 0; k < 3; k++) p[i][k] = (float)(pt[k] - 1.0); /* world: origin -1 */
            }
        }
        sc = one_triangle(p);
        CHECK(sc != NULL);
        if (!sc) return;
        g.thin = 1;
        CHECK(alvis_voxelize_triangles(&g, sc, 0, 1) == ALVIS_OK);
        for (y = 2; y < 30; y++)
            for (x = 2; x < 30; x++) {
                int v[3], count = 0, z, want;
                double ctr[3], h;
                ctr[a1] = x + 0.5;
                ctr[a2] = y + 0.5;
                h = c0[dom] - (nr[a1] * (ctr[a1] - c0[a1]) + nr[a2] * (ctr[a2] - c0[a2])) / nr[dom];
                if (fabs(h - floor(h + 0.5)) < 0.01 || h < 1 || h > 31) continue;
                want = (int)floor(h);
                for (z = 0; z < 32; z++) {
                    v[a1] = x;
                    v[a2] = y;
                    v[dom] = z;
                    if (alvis_voxel_get(&g, v[0], v[1], v[2])) {
                        count++;
                        if (z != want) bad++;
                    }
                }
                if (count != 1) bad++;
                checked++;
            }
    }
    printf("     %d columns of 12 planes checked\n", checked);
    CHECK(checked > 5000);
    CHECK(bad == 0);
}

/* 6-separation: closed meshes (a turned box, a sphere), thin surface cells only. A 6-connected
 * flood of empty cells from the grid's corner never reaches a cell whose centre is inside a
 * mesh (the parity solid fill, an independent inside test); a 26-connected one does (thin is
 * thinner than conservative, which also stops it). */
static uint32_t flood_q[64 * 64 * 64];
static unsigned char flood_seen[64 * 64 * 64];
static size_t flood(const alvis_voxel_grid *g, int diag, const alvis_voxel_grid *inside,
                    size_t *reached_inside) {
    size_t head = 0, tail = 0, n = (size_t)g->res[0] * g->res[1] * g->res[2];
    memset(flood_seen, 0, n);
    flood_seen[0] = 1;
    flood_q[tail++] = 0;
    *reached_inside = 0;
    while (head < tail) {
        uint32_t id = flood_q[head++];
        int x = (int)(id % (uint32_t)g->res[0]), y = (int)(id / (uint32_t)g->res[0] % (uint32_t)g->res[1]),
            z = (int)(id / (uint32_t)(g->res[0] * g->res[1])), dx, dy, dz;
        if (alvis_voxel_get(inside, x, y, z)) (*reached_inside)++;
        for (dz = -1; dz <= 1; dz++)
            for (dy = -1; dy <= 1; dy++)
                for (dx = -1; dx <= 1; dx++) {
                    int X = x + dx, Y = y + dy, Z = z + dz;
                    uint32_t j;
                    if (abs(dx) + abs(dy) + abs(dz) != 1 && !(diag && (dx || dy || dz))) continue;
                    if (X < 0 || Y < 0 || Z < 0 || X >= g->res[0] || Y >= g->res[1] || Z >= g->res[2]) continue;
                    j = (uint32_t)((Z * g->res[1] + Y) * g->res[0] + X);
                    if (flood_seen[j] || alvis_voxel_get(g, X, Y, Z)) continue;
                    flood_seen[j] = 1;
                    flood_q[tail++] = j;
                }
    }
    return tail;
}

static void add_turned_box(int m, const float lo[3], const float hi[3], float ay, float ax) {
    float v[8][3], nn[3] = {0, 1, 0};
    static const int F[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    int i, f;
    for (i = 0; i < 8; i++) {
        float q[3] = {i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]};
        float x1 = cosf(ay) * q[0] + sinf(ay) * q[2], z1 = -sinf(ay) * q[0] + cosf(ay) * q[2];
        v[i][0] = x1;
        v[i][1] = cosf(ax) * q[1] - sinf(ax) * z1;
        v[i][2] = sinf(ax) * q[1] + cosf(ax) * z1;
    }
    tsb_begin_mesh(m, "box");
    for (i = 0; i < 8; i++) tsb_vertex(v[i], nn, 0, 0);
    for (f = 0; f < 6; f++) {
        tsb_tri((uint32_t)F[f][0], (uint32_t)F[f][1], (uint32_t)F[f][2]);
        tsb_tri((uint32_t)F[f][0], (uint32_t)F[f][2], (uint32_t)F[f][3]);
    }
    tsb_end_mesh();
}

static void test_thin_separating(void) {
    static const float turn[4][2] = {{0.0f, 0.0f}, {0.61f, 0.23f}, {0.785f, 0.615f}, {0.37f, 1.1f}};
    int t;
    for (t = 0; t < 4; t++) {
        alvis_scene *sc;
        alvis_voxel_grid g, in, c;
        float lo[3] = {-0.55f, -0.42f, -0.5f}, hi[3] = {0.5f, 0.47f, 0.52f}, sc_c[3] = {1.7f, 0.3f, 0.1f};
        float blo[3] = {-1.0f, -1.0f, -1.0f}, bhi[3] = {2.5f, 1.2f, 1.2f};
        size_t in6, in26, inc26, inside = 0, w;
        int m;
        tsb_reset();
        m = tsb_material(1, 1, 1, 0, 0, 0, 0);
        add_turned_box(m, lo, hi, turn[t][0], turn[t][1]);
        tsb_sphere(m, sc_c, 0.45f + 0.05f * (float)t, 24, 12);
        sc = tsb_finish();
        CHECK(sc != NULL);
        if (!sc) return;
        /* the inside cells (centres inside), into words_b via the solid fill alone */
        CHECK(alvis_voxel_grid_setup(blo, bhi, 64, words_b, sizeof words_b / 4, &in) == ALVIS_OK);
        alvis_voxel_clear(&in);
        CHECK(alvis_voxelize_mesh_solid(&in, sc, 0, words_a, sizeof words_a / 4) == ALVIS_OK);
        CHECK(alvis_voxelize_mesh_solid(&in, sc, 1, words_a, sizeof words_a / 4) == ALVIS_OK);
        for (w = 0; w < in.word_count; w++)
            for (uint32_t b = words_b[w]; b; b &= b - 1) inside++;
        CHECK(alvis_voxel_grid_setup(blo, bhi, 64, words_a, sizeof words_a / 4, &g) == ALVIS_OK);
        g.thin = 1;
        CHECK(alvis_voxelize_scene(&g, sc, NULL, NULL, 0) == ALVIS_OK);
        flood(&g, 0, &in, &in6);
        flood(&g, 1, &in, &in26);
        /* the conservative surface stops the 26-connected flood too */
        CHECK(alvis_voxel_grid_setup(blo, bhi, 64, words_a, sizeof words_a / 4, &c) == ALVIS_OK);
        CHECK(alvis_voxelize_scene(&c, sc, NULL, NULL, 0) == ALVIS_OK);
        flood(&c, 1, &in, &inc26);
        printf("     turn %.2f %.2f: %zu inside cells; reached 6-connected %zu, 26-connected %zu "
               "(conservative 26-connected %zu)\n", turn[t][0], turn[t][1], inside, in6, in26, inc26);
        CHECK(inside > 1000);
        CHECK(in6 == 0);
        CHECK(inc26 == 0);
        if (t > 0) CHECK(in26 > 0);
    }
}

/* The self-shadowing offsets (measured with this test: thin planes hit themselves up to 1.15
 * cells, none from 1.20; conservative ones up to 1.70, none at 1.75): a lone plane (a large triangle), its voxels of either rule; a
 * segment from a point of it pushed off by the rule's offset to a point up to 12 cells away in
 * its upper half-space, down to grazing, never meets a voxel (nothing else is there). Normals
 * along (2,1,1) (where a thin plane's cells reach farthest, sqrt(6)/2 cells), (1,1,1) (the
 * conservative worst, sqrt(3)) and random ones. *hits: segments blocked (the caller's offset
 * too small when > 0). */
static void offset_planes(int thin, double offset, int *hits, int *segments) {
    static const double fixed[3][3] = {{2, 1, 1}, {1, 1, 1}, {-1, 2, -1}};
    int n, s;
    *hits = *segments = 0;
    for (n = 0; n < 10; n++) {
        alvis_scene *sc;
        alvis_voxel_grid g = unit_grid();
        double nr[3], len = 0, c0[3] = {14.3, 15.1, 14.6}, t1[3], t2[3], l;
        float p[3][3];
        int i, k;
        for (k = 0; k < 3; k++) nr[k] = n < 3 ? fixed[n][k] : rnd() * 2.0 - 1.0;
        for (k = 0; k < 3; k++) len += nr[k] * nr[k];
        for (k = 0; k < 3; k++) nr[k] /= sqrt(len);
        /* an orthonormal tangent frame */
        t1[0] = -nr[1]; t1[1] = nr[0]; t1[2] = 0;
        if (fabs(nr[2]) > 0.9) { t1[0] = 0; t1[1] = -nr[2]; t1[2] = nr[1]; }
        l = sqrt(dot3(t1, t1));
        for (k = 0; k < 3; k++) t1[k] /= l;
        t2[0] = nr[1] * t1[2] - nr[2] * t1[1];
        t2[1] = nr[2] * t1[0] - nr[0] * t1[2];
        t2[2] = nr[0] * t1[1] - nr[1] * t1[0];
        for (i = 0; i < 3; i++) {
            double a = 2.0944 * i; /* a triangle of circumradius 40 around c0 */
            for (k = 0; k < 3; k++) p[i][k] = (float)(c0[k] + 40.0 * (cos(a) * t1[k] + sin(a) * t2[k]) - 1.0);
        }
        sc = one_triangle(p);
        if (!sc) { CHECK(0); return; }
        g.thin = thin;
        CHECK(alvis_voxelize_triangles(&g, sc, 0, 1) == ALVIS_OK);
        for (s = 0; s < 400; s++) {
            double u = rnd() * 12 - 6, v = rnd() * 12 - 6, up = s % 4 == 0 ? 0.002 : rnd(),
                   ph = rnd() * 6.2832, dl = 2 + rnd() * 10, side = sqrt(1 - up * up);
            float x[3], nx[3], y[3], a[3], b[3];
            for (k = 0; k < 3; k++) {
                double d = up * nr[k] + side * (cos(ph) * t1[k] + sin(ph) * t2[k]);
                x[k] = (float)(c0[k] - 1.0 + u * t1[k] + v * t2[k]);
                nx[k] = (float)nr[k];
                y[k] = (float)(x[k] + dl * d);
            }
            /* the far end is in free space: pushed along the plane's normal as well */
            alvis_voxel_segment_endpoints(x, nx, y, nx, (float)offset * g.cell, a, b);
            *hits += alvis_voxel_segment_blocked(&g, a, b, NULL);
            (*segments)++;
        }
    }
}

static void test_offset_no_self_hit(void) {
    int hits, segs;
    offset_planes(0, ALVIS_VOXEL_OFFSET_CELLS, &hits, &segs);
    printf("     conservative, offset %.2f cells: %d of %d segments blocked\n",
           (double)ALVIS_VOXEL_OFFSET_CELLS, hits, segs);
    CHECK(segs == 4000 && hits == 0);
    offset_planes(1, ALVIS_VOXEL_OFFSET_THIN_CELLS, &hits, &segs);
    printf("     thin, offset %.2f cells: %d of %d segments blocked\n",
           (double)ALVIS_VOXEL_OFFSET_THIN_CELLS, hits, segs);
    CHECK(segs == 4000 && hits == 0);
    /* the bounds are close: just under them some grazing segments hit their own plane */
    offset_planes(1, 1.10, &hits, &segs);
    printf("     thin, offset 1.10 cells: %d of %d segments blocked\n", hits, segs);
    CHECK(hits > 0);
    offset_planes(0, 1.68, &hits, &segs);
    printf("     conservative, offset 1.68 cells: %d of %d segments blocked\n", hits, segs);
    CHECK(hits > 0);
}

/* ---------------------------------------------------------------- march */

static void test_march_edges(void) {
    alvis_voxel_grid g = unit_grid(); /* voxel i covers world [i - 1, i) */
    float a[3] = {2.5f, 2.5f, 2.5f}, b[3] = {2.5f, 2.5f, 2.5f}, n3[3] = {NAN, 0, 0};
    uint32_t steps = 99;
    alvis_voxel_set(&g, 3, 3, 3);
    /* a == b: the one voxel containing it */
    CHECK(alvis_voxel_segment_blocked(&g, a, b, &steps) == 1 && steps == 1);
    a[0] = b[0] = 3.5f;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, &steps) == 0 && steps == 1);
    /* NaN: unblocked, no steps */
    CHECK(alvis_voxel_segment_blocked(&g, n3, b, &steps) == 0 && steps == 0);
    CHECK(alvis_voxel_segment_blocked(&g, a, n3, &steps) == 0 && steps == 0);
    /* outside the grid entirely */
    a[0] = -5; a[1] = -5; a[2] = -5; b[0] = -2; b[1] = 40; b[2] = 2;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, &steps) == 0 && steps == 0);
    /* axis-aligned along x through the set voxel's row, from outside to outside */
    a[0] = -10; a[1] = 2.5f; a[2] = 2.5f; b[0] = 50; b[1] = 2.5f; b[2] = 2.5f;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, &steps) == 1 && steps == 4);
    a[1] = b[1] = 3.5f;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, &steps) == 0 && steps == 32);
    /* along -y and along z */
    a[0] = b[0] = 2.5f; a[1] = 20; b[1] = -3; a[2] = b[2] = 2.5f;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, NULL) == 1);
    a[1] = b[1] = 2.5f; a[2] = 40; b[2] = 2.25f;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, NULL) == 1);
    /* ending exactly on a voxel boundary: voxel floor(b) (x = 3 is voxel 4's low face) */
    alvis_voxel_clear(&g);
    alvis_voxel_set(&g, 4, 3, 3);
    a[0] = 0.5f; a[1] = a[2] = 2.5f; b[0] = 3.0f; b[1] = b[2] = 2.5f;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, &steps) == 1 && steps == 4);
    b[0] = 2.999f;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, NULL) == 0);
    /* going down: ends on x = 3 from above, voxel 4 is floor(b) */
    alvis_voxel_clear(&g);
    alvis_voxel_set(&g, 3, 3, 3);
    a[0] = 8.5f; b[0] = 3.0f;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, NULL) == 0);
    b[0] = 2.999f;
    CHECK(alvis_voxel_segment_blocked(&g, a, b, NULL) == 1);
    /* a grid without words (failed setup) is empty */
    {
        alvis_voxel_grid z;
        memset(&z, 0, sizeof z);
        CHECK(alvis_voxel_segment_blocked(&z, a, b, &steps) == 0 && steps == 0);
    }
    /* the march never exceeds sum res + 3 */
    a[0] = -0.99f; a[1] = -0.99f; a[2] = -0.99f; b[0] = 30.9f; b[1] = 30.9f; b[2] = 30.9f;
    alvis_voxel_clear(&g);
    CHECK(alvis_voxel_segment_blocked(&g, a, b, &steps) == 0);
    CHECK(steps <= 32 + 32 + 32 + 3 && steps >= 32 + 32 + 32 - 2);
    /* box-limited march: stops at the first voxel outside the box */
    alvis_voxel_set(&g, 6, 3, 3);
    a[0] = 0.5f; a[1] = a[2] = 2.5f; b[0] = 20; b[1] = b[2] = 2.5f;
    {
        int lo[3] = {0, 0, 0}, hi[3] = {4, 9, 9};
        CHECK(alvis_voxel_segment_blocked_box(&g, a, b, lo, hi, &steps) == 0 && steps == 4);
        hi[0] = 6;
        CHECK(alvis_voxel_segment_blocked_box(&g, a, b, lo, hi, &steps) == 1 && steps == 6);
    }
}

static void test_endpoints(void) {
    float x[3] = {1, 2, 3}, nx[3] = {0, 1, 0}, y[3] = {4, 5, 6}, ny[3] = {0, 0, -1}, a[3], b[3];
    alvis_voxel_segment_endpoints(x, nx, y, ny, 0.5f, a, b);
    CHECK(a[0] == 1 && a[1] == 2.5f && a[2] == 3);
    CHECK(b[0] == 4 && b[1] == 5 && b[2] == 5.5f);
}

/* random grids and segments: strictly crossed set voxel => blocked => touched set voxel */
static void test_march_random(void) {
    alvis_voxel_grid g;
    float lo[3] = {-1, -2, 0}, hi[3] = {1, 1, 0.7f};
    int n, bad_miss = 0, bad_extra = 0, blocked = 0, unblocked = 0;
    CHECK(alvis_voxel_grid_setup(lo, hi, 40, words_a, sizeof words_a / 4, &g) == ALVIS_OK);
    for (n = 0; n < 3000; n++) {
        float a[3], b[3];
        double A[3], B[3];
        int k, x, y, z, strict = 0, touch = 0, nset = 1 + (int)(rnd() * 6), got, i;
        int sv[8][3];
        alvis_voxel_clear(&g);
        for (i = 0; i < nset; i++) {
            for (k = 0; k < 3; k++) sv[i][k] = (int)(rnd() * g.res[k]);
            alvis_voxel_set(&g, sv[i][0], sv[i][1], sv[i][2]);
        }
        for (k = 0; k < 3; k++) {
            double span = g.res[k] * (double)g.cell;
            a[k] = (float)(g.origin[k] - 0.2 * span + rnd() * 1.4 * span);
            /* half the segments aim at a set voxel, some are axis-aligned */
            if (n & 1) b[k] = (float)(g.origin[k] + (sv[0][k] + rnd()) * g.cell);
            else b[k] = (float)(g.origin[k] - 0.2 * span + rnd() * 1.4 * span);
        }
        if (n % 7 == 0) { b[1] = a[1]; b[2] = a[2]; }
        if (n % 11 == 0) b[0] = a[0];
        if (n % 13 == 0) /* land on a voxel boundary */
            b[0] = g.origin[0] + (float)sv[0][0] * g.cell;
        for (k = 0; k < 3; k++) {
            A[k] = ((double)a[k] - g.origin[k]) * (double)g.inv_cell;
            B[k] = ((double)b[k] - g.origin[k]) * (double)g.inv_cell;
        }
        for (i = 0; i < nset; i++) {
            double l1[3], h1[3], l2[3], h2[3];
            x = sv[i][0]; y = sv[i][1]; z = sv[i][2];
            l1[0] = x + 1e-3; l1[1] = y + 1e-3; l1[2] = z + 1e-3;
            h1[0] = x + 1 - 1e-3; h1[1] = y + 1 - 1e-3; h1[2] = z + 1 - 1e-3;
            l2[0] = x - 1e-3; l2[1] = y - 1e-3; l2[2] = z - 1e-3;
            h2[0] = x + 1 + 1e-3; h2[1] = y + 1 + 1e-3; h2[2] = z + 1 + 1e-3;
            if (seg_box(A, B, l1, h1)) strict = 1;
            if (seg_box(A, B, l2, h2)) touch = 1;
        }
        got = alvis_voxel_segment_blocked(&g, a, b, NULL);
        if (strict && !got) bad_miss++;
        if (got && !touch) bad_extra++;
        if (got) blocked++; else unblocked++;
    }
    CHECK(bad_miss == 0);
    CHECK(bad_extra == 0);
    CHECK(blocked > 300 && unblocked > 300);
}

/* dense point sampling: every sampled voxel is visited (checked by setting it alone) */
static void test_march_sampled(void) {
    alvis_voxel_grid g = unit_grid();
    int n, bad = 0;
    for (n = 0; n < 200; n++) {
        float a[3], b[3];
        int k, i;
        for (k = 0; k < 3; k++) {
            a[k] = (float)(-3 + rnd() * 36);
            b[k] = (float)(-3 + rnd() * 36);
        }
        for (i = 0; i <= 400; i++) {
            double t = i / 400.0, q[3];
            int v[3], amb = 0, ok;
            for (k = 0; k < 3; k++) {
                q[k] = a[k] + t * ((double)b[k] - a[k]) + 1.0; /* voxel units */
                if (fabs(q[k] - floor(q[k] + 0.5)) < 1e-3) amb = 1;
                v[k] = (int)floor(q[k]);
            }
            if (amb || v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= 32 || v[1] >= 32 || v[2] >= 32)
                continue;
            alvis_voxel_set(&g, v[0], v[1], v[2]);
            ok = alvis_voxel_segment_blocked(&g, a, b, NULL);
            g.words[ALVIS_VOXEL_WORD_INDEX(v[0], v[1], v[2], 32, 32)] = 0;
            if (!ok) bad++;
        }
    }
    CHECK(bad == 0);
}

int main(void) {
    RUN(test_setup);
    RUN(test_setup_edges);
    RUN(test_layout);
    RUN(test_tri_box);
    RUN(test_voxelize_random_triangles);
    RUN(test_voxelize_skips);
    RUN(test_closed);
    RUN(test_solid_fill);
    RUN(test_thin_random_triangles);
    RUN(test_thin_plane_columns);
    RUN(test_thin_separating);
    RUN(test_offset_no_self_hit);
    RUN(test_march_edges);
    RUN(test_endpoints);
    RUN(test_march_random);
    RUN(test_march_sampled);
    TEST_MAIN_END();
}
