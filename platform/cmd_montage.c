/* alvis montage: tiles images (PFM or PNG, all the same size) into one contact sheet. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis_cmd.h"
#include "alvis_io.h"

int alvis_cmd_montage(int argc, char **argv) {
    int cols = 0, first = 1;
    const char *out = NULL;
    if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        printf("usage: alvis montage OUT.png|OUT.pfm IMAGE... [--columns N]\n"
               "  tiles the images (all the same size) row by row; --columns default:\n"
               "  the smallest N with N * N >= count\n");
        return 0;
    }
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--columns") && i + 1 < argc) {
            cols = atoi(argv[++i]);
            if (cols < 1 || cols > 64) {
                fprintf(stderr, "alvis montage: %s: --columns wants 1..64\n", argv[i]);
                return 2;
            }
        }
    }
    if (argc < 3) {
        fprintf(stderr, "alvis montage: usage: alvis montage OUT IMAGE... [--columns N]\n");
        return 2;
    }
    out = argv[first];
    int n = 0;
    const char *files[256];
    for (int i = first + 1; i < argc && n < 256; i++) {
        if (!strcmp(argv[i], "--columns")) { i++; continue; }
        files[n++] = argv[i];
    }
    if (n == 0) {
        fprintf(stderr, "alvis montage: %s: no input images\n", out);
        return 2;
    }
    if (!cols) while (cols * cols < n) cols++;
    int rows = (n + cols - 1) / cols, w = 0, h = 0, rc = 0;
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
            if (!sheet) { alvis_image_free(&img); rc = 1; break; }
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
