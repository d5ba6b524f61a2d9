/* alvis gles: the multiresolution gather (after Nichols, Shopf and Wyman 2009), the port of
 * core/multires.c (the specification: doc/design-notes.md "Multiresolution gather"). With
 * desc.multires = L > 0 a frame (planner: always a marching one) runs, after the G-buffer:
 *   pyramid   multires_pyramid_fs  each level's representative points and flatness
 *   level     multires_level_fs    each pixel's level (and the stats' pixels per level)
 *   need      multires_need_fs     the pixels and texels the composite reads
 *   gather    gather_fs, unshadowed_fs (ALVIS_VARIANT_MRES): the pixels the need marks into
 *             today's targets, the levels' texels into the atlas
 *   composite filter_fs (ALVIS_VARIANT_MRES): a level-L pixel from the level's sliding box
 * Levels 1..L share one atlas per quantity: ceil(W / 2) texels wide, level l's
 * ceil(W / 2^l) x ceil(H / 2^l) texels from row off[l] (off[1] = 0). */
#include <string.h>

#include <GLES3/gl31.h>

#include "gl_util.h"
#include "renderer_internal.h"

/* texture units of the multires inputs (the passes use 0..5) */
#define MR_UNIT_NEED 6
#define MR_UNIT_POS 7
#define MR_UNIT_NRM 8
#define MR_UNIT_LVL 9
#define MR_UNIT_E 10
#define MR_UNIT_U 11
#define MR_UNIT_F 12
/* alvis_gles__multires_bind's level of the compact gather of the listed level-0 pixels */
#define MR_COMPACT -2

static int lsize(int n, int L) { return (n + (1 << L) - 1) >> L; }

static GLuint new_fbo(void) {
    GLuint fbo;
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    return fbo;
}

void alvis_gles__multires_free(alvis_renderer *r) {
    alvis_gles_multires *m = &r->mr;
    GLuint tex[] = {m->tex_pos, m->tex_nrm, m->tex_need, m->tex_e,  m->tex_u,
                    m->tex_f,   m->tex_lvl, m->tex_need0, m->tex_ce, m->tex_cu};
    GLuint fbo[] = {m->fbo_pyr, m->fbo_lvl, m->fbo_need0, m->fbo_need, m->fbo_e, m->fbo_f,
                    m->fbo_c, m->fbo_scatter};
    glDeleteTextures((GLsizei)(sizeof tex / sizeof tex[0]), tex);
    glDeleteFramebuffers((GLsizei)(sizeof fbo / sizeof fbo[0]), fbo);
    glDeleteBuffers(1, &m->ssbo_count);
    glDeleteBuffers(1, &m->ssbo_list);
    memset(m, 0, sizeof *m);
}

/* The targets of a w x h image with r->p.multires levels. */
static void targets_ensure(alvis_renderer *r, int w, int h) {
    alvis_gles_multires *m = &r->mr;
    GLenum fmt = (GLenum)r->mem.item[ALVIS_MEMORY_GATHER].format;
    if (m->w == w && m->h == h && m->levels == r->p.multires && m->format == fmt) return;
    alvis_gles__multires_free(r);
    m->w = w;
    m->h = h;
    m->levels = r->p.multires;
    m->format = fmt;
    m->aw = lsize(w, 1);
    m->ah = 0;
    for (int L = 1; L <= m->levels; L++) {
        m->off[L] = m->ah;
        m->ah += lsize(h, L);
    }
    m->fbo_pyr = new_fbo();
    m->tex_pos = alvis_gles__attach_tex(GL_RGBA32F, m->aw, m->ah, GL_COLOR_ATTACHMENT0);
    m->tex_nrm = alvis_gles__attach_tex(GL_RGBA32F, m->aw, m->ah, GL_COLOR_ATTACHMENT1);
    m->fbo_need = new_fbo();
    m->tex_need = alvis_gles__attach_tex(GL_R8UI, m->aw, m->ah, GL_COLOR_ATTACHMENT0);
    m->fbo_e = new_fbo();
    m->tex_e = alvis_gles__attach_tex(fmt, m->aw, m->ah, GL_COLOR_ATTACHMENT0);
    m->tex_u = alvis_gles__attach_tex(fmt, m->aw, m->ah, GL_COLOR_ATTACHMENT1);
    m->fbo_f = new_fbo();
    m->tex_f = alvis_gles__attach_tex(fmt, m->aw, m->ah, GL_COLOR_ATTACHMENT0);
    m->fbo_lvl = new_fbo();
    m->tex_lvl = alvis_gles__attach_tex(GL_R8UI, w, h, GL_COLOR_ATTACHMENT0);
    m->list = r->fragment_ssbo;
    m->fbo_need0 = new_fbo();
    m->tex_need0 = alvis_gles__attach_tex(m->list ? GL_R32UI : GL_R8UI, w, h, GL_COLOR_ATTACHMENT0);
    if (m->list) {
        m->fbo_c = new_fbo();
        m->tex_ce = alvis_gles__attach_tex(fmt, w, h, GL_COLOR_ATTACHMENT0);
        m->tex_cu = alvis_gles__attach_tex(fmt, w, h, GL_COLOR_ATTACHMENT1);
        m->fbo_scatter = new_fbo(); /* (the gather's targets: attached at each scatter) */
        glGenBuffers(1, &m->ssbo_list);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, m->ssbo_list);
        glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)(4 + 4 * (size_t)w * (size_t)h), NULL, GL_DYNAMIC_COPY);
    }
    /* every fbo draws to its attachments */
    static const GLenum att[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    GLuint two[4] = {m->fbo_pyr, m->fbo_e, m->fbo_c, m->fbo_scatter};
    GLuint one[4] = {m->fbo_need, m->fbo_f, m->fbo_lvl, m->fbo_need0};
    for (int i = 0; i < 4; i++) {
        if (!two[i]) continue;
        glBindFramebuffer(GL_FRAMEBUFFER, two[i]);
        glDrawBuffers(2, att);
    }
    for (int i = 0; i < 4; i++) {
        glBindFramebuffer(GL_FRAMEBUFFER, one[i]);
        glDrawBuffers(1, att);
    }
    if (r->fragment_ssbo) {
        glGenBuffers(1, &m->ssbo_count);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, m->ssbo_count);
        glBufferData(GL_SHADER_STORAGE_BUFFER, sizeof m->counts, NULL, GL_DYNAMIC_READ);
    }
    /* (the memory plan's ALVIS_MEMORY_MULTIRES: the same formula) */
    m->bytes = (uint64_t)m->aw * (uint64_t)m->ah * (16 + 16 + 1 + 3 * (fmt == GL_RGBA16F ? 8 : 16)) +
               (uint64_t)w * (uint64_t)h * (m->list ? 5 + 4 + 2 * (fmt == GL_RGBA16F ? 8 : 16) : 2) +
               (m->list ? 4 : 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

static void bind_tex(const alvis_gles_program *p, GLint loc, int unit, GLuint tex) {
    if (loc < 0) return;
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(GL_TEXTURE_2D, tex);
    glUniform1i(loc, unit);
    (void)p;
}

/* The multires inputs of program p (any of the passes'): level 0, the pixels (the need is
 * tex_need0); L >= 1, level L's atlas rows; -1, the composite (every level: the atlas's need);
 * MR_COMPACT the compact gather of the listed pixels, and the scatter. */
void alvis_gles__multires_bind(const alvis_renderer *r, const alvis_gles_program *p, int level) {
    const alvis_gles_multires *m = &r->mr;
    if (r->p.multires <= 0) return;
    bind_tex(p, ALVIS_UNI(p, u_mres_need), MR_UNIT_NEED,
             level != 0 && level != MR_COMPACT ? m->tex_need : m->tex_need0);
    bind_tex(p, ALVIS_UNI(p, u_mres_pos), MR_UNIT_POS, m->tex_pos);
    bind_tex(p, ALVIS_UNI(p, u_mres_nrm), MR_UNIT_NRM, m->tex_nrm);
    bind_tex(p, ALVIS_UNI(p, u_mres_lvl), MR_UNIT_LVL, m->tex_lvl);
    bind_tex(p, ALVIS_UNI(p, u_mres_e), MR_UNIT_E, level == MR_COMPACT ? m->tex_ce : m->tex_e);
    bind_tex(p, ALVIS_UNI(p, u_mres_u), MR_UNIT_U, level == MR_COMPACT ? m->tex_cu : m->tex_u);
    bind_tex(p, ALVIS_UNI(p, u_mres_f), MR_UNIT_F, m->tex_f);
    glUniform1i(ALVIS_UNI(p, u_mres_level), level == MR_COMPACT ? -1 : level > 0 ? level : 0);
    glUniform1i(ALVIS_UNI(p, u_mres_cw), m->w);
    if (m->ssbo_list) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, m->ssbo_list);
    glUniform1i(ALVIS_UNI(p, u_mres_y0), level > 0 ? m->off[level] : 0);
    glUniform1i(ALVIS_UNI(p, u_mres_levels), m->levels);
    glUniform1iv(ALVIS_UNI(p, u_mres_off), ALVIS_MULTIRES_LEVELS_MAX + 1, m->off);
    glUniform1i(ALVIS_UNI(p, u_mres_debug), r->p.multires_debug);
}

static void mres_draw(const alvis_renderer *r, GLuint fbo, int level, int w, int h) {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    if (level > 0)
        glViewport(0, r->mr.off[level], lsize(w, level), lsize(h, level));
    else
        glViewport(0, 0, w, h);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

/* Stage 0 and the levels: the pyramid, each pixel's level, and what the composite reads. */
void alvis_gles__multires_prepare(alvis_renderer *r, int w, int h) {
    targets_ensure(r, w, h);
    alvis_gles_multires *m = &r->mr;
    glBindVertexArray(r->empty_vao);
    const alvis_gles_program *p = &r->prog[ALVIS_GLES_P_MRES_PYR];
    glUseProgram(p->id);
    alvis_gles__bind_gbuffer(p, r);
    for (int L = 1; L <= m->levels; L++) {
        alvis_gles__multires_bind(r, p, L);
        mres_draw(r, m->fbo_pyr, L, w, h);
    }
    p = &r->prog[ALVIS_GLES_P_MRES_LEVEL];
    glUseProgram(p->id);
    alvis_gles__bind_gbuffer(p, r);
    alvis_gles__multires_bind(r, p, 0);
    if (m->ssbo_count) {
        memset(m->counts, 0, sizeof m->counts);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, m->ssbo_count);
        glBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, sizeof m->counts, m->counts);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, m->ssbo_count);
    }
    mres_draw(r, m->fbo_lvl, 0, w, h);
    p = &r->prog[ALVIS_GLES_P_MRES_NEED];
    glUseProgram(p->id);
    glUniform1i(ALVIS_UNI(p, u_tile_w), r->p.tile_w);
    glUniform1i(ALVIS_UNI(p, u_tile_h), r->p.tile_h);
    glUniform1i(ALVIS_UNI(p, u_filter), r->p.filter && r->p.tile_w * r->p.tile_h > 1);
    glUniform1i(ALVIS_UNI(p, u_mres_ratio), r->p.ratio);
    if (m->ssbo_list) {
        static const GLuint zero = 0;
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, m->ssbo_list);
        glBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, sizeof zero, &zero);
    }
    for (int L = 0; L <= m->levels; L++) {
        alvis_gles__multires_bind(r, p, L);
        mres_draw(r, L ? m->fbo_need : m->fbo_need0, L, w, h);
    }
    if (m->ssbo_list) glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

/* The level-0 pixels the need pass listed, gathered into the compact targets (each SIMD lane a
 * pixel that gathers: masking them in place ran the whole gather for every 4 x 4 block an edge
 * touches), then scattered to the gather's targets (zero where not gathered). */
static void gather_listed(alvis_renderer *r, int w, int h, const alvis_gles_plan *plan,
                          const alvis_gles_program *p) {
    alvis_gles_multires *m = &r->mr;
    glBindFramebuffer(GL_FRAMEBUFFER, m->fbo_c);
    glViewport(0, 0, w, h);
    alvis_gles__gather_run(r, p, w, plan, 0, MR_COMPACT);
    glDisable(GL_BLEND);
    glBindFramebuffer(GL_FRAMEBUFFER, m->fbo_scatter);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->tg.tex_e, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, r->tg.tex_u, 0);
    glViewport(0, 0, w, h);
    p = &r->prog[ALVIS_GLES_P_MRES_SCATTER];
    glUseProgram(p->id);
    alvis_gles__multires_bind(r, p, MR_COMPACT);
    glBindVertexArray(r->empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

/* The gather (S, U): the pixels the need marks (listed, or today's pass masked by the need),
 * then the levels' texels into the atlas. */
void alvis_gles__multires_gather(alvis_renderer *r, int w, int h, const alvis_gles_plan *plan) {
    int vis_on = r->p.visibility == ALVIS_VISIBILITY_VOXEL && r->vox.ssbo;
    const alvis_gles_program *p = &r->prog[vis_on ? ALVIS_GLES_P_GATHER : ALVIS_GLES_P_GATHER_UNSHADOWED];
    if (r->mr.ssbo_list) gather_listed(r, w, h, plan, p);
    else alvis_gles__gather_draw(r, w, h, plan);
    for (int L = 1; L <= r->mr.levels; L++) {
        glBindFramebuffer(GL_FRAMEBUFFER, r->mr.fbo_e);
        glViewport(0, r->mr.off[L], lsize(w, L), lsize(h, L));
        alvis_gles__gather_run(r, p, w, plan, 0, L);
        glDisable(GL_BLEND);
    }
}

/* F of the ratio estimator at the levels' texels the composite reads (after today's samples). */
void alvis_gles__multires_f(alvis_renderer *r, int w, int h) {
    const alvis_gles_program *p = &r->prog[ALVIS_GLES_P_UNSH];
    glUseProgram(p->id);
    alvis_gles__bind_gbuffer(p, r);
    alvis_gles__bind_vpls(r, p);
    glUniform1i(ALVIS_UNI(p, u_fcache), 0);
    glUniform1i(ALVIS_UNI(p, u_fper), r->ga.fper);
    glBindVertexArray(r->empty_vao);
    for (int L = 1; L <= r->mr.levels; L++) {
        alvis_gles__multires_bind(r, p, L);
        glBindFramebuffer(GL_FRAMEBUFFER, r->mr.fbo_f);
        glViewport(0, r->mr.off[L], lsize(w, L), lsize(h, L));
        for (int c = 0; c < r->vpl.f_chunks; c++) {
            if (c > 0) {
                alvis_gles__bind_f_chunk(r, p, c);
                glEnable(GL_BLEND);
                glBlendFuncSeparate(GL_ONE, GL_ONE, GL_ZERO, GL_ONE);
            } else if (r->vpl.f_chunks > 1) {
                alvis_gles__bind_f_chunk(r, p, 0);
            }
            glDrawArrays(GL_TRIANGLES, 0, 3);
        }
        glDisable(GL_BLEND);
    }
}

/* The surface pixels per level of the last frame (waits for its level pass). */
void alvis_gles__multires_counts(alvis_renderer *r, uint32_t *dest, int n) {
    memset(dest, 0, (size_t)n * sizeof *dest);
    if (!r->mr.ssbo_count) return;
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->mr.ssbo_count);
    const GLuint *c = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0, sizeof r->mr.counts, GL_MAP_READ_BIT);
    if (!c) return;
    for (int i = 0; i < n && i <= ALVIS_MULTIRES_LEVELS_MAX; i++) dest[i] = c[i];
    glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
}
