/* alvis gles: the GLES 3.1 renderer of the method (see gles/alvis.h for the API).
 *
 * Per frame: light content -> VPLs (core/vpl.c on a small image: the CPU pixels themselves, or
 * a GPU downsample of the app's texture read back), interleave subsets (core) -> voxel grid
 * (fragment-stage SSBO atomics or a compute voxelizer; only when geometry changed) -> coarse
 * grid and (cell, cluster) classes (core on the CPU from a readback of the grid: it runs only
 * when geometry changed, and core is its executable specification) -> G-buffer (raster) ->
 * interleaved gather with fine marching (gather_fs.glsl) -> geometry-aware filter and
 * composite (filter_fs.glsl) -> present into the app's framebuffer (sRGB).
 * All internal images keep row 0 at the top (the projection flips y), like core's. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>
#include <cglm/cglm.h>

#include "alvis.h"
#include "alvis_shaders.h"
#include "alvis_voxel.h"
#include "alvis_vpl.h"
#include "gl_util.h"
#include "renderer_internal.h"

/* ------------------------------------------------------------------ helpers */

alvis_status alvis_gles__fail(alvis_renderer *r, alvis_status st, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->err, sizeof r->err, fmt, ap);
    va_end(ap);
    if (r->desc.log) r->desc.log(r->desc.log_user, r->err);
    return st;
}

static void log_line(alvis_renderer *r, const char *fmt, ...) {
    if (!r->desc.log) return;
    char line[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    r->desc.log(r->desc.log_user, line);
}

static uint64_t tex_bytes(int w, int h, int bpp) { return (uint64_t)w * (uint64_t)h * (uint64_t)bpp; }

/* ------------------------------------------------------------------ create / destroy */

void alvis_desc_params(const alvis_renderer_desc *d, int width, int height,
                       alvis_render_params *dest) {
    alvis_render_params p;
    alvis_renderer_desc zero;
    if (!d) {
        memset(&zero, 0, sizeof zero);
        d = &zero;
    }
    alvis_quality_preset(d->quality, width, height, &p);
    if (d->vpls > 0) p.vpl_budget = d->vpls;
    if (d->tile_w > 0) p.tile_w = d->tile_w;
    if (d->tile_h > 0) p.tile_h = d->tile_h;
    if (d->voxel_res > 0) p.voxel_res = d->voxel_res;
    if (d->coarse_factor > 0) p.coarse_factor = d->coarse_factor;
    if (d->flags & ALVIS_FLAG_NO_SHADOWS) p.visibility = ALVIS_VISIBILITY_NONE;
    if (d->flags & ALVIS_FLAG_NO_COARSE) p.coarse_visibility = 0;
    if (d->flags & ALVIS_FLAG_NO_FILTER) p.filter = 0;
    if (d->flags & ALVIS_FLAG_NO_NEAR_FIELD) p.near_field = 0;
    if (d->flags & ALVIS_FLAG_RATIO) p.ratio = 1;
    if (d->flags & ALVIS_FLAG_NO_RATIO) p.ratio = 0;
    if (d->flags & ALVIS_FLAG_VPL_CENTROID) p.vpl_position_mode = ALVIS_VPL_CENTROID;
    *dest = p;
}

static void resolve_params(alvis_renderer *r) {
    alvis_render_params p;
    alvis_desc_params(&r->desc, 1, 1, &p);
    /* fixed VPL positions (stratum centres): visibility does not depend on the video, so it
     * is cached per pixel */
    r->vis_cache = p.vpl_position_mode == ALVIS_VPL_FIXED &&
                   p.visibility == ALVIS_VISIBILITY_VOXEL && !(r->desc.flags & ALVIS_FLAG_NO_SKIP) &&
                   (p.vpl_budget + p.tile_w * p.tile_h - 1) / (p.tile_w * p.tile_h) <= 32;
    if (p.tile_w * p.tile_h <= 1) p.filter = 0;
    r->p = p;
    r->refine_steps = r->vis_cache && r->desc.refine_steps >= 2 ? r->desc.refine_steps : 0;
}

/* The text every shader of a program starts with: constants, the variant's defines, core's
 * ported routines (common.glsl) and optionally the VPL/light library. */
static char *shader_lib(const char *variant, int vpl_lib) {
    char defs[256];
    snprintf(defs, sizeof defs,
             "#define ALVIS_TILE_MAX %d\n#define ALVIS_GLES_MAX_LIGHTS %d\n"
             "#define ALVIS_GLES_COMPACT_VEC4 %d\n",
             ALVIS_TILE_MAX, ALVIS_GLES_MAX_LIGHTS, ALVIS_GLES_COMPACT_VEC4);
    const char *vl = vpl_lib ? alvis_shader_unshadowed_lib : "";
    size_t n = strlen(defs) + strlen(variant) + strlen(alvis_shader_common) + strlen(vl) + 1;
    char *lib = malloc(n);
    if (lib) snprintf(lib, n, "%s%s%s%s", defs, variant, alvis_shader_common, vl);
    return lib;
}

#define VOX_READ "#define ALVIS_VOXEL_READ\n"

static alvis_status build_programs(alvis_renderer *r) {
    /* Program variants: llvmpipe runs a big shader much slower even where uniform branches
     * skip its code, so each pass has one program per combination of features it meets. */
    static const struct {
        size_t field;
        const char *name, *variant;
        int vpl_lib, fragment_only;
        GLenum ka;
        const char *a;
        GLenum kb;
        const char *b;
    } progs[] = {
        {offsetof(alvis_renderer, prog_gbuffer), "gbuffer", "", 0, 0, GL_VERTEX_SHADER,
         alvis_shader_gbuffer_vs, GL_FRAGMENT_SHADER, alvis_shader_gbuffer_fs},
        {offsetof(alvis_renderer, prog_gather), "gather",
         VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 0\n", 1, 0,
         GL_VERTEX_SHADER, alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_gather_fs},
        {offsetof(alvis_renderer, prog_gather_write), "gather_write",
         VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 1\n", 1, 0,
         GL_VERTEX_SHADER, alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_gather_fs},
        {offsetof(alvis_renderer, prog_gather_cached), "gather_cached",
         VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 2\n", 1, 0,
         GL_VERTEX_SHADER, alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_gather_fs},
        /* one of these two, as the renderer's filter (ratio estimator or the paper's) */
        {offsetof(alvis_renderer, prog_gather_refine), "gather_refine",
         VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 3\n"
                  "#define ALVIS_VARIANT_RATIO 1\n", 1, 0,
         GL_VERTEX_SHADER, alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_gather_fs},
        {offsetof(alvis_renderer, prog_gather_refine), "gather_refine_plain",
         VOX_READ "#define ALVIS_VARIANT_VIS 1\n#define ALVIS_VARIANT_CACHE 3\n"
                  "#define ALVIS_VARIANT_RATIO 0\n", 1, 0,
         GL_VERTEX_SHADER, alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_gather_fs},
        {offsetof(alvis_renderer, prog_gather_unshadowed), "gather_unshadowed",
         VOX_READ "#define ALVIS_VARIANT_VIS 0\n#define ALVIS_VARIANT_CACHE 0\n", 1, 0,
         GL_VERTEX_SHADER, alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_gather_fs},
        {offsetof(alvis_renderer, prog_filter), "filter",
         "#define ALVIS_VARIANT_RATIO 1\n#define ALVIS_VARIANT_LIST 0\n", 1, 0, GL_VERTEX_SHADER,
         alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_filter_fs},
        {offsetof(alvis_renderer, prog_filter_list), "filter_list",
         "#define ALVIS_VARIANT_RATIO 1\n#define ALVIS_VARIANT_LIST 1\n", 0, 1, GL_VERTEX_SHADER,
         alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_filter_fs},
        {offsetof(alvis_renderer, prog_fallback), "ratio_fallback", "#define ALVIS_VARIANT_ARGS 0\n",
         1, 1, GL_COMPUTE_SHADER, alvis_shader_ratio_fallback_cs, 0, NULL},
        {offsetof(alvis_renderer, prog_fallback_args), "ratio_fallback_args",
         "#define ALVIS_VARIANT_ARGS 1\n", 0, 1, GL_COMPUTE_SHADER, alvis_shader_ratio_fallback_cs,
         0, NULL},
        {offsetof(alvis_renderer, prog_filter_plain), "filter_plain",
         "#define ALVIS_VARIANT_RATIO 0\n", 1, 0, GL_VERTEX_SHADER, alvis_shader_fullscreen_vs,
         GL_FRAGMENT_SHADER, alvis_shader_filter_fs},
        {offsetof(alvis_renderer, prog_unsh), "unshadowed", "", 1, 0, GL_VERTEX_SHADER,
         alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_unshadowed_fs},
        {offsetof(alvis_renderer, prog_unsh_cached), "unshadowed_cached",
         "#define ALVIS_VARIANT_CACHE 2\n", 1, 0, GL_VERTEX_SHADER, alvis_shader_fullscreen_vs,
         GL_FRAGMENT_SHADER, alvis_shader_unshadowed_fs},
        {offsetof(alvis_renderer, prog_present), "present", "", 0, 0, GL_VERTEX_SHADER,
         alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_present_fs},
        {offsetof(alvis_renderer, prog_down), "downsample", "", 0, 0, GL_VERTEX_SHADER,
         alvis_shader_fullscreen_vs, GL_FRAGMENT_SHADER, alvis_shader_downsample_fs},
        {offsetof(alvis_renderer, prog_vox_cs), "voxelize_cs", "", 0, 0, GL_COMPUTE_SHADER,
         alvis_shader_voxelize_cs, 0, NULL},
        {offsetof(alvis_renderer, prog_vox_fs), "voxelize_fs", "", 0, 1, GL_VERTEX_SHADER,
         alvis_shader_voxelize_vs, GL_FRAGMENT_SHADER, alvis_shader_voxelize_fs},
    };
    int refine_ratio = r->p.ratio && r->p.filter && r->p.tile_w * r->p.tile_h > 1;
    for (size_t i = 0; i < sizeof progs / sizeof progs[0]; i++) {
        if (progs[i].fragment_only && !r->fragment_ssbo) continue;
        if (progs[i].field == offsetof(alvis_renderer, prog_gather_refine) &&
            (!r->refine_steps || (strcmp(progs[i].name, "gather_refine") == 0) != refine_ratio))
            continue;
        /* hook (occupancy levels): without levels the gathers are built with the fine march */
        char variant[512];
        snprintf(variant, sizeof variant, "%s%s",
                 !alvis_gles_voxel_levels_wanted(r->desc.flags, r->p.voxel_res) &&
                         strstr(progs[i].variant, VOX_READ)
                     ? "#define ALVIS_VARIANT_FINE\n" : "", progs[i].variant);
        char *lib = shader_lib(variant, progs[i].vpl_lib);
        if (!lib) return ALVIS_E_NO_MEMORY;
        GLuint *dest = (GLuint *)(void *)((char *)r + progs[i].field);
        alvis_status st = alvis_gles__program(progs[i].name, lib, progs[i].ka, progs[i].a,
                                              progs[i].kb, progs[i].b, dest, r->err,
                                              sizeof r->err);
        free(lib);
        if (st != ALVIS_OK) {
            if (r->desc.log) r->desc.log(r->desc.log_user, r->err);
            return st;
        }
    }
    return ALVIS_OK;
}

alvis_status alvis_renderer_create(const alvis_renderer_desc *desc, alvis_renderer **dest) {
    if (!dest) return ALVIS_E_ARGUMENT;
    *dest = NULL;
    alvis_renderer *r = calloc(1, sizeof *r);
    if (!r) return ALVIS_E_NO_MEMORY;
    if (desc) r->desc = *desc;
    if (r->desc.refine_steps < 0 || r->desc.refine_steps > ALVIS_GLES_REFINE_MAX) {
        alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: refine_steps %d outside 0..%d",
                         r->desc.refine_steps, ALVIS_GLES_REFINE_MAX);
        free(r);
        return ALVIS_E_ARGUMENT;
    }
    const char *version = (const char *)glGetString(GL_VERSION);
    if (!version) {
        free(r);
        return ALVIS_E_GL; /* no current context */
    }
    GLint v = 0;
    glGetIntegerv(GL_MAX_FRAGMENT_SHADER_STORAGE_BLOCKS, &v);
    r->fragment_ssbo = v > 0;
    if (r->desc.voxelizer == ALVIS_VOXELIZER_FRAGMENT && !r->fragment_ssbo) {
        alvis_gles__fail(r, ALVIS_E_UNSUPPORTED,
                         "gles: the fragment voxelizer needs fragment shader storage blocks");
        alvis_status st = ALVIS_E_UNSUPPORTED;
        free(r);
        return st;
    }
    r->use_fragment_voxelizer = r->desc.voxelizer == ALVIS_VOXELIZER_FRAGMENT ||
                                (r->desc.voxelizer == ALVIS_VOXELIZER_AUTO && r->fragment_ssbo);
    resolve_params(r);
    alvis_status st = build_programs(r);
    if (st != ALVIS_OK) {
        /* keep the message reachable for the caller through the log; free everything */
        alvis_renderer_destroy(r);
        return st;
    }
    /* hook (occupancy levels): the pass's program, where the gather marches over levels */
    st = alvis_gles_voxel_levels_create(
        &r->vlevels, alvis_gles_voxel_levels_wanted(r->desc.flags, r->p.voxel_res), r->err,
        sizeof r->err);
    if (st != ALVIS_OK) {
        if (r->desc.log) r->desc.log(r->desc.log_user, r->err);
        alvis_renderer_destroy(r);
        return st;
    }
    glGenVertexArrays(1, &r->empty_vao);
    log_line(r, "alvis gles: %s, %s voxelizer", version,
             r->use_fragment_voxelizer ? "fragment" : "compute");
    *dest = r;
    return alvis_gles__check("gles: create", r->err, sizeof r->err);
}


void alvis_gles__free_scene(alvis_renderer *r) {
    glDeleteBuffers(1, &r->vbo);
    glDeleteBuffers(1, &r->ibo);
    glDeleteVertexArrays(1, &r->vao);
    glDeleteBuffers(1, &r->ssbo_tris);
    glDeleteBuffers(1, &r->ssbo_vox);
    glDeleteBuffers(1, &r->ssbo_vox_static);
    r->ssbo_vox_static = 0;
    r->vox_static_valid = 0;
    glDeleteBuffers(1, &r->ssbo_classes);
    glDeleteBuffers(1, &r->ssbo_vpl);
    glDeleteBuffers(1, &r->ssbo_ranges);
    glDeleteBuffers(1, &r->ssbo_mesh_xf);
    glDeleteBuffers(1, &r->ubo_compact);
    glDeleteBuffers(1, &r->ssbo_kcache);
    glDeleteBuffers(1, &r->ubo_power);
    r->ubo_power = 0;
    glDeleteBuffers(1, &r->ssbo_fcache);
    r->ssbo_kcache = r->ssbo_fcache = 0;
    r->kcache_cap = r->fcache_cap = 0;
    r->ubo_compact = 0;
    r->vbo = r->ibo = r->vao = r->ssbo_tris = r->ssbo_vox = r->ssbo_classes = 0;
    r->ssbo_vpl = r->ssbo_ranges = r->ssbo_mesh_xf = 0;
    for (uint32_t i = 0; i < r->image_count; i++) glDeleteTextures(1, &r->image_tex[i]);
    for (uint32_t i = 0; i < r->light_count; i++) {
        alvis_gles_light *l = &r->lights[i];
        glDeleteTextures(1, &l->tex);
        glDeleteTextures(1, &l->tex_back);
        glDeleteTextures(1, &l->small_tex);
        glDeleteFramebuffers(1, &l->small_fbo);
        free(l->pixels);
        free(l->small_rgb);
        free(l->vpls);
    }
    free(r->image_tex);
    free(r->image_bytes);
    r->image_bytes = NULL;
    free(r->lights);
    free(r->meshes);
    free(r->materials);
    free(r->tri_mesh);
    free(r->cpu_words);
    free(r->coarse_flags);
    free(r->classes);
    free(r->cell_mask);
    r->image_tex = NULL;
    r->lights = NULL;
    r->meshes = NULL;
    r->materials = NULL;
    r->tri_mesh = NULL;
    r->cpu_words = NULL;
    r->coarse_flags = NULL;
    r->classes = NULL;
    r->cell_mask = NULL;
    r->image_count = r->light_count = r->mesh_count = r->material_count = 0;
    r->triangle_count = 0;
    r->has_scene = 0;
}

void alvis_renderer_destroy(alvis_renderer *r) {
    if (!r) return;
    alvis_gles__free_scene(r);
    alvis_gles__free_targets(r);
    /* a program still current is only flagged for deletion (it and its shaders live on in the
     * app's context): the soak found the filter program and its two shaders left after destroy */
    glUseProgram(0);
    GLuint progs[] = {r->prog_gbuffer, r->prog_gather, r->prog_filter, r->prog_present,
                      r->prog_down, r->prog_vox_cs, r->prog_vox_fs, r->prog_unsh,
                      r->prog_gather_cached, r->prog_unsh_cached, r->prog_gather_write,
                      r->prog_gather_unshadowed, r->prog_filter_plain, r->prog_filter_list,
                      r->prog_fallback, r->prog_fallback_args, r->prog_gather_refine};
    for (size_t i = 0; i < sizeof progs / sizeof progs[0]; i++)
        if (progs[i]) glDeleteProgram(progs[i]);
    alvis_gles_voxel_levels_destroy(&r->vlevels); /* hook (occupancy levels) */
    glDeleteVertexArrays(1, &r->empty_vao);
    free(r);
}

const char *alvis_renderer_last_error(const alvis_renderer *r) { return r ? r->err : ""; }

uint64_t alvis_renderer_gpu_bytes(const alvis_renderer *r) {
    if (!r) return 0;
    uint64_t b = r->geometry_bytes + r->vox_bytes + r->class_bytes + r->vpl_bytes +
                 4 * (uint64_t)(r->kcache_cap + r->fcache_cap);
    /* G-buffer (3 + depth), S, U, visibility bits, output, F samples (a quarter), the list of
     * pixels whose F is evaluated (room for every pixel) */
    int w = r->target_w, h = r->target_h;
    b += 7 * tex_bytes(w, h, 16) + tex_bytes(w, h, 4) + tex_bytes((w + 1) / 2, (h + 1) / 2, 16);
    b += r->flist_bytes;
    if (r->tex_vis[1]) b += tex_bytes(w, h, 16); /* refinement's second visibility texture */
    for (uint32_t i = 0; i < r->light_count; i++)
        b += (r->lights[i].tex_back ? 2 : 1) * tex_bytes(r->lights[i].tex_w, r->lights[i].tex_h, 16) +
             tex_bytes(r->lights[i].small_w, r->lights[i].small_h, 16);
    for (uint32_t i = 0; i < r->image_count; i++) b += r->image_bytes[i];
    return b;
}
