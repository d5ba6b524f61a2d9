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
    glUniform1i(ALVIS_UNI(p, u_linear), (r->desc.flags & ALVIS_FLAG_LINEAR_OUTPUT) != 0);
    glUniform4i(ALVIS_UNI(p, u_viewport), x, y, w, h);
    glBindVertexArray(r->empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

alvis_status alvis_renderer_read_linear(alvis_renderer *r, float *rgb_dest) {
    if (!r || !rgb_dest) return ALVIS_E_ARGUMENT;
    if (!r->st.frame_valid) return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: nothing rendered yet");
    int w = r->tg.w, h = r->tg.h;
    float *rgba = malloc((size_t)w * (size_t)h * 16);
    if (!rgba) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_out);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, rgba);
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
        for (int c = 0; c < 3; c++) {
            rgb_dest[i * 3 + (size_t)c] = rgba[i * 4 + (size_t)c];
        }
    free(rgba);
    return alvis_gles__check("gles: read_linear", r->err, sizeof r->err);
}
