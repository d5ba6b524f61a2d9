/* `alvis render --light NAME=FILE` naming a material (issue 19), end to end through the built
 * binary: one video on the 3x3 wall's material lights the demo room as the same video on the
 * single screen of the same area does (each panel shows its crop), while the video on one
 * panel alone does not; and a glTF with 65 lights exits 2 with one line naming the maximum. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "alvis_io.h"
#include "child.h"
#include "harness.h"

static char bin[512], dir[64];

static int run(const char *args, const char *err) { return child_run(bin, args, child_path(dir, err)); }

static double rel_rmse_files(const char *a, const char *b) {
    alvis_image ia, ib;
    char err[256];
    double e = 0, r = 0;
    if (alvis_pfm_read(a, &ia, err, sizeof err) != ALVIS_OK) return 1e9;
    if (alvis_pfm_read(b, &ib, err, sizeof err) != ALVIS_OK) {
        free(ia.rgb);
        return 1e9;
    }
    if (ia.width == ib.width && ia.height == ib.height)
        for (size_t i = 0; i < (size_t)ia.width * (size_t)ia.height * 3; i++) {
            double d = (double)ia.rgb[i] - ib.rgb[i];
            e += d * d;
            r += (double)ib.rgb[i] * ib.rgb[i];
        }
    else
        e = 1e9, r = 1;
    free(ia.rgb);
    free(ib.rgb);
    return r > 0 ? sqrt(e / r) : 1e9;
}

static void test_wall_material_binding(void) {
    char args[1024], a[128], b[128], c[128];
    snprintf(a, sizeof a, "%s/screen.pfm", dir);
    snprintf(b, sizeof b, "%s/wall.pfm", dir);
    snprintf(c, sizeof c, "%s/panel.pfm", dir);
    const char *common = "--frames 10:11 --size 128x72 --quiet";
    snprintf(args, sizeof args, "render data/scenes/demo.gltf --light screen=data/video/demo.mp4 %s --out %s", common, a);
    CHECK(run(args, "e1.txt") == 0);
    snprintf(args, sizeof args, "render data/scenes/demo_wall.gltf --light screen=data/video/demo.mp4 %s --out %s", common, b);
    CHECK(run(args, "e2.txt") == 0);
    snprintf(args, sizeof args, "render data/scenes/demo_wall.gltf --light panel_1_1=data/video/demo.mp4 %s --out %s", common, c);
    CHECK(run(args, "e3.txt") == 0);
    double wall = rel_rmse_files(b, a), panel = rel_rmse_files(c, a);
    printf("     video on the wall's material vs on the single screen: rel RMSE %.4f; on one panel: %.4f\n",
           wall, panel);
    CHECK(wall < 0.02);
    CHECK(panel > 0.1);
}

/* 65 nodes instancing one emissive quad: 65 lights */
static void test_too_many_lights(void) {
    char path[128], args[512];
    snprintf(path, sizeof path, "%s/many.gltf", dir);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (!f) return;
    /* a 1 x 1 quad at y = 0 facing down (positions, then indices 0 2 1 0 3 2), base64 */
    static const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 1};
    static const unsigned short idx[6] = {0, 1, 2, 0, 2, 3};
    unsigned char raw[60];
    memcpy(raw, pos, 48);
    memcpy(raw + 48, idx, 12);
    static const char *b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char enc[100];
    int n = 0;
    for (int i = 0; i < 60; i += 3) {
        unsigned v = (unsigned)raw[i] << 16 | (unsigned)raw[i + 1] << 8 | raw[i + 2];
        for (int k = 3; k >= 0; k--) enc[n++] = b64[(v >> (6 * k)) & 63];
    }
    enc[n] = 0;
    fprintf(f, "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[");
    for (int i = 0; i < 65; i++) fprintf(f, "%s%d", i ? "," : "", i);
    fprintf(f, "]}],\"nodes\":[");
    for (int i = 0; i < 65; i++)
        fprintf(f, "%s{\"mesh\":0,\"translation\":[%d,2,%d]}", i ? "," : "", (i % 9) * 2, (i / 9) * 2);
    fprintf(f, "],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":0}]}],"
               "\"materials\":[{\"emissiveFactor\":[1,1,1]}],"
               "\"buffers\":[{\"byteLength\":60,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
               "\"bufferViews\":[{\"buffer\":0,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":48,\"byteLength\":12}],"
               "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\","
               "\"min\":[0,0,0],\"max\":[1,0,1]},{\"bufferView\":1,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"}]}\n",
            enc);
    fclose(f);
    snprintf(args, sizeof args, "render %s --size 16x9 --out %s/many.pfm", path, dir);
    CHECK(run(args, "e4.txt") == 2);
    char buf[1024] = "";
    snprintf(path, sizeof path, "%s/e4.txt", dir);
    f = fopen(path, "r");
    size_t got = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
    if (f) fclose(f);
    buf[got] = 0;
    printf("     %s", buf);
    CHECK(strstr(buf, "65 lights (at most 64") != NULL);
    CHECK(strchr(buf, '\n') == buf + strlen(buf) - 1); /* one line */
}

int main(int argc, char **argv) {
    (void)argc;
    /* BUILD/tests/accuracy/test_lights_cli -> BUILD/alvis */
    if (!child_find_bin(argv[0], "/tests/accuracy/", bin, sizeof bin)) return 0;
    snprintf(dir, sizeof dir, "/tmp/alvis_lights_cli_XXXXXX");
    if (!mkdtemp(dir)) return 1;
    RUN(test_wall_material_binding);
    RUN(test_too_many_lights);
    child_rm_tree(dir);
    TEST_MAIN_END();
}
