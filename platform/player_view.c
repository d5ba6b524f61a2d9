/* alvis-play: what is drawn besides the scene and the view onto it: the one-line overlay (a
 * built-in 3x5 bitmap font in a small texture, blitted: no shader of our own), screenshots of
 * the back buffer and the arrow keys' orbit camera. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "alvis_io.h"
#include "player_internal.h"

/* ------------------------------------------------------------------ overlay text */

/* 3x5 glyphs, rows top to bottom, 3 bits each (bit 2 = left column). Lower case is drawn as
 * upper case; characters without a glyph are blank. */
static const char font_chars[] = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ.:/-=%()+,";
static const uint8_t font_rows[][5] = {
    {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
    {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 2, 2}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7},
    {2, 5, 7, 5, 5}, {6, 5, 6, 5, 6}, {7, 4, 4, 4, 7}, {6, 5, 5, 5, 6}, {7, 4, 6, 4, 7},
    {7, 4, 6, 4, 4}, {7, 4, 5, 5, 7}, {5, 5, 7, 5, 5}, {7, 2, 2, 2, 7}, {1, 1, 1, 5, 7},
    {5, 5, 6, 5, 5}, {4, 4, 4, 4, 7}, {5, 7, 7, 5, 5}, {6, 5, 5, 5, 5}, {7, 5, 5, 5, 7},
    {7, 5, 7, 4, 4}, {7, 5, 5, 7, 1}, {6, 5, 6, 5, 5}, {7, 4, 7, 1, 7}, {7, 2, 2, 2, 2},
    {5, 5, 5, 5, 7}, {5, 5, 5, 5, 2}, {5, 5, 7, 7, 5}, {5, 5, 2, 5, 5}, {5, 5, 2, 2, 2},
    {7, 1, 2, 4, 7}, {0, 0, 0, 0, 2}, {0, 2, 0, 2, 0}, {1, 1, 2, 4, 4}, {0, 0, 7, 0, 0},
    {0, 7, 0, 7, 0}, {5, 1, 2, 4, 5}, {1, 2, 2, 2, 1}, {4, 2, 2, 2, 4}, {0, 2, 7, 2, 0},
    {0, 0, 0, 2, 4},
};

void play_overlay_init(overlay *ov) {
    ov->w = OVERLAY_MAX * 4;
    ov->h = 7;
    glGenTextures(1, &ov->tex);
    glBindTexture(GL_TEXTURE_2D, ov->tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, ov->w, ov->h);
    glGenFramebuffers(1, &ov->fbo);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ov->fbo);
    glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, ov->tex, 0);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
}

void play_overlay_draw(overlay *ov, const char *text, int fb_w, int fb_h, int scale) {
    int n = (int)strlen(text);
    if (n > OVERLAY_MAX) n = OVERLAY_MAX;
    int tw = n * 4 + 1;
    memset(ov->px, 0, sizeof ov->px);
    for (int c = 0; c < n; c++) {
        char ch = text[c];
        if (ch >= 'a' && ch <= 'z') ch = (char)(ch - 'a' + 'A');
        const char *f = ch ? strchr(font_chars, ch) : NULL;
        if (!f) continue;
        const uint8_t *g = font_rows[f - font_chars];
        for (int row = 0; row < 5; row++)
            for (int col = 0; col < 3; col++) {
                if (!(g[row] & (4 >> col))) continue;
                /* texture row 0 is the bottom in GL: glyph row 0 (top) goes to row 5 */
                size_t o = ((size_t)(5 - row) * (size_t)ov->w + (size_t)(c * 4 + 1 + col)) * 4;
                ov->px[o] = ov->px[o + 1] = ov->px[o + 2] = 255;
            }
    }
    for (int i = 0; i < ov->w * ov->h; i++) ov->px[i * 4 + 3] = 255;
    glBindTexture(GL_TEXTURE_2D, ov->tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, ov->w, ov->h, GL_RGBA, GL_UNSIGNED_BYTE, ov->px);
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ov->fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    int dw = tw * scale, dh = ov->h * scale;
    if (dw > fb_w) dw = fb_w;
    glBlitFramebuffer(0, 0, dw / scale, ov->h, 0, fb_h - dh, dw, fb_h, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

/* ------------------------------------------------------------------ screenshots, camera */

/* Reads the default framebuffer's back buffer (what the next swap shows) and writes it as PNG
 * (whole or not at all: alvis_png_write renames a temporary file). */
int play_screenshot(const char *path, int w, int h, char *err, size_t errlen) {
    uint8_t *px = malloc((size_t)w * (size_t)h * 4);
    float *rgb = malloc((size_t)w * (size_t)h * 3 * sizeof(float));
    float lut[256];
    if (!px || !rgb) {
        free(px);
        free(rgb);
        snprintf(err, errlen, "%.200s: out of memory", path);
        return 1;
    }
    for (int i = 0; i < 256; i++) {
        double e = i / 255.0;
        lut[i] = (float)(e <= 0.04045 ? e / 12.92 : pow((e + 0.055) / 1.055, 2.4));
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px);
    for (int j = 0; j < h; j++) /* GL row 0 is the bottom; images keep row 0 at the top */
        for (int i = 0; i < w; i++)
            for (int c = 0; c < 3; c++)
                rgb[((size_t)j * (size_t)w + (size_t)i) * 3 + (size_t)c] =
                    lut[px[((size_t)(h - 1 - j) * (size_t)w + (size_t)i) * 4 + (size_t)c]];
    alvis_status st = alvis_png_write(path, rgb, w, h, err, errlen);
    free(px);
    free(rgb);
    return st == ALVIS_OK ? 0 : 1;
}

/* 4x4 column-major helpers (plain C: the player is the example, keep it dependency-light). */
static void mat4_mul(const float a[16], const float b[16], float dest[16]) {
    float r[16];
    for (int c = 0; c < 4; c++)
        for (int rw = 0; rw < 4; rw++) {
            float s = 0.0f;
            for (int k = 0; k < 4; k++) s += a[k * 4 + rw] * b[c * 4 + k];
            r[c * 4 + rw] = s;
        }
    memcpy(dest, r, sizeof r);
}

/* Rotation by angle about the unit axis through point p. */
static void mat4_rotate_about(const float p[3], const float axis[3], float angle, float dest[16]) {
    float c = cosf(angle), s = sinf(angle), t = 1.0f - c;
    float x = axis[0], y = axis[1], z = axis[2];
    float r[9] = {t * x * x + c,     t * x * y + s * z, t * x * z - s * y,
                  t * x * y - s * z, t * y * y + c,     t * y * z + s * x,
                  t * x * z + s * y, t * y * z - s * x, t * z * z + c};
    memset(dest, 0, 16 * sizeof(float));
    for (int col = 0; col < 3; col++)
        for (int row = 0; row < 3; row++) dest[col * 4 + row] = r[col * 3 + row];
    dest[15] = 1.0f;
    for (int row = 0; row < 3; row++) /* translation p - R p */
        dest[12 + row] = p[row] - (r[row] * p[0] + r[3 + row] * p[1] + r[6 + row] * p[2]);
}

/* Orbit: yaw about world +Y, then pitch about the original camera's right axis, both through
 * the centre. */
void play_orbit_camera(const alvis_camera *base, const float centre[3], float yaw, float pitch,
                         alvis_camera *dest) {
    float right[3] = {base->world[0], base->world[1], base->world[2]};
    float len = sqrtf(right[0] * right[0] + right[1] * right[1] + right[2] * right[2]);
    float up[3] = {0.0f, 1.0f, 0.0f}, ry[16], rp[16];
    *dest = *base;
    if (len > 0.0f)
        for (int i = 0; i < 3; i++) right[i] /= len;
    mat4_rotate_about(centre, up, yaw, ry);
    mat4_rotate_about(centre, right, pitch, rp);
    mat4_mul(rp, base->world, dest->world);
    mat4_mul(ry, dest->world, dest->world);
}
