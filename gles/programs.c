/* alvis gles: the program table. Each program is built from its variant's defines and stages,
 * and its uniform locations (ALVIS_GLES_UNIFORMS) and block bindings are resolved once at
 * link time, so a frame never looks a name up. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "alvis_shaders.h"
#include "gl_util.h"
#include "renderer_internal.h"

#define VOX_READ "#define ALVIS_VOXEL_READ\n"
#define FS_VS GL_VERTEX_SHADER, alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER

typedef struct program_def {
    const char *name, *variant;
    int vpl_lib;       /* prepend the VPL/light library (unshadowed_lib.glsl) */
    int fragment_only; /* needs fragment-stage storage buffers (else not built) */
    GLenum ka;
    const char *a;
    GLenum kb;
    const char *b;
} program_def;

/* indexed by alvis_gles_program_id (designated, so the table and the enum cannot drift) */
static const program_def defs[ALVIS_GLES_P_COUNT] = {
    [ALVIS_GLES_P_GBUFFER] = {"gbuffer", "", 0, 0, GL_VERTEX_SHADER, alvis_shader_gbuffer_vs,
                              GL_FRAGMENT_SHADER, alvis_shader_gbuffer_fs},
    [ALVIS_GLES_P_GATHER] = {"gather", VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 0\n",
                             1, 0, FS_VS, alvis_shader_gather_fs},
    [ALVIS_GLES_P_GATHER_WRITE] = {"gather_write",
                                   VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 1\n",
                                   1, 0, FS_VS, alvis_shader_gather_fs},
    [ALVIS_GLES_P_GATHER_CACHED] = {"gather_cached",
                                    VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 2\n",
                                    1, 0, FS_VS, alvis_shader_gather_fs},
    /* built with ALVIS_VARIANT_RATIO as the renderer's filter (ratio estimator or the paper's) */
    [ALVIS_GLES_P_GATHER_REFINE] = {"gather_refine",
                                    VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 3\n",
                                    1, 0, FS_VS, alvis_shader_gather_fs},
    [ALVIS_GLES_P_GATHER_UNSHADOWED] = {"gather_unshadowed",
                                        VOX_READ "#define ALVIS_VARIANT_VIS 0\n#define ALVIS_VARIANT_CACHE 0\n",
                                        1, 0, FS_VS, alvis_shader_gather_fs},
    /* the incremental re-march (ALVIS_GLES_CACHE_INCREMENTAL) */
    [ALVIS_GLES_P_GATHER_INCR] = {"gather_incr",
                                  VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 4\n",
                                  1, 0, FS_VS, alvis_shader_gather_fs},
    [ALVIS_GLES_P_FILTER] = {"filter", "#define ALVIS_VARIANT_RATIO 1\n#define ALVIS_VARIANT_LIST 0\n", 1,
                             0, FS_VS, alvis_shader_filter_fs},
    [ALVIS_GLES_P_FILTER_LIST] = {"filter_list",
                                  "#define ALVIS_VARIANT_RATIO 1\n#define ALVIS_VARIANT_LIST 1\n", 0, 1,
                                  FS_VS, alvis_shader_filter_fs},
    [ALVIS_GLES_P_FALLBACK] = {"ratio_fallback", "#define ALVIS_VARIANT_ARGS 0\n", 1, 1,
                               GL_COMPUTE_SHADER, alvis_shader_ratio_fallback_cs, 0, NULL},
    [ALVIS_GLES_P_FALLBACK_ARGS] = {"ratio_fallback_args", "#define ALVIS_VARIANT_ARGS 1\n", 0, 1,
                                    GL_COMPUTE_SHADER, alvis_shader_ratio_fallback_cs, 0, NULL},
    [ALVIS_GLES_P_FILTER_PLAIN] = {"filter_plain", "#define ALVIS_VARIANT_RATIO 0\n", 1, 0, FS_VS,
                                   alvis_shader_filter_fs},
    [ALVIS_GLES_P_UNSH] = {"unshadowed", "", 1, 0, FS_VS, alvis_shader_unshadowed_fs},
    [ALVIS_GLES_P_UNSH_CACHED] = {"unshadowed_cached", "#define ALVIS_VARIANT_CACHE 2\n", 1, 0, FS_VS,
                                  alvis_shader_unshadowed_fs},
    [ALVIS_GLES_P_PRESENT] = {"present", "", 0, 0, FS_VS, alvis_shader_present_fs},
    [ALVIS_GLES_P_DOWN] = {"downsample", "", 0, 0, FS_VS, alvis_shader_downsample_fs},
    [ALVIS_GLES_P_VOX_CS] = {"voxelize_cs", "", 0, 0, GL_COMPUTE_SHADER, alvis_shader_voxelize_cs, 0,
                             NULL},
    /* the VPL powers of fixed strata from the light image (pass_light.c: no readback) */
    [ALVIS_GLES_P_VPL_POWER] = {"vpl_power", "", 0, 0, GL_COMPUTE_SHADER, alvis_shader_vpl_power_cs, 0,
                                NULL},
    [ALVIS_GLES_P_VOX_FS] = {"voxelize_fs", "", 0, 1, GL_VERTEX_SHADER, alvis_shader_voxelize_vs,
                             GL_FRAGMENT_SHADER, alvis_shader_voxelize_fs},
    /* the incremental re-march's G-buffer hash (alvis_gles__gather_keep_gbuffer) */
    [ALVIS_GLES_P_GPREV] = {"gprev", "", 0, 0, FS_VS, alvis_shader_gprev_fs},
    /* the multiresolution gather (desc.multires > 0: pass_multires.c) */
    [ALVIS_GLES_P_MRES_PYR] = {"multires_pyramid", "", 0, 0, FS_VS, alvis_shader_multires_pyramid_fs},
    [ALVIS_GLES_P_MRES_LEVEL] = {"multires_level", "", 0, 0, FS_VS, alvis_shader_multires_level_fs},
    [ALVIS_GLES_P_MRES_NEED] = {"multires_need", "", 0, 0, FS_VS, alvis_shader_multires_need_fs},
    [ALVIS_GLES_P_MRES_SCATTER] = {"multires_scatter", "", 0, 0, FS_VS, alvis_shader_multires_scatter_fs},
};

static const char *const uniform_names[ALVIS_GLES_U_COUNT] = {
#define ALVIS__X(name) #name,
    ALVIS_GLES_UNIFORMS(ALVIS__X)
#undef ALVIS__X
};

/* The text every shader of a program starts with: constants, the variant's defines, core's
 * ported routines (common.glsl) and optionally the VPL/light library. */
static char *shader_lib(const char *variant, const char *extra, int vpl_lib, int half, int kcache,
                        int mres) {
    char defs_text[352];
    /* ALVIS_VARIANT_MRES: the gathers, F samples and filter with the multiresolution inputs */
    snprintf(defs_text, sizeof defs_text,
             "#define ALVIS_TILE_MAX %d\n#define ALVIS_GLES_MAX_LIGHTS %d\n"
             "#define ALVIS_GLES_COMPACT_VEC4 %d\n#define ALVIS_HALF_TARGETS %d\n"
             "#define ALVIS_GLES_SWEPT_MAX %d\n#define ALVIS_GLES_KCACHE %d\n"
             "#define ALVIS_VARIANT_MRES %d\n",
             ALVIS_TILE_MAX, ALVIS_GLES_MAX_LIGHTS, ALVIS_GLES_COMPACT_VEC4, half, ALVIS_GLES_SWEPT_MAX,
             kcache, mres);
    const char *vl = vpl_lib ? alvis_shader_unshadowed_lib : "";
    size_t n = strlen(defs_text) + strlen(variant) + strlen(extra) + strlen(alvis_shader_common) +
               strlen(vl) + 1;
    char *lib = malloc(n);
    if (lib) snprintf(lib, n, "%s%s%s%s%s", defs_text, variant, extra, alvis_shader_common, vl);
    return lib;
}

static void resolve(alvis_gles_program *p) {
    for (int u = 0; u < ALVIS_GLES_U_COUNT; u++)
        p->u[u] = glGetUniformLocation(p->id, uniform_names[u]);
    GLuint b = glGetUniformBlockIndex(p->id, "VplCompact");
    if (b != GL_INVALID_INDEX) glUniformBlockBinding(p->id, b, ALVIS_GLES_BLOCK_MERGED);
    b = glGetUniformBlockIndex(p->id, "VplPower");
    if (b != GL_INVALID_INDEX) glUniformBlockBinding(p->id, b, ALVIS_GLES_BLOCK_POWER);
    b = glGetUniformBlockIndex(p->id, "Lights");
    if (b != GL_INVALID_INDEX) glUniformBlockBinding(p->id, b, ALVIS_GLES_BLOCK_LIGHTS);
}

/* Program i of the table (0 without building where the renderer does not use it). */
static alvis_status build_one(alvis_renderer *r, int i) {
    int refine_ratio = r->p.ratio && r->p.filter && r->p.tile_w * r->p.tile_h > 1;
    const program_def *d = &defs[i];
    const char *name = d->name, *extra = "";
    if (d->fragment_only && !r->fragment_ssbo) return ALVIS_OK;
    if ((i == ALVIS_GLES_P_GATHER_INCR || i == ALVIS_GLES_P_GPREV) && !ALVIS_GLES_INCREMENTAL(r))
        return ALVIS_OK;
    if (i == ALVIS_GLES_P_VPL_POWER && r->p.vpl_position_mode != ALVIS_VPL_FIXED) return ALVIS_OK;
    if (i >= ALVIS_GLES_P_MRES_PYR && i <= ALVIS_GLES_P_MRES_SCATTER && r->p.multires <= 0)
        return ALVIS_OK;
    /* the pixels per level and the list of pixels to gather: fragment storage buffers */
    if (i == ALVIS_GLES_P_MRES_LEVEL)
        extra = r->fragment_ssbo ? "#define ALVIS_VARIANT_COUNT 1\n" : "#define ALVIS_VARIANT_COUNT 0\n";
    if (i == ALVIS_GLES_P_MRES_NEED)
        extra = r->fragment_ssbo ? "#define ALVIS_VARIANT_LIST 1\n" : "#define ALVIS_VARIANT_LIST 0\n";
    if (i == ALVIS_GLES_P_GATHER_REFINE) {
        if (!r->ga.refine_steps) return ALVIS_OK;
        extra = refine_ratio ? "#define ALVIS_VARIANT_RATIO 1\n" : "#define ALVIS_VARIANT_RATIO 0\n";
        if (!refine_ratio) name = "gather_refine_plain";
    }
    /* hook (occupancy levels): without levels the gathers (the programs that read the
     * voxels) are built with the fine march (gather_fs.glsl's march()) */
    char extra_buf[128];
    if (!r->vox.levels.levels && strstr(d->variant, VOX_READ)) {
        snprintf(extra_buf, sizeof extra_buf, "#define ALVIS_VARIANT_FINE\n%s", extra);
        extra = extra_buf;
    }
    /* the output's format (ALVIS_HALF_TARGETS: ratio_fallback_cs's image): the plan's */
    char *lib = shader_lib(d->variant, extra, d->vpl_lib, r->tg.prog_half,
                           (r->desc.flags & ALVIS_FLAG_KEEP_FACTORS) != 0, r->p.multires > 0);
    if (!lib) return ALVIS_E_NO_MEMORY;
    GLuint id = 0;
    alvis_status st = alvis_gles__program(name, lib, d->ka, d->a, d->kb, d->b, &id, r->err,
                                          sizeof r->err);
    free(lib);
    if (st != ALVIS_OK) {
        if (r->desc.log) r->desc.log(r->desc.log_user, r->err);
        alvis_gles__set_thread_error(r->err); /* API hook: create's message survives */
        return st;
    }
    if (r->prog[i].id) {
        glUseProgram(0);
        glDeleteProgram(r->prog[i].id);
    }
    r->prog[i].id = id;
    resolve(&r->prog[i]);
    return ALVIS_OK;
}

alvis_status alvis_gles__build_programs(alvis_renderer *r) {
    for (int i = 0; i < ALVIS_GLES_P_COUNT; i++) {
        alvis_status st = build_one(r, i);
        if (st != ALVIS_OK) return st;
    }
    return ALVIS_OK;
}

alvis_status alvis_gles__rebuild_program(alvis_renderer *r, int i) { return build_one(r, i); }

void alvis_gles__delete_programs(alvis_renderer *r) {
    /* a program still current is only flagged for deletion (it and its shaders live on in the
     * app's context): the soak found the filter program and its two shaders left after destroy */
    glUseProgram(0);
    for (int i = 0; i < ALVIS_GLES_P_COUNT; i++)
        if (r->prog[i].id) glDeleteProgram(r->prog[i].id);
    memset(r->prog, 0, sizeof r->prog);
}
