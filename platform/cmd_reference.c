/* alvis command line: `alvis reference` (Embree ground truth of a scene) and `alvis compare`
 * (error metrics of one image against another). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis_bvh.h"
#include "alvis_cmd.h"
#include "alvis_io.h"
#include "alvis_metrics.h"
#include "alvis_reference.h"

static const char *const reference_usage =
    "usage: alvis reference SCENE --size WxH --out FILE.pfm|.png [--spp N] [--strata N]\n"
    "                       [--threads N] [--seed N] [--mask-out M.pfm|.png] [--quiet]\n"
    "  --spp N      passes: one jittered sample per light stratum each (default 4)\n"
    "  --strata N   strata per light side (default: the light texture's resolution, 8..64)\n"
    "  --threads N  render threads (default: all cores)\n"
    "  --mask-out M the receiver mask for `alvis compare --mask M`: 1 where the pixel shows a\n"
    "               surface a light can reach, 0 on background, on the lights' own pixels\n"
    "               and on surfaces facing away from every light (exact in every renderer)\n"
    "  prints rays_per_s=... rel_stderr=... on stderr unless --quiet\n";

static const char *const compare_usage =
    "usage: alvis compare A B [--mask M]\n"
    "  A, B: PFM or PNG of one size; B is the reference. M: an image of that size whose\n"
    "  non-zero pixels are the ones compared (`alvis reference --mask-out M`: the receivers).\n"
    "  Prints rmse, rel_rmse, relmse, psnr (peak = max of B, or 1 if B is all zero),\n"
    "  max_abs, bias (mean(A - B) / mean(B)), nonfinite (pixels of A), pixels; with --mask\n"
    "  also all_rel_rmse and all_bias over every pixel.\n";

/* strict decimal int in [lo, hi] */
static int parse_int(const char *s, long lo, long hi, int *dest) {
    char *end;
    long v;
    if (!s || !*s) return 0;
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno || *end || v < lo || v > hi) return 0;
    *dest = (int)v;
    return 1;
}

static int parse_size(const char *s, int *w, int *h) {
    char buf[64], *x;
    if (!s || strlen(s) >= sizeof buf) return 0;
    strcpy(buf, s);
    x = strchr(buf, 'x');
    if (!x) return 0;
    *x = 0;
    return parse_int(buf, 1, 16384, w) && parse_int(x + 1, 1, 16384, h);
}

static int has_ext(const char *path, const char *ext) {
    size_t n = strlen(path), e = strlen(ext), i;
    if (n <= e) return 0;
    for (i = 0; i < e; i++) {
        char c = path[n - e + i];
        if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
        if (c != ext[i]) return 0;
    }
    return 1;
}

static int bad_usage(const char *cmd, const char *what, const char *arg) {
    if (arg) fprintf(stderr, "alvis %s: %s '%s' (see alvis %s --help)\n", cmd, what, arg, cmd);
    else fprintf(stderr, "alvis %s: %s (see alvis %s --help)\n", cmd, what, cmd);
    return 2;
}

/* long options; the val is the case label in the parsers below (no short options but -h) */
static const struct option reference_opts[] = {
    {"help", no_argument, NULL, 'h'},         {"quiet", no_argument, NULL, 'q'},
    {"size", required_argument, NULL, 's'},   {"out", required_argument, NULL, 'o'},
    {"spp", required_argument, NULL, 'p'},    {"strata", required_argument, NULL, 'S'},
    {"threads", required_argument, NULL, 't'}, {"seed", required_argument, NULL, 'e'},
    {"mask-out", required_argument, NULL, 'M'},
    {NULL, 0, NULL, 0},
};

static const struct option compare_opts[] = {
    {"help", no_argument, NULL, 'h'},
    {"mask", required_argument, NULL, 'm'},
    {NULL, 0, NULL, 0},
};

/* getopt_long's '?' for "--flag=value" of a known flag (optopt set) vs an unknown option */
static int takes_no_value(const char *arg) { return optopt && !strncmp(arg, "--", 2) && strchr(arg, '='); }

static int input_status_exit(alvis_status st) {
    return (st == ALVIS_E_NO_MEMORY || st == ALVIS_E_UNSUPPORTED) ? 1 : 2;
}

/* The receiver mask of the reference's view (its camera: the scene's, or the fitted one) into
 * path; scratch: width * height * 3 floats (the rendered image is already written). */
static int write_receiver_mask(const alvis_scene *scene, const alvis_reference_desc *desc,
                               const char *path, float *scratch) {
    alvis_camera cam;
    alvis_bvh bvh;
    char err[512] = "";
    size_t size = alvis_bvh_size(scene->triangle_count);
    void *mem = malloc(size ? size : 1);
    int rc = 0;
    if (scene->has_camera) cam = scene->camera;
    else alvis_camera_fit(scene->bounds_min, scene->bounds_max, &cam);
    if (!mem || alvis_bvh_build(scene, mem, size, &bvh) != ALVIS_OK ||
        alvis_receiver_mask(&bvh, &cam, desc->width, desc->height, scratch, NULL) != ALVIS_OK) {
        fprintf(stderr, "alvis reference: %s: out of memory for the receiver mask\n", path);
        rc = 1;
    } else if (alvis_image_write(path, scratch, desc->width, desc->height, err, sizeof err) !=
               ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        rc = 1;
    }
    free(mem);
    return rc;
}

int alvis_cmd_reference(int argc, char **argv) {
    const char *scene_path = NULL, *out = NULL, *mask_out = NULL;
    alvis_reference_desc desc;
    alvis_reference_stats stats;
    alvis_scene scene;
    alvis_status st;
    char err[512] = "";
    float *rgb;
    int c, quiet = 0, seed = 0, rc = 0;

    memset(&desc, 0, sizeof desc);
    opterr = 0;
    optind = 0; /* a full re-initialisation of GNU getopt */
    while ((c = getopt_long(argc, argv, "-:h", reference_opts, NULL)) != -1) {
        const char *a = argv[optind - 1];
        int *target = NULL;
        long lo = 0, hi = 0;
        switch (c) {
        case 'h': fputs(reference_usage, stdout); return 0;
        case 'q': quiet = 1; continue;
        case 'o': out = optarg; continue;
        case 'M': mask_out = optarg; continue;
        case 's':
            if (!parse_size(optarg, &desc.width, &desc.height))
                return bad_usage("reference", "bad --size (WxH, 1..16384 each)", optarg);
            continue;
        case 'p': target = &desc.passes; lo = 1; hi = 1 << 20; break;
        case 'S': target = &desc.strata; lo = 1; hi = ALVIS_REFERENCE_MAX_STRATA; break;
        case 't': target = &desc.threads; lo = 1; hi = 256; break;
        case 'e': target = &seed; lo = 0; hi = INT_MAX; break;
        case 1:
            if (optarg[0] == '-' && optarg[1]) return bad_usage("reference", "unknown option", optarg);
            if (scene_path) return bad_usage("reference", "unexpected argument", optarg);
            scene_path = optarg;
            continue;
        case ':': return bad_usage("reference", "missing value for", a);
        default:
            return bad_usage("reference", takes_no_value(a) ? "takes no value" : "unknown option", a);
        }
        if (!parse_int(optarg, lo, hi, target)) return bad_usage("reference", "bad value", optarg);
    }
    desc.seed = (uint32_t)seed;
    if (!scene_path) return bad_usage("reference", "missing SCENE", NULL);
    if (!desc.width) return bad_usage("reference", "missing --size WxH", NULL);
    if (!out) return bad_usage("reference", "missing --out FILE", NULL);
    if (!has_ext(out, ".pfm") && !has_ext(out, ".png"))
        return bad_usage("reference", "--out must end in .pfm or .png", out);
    if (mask_out && !has_ext(mask_out, ".pfm") && !has_ext(mask_out, ".png"))
        return bad_usage("reference", "--mask-out must end in .pfm or .png", mask_out);

    st = alvis_scene_import(scene_path, &scene, err, sizeof err);
    if (st != ALVIS_OK) {
        fprintf(stderr, "%s\n", err[0] ? err : alvis_status_message(st));
        return input_status_exit(st);
    }
    rgb = (float *)malloc((size_t)desc.width * (size_t)desc.height * 3 * sizeof(float));
    if (!rgb) {
        fprintf(stderr, "alvis reference: out of memory\n");
        alvis_scene_free(&scene);
        return 1;
    }
    /* desc.camera NULL: the scene's camera, or alvis_camera_fit of its bounds */
    st = alvis_reference_render(&scene, &desc, rgb, NULL, &stats, err, sizeof err);
    if (st != ALVIS_OK) {
        fprintf(stderr, "%s\n", err);
        rc = 1;
    } else {
        st = alvis_image_write(out, rgb, desc.width, desc.height, err, sizeof err);
        if (st != ALVIS_OK) {
            fprintf(stderr, "%s\n", err);
            rc = 1;
        } else if (mask_out) {
            rc = write_receiver_mask(&scene, &desc, mask_out, rgb);
        }
        if (!rc && !quiet) {
            if (stats.mean_rel_stderr < 0)
                fprintf(stderr, "rays_per_s=%.4g rel_stderr=n/a rays=%llu seconds=%.3f\n",
                        stats.rays_per_second, (unsigned long long)stats.rays, stats.seconds);
            else
                fprintf(stderr, "rays_per_s=%.4g rel_stderr=%.4g rays=%llu seconds=%.3f\n",
                        stats.rays_per_second, stats.mean_rel_stderr,
                        (unsigned long long)stats.rays, stats.seconds);
        }
    }
    free(rgb);
    alvis_scene_free(&scene);
    return rc;
}

static void print_metric(const char *name, double v) {
    if (isinf(v)) printf("%s=%s\n", name, v > 0 ? "inf" : "-inf");
    else printf("%s=%.9g\n", name, v);
}

int alvis_cmd_compare(int argc, char **argv) {
    const char *pa = NULL, *pb = NULL, *pm = NULL;
    alvis_image a, b, m;
    alvis_compare_result r, all;
    alvis_status st;
    char err[512] = "";
    int c, rc = 0;

    opterr = 0;
    optind = 0;
    while ((c = getopt_long(argc, argv, "-:h", compare_opts, NULL)) != -1) {
        const char *s = argv[optind - 1];
        if (c == 'h') {
            fputs(compare_usage, stdout);
            return 0;
        } else if (c == 'm') {
            pm = optarg;
        } else if (c == ':') {
            return bad_usage("compare", "missing value for", s);
        } else if (c != 1) {
            return bad_usage("compare", takes_no_value(s) ? "takes no value" : "unknown option", s);
        } else if (optarg[0] == '-' && optarg[1]) {
            return bad_usage("compare", "unknown option", optarg);
        } else if (!pa) {
            pa = optarg;
        } else if (!pb) {
            pb = optarg;
        } else {
            return bad_usage("compare", "unexpected argument", optarg);
        }
    }
    if (!pa || !pb) return bad_usage("compare", "needs two images A B", NULL);

    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    memset(&m, 0, sizeof m);
    st = alvis_image_read_linear(pa, &a, err, sizeof err);
    if (st == ALVIS_OK) st = alvis_image_read_linear(pb, &b, err, sizeof err);
    if (st == ALVIS_OK && pm) st = alvis_image_read_linear(pm, &m, err, sizeof err);
    if (st != ALVIS_OK) {
        fprintf(stderr, "%s\n", err[0] ? err : alvis_status_message(st));
        rc = st == ALVIS_E_NO_MEMORY ? 1 : 2;
    } else if (a.width != b.width || a.height != b.height) {
        fprintf(stderr, "%s: size %dx%d differs from %s (%dx%d)\n", pb, b.width, b.height, pa,
                a.width, a.height);
        rc = 2;
    } else if (pm && (m.width != a.width || m.height != a.height)) {
        fprintf(stderr, "%s: mask size %dx%d differs from the images' %dx%d\n", pm, m.width,
                m.height, a.width, a.height);
        rc = 2;
    } else if (alvis_image_compare(a.rgb, b.rgb, pm ? m.rgb : NULL, a.width, a.height, &r) !=
                   ALVIS_OK ||
               (pm && alvis_image_compare(a.rgb, b.rgb, NULL, a.width, a.height, &all) !=
                          ALVIS_OK)) {
        fprintf(stderr, "%s: cannot compare\n", pa);
        rc = 1;
    } else {
        print_metric("rmse", r.rmse);
        print_metric("rel_rmse", r.rel_rmse);
        print_metric("relmse", r.relmse);
        print_metric("psnr", r.psnr);
        print_metric("max_abs", r.max_abs);
        print_metric("bias", r.bias);
        if (pm) {
            print_metric("all_rel_rmse", all.rel_rmse);
            print_metric("all_bias", all.bias);
        }
        printf("nonfinite=%llu\n", (unsigned long long)r.nonfinite);
        printf("pixels=%llu\n", (unsigned long long)r.pixels);
    }
    alvis_image_free(&a);
    alvis_image_free(&b);
    alvis_image_free(&m);
    return rc;
}
