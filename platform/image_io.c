/* alvis platform: PFM write/read and PNG write (libpng), and the by-extension dispatchers.
 *
 * Outputs go to "<path>.tmp<pid>" next to the target and are renamed over it only once
 * complete, so a reader never sees a half-written image. PFM reading is strict: the header
 * must parse, both dimensions must lie in [1, ALVIS_PFM_MAX_DIM] with at most
 * ALVIS_PFM_MAX_PIXELS pixels, the scale must be finite and non-zero (its sign gives the byte
 * order, its magnitude is ignored), and the file must hold all the samples. Sample values are
 * kept as they are (NaN and infinities included: `alvis compare` counts them). */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "alvis_io.h"

#define ALVIS_PFM_MAX_DIM 32768
#define ALVIS_PFM_MAX_PIXELS (1L << 26)

static alvis_status alvis__fail(char *err, size_t errlen, alvis_status st, const char *path,
                                const char *what) {
    if (err && errlen) snprintf(err, errlen, "%s: %s", path ? path : "(null)", what);
    return st;
}

static int alvis__host_little(void) {
    const uint16_t one = 1;
    unsigned char b;
    memcpy(&b, &one, 1);
    return b == 1;
}

static void alvis__swap4(unsigned char *p) {
    unsigned char t = p[0];
    p[0] = p[3];
    p[3] = t;
    t = p[1];
    p[1] = p[2];
    p[2] = t;
}

static int alvis__ext_is(const char *path, const char *ext) {
    size_t n = strlen(path), e = strlen(ext), i;
    if (n < e) return 0;
    for (i = 0; i < e; i++)
        if (tolower((unsigned char)path[n - e + i]) != tolower((unsigned char)ext[i])) return 0;
    return 1;
}

/* Opens "<path>.tmp<pid>" for writing; tmp receives the name. */
static FILE *alvis__open_tmp(const char *path, char *tmp, size_t tmplen) {
    int n = snprintf(tmp, tmplen, "%s.tmp%ld", path, (long)getpid());
    if (n < 0 || (size_t)n >= tmplen) return NULL;
    return fopen(tmp, "wb");
}

/* Closes f and renames tmp to path; on any failure removes tmp. */
static alvis_status alvis__commit(FILE *f, int ok, const char *tmp, const char *path, char *err,
                                  size_t errlen) {
    if (fflush(f) != 0 || ferror(f)) ok = 0;
    if (fclose(f) != 0) ok = 0;
    if (!ok) {
        remove(tmp);
        return alvis__fail(err, errlen, ALVIS_E_IO, path, "write failed");
    }
    if (rename(tmp, path) != 0) {
        char msg[160];
        snprintf(msg, sizeof msg, "cannot rename temporary file into place (%s)", strerror(errno));
        remove(tmp);
        return alvis__fail(err, errlen, ALVIS_E_IO, path, msg);
    }
    return ALVIS_OK;
}

static alvis_status alvis__check_args(const char *path, const float *rgb, int width, int height,
                                      char *err, size_t errlen) {
    if (!path || !*path) return alvis__fail(err, errlen, ALVIS_E_ARGUMENT, path, "empty path");
    if (!rgb || width <= 0 || height <= 0 || width > ALVIS_PFM_MAX_DIM ||
        height > ALVIS_PFM_MAX_DIM || (long)width * (long)height > ALVIS_PFM_MAX_PIXELS)
        return alvis__fail(err, errlen, ALVIS_E_ARGUMENT, path, "invalid image size or data");
    return ALVIS_OK;
}

alvis_status alvis_pfm_write(const char *path, const float *rgb, int width, int height, char *err,
                             size_t errlen) {
    char tmp[4096];
    FILE *f;
    int ok = 1, y;
    float *row;
    alvis_status st = alvis__check_args(path, rgb, width, height, err, errlen);
    if (st != ALVIS_OK) return st;
    row = (float *)malloc((size_t)width * 3 * sizeof(float));
    if (!row) return alvis__fail(err, errlen, ALVIS_E_NO_MEMORY, path, "out of memory");
    f = alvis__open_tmp(path, tmp, sizeof tmp);
    if (!f) {
        free(row);
        return alvis__fail(err, errlen, ALVIS_E_IO, path, "cannot create output file");
    }
    if (fprintf(f, "PF\n%d %d\n-1.0\n", width, height) < 0) ok = 0;
    for (y = height - 1; ok && y >= 0; y--) { /* PFM rows run bottom to top */
        memcpy(row, rgb + (size_t)y * (size_t)width * 3, (size_t)width * 3 * sizeof(float));
        if (!alvis__host_little()) {
            size_t i;
            for (i = 0; i < (size_t)width * 3; i++) alvis__swap4((unsigned char *)(row + i));
        }
        if (fwrite(row, sizeof(float), (size_t)width * 3, f) != (size_t)width * 3) ok = 0;
    }
    free(row);
    return alvis__commit(f, ok, tmp, path, err, errlen);
}

/* Reads one whitespace-delimited header token (at most cap-1 chars). Returns 0 on EOF/overlong. */
static int alvis__token(FILE *f, char *dest, size_t cap) {
    int c;
    size_t n = 0;
    do c = fgetc(f);
    while (c != EOF && isspace(c));
    while (c != EOF && !isspace(c)) {
        if (n + 1 >= cap) return 0;
        dest[n++] = (char)c;
        c = fgetc(f);
    }
    dest[n] = 0;
    /* c is the single whitespace byte that ends the token (consumed), or EOF */
    return n > 0 && c != EOF;
}

static int alvis__parse_dim(const char *s, int *dest) {
    long v = 0;
    const char *p = s;
    if (!*p) return 0;
    for (; *p; p++) {
        if (*p < '0' || *p > '9') return 0;
        v = v * 10 + (*p - '0');
        if (v > ALVIS_PFM_MAX_DIM) return 0;
    }
    if (v < 1) return 0;
    *dest = (int)v;
    return 1;
}

alvis_status alvis_pfm_read(const char *path, alvis_image *dest, char *err, size_t errlen) {
    char tok[64], *end;
    FILE *f;
    int w, h, channels, little, y;
    double scale;
    long pos, size;
    size_t row_vals;
    float *px;
    unsigned char *row;

    if (!dest) return alvis__fail(err, errlen, ALVIS_E_ARGUMENT, path, "no destination");
    memset(dest, 0, sizeof *dest);
    if (!path) return alvis__fail(err, errlen, ALVIS_E_ARGUMENT, path, "no path");
    f = fopen(path, "rb");
    if (!f) return alvis__fail(err, errlen, ALVIS_E_IO, path, "cannot open");
    if (!alvis__token(f, tok, sizeof tok) || (strcmp(tok, "PF") && strcmp(tok, "Pf"))) {
        fclose(f);
        return alvis__fail(err, errlen, ALVIS_E_PARSE, path, "not a PFM file (magic PF or Pf)");
    }
    channels = tok[1] == 'F' ? 3 : 1;
    if (!alvis__token(f, tok, sizeof tok) || !alvis__parse_dim(tok, &w) ||
        !alvis__token(f, tok, sizeof tok) || !alvis__parse_dim(tok, &h) ||
        (long)w * (long)h > ALVIS_PFM_MAX_PIXELS) {
        fclose(f);
        return alvis__fail(err, errlen, ALVIS_E_PARSE, path,
                           "bad PFM size (each side 1..32768, at most 2^26 pixels)");
    }
    if (!alvis__token(f, tok, sizeof tok)) {
        fclose(f);
        return alvis__fail(err, errlen, ALVIS_E_PARSE, path, "missing PFM scale");
    }
    scale = strtod(tok, &end);
    if (*end || !isfinite(scale) || scale == 0.0) {
        fclose(f);
        return alvis__fail(err, errlen, ALVIS_E_PARSE, path, "bad PFM scale (finite, non-zero)");
    }
    little = scale < 0.0;
    row_vals = (size_t)w * (size_t)channels;
    /* the whole raster must be there before anything is allocated for it */
    pos = ftell(f);
    if (pos < 0 || fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 ||
        fseek(f, pos, SEEK_SET) != 0) {
        fclose(f);
        return alvis__fail(err, errlen, ALVIS_E_IO, path, "cannot seek");
    }
    if ((unsigned long)(size - pos) < (unsigned long)row_vals * 4ul * (unsigned long)h) {
        fclose(f);
        return alvis__fail(err, errlen, ALVIS_E_PARSE, path, "truncated PFM data");
    }
    px = (float *)malloc((size_t)w * (size_t)h * 3 * sizeof(float));
    row = (unsigned char *)malloc(row_vals * 4);
    if (!px || !row) {
        free(px);
        free(row);
        fclose(f);
        return alvis__fail(err, errlen, ALVIS_E_NO_MEMORY, path, "out of memory");
    }
    for (y = h - 1; y >= 0; y--) {
        float *dst = px + (size_t)y * (size_t)w * 3;
        size_t i;
        if (fread(row, 4, row_vals, f) != row_vals) {
            free(px);
            free(row);
            fclose(f);
            return alvis__fail(err, errlen, ALVIS_E_PARSE, path, "truncated PFM data");
        }
        for (i = 0; i < row_vals; i++) {
            float v;
            if (little != alvis__host_little()) alvis__swap4(row + i * 4);
            memcpy(&v, row + i * 4, 4);
            if (channels == 3) dst[i] = v;
            else dst[i * 3] = dst[i * 3 + 1] = dst[i * 3 + 2] = v;
        }
    }
    free(row);
    fclose(f);
    dest->width = w;
    dest->height = h;
    dest->rgb = px;
    return ALVIS_OK;
}

/* sRGB OETF, exact piecewise form, of a value clamped to [0, 1] (NaN -> 0). */
static unsigned char alvis__srgb8(float v) {
    double x = v, e;
    if (!(x > 0.0)) x = 0.0; /* also NaN */
    if (x > 1.0) x = 1.0;
    e = x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
    return (unsigned char)(e * 255.0 + 0.5);
}

alvis_status alvis_png_write(const char *path, const float *rgb, int width, int height, char *err,
                             size_t errlen) {
    char tmp[4096];
    png_image img;
    unsigned char *px;
    size_t i, n;
    FILE *f;
    int ok;
    alvis_status st = alvis__check_args(path, rgb, width, height, err, errlen);
    if (st != ALVIS_OK) return st;
    n = (size_t)width * (size_t)height * 3;
    px = (unsigned char *)malloc(n);
    if (!px) return alvis__fail(err, errlen, ALVIS_E_NO_MEMORY, path, "out of memory");
    for (i = 0; i < n; i++) px[i] = alvis__srgb8(rgb[i]);
    f = alvis__open_tmp(path, tmp, sizeof tmp);
    if (!f) {
        free(px);
        return alvis__fail(err, errlen, ALVIS_E_IO, path, "cannot create output file");
    }
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    img.width = (png_uint_32)width;
    img.height = (png_uint_32)height;
    img.format = PNG_FORMAT_RGB;
    ok = png_image_write_to_stdio(&img, f, 0, px, 0, NULL) != 0;
    png_image_free(&img);
    free(px);
    return alvis__commit(f, ok, tmp, path, err, errlen);
}

alvis_status alvis_image_write(const char *path, const float *rgb, int width, int height,
                               char *err, size_t errlen) {
    if (!path) return alvis__fail(err, errlen, ALVIS_E_ARGUMENT, path, "no path");
    if (alvis__ext_is(path, ".pfm")) return alvis_pfm_write(path, rgb, width, height, err, errlen);
    if (alvis__ext_is(path, ".png")) return alvis_png_write(path, rgb, width, height, err, errlen);
    return alvis__fail(err, errlen, ALVIS_E_UNSUPPORTED, path,
                       "unknown output extension (use .pfm or .png)");
}

alvis_status alvis_image_read_linear(const char *path, alvis_image *dest, char *err,
                                     size_t errlen) {
    unsigned char magic[2] = {0, 0};
    FILE *f;
    size_t got;
    if (!dest) return alvis__fail(err, errlen, ALVIS_E_ARGUMENT, path, "no destination");
    memset(dest, 0, sizeof *dest);
    if (!path) return alvis__fail(err, errlen, ALVIS_E_ARGUMENT, path, "no path");
    f = fopen(path, "rb");
    if (!f) return alvis__fail(err, errlen, ALVIS_E_IO, path, "cannot open");
    got = fread(magic, 1, 2, f);
    fclose(f);
    /* by content, not by name: a PFM is linear whatever it is called */
    if (got == 2 && magic[0] == 'P' && (magic[1] == 'F' || magic[1] == 'f'))
        return alvis_pfm_read(path, dest, err, errlen);
    return alvis_image_load(path, 1, dest, err, errlen);
}
