/* alvis gles: the render targets of one size (G-buffer, gather outputs S and U, the
 * visibility-cache bits, F samples, the output, the F list), in the formats and sizes of the
 * memory plan (memplan.c): the budget decision, creation, resizing and deletion are here. */
#include <stdio.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "gl_util.h"
#include "renderer_internal.h"

static int has_extension(const char *name) {
    GLint n = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &n);
    for (GLint i = 0; i < n; i++) {
        const char *e = (const char *)glGetStringi(GL_EXTENSIONS, (GLuint)i);
        if (e && !strcmp(e, name)) return 1;
    }
    return 0;
}

void alvis_gles__target_features(alvis_gles_target_features *f) {
    memset(f, 0, sizeof *f);
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    int es32 = major > 3 || (major == 3 && minor >= 2);
    f->color_float = es32 || has_extension("GL_EXT_color_buffer_float");
    f->float_blend = has_extension("GL_EXT_float_blend");
    /* 3.2 renders and blends 16-bit floats; so does EXT_color_buffer_half_float, and
     * EXT_color_buffer_float renders them (blending 16-bit floats needs no extension there) */
    f->color_half = f->color_float || has_extension("GL_EXT_color_buffer_half_float");
}

/* desc.targets at create: auto takes RGBA16F where the driver renders (and so blends) it: the
 * gather's passes and F's chunks add a few terms by blending, and the error against the
 * reference is that of RGBA32F within 1.02x (issue 18, doc/design-notes.md) at half the bytes;
 * RGBA32F on a driver without halves. */
alvis_status alvis_gles__targets_choose(alvis_renderer *r) {
    alvis_gles_target_features f;
    alvis_gles__target_features(&f);
    int full = f.color_float && f.float_blend;
    switch (r->desc.targets) {
    case ALVIS_TARGETS_AUTO:
        if (!full && !f.color_half)
            return alvis_gles__fail(r, ALVIS_E_UNSUPPORTED,
                                    "gles: no float render targets (needs EXT_color_buffer_float "
                                    "or EXT_color_buffer_half_float)");
        r->tg.half = f.color_half;
        r->tg.half_ok = f.color_half;
        r->tg.auto_float = f.color_half && full; /* many gather passes: RGBA32F (memplan.c) */
        r->tg.prog_half = r->tg.half;
        return ALVIS_OK;
    case ALVIS_TARGETS_FLOAT:
        if (!full)
            return alvis_gles__fail(r, ALVIS_E_UNSUPPORTED,
                                    "gles: RGBA32F targets with blending are not supported (%s "
                                    "missing); use targets half or auto",
                                    f.color_float ? "EXT_float_blend" : "EXT_color_buffer_float");
        r->tg.half = r->tg.prog_half = 0;
        return ALVIS_OK;
    case ALVIS_TARGETS_HALF:
        if (!f.color_half)
            return alvis_gles__fail(r, ALVIS_E_UNSUPPORTED,
                                    "gles: RGBA16F targets are not supported (needs "
                                    "EXT_color_buffer_half_float)");
        r->tg.half = r->tg.prog_half = 1;
        return ALVIS_OK;
    default:
        return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: desc.targets %d unknown",
                                (int)r->desc.targets);
    }
}

static uint64_t scene_bytes(const alvis_renderer *r) {
    uint64_t b = r->sc.geometry_bytes + r->vox.bytes + r->vox.class_bytes + r->vpl.bytes +
                 r->vpl.merged_bytes + (r->vpl.ubo_lights ? ALVIS_GLES_LIGHTS_BLOCK_BYTES : 0u);
    uint64_t small = r->tg.half ? 8 : 16;
    for (uint32_t i = 0; i < r->sc.light_count; i++) {
        const alvis_gles_light *l = &r->sc.lights[i];
        b += (l->tex_back ? 2u : 1u) * (uint64_t)l->tex_w * (uint64_t)l->tex_h * 16u +
             (uint64_t)l->small_w * (uint64_t)l->small_h * small;
    }
    for (uint32_t i = 0; i < r->sc.image_count; i++) b += r->sc.image_bytes[i];
    return b;
}

/* The most VPLs a subset over all lights can hold (the visibility bits' width): the lights
 * share the budget and deal into one set of subsets (alvis_vpl_deal_rotate), so at most
 * ceil(budget / subsets); the selected subsets' largest too, should it ever be more. */
static int vis_most_bound(const alvis_renderer *r) {
    int subsets = r->p.tile_w * r->p.tile_h;
    int b = (r->p.vpl_budget + subsets - 1) / subsets;
    return r->vpl.subset_most > b ? r->vpl.subset_most : b;
}

static unsigned vis_format(const alvis_renderer *r) {
    return alvis_gles__vis_bits_format(r->ga.vis_cache, vis_most_bound(r));
}

/* This frame's plan (the VPLs are selected: exact counts) against desc.gpu_budget, before the
 * voxel grid is made: what to drop, the grid's resolution, or ALVIS_E_LIMIT before anything of
 * the size (or a new grid) is allocated. */
alvis_status alvis_gles__memory_decide(alvis_renderer *r, int w, int h) {
    alvis_gles_mem_input in;
    memset(&in, 0, sizeof in);
    in.p = r->p;
    in.w = w;
    in.h = h;
    in.half = r->tg.half;
    in.half_ok = r->tg.half_ok;
    in.auto_float = r->desc.targets == ALVIS_TARGETS_AUTO && r->tg.auto_float;
    in.lights = (int)r->sc.light_count;
    int per_pass = 1, merged = 0;
    alvis_gles__gather_passes(r, &in.most, &per_pass);
    for (uint32_t l = 0; l < r->sc.light_count; l++) merged += r->sc.lights[l].fvpl_count;
    in.merged = merged;
    in.f_chunks = r->vpl.f_chunks;
    in.most_bound = vis_most_bound(r);
    in.vis_cache = r->ga.vis_cache;
    in.keep_factors = r->ga.vis_cache && (r->desc.flags & ALVIS_FLAG_KEEP_FACTORS);
    in.refine = r->ga.refine_steps > 0;
    in.incremental = ALVIS_GLES_INCREMENTAL(r);
    in.list = r->prog[ALVIS_GLES_P_FILTER_LIST].id != 0;
    in.ssbo = r->fragment_ssbo;
    in.scene_bytes = scene_bytes(r) - r->vox.bytes; /* the grid: planned here */
    in.budget = r->desc.gpu_budget;
    if (r->p.visibility == ALVIS_VISIBILITY_VOXEL) {
        in.vox_res = r->p.voxel_res;
        in.vox_bounds = alvis_gles__grid_bounds;
        in.vox_ctx = r;
        in.vox_copies = r->sc.occluder_count > r->sc.occluder_static ? 2 : 1;
        in.vox_levels = r->vox.levels.prog ? r->vox.levels.levels : 0;
    }
    alvis_memory_plan m;
    alvis_gles__memplan(&in, &m);
    if (!m.fits) /* r->mem stays the last frame's: nothing of this one was made */
        return alvis_gles__fail(r, ALVIS_E_LIMIT,
                                "gles: %dx%d needs %llu bytes of GPU memory (%llu for the size "
                                "with every cache dropped, %llu for the scene with the voxel "
                                "grid at %d), over the GPU budget of %llu",
                                w, h, (unsigned long long)(m.required + m.scene_bytes),
                                (unsigned long long)m.required, (unsigned long long)m.scene_bytes,
                                m.voxel_res, (unsigned long long)in.budget);
    r->mem = m;
    if (r->mem.dropped & ALVIS_MEMORY_DROPPED_VIS_CACHE) alvis_gles__gather_free(r);
    return ALVIS_OK;
}

uint64_t alvis_gles__mem_kept(const alvis_renderer *r, alvis_memory_item_id id) {
    return r->mem.item[id].dropped ? 0 : r->mem.item[id].bytes;
}

/* The render targets of the passes (freed by alvis_gles__free_targets). */
void alvis_gles__free_targets(alvis_renderer *r) {
    glDeleteFramebuffers(1, &r->tg.fbo_g);
    glDeleteFramebuffers(1, &r->tg.fbo_e);
    glDeleteFramebuffers(1, &r->tg.fbo_out);
    glDeleteTextures(3, r->tg.tex_g);
    glDeleteTextures(1, &r->tg.tex_e);
    glDeleteTextures(1, &r->tg.tex_u);
    glDeleteTextures(2, r->tg.tex_vis);
    glDeleteFramebuffers(1, &r->tg.fbo_e_read);
    r->tg.tex_vis[0] = r->tg.tex_vis[1] = r->tg.fbo_e_read = 0;
    glDeleteTextures(1, &r->tg.tex_out);
    glDeleteTextures(1, &r->tg.tex_f);
    glDeleteFramebuffers(1, &r->tg.fbo_f);
    r->tg.tex_f = r->tg.fbo_f = 0;
    glDeleteBuffers(1, &r->tg.ssbo_flist);
    glDeleteBuffers(1, &r->tg.flist_over);
    r->tg.ssbo_flist = r->tg.flist_over = 0;
    r->tg.flist_bytes = r->tg.vis2_bytes = r->tg.bytes = 0;
    glDeleteTextures(1, &r->tg.tex_gprev);
    glDeleteFramebuffers(1, &r->tg.fbo_gprev);
    r->tg.tex_gprev = r->tg.fbo_gprev = 0;
    r->tg.gprev_bytes = 0;
    r->tg.gprev_valid = 0;
    glDeleteRenderbuffers(1, &r->tg.rb_depth);
    r->tg.fbo_g = r->tg.fbo_e = r->tg.fbo_out = r->tg.tex_e = r->tg.tex_u = r->tg.tex_out = r->tg.rb_depth = 0;
    memset(r->tg.tex_g, 0, sizeof r->tg.tex_g);
    r->tg.w = r->tg.h = 0;
}

static GLuint plan_tex(const alvis_renderer *r, alvis_memory_item_id id, int w, int h, GLenum att) {
    return alvis_gles__attach_tex((GLenum)r->mem.item[id].format, w, h, att);
}

/* The buffers whose size follows more than the image size (the F list's partial sums, the
 * refinement's second bits), without touching the others. */
static void aux_ensure(alvis_renderer *r, int w, int h) {
    uint64_t fl = alvis_gles__mem_kept(r, ALVIS_MEMORY_F_LIST);
    if (fl != r->tg.flist_bytes) {
        glDeleteBuffers(1, &r->tg.ssbo_flist);
        glDeleteBuffers(1, &r->tg.flist_over);
        r->tg.ssbo_flist = r->tg.flist_over = 0;
        if (fl) { /* the plan's bytes: the overflow command's 16, then the list */
            glGenBuffers(1, &r->tg.ssbo_flist);
            glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->tg.ssbo_flist);
            glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)(fl - 16), NULL, GL_DYNAMIC_COPY);
            glGenBuffers(1, &r->tg.flist_over);
            glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->tg.flist_over);
            glBufferData(GL_SHADER_STORAGE_BUFFER, 16, NULL, GL_DYNAMIC_COPY);
        }
        r->tg.flist_bytes = fl;
    }
    uint64_t v2 = alvis_gles__mem_kept(r, ALVIS_MEMORY_VIS_BITS2);
    if (v2 != r->tg.vis2_bytes) {
        /* refinement reads the bits of one and writes them with the new step's to the other */
        if (r->tg.vis_cur == 1) {
            GLuint t = r->tg.tex_vis[0];
            r->tg.tex_vis[0] = r->tg.tex_vis[1];
            r->tg.tex_vis[1] = t;
            r->tg.vis_cur = 0;
        }
        glDeleteTextures(1, &r->tg.tex_vis[1]);
        r->tg.tex_vis[1] = 0;
        if (v2) {
            glGenTextures(1, &r->tg.tex_vis[1]);
            glBindTexture(GL_TEXTURE_2D, r->tg.tex_vis[1]);
            glTexStorage2D(GL_TEXTURE_2D, 1, (GLenum)r->mem.item[ALVIS_MEMORY_VIS_BITS2].format, w, h);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        }
        r->tg.vis2_bytes = v2;
    }
    uint64_t gp = alvis_gles__mem_kept(r, ALVIS_MEMORY_GBUFFER_PREV);
    if (gp != r->tg.gprev_bytes) {
        /* the incremental re-march's copy of G-buffer target 0 (alvis_gles__gather_keep_gbuffer
         * fills it after a frame that wrote the visibility cache) */
        glDeleteTextures(1, &r->tg.tex_gprev);
        glDeleteFramebuffers(1, &r->tg.fbo_gprev);
        r->tg.tex_gprev = r->tg.fbo_gprev = 0;
        if (gp) {
            glGenFramebuffers(1, &r->tg.fbo_gprev);
            glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_gprev);
            r->tg.tex_gprev = plan_tex(r, ALVIS_MEMORY_GBUFFER_PREV, w, h, GL_COLOR_ATTACHMENT0);
        }
        r->tg.gprev_bytes = gp;
        r->tg.gprev_valid = 0; /* holds no frame's G-buffer yet */
    }
}

int alvis_gles__targets_stale(const alvis_renderer *r, int w, int h) {
    /* the bits' format follows the scene's light count */
    return !(r->tg.w == w && r->tg.h == h && r->tg.fbo_g && r->tg.vis_format == vis_format(r));
}

alvis_status alvis_gles__targets_ensure(alvis_renderer *r, int w, int h, int *created) {
    *created = 0;
    /* the budget took half targets (or gave them back): made again */
    if (!alvis_gles__targets_stale(r, w, h) && r->tg.out_format == r->mem.item[ALVIS_MEMORY_OUTPUT].format) {
        aux_ensure(r, w, h);
        return alvis_gles__check("gles: render targets", r->err, sizeof r->err);
    }
    *created = 1; /* nothing drawn into them yet: no G-buffer, no visibility cache */
    alvis_gles__free_targets(r);
    /* the program that writes the output as an image is built for its format */
    int half = r->mem.item[ALVIS_MEMORY_OUTPUT].format == ALVIS_GLES_FMT_RGBA16F;
    if (half != r->tg.prog_half) {
        r->tg.prog_half = half;
        alvis_status st = alvis_gles__rebuild_program(r, ALVIS_GLES_P_FALLBACK);
        if (st != ALVIS_OK) return st;
    }
    glGenFramebuffers(1, &r->tg.fbo_g);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_g);
    r->tg.tex_g[0] = alvis_gles__attach_tex(ALVIS_GLES_GBUF_FMT0, w, h, GL_COLOR_ATTACHMENT0);
    r->tg.tex_g[1] = alvis_gles__attach_tex(ALVIS_GLES_GBUF_FMT1, w, h, GL_COLOR_ATTACHMENT1);
    glGenRenderbuffers(1, &r->tg.rb_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, r->tg.rb_depth);
    /* stencil: which emissive mesh won each pixel, so a new light frame redraws only those */
    glRenderbufferStorage(GL_RENDERBUFFER, (GLenum)r->mem.item[ALVIS_MEMORY_DEPTH].format, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, r->tg.rb_depth);
    const GLenum bufs[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(2, bufs);
    GLenum s1 = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glGenFramebuffers(1, &r->tg.fbo_e);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_e);
    r->tg.tex_e = plan_tex(r, ALVIS_MEMORY_GATHER, w, h, GL_COLOR_ATTACHMENT0);
    r->tg.tex_u = plan_tex(r, ALVIS_MEMORY_GATHER, w, h, GL_COLOR_ATTACHMENT1);
    r->tg.tex_vis[0] = plan_tex(r, ALVIS_MEMORY_VIS_BITS, w, h, GL_COLOR_ATTACHMENT2);
    glDrawBuffers(3, bufs);
    GLenum s2 = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    r->tg.vis_cur = 0;
    /* the same targets without the cache texture, for frames that read it */
    glGenFramebuffers(1, &r->tg.fbo_e_read);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_e_read);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->tg.tex_e, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, r->tg.tex_u, 0);
    glDrawBuffers(2, bufs);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) s2 = 0;
    if (r->mem.item[ALVIS_MEMORY_F_SAMPLES].bytes) {
        glGenFramebuffers(1, &r->tg.fbo_f);
        glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_f);
        r->tg.tex_f = plan_tex(r, ALVIS_MEMORY_F_SAMPLES, (w + 1) / 2, (h + 1) / 2, GL_COLOR_ATTACHMENT0);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) s2 = 0;
    }
    glGenFramebuffers(1, &r->tg.fbo_out);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_out);
    r->tg.tex_out = plan_tex(r, ALVIS_MEMORY_OUTPUT, w, h, GL_COLOR_ATTACHMENT0);
    GLenum s3 = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    r->tg.bytes = 0;
    for (int i = ALVIS_MEMORY_GBUFFER; i <= ALVIS_MEMORY_F_SAMPLES; i++)
        if (i != ALVIS_MEMORY_VIS_BITS2) r->tg.bytes += r->mem.item[i].bytes;
    r->tg.w = w;
    r->tg.h = h;
    r->tg.vis_format = r->mem.item[ALVIS_MEMORY_VIS_BITS].format;
    r->tg.out_format = r->mem.item[ALVIS_MEMORY_OUTPUT].format;
    aux_ensure(r, w, h);
    if (s1 != GL_FRAMEBUFFER_COMPLETE || s2 != GL_FRAMEBUFFER_COMPLETE ||
        s3 != GL_FRAMEBUFFER_COMPLETE) {
        alvis_gles__free_targets(r);
        return alvis_gles__fail(r, ALVIS_E_UNSUPPORTED,
                                "gles: %s render targets are not supported",
                                r->tg.prog_half ? "half-float (RGBA16F)" : "float (RGBA32F)");
    }
    return alvis_gles__check("gles: render targets", r->err, sizeof r->err);
}

/* Per-size bytes held now (the plan's items as allocated). */
uint64_t alvis_gles__targets_bytes(const alvis_renderer *r) {
    return r->tg.bytes + r->tg.flist_bytes + r->tg.vis2_bytes + r->tg.gprev_bytes +
           4 * (uint64_t)(r->ga.kcache_cap + r->ga.fcache_cap) + r->mr.bytes;
}

uint64_t alvis_gles__scene_bytes(const alvis_renderer *r) { return scene_bytes(r); }

/* The G-buffer's two targets (common.glsl: g_pos, g_col) on units 0 and 2. */
void alvis_gles__bind_gbuffer(const alvis_gles_program *p, const alvis_renderer *r) {
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, r->tg.tex_g[0]);
    glUniform1i(ALVIS_UNI(p, g_pos), 0);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, r->tg.tex_g[1]);
    glUniform1i(ALVIS_UNI(p, g_col), 2);
}
