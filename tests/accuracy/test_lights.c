/* Many lights (issue 19) on the core CPU renderer (the specification): the one VPL budget
 * shared by power, the lights dealt into one set of subsets, two lights adding up (against
 * Lambert's closed form and against their separate renders), a 3x3 video wall against the
 * Embree reference (and against the single panel of the same area), each panel of a shared
 * texture showing its crop, and 64 lights. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_analytic.h"
#include "alvis_cpu.h"
#include "alvis_reference.h"
#include "alvis_vpl.h"
#include "harness.h"
#include "lights_scenes.h"

static float *cpu_render(const alvis_scene *s, const alvis_render_params *p) {
    float *img = malloc((size_t)p->width * (size_t)p->height * 12);
    char err[256];
    alvis_render_stats st;
    if (img && alvis_cpu_render_mt(s, p, 0, img, &st, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "cpu render: %s\n", err);
        free(img);
        return NULL;
    }
    return img;
}

static void params(int w, int h, int vpls, alvis_render_params *p) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = vpls;
    alvis_desc_params(&d, w, h, p);
}

/* A uniform light of radiance (L, L, L) and area a, for the budget share checks. */
static alvis_light flat_light(float L, float a) {
    alvis_light l;
    memset(&l, 0, sizeof l);
    l.edge_s[0] = a;
    l.edge_t[2] = 1.0f;
    l.normal[1] = -1.0f;
    l.area = a;
    l.radiance[0] = l.radiance[1] = l.radiance[2] = L;
    return l;
}

static void test_share_budget(void) {
    alvis_light ls[5] = {flat_light(1, 1), flat_light(2, 1), flat_light(0, 1), flat_light(1, 4),
                         flat_light(1e-3f, 1)};
    int d[5], prev[5];
    /* powers 1, 2, 0, 4, 0.001: min 4 each lit light, the other 240 - 16 = 224 by power */
    CHECK(alvis_vpl_share_budget(ls, 5, 240, 4, NULL, d) == 4);
    CHECK(d[2] == 0);
    CHECK(d[0] + d[1] + d[3] + d[4] == 240);
    CHECK(d[4] >= 4);
    double total = 1 + 2 + 4 + 1e-3;
    CHECK(abs(d[0] - 4 - (int)floor(224 * 1 / total)) <= 1);
    CHECK(abs(d[1] - 4 - (int)floor(224 * 2 / total)) <= 1);
    CHECK(abs(d[3] - 4 - (int)floor(224 * 4 / total)) <= 1);
    printf("     shares %d %d %d %d %d\n", d[0], d[1], d[2], d[3], d[4]);
    /* a budget smaller than the lit lights: one each to the brightest, never over budget */
    CHECK(alvis_vpl_share_budget(ls, 5, 2, 4, NULL, d) == 4);
    CHECK(d[0] + d[1] + d[2] + d[3] + d[4] == 2 && d[3] == 1 && d[1] == 1);
    /* all dark: nothing */
    alvis_light dark[2] = {flat_light(0, 1), flat_light(0, 2)};
    CHECK(alvis_vpl_share_budget(dark, 2, 64, 4, NULL, d) == 0 && d[0] == 0 && d[1] == 0);
    /* last frame's shares stay within a factor 2, and go when the balance moves */
    alvis_vpl_share_budget(ls, 5, 240, 4, NULL, prev);
    ls[1].radiance[0] = ls[1].radiance[1] = ls[1].radiance[2] = 2.5f;
    alvis_vpl_share_budget(ls, 5, 240, 4, prev, d);
    CHECK(!memcmp(d, prev, sizeof d));
    ls[1].radiance[0] = ls[1].radiance[1] = ls[1].radiance[2] = 20.0f;
    alvis_vpl_share_budget(ls, 5, 240, 4, prev, d);
    CHECK(d[1] > 2 * prev[1] && d[0] + d[1] + d[3] + d[4] == 240);
    CHECK(alvis_vpl_share_budget(NULL, 5, 240, 4, NULL, d) == -1);
}

/* 64 lights of 3 VPLs each in 16 subsets: turned by the VPLs before them, every subset holds
 * 12 (without the turn subsets 0..2 would hold 64 and the rest none). */
static void test_deal_rotate(void) {
    static alvis_vpl v[64][3];
    int count[16] = {0}, scratch[6];
    for (int l = 0; l < 64; l++) {
        alvis_interleave ilv;
        for (int q = 0; q < 3; q++) {
            memset(&v[l][q], 0, sizeof v[l][q]);
            v[l][q].rect[0] = (float)q / 3.0f;
            v[l][q].rect[2] = (float)(q + 1) / 3.0f;
            v[l][q].rect[3] = 1.0f;
            v[l][q].power[0] = 1.0f;
        }
        alvis_interleave_init(4, 4, &ilv);
        alvis_interleave_assign(v[l], 3, scratch, &ilv);
        alvis_vpl_deal_rotate(v[l], 3, 3 * l, &ilv);
        for (int q = 0; q < 3; q++) {
            count[v[l][q].subset]++;
            if (q) CHECK(v[l][q].subset >= v[l][q - 1].subset); /* still sorted */
        }
        for (int s = 0; s < 16; s++) {
            int first, n;
            alvis_interleave_range(v[l], 3, s, &first, &n);
            CHECK(n == ilv.subset_size[s]);
        }
    }
    for (int s = 0; s < 16; s++) CHECK(count[s] == 12);
}

/* Two lights (different colours, one with a texture), floor only: the joint render equals
 * Lambert's closed form summed over both lights, and the sum of the two lights rendered
 * alone, within the VPL noise. */
static void test_two_lights_add_up(void) {
    enum { W = 96, H = 54 };
    tsb_reset();
    static float tex[4 * 3] = {1, 0.2f, 0.2f, 0.2f, 1, 0.2f, 0.2f, 0.2f, 1, 1, 1, 1};
    int img = tsb_image(2, 2, tex);
    int fl = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    int la = tsb_material(1, 1, 1, 3.0f, 2.0f, 1.0f, 0);
    int lb = tsb_material(1, 1, 1, 1.5f, 1.5f, 1.5f, 0);
    tsb_mats[lb].emissive_image = img;
    const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    tsb_quad(fl, f0, f1, f3);
    const float a0[3] = {-1.2f, 1.5f, -0.4f}, a1[3] = {-0.4f, 1.5f, -0.4f}, a3[3] = {-1.2f, 1.5f, 0.4f};
    tsb_quad(la, a0, a1, a3);
    const float b0[3] = {0.5f, 1.2f, -0.3f}, b1[3] = {1.1f, 1.2f, -0.3f}, b3[3] = {0.5f, 1.2f, 0.3f};
    tsb_quad(lb, b0, b1, b3);
    const float eye[3] = {0, 3.0f, 3.5f}, at[3] = {0, 0, 0};
    tsb_look_at(eye, at, 0.9f);
    alvis_scene *s = tsb_finish();
    CHECK(s && s->light_count == 2);
    if (!s) return;
    alvis_render_params p;
    params(W, H, 256, &p);
    p.visibility = ALVIS_VISIBILITY_EXACT;
    float *joint = cpu_render(s, &p);
    float rad[2][3];
    for (int l = 0; l < 2; l++) memcpy(rad[l], s->lights[l].radiance, sizeof rad[l]);
    float *alone[2];
    for (int l = 0; l < 2; l++) {
        memset(s->lights[1 - l].radiance, 0, sizeof rad[0]);
        alone[l] = cpu_render(s, &p);
        memcpy(s->lights[1 - l].radiance, rad[1 - l], sizeof rad[0]);
    }
    unsigned char *m = receiver_mask(s, W, H);
    CHECK(joint && alone[0] && alone[1] && m);
    if (joint && alone[0] && alone[1] && m) {
        /* the closed form on the floor: albedo / pi * sum over lights (and texels) L G */
        float *cf = calloc((size_t)W * H * 3, sizeof(float)), *sum = malloc((size_t)W * H * 12);
        for (int j = 0; j < H; j++)
            for (int i = 0; i < W; i++) {
                size_t px = (size_t)j * W + (size_t)i;
                float org[3], dir[3], x[3], n[3] = {0, 1, 0};
                for (int c = 0; c < 3; c++) sum[px * 3 + c] = alone[0][px * 3 + c] + alone[1][px * 3 + c];
                if (!m[px]) continue;
                alvis_camera_ray(&s->camera, W, H, (float)i + 0.5f, (float)j + 0.5f, org, dir);
                float t = -org[1] / dir[1];
                for (int c = 0; c < 3; c++) x[c] = org[c] + t * dir[c];
                for (int l = 0; l < 2; l++) {
                    const alvis_light *L = &s->lights[l];
                    int tx = L->image ? 2 : 1;
                    /* each texel's part of the light (the importer's uv map is axis-aligned) */
                    for (int ty = 0; ty < tx; ty++)
                        for (int tq = 0; tq < tx; tq++) {
                            float s0 = (float)tq / tx, s1 = (float)(tq + 1) / tx;
                            float t0 = (float)ty / tx, t1 = (float)(ty + 1) / tx, poly[4][3], Le[3];
                            alvis_light_point(L, s0, t0, poly[0]);
                            alvis_light_point(L, s1, t0, poly[1]);
                            alvis_light_point(L, s1, t1, poly[2]);
                            alvis_light_point(L, s0, t1, poly[3]);
                            alvis_light_radiance(L, 0.5f * (s0 + s1), 0.5f * (t0 + t1), Le);
                            float G = alvis_polygon_cosine_integral((const float(*)[3])poly, 4, x, n);
                            for (int c = 0; c < 3; c++)
                                cf[px * 3 + c] += 0.8f / 3.14159265f * Le[c] * G;
                        }
                }
            }
        double e_cf = masked_rel_rmse(joint, cf, m, W * H);
        double e_sum = masked_rel_rmse(joint, sum, m, W * H);
        double e_a = masked_rel_rmse(alone[0], cf, m, W * H); /* a sanity floor: not 0 */
        printf("     two lights: joint vs closed form %.4f, joint vs sum of alone %.4f (light A alone vs both: %.2f)\n",
               e_cf, e_sum, e_a);
        CHECK(e_cf < 0.02);
        CHECK(e_sum < 0.02);
        CHECK(e_a > 0.2); /* the light alone is far from both: the check can tell */
        free(cf);
        free(sum);
    }
    free(joint);
    free(alone[0]);
    free(alone[1]);
    free(m);
}

/* A 3x3 wall against the reference over receivers; the single panel of the same area and
 * texture lights the room the same (the references agree), and the wall's error stays within
 * 1.2x the panel's (+0.3%, the VPL noise of one render) at the same budget. */
static void test_wall_vs_reference(void) {
    enum { W = 96, H = 54 };
    double err[2] = {0, 0};
    float *ref[2] = {NULL, NULL};
    unsigned char *m = NULL;
    for (int k = 0; k < 2; k++) {
        int n = k ? 1 : 3;
        alvis_scene *s = wall_scene(n, n, 0);
        CHECK(s && s->light_count == (uint32_t)(n * n));
        if (!s) return;
        alvis_reference_desc rd;
        memset(&rd, 0, sizeof rd);
        rd.width = W;
        rd.height = H;
        rd.passes = 4;
        char e[256];
        ref[k] = malloc((size_t)W * H * 12);
        CHECK(alvis_reference_render(s, &rd, ref[k], NULL, NULL, e, sizeof e) == ALVIS_OK);
        if (!m) m = receiver_mask(s, W, H);
        alvis_render_params p;
        params(W, H, 256, &p);
        float *img = cpu_render(s, &p);
        CHECK(img && m);
        if (img && m) err[k] = masked_rel_rmse(img, ref[k], m, W * H);
        free(img);
    }
    if (ref[0] && ref[1] && m) {
        double same = masked_rel_rmse(ref[0], ref[1], m, W * H);
        printf("     3x3 wall vs reference %.4f, single panel %.4f, wall ref vs panel ref %.4f\n",
               err[0], err[1], same);
        CHECK(same < 0.01);
        CHECK(err[0] < 0.06);
        CHECK(err[0] <= 1.2 * err[1] + 0.003);
    }
    free(ref[0]);
    free(ref[1]);
    free(m);
}

static void test_wall_crops(void) {
    enum { W = 160, H = 90 };
    alvis_scene *s = wall_scene(3, 3, 1);
    CHECK(s != NULL);
    if (!s) return;
    alvis_render_params p;
    params(W, H, 64, &p);
    float *img = cpu_render(s, &p);
    CHECK(img && check_crops(s, img, W, H));
    free(img);
}

/* 64 lights, 9 of them dark: the budget is spent on the lit ones only, and the render agrees
 * with the reference over receivers. */
static void test_64_lights(void) {
    enum { W = 96, H = 54 };
    alvis_scene *s = ceiling_scene();
    CHECK(s && s->light_count == 64);
    if (!s) return;
    int share[64];
    CHECK(alvis_vpl_share_budget(s->lights, 64, 512, 0, NULL, share) == 64 - 9);
    int sum = 0;
    for (int l = 0; l < 64; l++) {
        sum += share[l];
        if (l % 7 == 3) CHECK(share[l] == 0);
        else CHECK(share[l] >= ALVIS_VPL_MIN_PER_LIGHT);
    }
    CHECK(sum == 512);
    alvis_render_params p;
    params(W, H, 512, &p);
    float *img = cpu_render(s, &p);
    alvis_reference_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = W;
    rd.height = H;
    rd.passes = 4;
    char e[256];
    float *ref = malloc((size_t)W * H * 12);
    CHECK(alvis_reference_render(s, &rd, ref, NULL, NULL, e, sizeof e) == ALVIS_OK);
    unsigned char *m = receiver_mask(s, W, H);
    CHECK(img && m);
    if (img && m) {
        double er = masked_rel_rmse(img, ref, m, W * H);
        printf("     64 lights vs reference %.4f\n", er);
        CHECK(er < 0.06);
    }
    free(img);
    free(ref);
    free(m);
}

int main(void) {
    RUN(test_share_budget);
    RUN(test_deal_rotate);
    RUN(test_two_lights_add_up);
    RUN(test_wall_vs_reference);
    RUN(test_wall_crops);
    RUN(test_64_lights);
    TEST_MAIN_END();
}
