/* The inset (core/voxel_inset.c): closed meshes voxelized half a cell inside their surface.
 *
 * - the depth against its ramp, a box's mean thickness against abc / (ab + bc + ca);
 * - mitre vectors against closed forms: an axis-aligned cube's corners get (+-1, +-1, +-1)
 *   exactly (each face plane moves by the full depth), pointing out of the cube, whatever the
 *   winding (a cube wound inside out gets the same); a sphere's vertices get its radial unit
 *   normal; an open box and a flat closed sheet get none (emissive meshes, which do not occlude,
 *   are skipped by the same test as the voxelizer's);
 * - the voxels: a cube voxelized after alvis_inset_apply sets exactly the cells of the cube
 *   shrunk by half a cell (its bounding cells, a closed form from the corners in cell units),
 *   and at the surface (no inset) those of the cube itself;
 * - a turned cube's shell stays closed: a 6-connected flood from outside never reaches a cell
 *   whose centre lies more than a cell inside the cube. */
#include "alvis_voxel.h"
#include "harness.h"
#include "scene_builder.h"

static unsigned char scratch[1 << 22];
static float dirs[TSB_MAX_VERTS * 3], moved[TSB_MAX_VERTS * 3], thick[TSB_MAX_MESHES];

static uint32_t insets_of(const alvis_scene *sc) {
    uint32_t n = 0;
    CHECK(alvis_inset_scratch_bytes(sc) <= sizeof scratch);
    CHECK(alvis_scene_inset_dirs(sc, scratch, sizeof scratch, dirs, thick, &n) == ALVIS_OK);
    return n;
}

static void test_cube_mitres(void) {
    for (int inside_out = 0; inside_out < 2; inside_out++) {
        const float lo[3] = {-0.4f, 0.1f, -0.2f}, hi[3] = {0.6f, 0.9f, 0.5f};
        tsb_reset();
        int m = tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0);
        tsb_box(m, lo, hi);
        if (inside_out)
            for (uint32_t t = 0; t < tsb_scene.triangle_count; t++) {
                uint32_t a = tsb_idx[t * 3 + 1];
                tsb_idx[t * 3 + 1] = tsb_idx[t * 3 + 2];
                tsb_idx[t * 3 + 2] = a;
            }
        alvis_scene *sc = tsb_finish();
        CHECK(sc != NULL);
        if (!sc) return;
        CHECK(insets_of(sc) == 1);
        {
            /* mean thickness 2 V / S of an a x b x c box: abc / (ab + bc + ca) */
            double a = hi[0] - lo[0], b = hi[1] - lo[1], c = hi[2] - lo[2];
            CHECK_NEAR(thick[0], a * b * c / (a * b + b * c + c * a), 1e-6);
        }
        for (uint32_t v = 0; v < sc->vertex_count; v++)
            for (int k = 0; k < 3; k++) {
                float c = 0.5f * (lo[k] + hi[k]), want = sc->positions[v * 3 + k] > c ? 1.0f : -1.0f;
                CHECK_NEAR(dirs[v * 3 + k], want, 1e-5);
            }
    }
}

/* the depth's ramp: none up to a quarter cell of mean thickness, half a cell from three
 * quarters, linear between */
static void test_depth_ramp(void) {
    const float cell = 0.04f;
    CHECK(alvis_inset_depth(0.0f, cell) == 0.0f);
    CHECK(alvis_inset_depth(0.2f * cell, cell) == 0.0f);
    CHECK(alvis_inset_depth(0.25f * cell, cell) == 0.0f);
    CHECK_NEAR(alvis_inset_depth(0.5f * cell, cell), 0.25f * cell, 1e-7);
    CHECK_NEAR(alvis_inset_depth(0.75f * cell, cell), 0.5f * cell, 1e-7);
    CHECK_NEAR(alvis_inset_depth(2.0f * cell, cell), 0.5f * cell, 1e-7);
    CHECK_NEAR(alvis_inset_depth(40.0f * cell, cell), 0.5f * cell, 1e-7);
    CHECK(alvis_inset_depth(NAN, cell) == 0.0f);
}

static void test_sphere_mitres(void) {
    const float c[3] = {0.2f, 1.0f, -0.3f};
    tsb_reset();
    int m = tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0);
    tsb_sphere(m, c, 0.5f, 64, 32);
    alvis_scene *sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(insets_of(sc) == 1);
    double worst_len = 0, worst_dir = 1;
    static unsigned char used[TSB_MAX_VERTS];
    memset(used, 0, sizeof used);
    for (uint32_t t = 0; t < sc->triangle_count * 3; t++) used[sc->indices[t]] = 1;
    for (uint32_t v = 0; v < sc->vertex_count; v++) {
        if (!used[v]) continue; /* (the builder's spare pole vertices: no face, no mitre) */
        const float *p = sc->positions + v * 3, *d = dirs + v * 3;
        float r[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        float rl = sqrtf(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        float dl = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        float cosang = (r[0] * d[0] + r[1] * d[1] + r[2] * d[2]) / (rl * dl);
        if (fabs(dl - 1.0) > worst_len) worst_len = fabs(dl - 1.0);
        if (cosang < worst_dir) worst_dir = cosang;
    }
    printf("     sphere 64x32: mitre length off 1 by at most %.4f, direction within %.2f degrees\n",
           worst_len, acos(worst_dir) * 180.0 / 3.14159265);
    /* the poles' fans and the flat facets: a few percent at most */
    CHECK(worst_len < 0.02);
    CHECK(worst_dir > cos(3.0 * 3.14159265 / 180.0));
}

static void test_not_moved(void) {
    const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    /* an open box (a cube without one face) and a flat closed sheet */
    tsb_reset();
    int m = tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0);
    {
        float v[8][3];
        for (int i = 0; i < 8; i++)
            for (int k = 0; k < 3; k++) v[i][k] = (i >> k) & 1 ? hi[k] : lo[k];
        tsb_hexahedron(m, v, "open box");
        tsb_scene.triangle_count -= 2; /* its last face dropped */
        tsb_meshes[0].triangle_count -= 2;
    }
    {
        const float p0[3] = {4, 0, 0}, p1[3] = {5, 0, 0}, p3[3] = {4, 1, 0};
        float p2[3] = {5, 1, 0}, n[3] = {0, 0, 1};
        tsb_begin_mesh(m, "sheet"); /* both sides of one quad: closed, encloses nothing */
        uint32_t a = tsb_vertex(p0, n, 0, 0), b = tsb_vertex(p1, n, 0, 0), c = tsb_vertex(p2, n, 0, 0),
                 d = tsb_vertex(p3, n, 0, 0);
        tsb_tri(a, b, c); tsb_tri(a, c, d); tsb_tri(a, c, b); tsb_tri(a, d, c);
        tsb_end_mesh();
    }
    alvis_scene *sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(insets_of(sc) == 0);
    for (uint32_t v = 0; v < sc->vertex_count * 3; v++) CHECK(dirs[v] == 0.0f);
    CHECK(alvis_scene_inset_dirs(sc, scratch, 16, dirs, NULL, NULL) == ALVIS_E_CAPACITY);
}

/* the grid's cells of [lo, hi] in cell units: floor of each end */
static void cell_box(const alvis_voxel_grid *g, const float lo[3], const float hi[3], float in,
                     int b0[3], int b1[3]) {
    for (int k = 0; k < 3; k++) {
        b0[k] = (int)floorf((lo[k] - g->origin[k]) * g->inv_cell + in);
        b1[k] = (int)floorf((hi[k] - g->origin[k]) * g->inv_cell - in);
    }
}

static void set_box(const alvis_voxel_grid *g, int b0[3], int b1[3]) {
    for (int k = 0; k < 3; k++) { b0[k] = 1 << 30; b1[k] = -1; }
    for (int z = 0; z < g->res[2]; z++)
        for (int y = 0; y < g->res[1]; y++)
            for (int x = 0; x < g->res[0]; x++) {
                if (!alvis_voxel_get(g, x, y, z)) continue;
                int c[3] = {x, y, z};
                for (int k = 0; k < 3; k++) {
                    if (c[k] < b0[k]) b0[k] = c[k];
                    if (c[k] > b1[k]) b1[k] = c[k];
                }
            }
}

static uint32_t words[1 << 20];

static void test_cube_voxels(void) {
    /* a 2 m scene (the grid's cell 2 / 62), the cube's low faces 0.7 and its high faces 0.3 of
     * a cell into their cells, so half a cell inward crosses into the next cell on every side */
    const float slo[3] = {0, 0, 0}, shi[3] = {2, 2, 2};
    alvis_voxel_grid g;
    CHECK(alvis_voxel_grid_setup(slo, shi, 64, words, sizeof words / 4, &g) == ALVIS_OK);
    float lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        lo[k] = g.origin[k] + (20.0f + 0.7f + (float)k) * g.cell;
        hi[k] = g.origin[k] + (40.0f + 0.3f) * g.cell;
    }
    tsb_reset();
    int m = tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0);
    tsb_box(m, lo, hi);
    {
        float a[3] = {0, 0, 0}, b[3] = {2, 2, 2};
        tsb_box(m, a, a); /* a degenerate box at each corner fixes the scene's bounds */
        tsb_box(m, b, b);
    }
    alvis_scene *sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, 64, words, sizeof words / 4, &g) == ALVIS_OK);
    CHECK(insets_of(sc) >= 1);
    for (int inset = 0; inset < 2; inset++) {
        alvis_scene s2 = *sc;
        int want0[3], want1[3], got0[3], got1[3];
        g.thin = 1;
        alvis_voxel_clear(&g);
        if (inset) {
            alvis_scene_inset_apply(sc, dirs, thick, g.cell, moved);
            s2.positions = moved;
        }
        CHECK(alvis_voxelize_triangles(&g, &s2, 0, 12) == ALVIS_OK); /* the cube alone */
        cell_box(&g, lo, hi, inset ? ALVIS_VOXEL_INSET_CELLS : 0.0f, want0, want1);
        set_box(&g, got0, got1);
        printf("     cube %s: cells x %d..%d y %d..%d z %d..%d (closed form %d..%d %d..%d %d..%d)\n",
               inset ? "inset half a cell" : "at its surface", got0[0], got1[0], got0[1], got1[1],
               got0[2], got1[2], want0[0], want1[0], want0[1], want1[1], want0[2], want1[2]);
        for (int k = 0; k < 3; k++) {
            CHECK(got0[k] == want0[k]);
            CHECK(got1[k] == want1[k]);
        }
    }
}

/* a turned cube, inset: flood the empty cells 6-connected from the grid's corner; no cell
 * whose centre is over a cell deep inside the cube may be reached (the shell is closed) */
static unsigned char seen[64 * 64 * 64];
static int queue[64 * 64 * 64];

/* how deep cell (x, y, z)'s centre lies inside the unit cube at c turned by a (about y) then b
 * (about x): its distance to the nearest face in the cube's frame (negative outside) */
static float turned_depth(const alvis_voxel_grid *g, int x, int y, int z, const float c[3], float a,
                          float b) {
    float p[3] = {g->origin[0] + ((float)x + 0.5f) * g->cell - c[0],
                  g->origin[1] + ((float)y + 0.5f) * g->cell - c[1],
                  g->origin[2] + ((float)z + 0.5f) * g->cell - c[2]};
    float y1 = cosf(b) * p[1] + sinf(b) * p[2], z1 = -sinf(b) * p[1] + cosf(b) * p[2];
    float q[3] = {cosf(a) * p[0] - sinf(a) * z1, y1, sinf(a) * p[0] + cosf(a) * z1};
    return 0.5f - fmaxf(fabsf(q[0]), fmaxf(fabsf(q[1]), fabsf(q[2])));
}

static void test_turned_cube_closed(void) {
    float v[8][3];
    const float c[3] = {1.0f, 1.0f, 1.0f}, a = 0.61f, b = 0.37f;
    for (int i = 0; i < 8; i++) {
        float q[3] = {i & 1 ? 0.5f : -0.5f, i & 2 ? 0.5f : -0.5f, i & 4 ? 0.5f : -0.5f};
        float x1 = cosf(a) * q[0] + sinf(a) * q[2], z1 = -sinf(a) * q[0] + cosf(a) * q[2];
        v[i][0] = c[0] + x1;
        v[i][1] = c[1] + cosf(b) * q[1] - sinf(b) * z1;
        v[i][2] = c[2] + sinf(b) * q[1] + cosf(b) * z1;
    }
    tsb_reset();
    int m = tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0);
    tsb_hexahedron(m, v, "turned cube");
    {
        float p0[3] = {0, 0, 0}, p1[3] = {2, 2, 2};
        tsb_box(m, p0, p0);
        tsb_box(m, p1, p1);
    }
    alvis_scene *sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    alvis_voxel_grid g;
    CHECK(alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, 64, words, sizeof words / 4, &g) == ALVIS_OK);
    CHECK(g.res[0] <= 64 && g.res[1] <= 64 && g.res[2] <= 64);
    CHECK(insets_of(sc) >= 1);
    alvis_scene_inset_apply(sc, dirs, thick, g.cell, moved);
    alvis_scene s2 = *sc;
    s2.positions = moved;
    g.thin = 1;
    alvis_voxel_clear(&g);
    CHECK(alvis_voxelize_triangles(&g, &s2, 0, 12) == ALVIS_OK);
    int rx = g.res[0], ry = g.res[1], rz = g.res[2], head = 0, tail = 0, deep = 0, reached = 0;
    memset(seen, 0, sizeof seen);
    queue[tail++] = 0;
    seen[0] = 1;
    while (head < tail) {
        int id = queue[head++], x = id % rx, y = (id / rx) % ry, z = id / (rx * ry);
        if (turned_depth(&g, x, y, z, c, a, b) > g.cell) reached++;
        static const int N[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        for (int n = 0; n < 6; n++) {
            int X = x + N[n][0], Y = y + N[n][1], Z = z + N[n][2];
            if (X < 0 || Y < 0 || Z < 0 || X >= rx || Y >= ry || Z >= rz) continue;
            int j = (Z * ry + Y) * rx + X;
            if (seen[j] || alvis_voxel_get(&g, X, Y, Z)) continue;
            seen[j] = 1;
            queue[tail++] = j;
        }
    }
    for (int z = 0; z < rz; z++)
        for (int y = 0; y < ry; y++)
            for (int x = 0; x < rx; x++) deep += turned_depth(&g, x, y, z, c, a, b) > g.cell;
    printf("     turned cube, inset: %d empty cells reached from outside, %d of the %d cells a cell "
           "deep inside\n", tail, reached, deep);
    CHECK(deep > 1000);
    CHECK(reached == 0);
}

int main(void) {
    RUN(test_cube_mitres);
    RUN(test_depth_ramp);
    RUN(test_sphere_mitres);
    RUN(test_not_moved);
    RUN(test_cube_voxels);
    RUN(test_turned_cube_closed);
    TEST_MAIN_END();
}
