/* alvis info: the GL context, the features beyond core OpenGL ES 3.1 that alvis uses (present
 * or not, and the path it takes for each), and the GPU memory each preset needs
 * (alvis_renderer_plan_bytes, the formulas the renderer allocates by). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_cmd.h"
#include "alvis_context.h"

static int has_ext(const char *name) {
    GLint n = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &n);
    for (GLint i = 0; i < n; i++) {
        const char *e = (const char *)glGetStringi(GL_EXTENSIONS, (GLuint)i);
        if (e && !strcmp(e, name)) return 1;
    }
    return 0;
}

static void feature(const char *what, int present, const char *yes, const char *no) {
    printf("  %-44s %-3s -> %s\n", what, present ? "yes" : "no", present ? yes : no);
}

/* The context and its features: the same rules as the renderer's choices (gles/renderer.c,
 * gles/pass_targets.c). */
static void print_features(void) {
    GLint major = 0, minor = 0, frag_ssbo = 0, ubo = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    glGetIntegerv(GL_MAX_FRAGMENT_SHADER_STORAGE_BLOCKS, &frag_ssbo);
    glGetIntegerv(GL_MAX_UNIFORM_BLOCK_SIZE, &ubo);
    printf("version: %s\nrenderer: %s\n", (const char *)glGetString(GL_VERSION),
           (const char *)glGetString(GL_RENDERER));
    int es32 = major > 3 || (major == 3 && minor >= 2);
    int cbf = es32 || has_ext("GL_EXT_color_buffer_float"), fb = has_ext("GL_EXT_float_blend");
    int half = cbf || has_ext("GL_EXT_color_buffer_half_float");
    printf("features beyond core OpenGL ES 3.1 (present -> the path alvis takes):\n");
    feature("fragment shader storage blocks", frag_ssbo > 0,
            "fragment voxelizer; the filter lists F-fallback pixels for a compute pass",
            "unsupported: the gather reads storage buffers (create fails)");
    feature("RGBA32F colour buffers (EXT_color_buffer_float)", cbf, "float targets possible",
            "half targets (RGBA16F)");
    feature("RGBA32F blending (EXT_float_blend)", fb, "targets float possible",
            "targets float refused");
    feature("RGBA16F colour buffers (EXT_color_buffer_half_float)", half, "targets auto = half",
            cbf && fb ? "targets auto = float" : "no float targets: create fails");
    char ub[96];
    snprintf(ub, sizeof ub, "%d bytes (65536 needed: merged VPLs of F in 64 KB chunks)", (int)ubo);
    feature(ub, ubo >= 65536, "F in chunks of 1365 merged VPLs",
            "create fails with a shader error (the 16 KB minimum holds 341)");
    feature("timer queries (EXT_disjoint_timer_query)", has_ext("GL_EXT_disjoint_timer_query"),
            "with ALVIS_FLAG_PROFILE (--stats): a GL_TIME_ELAPSED query per pass",
            "with ALVIS_FLAG_PROFILE (--stats): a glFinish after every pass");
    printf("  %-44s %-3s -> %s\n", "image atomics", "-", "not used (SSBO atomics are core 3.1)");
}

static void print_memory(void) {
    static const struct { const char *name; alvis_quality q; } presets[] = {
        {"fast", ALVIS_QUALITY_FAST}, {"default", ALVIS_QUALITY_DEFAULT}, {"high", ALVIS_QUALITY_HIGH}};
    static const int sizes[][2] = {{640, 360}, {1280, 720}, {1920, 1080}};
    printf("GPU memory of the per-size state (one square light; the scene's buffers come on top):\n");
    printf("  %-8s %-6s %8s %10s %10s %10s   %s\n", "preset", "target", "B/px", "360p MB", "720p MB",
           "1080p MB", "optional caches at 1080p (MB)");
    for (int p = 0; p < 3; p++)
        for (int t = ALVIS_TARGETS_FLOAT; t <= ALVIS_TARGETS_HALF; t++) {
            alvis_renderer_desc d;
            memset(&d, 0, sizeof d);
            d.quality = presets[p].q;
            /* auto: RGBA16F where the driver renders it (the plan before create assumes so) */
            d.targets = t == ALVIS_TARGETS_FLOAT ? ALVIS_TARGETS_FLOAT : ALVIS_TARGETS_AUTO;
            alvis_memory_plan m[3];
            for (int s = 0; s < 3; s++) alvis_renderer_plan_bytes(&d, sizes[s][0], sizes[s][1], 1, &m[s]);
            printf("  %-8s %-6s %8.1f %10.1f %10.1f %10.1f   vis+incr %.1f, F %.1f\n", presets[p].name,
                   t == ALVIS_TARGETS_FLOAT ? "float" : "auto", m[2].bytes_per_pixel,
                   (double)m[0].bytes / 1e6, (double)m[1].bytes / 1e6, (double)m[2].bytes / 1e6,
                   (double)(m[2].item[ALVIS_MEMORY_VIS_FACTORS].bytes + /* (KEEP_FACTORS) */
                            m[2].item[ALVIS_MEMORY_VIS_BITS2].bytes +
                            m[2].item[ALVIS_MEMORY_GBUFFER_PREV].bytes) / 1e6,
                   (double)m[2].item[ALVIS_MEMORY_F_FACTORS].bytes / 1e6);
        }
    alvis_memory_plan m;
    alvis_renderer_plan_bytes(NULL, 1920, 1080, 1, &m);
    printf("default preset at 1920x1080 (targets auto), per buffer:\n");
    for (int i = 0; i < ALVIS_MEMORY_ITEM_COUNT; i++)
        printf("  %-16s %10.1f MB%s\n", m.item[i].name, (double)m.item[i].bytes / 1e6,
               m.item[i].optional ? "  (optional: --gpu-budget drops it)" : "");
}

int alvis_cmd_info(int argc, char **argv) {
    const char *backend = "auto";
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            printf("usage: alvis info [--backend auto|egl|surfaceless|device|osmesa]\n"
                   "  prints the GL context, the features beyond OpenGL ES 3.1 alvis uses and\n"
                   "  the path it takes for each, and the GPU memory of each preset\n");
            return 0;
        } else if (!strcmp(argv[i], "--backend") && i + 1 < argc) {
            backend = argv[++i];
        } else {
            fprintf(stderr, "alvis info: %s: unknown option (alvis info --help)\n", argv[i]);
            return 2;
        }
    }
    int kind = alvis_context_kind_parse(backend);
    if (kind < 0) {
        fprintf(stderr, "alvis info: %s: --backend wants auto, egl, surfaceless, device or osmesa\n", backend);
        return 2;
    }
    alvis_context *ctx = NULL;
    char err[256];
    if (alvis_context_create((alvis_context_kind)kind, &ctx, err, sizeof err) == ALVIS_OK) {
        printf("context: %s\n", alvis_context_describe(ctx));
        print_features();
    } else {
        printf("context: none (%s)\n", err);
    }
    print_memory();
    alvis_context_destroy(ctx);
    return 0;
}
