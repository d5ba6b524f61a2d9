/* Unit tests: coarse grid reduction, light clusters, near-occupied mask, and the coarse
 * classification's identity: the classified query returns exactly the full fine march on
 * many random segments in a room, a thin-wall and a sphere scene; UNOCCLUDED is common in
 * the open room and saves fine steps. The fast pair test is never UNOCCLUDED where the
 * original (alvis_coarse_classify_pair_reference) is PARTIAL, on the test scenes and on
 * random scenes, and the cell-range entry point assembles the same classes. The classes over
 * whole scenes at 256 and 512 voxels (a sample of the masked cells at 512) are bit for bit
 * those of the code before the hierarchical descent (coarse_old.h, kept verbatim). */
#include "alvis_voxel.h"
#include "harness.h"
#include "scene_builder.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "coarse_old.h"

#define RES 64
static uint32_t fine_words[RES * RES * (RES / 32) * 2];
static uint32_t scratch_words[RES * RES * (RES / 32) * 2];
static uint8_t cflags[32 * 32 * 32], cmask[32 * 32 * 32];
static uint32_t classes[32 * 32 * 32 * 16 / 16 + 16];

static uint32_t rng_state = 777u;
static double rnd(void) {
    rng_state = rng_state * 1664525u + 1013904223u;
    return (double)(rng_state >> 8) / 16777216.0;
}

/* ---------------------------------------------------------------- scenes */

static alvis_scene *room_scene(void) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    float w0[3] = {-2, 0, -2}, w1[3] = {2, 0, -2}, w3[3] = {-2, 3, -2};
    float l0[3] = {-0.8f, 1, -1.8f}, l1[3] = {0.8f, 1, -1.8f}, l3[3] = {-0.8f, 1.9f, -1.8f};
    float b0[3] = {-1.2f, 0, -0.5f}, b1[3] = {-0.6f, 0.6f, 0.1f};
    float c0[3] = {0.4f, 0, 0.2f}, c1[3] = {1.0f, 0.9f, 0.8f};
    float eye[3] = {0, 1.5f, 4}, at[3] = {0, 1, 0};
    int m, e;
    tsb_reset();
    m = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    e = tsb_material(0, 0, 0, 4, 4, 4, 0);
    tsb_quad(m, f0, f1, f3);
    tsb_quad(m, w0, w1, w3);
    tsb_quad(e, l0, l1, l3);
    tsb_box(m, b0, b1);
    tsb_box(m, c0, c1);
    tsb_look_at(eye, at, 0.8f);
    return tsb_finish();
}

/* floor, a zero-thickness partition and a two-sided light facing +-x */
static alvis_scene *wall_scene(void) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    float p0[3] = {-0.5f, 0, -1}, p1[3] = {-0.5f, 0, 1}, p3[3] = {-0.5f, 1.2f, -1};
    float q0[3] = {0.7f, 0.2f, 0.5f}, q1[3] = {0.7f, 0.2f, -0.5f}, q3[3] = {0.7f, 0.6f, 0.5f};
    float l0[3] = {-1.5f, 0.5f, 0.6f}, l1[3] = {-1.5f, 0.5f, -0.6f}, l3[3] = {-1.5f, 1.5f, 0.6f};
    int m, e;
    tsb_reset();
    m = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    e = tsb_material(0, 0, 0, 4, 4, 4, 1);
    tsb_quad(m, f0, f1, f3);
    tsb_quad(m, p0, p1, p3);
    tsb_quad(m, q0, q1, q3);
    tsb_quad(e, l0, l1, l3);
    return tsb_finish();
}

static alvis_scene *sphere_scene(void) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    float l0[3] = {-0.5f, 2, 0.5f}, l1[3] = {0.5f, 2, 0.5f}, l3[3] = {-0.5f, 2, -0.5f};
    float s0[3] = {-0.6f, 0.5f, 0.2f}, s1[3] = {0.7f, 0.9f, -0.4f};
    int m, e;
    tsb_reset();
    m = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    e = tsb_material(0, 0, 0, 4, 4, 4, 0);
    tsb_quad(m, f0, f1, f3);
    tsb_quad(e, l0, l3, l1); /* facing down */
    tsb_sphere(m, s0, 0.45f, 24, 12);
    tsb_sphere(m, s1, 0.3f, 16, 8);
    return tsb_finish();
}

typedef struct world {
    alvis_scene *sc;
    alvis_voxel_grid g;
    alvis_coarse_grid c;
    uint32_t clusters;
    size_t masked, unoccluded;
} world;

static int build_world(alvis_scene *sc, int factor, world *w) {
    unsigned char solid[TSB_MAX_MESHES];
    static unsigned char edge_scratch[1 << 20];
    uint32_t m;
    size_t i;
    float eps;
    w->sc = sc;
    if (!sc) return 0;
    for (m = 0; m < sc->mesh_count; m++) {
        int closed = 0;
        alvis_mesh_is_closed(sc, m, 1e-4f, edge_scratch, sizeof edge_scratch, &closed);
        solid[m] = (unsigned char)closed;
    }
    if (alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, RES, fine_words,
                               sizeof fine_words / 4, &w->g) != ALVIS_OK)
        return 0;
    if (alvis_voxelize_scene(&w->g, sc, solid, scratch_words, sizeof scratch_words / 4) != ALVIS_OK)
        return 0;
    if (alvis_coarse_build(&w->g, factor, cflags, sizeof cflags, &w->c) != ALVIS_OK) return 0;
    alvis_coarse_mask_near_occupied(&w->c, cmask);
    for (i = 0, w->masked = 0; i < w->c.cell_count; i++) w->masked += cmask[i];
    w->clusters = sc->light_count * 16;
    eps = (float)ALVIS_VOXEL_OFFSET_CELLS * w->g.cell;
    return alvis_coarse_classify(&w->g, &w->c, sc->lights, sc->light_count, 4, 4, eps, cmask,
                                 classes, sizeof classes / 4, &w->unoccluded) == ALVIS_OK;
}

/* Random receivers on the scene's surfaces (and random points in the grid) toward random
 * points on the light: classified answer == full march. Returns mismatches. */
static int identity_check(const world *w, int n, double *steps_full, double *steps_cls) {
    const alvis_scene *sc = w->sc;
    const alvis_light *l = &sc->lights[0];
    float eps = (float)ALVIS_VOXEL_OFFSET_CELLS * w->g.cell;
    int i, bad = 0;
    *steps_full = *steps_cls = 0;
    for (i = 0; i < n; i++) {
        float x[3], nx[3], y[3], ny[3], a[3], b[3], s = (float)rnd(), t = (float)rnd(), side;
        int k, full, cls;
        uint32_t sf, scl, cluster = (uint32_t)alvis_light_cluster(4, 4, s, t);
        for (k = 0; k < 3; k++) y[k] = l->origin[k] + s * l->edge_s[k] + t * l->edge_t[k];
        if (i % 4 != 3) { /* a point on a random occluding triangle */
            uint32_t tri = (uint32_t)(rnd() * sc->triangle_count);
            const float *p0, *p1, *p2;
            float u = (float)rnd(), v = (float)rnd(), e1[3], e2[3], len, toL = 0;
            if (alvis_material_is_emissive(&sc->materials[sc->meshes[sc->tri_mesh[tri]].material]))
                continue;
            if (u + v > 1) { u = 1 - u; v = 1 - v; }
            p0 = sc->positions + 3 * sc->indices[3 * tri];
            p1 = sc->positions + 3 * sc->indices[3 * tri + 1];
            p2 = sc->positions + 3 * sc->indices[3 * tri + 2];
            for (k = 0; k < 3; k++) {
                x[k] = p0[k] + u * (p1[k] - p0[k]) + v * (p2[k] - p0[k]);
                e1[k] = p1[k] - p0[k];
                e2[k] = p2[k] - p0[k];
            }
            nx[0] = e1[1] * e2[2] - e1[2] * e2[1];
            nx[1] = e1[2] * e2[0] - e1[0] * e2[2];
            nx[2] = e1[0] * e2[1] - e1[1] * e2[0];
            len = sqrtf(nx[0] * nx[0] + nx[1] * nx[1] + nx[2] * nx[2]);
            if (!(len > 0)) continue;
            for (k = 0; k < 3; k++) { nx[k] /= len; toL += nx[k] * (y[k] - x[k]); }
            if (toL < 0) for (k = 0; k < 3; k++) nx[k] = -nx[k];
        } else { /* anywhere in the grid */
            for (k = 0; k < 3; k++) {
                x[k] = w->g.origin[k] + (float)rnd() * (float)w->g.res[k] * w->g.cell;
                nx[k] = 0;
            }
        }
        side = 0;
        for (k = 0; k < 3; k++) side += l->normal[k] * (x[k] - y[k]);
        if (!l->two_sided && side <= 0) continue; /* behind a one-sided light */
        for (k = 0; k < 3; k++) ny[k] = side >= 0 ? l->normal[k] : -l->normal[k];
        alvis_voxel_segment_endpoints(x, nx, y, ny, eps, a, b);
        full = !alvis_voxel_segment_blocked(&w->g, a, b, &sf);
        cls = alvis_voxel_visible_classified(&w->g, &w->c, classes, w->clusters, a, b, cluster, &scl);
        if (full != cls) bad++;
        *steps_full += sf;
        *steps_cls += scl;
    }
    return bad;
}

/* a uniformly anywhere in UNOCCLUDED cells, b anywhere on the pushed cluster rectangle */
static int identity_in_cells(const world *w, int n, int *tested) {
    const alvis_light *l = &w->sc->lights[0];
    float eps = (float)ALVIS_VOXEL_OFFSET_CELLS * w->g.cell;
    int i, bad = 0, f = w->c.factor;
    *tested = 0;
    for (i = 0; i < n * 50 && *tested < n; i++) {
        size_t c = (size_t)(rnd() * (double)w->c.cell_count);
        uint32_t k = (uint32_t)(rnd() * 16);
        int C[3], q;
        if (!cmask[c] || alvis_vis_class_get(classes, c * w->clusters + k) != ALVIS_VIS_UNOCCLUDED)
            continue;
        C[0] = (int)(c % (size_t)w->c.res[0]);
        C[1] = (int)(c / (size_t)w->c.res[0] % (size_t)w->c.res[1]);
        C[2] = (int)(c / ((size_t)w->c.res[0] * (size_t)w->c.res[1]));
        for (q = 0; q < 8; q++) {
            float a[3], b[3], s = ((float)(k % 4) + (float)rnd()) / 4.0f,
                              t = ((float)(k / 4) + (float)rnd()) / 4.0f;
            int j, full, cls, v[3];
            float sg = (l->two_sided && (q & 1)) ? -1.0f : 1.0f;
            for (j = 0; j < 3; j++) {
                a[j] = w->g.origin[j] + ((float)(C[j] * f) + (float)rnd() * (float)f) * w->g.cell;
                b[j] = l->origin[j] + s * l->edge_s[j] + t * l->edge_t[j] + sg * l->normal[j] * eps;
            }
            if (!alvis_voxel_of_point(&w->g, a, v) || v[0] / f != C[0] || v[1] / f != C[1] ||
                v[2] / f != C[2])
                continue;
            full = !alvis_voxel_segment_blocked(&w->g, a, b, NULL);
            cls = alvis_voxel_visible_classified(&w->g, &w->c, classes, w->clusters, a, b, k, NULL);
            if (full != cls) bad++;
            (*tested)++;
        }
    }
    return bad;
}


/* every masked pair of the world: fast class vs the reference; returns pairs where the fast
 * test is UNOCCLUDED and the reference PARTIAL (must be 0); *looser = the other way round */
static size_t compare_reference(const world *w, int kx, int ky, size_t *pairs, size_t *looser) {
    float eps = (float)ALVIS_VOXEL_OFFSET_CELLS * w->g.cell;
    size_t c, bad = 0;
    uint32_t li;
    *pairs = *looser = 0;
    for (c = 0; c < w->c.cell_count; c++) {
        if (!cmask[c]) continue;
        for (li = 0; li < w->sc->light_count; li++) {
            int cx, cy;
            for (cy = 0; cy < ky; cy++)
                for (cx = 0; cx < kx; cx++) {
                    float s0 = (float)cx / (float)kx, t0 = (float)cy / (float)ky,
                          s1 = (float)(cx + 1) / (float)kx, t1 = (float)(cy + 1) / (float)ky;
                    const alvis_light *l = &w->sc->lights[li];
                    unsigned r = alvis_coarse_classify_pair_reference(&w->g, &w->c, c, l, s0, t0,
                                                                      s1, t1, eps, NULL);
                    unsigned f = alvis_coarse_classify_pair(&w->g, &w->c, c, l, s0, t0, s1, t1,
                                                            eps, NULL);
                    uint32_t k = li * (uint32_t)(kx * ky) + (uint32_t)(cy * kx + cx);
                    /* the whole-grid entry point (block bitmap path) agrees with the pair one */
                    if (kx == 4 && ky == 4 &&
                        alvis_vis_class_get(classes, c * w->clusters + k) != f)
                        bad++;
                    if (f == ALVIS_VIS_UNOCCLUDED && r != ALVIS_VIS_UNOCCLUDED) bad++;
                    if (f != ALVIS_VIS_UNOCCLUDED && r == ALVIS_VIS_UNOCCLUDED) (*looser)++;
                    (*pairs)++;
                }
        }
    }
    return bad;
}

static void test_fast_vs_reference_scenes(void) {
    world w;
    size_t pairs, looser;
    CHECK(build_world(room_scene(), 4, &w));
    CHECK(compare_reference(&w, 4, 4, &pairs, &looser) == 0);
    CHECK(pairs == w.masked * 16);
    CHECK(looser == 0); /* the margins never change a class here */
    CHECK(build_world(wall_scene(), 2, &w));
    CHECK(compare_reference(&w, 4, 4, &pairs, &looser) == 0);
    CHECK(looser == 0);
    CHECK(build_world(sphere_scene(), 8, &w));
    CHECK(compare_reference(&w, 4, 4, &pairs, &looser) == 0);
    CHECK(looser == 0);
}

/* random boxes, thin quads and one light of random orientation, size and sidedness */
static alvis_scene *random_scene(void) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    int m, e, i, k, n = 2 + (int)(rnd() * 5);
    tsb_reset();
    m = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    e = tsb_material(0, 0, 0, 4, 4, 4, rnd() < 0.5);
    tsb_quad(m, f0, f1, f3);
    for (i = 0; i < n; i++) {
        float a[3], b[3], c[3];
        for (k = 0; k < 3; k++) {
            a[k] = (float)(k == 1 ? rnd() * 1.5 : rnd() * 3.6 - 1.8);
            b[k] = a[k] + (float)(0.05 + rnd() * 0.7);
            c[k] = a[k] + (float)(rnd() * 1.2 - 0.6);
        }
        if (rnd() < 0.5) {
            tsb_box(m, a, b);
        } else {
            b[1] = a[1];
            tsb_quad(m, a, b, c);
        }
    }
    {
        float p0[3], p1[3], p3[3];
        for (k = 0; k < 3; k++) {
            p0[k] = (float)(k == 1 ? 0.3 + rnd() * 1.7 : rnd() * 3.0 - 1.5);
            p1[k] = p0[k] + (float)(rnd() * 1.2 - 0.6);
            p3[k] = p0[k] + (float)(rnd() * 1.2 - 0.6);
        }
        tsb_quad(e, p0, p1, p3);
    }
    return tsb_finish();
}

static void test_fast_vs_reference_random(void) {
    int sc, bad = 0, built = 0, two = 0;
    size_t pairs_all = 0, looser_all = 0;
    for (sc = 0; sc < 12; sc++) {
        world w;
        size_t pairs, looser;
        int f = 2 << (sc % 3);
        alvis_scene *s = random_scene();
        if (!s || s->light_count != 1 || !build_world(s, f, &w)) continue;
        built++;
        two += w.sc->lights[0].two_sided;
        bad += (int)compare_reference(&w, 3 + sc % 2, 2 + sc % 3, &pairs, &looser);
        pairs_all += pairs;
        looser_all += looser;
    }
    printf("random scenes: %d, %zu pairs, fast PARTIAL where the reference is UNOCCLUDED: %zu\n",
           built, pairs_all, looser_all);
    CHECK(built >= 10);
    CHECK(two >= 2 && two <= built - 2);
    CHECK(bad == 0);
    CHECK(pairs_all > 20000);
    CHECK((double)looser_all <= 1e-3 * (double)pairs_all);
}

static void test_classify_range(void) {
    static uint32_t whole[sizeof classes / 4];
    world w;
    size_t n, u, total = 0, c, cells, cuts[4], i, bad = 0;
    float eps;
    CHECK(build_world(sphere_scene(), 4, &w));
    memcpy(whole, classes, sizeof whole);
    eps = (float)ALVIS_VOXEL_OFFSET_CELLS * w.g.cell;
    cells = w.c.cell_count;
    /* ragged split points (words shared between ranges are fine sequentially) */
    cuts[0] = 0; cuts[1] = cells / 3 + 1; cuts[2] = 2 * cells / 3 + 5; cuts[3] = cells;
    memset(classes, 0xff, sizeof classes); /* 3 = a value classify never writes */
    for (i = 0; i < 3; i++) {
        CHECK(alvis_coarse_classify_range(&w.g, &w.c, w.sc->lights, 1, 4, 4, eps, cmask, cuts[i],
                                          cuts[i + 1], classes, sizeof classes / 4, &u) ==
              ALVIS_OK);
        total += u;
    }
    for (c = 0; c < cells * 16; c++)
        if (alvis_vis_class_get(classes, c) != alvis_vis_class_get(whole, c)) bad++;
    CHECK(bad == 0);
    CHECK(total == w.unoccluded);
    /* errors and the empty range */
    CHECK(alvis_coarse_classify_range(&w.g, &w.c, w.sc->lights, 1, 4, 4, eps, cmask, 5, 4,
                                      classes, sizeof classes / 4, &u) == ALVIS_E_ARGUMENT);
    CHECK(alvis_coarse_classify_range(&w.g, &w.c, w.sc->lights, 1, 4, 4, eps, cmask, 0,
                                      cells + 1, classes, sizeof classes / 4, &u) ==
          ALVIS_E_ARGUMENT);
    CHECK(alvis_coarse_classify_range(&w.g, &w.c, w.sc->lights, 1, 4, 4, eps, cmask, 0, cells,
                                      classes, 3, &u) == ALVIS_E_CAPACITY);
    memset(classes, 0xff, sizeof classes);
    n = 7;
    CHECK(alvis_coarse_classify_range(&w.g, &w.c, w.sc->lights, 1, 4, 4, eps, cmask, n, n,
                                      classes, sizeof classes / 4, &u) == ALVIS_OK);
    CHECK(u == 0 && classes[0] == 0xffffffffu);
    memcpy(classes, whole, sizeof whole);
}

/* ---------------------------------------------------------------- tests */

static void test_coarse_build(void) {
    alvis_voxel_grid g;
    alvis_coarse_grid c;
    float lo[3] = {0, 0, 0}, hi[3] = {1, 0.6f, 0.9f};
    int f, x, y, z, bad = 0;
    CHECK(alvis_voxel_grid_setup(lo, hi, 45, fine_words, sizeof fine_words / 4, &g) == ALVIS_OK);
    alvis_voxel_clear(&g);
    for (z = 0; z < g.res[2]; z++)
        for (y = 0; y < g.res[1]; y++)
            for (x = 0; x < g.res[0]; x++)
                if (rnd() < 0.02 || (x < 8 && y < 8 && z < 8)) alvis_voxel_set(&g, x, y, z);
    CHECK(alvis_coarse_build(&g, 3, cflags, sizeof cflags, &c) == ALVIS_E_ARGUMENT);
    CHECK(alvis_coarse_build(&g, 4, cflags, 10, &c) == ALVIS_E_CAPACITY);
    CHECK(alvis_coarse_cell_count(&g, 5) == 0);
    for (f = 2; f <= 8; f *= 2) {
        CHECK(alvis_coarse_build(&g, f, cflags, sizeof cflags, &c) == ALVIS_OK);
        CHECK(c.res[0] == (g.res[0] + f - 1) / f && c.res[2] == g.res[2] / f);
        CHECK(c.cell_count == alvis_coarse_cell_count(&g, f));
        for (z = 0; z < c.res[2]; z++)
            for (y = 0; y < c.res[1]; y++)
                for (x = 0; x < c.res[0]; x++) {
                    int any = 0, all = 1, i, j, k;
                    unsigned want, got;
                    for (k = z * f; k < z * f + f; k++)
                        for (j = y * f; j < y * f + f; j++)
                            for (i = x * f; i < x * f + f; i++) {
                                int s = alvis_voxel_get(&g, i, j, k);
                                any |= s;
                                all &= s;
                            }
                    want = (any ? ALVIS_COARSE_ANY : 0u) | (all ? ALVIS_COARSE_ALL : 0u);
                    got = cflags[((size_t)z * c.res[1] + y) * c.res[0] + x];
                    if (want != got) bad++;
                }
        CHECK(cflags[0] == (ALVIS_COARSE_ANY | ALVIS_COARSE_ALL));
    }
    CHECK(bad == 0);
}

static void test_clusters(void) {
    CHECK(alvis_light_cluster(4, 4, 0.0f, 0.0f) == 0);
    CHECK(alvis_light_cluster(4, 4, 0.3f, 0.0f) == 1);
    CHECK(alvis_light_cluster(4, 4, 0.3f, 0.6f) == 9);
    CHECK(alvis_light_cluster(4, 4, 1.0f, 1.0f) == 15);
    CHECK(alvis_light_cluster(4, 4, -0.2f, 7.0f) == 12);
    CHECK(alvis_light_cluster(4, 4, NAN, 0.5f) == 0);
    CHECK(alvis_light_cluster(0, 4, 0.5f, 0.5f) == 0);
    CHECK(alvis_light_cluster(3, 2, 0.99f, 0.5f) == 5);
    CHECK(alvis_vis_class_words(10, 16) == 10);
    CHECK(alvis_vis_class_words(1, 3) == 1);
}

static void test_mask(void) {
    alvis_coarse_grid c;
    uint8_t fl[5 * 4 * 3], mk[5 * 4 * 3];
    int x, y, z, bad = 0;
    memset(fl, 0, sizeof fl);
    c.factor = 4;
    c.res[0] = 5; c.res[1] = 4; c.res[2] = 3;
    c.flags = fl;
    c.cell_count = 60;
    fl[(1 * 4 + 2) * 5 + 0] = ALVIS_COARSE_ANY; /* (0, 2, 1) */
    alvis_coarse_mask_near_occupied(&c, mk);
    for (z = 0; z < 3; z++)
        for (y = 0; y < 4; y++)
            for (x = 0; x < 5; x++) {
                int want = x <= 1 && y >= 1 && y <= 3;
                if (mk[(z * 4 + y) * 5 + x] != want) bad++;
            }
    CHECK(bad == 0);
}

static void test_classify_errors(void) {
    world w;
    CHECK(build_world(room_scene(), 4, &w));
    CHECK(alvis_coarse_classify(&w.g, &w.c, w.sc->lights, 1, 0, 4, 0.01f, cmask, classes,
                                sizeof classes / 4, NULL) == ALVIS_E_ARGUMENT);
    CHECK(alvis_coarse_classify(&w.g, &w.c, w.sc->lights, 1, 4, 4, NAN, cmask, classes,
                                sizeof classes / 4, NULL) == ALVIS_E_ARGUMENT);
    CHECK(alvis_coarse_classify(&w.g, &w.c, w.sc->lights, 1, 4, 4, 0.01f, cmask, classes, 5,
                                NULL) == ALVIS_E_CAPACITY);
    /* non-finite and out-of-grid queries fall back to the full march */
    {
        float a[3] = {NAN, 1, 1}, b[3] = {0, 1, 0}, o[3] = {50, 50, 50};
        CHECK(alvis_voxel_visible_classified(&w.g, &w.c, classes, w.clusters, a, b, 0, NULL) == 1);
        CHECK(alvis_voxel_visible_classified(&w.g, &w.c, classes, w.clusters, o, b, 0, NULL) ==
              !alvis_voxel_segment_blocked(&w.g, o, b, NULL));
        a[0] = 0;
        CHECK(alvis_voxel_visible_classified(&w.g, &w.c, classes, w.clusters, a, b, 999, NULL) ==
              !alvis_voxel_segment_blocked(&w.g, a, b, NULL));
    }
}

static void test_identity_room(void) {
    world w;
    double sf, sc;
    int tested;
    CHECK(build_world(room_scene(), 4, &w));
    CHECK(identity_check(&w, 20000, &sf, &sc) == 0);
    CHECK(identity_in_cells(&w, 3000, &tested) == 0);
    CHECK(tested >= 3000);
    /* an open room: most pairs near surfaces are unoccluded, and the march gets shorter */
    printf("room: %zu masked cells x %u clusters, %.1f%% unoccluded, fine steps saved %.1f%%\n",
           w.masked, w.clusters, 100.0 * (double)w.unoccluded / ((double)w.masked * w.clusters),
           100.0 * (1.0 - sc / sf));
    CHECK((double)w.unoccluded > 0.3 * (double)w.masked * w.clusters);
    CHECK(sc < 0.8 * sf);
}

static void test_identity_walls(void) {
    world w;
    double sf, sc;
    int tested, f;
    for (f = 2; f <= 8; f *= 2) {
        CHECK(build_world(wall_scene(), f, &w));
        CHECK(w.sc->lights[0].two_sided == 1);
        CHECK(identity_check(&w, 6000, &sf, &sc) == 0);
        CHECK(identity_in_cells(&w, 1500, &tested) == 0);
        CHECK(w.unoccluded > 0);
    }
}

static void test_identity_spheres(void) {
    world w;
    double sf, sc;
    int tested;
    CHECK(build_world(sphere_scene(), 4, &w));
    CHECK(identity_check(&w, 10000, &sf, &sc) == 0);
    CHECK(identity_in_cells(&w, 1500, &tested) == 0);
    CHECK(w.unoccluded > 0);
    /* the solid fill made the sphere interiors occupied: a coarse cell at a centre is ALL */
    {
        float p[3] = {-0.6f, 0.5f, 0.2f};
        int v[3];
        CHECK(alvis_voxel_of_point(&w.g, p, v));
        CHECK(w.c.flags[((size_t)(v[2] / 4) * w.c.res[1] + (size_t)(v[1] / 4)) * w.c.res[0] +
                        (size_t)(v[0] / 4)] == (ALVIS_COARSE_ANY | ALVIS_COARSE_ALL));
    }
}

/* ---------------------------------------------------------------- against the old code */

/* Classes of alvis_coarse_classify_range == those of the flat loop it replaced
 * (old_coarse_classify_range), on a scene at `res` voxels, every `stride`-th masked cell (the
 * others unmasked: both write PARTIAL), kx x ky clusters, the scene's lights plus a copy of
 * light 0 moved and turned (a second light). Returns the differing pairs; *unocc = the
 * UNOCCLUDED pairs, *pairs = the classified pairs. */
static size_t old_vs_new(alvis_scene *sc, int res, int factor, int stride, int kx, int ky,
                         size_t *unocc, size_t *pairs) {
    size_t words = (size_t)res * (size_t)res * (size_t)((res + 31) / 32), cells, cw, k, un_old,
           un_new, masked = 0, diff = 0;
    uint32_t *fine = calloc(words, 4), *scratch = calloc(words, 4), *c_old, *c_new, clusters;
    unsigned char solid[TSB_MAX_MESHES];
    static unsigned char edge_scratch[1 << 20];
    uint8_t *flags, *mask;
    alvis_light lights[4];
    alvis_voxel_grid g;
    alvis_coarse_grid c;
    uint32_t m, nl;
    float eps;
    *unocc = *pairs = 0;
    if (!sc || !fine || !scratch) return 1;
    for (m = 0; m < sc->mesh_count; m++) {
        int closed = 0;
        alvis_mesh_is_closed(sc, m, 1e-4f, edge_scratch, sizeof edge_scratch, &closed);
        solid[m] = (unsigned char)closed;
    }
    if (alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, res, fine, words, &g) != ALVIS_OK ||
        alvis_voxelize_scene(&g, sc, solid, scratch, words) != ALVIS_OK)
        return 1;
    free(scratch);
    nl = sc->light_count < 3 ? sc->light_count : 3;
    memcpy(lights, sc->lights, nl * sizeof *lights);
    lights[nl] = sc->lights[0]; /* moved and turned: edges swapped, the normal flipped */
    for (k = 0; k < 3; k++) {
        float t = lights[nl].edge_s[k];
        lights[nl].origin[k] += 0.3f * lights[nl].edge_t[k] - 0.2f * lights[nl].normal[k];
        lights[nl].edge_s[k] = lights[nl].edge_t[k];
        lights[nl].edge_t[k] = t;
        lights[nl].normal[k] = -lights[nl].normal[k];
    }
    nl++;
    clusters = nl * (uint32_t)(kx * ky);
    cells = alvis_coarse_cell_count(&g, factor);
    flags = malloc(cells);
    mask = malloc(cells);
    cw = alvis_vis_class_words(cells, clusters);
    c_old = malloc(cw * 4);
    c_new = malloc(cw * 4);
    if (!flags || !mask || !c_old || !c_new ||
        alvis_coarse_build(&g, factor, flags, cells, &c) != ALVIS_OK)
        return 1;
    alvis_coarse_mask_near_occupied(&c, mask);
    for (k = 0; k < cells; k++)
        if (mask[k] && masked++ % (size_t)stride) mask[k] = 0;
    for (k = 0; k < cells; k++) *pairs += mask[k] ? clusters : 0;
    memset(c_old, 0x55, cw * 4);
    memset(c_new, 0xaa, cw * 4);
    eps = (float)ALVIS_VOXEL_OFFSET_CELLS * g.cell;
    if (old_coarse_classify_range(&g, &c, lights, nl, kx, ky, eps, mask, 0, cells, c_old, cw,
                                  &un_old) != ALVIS_OK ||
        alvis_coarse_classify_range(&g, &c, lights, nl, kx, ky, eps, mask, 0, cells, c_new, cw,
                                    &un_new) != ALVIS_OK)
        return 1;
    for (k = 0; k < cells * clusters; k++)
        diff += alvis_vis_class_get(c_old, k) != alvis_vis_class_get(c_new, k);
    *unocc = un_new;
    if (un_old != un_new && !diff) diff = 1;
    printf("  %d voxels, factor %d, %ux%u clusters x %u lights: %zu pairs, %.1f%% unoccluded, "
           "%zu differ\n",
           res, factor, (unsigned)kx, (unsigned)ky, (unsigned)nl, *pairs,
           *pairs ? 100.0 * (double)un_new / (double)*pairs : 0.0, diff);
    free(fine);
    free(flags);
    free(mask);
    free(c_old);
    free(c_new);
    return diff;
}

static void test_classes_vs_old(void) {
    static const struct {
        int scene, res, factor, stride, kx, ky;
    } runs[] = {
        /* strides: every Nth masked cell (the old loop is slow: a stride fit for make test,
         * and for make check-asan's unoptimized build) */
        {0, 256, 4, 5, 4, 4}, {1, 256, 4, 4, 4, 4}, {2, 256, 4, 5, 4, 4}, {0, 256, 2, 29, 4, 4},
        {1, 256, 8, 1, 3, 2}, {2, 256, 4, 37, 8, 8}, {0, 512, 4, 97, 4, 4}, {1, 512, 4, 67, 4, 4},
        {2, 512, 8, 23, 4, 4}, {0, 128, 4, 1, 1, 1},
    };
    size_t i;
    for (i = 0; i < sizeof runs / sizeof runs[0]; i++) {
        size_t unocc, pairs;
        alvis_scene *sc = runs[i].scene == 0 ? room_scene()
                          : runs[i].scene == 1 ? wall_scene()
                                               : sphere_scene();
        CHECK(old_vs_new(sc, runs[i].res, runs[i].factor, runs[i].stride, runs[i].kx,
                         runs[i].ky, &unocc, &pairs) == 0);
        /* not a trivial agreement: both classes occur */
        CHECK(pairs > 1000 || runs[i].kx == 1);
        CHECK(unocc > 0 && unocc < pairs);
    }
}

int main(void) {
    RUN(test_coarse_build);
    RUN(test_clusters);
    RUN(test_mask);
    RUN(test_classify_errors);
    RUN(test_identity_room);
    RUN(test_identity_walls);
    RUN(test_identity_spheres);
    RUN(test_fast_vs_reference_scenes);
    RUN(test_fast_vs_reference_random);
    RUN(test_classify_range);
    RUN(test_classes_vs_old);
    TEST_MAIN_END();
}
