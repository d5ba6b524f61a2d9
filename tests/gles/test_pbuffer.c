/* A context with a default framebuffer (EGL pbuffer): alvis_renderer_render presents into
 * framebuffer 0 (the app's framebuffer in an embedding), sRGB-encoded, right side up, in the
 * requested viewport; the pixels read back from it equal the sRGB encoding of the linear
 * frame (alvis_renderer_read_linear) to 8-bit rounding. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_context.h"
#include "gles_vs_cpu.h"
#include "harness.h"

static double srgb(double c) {
    c = c < 0 ? 0 : (c > 1 ? 1 : c);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1 / 2.4) - 0.055;
}

static void test_present(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.vpls = 64;
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    const int w = 48, h = 32, ox = 8, oy = 4;
    glClearColor(0.5f, 0.0f, 0.5f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    CHECK(alvis_renderer_render(r, 0, ox, oy, w, h, NULL) == ALVIS_OK);
    float *lin = malloc((size_t)w * h * 12);
    unsigned char *px = malloc(64 * 48 * 4);
    CHECK(alvis_renderer_read_linear(r, lin, (size_t)w * h * 3) == ALVIS_OK);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glReadPixels(0, 0, 64, 48, GL_RGBA, GL_UNSIGNED_BYTE, px);
    int bad = 0, lit = 0;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            /* image row j (0 top) is GL row oy + h - 1 - j */
            const unsigned char *q = px + ((size_t)(oy + h - 1 - j) * 64 + (size_t)(ox + i)) * 4;
            for (int c = 0; c < 3; c++) {
                double want = 255.0 * srgb(lin[((size_t)j * w + i) * 3 + c]);
                if (fabs(q[c] - want) > 1.01) bad++;
                lit += q[c] > 20;
            }
        }
    printf("     presented %dx%d at (%d,%d): %d of %d values off by more than 1/255\n", w, h, ox,
           oy, bad, w * h * 3);
    CHECK(bad == 0);
    CHECK(lit > w * h / 2);
    /* outside the viewport the app's clear colour is untouched */
    CHECK(px[0] == 128 && px[1] == 0 && px[2] == 128);
    free(lin);
    free(px);
    alvis_renderer_destroy(r);
}

int main(void) {
    char err[256];
    alvis_context *ctx;
    if (alvis_context_create_pbuffer(64, 48, &ctx, err, sizeof err) != ALVIS_OK) {
        TH_NO_GL_MAIN("pbuffer", err);
    }
    RUN(test_present);
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
