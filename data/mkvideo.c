/* alvis data: writes the demo light video (default data/video/demo.mp4): 6 s at 24 fps,
 * 256x144, h264 — a bright band sweeping left to right over a slowly turning hue gradient,
 * with a near-black interval at 3.0-3.5 s, so shadows and light colour visibly change.
 * Usage: mkvideo [OUT.mp4 [WIDTH HEIGHT [SECONDS]]] */
#include <stdio.h>
#include <stdlib.h>

#include "alvis_video.h"

static const double fps = 24.0;

static void demo(int64_t k, int w, int h, float *rgb, void *user) {
    (void)user;
    alvis_video_demo_frame(k, fps, w, h, rgb);
}

int main(int argc, char **argv) {
    const char *out = argc > 1 ? argv[1] : "data/video/demo.mp4";
    int w = argc > 3 ? atoi(argv[2]) : 256, h = argc > 3 ? atoi(argv[3]) : 144;
    double seconds = argc > 4 ? atof(argv[4]) : 6.0;
    if (argc == 3 || argc > 5 || w < 2 || h < 2 || !(seconds > 0)) {
        fprintf(stderr, "usage: mkvideo [OUT.mp4 [WIDTH HEIGHT [SECONDS]]]\n");
        return 2;
    }
    char err[512];
    alvis_video_writer_desc d = {0};
    d.crf = 20;
    d.gop = 24;
    alvis_status st = alvis_video_encode(out, w, h, fps, (int64_t)(seconds * fps + 0.5), &d, demo,
                                         NULL, err, sizeof err);
    if (st != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        return st == ALVIS_E_ARGUMENT || st == ALVIS_E_UNSUPPORTED ? 2 : 1;
    }
    printf("%s: %dx%d, %.0f fps, %.1f s\n", out, w, h, fps, seconds);
    return 0;
}
