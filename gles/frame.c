/* alvis gles: one frame (alvis_renderer_render) and the readback. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>
#include <cglm/cglm.h>
#include <pthread.h>
#include <unistd.h>

#include "gl_util.h"
#include "renderer_internal.h"

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* Pass timing: glFinish-bracketed CPU time (llvmpipe has no timer queries). Only when the
 * caller asked for stats, so a kiosk frame is not serialized. */
static double mark(int timing, double *t) {
    if (!timing) return 0.0;
    glFinish();
    double n = now_ms(), d = n - *t;
    *t = n;
    return d;
}

static GLint U(GLuint p, const char *name) { return glGetUniformLocation(p, name); }

static GLuint attach_tex(GLenum internal, int w, int h, GLenum attachment) {
    GLuint t;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexStorage2D(GL_TEXTURE_2D, 1, internal, w, h);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glFramebufferTexture2D(GL_FRAMEBUFFER, attachment, GL_TEXTURE_2D, t, 0);
    return t;
}

/* The render targets of the passes (freed by alvis_gles__free_targets). */
void alvis_gles__free_targets(alvis_renderer *r) {
    glDeleteFramebuffers(1, &r->fbo_g);
    glDeleteFramebuffers(1, &r->fbo_e);
    glDeleteFramebuffers(1, &r->fbo_out);
    glDeleteTextures(3, r->tex_g);
    glDeleteTextures(1, &r->tex_e);
    glDeleteTextures(1, &r->tex_u);
    glDeleteTextures(2, r->tex_vis);
    glDeleteFramebuffers(1, &r->fbo_e_read);
    r->tex_vis[0] = r->tex_vis[1] = r->fbo_e_read = 0;
    glDeleteTextures(1, &r->tex_out);
    glDeleteTextures(1, &r->tex_f);
    glDeleteFramebuffers(1, &r->fbo_f);
    r->tex_f = r->fbo_f = 0;
    glDeleteBuffers(1, &r->ssbo_flist);
    r->ssbo_flist = 0;
    r->flist_bytes = 0;
    glDeleteRenderbuffers(1, &r->rb_depth);
    r->fbo_g = r->fbo_e = r->fbo_out = r->tex_e = r->tex_u = r->tex_out = r->rb_depth = 0;
    memset(r->tex_g, 0, sizeof r->tex_g);
    r->target_w = r->target_h = 0;
}

static alvis_status ensure_targets(alvis_renderer *r, int w, int h) {
    if (r->target_w == w && r->target_h == h && r->fbo_g) return ALVIS_OK;
    alvis_gles__free_targets(r);
    glGenFramebuffers(1, &r->fbo_g);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_g);
    for (int i = 0; i < 3; i++)
        r->tex_g[i] = attach_tex(GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT0 + (GLenum)i);
    glGenRenderbuffers(1, &r->rb_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, r->rb_depth);
    /* stencil: which emissive mesh won each pixel, so a new light frame redraws only those */
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, r->rb_depth);
    r->gbuf_valid = 0;
    const GLenum bufs[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, bufs);
    GLenum s1 = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glGenFramebuffers(1, &r->fbo_e);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_e);
    r->tex_e = attach_tex(GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT0);
    r->tex_u = attach_tex(GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT1);
    r->tex_vis[0] = attach_tex(GL_RGBA32UI, w, h, GL_COLOR_ATTACHMENT2);
    glDrawBuffers(3, bufs);
    GLenum s2 = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (r->refine_steps) {
        /* refinement reads the bits of one and writes them with the new step's to the other */
        glGenTextures(1, &r->tex_vis[1]);
        glBindTexture(GL_TEXTURE_2D, r->tex_vis[1]);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32UI, w, h);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    r->vis_cur = 0;
    /* the same targets without the cache texture, for frames that read it */
    glGenFramebuffers(1, &r->fbo_e_read);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_e_read);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->tex_e, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, r->tex_u, 0);
    glDrawBuffers(2, bufs);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) s2 = 0;
    r->vis_valid = 0;
    glGenFramebuffers(1, &r->fbo_f);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_f);
    r->tex_f = attach_tex(GL_RGBA32F, (w + 1) / 2, (h + 1) / 2, GL_COLOR_ATTACHMENT0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) s2 = 0;
    glGenFramebuffers(1, &r->fbo_out);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_out);
    r->tex_out = attach_tex(GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT0);
    GLenum s3 = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (r->prog_filter_list) {
        /* 16 bytes for the count and the dispatch size, then 16 a pixel (room for all) */
        r->flist_bytes = 16 + 16 * (uint64_t)w * (uint64_t)h;
        glGenBuffers(1, &r->ssbo_flist);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ssbo_flist);
        glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)r->flist_bytes, NULL, GL_DYNAMIC_COPY);
    }
    r->target_w = w;
    r->target_h = h;
    if (s1 != GL_FRAMEBUFFER_COMPLETE || s2 != GL_FRAMEBUFFER_COMPLETE ||
        s3 != GL_FRAMEBUFFER_COMPLETE) {
        r->target_w = r->target_h = 0;
        return alvis_gles__fail(r, ALVIS_E_UNSUPPORTED,
                                "gles: float render targets (RGBA32F) are not supported");
    }
    return alvis_gles__check("gles: render targets", r->err, sizeof r->err);
}

/* ---- light content -> VPLs ---- */

static alvis_status light_small_image(alvis_renderer *r, alvis_gles_light *gl) {
    /* the app's texture: GPU box downsample to <= ALVIS_GLES_SMALL_MAX on the long side,
     * then a readback of that small image only */
    int w = gl->app_w, h = gl->app_h;
    if (w > ALVIS_GLES_SMALL_MAX || h > ALVIS_GLES_SMALL_MAX) {
        double s = (double)ALVIS_GLES_SMALL_MAX / (double)(w > h ? w : h);
        w = (int)fmax(1.0, floor(w * s + 0.5));
        h = (int)fmax(1.0, floor(h * s + 0.5));
    }
    if (!gl->small_fbo || gl->small_w != w || gl->small_h != h) {
        glDeleteFramebuffers(1, &gl->small_fbo);
        glDeleteTextures(1, &gl->small_tex);
        free(gl->small_rgb);
        glGenFramebuffers(1, &gl->small_fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, gl->small_fbo);
        gl->small_tex = attach_tex(GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT0);
        gl->small_w = w;
        gl->small_h = h;
        gl->small_rgb = malloc((size_t)w * (size_t)h * 4 * sizeof(float));
        if (!gl->small_rgb) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    }
    glBindFramebuffer(GL_FRAMEBUFFER, gl->small_fbo);
    glViewport(0, 0, w, h);
    glUseProgram(r->prog_down);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, gl->app_tex);
    glUniform1i(U(r->prog_down, "u_src"), 0);
    glUniform1i(U(r->prog_down, "u_srgb"), gl->app_srgb);
    glUniform2i(U(r->prog_down, "u_out_size"), w, h);
    glBindVertexArray(r->empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, gl->small_rgb);
    /* RGBA -> RGB in place */
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
        for (int c = 0; c < 3; c++) gl->small_rgb[i * 3 + (size_t)c] = gl->small_rgb[i * 4 + (size_t)c];
    gl->image.width = w;
    gl->image.height = h;
    gl->image.rgb = gl->small_rgb;
    gl->light.image = &gl->image;
    return alvis_gles__check("gles: light downsample", r->err, sizeof r->err);
}

/* The factor a subset's sum is scaled by to stand for the whole light (as core/render_cpu.c). */
static float subset_scale(const alvis_interleave *ilv, int k) {
    (void)k;
    return (float)ilv->subset_count;
}

static alvis_status update_vpls(alvis_renderer *r, int *reselected, uint32_t *skipped) {
    int any = 0;
    for (uint32_t l = 0; l < r->light_count; l++) {
        alvis_gles_light *gl = &r->lights[l];
        if (gl->selected_serial == gl->content_serial && gl->vpls && !(r->desc.flags & ALVIS_FLAG_NO_SKIP))
            continue;
        any = 1;
        if (gl->app_tex) {
            alvis_status st = light_small_image(r, gl);
            if (st != ALVIS_OK) return st;
        } else if (gl->pixels) {
            gl->image.rgb = gl->pixels;
            gl->light.image = &gl->image;
        } else {
            gl->light.image = NULL;
        }
        int cap = r->p.vpl_budget;
        if (gl->vpl_capacity < cap) {
            free(gl->vpls);
            gl->vpls = malloc((size_t)cap * sizeof *gl->vpls);
            if (!gl->vpls) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
            gl->vpl_capacity = cap;
        }
        alvis_vpl_options o;
        memset(&o, 0, sizeof o);
        o.budget = cap;
        o.position_mode = r->p.vpl_position_mode;
        o.cluster_x = r->p.cluster_x;
        o.cluster_y = r->p.cluster_y;
        o.light_index = (int)l;
        gl->vpl_count = 0;
        alvis_status st = alvis_vpl_select(&gl->light, &o, gl->vpls, cap, &gl->vpl_count, &gl->vstats);
        if (st != ALVIS_OK) gl->vpl_count = 0; /* a degenerate light contributes nothing */
        alvis_interleave_init(r->p.tile_w, r->p.tile_h, &gl->ilv);
        int *scratch = malloc((size_t)(2 * (gl->vpl_count + 1)) * sizeof(int));
        if (!scratch) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
        alvis_interleave_assign(gl->vpls, gl->vpl_count, scratch, &gl->ilv);
        free(scratch);
        gl->selected_serial = gl->content_serial;
    }
    for (uint32_t l = 0; l < r->light_count; l++) *skipped += (uint32_t)r->lights[l].vstats.dark_strata;
    *reselected = any;
    if (!any && r->ssbo_vpl) return ALVIS_OK;
    /* upload every light's records and the (light, subset) ranges with their scale */
    int total = 0;
    for (uint32_t l = 0; l < r->light_count; l++) total += r->lights[l].vpl_count;
    int subsets = r->p.tile_w * r->p.tile_h;
    float *rec = malloc((size_t)(total + 1) * ALVIS_VPL_FLOATS * sizeof(float));
    int32_t *rg = calloc((size_t)(r->light_count ? r->light_count : 1) * (size_t)subsets * 4,
                         sizeof(int32_t));
    if (!rec || !rg) {
        free(rec);
        free(rg);
        return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    }
    int base = 0;
    for (uint32_t l = 0; l < r->light_count; l++) {
        alvis_gles_light *gl = &r->lights[l];
        for (int i = 0; i < gl->vpl_count; i++)
            alvis_vpl_pack(&gl->vpls[i], rec + (size_t)(base + i) * ALVIS_VPL_FLOATS);
        for (int k = 0; k < subsets; k++) {
            int first = 0, n = 0;
            alvis_interleave_range(gl->vpls, gl->vpl_count, k, &first, &n);
            float scale = subset_scale(&gl->ilv, k);
            int32_t *q = rg + ((size_t)l * (size_t)subsets + (size_t)k) * 4;
            q[0] = base + first;
            q[1] = n;
            memcpy(&q[2], &scale, sizeof scale);
        }
        base += gl->vpl_count;
    }
    /* the VPLs merged 2 x 2 (as core's ratio estimator) for the unshadowed loop F, as a UBO:
     * position + area, power, rectangle */
    float *cmp = calloc((size_t)ALVIS_GLES_COMPACT_VEC4 * 4, sizeof(float));
    alvis_vpl *merged = malloc((size_t)(r->p.vpl_budget + 1) * sizeof *merged);
    if (!cmp || !merged) {
        free(cmp);
        free(merged);
        free(rec);
        free(rg);
        return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    }
    int mbase = 0;
    for (uint32_t l = 0; l < r->light_count; l++) {
        alvis_gles_light *gl = &r->lights[l];
        int m = alvis_vpl_merge(&gl->light, gl->vpls, gl->vpl_count, (gl->vstats.base_x + 1) / 2,
                                (gl->vstats.base_y + 1) / 2, merged, r->p.vpl_budget);
        if (mbase + m > ALVIS_GLES_COMPACT_VEC4 / 3) m = ALVIS_GLES_COMPACT_VEC4 / 3 - mbase;
        gl->fvpl_first = mbase;
        gl->fvpl_count = m;
        for (int i = 0; i < m; i++) {
            float *c = cmp + (size_t)(mbase + i) * 12;
            memcpy(c, merged[i].position, 12);
            c[3] = merged[i].area;
            memcpy(c + 4, merged[i].power, 12);
            memcpy(c + 8, merged[i].rect, 16);
        }
        mbase += m;
    }
    free(merged);
    /* the powers alone for the cached gather (a uniform block: 1 vec4 per VPL) */
    float *pw4 = calloc((size_t)ALVIS_GLES_COMPACT_VEC4 * 4, sizeof(float));
    if (pw4) {
        for (int i = 0; i < total && i < ALVIS_GLES_COMPACT_VEC4; i++)
            memcpy(pw4 + (size_t)i * 4, rec + (size_t)i * ALVIS_VPL_FLOATS + 8, 12);
        if (!r->ubo_power) glGenBuffers(1, &r->ubo_power);
        glBindBuffer(GL_UNIFORM_BUFFER, r->ubo_power);
        glBufferData(GL_UNIFORM_BUFFER, (GLsizeiptr)ALVIS_GLES_COMPACT_VEC4 * 16, pw4,
                     GL_DYNAMIC_DRAW);
        free(pw4);
    }
    r->power_ubo_ok = pw4 != NULL && total <= ALVIS_GLES_COMPACT_VEC4;
    if (!r->ubo_compact) glGenBuffers(1, &r->ubo_compact);
    glBindBuffer(GL_UNIFORM_BUFFER, r->ubo_compact);
    glBufferData(GL_UNIFORM_BUFFER, (GLsizeiptr)ALVIS_GLES_COMPACT_VEC4 * 16, cmp, GL_DYNAMIC_DRAW);
    free(cmp);
    if (!r->ssbo_vpl) glGenBuffers(1, &r->ssbo_vpl);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ssbo_vpl);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)((size_t)(total + 1) * ALVIS_VPL_FLOATS * 4),
                 rec, GL_DYNAMIC_DRAW);
    if (!r->ssbo_ranges) glGenBuffers(1, &r->ssbo_ranges);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ssbo_ranges);
    glBufferData(GL_SHADER_STORAGE_BUFFER,
                 (GLsizeiptr)((size_t)(r->light_count ? r->light_count : 1) * (size_t)subsets * 16),
                 rg, GL_DYNAMIC_DRAW);
    r->vpl_bytes = (uint64_t)(total + 1) * ALVIS_VPL_FLOATS * 4 +
                   (uint64_t)(r->light_count ? r->light_count : 1) * (uint64_t)subsets * 16;
    r->vpl_total = total;
    /* FNV-1a over positions, rectangles and subset ranges: what visibility depends on */
    uint64_t hsh = 1469598103934665603ull;
    for (int i = 0; i < total; i++) {
        const float *q = rec + (size_t)i * ALVIS_VPL_FLOATS;
        const float key[8] = {q[0], q[1], q[2], q[3], q[12], q[13], q[14], q[15]};
        const unsigned char *b = (const unsigned char *)key;
        for (size_t k = 0; k < sizeof key; k++) hsh = (hsh ^ b[k]) * 1099511628211ull;
    }
    r->vpl_hash = hsh ^ (uint64_t)total;
    double pw = 0.0;
    for (int i = 0; i < total; i++) {
        const float *q = rec + (size_t)i * ALVIS_VPL_FLOATS;
        pw += (double)q[8] + (double)q[9] + (double)q[10];
    }
    r->vpl_power = pw;
    int dark = 0;
    for (int i = 0; i < total; i++) {
        const float *q = rec + (size_t)i * ALVIS_VPL_FLOATS;
        dark += q[8] == 0.0f && q[9] == 0.0f && q[10] == 0.0f;
    }
    r->vpl_dark = dark;
    free(rec);
    free(rg);
    return alvis_gles__check("gles: VPL upload", r->err, sizeof r->err);
}

/* A storage buffer of at least n floats for a geometric-factor cache; a new allocation
 * invalidates the caches. */
static void ensure_cache_buffer(alvis_renderer *r, GLuint *buf, size_t *cap, size_t n) {
    if (n < 1) n = 1;
    if (*buf && *cap >= n) return;
    if (!*buf) glGenBuffers(1, buf);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, *buf);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)(n * sizeof(float)), NULL, GL_DYNAMIC_COPY);
    *cap = n;
    r->vis_valid = 0;
}

/* ---- voxel grid and coarse classes ---- */

static int identity(const float *m) {
    static const float id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    return !memcmp(m, id, sizeof id);
}

static void grid_bounds(const alvis_renderer *r, float bmin[3], float bmax[3]) {
    memcpy(bmin, r->bounds_min, 12);
    memcpy(bmax, r->bounds_max, 12);
    for (uint32_t m = 0; m < r->mesh_count; m++) {
        const alvis_gles_mesh *gm = &r->meshes[m];
        if (identity(gm->transform) || !gm->has_box) continue;
        /* a moved mesh: the transformed corners of its box bound it (a mesh moving inside
         * the scene's bounds keeps the grid as it is, so its static voxels can be kept) */
        for (int c = 0; c < 8; c++) {
            vec4 p = {(c & 1) ? gm->box_max[0] : gm->box_min[0],
                      (c & 2) ? gm->box_max[1] : gm->box_min[1],
                      (c & 4) ? gm->box_max[2] : gm->box_min[2], 1.0f};
            vec4 q;
            mat4 xf;
            memcpy(xf, gm->transform, sizeof xf);
            glm_mat4_mulv(xf, p, q);
            for (int k = 0; k < 3; k++) {
                if (q[k] < bmin[k]) bmin[k] = q[k];
                if (q[k] > bmax[k]) bmax[k] = q[k];
            }
        }
    }
}

/* Voxelizes the occluder triangles [first, first + count) into buf (ORed into what it holds). */
static void voxelize_range(alvis_renderer *r, GLuint buf, uint32_t first, uint32_t count) {
    const alvis_voxel_grid *g = &r->grid;
    int use_xf = 0;
    for (uint32_t m = 0; m < r->mesh_count; m++)
        if (!identity(r->meshes[m].transform)) use_xf = 1;
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r->ssbo_tris);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, r->ssbo_mesh_xf);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, buf);
    GLuint p = r->use_fragment_voxelizer ? r->prog_vox_fs : r->prog_vox_cs;
    glUseProgram(p);
    glUniform3fv(U(p, "u_vox_origin"), 1, g->origin);
    glUniform1f(U(p, "u_vox_inv_cell"), g->inv_cell);
    glUniform3i(U(p, "u_vox_res"), g->res[0], g->res[1], g->res[2]);
    glUniform1i(U(p, "u_use_xf"), use_xf);
    if (count) {
        if (r->use_fragment_voxelizer) {
            GLuint fbo;
            glUniform1i(U(p, "u_tri_first"), (GLint)first);
            glGenFramebuffers(1, &fbo);
            glBindFramebuffer(GL_FRAMEBUFFER, fbo);
            glFramebufferParameteri(GL_FRAMEBUFFER, GL_FRAMEBUFFER_DEFAULT_WIDTH, g->res[0]);
            glFramebufferParameteri(GL_FRAMEBUFFER, GL_FRAMEBUFFER_DEFAULT_HEIGHT, g->res[1]);
            glViewport(0, 0, g->res[0], g->res[1]);
            glDisable(GL_DEPTH_TEST);
            glDisable(GL_CULL_FACE);
            glBindVertexArray(r->empty_vao);
            glDrawArrays(GL_TRIANGLES, 0, (GLsizei)(count * 6));
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            glDeleteFramebuffers(1, &fbo);
        } else {
            glUniform1ui(U(p, "u_tri_first"), first);
            glUniform1ui(U(p, "u_tri_count"), count);
            glDispatchCompute((count + 63) / 64, 1, 1);
        }
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

static int same_grid(const alvis_voxel_grid *a, const alvis_voxel_grid *b) {
    return !memcmp(a->res, b->res, sizeof a->res) && !memcmp(a->origin, b->origin, sizeof a->origin) &&
           a->cell == b->cell && a->word_count == b->word_count;
}

/* The voxel grid. With dynamic meshes in the scene the static meshes' voxels are kept in a
 * buffer of their own; a frame where only dynamic meshes moved (and the grid's bounds held)
 * copies it and voxelizes the dynamic meshes' triangles on top: the same grid bit for bit as
 * voxelizing everything (voxelization ORs independent triangles). *count: triangles voxelized. */
static alvis_status voxelize(alvis_renderer *r, int skip, uint32_t *count) {
    float bmin[3], bmax[3];
    grid_bounds(r, bmin, bmax);
    alvis_voxel_grid g;
    alvis_status st = alvis_voxel_grid_setup(bmin, bmax, r->p.voxel_res, NULL, 0, &g);
    if (st != ALVIS_E_CAPACITY)
        return alvis_gles__fail(r, st, "gles: voxel grid: %s", alvis_status_message(st));
    GLint max_ssbo = 0;
    glGetIntegerv(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_ssbo);
    if ((uint64_t)g.word_count * 4 > (uint64_t)(unsigned)max_ssbo)
        return alvis_gles__fail(r, ALVIS_E_LIMIT,
                                "gles: voxel grid of %zu words exceeds the SSBO limit (%d bytes)",
                                g.word_count, max_ssbo);
    if (!r->cpu_words || r->grid.word_count != g.word_count) {
        free(r->cpu_words);
        r->cpu_words = calloc(g.word_count, 4);
        if (!r->cpu_words) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    } else {
        memset(r->cpu_words, 0, g.word_count * 4);
    }
    g.words = r->cpu_words;
    g.word_capacity = g.word_count;
    r->grid = g;
    GLsizeiptr bytes = (GLsizeiptr)(g.word_count * 4);
    if (!r->ssbo_vox) glGenBuffers(1, &r->ssbo_vox);
    r->vox_bytes = (uint64_t)g.word_count * 4;
    uint32_t dyn_first = r->occluder_static, dyn_count = r->occluder_count - r->occluder_static;
    if (!dyn_count) {
        /* no dynamic meshes: voxelize everything into the grid */
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ssbo_vox);
        glBufferData(GL_SHADER_STORAGE_BUFFER, bytes, r->cpu_words, GL_DYNAMIC_DRAW);
        voxelize_range(r, r->ssbo_vox, 0, r->occluder_count);
        *count = r->occluder_count;
        return alvis_gles__check("gles: voxelize", r->err, sizeof r->err);
    }
    *count = dyn_count;
    if (!skip || !r->vox_static_valid || !same_grid(&r->vox_static_grid, &g) ||
        r->vox_static_serial != r->static_serial) {
        if (!r->ssbo_vox_static) glGenBuffers(1, &r->ssbo_vox_static);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ssbo_vox_static);
        glBufferData(GL_SHADER_STORAGE_BUFFER, bytes, r->cpu_words, GL_DYNAMIC_COPY);
        voxelize_range(r, r->ssbo_vox_static, 0, r->occluder_static);
        r->vox_static_grid = g;
        r->vox_static_serial = r->static_serial;
        r->vox_static_valid = 1;
        *count += r->occluder_static;
    }
    r->vox_bytes *= 2;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ssbo_vox);
    glBufferData(GL_SHADER_STORAGE_BUFFER, bytes, NULL, GL_DYNAMIC_DRAW);
    glBindBuffer(GL_COPY_READ_BUFFER, r->ssbo_vox_static);
    glBindBuffer(GL_COPY_WRITE_BUFFER, r->ssbo_vox);
    glCopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, 0, 0, bytes);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    voxelize_range(r, r->ssbo_vox, dyn_first, dyn_count);
    return alvis_gles__check("gles: voxelize", r->err, sizeof r->err);
}

typedef struct classify_job {
    const alvis_renderer *r;
    const alvis_light *lights;
    size_t begin, end, words, unocc;
    float eps;
    alvis_status st;
} classify_job;

static void *classify_run(void *arg) {
    classify_job *j = arg;
    const alvis_renderer *r = j->r;
    j->st = alvis_coarse_classify_range(&r->grid, &r->coarse, j->lights, r->light_count,
                                        r->p.cluster_x, r->p.cluster_y, j->eps, r->cell_mask,
                                        j->begin, j->end, r->classes, j->words, &j->unocc);
    return NULL;
}

static alvis_status classify(alvis_renderer *r) {
    /* the grid back from the GPU (a few hundred KB, only when geometry changed), then core's
     * conservative classification, whose classes the gather reads */
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ssbo_vox);
    const void *m = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0,
                                     (GLsizeiptr)(r->grid.word_count * 4), GL_MAP_READ_BIT);
    if (!m) return alvis_gles__fail(r, ALVIS_E_GL, "gles: cannot map the voxel grid");
    memcpy(r->cpu_words, m, r->grid.word_count * 4);
    glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
    size_t cells = alvis_coarse_cell_count(&r->grid, r->p.coarse_factor);
    free(r->coarse_flags);
    free(r->cell_mask);
    r->coarse_flags = malloc(cells ? cells : 1);
    r->cell_mask = malloc(cells ? cells : 1);
    if (!r->coarse_flags || !r->cell_mask)
        return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    alvis_status st = alvis_coarse_build(&r->grid, r->p.coarse_factor, r->coarse_flags, cells,
                                         &r->coarse);
    if (st != ALVIS_OK) return alvis_gles__fail(r, st, "gles: coarse grid: %s", alvis_status_message(st));
    alvis_coarse_mask_near_occupied(&r->coarse, r->cell_mask);
    int kx = r->p.cluster_x, ky = r->p.cluster_y;
    r->cluster_count = r->light_count * (uint32_t)(kx * ky);
    size_t words = alvis_vis_class_words(cells, r->cluster_count ? r->cluster_count : 1);
    free(r->classes);
    r->classes = calloc(words ? words : 1, 4);
    if (!r->classes) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    alvis_light lights[ALVIS_GLES_MAX_LIGHTS];
    for (uint32_t l = 0; l < r->light_count; l++) lights[l] = r->lights[l].light;
    size_t unocc = 0;
    float eps = ALVIS_VOXEL_OFFSET_CELLS * r->grid.cell;
    /* cell ranges over the cores; a split point c must make c * cluster_count a multiple of 16
     * (neighbouring pairs share 32-bit class words) */
    enum { MAX_JOBS = 16 };
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    int jobs = ncpu < 1 ? 1 : (ncpu > MAX_JOBS ? MAX_JOBS : (int)ncpu);
    classify_job job[MAX_JOBS];
    pthread_t th[MAX_JOBS];
    int started[MAX_JOBS];
    size_t prev = 0;
    for (int i = 0; i < jobs; i++) {
        size_t end = i == jobs - 1 ? cells : cells * (size_t)(i + 1) / (size_t)jobs;
        while (end < cells && (end * r->cluster_count) % 16) end++;
        if (end < prev) end = prev;
        job[i].r = r;
        job[i].lights = lights;
        job[i].begin = prev;
        job[i].end = end;
        job[i].words = words;
        job[i].unocc = 0;
        job[i].eps = eps;
        job[i].st = ALVIS_OK;
        prev = end;
        started[i] = i > 0 && pthread_create(&th[i], NULL, classify_run, &job[i]) == 0;
    }
    for (int i = 0; i < jobs; i++)
        if (!started[i]) classify_run(&job[i]);
    st = ALVIS_OK;
    for (int i = 0; i < jobs; i++) {
        if (started[i]) pthread_join(th[i], NULL);
        unocc += job[i].unocc;
        if (job[i].st != ALVIS_OK) st = job[i].st;
    }
    if (st != ALVIS_OK) return alvis_gles__fail(r, st, "gles: coarse classes: %s", alvis_status_message(st));
    size_t masked = 0;
    for (size_t c = 0; c < cells; c++) masked += r->cell_mask[c] != 0;
    r->unoccluded_fraction = masked && r->cluster_count
                                 ? (double)unocc / ((double)masked * (double)r->cluster_count)
                                 : 0.0;
    if (!r->ssbo_classes) glGenBuffers(1, &r->ssbo_classes);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ssbo_classes);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)((words ? words : 1) * 4), r->classes,
                 GL_DYNAMIC_DRAW);
    r->class_bytes = (uint64_t)(words ? words : 1) * 4;
    return alvis_gles__check("gles: classes", r->err, sizeof r->err);
}

/* ---- G-buffer ---- */

static void camera_matrices(const alvis_renderer *r, int w, int h, mat4 viewproj, vec3 eye) {
    mat4 view, proj;
    mat4 world;
    memcpy(world, r->camera.world, sizeof world);
    glm_mat4_inv(world, view);
    float ext = glm_vec3_distance((float *)r->bounds_min, (float *)r->bounds_max);
    if (!(ext > 0.0f)) ext = 1.0f;
    vec3 cam = {r->camera.world[12], r->camera.world[13], r->camera.world[14]};
    vec3 center;
    glm_vec3_center((float *)r->bounds_min, (float *)r->bounds_max, center);
    float dist = glm_vec3_distance(cam, center);
    float zn = r->camera.znear > 0.0f ? r->camera.znear : ext * 1e-3f;
    float zf = r->camera.zfar > zn ? r->camera.zfar : (dist + ext) * 2.0f;
    glm_perspective(r->camera.yfov, (float)w / (float)h, zn, zf, proj);
    /* row 0 of every internal image is the top row: flip y */
    proj[0][1] = -proj[0][1];
    proj[1][1] = -proj[1][1];
    proj[2][1] = -proj[2][1];
    proj[3][1] = -proj[3][1];
    glm_mat4_mul(proj, view, viewproj);
    glm_vec3_copy(cam, eye);
}

/* The G-buffer. lights_only (camera and geometry as when it was drawn, light content new):
 * only the emissive meshes are drawn again, each with the stencil test confining it to the
 * pixels it won (stencil = its emitter number, written by the full pass) and depth EQUAL, so
 * every other pixel keeps its texels: the same G-buffer as drawing it all again. */
static void draw_gbuffer(alvis_renderer *r, int w, int h, int lights_only) {
    mat4 vp;
    vec3 eye;
    camera_matrices(r, w, h, vp, eye);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_g);
    glViewport(0, 0, w, h);
    glDepthMask(GL_TRUE);
    glStencilMask(0xFFu);
    if (!lights_only) {
        const float zero[4] = {0, 0, 0, 0};
        for (int i = 0; i < 3; i++) glClearBufferfv(GL_COLOR, i, zero);
        glClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
    }
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(lights_only ? GL_EQUAL : GL_LESS);
    glDepthMask(lights_only ? GL_FALSE : GL_TRUE);
    glEnable(GL_STENCIL_TEST);
    glStencilOp(GL_KEEP, GL_KEEP, lights_only ? GL_KEEP : GL_REPLACE);
    glDisable(GL_CULL_FACE);
    int emitter = 0;
    GLuint p = r->prog_gbuffer;
    glUseProgram(p);
    glUniformMatrix4fv(U(p, "u_viewproj"), 1, GL_FALSE, (const float *)vp);
    glUniform3fv(U(p, "u_cam"), 1, eye);
    glUniform1i(U(p, "u_tex"), 0);
    glUniform1i(U(p, "u_l_tex"), 1);
    glBindVertexArray(r->vao);
    for (uint32_t m = 0; m < r->mesh_count; m++) {
        const alvis_gles_mesh *gm = &r->meshes[m];
        if (!gm->triangle_count) continue;
        const alvis_material *mat = gm->material >= 0 && (uint32_t)gm->material < r->material_count
                                        ? &r->materials[gm->material]
                                        : NULL;
        int emissive = gm->light >= 0 || (mat && alvis_material_is_emissive(mat));
        int stencil = emissive ? ++emitter : 0; /* lights_only needs <= ALVIS_GLES_MAX_EMITTERS */
        if (lights_only && !stencil) continue;
        glStencilFunc(lights_only ? GL_EQUAL : GL_ALWAYS, stencil, 0xFFu);
        mat4 model, inv;
        mat3 nm;
        memcpy(model, gm->transform, 64);
        glm_mat4_inv(model, inv);
        glm_mat4_transpose(inv);
        glm_mat4_pick3(inv, nm);
        glUniformMatrix4fv(U(p, "u_model"), 1, GL_FALSE, gm->transform);
        glUniformMatrix3fv(U(p, "u_nmodel"), 1, GL_FALSE, (const float *)nm);
        float base[3] = {0.8f, 0.8f, 0.8f};
        int img = -1;
        if (mat) {
            memcpy(base, mat->base_color, sizeof base);
            img = mat->base_color_image;
        }
        glUniform3fv(U(p, "u_base"), 1, base);
        int has_tex = img >= 0 && (uint32_t)img < r->image_count && r->image_tex[img];
        glUniform1i(U(p, "u_has_tex"), has_tex);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, has_tex ? r->image_tex[img] : 0);
        glUniform1i(U(p, "u_emissive"), emissive);
        if (gm->light >= 0) {
            const alvis_gles_light *gl = &r->lights[gm->light];
            const alvis_light *l = &gl->light;
            glUniform3fv(U(p, "u_l_origin"), 1, l->origin);
            glUniform3fv(U(p, "u_l_dual_s"), 1, gl->dual_s);
            glUniform3fv(U(p, "u_l_dual_t"), 1, gl->dual_t);
            glUniform3fv(U(p, "u_l_normal"), 1, l->normal);
            glUniform3fv(U(p, "u_l_radiance"), 1, l->radiance);
            glUniform2fv(U(p, "u_l_uv0"), 1, l->uv_origin);
            glUniform2fv(U(p, "u_l_uvs"), 1, l->uv_s);
            glUniform2fv(U(p, "u_l_uvt"), 1, l->uv_t);
            glUniform1i(U(p, "u_l_two_sided"), l->two_sided);
            GLuint lt = gl->app_tex ? gl->app_tex : gl->tex;
            glUniform1i(U(p, "u_l_has_tex"), lt != 0);
            glUniform1i(U(p, "u_l_srgb"), gl->app_tex ? gl->app_srgb : 0);
            glActiveTexture(GL_TEXTURE1);
            glBindTexture(GL_TEXTURE_2D, lt);
        } else if (emissive) {
            /* an emissive mesh that is not a light (should not happen after finalize) */
            float zero3[3] = {0, 0, 0};
            glUniform3fv(U(p, "u_l_radiance"), 1, zero3);
            glUniform1i(U(p, "u_l_has_tex"), 0);
            glUniform1i(U(p, "u_l_two_sided"), 1);
        }
        glDrawElements(GL_TRIANGLES, (GLsizei)(gm->triangle_count * 3), GL_UNSIGNED_INT,
                       (const void *)(uintptr_t)((size_t)gm->first_triangle * 12));
    }
    glBindVertexArray(0);
    glDisable(GL_STENCIL_TEST);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    glDisable(GL_DEPTH_TEST);
    r->gbuf_emitters = emitter;
}

static void bind_gtex(GLuint p, const alvis_renderer *r) {
    const char *names[3] = {"g_pos", "g_nrm", "g_col"};
    for (int i = 0; i < 3; i++) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)i);
        glBindTexture(GL_TEXTURE_2D, r->tex_g[i]);
        glUniform1i(U(p, names[i]), i);
    }
}

static void set_unshadowed_uniforms(const alvis_renderer *r, GLuint p) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r->ssbo_vpl);
    glUniform1i(U(p, "u_light_count"), r->vpl_power > 0.0 ? (int)r->light_count : 0);
    glUniformBlockBinding(p, glGetUniformBlockIndex(p, "VplCompact"), 0);
    glBindBufferBase(GL_UNIFORM_BUFFER, 0, r->ubo_compact);
    for (uint32_t l = 0; l < r->light_count; l++) {
        char name[32];
        const alvis_light *li = &r->lights[l].light;
        snprintf(name, sizeof name, "u_l_first[%u]", (unsigned)l);
        glUniform1i(U(p, name), r->lights[l].fvpl_first);
        snprintf(name, sizeof name, "u_l_count[%u]", (unsigned)l);
        glUniform1i(U(p, name), r->lights[l].fvpl_count);
        snprintf(name, sizeof name, "u_l_origin[%u]", (unsigned)l);
        glUniform3fv(U(p, name), 1, li->origin);
        snprintf(name, sizeof name, "u_l_es[%u]", (unsigned)l);
        glUniform3fv(U(p, name), 1, li->edge_s);
        snprintf(name, sizeof name, "u_l_et[%u]", (unsigned)l);
        glUniform3fv(U(p, name), 1, li->edge_t);
        snprintf(name, sizeof name, "u_l_two[%u]", (unsigned)l);
        glUniform1i(U(p, name), li->two_sided);
        snprintf(name, sizeof name, "u_l_normal[%u]", (unsigned)l);
        glUniform3fv(U(p, name), 1, li->normal);
    }
    glUniform1i(U(p, "u_near"), r->p.near_field);
    glUniform1f(U(p, "u_near_k"), r->p.near_k);
}

/* The gather's passes: *most VPLs per subset, *per_pass of them a pass. */
static int gather_passes(const alvis_renderer *r, int *most, int *per_pass) {
    int subsets = r->p.tile_w * r->p.tile_h, m = 1;
    for (uint32_t l = 0; l < r->light_count; l++) {
        int per = (r->lights[l].vpl_count + subsets - 1) / subsets;
        if (per > m) m = per;
    }
    int vis = r->p.visibility == ALVIS_VISIBILITY_VOXEL && r->ssbo_vox;
    /* hook (occupancy levels): the hierarchical march's worst case is twice the fine one's */
    int steps = vis ? alvis_gles_voxel_levels_march_bound(&r->vlevels, &r->grid) : 1;
    int pp = 48000 / (steps + 32);
    if (pp < 1) pp = 1;
    *most = m;
    *per_pass = pp;
    return (m + pp - 1) / pp;
}

/* cache: 0 march, 1 march and write the visibility cache, 2 read it, 3 refine (steps [0,
 * refine_done) read, step refine_done marched and added to the cache, of refine_steps) */
static void draw_gather(alvis_renderer *r, int w, int h, int cache, int refine_done,
                        int refine_steps) {
    int vis_on = r->p.visibility == ALVIS_VISIBILITY_VOXEL && r->ssbo_vox;
    GLuint p = cache == 3 ? r->prog_gather_refine
               : cache == 2 ? r->prog_gather_cached
               : cache == 1 ? r->prog_gather_write
               : vis_on ? r->prog_gather : r->prog_gather_unshadowed;
    /* the bits are written to tex_vis[vis_cur], or by refinement to the other one */
    int write_vis = cache == 3 ? r->vis_cur ^ 1 : r->vis_cur;
    if (cache != 2) {
        glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_e);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D,
                               r->tex_vis[write_vis], 0);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, cache == 2 ? r->fbo_e_read : r->fbo_e);
    glViewport(0, 0, w, h);
    glUseProgram(p);
    bind_gtex(p, r);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r->ssbo_vpl);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, r->ssbo_ranges);
    int vis = r->p.visibility == ALVIS_VISIBILITY_VOXEL && r->ssbo_vox;
    int coarse = vis && r->p.coarse_visibility && r->ssbo_classes && r->cluster_count &&
                 !r->classes_dirty;
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, r->ssbo_vox ? r->ssbo_vox : r->ssbo_vpl);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, r->ssbo_classes ? r->ssbo_classes : r->ssbo_vpl);
    glUniform3fv(U(p, "u_vox_origin"), 1, r->grid.origin);
    glUniform1f(U(p, "u_vox_inv_cell"), r->grid.inv_cell);
    glUniform3i(U(p, "u_vox_res"), r->grid.res[0], r->grid.res[1], r->grid.res[2]);
    alvis_gles_voxel_levels_bind(&r->vlevels, p); /* hook (occupancy levels): binding 5 */
    /* the lights, the VPL records and their compact copy (an all-black light: no lights, so
     * no VPL loop and no marching) */
    set_unshadowed_uniforms(r, p);
    const alvis_interleave *ilv = r->light_count ? &r->lights[0].ilv : NULL;
    int subsets = r->p.tile_w * r->p.tile_h;
    glUniform1i(U(p, "u_tile_w"), r->p.tile_w);
    glUniform1i(U(p, "u_tile_h"), r->p.tile_h);
    glUniform1i(U(p, "u_subsets"), subsets);
    if (ilv) {
        glUniform1iv(U(p, "u_subset_of"), subsets, ilv->subset_of);
        glUniform1iv(U(p, "u_offset_of"), subsets, ilv->offset_of);
    }
    glUniform1i(U(p, "u_visibility"), vis);
    glUniform1i(U(p, "u_coarse"), coarse);
    glUniform1f(U(p, "u_eps"), ALVIS_VOXEL_OFFSET_CELLS * r->grid.cell);
    glUniform3i(U(p, "u_coarse_res"), r->coarse.res[0], r->coarse.res[1], r->coarse.res[2]);
    glUniform1i(U(p, "u_coarse_factor"), r->coarse.factor > 0 ? r->coarse.factor : 1);
    glUniform1i(U(p, "u_cluster_count"), (int)r->cluster_count);
    glUniform1i(U(p, "u_clusters_per_light"), r->p.cluster_x * r->p.cluster_y);
    glUniform1i(U(p, "u_cache"), cache);
    glUniform1i(U(p, "u_refine_done"), refine_done);
    glUniform1i(U(p, "u_refine_steps"), refine_steps);
    glUniform1i(U(p, "u_kper"), r->kper);
    glUniformBlockBinding(p, glGetUniformBlockIndex(p, "VplPower"), 1);
    glBindBufferBase(GL_UNIFORM_BUFFER, 1, r->ubo_power);
    glUniform1i(U(p, "u_width"), w);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, r->ssbo_kcache ? r->ssbo_kcache : r->ssbo_vpl);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, cache >= 2 ? r->tex_vis[r->vis_cur] : 0);
    glUniform1i(U(p, "u_vis"), 3);
    glBindVertexArray(r->empty_vao);
    /* llvmpipe stops every loop of an invocation after 65535 iterations in all (gallivm's
     * loop limiter is one counter per shader invocation), which silently cuts marches short
     * when a pixel marches many VPLs: split the subset into passes that each stay well under
     * it (a march is at most res_x + res_y + res_z + 3 steps), added by float blending. */
    int most = 1, per_pass = 1;
    r->gather_passes = gather_passes(r, &most, &per_pass);
    for (int begin = 0; begin < most; begin += per_pass) {
        glUniform1i(U(p, "u_chunk_begin"), begin);
        glUniform1i(U(p, "u_chunk_len"), per_pass);
        if (begin > 0) {
            /* later passes add into S and U; the cache bits come from single-pass frames only */
            glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_e_read);
            glEnable(GL_BLEND);
            glBlendFunc(GL_ONE, GL_ONE);
        }
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    glDisable(GL_BLEND);
    if (cache == 3) r->vis_cur = write_vis;
}


/* F samples at the even pixels, for the filter's ratio estimator */
static void draw_unshadowed(alvis_renderer *r, int w, int h, int cache) {
    GLuint p = cache == 2 ? r->prog_unsh_cached : r->prog_unsh;
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_f);
    glViewport(0, 0, (w + 1) / 2, (h + 1) / 2);
    glUseProgram(p);
    bind_gtex(p, r);
    set_unshadowed_uniforms(r, p);
    glUniform1i(U(p, "u_fcache"), cache);
    glUniform1i(U(p, "u_fper"), r->fper);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, r->ssbo_fcache ? r->ssbo_fcache : r->ssbo_vpl);
    glBindVertexArray(r->empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

/* The filter and composite. With the ratio estimator and fragment storage buffers, the pixels
 * whose F cannot be interpolated are listed by the filter, and a compute pass evaluates F and
 * writes their output; without, the filter evaluates F there itself. */
static void draw_filter(alvis_renderer *r, int w, int h) {
    int ratio = r->p.ratio && r->p.filter && r->p.tile_w * r->p.tile_h > 1;
    int list = ratio && r->ssbo_flist && !r->inline_f;
    GLuint p = !ratio ? r->prog_filter_plain : list ? r->prog_filter_list : r->prog_filter;
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_out);
    glViewport(0, 0, w, h);
    glUseProgram(p);
    bind_gtex(p, r);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, r->tex_e);
    glUniform1i(U(p, "u_e"), 3);
    glActiveTexture(GL_TEXTURE4);
    glBindTexture(GL_TEXTURE_2D, r->tex_u);
    glUniform1i(U(p, "u_u"), 4);
    glActiveTexture(GL_TEXTURE5);
    glBindTexture(GL_TEXTURE_2D, r->tex_f);
    glUniform1i(U(p, "u_f"), 5);
    if (ratio && !list) set_unshadowed_uniforms(r, p); /* the filter evaluates F itself */
    glUniform1i(U(p, "u_filter"), r->p.filter);
    glUniform1i(U(p, "u_tile_w"), r->p.tile_w);
    glUniform1i(U(p, "u_tile_h"), r->p.tile_h);
    glUniform1f(U(p, "u_plane_tol"), r->p.filter_plane_tol);
    glUniform1f(U(p, "u_normal_min"), r->p.filter_normal_min);
    glBindVertexArray(r->empty_vao);
    if (list) {
        static const GLuint zero = 0;
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, r->ssbo_flist);
        glBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, sizeof zero, &zero);
    }
    glDrawArrays(GL_TRIANGLES, 0, 3);
    if (!list) return;
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glUseProgram(r->prog_fallback_args);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_COMMAND_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    p = r->prog_fallback;
    glUseProgram(p);
    bind_gtex(p, r);
    set_unshadowed_uniforms(r, p);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, r->ssbo_flist);
    glBindImageTexture(0, r->tex_out, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, r->ssbo_flist);
    glDispatchComputeIndirect(4);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
}

static void present(alvis_renderer *r, unsigned fb, int x, int y, int w, int h) {
    GLuint p = r->prog_present;
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    /* a surfaceless context has no default framebuffer: then the frame is only read back */
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return;
    glViewport(x, y, w, h);
    glUseProgram(p);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, r->tex_out);
    glUniform1i(U(p, "u_img"), 0);
    glUniform1i(U(p, "u_linear"), (r->desc.flags & ALVIS_FLAG_LINEAR_OUTPUT) != 0);
    glUniform4i(U(p, "u_viewport"), x, y, w, h);
    glBindVertexArray(r->empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

alvis_status alvis_renderer_render(alvis_renderer *r, unsigned int framebuffer, int x, int y,
                                   int w, int h, alvis_frame_stats *stats) {
    alvis_frame_stats s;
    memset(&s, 0, sizeof s);
    if (!r) return ALVIS_E_ARGUMENT;
    if (!r->has_scene) return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: no scene set");
    GLint maxdim = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxdim);
    if (w < 1 || h < 1 || w > maxdim || h > maxdim)
        return alvis_gles__fail(r, ALVIS_E_LIMIT, "gles: size %dx%d outside 1..%d", w, h, maxdim);
    /* the app's fixed-function state must not reach the passes (a scissor left on would clip
     * them, a colour mask would drop writes); render() leaves these at their defaults */
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glDisable(GL_RASTERIZER_DISCARD);
    glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    glDisable(GL_SAMPLE_COVERAGE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glStencilMask(0xFFu);
    alvis_status st = ensure_targets(r, w, h);
    if (st != ALVIS_OK) return st;
    int timing = stats != NULL;
    double t = timing ? (glFinish(), now_ms()) : 0.0, t_start = t;
    int skip = !(r->desc.flags & ALVIS_FLAG_NO_SKIP);
    if (skip && r->frame_valid && r->frame_full && r->frame_w == w && r->frame_h == h &&
        r->frame_camera_serial == r->camera_serial && r->frame_geometry_serial == r->geometry_serial &&
        r->frame_light_serial == r->light_serial) {
        /* nothing changed: the previous frame again, at the cost of the present pass */
        present(r, framebuffer, x, y, w, h);
        s.frame_reused = 1;
        s.refine_done = s.refine_steps = r->frame_refine_steps; /* converged */
        s.ms_filter = mark(timing, &t);
        s.ms_total = s.ms_filter;
        s.vpls = (uint32_t)r->vpl_total;
        memcpy(s.voxel_res, r->grid.res, sizeof s.voxel_res);
        if (stats) *stats = s;
        return alvis_gles__check("gles: render", r->err, sizeof r->err);
    }
    st = update_vpls(r, &s.vpls_reselected, &s.strata_skipped);
    if (st != ALVIS_OK) return st;
    s.vpls = (uint32_t)r->vpl_total;
    s.ms_light = mark(timing, &t);
    int vis = r->p.visibility == ALVIS_VISIBILITY_VOXEL;
    if (vis && (r->geometry_dirty || !skip)) {
        st = voxelize(r, skip, &s.triangles_voxelized);
        if (st != ALVIS_OK) return st;
        /* hook (occupancy levels): OR-reduce the new grid for the gather's march */
        st = alvis_gles_voxel_levels_build(&r->vlevels, &r->grid, r->ssbo_vox, r->err, sizeof r->err);
        if (st != ALVIS_OK) return st;
        r->vox_bytes += alvis_gles_voxel_levels_bytes(&r->vlevels);
        r->geometry_dirty = 0;
        r->classes_dirty = 1;
        s.voxelized = 1;
        r->march_work = 0.0;
    }
    s.ms_voxelize = mark(timing, &t);
    /* the G-buffer depends on camera and geometry, and at the lights' pixels on light content */
    int gbuf_keep = skip && r->gbuf_valid && r->gbuf_camera_serial == r->camera_serial &&
                    r->gbuf_geometry_serial == r->geometry_serial &&
                    r->gbuf_emitters <= ALVIS_GLES_MAX_EMITTERS;
    draw_gbuffer(r, w, h, gbuf_keep);
    s.gbuffer_reused = gbuf_keep;
    r->gbuf_valid = 1;
    r->gbuf_camera_serial = r->camera_serial;
    r->gbuf_geometry_serial = r->geometry_serial;
    s.ms_gbuffer = mark(timing, &t);
    int cache = 0, most = 1, per_pass = 1;
    int passes = gather_passes(r, &most, &per_pass); /* most: VPLs per subset */
    if (r->vis_cache) {
        /* the geometric-factor caches: every subset VPL per pixel, every merged VPL per F
         * sample (sizes follow the VPL counts and the image) */
        int merged = 0;
        for (uint32_t l = 0; l < r->light_count; l++) merged += r->lights[l].fvpl_count;
        if (r->kper != most || r->fper != merged) r->vis_valid = 0;
        r->kper = most;
        r->fper = merged > 0 ? merged : 1;
        ensure_cache_buffer(r, &r->ssbo_kcache, &r->kcache_cap,
                            (size_t)w * (size_t)h * r->light_count * (size_t)most);
        ensure_cache_buffer(r, &r->ssbo_fcache, &r->fcache_cap,
                            (size_t)((w + 1) / 2) * (size_t)((h + 1) / 2) * (size_t)r->fper);
    }
    int refine = 0, refine_done = 0, fcache = 0; /* K of this frame; steps the cache holds */
    if (r->vis_cache && passes <= 1 && r->power_ubo_ok) {
        int same = r->vis_valid && r->vis_camera_serial == r->camera_serial &&
                   r->vis_geometry_serial == r->geometry_serial && r->vis_vpl_hash == r->vpl_hash;
        refine = r->refine_steps < most ? r->refine_steps : most;
        if (refine < 2) refine = 0;
        /* A frame that marches writes the cache, so the frame after a change (a camera cut,
         * an object coming to rest) is already cached. Writing costs the marches of the VPLs
         * dark in this frame (the bits must hold every VPL for the next video frames) and
         * little else (measured: moving frames no slower): while things keep changing and
         * over 10% of the VPLs are dark, the frame marches only the lit ones and writes
         * nothing. */
        int steady = !r->frames_done || (r->last_camera_serial == r->camera_serial &&
                                         r->last_geometry_serial == r->geometry_serial &&
                                         r->last_vpl_hash == r->vpl_hash);
        cache = same ? 2 : (steady || r->vpl_dark * 10 <= r->vpl_total ? 1 : 0);
        if (refine) {
            /* progressive: a change restarts at step 0 (marched and written while moving, too);
             * each frame adds a step until the cache holds them all */
            if (!same) r->refine_have = 0;
            refine_done = r->refine_have < refine ? r->refine_have : refine;
            cache = refine_done < refine ? 3 : 2;
        }
        fcache = cache == 3 ? (refine_done ? 2 : 1) : cache;
        s.vis_cached = cache == 2;
    }
    r->last_camera_serial = r->camera_serial;
    r->last_geometry_serial = r->geometry_serial;
    r->last_vpl_hash = r->vpl_hash;
    r->frames_done++;
    /* The coarse classes only save fine-march steps (the same answers: they are only ever
     * conservative), and classifying costs about three frames' savings (llvmpipe: ~300 ms
     * against ~100 ms saved per full march of the demo at 640x360). So they are built for
     * the ALVIS_GLES_CLASSIFY_AFTER-th full march of this geometry (a refinement step counts
     * 1/K; the ones before march without them): a frame served by the visibility cache, a
     * single-frame render or geometry moving every frame never pays for them. */
    double work = !vis ? 0.0 : cache == 2 ? 0.0 : cache == 3 ? 1.0 / (double)refine : 1.0;
    double ms_setup = mark(timing, &t); /* the caches' buffers: counted with the gather */
    if (vis && r->p.coarse_visibility && (r->classes_dirty || !skip)) {
        if (!skip || (work > 0.0 && r->march_work + work >= ALVIS_GLES_CLASSIFY_AFTER - 1e-9)) {
            st = classify(r);
            if (st != ALVIS_OK) return st;
            r->classes_dirty = 0;
            s.classified = 1;
        } else if (work > 0.0) {
            s.classify_deferred = 1;
        }
    }
    r->march_work += work;
    s.coarse_unoccluded_fraction = r->unoccluded_fraction;
    s.ms_coarse = mark(timing, &t);
    draw_gather(r, w, h, cache, refine_done, refine);
    /* the factor cache written now is read by later frames' draws */
    if (cache == 1 || cache == 3) glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    if (cache == 0) r->vis_valid = 0; /* its bits were overwritten */
    if (cache == 3) r->refine_have = refine_done + 1;
    s.refine_steps = refine ? refine : 1;
    s.refine_done = refine ? (cache == 3 ? refine_done + 1 : refine) : 1;
    if (cache == 1 || cache == 3) {
        r->vis_valid = 1;
        r->vis_camera_serial = r->camera_serial;
        r->vis_geometry_serial = r->geometry_serial;
        r->vis_vpl_hash = r->vpl_hash;
    }
    s.ms_gather = mark(timing, &t) + ms_setup;
    if (r->p.ratio && r->p.filter && r->p.tile_w * r->p.tile_h > 1) {
        draw_unshadowed(r, w, h, fcache);
        if (fcache == 1) glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    }
    draw_filter(r, w, h);
    present(r, framebuffer, x, y, w, h);
    s.ms_filter = mark(timing, &t);
    s.ms_total = timing ? t - t_start : 0.0;
    memcpy(s.voxel_res, r->grid.res, sizeof s.voxel_res);
    st = alvis_gles__check("gles: render", r->err, sizeof r->err);
    if (st != ALVIS_OK) return st;
    r->frame_valid = 1;
    r->frame_full = s.refine_done == s.refine_steps;
    r->frame_refine_steps = s.refine_steps;
    r->frame_w = w;
    r->frame_h = h;
    r->frame_camera_serial = r->camera_serial;
    r->frame_geometry_serial = r->geometry_serial;
    r->frame_light_serial = r->light_serial;
    if (stats) *stats = s;
    return ALVIS_OK;
}

alvis_status alvis_renderer_read_linear(alvis_renderer *r, float *rgb_dest) {
    if (!r || !rgb_dest) return ALVIS_E_ARGUMENT;
    if (!r->frame_valid) return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: nothing rendered yet");
    int w = r->target_w, h = r->target_h;
    float *rgba = malloc((size_t)w * (size_t)h * 16);
    if (!rgba) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_out);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, rgba);
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
        for (int c = 0; c < 3; c++) {
            rgb_dest[i * 3 + (size_t)c] = rgba[i * 4 + (size_t)c];
        }
    free(rgba);
    return alvis_gles__check("gles: read_linear", r->err, sizeof r->err);
}

alvis_status alvis_gles__read_voxels(alvis_renderer *r, uint32_t *dest, size_t cap,
                                     alvis_voxel_grid *grid) {
    if (!r->ssbo_vox) return ALVIS_E_ARGUMENT;
    if (cap < r->grid.word_count) return ALVIS_E_CAPACITY;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ssbo_vox);
    const void *m = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0,
                                     (GLsizeiptr)(r->grid.word_count * 4), GL_MAP_READ_BIT);
    if (!m) return ALVIS_E_GL;
    memcpy(dest, m, r->grid.word_count * 4);
    glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
    if (grid) {
        *grid = r->grid;
        grid->words = dest;
        grid->word_capacity = cap;
    }
    return ALVIS_OK;
}
