/* alvis gles: present into the app's framebuffer (sRGB or linear) and the linear readback. */
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "gl_util.h"
#include "renderer_internal.h"

void alvis_gles__present(alvis_renderer *r, unsigned fb, int x, int y, int w, int h) {
    const alvis_gles_program *p = &r->prog[ALVIS_GLES_P_PRESENT];
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    /* a surfaceless context has no default framebuffer: then the frame is only read back */
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return;
    glViewport(x, y, w, h);
    glUseProgram(p->id);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, r->tg.tex_out);
    glUniform1i(ALVIS_UNI(p, u_img), 0);
    /* API hook: an sRGB target encodes itself (gles/api.c check_target) */
    glUniform1i(ALVIS_UNI(p, u_linear), (r->desc.flags & ALVIS_FLAG_LINEAR_OUTPUT) != 0 ||
                                            r->guard.target_srgb);
    glUniform4i(ALVIS_UNI(p, u_viewport), x, y, w, h);
    glBindVertexArray(r->empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

/* API hook: the public alvis_renderer_read_linear (gles/api.c) checks the capacity */
alvis_status alvis_gles__read_linear(alvis_renderer *r, float *rgb_dest) {
    if (!r || !rgb_dest) return ALVIS_E_ARGUMENT;
    if (!r->st.frame_valid) return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: nothing rendered yet");
    int w = r->tg.w, h = r->tg.h;
    /* in strips of rows (RGBA floats: what GLES reads from a float target), not the whole
     * image: at 1080p a whole RGBA copy was 33 MB of the process's peak (issue 18) */
    int rows = (int)(((size_t)1 << 21) / ((size_t)w * 16));
    if (rows < 1) rows = 1;
    if (rows > h) rows = h;
    float *rgba = malloc((size_t)w * (size_t)rows * 16);
    if (!rgba) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_out);
    for (int y0 = 0; y0 < h; y0 += rows) {
        int n = h - y0 < rows ? h - y0 : rows;
        glReadPixels(0, y0, w, n, GL_RGBA, GL_FLOAT, rgba);
        float *dst = rgb_dest + (size_t)y0 * (size_t)w * 3;
        for (size_t i = 0; i < (size_t)w * (size_t)n; i++)
            for (int c = 0; c < 3; c++) dst[i * 3 + (size_t)c] = rgba[i * 4 + (size_t)c];
    }
    free(rgba);
    return alvis_gles__check("gles: read_linear", r->err, sizeof r->err);
}
