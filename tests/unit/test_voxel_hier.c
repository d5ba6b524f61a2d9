/* Unit tests of the occupancy hierarchy (core/voxel_hier.c): the levels against a brute-force
 * OR of the fine voxels, and the hierarchical march against the fine march (the same
 * visibility bit for every segment) on random grids, adversarial segments (block corners,
 * faces, ties, axis-aligned, degenerate) and voxelized test scenes with renderer-like
 * segments (receiver pushed off its surface to a point on the light). */
#include "alvis_render.h"
#include "alvis_voxel.h"
#include "harness.h"
#include "scene_builder.h"

#include <stdlib.h>

static uint32_t words_f[512 * 512 * 16];
static uint32_t words_h[512 * 512 * 4];

static uint32_t rng_state = 777u;
static double rnd(void) { /* [0, 1) */
    rng_state = rng_state * 1664525u + 1013904223u;
    return (double)(rng_state >> 8) / 16777216.0;
}
static int irnd(int n) { return (int)(rnd() * n); }

/* random fill: some solid boxes, some scattered voxels, sometimes nothing at all */
static void random_fill(alvis_voxel_grid *g, int boxes, int singles) {
    int i, x, y, z, k;
    alvis_voxel_clear(g);
    for (i = 0; i < boxes; i++) {
        int lo[3], sz[3];
        for (k = 0; k < 3; k++) {
            lo[k] = irnd(g->res[k]);
            sz[k] = 1 + irnd(g->res[k] / 3 + 1);
        }
        for (z = lo[2]; z < lo[2] + sz[2]; z++)
            for (y = lo[1]; y < lo[1] + sz[1]; y++)
                for (x = lo[0]; x < lo[0] + sz[0]; x++) alvis_voxel_set(g, x, y, z);
    }
    for (i = 0; i < singles; i++) alvis_voxel_set(g, irnd(g->res[0]), irnd(g->res[1]), irnd(g->res[2]));
}

/* brute force: block (x, y, z) of level L has a set fine voxel */
static int brute_level(const alvis_voxel_grid *g, int L, int x, int y, int z) {
    int s = 1 << L, i, j, k;
    for (k = z * s; k < (z + 1) * s; k++)
        for (j = y * s; j < (y + 1) * s; j++)
            for (i = x * s; i < (x + 1) * s; i++)
                if (alvis_voxel_get(g, i, j, k)) return 1;
    return 0;
}

static void test_levels(void) {
    static const float hi[][3] = {{1, 1, 1}, {3, 1.1f, 0.7f}, {0.3f, 2, 1.3f}};
    static const int res[] = {32, 45, 77};
    float lo[3] = {0, 0, 0};
    int t, bad = 0, ones = 0, zeros = 0;
    for (t = 0; t < 3; t++) {
        alvis_voxel_grid g;
        alvis_voxel_hier h;
        int L, x, y, z;
        CHECK(alvis_voxel_grid_setup(lo, hi[t], res[t], words_f, sizeof words_f / 4, &g) ==
              ALVIS_OK);
        random_fill(&g, 3, 40);
        CHECK(alvis_voxel_hier_build(&g, ALVIS_VOXEL_HIER_LEVELS_MAX, words_h,
                                     sizeof words_h / 4, &h) == ALVIS_OK);
        CHECK(h.levels == ALVIS_VOXEL_HIER_LEVELS_MAX);
        for (L = 1; L <= h.levels; L++) {
            CHECK(h.res[L][0] == (g.res[0] + (1 << L) - 1) >> L);
            CHECK(h.res[L][2] == (g.res[2] + (1 << L) - 1) >> L);
            for (z = 0; z < h.res[L][2] + 40; z++) /* past the end reads 0 (bits beyond res) */
                for (y = 0; y < h.res[L][1]; y++)
                    for (x = 0; x < h.res[L][0]; x++) {
                        int want = brute_level(&g, L, x, y, z),
                            got = alvis_voxel_hier_get(&g, &h, L, x, y, z);
                        if (z < ((h.res[L][2] + 31) & ~31) && z >= h.res[L][2]) {
                            /* the unused bits of the last word row are 0 too */
                            uint32_t w = h.words[h.word_offset[L] +
                                                 ((size_t)(z >> 5) * h.res[L][1] + y) * h.res[L][0] + x];
                            if ((w >> (z & 31)) & 1u) bad++;
                        }
                        if (want != got) bad++;
                        if (want) ones++; else zeros++;
                    }
        }
    }
    CHECK(bad == 0);
    CHECK(ones > 100 && zeros > 100);
}

static void test_build_errors(void) {
    alvis_voxel_grid g, z;
    alvis_voxel_hier h;
    float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    size_t need;
    CHECK(alvis_voxel_grid_setup(lo, hi, 64, words_f, sizeof words_f / 4, &g) == ALVIS_OK);
    need = alvis_voxel_hier_layout(&g, 3, &h);
    /* 32^3/32 + 16^3/32... : level 1 is 32 x 32 x 1 word rows */
    CHECK(need == 32 * 32 * 1 + 16 * 16 * 1 + 8 * 8 * 1);
    CHECK(alvis_voxel_hier_build(&g, 3, words_h, need - 1, &h) == ALVIS_E_CAPACITY &&
          h.levels == 0);
    CHECK(alvis_voxel_hier_build(&g, 3, NULL, 0, &h) == ALVIS_E_CAPACITY);
    CHECK(alvis_voxel_hier_build(&g, 0, NULL, 0, &h) == ALVIS_OK && h.levels == 0);
    CHECK(alvis_voxel_hier_layout(&g, 99, &h) > 0 && h.levels == ALVIS_VOXEL_HIER_LEVELS_MAX);
    memset(&z, 0, sizeof z);
    CHECK(alvis_voxel_hier_build(&z, 3, words_h, sizeof words_h / 4, &h) == ALVIS_E_ARGUMENT);
    CHECK(alvis_voxel_hier_layout(&z, 3, &h) == 0);
}

/* a point in voxel units, adversarial: on block corners/faces, voxel centres or random */
static float pick_coord(const alvis_voxel_grid *g, int k, int mode) {
    double u;
    int r = g->res[k];
    switch (mode) {
    case 0: u = -0.3 * r + rnd() * 1.6 * r; break;           /* anywhere, also outside */
    case 1: u = (double)(irnd(r / 8 + 1) * 8); break;         /* an 8-block face */
    case 2: u = (double)(irnd(r / 2 + 1) * 2); break;         /* a 2-block face */
    case 3: u = irnd(r) + 0.5; break;                          /* a voxel centre */
    default: u = (double)irnd(r + 1); break;                   /* a voxel face */
    }
    return (float)((double)g->origin[k] + u * (double)g->cell);
}

/* segments of every kind through g; returns the mismatches, adds steps */
static int compare_marches(const alvis_voxel_grid *g, const alvis_voxel_hier *h, int count,
                           double *fsteps, double *hsteps, int *blocked, uint32_t *worst) {
    int n, bad = 0, k;
    uint32_t cap = 2u * (uint32_t)(g->res[0] + g->res[1] + g->res[2] + 3);
    for (n = 0; n < count; n++) {
        float a[3], b[3];
        int mode = n % 5, want, got;
        uint32_t sf = 0, sh = 0;
        for (k = 0; k < 3; k++) {
            a[k] = pick_coord(g, k, mode);
            b[k] = pick_coord(g, k, (n / 5) % 5);
        }
        switch (n % 9) { /* directions with ties: diagonals, axis-aligned, a == b */
        case 1: for (k = 1; k < 3; k++) b[k] = a[k] + (b[0] - a[0]); break;
        case 2: b[1] = a[1]; b[2] = a[2]; break;
        case 3: b[0] = a[0]; break;
        case 4: b[2] = a[2] + (b[0] - a[0]); b[1] = a[1]; break;
        case 5: if (n % 45 == 5) memcpy(b, a, sizeof b); break;
        case 6: for (k = 0; k < 3; k++) b[k] = a[k] - (float)(1 + irnd(40)) * g->cell * (k == 1 ? -1.0f : 1.0f); break;
        default: break;
        }
        want = alvis_voxel_segment_blocked(g, a, b, &sf);
        got = alvis_voxel_segment_blocked_hier(g, h, a, b, &sh);
        if (want != got) {
            if (bad < 5)
                fprintf(stderr, "  mismatch fine %d hier %d: a %.9g %.9g %.9g b %.9g %.9g %.9g\n",
                        want, got, a[0], a[1], a[2], b[0], b[1], b[2]);
            bad++;
        }
        if (sh > cap) bad++;
        if (worst && sh > *worst) *worst = sh;
        if (want) (*blocked)++;
        *fsteps += sf;
        *hsteps += sh;
        /* the box variant: a random box of voxels */
        if ((n & 3) == 0) {
            int lo[3], hi[3];
            for (k = 0; k < 3; k++) {
                lo[k] = irnd(g->res[k]) - 4;
                hi[k] = lo[k] + irnd(g->res[k]);
            }
            if (alvis_voxel_segment_blocked_box(g, a, b, lo, hi, NULL) !=
                alvis_voxel_segment_blocked_hier_box(g, h, a, b, lo, hi, NULL))
                bad++;
        }
    }
    return bad;
}

static void test_march_random_grids(void) {
    int t, bad = 0, blocked = 0, total = 0;
    double fs = 0, hs = 0;
    uint32_t worst = 0;
    for (t = 0; t < 40; t++) {
        alvis_voxel_grid g;
        alvis_voxel_hier h;
        float lo[3] = {-1, 0, 0.5f}, hi[3];
        int res = 32 + irnd(100), levels = 1 + t % ALVIS_VOXEL_HIER_LEVELS_MAX;
        hi[0] = (float)(0.2 + rnd() * 2); hi[1] = (float)(0.5 + rnd()); hi[2] = (float)(0.6 + rnd());
        CHECK(alvis_voxel_grid_setup(lo, hi, res, words_f, sizeof words_f / 4, &g) == ALVIS_OK);
        random_fill(&g, t % 5 == 4 ? 0 : 2 + t % 5, (t % 3) * 150 * (t % 5));
        CHECK(alvis_voxel_hier_build(&g, levels, words_h, sizeof words_h / 4, &h) == ALVIS_OK);
        bad += compare_marches(&g, &h, 4000, &fs, &hs, &blocked, &worst);
        total += 4000;
    }
    CHECK(bad == 0);
    CHECK(blocked > total / 10 && blocked < total * 9 / 10);
    CHECK(hs < fs); /* it does skip */
    printf("random grids: %d segments, %d blocked, mean steps fine %.1f hier %.1f, worst %u\n",
           total, blocked, fs / total, hs / total, worst);
}

static void test_march_edges(void) {
    alvis_voxel_grid g, z;
    alvis_voxel_hier h, none;
    float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1}, a[3] = {0.5f, 0.5f, 0.5f}, b[3] = {NAN, 0, 0};
    uint32_t steps = 7;
    CHECK(alvis_voxel_grid_setup(lo, hi, 64, words_f, sizeof words_f / 4, &g) == ALVIS_OK);
    alvis_voxel_clear(&g);
    CHECK(alvis_voxel_hier_build(&g, 5, words_h, sizeof words_h / 4, &h) == ALVIS_OK);
    CHECK(alvis_voxel_segment_blocked_hier(&g, &h, a, b, &steps) == 0 && steps == 0);
    /* an empty grid corner to corner: a few jumps, not 190 fine steps */
    a[0] = a[1] = a[2] = 0.001f;
    b[0] = b[1] = b[2] = 0.999f;
    CHECK(alvis_voxel_segment_blocked_hier(&g, &h, a, b, &steps) == 0 && steps < 20);
    CHECK(alvis_voxel_segment_blocked(&g, a, b, &steps) == 0 && steps > 150);
    /* one voxel set in the middle of the diagonal */
    alvis_voxel_set(&g, 32, 32, 32);
    CHECK(alvis_voxel_hier_build(&g, 5, words_h, sizeof words_h / 4, &h) == ALVIS_OK);
    CHECK(alvis_voxel_segment_blocked_hier(&g, &h, a, b, &steps) == 1 && steps < 40);
    /* no levels, NULL: the fine march */
    memset(&none, 0, sizeof none);
    CHECK(alvis_voxel_segment_blocked_hier(&g, &none, a, b, &steps) == 1 && steps > 60);
    CHECK(alvis_voxel_segment_blocked_hier(&g, NULL, a, b, NULL) == 1);
    memset(&z, 0, sizeof z);
    CHECK(alvis_voxel_segment_blocked_hier(&z, &h, a, b, &steps) == 0 && steps == 0);
}

/* ---- test scenes: the room of the bench and a thin-wall box, at several resolutions ---- */

static float lp0[3] = {-0.8f, 1, -1.8f}, lp1[3] = {0.8f, 1, -1.8f}, lp3[3] = {-0.8f, 1.9f, -1.8f};

static void room_build(void) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    float w0[3] = {-2, 0, -2}, w1[3] = {2, 0, -2}, w3[3] = {-2, 3, -2};
    float b0[3] = {-1.2f, 0, -0.5f}, b1[3] = {-0.6f, 0.6f, 0.1f};
    float c0[3] = {0.4f, 0, 0.2f}, c1[3] = {1.0f, 0.9f, 0.8f};
    float p0[3] = {-0.3f, 1.2f, -1.0f}, p1[3] = {0.5f, 1.3f, -0.9f}, p3[3] = {-0.35f, 1.25f, 0.3f};
    int m, e;
    tsb_reset();
    m = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    e = tsb_material(0, 0, 0, 4, 4, 4, 0);
    tsb_quad(m, f0, f1, f3);
    tsb_quad(m, w0, w1, w3);
    tsb_quad(e, lp0, lp1, lp3);
    tsb_box(m, b0, b1);
    tsb_box(m, c0, c1);
    tsb_quad(m, p0, p1, p3); /* a tilted floating panel */
}

static alvis_scene *room(void) {
    room_build();
    return tsb_finish();
}

static void test_march_scene(void) {
    static const int res[] = {64, 128, 256, 512};
    alvis_scene *sc = room();
    int r, bad = 0;
    CHECK(sc != NULL);
    if (!sc) return;
    for (r = 0; r < 4; r++) {
        alvis_voxel_grid g;
        alvis_voxel_hier h;
        int n, count = res[r] >= 256 ? 20000 : 40000, blocked = 0, k;
        double fs = 0, hs = 0;
        float eps;
        CHECK(alvis_voxel_grid_setup(sc->bounds_min, sc->bounds_max, res[r], words_f,
                                     sizeof words_f / 4, &g) == ALVIS_OK);
        CHECK(alvis_voxelize_scene(&g, sc, NULL, NULL, 0) == ALVIS_OK);
        CHECK(alvis_voxel_hier_build(&g, ALVIS_VOXEL_HIER_LEVELS_DEFAULT, words_h,
                                     sizeof words_h / 4, &h) == ALVIS_OK);
        eps = (float)ALVIS_VOXEL_OFFSET_CELLS * g.cell;
        for (n = 0; n < count; n++) {
            /* receiver: a random point of a random non-emissive triangle, pushed off along
             * its normal toward the light; end: a random point of the light, pushed off */
            uint32_t t = (uint32_t)irnd((int)sc->triangle_count);
            const float *v0 = sc->positions + 3 * sc->indices[3 * t],
                        *v1 = sc->positions + 3 * sc->indices[3 * t + 1],
                        *v2 = sc->positions + 3 * sc->indices[3 * t + 2];
            float x[3], y[3], nx[3], ny[3] = {0, 0, 1}, e1[3], e2[3], len, s = (float)rnd(),
                  q = (float)rnd(), a[3], bb[3], side = 0;
            uint32_t sf = 0, sh = 0;
            int want, got;
            if (q + s > 1) { s = 1 - s; q = 1 - q; }
            for (k = 0; k < 3; k++) {
                e1[k] = v1[k] - v0[k];
                e2[k] = v2[k] - v0[k];
                x[k] = v0[k] + s * e1[k] + q * e2[k];
                y[k] = lp0[k] + (float)rnd() * (lp1[k] - lp0[k]) + (float)rnd() * (lp3[k] - lp0[k]);
            }
            nx[0] = e1[1] * e2[2] - e1[2] * e2[1];
            nx[1] = e1[2] * e2[0] - e1[0] * e2[2];
            nx[2] = e1[0] * e2[1] - e1[1] * e2[0];
            len = sqrtf(nx[0] * nx[0] + nx[1] * nx[1] + nx[2] * nx[2]);
            if (!(len > 0)) continue;
            for (k = 0; k < 3; k++) {
                nx[k] /= len;
                side += nx[k] * (y[k] - x[k]);
            }
            if (side < 0) for (k = 0; k < 3; k++) nx[k] = -nx[k];
            alvis_voxel_segment_endpoints(x, nx, y, ny, eps, a, bb);
            want = alvis_voxel_segment_blocked(&g, a, bb, &sf);
            got = alvis_voxel_segment_blocked_hier(&g, &h, a, bb, &sh);
            if (want != got) bad++;
            blocked += want;
            fs += sf;
            hs += sh;
        }
        printf("room at %d: %d segments, %d blocked, mean steps fine %.1f hier %.1f\n", res[r],
               count, blocked, fs / count, hs / count);
        CHECK(blocked > count / 20 && blocked < count * 19 / 20);
        if (res[r] >= 256) CHECK(hs * 2 < fs);
        /* random segments anywhere too */
        {
            double f2 = 0, h2 = 0;
            int b2 = 0;
            bad += compare_marches(&g, &h, 5000, &f2, &h2, &b2, NULL);
        }
    }
    CHECK(bad == 0);
}

/* The CPU renderer with the hierarchical march gives the fine march's image byte for byte
 * (coarse classes on and off, two resolutions), in fewer steps. */
static void test_cpu_render_identical(void) {
    float eye[3] = {0.3f, 1.6f, 2.4f}, target[3] = {0, 0.5f, -0.5f};
    alvis_scene *sc;
    int W = 64, H = 48, r, c;
    size_t bytes;
    void *ws;
    float *img_f = malloc(sizeof(float) * 3 * 64 * 48), *img_h = malloc(sizeof(float) * 3 * 64 * 48);
    room_build();
    tsb_look_at(eye, target, 0.9f);
    sc = tsb_finish();
    CHECK(sc != NULL && img_f && img_h);
    if (!sc || !img_f || !img_h) { free(img_f); free(img_h); return; }
    for (r = 0; r < 2; r++)
        for (c = 0; c < 2; c++) {
            alvis_render_params p;
            alvis_render_stats sf, sh;
            alvis_quality_preset(ALVIS_QUALITY_DEFAULT, W, H, &p);
            p.voxel_res = r ? 256 : 96;
            p.coarse_visibility = c ? ALVIS_COARSE_ALWAYS : ALVIS_COARSE_OFF;
            p.fine_march = 1;
            bytes = alvis_cpu_workspace_size(sc, &p);
            ws = malloc(bytes);
            CHECK(ws != NULL);
            if (!ws) continue;
            CHECK(alvis_cpu_render(sc, &p, ws, bytes, img_f, &sf) == ALVIS_OK);
            free(ws);
            p.fine_march = 0;
            bytes = alvis_cpu_workspace_size(sc, &p);
            ws = malloc(bytes);
            CHECK(ws != NULL);
            if (!ws) continue;
            CHECK(alvis_cpu_render(sc, &p, ws, bytes, img_h, &sh) == ALVIS_OK);
            free(ws);
            CHECK(memcmp(img_f, img_h, sizeof(float) * 3 * (size_t)(W * H)) == 0);
            CHECK(sf.marches == sh.marches && sf.marches > 1000);
            CHECK(sh.fine_steps < sf.fine_steps);
            printf("cpu render %dx%d voxels %d coarse %d: %llu marches, steps per march fine %.1f "
                   "hier %.1f\n", W, H, p.voxel_res, c, (unsigned long long)sf.marches,
                   (double)sf.fine_steps / (double)sf.marches,
                   (double)sh.fine_steps / (double)sh.marches);
        }
    free(img_f);
    free(img_h);
}

int main(void) {
    RUN(test_levels);
    RUN(test_build_errors);
    RUN(test_march_edges);
    RUN(test_march_random_grids);
    RUN(test_march_scene);
    RUN(test_cpu_render_identical);
    TEST_MAIN_END();
}
