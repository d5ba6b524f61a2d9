/* alvis tests: video decode and encode (platform/video.c, platform/video_encode.c).
 *
 * Every video here is generated into a temporary folder through the public encoder API, from
 * frames whose content is known exactly (solid sRGB codes), so the decoded colours are checked
 * against the sRGB EOTF of those codes, not against the decoder's own output. The PNG inputs
 * are written with libpng directly, independently of the libav encoder. */
#define _DEFAULT_SOURCE /* mkdtemp */
#include <dirent.h>
#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "alvis_io.h"
#include "alvis_video.h"
#include "child.h"
#include "harness.h"

static char tdir[256];
static char errbuf[1024];

static const char *tpath(const char *name) { return child_path(tdir, name); }

static double eotf(double c) { return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4); }

/* frame k's colour as 8-bit sRGB codes: consecutive frames differ by >= 40 codes somewhere */
static void code_of(int64_t k, int rgb[3]) {
    rgb[0] = (int)((k * 67 + 30) % 200) + 30;
    rgb[1] = (int)((k * 41 + 120) % 190) + 40;
    rgb[2] = (int)((k * 97 + 60) % 210) + 20;
}

static void solid_gen(int64_t k, int w, int h, float *rgb, void *user) {
    (void)user;
    int c[3];
    code_of(k, c);
    for (int i = 0; i < w * h; i++)
        for (int ch = 0; ch < 3; ch++) rgb[i * 3 + ch] = (float)eotf(c[ch] / 255.0);
}

static void demo_gen(int64_t k, int w, int h, float *rgb, void *user) {
    (void)user;
    alvis_video_demo_frame(k, 24.0, w, h, rgb);
}

/* mean of each channel over the image */
static void mean_rgb(const float *rgb, int w, int h, double m[3]) {
    m[0] = m[1] = m[2] = 0;
    for (int i = 0; i < w * h; i++)
        for (int ch = 0; ch < 3; ch++) m[ch] += rgb[i * 3 + ch];
    for (int ch = 0; ch < 3; ch++) m[ch] /= (double)w * h;
}

/* max over channels of |mean - expected linear colour of frame k| */
static double frame_err(const float *rgb, int w, int h, int64_t k) {
    double m[3], e = 0;
    int c[3];
    mean_rgb(rgb, w, h, m);
    code_of(k, c);
    for (int ch = 0; ch < 3; ch++) {
        double d = fabs(m[ch] - eotf(c[ch] / 255.0));
        if (d > e) e = d;
    }
    return e;
}

static void rm_tree(const char *d) {
    DIR *dp = opendir(d);
    if (!dp) return;
    struct dirent *e;
    char p[1024];
    while ((e = readdir(dp))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        snprintf(p, sizeof p, "%s/%s", d, e->d_name);
        struct stat sb;
        if (stat(p, &sb) == 0 && S_ISDIR(sb.st_mode)) rm_tree(p);
        else remove(p);
    }
    closedir(dp);
    rmdir(d);
}

/* the error is one line that starts with "PATH: " */
static int err_names(const char *path) {
    size_t n = strlen(path);
    return !strncmp(errbuf, path, n) && errbuf[n] == ':' && errbuf[n + 1] == ' ' &&
           strlen(errbuf) > n + 2 && !strchr(errbuf, '\n');
}

/* an 8-bit RGB PNG written with libpng: pixel (x, y) = codes(x, y) */
static int write_png(const char *path, int w, int h, void (*codes)(int x, int y, uint8_t *c)) {
    FILE *fp = fopen(path, "wb");
    if (!fp) return 0;
    png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(p);
    if (setjmp(png_jmpbuf(p))) {
        png_destroy_write_struct(&p, &info);
        fclose(fp);
        return 0;
    }
    png_init_io(p, fp);
    png_set_IHDR(p, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(p, info);
    uint8_t row[3 * 64];
    for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++) codes(x, y, row + 3 * x);
        png_write_row(p, row);
    }
    png_write_end(p, NULL);
    png_destroy_write_struct(&p, &info);
    return fclose(fp) == 0;
}

static void white_codes(int x, int y, uint8_t *c) {
    (void)x; (void)y;
    c[0] = c[1] = c[2] = 255;
}

/* left half red-ish (200, 10, 10), right half (10, 10, 200): cover crops visibly */
static void halves_codes(int x, int y, uint8_t *c) {
    (void)y;
    c[0] = x < 4 ? 200 : 10;
    c[1] = 10;
    c[2] = x < 4 ? 10 : 200;
}

static void copy_half(const char *src, const char *dst) {
    FILE *f = fopen(src, "rb");
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n);
    size_t got = fread(b, 1, (size_t)n, f);
    fclose(f);
    FILE *g = fopen(dst, "wb");
    fwrite(b, 1, got / 2, g);
    fclose(g);
    free(b);
}

/* ---------------------------------------------------------------------------------------- */

static void test_frame_path(void) {
    char d[64];
    CHECK(alvis_frame_path("frames/%04d.png", 7, d, sizeof d) == ALVIS_OK && !strcmp(d, "frames/0007.png"));
    CHECK(alvis_frame_path("f%d.png", 12345, d, sizeof d) == ALVIS_OK && !strcmp(d, "f12345.png"));
    CHECK(alvis_frame_path("100%%_%02d.png", 3, d, sizeof d) == ALVIS_OK && !strcmp(d, "100%_03.png"));
    CHECK(alvis_frame_path("%04d.png", 123456, d, sizeof d) == ALVIS_OK && !strcmp(d, "123456.png"));
    CHECK(alvis_frame_path("frames.png", 1, d, sizeof d) == ALVIS_E_ARGUMENT);      /* none */
    CHECK(alvis_frame_path("%d_%d.png", 1, d, sizeof d) == ALVIS_E_ARGUMENT);       /* two */
    CHECK(alvis_frame_path("%s.png", 1, d, sizeof d) == ALVIS_E_ARGUMENT);          /* not %d */
    CHECK(alvis_frame_path("%4d.png", 1, d, sizeof d) == ALVIS_E_ARGUMENT);         /* no zero */
    CHECK(alvis_frame_path("a%", 1, d, sizeof d) == ALVIS_E_ARGUMENT);              /* trailing */
    CHECK(alvis_frame_path("%017d", 1, d, sizeof d) == ALVIS_E_ARGUMENT);           /* width */
    CHECK(alvis_frame_path("%d", -1, d, sizeof d) == ALVIS_E_ARGUMENT);
    CHECK(alvis_frame_path(NULL, 1, d, sizeof d) == ALVIS_E_ARGUMENT);
    CHECK(alvis_frame_path("%04d.png", 1, d, 8) == ALVIS_E_CAPACITY && d[0] == 0);  /* needs 9 */
    CHECK(alvis_frame_path("%04d.png", 1, d, 9) == ALVIS_OK);
    CHECK(alvis_frame_pattern_valid("x/%03d.png") && !alvis_frame_pattern_valid("x.mp4"));
}

static void test_source_frame(void) {
    /* 24 fps clip on a 60 fps output: t = k / 60, frame floor(t * 24) */
    CHECK(alvis_video_source_frame(0, 60, 24, 100, 0) == 0);
    CHECK(alvis_video_source_frame(5, 60, 24, 100, 0) == 2);  /* 2.0 exactly: epsilon keeps it */
    CHECK(alvis_video_source_frame(4, 60, 24, 100, 0) == 1);  /* 1.6 */
    CHECK(alvis_video_source_frame(10, 30, 30, 100, 0) == 10); /* same rate: identity */
    CHECK(alvis_video_source_frame(3, 29.97, 29.97, 100, 0) == 3);
    CHECK(alvis_video_source_frame(260, 60, 24, 100, 1) == 4); /* 104 mod 100 */
    CHECK(alvis_video_source_frame(260, 60, 24, 100, 0) == 99); /* clamped */
    CHECK(alvis_video_source_frame(-1, 60, 24, 100, 0) == -1);
    CHECK(alvis_video_source_frame(1, 0, 24, 100, 0) == -1);
    CHECK(alvis_video_source_frame(1, 60, NAN, 100, 0) == -1);
    CHECK(alvis_video_source_frame(1, INFINITY, 24, 100, 0) == -1);
    CHECK(alvis_video_source_frame(1, 60, 24, 0, 1) == -1);
}

#define SW 64
#define SH 48
#define SN 60

/* h264 4:2:0 of a solid frame: the chroma planes are constant, so subsampling loses nothing
 * and the codec codes a flat block nearly exactly at crf 18; what remains is the 8-bit
 * RGB -> limited-range YUV -> RGB rounding (Y has 219 levels, Cb/Cr 224): up to ~1.5 sRGB
 * codes, i.e. <= 1.5/255 * 2.3 (the steepest slope of the EOTF over [0, 1]) = 0.0135 in
 * linear. Tolerance 0.015. */
#define SOLID_TOL 0.015

static void test_h264_solid(void) {
    const char *p = tpath("solid.mp4");
    alvis_video_writer_desc d = {0};
    d.gop = 8;
    alvis_status st = alvis_video_encode(p, SW, SH, 24.0, SN, &d, solid_gen, NULL, errbuf, sizeof errbuf);
    CHECK(st == ALVIS_OK);
    if (st != ALVIS_OK) { fprintf(stderr, "%s\n", errbuf); return; }
    alvis_video *v;
    CHECK(alvis_video_open(p, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    alvis_video_info in;
    alvis_video_get_info(v, &in);
    CHECK(in.width == SW && in.height == SH);
    CHECK_NEAR(in.fps, 24.0, 1e-9);
    CHECK(in.frame_count == SN);
    CHECK_NEAR(in.duration, SN / 24.0, 1e-9);
    CHECK(!strcmp(in.codec, "h264"));
    CHECK(in.colorspace == 1 /* AVCOL_SPC_BT709 */ && in.full_range == 0);
    CHECK(alvis_video_last_index(v) == -1);
    static float rgb[SW * SH * 3];
    double worst = 0;
    for (int k = 0; k < SN; k++) { /* sequential fast path */
        CHECK(alvis_video_read(v, k, SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
        double e = frame_err(rgb, SW, SH, k);
        if (e > worst) worst = e;
    }
    CHECK(worst <= SOLID_TOL);
    printf("h264 solid colours: worst mean error %.5f (linear)\n", worst);
    CHECK(alvis_video_last_index(v) == SN - 1);
    /* backward seek, short forward, far forward (seek), backward to 0, repeat */
    static const int order[] = {37, 3, 17, 59, 0, 0, 8, 9, 56, 1};
    for (size_t i = 0; i < sizeof order / sizeof *order; i++) {
        int k = order[i];
        CHECK(alvis_video_read(v, k, SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
        CHECK(frame_err(rgb, SW, SH, k) <= SOLID_TOL);
        CHECK(alvis_video_last_index(v) == k);
    }
    /* out of range is an argument error that names the file; the last index is unchanged */
    CHECK(alvis_video_read(v, SN, SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
    CHECK(err_names(p));
    CHECK(alvis_video_read(v, 0, 0, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
    CHECK(alvis_video_last_index(v) == 1);
    alvis_video_close(v);

    /* the truncated copy: the mp4 index (moov) is written at the end, so half a file has no
     * index and fails at open */
    const char *half = tpath("half.mp4");
    copy_half(p, half);
    v = NULL;
    CHECK(alvis_video_open(half, &v, errbuf, sizeof errbuf) == ALVIS_E_PARSE && v == NULL);
    CHECK(err_names(half));
}

/* a mkv with the fallback codec (mpeg4 part 2 at a fixed bit rate), then cut in half: a
 * truncated mkv opens with the whole frames before the cut */
static void test_mkv_mpeg4_and_truncated(void) {
    const char *p = tpath("solid.mkv");
    alvis_video_writer_desc d = {0};
    d.codec = "mpeg4";
    d.gop = 6;
    d.bit_rate = 2000000;
    CHECK(alvis_video_encode(p, SW, SH, 25.0, 40, &d, solid_gen, NULL, errbuf, sizeof errbuf) == ALVIS_OK);
    alvis_video *v;
    CHECK(alvis_video_open(p, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    alvis_video_info in;
    alvis_video_get_info(v, &in);
    CHECK(in.frame_count == 40 && !strcmp(in.codec, "mpeg4"));
    CHECK_NEAR(in.fps, 25.0, 1e-9);
    static float rgb[SW * SH * 3];
    /* mpeg4 at 2 Mbit/s for 64x48 is near-lossless on flat frames; same rounding argument, a
     * looser 0.03 for its coarser DC quantizer */
    static const int order[] = {0, 1, 39, 20, 5, 6, 33};
    for (size_t i = 0; i < sizeof order / sizeof *order; i++) {
        CHECK(alvis_video_read(v, order[i], SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
        CHECK(frame_err(rgb, SW, SH, order[i]) <= 0.03);
    }
    alvis_video_close(v);

    const char *half = tpath("half.mkv");
    copy_half(p, half);
    /* a truncated mkv is refused like a truncated mp4 (its header announces 40 frames) */
    CHECK(alvis_video_open(half, &v, errbuf, sizeof errbuf) == ALVIS_E_PARSE && !v);
    CHECK(strstr(errbuf, half) && strstr(errbuf, "truncated"));
}

/* webm with vp8 or vp9 where the encoders exist */
static void test_webm(void) {
    const char *p = tpath("solid.webm");
    alvis_video_writer_desc d = {0};
    d.gop = 8;
    alvis_status st = alvis_video_encode(p, SW, SH, 24.0, 12, &d, solid_gen, NULL, errbuf, sizeof errbuf);
    if (st == ALVIS_E_UNSUPPORTED) SKIP("no vp8/vp9 encoder in this libavcodec");
    CHECK(st == ALVIS_OK);
    alvis_video *v;
    CHECK(alvis_video_open(p, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (!v) return;
    alvis_video_info in;
    alvis_video_get_info(v, &in);
    CHECK(in.frame_count == 12);
    static float rgb[SW * SH * 3];
    static const int order[] = {0, 11, 4, 5};
    for (size_t i = 0; i < sizeof order / sizeof *order; i++) {
        CHECK(alvis_video_read(v, order[i], SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
        CHECK(frame_err(rgb, SW, SH, order[i]) <= 0.03); /* realtime vp9 on flat frames */
    }
    alvis_video_close(v);
}

/* y4m: uncompressed yuv420p, only the YUV rounding remains */
static void test_y4m(void) {
    const char *p = tpath("solid.y4m");
    alvis_status st = alvis_video_encode(p, SW, SH, 30.0, 10, NULL, solid_gen, NULL, errbuf, sizeof errbuf);
    if (st == ALVIS_E_UNSUPPORTED) SKIP("no yuv4mpegpipe muxer with rawvideo");
    CHECK(st == ALVIS_OK);
    alvis_video *v;
    CHECK(alvis_video_open(p, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (!v) return;
    alvis_video_info in;
    alvis_video_get_info(v, &in);
    CHECK(in.frame_count == 10 && in.width == SW && in.height == SH);
    CHECK_NEAR(in.fps, 30.0, 1e-9);
    static float rgb[SW * SH * 3];
    static const int order[] = {0, 9, 2, 3};
    for (size_t i = 0; i < sizeof order / sizeof *order; i++) {
        CHECK(alvis_video_read(v, order[i], SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
        CHECK(frame_err(rgb, SW, SH, order[i]) <= SOLID_TOL);
    }
    alvis_video_close(v);
    /* a y4m header with no frame is a file with zero frames */
    const char *z = tpath("empty.y4m");
    const char hdr[] = "YUV4MPEG2 W64 H48 F30:1 Ip A1:1 C420jpeg\n";
    child_write_file(z, hdr, sizeof hdr - 1);
    v = NULL;
    CHECK(alvis_video_open(z, &v, errbuf, sizeof errbuf) == ALVIS_E_PARSE && !v);
    CHECK(err_names(z));
}

/* a still PNG is a one-frame video; fit rules on a 2:1 image into a 1:1 output */
static void test_png_still_and_fit(void) {
    const char *p = tpath("white.png");
    CHECK(write_png(p, 8, 4, white_codes));
    alvis_video *v;
    CHECK(alvis_video_open(p, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (!v) return;
    alvis_video_info in;
    alvis_video_get_info(v, &in);
    CHECK(in.width == 8 && in.height == 4 && in.frame_count == 1);
    CHECK_NEAR(in.fps, 1.0, 0);
    float o[8 * 8 * 3];
    /* contain: 8x4 content in rows 2..5, rows 0-1 and 6-7 black */
    CHECK(alvis_video_read(v, 0, 8, 8, ALVIS_FIT_CONTAIN, o, errbuf, sizeof errbuf) == ALVIS_OK);
    int bars_ok = 1, inside_ok = 1;
    for (int y = 0; y < 8; y++)
        for (int x = 0; x < 8; x++)
            for (int c = 0; c < 3; c++) {
                float val = o[(y * 8 + x) * 3 + c];
                if (y < 2 || y >= 6) bars_ok &= val == 0.0f;
                else inside_ok &= fabsf(val - 1.0f) < 1e-5f;
            }
    CHECK(bars_ok && inside_ok);
    /* into 5x5: content 5 x 2.5 rows centred at rows 1.25..3.75: row 0 black, row 1 75% lit,
     * row 2 full, row 3 75%, row 4 black (area coverage) */
    float q[5 * 5 * 3];
    CHECK(alvis_video_read(v, 0, 5, 5, ALVIS_FIT_CONTAIN, q, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK_NEAR(q[(0 * 5 + 2) * 3], 0.0, 1e-6);
    CHECK_NEAR(q[(1 * 5 + 2) * 3], 0.75, 1e-5);
    CHECK_NEAR(q[(2 * 5 + 2) * 3], 1.0, 1e-5);
    CHECK_NEAR(q[(3 * 5 + 2) * 3], 0.75, 1e-5);
    CHECK_NEAR(q[(4 * 5 + 2) * 3], 0.0, 1e-6);
    /* stretch fills everything */
    CHECK(alvis_video_read(v, 0, 8, 8, ALVIS_FIT_STRETCH, o, errbuf, sizeof errbuf) == ALVIS_OK);
    double m[3];
    mean_rgb(o, 8, 8, m);
    CHECK_NEAR(m[0], 1.0, 1e-5);
    CHECK(alvis_video_last_index(v) == 0);
    CHECK(alvis_video_read(v, 1, 8, 8, ALVIS_FIT_STRETCH, o, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
    alvis_video_close(v);

    /* cover: the 8x4 halves image into 2x2 keeps the centre 4x4 (columns 2..5): left output
     * column = source columns 2,3 (red), right = 4,5 (blue); no bars */
    const char *h = tpath("halves.png");
    CHECK(write_png(h, 8, 4, halves_codes));
    CHECK(alvis_video_open(h, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (!v) return;
    float c2[2 * 2 * 3];
    CHECK(alvis_video_read(v, 0, 2, 2, ALVIS_FIT_COVER, c2, errbuf, sizeof errbuf) == ALVIS_OK);
    double hi = eotf(200 / 255.0), lo = eotf(10 / 255.0);
    CHECK_NEAR(c2[0], hi, 1e-5);
    CHECK_NEAR(c2[2], lo, 1e-5);
    CHECK_NEAR(c2[3], lo, 1e-5);
    CHECK_NEAR(c2[5], hi, 1e-5);
    CHECK_NEAR(c2[(2 + 1) * 3 + 2], hi, 1e-5); /* bottom right blue */
    /* contain into 2x2: each output pixel of the middle... content is 2x1 in rows 0.5..1.5 */
    CHECK(alvis_video_read(v, 0, 2, 2, ALVIS_FIT_CONTAIN, c2, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK_NEAR(c2[0], 0.5 * hi, 1e-5); /* half covered, red half */
    CHECK_NEAR(c2[5], 0.5 * hi, 1e-5);
    alvis_video_close(v);
}

/* PNG sequence out through the writer, back in through a %d pattern */
static void test_png_sequence(void) {
    char dir[300], pat[320];
    snprintf(dir, sizeof dir, "%s/seq", tdir);
    mkdir(dir, 0777);
    snprintf(pat, sizeof pat, "%s/%%03d.png", dir);
    alvis_video_writer_desc d = {0};
    d.first_index = 1;
    CHECK(alvis_video_encode(pat, 6, 4, 24.0, 3, &d, solid_gen, NULL, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(child_exists(tpath("seq/001.png")) && child_exists(tpath("seq/003.png")));
    CHECK(!child_exists(tpath("seq/000.png")) && child_count_entries(dir) == 3); /* no temporaries left */
    alvis_video *v;
    CHECK(alvis_video_open(pat, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (!v) return;
    alvis_video_info in;
    alvis_video_get_info(v, &in);
    CHECK(in.frame_count == 3 && in.width == 6 && in.height == 4);
    float rgb[6 * 4 * 3];
    for (int k = 2; k >= 0; k--) { /* PNG is lossless: exact codes */
        CHECK(alvis_video_read(v, k, 6, 4, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
        CHECK(frame_err(rgb, 6, 4, k) <= 1e-5);
    }
    alvis_video_close(v);
    /* frames are staged until close: abort of a sequence leaves nothing of it */
    char pat2[320];
    snprintf(pat2, sizeof pat2, "%s/b%%d.png", dir);
    alvis_video_writer *w;
    CHECK(alvis_video_writer_open(pat2, 6, 4, 24.0, NULL, &w, errbuf, sizeof errbuf) == ALVIS_OK);
    solid_gen(0, 6, 4, rgb, NULL);
    CHECK(alvis_video_writer_write(w, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(!child_exists(tpath("seq/b0.png")) && child_count_entries(dir) == 4); /* + the staging folder */
    alvis_video_writer_abort(w);
    CHECK(!child_exists(tpath("seq/b0.png")) && child_count_entries(dir) == 3);
    /* an aborted rerun over an existing sequence keeps the earlier frames as they were */
    CHECK(alvis_video_writer_open(pat, 6, 4, 24.0, &d, &w, errbuf, sizeof errbuf) == ALVIS_OK);
    solid_gen(7, 6, 4, rgb, NULL);
    CHECK(alvis_video_writer_write(w, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
    alvis_video_writer_abort(w);
    CHECK(alvis_video_open(pat, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (!v) return;
    CHECK(alvis_video_read(v, 0, 6, 4, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(frame_err(rgb, 6, 4, 0) <= 1e-5);
    alvis_video_close(v);
    CHECK(child_count_entries(dir) == 3);
    /* a PFM sequence: the same staging, the floats kept */
    snprintf(pat2, sizeof pat2, "%s/f%%d.pfm", dir);
    CHECK(alvis_video_encode(pat2, 6, 4, 24.0, 2, NULL, solid_gen, NULL, errbuf, sizeof errbuf) == ALVIS_OK);
    alvis_image img;
    CHECK(alvis_pfm_read(tpath("seq/f1.pfm"), &img, errbuf, sizeof errbuf) == ALVIS_OK);
    if (img.rgb) {
        float want[6 * 4 * 3];
        solid_gen(1, 6, 4, want, NULL);
        CHECK(img.width == 6 && img.height == 4 && !memcmp(img.rgb, want, sizeof want));
        alvis_image_free(&img);
    }
    CHECK(child_count_entries(dir) == 5);
}

/* the demo generator through the same encoder path: decoded frames match the generator */
static void test_demo_content(void) {
    const char *p = tpath("demo.mp4");
    enum { W = 128, H = 72, N = 30 };
    CHECK(alvis_video_encode(p, W, H, 24.0, N, NULL, demo_gen, NULL, errbuf, sizeof errbuf) == ALVIS_OK);
    alvis_video *v;
    CHECK(alvis_video_open(p, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (!v) return;
    static float got[W * H * 3], want[W * H * 3];
    double worst = 0;
    for (int k = 0; k < N; k += 7) {
        CHECK(alvis_video_read(v, k, W, H, ALVIS_FIT_CONTAIN, got, errbuf, sizeof errbuf) == ALVIS_OK);
        alvis_video_demo_frame(k, 24.0, W, H, want);
        double s = 0;
        for (int i = 0; i < W * H * 3; i++) s += fabs(got[i] - want[i]);
        s /= W * H * 3;
        if (s > worst) worst = s;
    }
    /* mean absolute error of a smooth image at crf 18, plus 8-bit rounding */
    CHECK(worst < 0.01);
    alvis_video_close(v);
    /* the band moves: at t = 0.5 s and 2.0 s the brightest column differs by > 1/3 width */
    float *f = want;
    int at[2];
    for (int s = 0; s < 2; s++) {
        alvis_video_demo_frame(s ? 48 : 12, 24.0, W, H, f);
        int best = 0;
        for (int x = 0; x < W; x++)
            if (f[x * 3] > f[best * 3]) best = x;
        at[s] = best;
    }
    CHECK(at[1] - at[0] > W / 3);
    /* the dark interval (3.0 - 3.5 s) */
    alvis_video_demo_frame(76, 24.0, W, H, f);
    double m[3];
    mean_rgb(f, W, H, m);
    CHECK(m[0] < 0.02 && m[1] < 0.02 && m[2] < 0.02);
}

/* the committed demo video, when the test runs from the repository root */
static void test_shipped_demo(void) {
    const char *p = "data/video/demo.mp4";
    if (!child_exists(p)) SKIP("data/video/demo.mp4 not found (not run from the repository root)");
    alvis_video *v;
    CHECK(alvis_video_open(p, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (!v) return;
    alvis_video_info in;
    alvis_video_get_info(v, &in);
    CHECK(in.width == 256 && in.height == 144 && in.frame_count == 144 && !strcmp(in.codec, "h264"));
    CHECK_NEAR(in.fps, 24.0, 1e-9);
    /* a 64x36 copy (what VPL selection reads) of frame 76 is dark, of frame 12 is not */
    float small[64 * 36 * 3];
    double m[3];
    CHECK(alvis_video_read(v, 12, 64, 36, ALVIS_FIT_CONTAIN, small, errbuf, sizeof errbuf) == ALVIS_OK);
    mean_rgb(small, 64, 36, m);
    CHECK(m[0] > 0.1);
    CHECK(alvis_video_read(v, 76, 64, 36, ALVIS_FIT_CONTAIN, small, errbuf, sizeof errbuf) == ALVIS_OK);
    mean_rgb(small, 64, 36, m);
    CHECK(m[0] < 0.03);
    alvis_video_close(v);
}

static void test_bad_inputs(void) {
    alvis_video *v = (alvis_video *)&v; /* must come back NULL */
    const char *missing = tpath("missing.mp4");
    CHECK(alvis_video_open(missing, &v, errbuf, sizeof errbuf) == ALVIS_E_NOT_FOUND && !v);
    CHECK(err_names(missing));

    const char *garbage = tpath("garbage.mp4");
    char g[4096];
    uint32_t x = 12345;
    for (size_t i = 0; i < sizeof g; i++) { x = x * 1664525u + 1013904223u; g[i] = (char)(x >> 24); }
    child_write_file(garbage, g, sizeof g);
    CHECK(alvis_video_open(garbage, &v, errbuf, sizeof errbuf) == ALVIS_E_PARSE && !v);
    CHECK(err_names(garbage));

    const char *empty = tpath("empty.mp4");
    child_write_file(empty, "", 0);
    CHECK(alvis_video_open(empty, &v, errbuf, sizeof errbuf) == ALVIS_E_PARSE && !v);
    CHECK(err_names(empty));

    /* a WAV file: audio only, no video stream */
    const char *wav = tpath("tone.wav");
    unsigned char hdr[44 + 800] = {0};
    memcpy(hdr, "RIFF", 4);
    uint32_t riff = 36 + 800, fmtlen = 16, rate = 8000, brate = 16000, dlen = 800;
    uint16_t pcm = 1, ch = 1, align = 2, bits = 16;
    memcpy(hdr + 4, &riff, 4); memcpy(hdr + 8, "WAVEfmt ", 8); memcpy(hdr + 16, &fmtlen, 4);
    memcpy(hdr + 20, &pcm, 2); memcpy(hdr + 22, &ch, 2); memcpy(hdr + 24, &rate, 4);
    memcpy(hdr + 28, &brate, 4); memcpy(hdr + 32, &align, 2); memcpy(hdr + 34, &bits, 2);
    memcpy(hdr + 36, "data", 4); memcpy(hdr + 40, &dlen, 4);
    child_write_file(wav, hdr, sizeof hdr);
    CHECK(alvis_video_open(wav, &v, errbuf, sizeof errbuf) == ALVIS_E_PARSE && !v);
    CHECK(err_names(wav) && strstr(errbuf, "no video stream"));

    CHECK(alvis_video_open(NULL, &v, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
}

static void test_writer_errors(void) {
    alvis_video_writer *w = (alvis_video_writer *)&w;
    char nodir[300];
    snprintf(nodir, sizeof nodir, "%s/no_such_folder/out.mp4", tdir);
    int before = child_count_entries(tdir);
    CHECK(alvis_video_writer_open(nodir, 64, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_E_IO && !w);
    CHECK(err_names(nodir));
    snprintf(nodir, sizeof nodir, "%s/no_such_folder/%%04d.png", tdir);
    CHECK(alvis_video_writer_open(nodir, 64, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_E_IO && !w);
    CHECK(child_count_entries(tdir) == before);

    /* abort after some frames: nothing left, no temporary either */
    char sub[300];
    snprintf(sub, sizeof sub, "%s/abort", tdir);
    mkdir(sub, 0777);
    char out[320];
    snprintf(out, sizeof out, "%s/a.mp4", sub);
    static float rgb[64 * 48 * 3];
    solid_gen(1, 64, 48, rgb, NULL);
    CHECK(alvis_video_writer_open(out, 64, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(child_count_entries(sub) == 1); /* the temporary, under a hidden name */
    for (int k = 0; k < 5; k++) CHECK(alvis_video_writer_write(w, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(alvis_video_writer_frames(w) == 5);
    CHECK(!child_exists(out));
    alvis_video_writer_abort(w);
    CHECK(child_count_entries(sub) == 0);
    /* closing with no frame is an error and leaves nothing */
    CHECK(alvis_video_writer_open(out, 64, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(alvis_video_writer_close(w, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
    CHECK(err_names(out) && child_count_entries(sub) == 0);
    /* a closed video appears under its name only, readable by others per the umask */
    CHECK(alvis_video_writer_open(out, 64, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(alvis_video_writer_write(w, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(alvis_video_writer_close(w, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(child_exists(out) && child_count_entries(sub) == 1);

    /* argument errors */
    CHECK(alvis_video_writer_open(out, 63, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
    CHECK(err_names(out));
    CHECK(alvis_video_writer_open(out, 64, 48, 0, NULL, &w, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
    CHECK(alvis_video_writer_open(out, 64, 48, NAN, NULL, &w, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
    CHECK(alvis_video_writer_open(out, 0, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
    snprintf(out, sizeof out, "%s/a.xyz", sub);
    CHECK(alvis_video_writer_open(out, 64, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_E_UNSUPPORTED);
    snprintf(out, sizeof out, "%s/%%d_%%d.png", sub);
    CHECK(alvis_video_writer_open(out, 64, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
    snprintf(out, sizeof out, "%s/still.png", sub);
    CHECK(alvis_video_writer_open(out, 64, 48, 24, NULL, &w, errbuf, sizeof errbuf) == ALVIS_E_UNSUPPORTED);
    CHECK(child_count_entries(sub) == 1);
    alvis_video_writer_desc d = {0};
    d.codec = "no_such_codec";
    snprintf(out, sizeof out, "%s/c.mkv", sub);
    CHECK(alvis_video_writer_open(out, 64, 48, 24, &d, &w, errbuf, sizeof errbuf) == ALVIS_E_UNSUPPORTED);
    CHECK(child_count_entries(sub) == 1);
}

/* a live source through the API: a FIFO with a writer process is opened once, not counted
 * (live, frame_count 0), read forward with skips, never backward, and its end is
 * ALVIS_E_NOT_FOUND; the frames are the file's */
static void test_live_fifo(void) {
    const char *file = tpath("live.mkv"), *fifo = tpath("live.fifo");
    alarm(60); /* a reader that opens the FIFO twice blocks forever: fail instead */
    CHECK(alvis_video_encode(file, SW, SH, 10.0, 6, NULL, solid_gen, NULL, errbuf, sizeof errbuf) == ALVIS_OK);
    CHECK(mkfifo(fifo, 0644) == 0);
    pid_t pid = fork();
    if (pid == 0) {
        FILE *in = fopen(file, "rb"), *out = fopen(fifo, "wb");
        char buf[4096];
        size_t n;
        while (in && out && (n = fread(buf, 1, sizeof buf, in)) > 0) fwrite(buf, 1, n, out);
        if (out) fclose(out);
        if (in) fclose(in);
        _exit(0);
    }
    alvis_video *v = NULL;
    CHECK(alvis_video_open(fifo, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (!v) fprintf(stderr, "  %s\n", errbuf);
    if (v) {
        alvis_video_info in;
        alvis_video_get_info(v, &in);
        CHECK(in.live == 1 && in.frame_count == 0 && in.width == SW);
        static float rgb[SW * SH * 3];
        CHECK(alvis_video_read(v, 0, SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
        CHECK(frame_err(rgb, SW, SH, 0) <= 0.02);
        CHECK(alvis_video_read(v, 3, SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
        CHECK(frame_err(rgb, SW, SH, 3) <= 0.02);
        CHECK(alvis_video_read(v, 1, SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_E_ARGUMENT);
        CHECK(alvis_video_read(v, 5, SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_OK);
        CHECK(frame_err(rgb, SW, SH, 5) <= 0.02);
        CHECK(alvis_video_read(v, 6, SW, SH, ALVIS_FIT_CONTAIN, rgb, errbuf, sizeof errbuf) == ALVIS_E_NOT_FOUND);
        CHECK(strstr(errbuf, "ended after 6 frames") != NULL);
        alvis_video_close(v);
    }
    int st;
    waitpid(pid, &st, 0);
    /* a regular file is still counted and not live */
    CHECK(alvis_video_open(file, &v, errbuf, sizeof errbuf) == ALVIS_OK);
    if (v) {
        alvis_video_info in;
        alvis_video_get_info(v, &in);
        CHECK(in.live == 0 && in.frame_count == 6);
        alvis_video_close(v);
    }
    alarm(0);
}

int main(void) {
    snprintf(tdir, sizeof tdir, "/tmp/alvis_video_XXXXXX");
    if (!mkdtemp(tdir)) {
        printf("0 passed, 1 failed\n");
        return 1;
    }
    RUN(test_frame_path);
    RUN(test_source_frame);
    RUN(test_h264_solid);
    RUN(test_mkv_mpeg4_and_truncated);
    RUN(test_webm);
    RUN(test_y4m);
    RUN(test_png_still_and_fit);
    RUN(test_png_sequence);
    RUN(test_live_fifo);
    RUN(test_demo_content);
    RUN(test_shipped_demo);
    RUN(test_bad_inputs);
    RUN(test_writer_errors);
    rm_tree(tdir);
    TEST_MAIN_END();
}
