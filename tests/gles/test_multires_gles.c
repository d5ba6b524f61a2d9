/* GLES multiresolution gather (gles/pass_multires.c) on llvmpipe (EGL surfaceless) against its
 * specification, the core CPU renderer's (core/multires.c): the floor and box scene (depth and
 * normal edges around the box) at levels 1..3, default preset (ratio estimator), within the
 * GLES-vs-CPU tolerance (tests/gles/gles_vs_cpu.h), and the surface pixels per level equal to
 * the CPU's exactly; the debug output is the CPU's level map; most pixels come from a level
 * above 0 (the path under test ran); multires 0 stays today's image bit for bit. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_context.h"
#include "gles_vs_cpu.h"
#include "harness.h"
#include "renderer_internal.h" /* the level-0 list's count */

#include <GLES3/gl31.h>

/* the level-0 pixels the last frame gathered (the need pass's list), or -1 without a list */
static long listed_pixels(alvis_renderer *r) {
    long n = -1;
    if (!r->mr.ssbo_list) return n;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->mr.ssbo_list);
    const GLuint *c = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0, 4, GL_MAP_READ_BIT);
    if (c) n = (long)c[0];
    glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
    return n;
}

#define W 64
#define H 48

static alvis_context *ctx;

/* the CPU's image and stats of the desc's parameters */
static int cpu_render(const alvis_scene *s, const alvis_renderer_desc *d, float *img,
                      alvis_render_stats *st) {
    alvis_render_params p;
    char err[256];
    alvis_desc_params(d, W, H, &p);
    memset(st, 0, sizeof *st);
    if (alvis_cpu_render_mt(s, &p, 0, img, st, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "cpu render failed: %s\n", err);
        return 0;
    }
    return 1;
}

static void test_levels_vs_cpu(void) {
    alvis_scene *s = tsb_floor_scene(1, 0);
    CHECK(s != NULL);
    if (!s) return;
    float *cpu = malloc((size_t)W * H * 12);
    for (int L = 1; L <= 3; L++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.multires = L;
        d.voxel_res = 64; /* (a small grid: llvmpipe and the CPU voxelize fast) */
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) continue;
        alvis_frame_stats st;
        memset(&st, 0, sizeof st);
        float *img = render(r, W, H, &st);
        CHECK(img != NULL);
        char what[32];
        snprintf(what, sizeof what, "multires %d", L);
        if (img) CHECK(gles_vs_cpu(s, &d, img, W, H, what));
        alvis_render_stats cs;
        CHECK(cpu && cpu_render(s, &d, cpu, &cs));
        int same = 1;
        uint32_t surface = 0, above = 0;
        printf("     multires %d pixels per level (gles / cpu):", L);
        for (int l = 0; l <= ALVIS_MULTIRES_LEVELS_MAX; l++) {
            printf(" %u/%llu", st.mres_pixels[l], (unsigned long long)cs.mres_pixels[l]);
            same = same && st.mres_pixels[l] == cs.mres_pixels[l];
            surface += st.mres_pixels[l];
            if (l > 0) above += st.mres_pixels[l];
        }
        /* the level-0 pixels gathered (the level-0 pixels and the halo their windows and F
         * samples read): the CPU's exactly */
        long listed = listed_pixels(r);
        printf("; level-0 pixels gathered %ld / %llu\n", listed, (unsigned long long)cs.mres_gathered[0]);
        CHECK(listed < 0 || listed == (long)cs.mres_gathered[0]);
        CHECK(same);
        CHECK(above * 2 > surface); /* most of the floor and the box top: the levels ran */
        free(img);
        alvis_renderer_destroy(r);
        if (L != 2) continue;
        /* the debug output: each surface pixel's level as grey, equal to the CPU's map (within
         * a half float's rounding of the output target) */
        d.multires_debug = 1;
        r = make(s, &d);
        CHECK(r != NULL);
        img = r ? render(r, W, H, NULL) : NULL;
        CHECK(img != NULL);
        CHECK(cpu && cpu_render(s, &d, cpu, &cs));
        int differ = 0;
        for (int i = 0; img && cpu && i < W * H * 3; i++) differ += fabsf(img[i] - cpu[i]) > 1e-3f;
        printf("     multires %d debug: %d of %d values differ from the CPU's level map\n", L,
               differ, W * H * 3);
        CHECK(img && differ == 0);
        free(img);
        if (r) alvis_renderer_destroy(r);
    }
    free(cpu);
}

/* multires 0 (every preset) is today's path: the same image as a renderer without the field */
static void test_off_is_today(void) {
    alvis_scene *s = tsb_floor_scene(1, 0);
    CHECK(s != NULL);
    if (!s) return;
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.voxel_res = 64;
    alvis_renderer *r = make(s, &d);
    d.multires_debug = 1; /* without levels: ignored */
    alvis_renderer *q = make(s, &d);
    CHECK(r && q);
    alvis_frame_stats st;
    float *a = r ? render(r, W, H, &st) : NULL, *b = q ? render(q, W, H, NULL) : NULL;
    CHECK(a && b && memcmp(a, b, (size_t)W * H * 12) == 0);
    if (a) CHECK(gles_vs_cpu(s, &d, a, W, H, "multires 0"));
    int zero = 1;
    for (int l = 0; l <= ALVIS_MULTIRES_LEVELS_MAX; l++) zero = zero && st.mres_pixels[l] == 0;
    CHECK(zero);
    free(a);
    free(b);
    if (r) alvis_renderer_destroy(r);
    if (q) alvis_renderer_destroy(q);
    /* levels above 4 are refused, naming the field */
    d.multires = 5;
    alvis_renderer *bad = NULL;
    CHECK(alvis_renderer_create(&d, &bad) != ALVIS_OK && bad == NULL);
}

int main(void) {
    char err[256];
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK)
        TH_NO_GL_MAIN("test_multires_gles", err);
    RUN(test_levels_vs_cpu);
    RUN(test_off_is_today);
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
