/* alvis gles: the occupancy-levels pass (see pass_voxel_levels.h). */
#include "pass_voxel_levels.h"

#include <stdio.h>
#include <string.h>

#include "alvis.h"
#include "alvis_shaders.h"
#include "gl_util.h"

/* common.glsl declares u_hier_res[8] / u_hier_off[8] */
typedef char alvis__levels_fit[ALVIS_VOXEL_HIER_LEVELS_MAX + 1 <= 8 ? 1 : -1];

/* alvis_gles_voxel_levels_wanted: memplan.c (GL-free) */

alvis_status alvis_gles_voxel_levels_create(alvis_gles_voxel_levels *vl, int levels, char *err,
                                            size_t errlen) {
    memset(vl, 0, sizeof *vl);
    if (levels < 0) levels = 0;
    if (levels > ALVIS_VOXEL_HIER_LEVELS_MAX) levels = ALVIS_VOXEL_HIER_LEVELS_MAX;
    vl->levels = levels;
    if (!levels) return ALVIS_OK;
    alvis_status st = alvis_gles__program("voxel_levels_cs", "", GL_COMPUTE_SHADER,
                                          alvis_shader_voxel_levels_cs, 0, NULL, &vl->prog, err,
                                          errlen);
    if (st != ALVIS_OK) return st;
    vl->u_from_fine = glGetUniformLocation(vl->prog, "u_from_fine");
    vl->u_res_below = glGetUniformLocation(vl->prog, "u_res_below");
    vl->u_res = glGetUniformLocation(vl->prog, "u_res");
    vl->u_off_below = glGetUniformLocation(vl->prog, "u_off_below");
    vl->u_off = glGetUniformLocation(vl->prog, "u_off");
    return ALVIS_OK;
}

alvis_status alvis_gles_voxel_levels_build(alvis_gles_voxel_levels *vl,
                                           const alvis_voxel_grid *grid, GLuint fine_ssbo,
                                           char *err, size_t errlen) {
    if (!vl->levels || !vl->prog) return ALVIS_OK;
    size_t words = alvis_voxel_hier_layout(grid, vl->levels, &vl->layout);
    if (!words) return ALVIS_OK;
    /* the buffer holds a copy of the fine grid first (level 0), then the levels, so the
     * march reads every level through one storage buffer (one read per iteration) */
    vl->fine_words = grid->word_count;
    words += grid->word_count;
    if (!vl->ssbo) glGenBuffers(1, &vl->ssbo);
    if (vl->ssbo_words != words) {
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, vl->ssbo);
        glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)(words * 4), NULL, GL_DYNAMIC_COPY);
        vl->ssbo_words = words;
    }
    /* the voxelizer's writes (fragment or compute atomics) before they are copied and read */
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    glBindBuffer(GL_COPY_READ_BUFFER, fine_ssbo);
    glBindBuffer(GL_COPY_WRITE_BUFFER, vl->ssbo);
    glCopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, 0, 0,
                        (GLsizeiptr)(grid->word_count * 4));
    glUseProgram(vl->prog);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, fine_ssbo);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, vl->ssbo);
    for (int L = 1; L <= vl->layout.levels; L++) {
        const int *rb = vl->layout.res[L - 1], *r = vl->layout.res[L];
        glUniform1i(vl->u_from_fine, L == 1);
        glUniform3i(vl->u_res_below, rb[0], rb[1], rb[2]);
        glUniform3i(vl->u_res, r[0], r[1], r[2]);
        glUniform1i(vl->u_off_below,
                    L == 1 ? 0 : (int)(vl->fine_words + vl->layout.word_offset[L - 1]));
        glUniform1i(vl->u_off, (int)(vl->fine_words + vl->layout.word_offset[L]));
        glDispatchCompute((GLuint)(r[0] + 7) / 8, (GLuint)(r[1] + 7) / 8, (GLuint)(r[2] + 31) / 32);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT); /* level L before level L + 1 / gather */
    }
    return alvis_gles__check("gles: voxel levels", err, errlen);
}

void alvis_gles_voxel_levels_bind(const alvis_gles_voxel_levels *vl, GLint loc_levels,
                                  GLint loc_res, GLint loc_off) {
    int levels = vl->ssbo ? vl->layout.levels : 0;
    if (loc_levels < 0) return; /* a program without the march */
    glUniform1i(loc_levels, levels);
    if (!levels) return;
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, ALVIS_GLES_VOXEL_LEVELS_BINDING, vl->ssbo);
    /* u_hier_res[0..levels] / u_hier_off[0..levels]: one call each from element 0's location */
    GLint res[3 * (ALVIS_VOXEL_HIER_LEVELS_MAX + 1)], off[ALVIS_VOXEL_HIER_LEVELS_MAX + 1];
    for (int L = 0; L <= levels; L++) {
        for (int k = 0; k < 3; k++) res[3 * L + k] = vl->layout.res[L][k];
        off[L] = L == 0 ? 0 : (GLint)(vl->fine_words + vl->layout.word_offset[L]);
    }
    glUniform3iv(loc_res, levels + 1, res);
    glUniform1iv(loc_off, levels + 1, off);
}

int alvis_gles_voxel_levels_march_bound(const alvis_gles_voxel_levels *vl,
                                        const alvis_voxel_grid *grid) {
    int fine = grid->res[0] + grid->res[1] + grid->res[2] + 3;
    /* vox_march_hier: each iteration is a jump, a fine step or a descent (at most one per
     * jump or fine step, plus one): twice the fine march's bound */
    return vl->levels ? 2 * fine : fine;
}

size_t alvis_gles_voxel_levels_bytes(const alvis_gles_voxel_levels *vl) { return vl->ssbo_words * 4; }

void alvis_gles_voxel_levels_destroy(alvis_gles_voxel_levels *vl) {
    if (vl->prog) glDeleteProgram(vl->prog);
    if (vl->ssbo) glDeleteBuffers(1, &vl->ssbo);
    memset(vl, 0, sizeof *vl);
}
