/* alvis gles: the render targets of one size (G-buffer, gather outputs S and U, the
 * visibility-cache bits, F samples, the output, the F list): created, resized and deleted here. */
#include <string.h>

#include <GLES3/gl31.h>

#include "gl_util.h"
#include "renderer_internal.h"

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
    r->tg.ssbo_flist = 0;
    r->tg.flist_bytes = 0;
    glDeleteRenderbuffers(1, &r->tg.rb_depth);
    r->tg.fbo_g = r->tg.fbo_e = r->tg.fbo_out = r->tg.tex_e = r->tg.tex_u = r->tg.tex_out = r->tg.rb_depth = 0;
    memset(r->tg.tex_g, 0, sizeof r->tg.tex_g);
    r->tg.w = r->tg.h = 0;
}

alvis_status alvis_gles__targets_ensure(alvis_renderer *r, int w, int h, int *created) {
    *created = 0;
    if (r->tg.w == w && r->tg.h == h && r->tg.fbo_g) return ALVIS_OK;
    *created = 1; /* nothing drawn into them yet: no G-buffer, no visibility cache */
    alvis_gles__free_targets(r);
    glGenFramebuffers(1, &r->tg.fbo_g);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_g);
    for (int i = 0; i < 3; i++)
        r->tg.tex_g[i] = alvis_gles__attach_tex(GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT0 + (GLenum)i);
    glGenRenderbuffers(1, &r->tg.rb_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, r->tg.rb_depth);
    /* stencil: which emissive mesh won each pixel, so a new light frame redraws only those */
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, r->tg.rb_depth);
    const GLenum bufs[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, bufs);
    GLenum s1 = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glGenFramebuffers(1, &r->tg.fbo_e);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_e);
    r->tg.tex_e = alvis_gles__attach_tex(GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT0);
    r->tg.tex_u = alvis_gles__attach_tex(GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT1);
    r->tg.tex_vis[0] = alvis_gles__attach_tex(GL_RGBA32UI, w, h, GL_COLOR_ATTACHMENT2);
    glDrawBuffers(3, bufs);
    GLenum s2 = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (r->ga.refine_steps || ALVIS_GLES_INCREMENTAL(r)) {
        /* refinement (and the incremental re-march) reads the bits of one and writes them
         * with the new step's to the other */
        glGenTextures(1, &r->tg.tex_vis[1]);
        glBindTexture(GL_TEXTURE_2D, r->tg.tex_vis[1]);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32UI, w, h);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    r->tg.vis_cur = 0;
    /* the same targets without the cache texture, for frames that read it */
    glGenFramebuffers(1, &r->tg.fbo_e_read);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_e_read);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->tg.tex_e, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, r->tg.tex_u, 0);
    glDrawBuffers(2, bufs);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) s2 = 0;
    glGenFramebuffers(1, &r->tg.fbo_f);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_f);
    r->tg.tex_f = alvis_gles__attach_tex(GL_RGBA32F, (w + 1) / 2, (h + 1) / 2, GL_COLOR_ATTACHMENT0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) s2 = 0;
    glGenFramebuffers(1, &r->tg.fbo_out);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_out);
    r->tg.tex_out = alvis_gles__attach_tex(GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT0);
    GLenum s3 = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (r->prog[ALVIS_GLES_P_FILTER_LIST].id) {
        /* 16 bytes for the count and the dispatch size, then 16 a pixel (room for all), then
         * 16 a pixel for F's partial sums over the merged-VPL chunks */
        r->tg.flist_bytes = 16 + 32 * (uint64_t)w * (uint64_t)h;
        glGenBuffers(1, &r->tg.ssbo_flist);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->tg.ssbo_flist);
        glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)r->tg.flist_bytes, NULL, GL_DYNAMIC_COPY);
    }
    r->tg.w = w;
    r->tg.h = h;
    if (s1 != GL_FRAMEBUFFER_COMPLETE || s2 != GL_FRAMEBUFFER_COMPLETE ||
        s3 != GL_FRAMEBUFFER_COMPLETE) {
        r->tg.w = r->tg.h = 0;
        return alvis_gles__fail(r, ALVIS_E_UNSUPPORTED,
                                "gles: float render targets (RGBA32F) are not supported");
    }
    return alvis_gles__check("gles: render targets", r->err, sizeof r->err);
}

void alvis_gles__bind_gbuffer(const alvis_gles_program *p, const alvis_renderer *r) {
    const GLint loc[3] = {ALVIS_UNI(p, g_pos), ALVIS_UNI(p, g_nrm), ALVIS_UNI(p, g_col)};
    for (int i = 0; i < 3; i++) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)i);
        glBindTexture(GL_TEXTURE_2D, r->tg.tex_g[i]);
        glUniform1i(loc[i], i);
    }
}
