/* Tests platform/image_io.c: PFM bytes and round trips (both byte orders, colour and gray),
 * the PFM reader's rejections, PNG's sRGB encoding decoded back by libpng itself, and
 * whole-or-nothing output. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "alvis_io.h"
#include "child.h"
#include "harness.h"

static char dir[64];

static const char *path_in(const char *name) { return child_path(dir, name); }

static size_t read_bytes(const char *path, unsigned char *dest, size_t cap) {
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f) return 0;
    n = fread(dest, 1, cap, f);
    fclose(f);
    return n;
}

/* number of directory entries other than . and .. */
static void clear_dir(void) {
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d) return;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) remove(path_in(e->d_name));
    closedir(d);
}

static void put_le(unsigned char *p, float v) {
    uint32_t u;
    memcpy(&u, &v, 4);
    p[0] = (unsigned char)u; p[1] = (unsigned char)(u >> 8);
    p[2] = (unsigned char)(u >> 16); p[3] = (unsigned char)(u >> 24);
}

static void put_be(unsigned char *p, float v) {
    uint32_t u;
    memcpy(&u, &v, 4);
    p[3] = (unsigned char)u; p[2] = (unsigned char)(u >> 8);
    p[1] = (unsigned char)(u >> 16); p[0] = (unsigned char)(u >> 24);
}

/* The file is "PF\n3 2\n-1.0\n" then little-endian floats, bottom row first. */
static void test_pfm_write_bytes(void) {
    float rgb[2 * 3 * 3];
    unsigned char buf[512], expect[4];
    const char *hdr = "PF\n3 2\n-1.0\n";
    size_t n, h = strlen(hdr);
    int i;
    char err[256] = "";
    clear_dir();
    for (i = 0; i < 18; i++) rgb[i] = (float)i * 0.25f - 1.0f;
    CHECK(alvis_pfm_write(path_in("a.pfm"), rgb, 3, 2, err, sizeof err) == ALVIS_OK);
    n = read_bytes(path_in("a.pfm"), buf, sizeof buf);
    CHECK(n == h + 18 * 4);
    CHECK(memcmp(buf, hdr, h) == 0);
    /* first sample in the file = row 1 (bottom), pixel 0, red = rgb[9] */
    put_le(expect, rgb[9]);
    CHECK(memcmp(buf + h, expect, 4) == 0);
    put_le(expect, rgb[0]); /* top row starts after the bottom row's 9 floats */
    CHECK(memcmp(buf + h + 9 * 4, expect, 4) == 0);
    CHECK(child_count_entries(dir) == 1); /* no temporary left behind */
}

static void test_pfm_round_trip_keeps_nonfinite(void) {
    float rgb[4 * 3 * 3];
    alvis_image im;
    char err[256] = "";
    int i, same = 1;
    clear_dir();
    for (i = 0; i < 36; i++) rgb[i] = (float)(i * i) * 0.01f - 3.0f;
    rgb[4] = NAN;
    rgb[7] = INFINITY;
    rgb[8] = -INFINITY;
    rgb[30] = 1e30f;
    CHECK(alvis_pfm_write(path_in("r.pfm"), rgb, 4, 3, err, sizeof err) == ALVIS_OK);
    CHECK(alvis_pfm_read(path_in("r.pfm"), &im, err, sizeof err) == ALVIS_OK);
    CHECK(im.width == 4 && im.height == 3 && im.rgb);
    if (!im.rgb) return;
    for (i = 0; i < 36; i++) {
        if (i == 4) same &= isnan(im.rgb[i]) != 0;
        else same &= memcmp(&im.rgb[i], &rgb[i], 4) == 0;
    }
    CHECK(same);
    alvis_image_free(&im);
    /* read_linear sniffs the magic, whatever the name */
    CHECK(rename(path_in("r.pfm"), path_in("r.dat")) == 0);
    CHECK(alvis_image_read_linear(path_in("r.dat"), &im, err, sizeof err) == ALVIS_OK);
    CHECK(im.width == 4 && im.rgb && im.rgb[35] == rgb[35]);
    alvis_image_free(&im);
}

/* Big-endian colour (scale +1) and little-endian gray (Pf, scale -2.5: magnitude ignored). */
static void test_pfm_read_byte_orders_and_gray(void) {
    unsigned char buf[256];
    const char *h1 = "PF\n2 1\n1.0\n", *h2 = "Pf   2\n2\n-2.5\n";
    size_t n1 = strlen(h1), n2 = strlen(h2);
    float v[6] = {0.5f, -1.25f, 3.0f, 1e-3f, 7.0f, 100.0f};
    alvis_image im;
    char err[256] = "";
    int i;
    memcpy(buf, h1, n1);
    for (i = 0; i < 6; i++) put_be(buf + n1 + 4 * i, v[i]);
    child_write_file(path_in("be.pfm"), buf, n1 + 24);
    CHECK(alvis_pfm_read(path_in("be.pfm"), &im, err, sizeof err) == ALVIS_OK);
    CHECK(im.width == 2 && im.height == 1);
    if (im.rgb) {
        for (i = 0; i < 6; i++) CHECK(im.rgb[i] == v[i]);
        alvis_image_free(&im);
    }
    /* gray 2x2: file rows bottom first: bottom = {1,2}, top = {3,4} */
    memcpy(buf, h2, n2);
    for (i = 0; i < 4; i++) put_le(buf + n2 + 4 * i, (float)(i + 1));
    child_write_file(path_in("g.pfm"), buf, n2 + 16);
    CHECK(alvis_pfm_read(path_in("g.pfm"), &im, err, sizeof err) == ALVIS_OK);
    CHECK(im.width == 2 && im.height == 2);
    if (im.rgb) {
        CHECK(im.rgb[0] == 3.0f && im.rgb[1] == 3.0f && im.rgb[2] == 3.0f); /* top-left */
        CHECK(im.rgb[3] == 4.0f && im.rgb[5] == 4.0f);
        CHECK(im.rgb[6] == 1.0f && im.rgb[11] == 2.0f); /* bottom row */
        alvis_image_free(&im);
    }
}

static alvis_status read_text(const char *text, size_t extra_bytes, char *err) {
    unsigned char buf[512];
    size_t n = strlen(text);
    alvis_image im;
    alvis_status st;
    memcpy(buf, text, n);
    memset(buf + n, 0, extra_bytes);
    child_write_file(path_in("bad.pfm"), buf, n + extra_bytes);
    st = alvis_pfm_read(path_in("bad.pfm"), &im, err, 256);
    if (st == ALVIS_OK) alvis_image_free(&im);
    else CHECK(im.rgb == NULL && im.width == 0);
    return st;
}

static void test_pfm_read_rejects(void) {
    char err[256] = "", prefix[300];
    alvis_image im;
    CHECK(read_text("PF\n2 2\n-1.0\n", 47, err) == ALVIS_E_PARSE); /* 1 byte short */
    CHECK(strstr(err, "truncated") != NULL);
    snprintf(prefix, sizeof prefix, "%s: ", path_in("bad.pfm"));
    CHECK(strncmp(err, prefix, strlen(prefix)) == 0); /* "FILE: problem" */
    CHECK(read_text("PF\n2 2\n-1.0\n", 48, err) == ALVIS_OK);
    CHECK(read_text("P6\n2 2\n255\n", 48, err) == ALVIS_E_PARSE);
    CHECK(read_text("PF\n0 2\n-1.0\n", 48, err) == ALVIS_E_PARSE);
    CHECK(read_text("PF\n2 -2\n-1.0\n", 48, err) == ALVIS_E_PARSE);
    CHECK(read_text("PF\n40000 1\n-1.0\n", 48, err) == ALVIS_E_PARSE);
    CHECK(read_text("PF\n32768 32768\n-1.0\n", 48, err) == ALVIS_E_PARSE); /* > 2^26 px */
    CHECK(read_text("PF\n2 2\n0.0\n", 48, err) == ALVIS_E_PARSE);
    CHECK(read_text("PF\n2 2\nnan\n", 48, err) == ALVIS_E_PARSE);
    CHECK(read_text("PF\n2 2\n-1.0x\n", 48, err) == ALVIS_E_PARSE);
    CHECK(read_text("PF\n2 2", 0, err) == ALVIS_E_PARSE);
    CHECK(read_text("", 0, err) == ALVIS_E_PARSE);
    CHECK(alvis_pfm_read(path_in("missing.pfm"), &im, err, sizeof err) == ALVIS_E_IO);
    CHECK(alvis_image_read_linear(path_in("missing.png"), &im, err, sizeof err) == ALVIS_E_IO);
}

static void test_png_srgb_encoding(void) {
    /* 3x2: top row 0, 1, 0.5; bottom row 0.002, NaN, 2.0 (and negative, inf in g/b) */
    float rgb[18] = {0, 0, 0, 1, 1, 1, 0.5f, 0.5f, 0.5f,
                     0.002f, 0.002f, 0.002f, NAN, -1.0f, INFINITY, 2.0f, 0.0031308f, 0.2f};
    unsigned char px[18];
    png_image img;
    char err[256] = "";
    clear_dir();
    CHECK(alvis_png_write(path_in("s.png"), rgb, 3, 2, err, sizeof err) == ALVIS_OK);
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    CHECK(png_image_begin_read_from_file(&img, path_in("s.png")) != 0);
    CHECK(img.width == 3 && img.height == 2);
    img.format = PNG_FORMAT_RGB;
    CHECK(png_image_finish_read(&img, NULL, px, 0, NULL) != 0);
    CHECK(px[0] == 0 && px[3] == 255 && px[5] == 255);
    CHECK(px[6] == 188); /* 255 * (1.055 * 0.5^(1/2.4) - 0.055) = 187.52 */
    CHECK(px[9] == 7);   /* 255 * 12.92 * 0.002 = 6.59 (linear segment) */
    CHECK(px[12] == 0 && px[13] == 0 && px[14] == 255); /* NaN -> 0, -1 -> 0, inf -> 255 */
    CHECK(px[15] == 255);
    CHECK(px[16] == 10); /* 255 * 12.92 * 0.0031308 = 10.31 */
    CHECK(px[17] == 124); /* 255 * (1.055 * 0.2^(1/2.4) - 0.055) = 123.9 */
    CHECK(child_count_entries(dir) == 1);
}

static void test_write_dispatch_and_failures(void) {
    float rgb[3] = {1, 2, 3};
    alvis_image im;
    char err[256] = "";
    clear_dir();
    CHECK(alvis_image_write(path_in("x.PFM"), rgb, 1, 1, err, sizeof err) == ALVIS_OK);
    CHECK(alvis_image_read_linear(path_in("x.PFM"), &im, err, sizeof err) == ALVIS_OK);
    CHECK(im.rgb && im.rgb[2] == 3.0f);
    alvis_image_free(&im);
    {
        float g[3] = {0.5f, 0.0f, 1.0f};
        CHECK(alvis_image_write(path_in("x.png"), g, 1, 1, err, sizeof err) == ALVIS_OK);
    }
    /* PNG back through image_decode: 0.5 -> 188 -> ((188/255 + 0.055) / 1.055)^2.4 = 0.50289 */
    CHECK(alvis_image_read_linear(path_in("x.png"), &im, err, sizeof err) == ALVIS_OK);
    CHECK(im.width == 1 && im.height == 1 && im.rgb);
    if (im.rgb) {
        CHECK_NEAR(im.rgb[0], 0.50289, 2e-4);
        CHECK_NEAR(im.rgb[1], 0.0, 1e-7);
        CHECK_NEAR(im.rgb[2], 1.0, 1e-6);
    }
    alvis_image_free(&im);
    CHECK(child_count_entries(dir) == 2);
    CHECK(alvis_image_write(path_in("x.txt"), rgb, 1, 1, err, sizeof err) == ALVIS_E_UNSUPPORTED);
    CHECK(alvis_image_write(path_in("x.pfm"), rgb, 0, 1, err, sizeof err) == ALVIS_E_ARGUMENT);
    CHECK(alvis_image_write(path_in("x.pfm"), NULL, 1, 1, err, sizeof err) == ALVIS_E_ARGUMENT);
    CHECK(alvis_pfm_write(path_in("no/such/dir/x.pfm"), rgb, 1, 1, err, sizeof err) == ALVIS_E_IO);
    CHECK(alvis_png_write(path_in("no/such/dir/x.png"), rgb, 1, 1, err, sizeof err) == ALVIS_E_IO);
    CHECK(child_count_entries(dir) == 2); /* failures leave nothing */
    /* replacing an existing file is whole: the old one stays until the new one is complete */
    CHECK(alvis_pfm_write(path_in("x.PFM"), rgb, 1, 1, err, sizeof err) == ALVIS_OK);
    CHECK(child_count_entries(dir) == 2);
}

int main(void) {
    snprintf(dir, sizeof dir, "/tmp/alvis_imgio_XXXXXX");
    if (!mkdtemp(dir)) {
        printf("0 passed, 1 failed\n");
        return 1;
    }
    RUN(test_pfm_write_bytes);
    RUN(test_pfm_round_trip_keeps_nonfinite);
    RUN(test_pfm_read_byte_orders_and_gray);
    RUN(test_pfm_read_rejects);
    RUN(test_png_srgb_encoding);
    RUN(test_write_dispatch_and_failures);
    clear_dir();
    rmdir(dir);
    TEST_MAIN_END();
}
