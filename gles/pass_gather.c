/* alvis gles: the interleaved gather with fine marching (gather_fs.glsl), split into passes
 * under llvmpipe's loop budget, and the visibility cache's factor buffers. */
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "renderer_internal.h"

/* A storage buffer of at least n floats for a geometric-factor cache; 1 when it is new (the
 * caches' content is gone). */
static int cache_buffer(GLuint *buf, size_t *cap, size_t n) {
    if (n < 1) { /* not planned (the ratio estimator off) or dropped for the GPU budget */
        glDeleteBuffers(1, buf);
        *buf = 0;
        *cap = 0;
        return 0;
    }
    if (*buf && *cap == n) return 0;
    if (!*buf) glGenBuffers(1, buf);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, *buf);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)(n * sizeof(float)), NULL, GL_DYNAMIC_COPY);
    *cap = n;
    return 1;
}

/* The geometric-factor caches: every subset VPL per pixel (most a subset), every merged VPL
 * per F sample (sizes follow the VPL counts and the image). 1 when their content is gone. */
int alvis_gles__gather_caches(alvis_renderer *r, int w, int h, int most) {
    int merged = 0, fresh = 0;
    for (uint32_t l = 0; l < r->sc.light_count; l++) merged += r->sc.lights[l].fvpl_count;
    if (r->ga.kper != most || r->ga.fper != merged) fresh = 1;
    r->ga.kper = most;
    r->ga.fper = merged > 0 ? merged : 1;
    (void)w;
    (void)h; /* the sizes are the memory plan's (memplan.c) */
    fresh |= cache_buffer(&r->ga.kcache, &r->ga.kcache_cap,
                          (size_t)(alvis_gles__mem_kept(r, ALVIS_MEMORY_VIS_FACTORS) / 4));
    fresh |= cache_buffer(&r->ga.fcache, &r->ga.fcache_cap,
                          (size_t)(alvis_gles__mem_kept(r, ALVIS_MEMORY_F_FACTORS) / 4));
    return fresh;
}

/* The gather's passes: *most VPLs per subset, *per_pass of them a pass. */
int alvis_gles__gather_passes(const alvis_renderer *r, int *most, int *per_pass) {
    int m = r->vpl.subset_most > 1 ? r->vpl.subset_most : 1; /* a subset over all lights */
    int vis = r->p.visibility == ALVIS_VISIBILITY_VOXEL && r->vox.ssbo;
    /* hook (occupancy levels): the hierarchical march's worst case is twice the fine one's */
    int steps = vis ? alvis_gles_voxel_levels_march_bound(&r->vox.levels, &r->vox.grid) : 1;
    int pp = ALVIS_GLES_GATHER_LOOP_BUDGET / (steps + 32);
    if (pp < 1) pp = 1;
    *most = m;
    *per_pass = pp;
    return (m + pp - 1) / pp;
}

/* The incremental re-march's inputs: the swept boxes, the G-buffer the cache was written for
 * (a pixel showing another surface now is marched whole) and the counters, zeroed. */
static void incremental_bind(alvis_renderer *r, const alvis_gles_program *p) {
    static const GLuint zero[2] = {0, 0};
    if (!r->ga.ssbo_count) {
        glGenBuffers(1, &r->ga.ssbo_count);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ga.ssbo_count);
        glBufferData(GL_SHADER_STORAGE_BUFFER, sizeof zero, zero, GL_DYNAMIC_READ);
    } else {
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ga.ssbo_count);
        glBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, sizeof zero, zero);
    }
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, r->ga.ssbo_count);
    glUniform1i(ALVIS_UNI(p, u_box_count), r->ga.box_count);
    if (r->ga.box_count) {
        glUniform3fv(ALVIS_UNI(p, u_box_lo), r->ga.box_count, &r->ga.box_lo[0][0]);
        glUniform3fv(ALVIS_UNI(p, u_box_hi), r->ga.box_count, &r->ga.box_hi[0][0]);
    }
    glActiveTexture(GL_TEXTURE4);
    glBindTexture(GL_TEXTURE_2D, r->tg.tex_gprev);
    glUniform1i(ALVIS_UNI(p, u_prev_g), 4);
}

/* Writes the hash of G-buffer target 0 (the packed position bits and octahedral normal:
 * gprev_fs.glsl) into the plan's R32UI copy (the cache now holds its visibility): 4 bytes a
 * pixel instead of the texel's 16. Two different surfaces at a pixel share a hash with
 * probability 2^-32: that pixel would keep its old bits until its next change. */
void alvis_gles__gather_keep_gbuffer(alvis_renderer *r, int w, int h) {
    static const GLenum att0 = GL_COLOR_ATTACHMENT0;
    const alvis_gles_program *p = &r->prog[ALVIS_GLES_P_GPREV];
    if (!r->tg.fbo_gprev || !p->id) return;
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_gprev);
    glDrawBuffers(1, &att0);
    glViewport(0, 0, w, h);
    glUseProgram(p->id);
    alvis_gles__bind_gbuffer(p, r);
    glBindVertexArray(r->empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    r->tg.gprev_valid = 1;
}

/* The gather as planned: plan->cache (alvis_gles_cache_mode: the refinement reads steps
 * [0, refine_step), marches step refine_step and adds it to the cache, of plan->refine);
 * plan->use_classes: the coarse classes are current. */
void alvis_gles__gather_draw(alvis_renderer *r, int w, int h, const alvis_gles_plan *plan) {
    const int cache = (int)plan->cache;
    int vis_on = r->p.visibility == ALVIS_VISIBILITY_VOXEL && r->vox.ssbo;
    const alvis_gles_program *p =
        &r->prog[cache == 4   ? ALVIS_GLES_P_GATHER_INCR
                 : cache == 3 ? ALVIS_GLES_P_GATHER_REFINE
                 : cache == 2 ? ALVIS_GLES_P_GATHER_CACHED
                 : cache == 1 ? ALVIS_GLES_P_GATHER_WRITE
                 : vis_on     ? ALVIS_GLES_P_GATHER
                              : ALVIS_GLES_P_GATHER_UNSHADOWED];
    /* the bits are written to tex_vis[vis_cur], or by refinement and the incremental
     * re-march (which read them) to the other one */
    int write_vis = cache >= 3 ? r->tg.vis_cur ^ 1 : r->tg.vis_cur;
    if (cache != 2) {
        glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_e);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D,
                               r->tg.tex_vis[write_vis], 0);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, cache == 2 ? r->tg.fbo_e_read : r->tg.fbo_e);
    glViewport(0, 0, w, h);
    alvis_gles__gather_run(r, p, w, plan, r->tg.fbo_e_read, 0);
#ifdef ALVIS_TEST_ZERO_GATHER /* `make check-broken`: a gather that adds no light must fail tests */
    glBindFramebuffer(GL_FRAMEBUFFER, r->tg.fbo_e_read);
    glClearBufferfv(GL_COLOR, 0, (const GLfloat[4]){0, 0, 0, 0});
    glClearBufferfv(GL_COLOR, 1, (const GLfloat[4]){0, 0, 0, 0});
#endif
    glDisable(GL_BLEND);
    if (cache >= 3) r->tg.vis_cur = write_vis;
}

void alvis_gles__gather_run(alvis_renderer *r, const alvis_gles_program *p, int w,
                            const alvis_gles_plan *plan, GLuint blend_fbo, int mres_level) {
    const int cache = (int)plan->cache, refine_done = plan->refine_step, refine_steps = plan->refine;
    glUseProgram(p->id);
    alvis_gles__multires_bind(r, p, mres_level);
    alvis_gles__bind_gbuffer(p, r);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r->vpl.ssbo);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, r->vpl.ranges);
    int vis = r->p.visibility == ALVIS_VISIBILITY_VOXEL && r->vox.ssbo;
    int coarse = vis && plan->use_classes && r->vox.ssbo_classes && r->vox.cluster_count;
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, r->vox.ssbo ? r->vox.ssbo : r->vpl.ssbo);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, r->vox.ssbo_classes ? r->vox.ssbo_classes : r->vpl.ssbo);
    glUniform3fv(ALVIS_UNI(p, u_vox_origin), 1, r->vox.grid.origin);
    glUniform1f(ALVIS_UNI(p, u_vox_inv_cell), r->vox.grid.inv_cell);
    glUniform3i(ALVIS_UNI(p, u_vox_res), r->vox.grid.res[0], r->vox.grid.res[1], r->vox.grid.res[2]);
    /* hook (occupancy levels): binding 2 (the levels' buffer, level 0 the fine grid) and the levels' uniforms */
    alvis_gles_voxel_levels_bind(&r->vox.levels, ALVIS_UNI(p, u_hier_levels), ALVIS_UNI(p, u_hier_res),
                                 ALVIS_UNI(p, u_hier_off));
    /* the lights, the VPL records and their compact copy (an all-black light: no lights, so
     * no VPL loop and no marching) */
    alvis_gles__bind_vpls(r, p);
    const alvis_interleave *ilv = r->sc.light_count ? &r->sc.lights[0].ilv : NULL;
    int subsets = r->p.tile_w * r->p.tile_h;
    glUniform1i(ALVIS_UNI(p, u_tile_w), r->p.tile_w);
    glUniform1i(ALVIS_UNI(p, u_tile_h), r->p.tile_h);
    glUniform1i(ALVIS_UNI(p, u_subsets), subsets);
    if (ilv) {
        glUniform1iv(ALVIS_UNI(p, u_subset_of), subsets, ilv->subset_of);
        glUniform1iv(ALVIS_UNI(p, u_offset_of), subsets, ilv->offset_of);
    }
    glUniform1i(ALVIS_UNI(p, u_visibility), vis);
    glUniform1i(ALVIS_UNI(p, u_coarse), coarse);
    glUniform1f(ALVIS_UNI(p, u_eps), ALVIS_VOXEL_OFFSET_CELLS_OF(r->vox.grid.thin) * r->vox.grid.cell);
    glUniform3i(ALVIS_UNI(p, u_coarse_res), r->vox.coarse.res[0], r->vox.coarse.res[1], r->vox.coarse.res[2]);
    glUniform1i(ALVIS_UNI(p, u_coarse_factor), r->vox.coarse.factor > 0 ? r->vox.coarse.factor : 1);
    glUniform1i(ALVIS_UNI(p, u_cluster_count), (int)r->vox.cluster_count);
    glUniform1i(ALVIS_UNI(p, u_clusters_per_light), r->p.cluster_x * r->p.cluster_y);
    glUniform1i(ALVIS_UNI(p, u_cache), cache);
    glUniform1i(ALVIS_UNI(p, u_refine_done), refine_done);
    glUniform1i(ALVIS_UNI(p, u_refine_steps), refine_steps);
    glUniform1i(ALVIS_UNI(p, u_kper), r->ga.kper);
    glBindBufferBase(GL_UNIFORM_BUFFER, ALVIS_GLES_BLOCK_POWER, r->vpl.ubo_power);
    glUniform1i(ALVIS_UNI(p, u_width), w);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, r->ga.kcache ? r->ga.kcache : r->vpl.ssbo);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, cache >= 2 ? r->tg.tex_vis[r->tg.vis_cur] : 0);
    glUniform1i(ALVIS_UNI(p, u_vis), 3);
    if (cache == 4) incremental_bind(r, p);
    glBindVertexArray(r->empty_vao);
    /* llvmpipe stops every loop of an invocation after 65535 iterations in all (gallivm's
     * loop limiter is one counter per shader invocation), which silently cuts marches short
     * when a pixel marches many VPLs: split the subset into passes that each stay well under
     * it (a march is at most res_x + res_y + res_z + 3 steps, twice that over the occupancy
     * levels: alvis_gles_voxel_levels_march_bound), added by float blending. */
    int most = 1, per_pass = 1;
    r->ga.passes = alvis_gles__gather_passes(r, &most, &per_pass);
    for (int begin = 0; begin < most; begin += per_pass) {
        glUniform1i(ALVIS_UNI(p, u_chunk_begin), begin);
        glUniform1i(ALVIS_UNI(p, u_chunk_len), per_pass);
        if (begin > 0) {
            /* later passes add into S and U; the cache bits come from single-pass frames only */
            if (blend_fbo) glBindFramebuffer(GL_FRAMEBUFFER, blend_fbo);
            glEnable(GL_BLEND);
            glBlendFunc(GL_ONE, GL_ONE);
        }
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
}

/* The incremental re-march's counters: pairs marched again and contributing pairs of the
 * gathered pixels (waits for the gather). */
void alvis_gles__gather_counts(alvis_renderer *r, uint64_t *remarched, uint64_t *total) {
    *remarched = *total = 0;
    if (!r->ga.ssbo_count) return;
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->ga.ssbo_count);
    const GLuint *c = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0, 8, GL_MAP_READ_BIT);
    if (!c) return;
    *remarched = c[0];
    *total = c[1];
    glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
}

/* The geometric-factor caches. */
void alvis_gles__gather_free(alvis_renderer *r) {
    glDeleteBuffers(1, &r->ga.kcache);
    glDeleteBuffers(1, &r->ga.fcache);
    glDeleteBuffers(1, &r->ga.ssbo_count);
    r->ga.kcache = r->ga.fcache = r->ga.ssbo_count = 0;
    r->ga.kcache_cap = r->ga.fcache_cap = 0;
}
