/* libFuzzer: bytes -> alvis_image_decode_memory (sRGB on if the first byte is odd) -> the
 * decoded image as the texture of a 1 x 0.5 m light -> alvis_vpl_select (budget 64) -> a tiny
 * CPU gather (point-VPL sum at 4 receivers). Every VPL power, the totals and the gathered
 * irradiance must be finite and non-negative; the VPL powers must sum to the total. */
#include "fuzz_common.h"

#include <math.h>
#include <stdlib.h>

#include "alvis_io.h"
#include "alvis_vpl.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static alvis_vpl vpls[64];
    static const float rx[4][3] = {{0, -1, 0}, {0.5f, -0.01f, 0.25f}, {3, -2, 1}, {0.5f, -1e-6f, 0.25f}};
    alvis_image im;
    alvis_light l;
    alvis_vpl_options o;
    alvis_vpl_stats st;
    char err[512];
    int n = 0, i, k, c;
    double sum[3] = {0, 0, 0};
    if (size < 1) return 0;
    memset(&im, 0, sizeof im);
    if (alvis_image_decode_memory(data + 1, size - 1, "fuzz", data[0] & 1, &im, err, sizeof err) != ALVIS_OK) {
        if (!err[0]) abort();
        return 0;
    }
    if (im.width < 1 || im.height < 1 || !im.rgb) abort();
    memset(&l, 0, sizeof l);
    l.edge_s[0] = 1;
    l.edge_t[2] = 0.5f;
    l.normal[1] = -1; /* emits down */
    l.area = 0.5f;
    l.uv_s[0] = 1;
    l.uv_t[1] = 1;
    l.radiance[0] = l.radiance[1] = l.radiance[2] = 1;
    l.image = &im;
    memset(&o, 0, sizeof o);
    o.budget = 64;
    if (alvis_vpl_select(&l, &o, vpls, 64, &n, &st) != ALVIS_OK) abort();
    if (n < 0 || n > 64) abort();
    for (c = 0; c < 3; c++)
        if (!isfinite(st.total_power[c]) || st.total_power[c] < 0) abort();
    for (i = 0; i < n; i++) {
        for (c = 0; c < 3; c++) {
            if (!isfinite(vpls[i].power[c]) || vpls[i].power[c] < 0) abort();
            sum[c] += vpls[i].power[c];
        }
        if (!(vpls[i].area > 0) || !isfinite(vpls[i].position[0])) abort();
    }
    for (c = 0; c < 3; c++)
        if (n > 0 && fabs(sum[c] - st.total_power[c]) > 1e-3 * st.total_power[c] + 1e-30) abort();
    for (k = 0; k < 4; k++) {
        double e[3] = {0, 0, 0};
        for (i = 0; i < n; i++) {
            float d[3], r2, cx, cy;
            for (c = 0; c < 3; c++) d[c] = vpls[i].position[c] - rx[k][c];
            r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if (r2 <= 1e-12f) continue;
            cx = d[1] / sqrtf(r2); /* receiver normal +y */
            cy = d[1] / sqrtf(r2); /* light normal -y: dot(-y, x - y) */
            if (cx <= 0 || cy <= 0) continue;
            for (c = 0; c < 3; c++) e[c] += vpls[i].power[c] * cx * cy / r2;
        }
        for (c = 0; c < 3; c++)
            if (!isfinite(e[c]) || e[c] < 0) abort();
    }
    alvis_image_free(&im);
    return 0;
}
