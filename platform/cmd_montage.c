/* alvis montage: tiles images (PFM or PNG, all the same size) into one contact sheet. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis_cmd.h"
#include "alvis_io.h"

#define MONTAGE_MAX 256

static const struct option montage_opts[] = {
    {"help", no_argument, NULL, 'h'},
    {"columns", required_argument, NULL, 'c'},
    {NULL, 0, NULL, 0},
};

static int montage_bad(const char *what, const char *problem) {
    fprintf(stderr, "alvis montage: %s: %s\n", what, problem);
    return 2;
}

/* OUT then the images, in order; returns 0, -1 for --help, or 2 (printed). */
static int montage_args(int argc, char **argv, const char **out, const char **files, int *n, int *cols) {
    int c;
    opterr = 0;
    optind = 0; /* a full re-initialisation of GNU getopt */
    while ((c = getopt_long(argc, argv, "-:h", montage_opts, NULL)) != -1) {
        const char *a = argv[optind - 1];
        if (c == 'h') {
            printf("usage: alvis montage OUT.png|OUT.pfm IMAGE... [--columns N]\n"
                   "  tiles the images (all the same size) row by row; --columns default:\n"
                   "  the smallest N with N * N >= count\n");
            return -1;
        } else if (c == 'c') {
            char *end;
            errno = 0;
            long v = strtol(optarg, &end, 10);
            if (errno || end == optarg || *end || v < 1 || v > 64) return montage_bad(optarg, "--columns wants 1..64");
            *cols = (int)v;
        } else if (c == ':') {
            return montage_bad(a, "missing value");
        } else if (c != 1) {
            return montage_bad(a, "unknown option (alvis montage --help)");
        } else if (!*out) {
            *out = optarg;
        } else if (*n == MONTAGE_MAX) {
            return montage_bad(optarg, "more than 256 images");
        } else {
            files[(*n)++] = optarg;
        }
    }
    if (!*out) return montage_bad("montage", "usage: alvis montage OUT IMAGE... [--columns N]");
    if (*n == 0) return montage_bad(*out, "no input images");
    return 0;
}

int alvis_cmd_montage(int argc, char **argv) {
    int cols = 0, n = 0;
    const char *out = NULL;
    const char *files[MONTAGE_MAX];
    int rc = montage_args(argc, argv, &out, files, &n, &cols);
    if (rc) return rc < 0 ? 0 : rc;
    if (!cols) while (cols * cols < n) cols++;
    int rows = (n + cols - 1) / cols, w = 0, h = 0;
    float *sheet = NULL;
    char err[512];
    for (int k = 0; k < n; k++) {
        alvis_image img;
        if (alvis_image_read_linear(files[k], &img, err, sizeof err) != ALVIS_OK) {
            fprintf(stderr, "alvis montage: %s\n", err);
            rc = 2;
            break;
        }
        if (!sheet) {
            w = img.width;
            h = img.height;
            sheet = calloc((size_t)w * cols * (size_t)h * rows * 3, sizeof(float));
            if (!sheet) {
                fprintf(stderr, "alvis montage: %s: out of memory for a %dx%d sheet\n", out, w * cols, h * rows);
                alvis_image_free(&img);
                rc = 1;
                break;
            }
        } else if (img.width != w || img.height != h) {
            fprintf(stderr, "alvis montage: %s: size %dx%d differs from %dx%d\n", files[k],
                    img.width, img.height, w, h);
            alvis_image_free(&img);
            rc = 2;
            break;
        }
        int cx = k % cols, cy = k / cols;
        for (int y = 0; y < h; y++)
            memcpy(sheet + (((size_t)(cy * h + y) * (size_t)(w * cols)) + (size_t)cx * w) * 3,
                   img.rgb + (size_t)y * w * 3, (size_t)w * 3 * sizeof(float));
        alvis_image_free(&img);
    }
    if (!rc && alvis_image_write(out, sheet, w * cols, h * rows, err, sizeof err) != ALVIS_OK) {
        fprintf(stderr, "alvis montage: %s\n", err);
        rc = 2;
    }
    free(sheet);
    return rc;
}
