/* The drift of half-float targets with the gather's passes (issue 18: targets auto's
 * threshold, ALVIS_GATHER_PASSES_FLOAT). A gather split into passes sums them by blending into
 * S and U; in RGBA16F each pass rounds. On the test scene of tests/gles (a floor, a box, a
 * sphere and a pole under a square light) at 64x48, tile 1x1 (every VPL at every pixel, so
 * the VPL count sets the passes), one frame each in RGBA16F, RGBA32F and auto, interleaved per
 * count: the bias of each against RGBA32F over the receivers (alvis_receiver_mask), and of
 * RGBA32F against the CPU path. Prints a table; exit 0.
 *   build/tests/bench/measure_half_passes [--voxels N] [--vpls a,b,c]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_context.h"
#include "gles/gles_vs_cpu.h"

#define MW 64
#define MH 48

static float *frame(const alvis_scene *s, alvis_renderer_desc *d, alvis_memory_plan *m) {
    alvis_renderer *r = make(s, d);
    if (!r) return NULL;
    alvis_frame_stats st;
    float *img = render(r, MW, MH, &st);
    if (m && alvis_renderer_memory_plan(r, m) != ALVIS_OK) memset(m, 0, sizeof *m);
    alvis_renderer_destroy(r);
    return img;
}

/* sum(a - b) / sum(b) over the receivers */
static double bias(const float *a, const float *b, const float *mask) {
    double d = 0, n = 0;
    for (int i = 0; i < MW * MH; i++) {
        if (mask[i * 3] == 0.0f) continue;
        for (int c = 0; c < 3; c++) {
            d += (double)a[i * 3 + c] - (double)b[i * 3 + c];
            n += b[i * 3 + c];
        }
    }
    return n > 0 ? d / n : 0.0;
}

int main(int argc, char **argv) {
    int voxels = 512;
    const char *list = "16,36,72,144,216,288,432,576,1152,1536,2304";
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--voxels")) voxels = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--vpls")) list = argv[i + 1];
    }
    char err[256];
    alvis_context *ctx = NULL;
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "measure_half_passes: no GL context: %s\n", err);
        return 2;
    }
    alvis_scene *s = build_scene(1, 4.0f);
    size_t bsize = alvis_bvh_size(s->triangle_count);
    void *bmem = malloc(bsize ? bsize : 1);
    float *mask = malloc((size_t)MW * MH * 12), *cpu = malloc((size_t)MW * MH * 12);
    alvis_bvh bvh;
    if (!bmem || !mask || !cpu || alvis_bvh_build(s, bmem, bsize, &bvh) != ALVIS_OK ||
        alvis_receiver_mask(&bvh, &s->camera, MW, MH, mask, NULL) != ALVIS_OK) {
        fprintf(stderr, "measure_half_passes: receiver mask failed\n");
        return 2;
    }
    printf("| VPLs a pixel | gather passes | half vs float bias | auto | auto vs float bias | float vs cpu bias |\n");
    printf("| ---: | ---: | ---: | --- | ---: | ---: |\n");
    for (const char *p = list; *p;) {
        int n = atoi(p);
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.vpls = n;
        d.tile_w = d.tile_h = 1;
        d.voxel_res = voxels;
        alvis_memory_plan mf, ma;
        d.targets = ALVIS_TARGETS_HALF;
        float *h = frame(s, &d, NULL);
        d.targets = ALVIS_TARGETS_FLOAT;
        float *f = frame(s, &d, &mf);
        d.targets = ALVIS_TARGETS_AUTO;
        float *a = frame(s, &d, &ma);
        alvis_render_params rp;
        alvis_render_stats rs;
        d.targets = ALVIS_TARGETS_FLOAT;
        alvis_desc_params(&d, MW, MH, &rp);
        int cpu_ok = alvis_cpu_render_mt(s, &rp, 0, cpu, &rs, err, sizeof err) == ALVIS_OK;
        if (h && f && a)
            printf("| %d | %d | %+.3f%% | %s | %+.3f%% | %s%+.3f%% |\n", n, mf.gather_passes,
                   100 * bias(h, f, mask), ma.targets == ALVIS_TARGETS_FLOAT ? "float" : "half",
                   100 * bias(a, f, mask), cpu_ok ? "" : "(no cpu) ",
                   cpu_ok ? 100 * bias(f, cpu, mask) : 0.0);
        fflush(stdout);
        free(h);
        free(f);
        free(a);
        while (*p && *p != ',') p++;
        if (*p == ',') p++;
    }
    free(bmem);
    free(mask);
    free(cpu);
    alvis_context_destroy(ctx);
    return 0;
}
