/* libFuzzer: bytes -> a temporary .pfm -> alvis_pfm_read. An OK image must have a sane size
 * and its pixel buffer must be fully readable; a failure must say why. */
#include "fuzz_common.h"

#include <stdlib.h>

#include "alvis_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    alvis_image im;
    char err[512];
    const char *path = fuzz_temp_file(".pfm", data, size);
    volatile float sink = 0;
    size_t i, n;
    if (!path) return 0;
    memset(&im, 0, sizeof im);
    if (alvis_pfm_read(path, &im, err, sizeof err) == ALVIS_OK) {
        if (im.width < 1 || im.height < 1 || !im.rgb) abort();
        n = (size_t)im.width * (size_t)im.height * 3;
        if ((n / 3) * 4 > size) abort(); /* the data came from the file (grey Pf: 1 float a pixel) */
        for (i = 0; i < n; i++) sink += im.rgb[i];
    } else if (!err[0]) {
        abort();
    }
    (void)sink;
    alvis_image_free(&im);
    unlink(path);
    return 0;
}
