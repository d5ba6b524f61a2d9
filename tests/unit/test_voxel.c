/* Unit tests: voxel grid setup, triangle/box overlap, CPU voxelizer (against dense sampling and
 * a double-precision point-triangle distance), solid fill, closed-mesh check, fine march
 * (against double-precision slab tests of every set voxel) and its edge cases. */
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

static void test_voxelize_random_triangles(void) {
    int n, bad = 0;
    for (n = 0; n < 60; n++) {
        alvis_scene *sc;
        alvis_voxel_grid g;
        float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
        float p[3][3];
        int i, k, m;
        tsb_reset();
        m = tsb_material(1, 1, 1, 0, 0, 0, 0);
        tsb_begin_mesh(m, "tri");
        for (i = 0; i < 3; i++) {
            float nn[3] = {0, 1, 0};
            for (k = 0; k < 3; k++) p[i][k] = (float)rnd();
            if (n % 3 == 1) p[i][1] = 0.37f; /* axis-aligned plane */
            if (n % 3 == 2 && i == 2) for (k = 0; k < 3; k++) p[2][k] = p[0][k] + 0.01f * (float)rnd();
            tsb_vertex(p[i], nn, 0, 0);
        }
        tsb_tri(0, 1, 2);
        tsb_end_mesh();
        sc = tsb_finish();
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
    RUN(test_march_edges);
    RUN(test_endpoints);
    RUN(test_march_random);
    RUN(test_march_sampled);
    TEST_MAIN_END();
}
