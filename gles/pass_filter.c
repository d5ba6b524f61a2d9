/* alvis gles: F of the ratio estimator (unshadowed_fs at the even pixels; the fallback compute
 * pass over the listed pixels) and the geometry-aware filter and composite (filter_fs). */
#include <string.h>

#include <GLES3/gl31.h>

#include "renderer_internal.h"

/* F samples at the even pixels, for the filter's ratio estimator */
void alvis_gles__filter_f(alvis_renderer *r, int w, int h, alvis_gles_cache_mode cache) {
    const alvis_gles_program *p =
        &r->prog[cache == ALVIS_GLES_CACHE_CACHED ? ALVIS_GLES_P_UNSH_CACHED : ALVIS_GLES_P_UNSH];
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_f);
    glViewport(0, 0, (w + 1) / 2, (h + 1) / 2);
    glUseProgram(p->id);
    alvis_gles__bind_gbuffer(p, r);
    alvis_gles__multires_bind(r, p, 0); /* (multires: the samples of the pixels gathered) */
    alvis_gles__bind_vpls(r, p);
    glUniform1i(ALVIS_UNI(p, u_fcache), (int)cache);
    glUniform1i(ALVIS_UNI(p, u_fper), r->ga.fper);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, r->ga.fcache ? r->ga.fcache : r->vpl.ssbo);
    glBindVertexArray(r->empty_vao);
    for (int c = 0; c < r->vpl.f_chunks; c++) {
        if (c > 0) {
            /* later chunks add their F; alpha (the lit-sample mark) stays. A chunk writing the
             * cache may share a word (two halves) with the chunk before. */
            if (cache == ALVIS_GLES_CACHE_MARCH_WRITE) glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
            alvis_gles__bind_f_chunk(r, p, c);
            glEnable(GL_BLEND);
            glBlendFuncSeparate(GL_ONE, GL_ONE, GL_ZERO, GL_ONE);
        }
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    glDisable(GL_BLEND);
}

/* The filter's inputs: the G-buffer, S, U, F samples, the window's parameters, and where it
 * evaluates F itself (evaluate) the VPLs. */
static void filter_bind(alvis_renderer *r, const alvis_gles_program *p, int w, int h, int evaluate) {
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_out);
    glViewport(0, 0, w, h);
    glUseProgram(p->id);
    alvis_gles__bind_gbuffer(p, r);
    alvis_gles__multires_bind(r, p, -1); /* (multires: the levels' composite) */
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, r->tg.tex_e);
    glUniform1i(ALVIS_UNI(p, u_e), 3);
    glActiveTexture(GL_TEXTURE4);
    glBindTexture(GL_TEXTURE_2D, r->tg.tex_u);
    glUniform1i(ALVIS_UNI(p, u_u), 4);
    glActiveTexture(GL_TEXTURE5);
    glBindTexture(GL_TEXTURE_2D, r->tg.tex_f);
    glUniform1i(ALVIS_UNI(p, u_f), 5);
    if (evaluate) alvis_gles__bind_vpls(r, p); /* the filter evaluates F itself */
    glUniform1i(ALVIS_UNI(p, u_filter), r->p.filter);
    /* F's interpolation test (core/render_cpu.c alvis__ratio_f) */
    glUniform2f(ALVIS_UNI(p, u_f_interp),
                r->p.f_interp_strict ? ALVIS_F_INTERP_STRICT_MIN_WEIGHT : ALVIS_F_INTERP_MIN_WEIGHT,
                r->p.f_interp_strict ? ALVIS_F_INTERP_STRICT_MAX_SPREAD : ALVIS_F_INTERP_MAX_SPREAD);
    glUniform1i(ALVIS_UNI(p, u_tile_w), r->p.tile_w);
    glUniform1i(ALVIS_UNI(p, u_tile_h), r->p.tile_h);
    glUniform1f(ALVIS_UNI(p, u_plane_tol), r->p.filter_plane_tol);
    glUniform1f(ALVIS_UNI(p, u_normal_min), r->p.filter_normal_min);
    glBindVertexArray(r->empty_vao);
}

/* The filter and composite. With the ratio estimator and fragment storage buffers, the pixels
 * whose F cannot be interpolated are listed by the filter, and a compute pass evaluates F and
 * writes their output; without, the filter evaluates F there itself. The list is bounded
 * (memplan.c): when a pixel found it full, the plain filter draws the image again (an
 * indirect draw the filter's overflow set to 3 vertices, else 0: no readback). */
void alvis_gles__filter_draw(alvis_renderer *r, int w, int h, uint32_t *listed) {
    int ratio = r->p.ratio && r->p.filter && r->p.tile_w * r->p.tile_h > 1;
    /* the filter's own F loop runs all merged VPLs in one invocation: one chunk only */
    int list = ratio && r->tg.ssbo_flist && (!(r->desc.flags & ALVIS_FLAG_F_IN_FILTER) || r->vpl.f_chunks > 1);
    const alvis_gles_program *p = &r->prog[!ratio ? ALVIS_GLES_P_FILTER_PLAIN : list ? ALVIS_GLES_P_FILTER_LIST : ALVIS_GLES_P_FILTER];
    filter_bind(r, p, w, h, ratio && !list);
    if (list) {
        static const GLuint zero = 0, none[4] = {0, 1, 0, 0}; /* count, instances, first */
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, r->tg.ssbo_flist);
        glBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, sizeof zero, &zero);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, r->tg.flist_over);
        glBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, sizeof none, none);
    }
    glDrawArrays(GL_TRIANGLES, 0, 3);
    if (!list) return;
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glUseProgram(r->prog[ALVIS_GLES_P_FALLBACK_ARGS].id);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_COMMAND_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    p = &r->prog[ALVIS_GLES_P_FALLBACK];
    glUseProgram(p->id);
    alvis_gles__bind_gbuffer(p, r);
    alvis_gles__bind_vpls(r, p);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, r->tg.ssbo_flist);
    glBindImageTexture(0, r->tg.tex_out, 0, GL_FALSE, 0, GL_WRITE_ONLY,
                       (GLenum)r->mem.item[ALVIS_MEMORY_OUTPUT].format);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, r->tg.ssbo_flist);
    /* F chunk by chunk: the partial sums wait in the list's second half, the last chunk
     * composites */
    glUniform1i(ALVIS_UNI(p, u_chunks), r->vpl.f_chunks);
    glUniform1i(ALVIS_UNI(p, u_acc), w * h);
    for (int c = 0; c < r->vpl.f_chunks; c++) {
        if (c > 0) {
            alvis_gles__bind_f_chunk(r, p, c);
            glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        }
        glUniform1i(ALVIS_UNI(p, u_chunk), c);
        glDispatchComputeIndirect(4);
    }
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
    if (r->vpl.f_chunks == 1 && r->prog[ALVIS_GLES_P_FILTER].id) {
        /* the list overflowed: the whole image again, F evaluated in the filter (one chunk:
         * with more the list holds every pixel and cannot overflow) */
        filter_bind(r, &r->prog[ALVIS_GLES_P_FILTER], w, h, 1);
        glBindBuffer(GL_DRAW_INDIRECT_BUFFER, r->tg.flist_over);
        glDrawArraysIndirect(GL_TRIANGLES, 0);
        glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    }
    if (listed) { /* the list's count (waits for the filter: profiling only) */
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->tg.ssbo_flist);
        const uint32_t *m = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0, 4, GL_MAP_READ_BIT);
        if (m) *listed = m[0];
        glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
    }
}
