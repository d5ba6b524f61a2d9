/* alvis gles: the VPL powers of new light content on the GPU (issue 16: no readback, no heap
 * churn per video frame). With fixed strata (the default VPL mode) core's selection depends on
 * the content only through the powers: positions, rectangles, subsets and their order are the
 * strata's. So when every light with new content is a texture light whose selection stands
 * (same budget share, all strata present, an axis-aligned uv map), its small image is
 * downsampled as before but not read back: vpl_power_cs.glsl integrates each stratum's texels
 * into the records already on the GPU (the same exact box integral as core/vpl.c, in float),
 * the powers' block and, through the member lists built here at the last CPU selection, the
 * merged VPLs of F. The CPU path (readback + core's selection) still runs for the first
 * selection, centroid VPLs, CPU pixels, a share change and ALVIS_VPL_POWERS=cpu in the
 * environment (read once per renderer: the old path, kept for comparison and tests). */
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "gl_util.h"
#include "renderer_internal.h"

void *alvis_gles__vpl_tmp(alvis_renderer *r, int slot, size_t bytes) {
    if (bytes < 1) bytes = 1;
    if (r->vpl.tmp_cap[slot] < bytes) {
        void *p = realloc(r->vpl.tmp[slot], bytes);
        if (!p) return NULL;
        r->vpl.tmp[slot] = p;
        r->vpl.tmp_cap[slot] = bytes;
    }
    return r->vpl.tmp[slot];
}

/* The merge cell of VPL v on a gx x gy grid, as alvis_vpl_merge computes it. */
static int merge_cell(const alvis_vpl *v, int gx, int gy) {
    float cs = 0.5f * (v->rect[0] + v->rect[2]), ct = 0.5f * (v->rect[1] + v->rect[3]);
    int cx = (int)(cs * (float)gx), cy = (int)(ct * (float)gy);
    if (cx < 0) cx = 0;
    if (cx >= gx) cx = gx - 1;
    if (cy < 0) cy = 0;
    if (cy >= gy) cy = gy - 1;
    if (!(cs == cs) || !(ct == ct)) cx = cy = 0;
    return cy * gx + cx;
}

/* Merged VPL j (over all lights) sums records mem[base + mem[2j] .. + mem[2j + 1]), base =
 * 2 * merged_total, in record order: alvis_vpl_merge's groups (cells in order, the empty ones
 * skipped) and its order of adding. members_ok = 0 where the groups do not match its count. */
alvis_status alvis_gles__members_upload(alvis_renderer *r) {
    int total = 0, mtotal = r->vpl.merged_total;
    for (uint32_t l = 0; l < r->sc.light_count; l++) total += r->sc.lights[l].vpl_count;
    size_t n = 2 * (size_t)mtotal + (size_t)total + 1;
    int32_t *mem = alvis_gles__vpl_tmp(r, 9, n * sizeof *mem);
    if (!mem) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    int ok = 1, base = 0, listed = 0;
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        const alvis_gles_light *gl = &r->sc.lights[l];
        int gx = (gl->vstats.base_x + 1) / 2, gy = (gl->vstats.base_y + 1) / 2, j = gl->fvpl_first;
        if (gx < 1) gx = 1;
        if (gy < 1) gy = 1;
        for (int k = 0; k < gx * gy && gl->vpl_count > 0; k++) {
            int first = listed;
            for (int i = 0; i < gl->vpl_count; i++)
                if (merge_cell(&gl->vpls[i], gx, gy) == k) mem[2 * (size_t)mtotal + (size_t)listed++] = base + i;
            if (listed == first) continue;
            if (j >= gl->fvpl_first + gl->fvpl_count) {
                ok = 0;
                break;
            }
            mem[2 * j] = first;
            mem[2 * j + 1] = listed - first;
            j++;
        }
        if (j != gl->fvpl_first + gl->fvpl_count) ok = 0;
        base += gl->vpl_count;
    }
    r->vpl.members_ok = ok;
    if (!r->vpl.members) glGenBuffers(1, &r->vpl.members);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vpl.members);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)(n * sizeof *mem), mem, GL_DYNAMIC_DRAW);
    r->vpl.bytes += (uint64_t)n * sizeof *mem;
    return ALVIS_OK;
}

static int in_mask(uint32_t mask, uint32_t l) { return (mask >> (l < 31 ? l : 31)) & 1u; }

int alvis_gles__powers_eligible(alvis_renderer *r, uint32_t reselect) {
    if (!r->vpl.powers) {
        const char *e = getenv("ALVIS_VPL_POWERS");
        r->vpl.powers = r->p.vpl_position_mode == ALVIS_VPL_FIXED && r->prog[ALVIS_GLES_P_VPL_POWER].id &&
                                !(e && !strcmp(e, "cpu"))
                            ? ALVIS_GLES_POWERS_GPU
                            : ALVIS_GLES_POWERS_CPU;
    }
    if (r->vpl.powers != ALVIS_GLES_POWERS_GPU || !r->vpl.members_ok || !r->vpl.ssbo) return 0;
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        const alvis_gles_light *gl = &r->sc.lights[l];
        if (!in_mask(reselect, l)) continue;
        int whole = gl->vpls && gl->vpl_count > 0 && gl->vpl_count == gl->vstats.base_x * gl->vstats.base_y;
        int axis = gl->light.uv_s[1] == 0.0f && gl->light.uv_t[0] == 0.0f;
        if (!gl->app_tex || gl->shared_from || !whole || !axis || gl->share != gl->share_selected ||
            gl->fvpl_count < 1 || gl->force_cpu)
            return 0;
    }
    return 1;
}

static void dispatch(const alvis_gles_program *p, int step, int first, int count) {
    glUniform1i(ALVIS_UNI(p, u_step), step);
    glUniform1i(ALVIS_UNI(p, u_first), first);
    glUniform1i(ALVIS_UNI(p, u_count), count);
    glDispatchCompute((GLuint)(count + 63) / 64, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_UNIFORM_BARRIER_BIT);
}

alvis_status alvis_gles__powers_update(alvis_renderer *r, uint32_t reselect) {
    int base = 0;
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        alvis_gles_light *gl = &r->sc.lights[l];
        int first = base;
        base += gl->vpl_count;
        if (!in_mask(reselect, l)) continue;
        alvis_status st = alvis_gles__light_downsample(r, gl);
        if (st != ALVIS_OK) return st;
        const alvis_gles_program *p = &r->prog[ALVIS_GLES_P_VPL_POWER];
        glUseProgram(p->id);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, gl->small_tex);
        glUniform1i(ALVIS_UNI(p, u_img), 0);
        glUniform2fv(ALVIS_UNI(p, u_l_uv0), 1, gl->light.uv_origin);
        glUniform2fv(ALVIS_UNI(p, u_l_uvs), 1, gl->light.uv_s);
        glUniform2fv(ALVIS_UNI(p, u_l_uvt), 1, gl->light.uv_t);
        glUniform3fv(ALVIS_UNI(p, u_l_radiance), 1, gl->light.radiance);
        glUniform1f(ALVIS_UNI(p, u_area), gl->light.area);
        glUniform1i(ALVIS_UNI(p, u_base), 2 * r->vpl.merged_total);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r->vpl.ssbo);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, r->vpl.ubo_power);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, r->vpl.ubo_merged);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, r->vpl.members);
        dispatch(p, 0, first, gl->vpl_count);
        dispatch(p, 1, gl->fvpl_first, gl->fvpl_count);
        if (r->sc.light_count > 1) { /* its total, for the share check */
            if (!r->vpl.totals) {
                glGenBuffers(1, &r->vpl.totals);
                glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vpl.totals);
                glBufferData(GL_SHADER_STORAGE_BUFFER, ALVIS_GLES_MAX_LIGHTS * 16, NULL, GL_DYNAMIC_READ);
            }
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, r->vpl.totals);
            glUniform1i(ALVIS_UNI(p, u_base), (GLint)l);
            dispatch(p, 2, first, gl->vpl_count);
        }
        gl->image_stale = 1; /* its small_rgb (if any) is an older frame's */
        gl->selected_serial = gl->content_serial;
        r->vpl.gpu_updates++;
    }
    if (r->sc.light_count > 1) {
        if (r->vpl.totals_fence) glDeleteSync(r->vpl.totals_fence);
        r->vpl.totals_fence = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
    }
    return ALVIS_OK;
}

/* The CPU path deals the shares from each light's whole-light integral (the sum of its strata,
 * which the GPU totals are): a light the GPU updated stands in with no image and the radiance
 * total / area, whose integral is that total. Not waited for: checked once the fence has
 * signalled, so a share move is seen one frame late (then that frame selects as the CPU path
 * would have). */
alvis_status alvis_gles__powers_check(alvis_renderer *r) {
    if (!r->vpl.totals_fence) return ALVIS_OK;
    GLenum w = glClientWaitSync(r->vpl.totals_fence, GL_SYNC_FLUSH_COMMANDS_BIT, 0);
    if (w == GL_TIMEOUT_EXPIRED) return ALVIS_OK;
    glDeleteSync(r->vpl.totals_fence);
    r->vpl.totals_fence = 0;
    uint32_t n = r->sc.light_count < ALVIS_GLES_MAX_LIGHTS ? r->sc.light_count : ALVIS_GLES_MAX_LIGHTS;
    if (w == GL_WAIT_FAILED || n < 2) return ALVIS_OK;
    alvis_light *ls = alvis_gles__vpl_tmp(r, 1, n * sizeof *ls);
    int *prev = alvis_gles__vpl_tmp(r, 2, n * sizeof *prev), *dest = alvis_gles__vpl_tmp(r, 3, n * sizeof *dest);
    if (!ls || !prev || !dest) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vpl.totals);
    const float *t = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0, (GLsizeiptr)n * 16, GL_MAP_READ_BIT);
    if (!t) return alvis_gles__fail(r, ALVIS_E_GL, "gles: cannot map the light totals");
    for (uint32_t l = 0; l < n; l++) {
        const alvis_gles_light *gl = &r->sc.lights[l];
        ls[l] = gl->light;
        prev[l] = gl->share_selected;
        if (!gl->image_stale || !(gl->light.area > 0.0f)) continue;
        ls[l].image = NULL;
        for (int c = 0; c < 3; c++) ls[l].radiance[c] = t[l * 4 + (uint32_t)c] / gl->light.area;
    }
    glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
    alvis_vpl_share_budget(ls, (int)n, r->p.vpl_budget, 0, prev, dest);
    for (uint32_t l = 0; l < n; l++) {
        alvis_gles_light *gl = &r->sc.lights[l];
        if (!gl->image_stale || dest[l] == gl->share_selected) continue;
        gl->force_cpu = 1; /* the next frame selects it again from a readback */
        gl->content_serial++;
        r->light_serial++;
        r->vpl.share_moves++;
    }
    return alvis_gles__check("gles: light totals", r->err, sizeof r->err);
}

void alvis_gles__powers_free(alvis_renderer *r) {
    if (r->vpl.totals_fence) glDeleteSync(r->vpl.totals_fence);
    r->vpl.totals_fence = 0;
    glDeleteBuffers(1, &r->vpl.totals);
    r->vpl.totals = 0;
}
