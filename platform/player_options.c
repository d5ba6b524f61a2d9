/* alvis-play: the options (getopt_long: --opt VALUE or --opt=VALUE) and --help. */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "player_internal.h"

static void help(FILE *f) {
    fprintf(f,
            "usage: alvis-play SCENE --light VIDEO [options]\n"
            "Plays VIDEO on the area light of SCENE (glTF/OBJ) in a window, lighting the scene\n"
            "in real time with soft shadows (OpenGL ES 3.1 through SDL2).\n"
            "\n"
            "options (default in brackets; a value may also follow an = sign: --size=1280x720):\n"
            "  --light VIDEO          video or image shown on the light (required); a file\n"
            "                         loops; a FIFO, - (stdin), capture device or URL is a live\n"
            "                         source, shown as it comes (its last frame stays at its end)\n"
            "  --fullscreen           desktop-sized borderless fullscreen window [off]\n"
            "  --size WxH             window size in pixels [1280x720]\n"
            "  --quality Q            fast | default | high [default]\n"
            "  --stats                start with the overlay line shown [off]\n"
            "  --refine K             progressive refinement while orbiting: 1/K of the marching\n"
            "                         per frame, full quality K frames after the camera stops\n"
            "                         (2..32) [off]\n"
            "  --screenshot-at T,...  write the window's content to PNG files at these times\n"
            "                         (seconds since the first frame; up to 8) [none]\n"
            "  --screenshot-prefix P  screenshot file names P0.png, P1.png, ... [shot]\n"
            "  --quit-after T         quit after T seconds [0 = never]\n"
            "  -h, --help             this text\n"
            "\n"
            "keys: Esc or q quit, space pause/resume the video, arrows orbit the camera around\n"
            "the scene centre, s toggle the overlay line (fps, per-pass times in ms).\n"
            "On exit one line reports frames, seconds, fps and reused (nothing changed) frames.\n"
            "Exit status: 0 ok, 2 bad usage or input, 1 other failure.\n");
}

static int usage_error(const char *what) {
    fprintf(stderr, "alvis-play: %s (alvis-play --help for usage)\n", what);
    return 2;
}

enum { OPT_LIGHT = 256, OPT_FULLSCREEN, OPT_SIZE, OPT_QUALITY, OPT_STATS, OPT_REFINE,
       OPT_SHOT_AT, OPT_SHOT_PREFIX, OPT_QUIT_AFTER };

static const struct option long_opts[] = {
    {"help", no_argument, NULL, 'h'},
    {"light", required_argument, NULL, OPT_LIGHT},
    {"fullscreen", no_argument, NULL, OPT_FULLSCREEN},
    {"size", required_argument, NULL, OPT_SIZE},
    {"quality", required_argument, NULL, OPT_QUALITY},
    {"stats", no_argument, NULL, OPT_STATS},
    {"refine", required_argument, NULL, OPT_REFINE},
    {"screenshot-at", required_argument, NULL, OPT_SHOT_AT},
    {"screenshot-prefix", required_argument, NULL, OPT_SHOT_PREFIX},
    {"quit-after", required_argument, NULL, OPT_QUIT_AFTER},
    {NULL, 0, NULL, 0},
};

/* One option with its value v; returns 0 or 2 (printed). */
static int set_option(options *o, int c, const char *v) {
    char *end;
    switch (c) {
    case OPT_FULLSCREEN: o->fullscreen = 1; return 0;
    case OPT_STATS: o->overlay = 1; return 0;
    case OPT_LIGHT: o->light = v; return 0;
    case OPT_SHOT_PREFIX: o->shot_prefix = v; return 0;
    case OPT_SIZE: {
        char x;
        int w, h;
        if (sscanf(v, "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 1 || h < 1 || w > 16384 ||
            h > 16384)
            return usage_error("--size must be WxH, e.g. 1280x720");
        o->width = w;
        o->height = h;
        return 0;
    }
    case OPT_QUALITY:
        if (!strcmp(v, "fast")) o->quality = ALVIS_QUALITY_FAST;
        else if (!strcmp(v, "default")) o->quality = ALVIS_QUALITY_DEFAULT;
        else if (!strcmp(v, "high")) o->quality = ALVIS_QUALITY_HIGH;
        else return usage_error("--quality must be fast, default or high");
        return 0;
    case OPT_SHOT_AT: {
        const char *p = v;
        o->shot_count = 0;
        while (*p) {
            double t = strtod(p, &end);
            if (end == p || !(t >= 0.0) || o->shot_count == 8 || (*end && *end != ','))
                return usage_error("--screenshot-at must be up to 8 times T1,T2,... >= 0");
            o->shot_at[o->shot_count++] = t;
            p = *end ? end + 1 : end;
        }
        return o->shot_count ? 0 : usage_error("--screenshot-at needs a time");
    }
    case OPT_REFINE: {
        long k = strtol(v, &end, 10);
        if (end == v || *end || k < 2 || k > 32) return usage_error("--refine must be 2..32");
        o->refine = (int)k;
        return 0;
    }
    case OPT_QUIT_AFTER:
        o->quit_after = strtod(v, &end);
        if (end == v || *end || !(o->quit_after >= 0.0))
            return usage_error("--quit-after must be a number of seconds >= 0");
        return 0;
    default: return usage_error("internal: unhandled option");
    }
}

/* Returns 0 ok, 1 --help printed, 2 error (printed). getopt_long: --opt VALUE or --opt=VALUE. */
int play_parse_options(int argc, char **argv, options *o) {
    memset(o, 0, sizeof *o);
    o->width = 1280;
    o->height = 720;
    o->quality = ALVIS_QUALITY_DEFAULT;
    o->shot_prefix = "shot";
    opterr = 0;
    optind = 0; /* a full re-initialisation of GNU getopt */
    int c;
    while ((c = getopt_long(argc, argv, "-:h", long_opts, NULL)) != -1) {
        const char *a = argv[optind - 1];
        char m[96];
        if (c == 'h') {
            help(stdout);
            return 1;
        } else if (c == ':') {
            snprintf(m, sizeof m, "%.60s needs a value", a);
            return usage_error(m);
        } else if (c == '?') {
            int flag = optopt && !strncmp(a, "--", 2) && strchr(a, '=');
            snprintf(m, sizeof m, flag ? "'%.60s': the option takes no value" : "unknown option '%.60s'", a);
            return usage_error(m);
        } else if (c == 1) {
            if (optarg[0] == '-' && optarg[1]) {
                snprintf(m, sizeof m, "unknown option '%.60s'", optarg);
                return usage_error(m);
            }
            if (o->scene) return usage_error("more than one SCENE");
            o->scene = optarg;
        } else if (set_option(o, c, optarg)) {
            return 2;
        }
    }
    if (!o->scene) return usage_error("missing SCENE");
    if (!o->light) return usage_error("missing --light VIDEO");
    return 0;
}
