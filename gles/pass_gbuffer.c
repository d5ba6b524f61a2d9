/* alvis gles: the G-buffer pass (raster; a light-only redraw confined by the stencil). */
#include <string.h>

#include <GLES3/gl31.h>
#include <cglm/cglm.h>

#include "renderer_internal.h"

static void camera_matrices(const alvis_renderer *r, int w, int h, mat4 viewproj, vec3 eye) {
    mat4 view, proj;
    mat4 world;
    memcpy(world, r->camera.world, sizeof world);
    glm_mat4_inv(world, view);
    float ext = glm_vec3_distance((float *)r->sc.bounds_min, (float *)r->sc.bounds_max);
    if (!(ext > 0.0f)) ext = 1.0f;
    vec3 cam = {r->camera.world[12], r->camera.world[13], r->camera.world[14]};
    vec3 center;
    glm_vec3_center((float *)r->sc.bounds_min, (float *)r->sc.bounds_max, center);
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
int alvis_gles__gbuffer_draw(alvis_renderer *r, int w, int h, int lights_only) {
    mat4 vp;
    vec3 eye;
    camera_matrices(r, w, h, vp, eye);
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_g);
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
    const alvis_gles_program *p = &r->prog[ALVIS_GLES_P_GBUFFER];
    glUseProgram(p->id);
    glUniformMatrix4fv(ALVIS_UNI(p, u_viewproj), 1, GL_FALSE, (const float *)vp);
    glUniform3fv(ALVIS_UNI(p, u_cam), 1, eye);
    glUniform1i(ALVIS_UNI(p, u_tex), 0);
    glUniform1i(ALVIS_UNI(p, u_l_tex), 1);
    glBindVertexArray(r->sc.vao);
    for (uint32_t m = 0; m < r->sc.mesh_count; m++) {
        const alvis_gles_mesh *gm = &r->sc.meshes[m];
        if (!gm->triangle_count) continue;
        const alvis_material *mat = gm->material >= 0 && (uint32_t)gm->material < r->sc.material_count
                                        ? &r->sc.materials[gm->material]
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
        glUniformMatrix4fv(ALVIS_UNI(p, u_model), 1, GL_FALSE, gm->transform);
        glUniformMatrix3fv(ALVIS_UNI(p, u_nmodel), 1, GL_FALSE, (const float *)nm);
        float base[3] = {0.8f, 0.8f, 0.8f};
        int img = -1;
        if (mat) {
            memcpy(base, mat->base_color, sizeof base);
            img = mat->base_color_image;
        }
        glUniform3fv(ALVIS_UNI(p, u_base), 1, base);
        int has_tex = img >= 0 && (uint32_t)img < r->sc.image_count && r->sc.image_tex[img];
        glUniform1i(ALVIS_UNI(p, u_has_tex), has_tex);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, has_tex ? r->sc.image_tex[img] : 0);
        glUniform1i(ALVIS_UNI(p, u_emissive), emissive);
        if (gm->light >= 0) {
            const alvis_gles_light *gl = &r->sc.lights[gm->light];
            const alvis_light *l = &gl->light;
            glUniform3fv(ALVIS_UNI(p, u_l_origin), 1, l->origin);
            glUniform3fv(ALVIS_UNI(p, u_l_dual_s), 1, gl->dual_s);
            glUniform3fv(ALVIS_UNI(p, u_l_dual_t), 1, gl->dual_t);
            glUniform3fv(ALVIS_UNI(p, u_l_normal), 1, l->normal);
            glUniform3fv(ALVIS_UNI(p, u_l_radiance), 1, l->radiance);
            glUniform2fv(ALVIS_UNI(p, u_l_uv0), 1, l->uv_origin);
            glUniform2fv(ALVIS_UNI(p, u_l_uvs), 1, l->uv_s);
            glUniform2fv(ALVIS_UNI(p, u_l_uvt), 1, l->uv_t);
            glUniform1i(ALVIS_UNI(p, u_l_two_sided), l->two_sided);
            GLuint lt = gl->app_tex ? gl->app_tex : gl->tex;
            glUniform1i(ALVIS_UNI(p, u_l_has_tex), lt != 0);
            glUniform1i(ALVIS_UNI(p, u_l_srgb), gl->app_tex ? gl->app_srgb : 0);
            glActiveTexture(GL_TEXTURE1);
            glBindTexture(GL_TEXTURE_2D, lt);
        } else if (emissive) {
            /* an emissive mesh that is not a light (should not happen after finalize) */
            float zero3[3] = {0, 0, 0};
            glUniform3fv(ALVIS_UNI(p, u_l_radiance), 1, zero3);
            glUniform1i(ALVIS_UNI(p, u_l_has_tex), 0);
            glUniform1i(ALVIS_UNI(p, u_l_two_sided), 1);
        }
        glDrawElements(GL_TRIANGLES, (GLsizei)(gm->triangle_count * 3), GL_UNSIGNED_INT,
                       (const void *)(uintptr_t)((size_t)gm->first_triangle * 12));
    }
    glBindVertexArray(0);
    glDisable(GL_STENCIL_TEST);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    glDisable(GL_DEPTH_TEST);
    return emitter;
}
