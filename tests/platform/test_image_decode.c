/* alvis tests: image decode (platform/image_decode.c) against PNGs written here with libpng,
 * whose sRGB code values are known, checked against the sRGB EOTF written out independently. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <libavcodec/avcodec.h>

#include "alvis_io.h"
#include "child.h"
#include "harness.h"

typedef struct membuf {
    unsigned char *p;
    size_t n, cap;
} membuf;

static void mb_write(png_structp png, png_bytep data, png_size_t len) {
    membuf *m = (membuf *)png_get_io_ptr(png);
    if (m->n + len > m->cap) {
        m->cap = (m->n + len) * 2;
        m->p = (unsigned char *)realloc(m->p, m->cap);
    }
    memcpy(m->p + m->n, data, len);
    m->n += len;
}
static void mb_flush(png_structp png) { (void)png; }

/* PNG in memory. color_type PNG_COLOR_TYPE_RGB / GRAY / PALETTE, depth 8 or 16; rows as bytes
 * in PNG order (big-endian samples). */
static membuf make_png(int w, int h, int color_type, int depth, const unsigned char *pixels,
                       int bytes_per_px, const png_color *palette, int npal) {
    membuf m = {NULL, 0, 0};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    int y;
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        free(m.p);
        m.p = NULL;
        m.n = 0;
        return m;
    }
    png_set_write_fn(png, &m, mb_write, mb_flush);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, depth, color_type, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (palette) png_set_PLTE(png, info, palette, npal);
    png_write_info(png, info);
    for (y = 0; y < h; y++) png_write_row(png, (png_const_bytep)(pixels + (size_t)y * w * bytes_per_px));
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return m;
}

/* IEC 61966-2-1, written independently of the implementation */
static double eotf(double v) {
    if (v <= 0.04045) return v / 12.92;
    return pow((v + 0.055) / 1.055, 2.4);
}

static char tmpdir[256];

static void test_png_rgb8_srgb(void) {
    /* 3x2: row 0 = (0,0,0) (10,128,255) (255,1,64); row 1 = (200,100,50) (11,12,13) (4,5,6) */
    static const unsigned char px[] = {0, 0, 0, 10, 128, 255, 255, 1, 64,
                                       200, 100, 50, 11, 12, 13, 4, 5, 6};
    membuf m = make_png(3, 2, PNG_COLOR_TYPE_RGB, 8, px, 3, NULL, 0);
    alvis_image img;
    char err[256], path[300];
    int i;
    CHECK(m.n > 0);
    snprintf(path, sizeof path, "%s/rgb8.png", tmpdir);
    child_write_file(path, m.p, m.n);
    CHECK(alvis_image_load(path, 1, &img, err, sizeof err) == ALVIS_OK);
    CHECK(img.width == 3 && img.height == 2);
    if (img.rgb)
        for (i = 0; i < 18; i++) CHECK_NEAR(img.rgb[i], eotf(px[i] / 255.0), 1e-6);
    alvis_image_free(&img);
    CHECK(img.rgb == NULL && img.width == 0);
    /* srgb = 0: plain code value / 255, from memory */
    CHECK(alvis_image_decode_memory(m.p, m.n, "mem", 0, &img, err, sizeof err) == ALVIS_OK);
    if (img.rgb)
        for (i = 0; i < 18; i++) CHECK_NEAR(img.rgb[i], px[i] / 255.0, 1e-7);
    alvis_image_free(&img);
    free(m.p);
}

static void test_png_rgb16(void) {
    /* 2x1 16-bit: (0x1234, 0xFFFF, 0x0001) (0x8000, 0x0000, 0xABCD), big-endian in the file */
    static const unsigned v[6] = {0x1234, 0xFFFF, 0x0001, 0x8000, 0x0000, 0xABCD};
    unsigned char px[12];
    membuf m;
    alvis_image img;
    char err[256];
    int i;
    for (i = 0; i < 6; i++) { px[2 * i] = (unsigned char)(v[i] >> 8); px[2 * i + 1] = (unsigned char)(v[i] & 255); }
    m = make_png(2, 1, PNG_COLOR_TYPE_RGB, 16, px, 6, NULL, 0);
    CHECK(alvis_image_decode_memory(m.p, m.n, "rgb16", 1, &img, err, sizeof err) == ALVIS_OK);
    CHECK(img.width == 2 && img.height == 1);
    if (img.rgb)
        for (i = 0; i < 6; i++) CHECK_NEAR(img.rgb[i], eotf(v[i] / 65535.0), 1e-6);
    alvis_image_free(&img);
    free(m.p);
}

static void test_png_gray_and_palette(void) {
    static const unsigned char gray[4] = {0, 50, 128, 255};
    static const png_color pal[3] = {{255, 0, 0}, {0, 77, 0}, {12, 34, 210}};
    static const unsigned char idx[4] = {2, 0, 1, 2};
    membuf m = make_png(2, 2, PNG_COLOR_TYPE_GRAY, 8, gray, 1, NULL, 0);
    alvis_image img;
    char err[256];
    int i, k;
    CHECK(alvis_image_decode_memory(m.p, m.n, "gray", 1, &img, err, sizeof err) == ALVIS_OK);
    CHECK(img.width == 2 && img.height == 2);
    if (img.rgb)
        for (i = 0; i < 4; i++)
            for (k = 0; k < 3; k++) CHECK_NEAR(img.rgb[i * 3 + k], eotf(gray[i] / 255.0), 1e-6);
    alvis_image_free(&img);
    free(m.p);
    m = make_png(2, 2, PNG_COLOR_TYPE_PALETTE, 8, idx, 1, pal, 3);
    CHECK(alvis_image_decode_memory(m.p, m.n, "pal", 1, &img, err, sizeof err) == ALVIS_OK);
    if (img.rgb)
        for (i = 0; i < 4; i++) {
            CHECK_NEAR(img.rgb[i * 3 + 0], eotf(pal[idx[i]].red / 255.0), 1e-6);
            CHECK_NEAR(img.rgb[i * 3 + 1], eotf(pal[idx[i]].green / 255.0), 1e-6);
            CHECK_NEAR(img.rgb[i * 3 + 2], eotf(pal[idx[i]].blue / 255.0), 1e-6);
        }
    alvis_image_free(&img);
    free(m.p);
}

static void test_truncated_png(void) {
    unsigned char px[16 * 16 * 3];
    membuf m;
    alvis_image img;
    char err[256];
    size_t i;
    alvis_status st;
    for (i = 0; i < sizeof px; i++) px[i] = (unsigned char)(i * 37u + (i >> 4));
    m = make_png(16, 16, PNG_COLOR_TYPE_RGB, 8, px, 3, NULL, 0);
    st = alvis_image_decode_memory(m.p, m.n / 2, "half.png", 1, &img, err, sizeof err);
    CHECK(st == ALVIS_E_PARSE);
    CHECK(img.rgb == NULL && img.width == 0);
    CHECK(strncmp(err, "half.png: ", 10) == 0);
    /* only the signature */
    st = alvis_image_decode_memory(m.p, 8, "sig.png", 1, &img, err, sizeof err);
    CHECK(st == ALVIS_E_PARSE);
    CHECK(img.rgb == NULL);
    free(m.p);
}

static void test_garbage_and_empty(void) {
    static const char junk[] = "this is not an image at all, just text";
    alvis_image img;
    char err[256];
    CHECK(alvis_image_decode_memory(junk, sizeof junk, "junk.bin", 1, &img, err, sizeof err) ==
          ALVIS_E_UNSUPPORTED);
    CHECK(strstr(err, "junk.bin") == err);
    CHECK(alvis_image_decode_memory(junk, 0, "empty", 1, &img, err, sizeof err) == ALVIS_E_PARSE);
    CHECK(img.rgb == NULL);
    /* a JPEG header followed by garbage */
    {
        unsigned char bad[64];
        memset(bad, 0x5A, sizeof bad);
        bad[0] = 0xFF; bad[1] = 0xD8; bad[2] = 0xFF;
        CHECK(alvis_image_decode_memory(bad, sizeof bad, "bad.jpg", 1, &img, err, sizeof err) !=
              ALVIS_OK);
        CHECK(img.rgb == NULL);
    }
}

/* A JPEG made here by libav's MJPEG encoder (a flat colour, 4:2:0 full range) goes through the
 * libswscale path; a flat block survives JPEG up to a code value or two. */
static void test_jpeg_flat(void) {
    const AVCodec *enc = avcodec_find_encoder(AV_CODEC_ID_MJPEG);
    AVCodecContext *c;
    AVFrame *f;
    AVPacket *pkt;
    alvis_image img;
    char err[256];
    int x, y, ok = 0;
    /* RGB (180, 100, 60) in BT.601 full range */
    const double R = 180, G = 100, B = 60;
    const double Y = 0.299 * R + 0.587 * G + 0.114 * B;
    const double Cb = 128 - 0.168736 * R - 0.331264 * G + 0.5 * B;
    const double Cr = 128 + 0.5 * R - 0.418688 * G - 0.081312 * B;
    if (!enc) SKIP("no MJPEG encoder in this libav");
    c = avcodec_alloc_context3(enc);
    f = av_frame_alloc();
    pkt = av_packet_alloc();
    c->width = 32;
    c->height = 16;
    c->pix_fmt = AV_PIX_FMT_YUVJ420P;
    c->time_base.num = 1;
    c->time_base.den = 25;
    c->flags |= AV_CODEC_FLAG_QSCALE;
    c->global_quality = FF_QP2LAMBDA * 2;
    if (avcodec_open2(c, enc, NULL) >= 0) {
        f->format = c->pix_fmt;
        f->width = c->width;
        f->height = c->height;
        f->quality = c->global_quality;
        if (av_frame_get_buffer(f, 0) >= 0) {
            for (y = 0; y < 16; y++)
                for (x = 0; x < 32; x++) f->data[0][y * f->linesize[0] + x] = (uint8_t)lround(Y);
            for (y = 0; y < 8; y++)
                for (x = 0; x < 16; x++) {
                    f->data[1][y * f->linesize[1] + x] = (uint8_t)lround(Cb);
                    f->data[2][y * f->linesize[2] + x] = (uint8_t)lround(Cr);
                }
            if (avcodec_send_frame(c, f) >= 0 && avcodec_send_frame(c, NULL) >= 0 &&
                avcodec_receive_packet(c, pkt) >= 0)
                ok = 1;
        }
    }
    CHECK(ok);
    if (ok) {
        CHECK(alvis_image_decode_memory(pkt->data, (size_t)pkt->size, "flat.jpg", 1, &img, err,
                                        sizeof err) == ALVIS_OK);
        CHECK(img.width == 32 && img.height == 16);
        if (img.rgb) {
            /* centre texel against the sRGB EOTF of the source colour, +-3 code values */
            const float *p = img.rgb + (8 * 32 + 16) * 3;
            CHECK(fabs(p[0] - eotf(R / 255)) < eotf((R + 3) / 255) - eotf(R / 255));
            CHECK(fabs(p[1] - eotf(G / 255)) < eotf((G + 3) / 255) - eotf(G / 255));
            CHECK(fabs(p[2] - eotf(B / 255)) < eotf((B + 3) / 255) - eotf(B / 255));
        }
        alvis_image_free(&img);
        /* the same JPEG cut in half */
        CHECK(alvis_image_decode_memory(pkt->data, (size_t)pkt->size / 2, "cut.jpg", 1, &img, err,
                                        sizeof err) != ALVIS_OK);
        CHECK(img.rgb == NULL);
    }
    av_packet_free(&pkt);
    av_frame_free(&f);
    avcodec_free_context(&c);
}

static void test_missing_file(void) {
    alvis_image img;
    char err[256], path[300];
    snprintf(path, sizeof path, "%s/does_not_exist.png", tmpdir);
    CHECK(alvis_image_load(path, 1, &img, err, sizeof err) == ALVIS_E_IO);
    CHECK(strstr(err, path) == err);
    CHECK(strchr(err, '\n') == NULL);
    CHECK(img.rgb == NULL);
    /* errlen 0: no write, same status */
    CHECK(alvis_image_load(path, 1, &img, NULL, 0) == ALVIS_E_IO);
}

int main(void) {
    snprintf(tmpdir, sizeof tmpdir, "/tmp/alvis_test_image_XXXXXX");
    if (!mkdtemp(tmpdir)) {
        printf("0 passed, 1 failed\n");
        return 1;
    }
    RUN(test_png_rgb8_srgb);
    RUN(test_png_rgb16);
    RUN(test_png_gray_and_palette);
    RUN(test_truncated_png);
    RUN(test_garbage_and_empty);
    RUN(test_jpeg_flat);
    RUN(test_missing_file);
    child_rm_tree(tmpdir);
    TEST_MAIN_END();
}
