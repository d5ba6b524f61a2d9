/* alvis gles: light content -> VPLs: the small light image (a GPU downsample of the app's
 * texture read back, or the CPU pixels), core's selection and interleave, and the VPL records,
 * subset ranges, merged VPLs of F and powers uploaded; their bindings for the passes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>

#include "gl_util.h"
#include "renderer_internal.h"

/* The app's texture: a GPU box downsample into the light's small target, <= ALVIS_GLES_SMALL_MAX
 * on the long side (made again when the size changes). No readback. */
alvis_status alvis_gles__light_downsample(alvis_renderer *r, alvis_gles_light *gl) {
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
        gl->small_tex = alvis_gles__attach_tex(r->tg.half ? GL_RGBA16F : GL_RGBA32F, w, h, GL_COLOR_ATTACHMENT0);
        gl->small_w = w;
        gl->small_h = h;
        gl->small_rgb = malloc((size_t)w * (size_t)h * 4 * sizeof(float));
        if (!gl->small_rgb) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    }
    glBindFramebuffer(GL_FRAMEBUFFER, gl->small_fbo);
    glViewport(0, 0, w, h);
    const alvis_gles_program *p = &r->prog[ALVIS_GLES_P_DOWN];
    glUseProgram(p->id);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, gl->app_tex);
    glUniform1i(ALVIS_UNI(p, u_src), 0);
    glUniform1i(ALVIS_UNI(p, u_srgb), gl->app_srgb);
    glUniform2i(ALVIS_UNI(p, u_out_size), w, h);
    glBindVertexArray(r->empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    return ALVIS_OK;
}

/* The small image for core's selection: the downsample, then a readback of it (the CPU path:
 * the first selection, centroid VPLs, a change of the lights' budget shares). */
static alvis_status light_small_image(alvis_renderer *r, alvis_gles_light *gl) {
    alvis_status st = alvis_gles__light_downsample(r, gl);
    if (st != ALVIS_OK) return st;
    int w = gl->small_w, h = gl->small_h;
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, gl->small_rgb);
    r->vpl.readbacks++;
    gl->image_stale = 0;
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
static float subset_scale(const alvis_interleave *ilv) { return (float)ilv->subset_count; }

/* Light l's content as VPL selection reads it: its small image (or none). */
static alvis_status light_image(alvis_renderer *r, uint32_t l) {
    alvis_gles_light *gl = &r->sc.lights[l];
    if (gl->shared_from) {
        /* the owner's CPU pixels, as its own selection reads them (no copy, no readback) */
        const alvis_gles_light *o = &r->sc.lights[gl->shared_from - 1];
        gl->image = o->image;
        gl->light.image = o->pixels ? &gl->image : NULL;
        return ALVIS_OK;
    }
    if (gl->app_tex) return light_small_image(r, gl);
    if (gl->pixels) {
        gl->image.rgb = gl->pixels;
        gl->light.image = &gl->image;
    } else {
        gl->light.image = NULL;
    }
    return ALVIS_OK;
}

/* Light l's VPLs again from its image: core's selection with its share of the budget and the
 * interleave subsets (turned by alvis_gles__vpls_update once every light is selected). */
static alvis_status select_light(alvis_renderer *r, uint32_t l) {
    alvis_gles_light *gl = &r->sc.lights[l];
    int cap = gl->share > 0 ? gl->share : 1;
    if (gl->vpl_capacity < cap || !gl->vpls) {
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
    memset(&gl->vstats, 0, sizeof gl->vstats);
    alvis_status st = gl->share > 0 ? alvis_vpl_select(&gl->light, &o, gl->vpls, cap,
                                                        &gl->vpl_count, &gl->vstats)
                                    : ALVIS_OK; /* a dark light: no VPLs */
    if (st != ALVIS_OK) gl->vpl_count = 0; /* a degenerate light contributes nothing */
    st = alvis_interleave_init(r->p.tile_w, r->p.tile_h, &gl->ilv); /* API hook: checked */
    if (st != ALVIS_OK)
        return alvis_gles__fail(r, st, "gles: interleave %dx%d: %s", r->p.tile_w, r->p.tile_h,
                                alvis_status_message(st));
    int *scratch = alvis_gles__vpl_tmp(r, 0, (size_t)(2 * (gl->vpl_count + 1)) * sizeof(int));
    if (!scratch) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    alvis_interleave_assign(gl->vpls, gl->vpl_count, scratch, &gl->ilv);
    gl->dealt = 0;
    gl->force_cpu = 0;
    gl->selected_serial = gl->content_serial;
    gl->share_selected = gl->share;
    return ALVIS_OK;
}

/* Every light's share of the one VPL budget (core's alvis_vpl_share_budget, by power; with
 * fixed strata last frame's shares stay while within a factor 2, so a playing video keeps the
 * strata and the visibility cache). */
static alvis_status share_budget(alvis_renderer *r) {
    uint32_t n = r->sc.light_count;
    alvis_light *ls = alvis_gles__vpl_tmp(r, 1, (n ? n : 1) * sizeof *ls);
    int *prev = alvis_gles__vpl_tmp(r, 2, (n ? n : 1) * sizeof *prev);
    int *dest = alvis_gles__vpl_tmp(r, 3, (n ? n : 1) * sizeof *dest);
    int have_prev = r->p.vpl_position_mode == ALVIS_VPL_FIXED;
    if (!ls || !prev || !dest) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    for (uint32_t l = 0; l < n; l++) {
        ls[l] = r->sc.lights[l].light;
        prev[l] = r->sc.lights[l].share_selected;
        if (!r->sc.lights[l].vpls) have_prev = 0; /* never selected */
    }
    alvis_vpl_share_budget(ls, (int)n, r->p.vpl_budget, 0, have_prev ? prev : NULL, dest);
    for (uint32_t l = 0; l < n; l++) r->sc.lights[l].share = dest[l];
    return ALVIS_OK;
}

/* The VPLs merged 2 x 2 (as core's ratio estimator) for the unshadowed loop F, as a UBO:
 * position + area, power, rectangle. One binding holds ALVIS_GLES_F_CHUNK of them, so the
 * buffer holds chunks of that many, one every 64 KB (an offset any binding alignment allows),
 * and F is summed chunk by chunk (alvis_gles__bind_f_chunk). */
static alvis_status upload_merged(alvis_renderer *r) {
    size_t mcap = 1;
    for (uint32_t l = 0; l < r->sc.light_count; l++) /* the merge grid's cells: every group */
        mcap += (size_t)((r->sc.lights[l].vstats.base_x + 2) / 2) *
                (size_t)((r->sc.lights[l].vstats.base_y + 2) / 2);
    int mtotal = 0;
    alvis_vpl *merged = alvis_gles__vpl_tmp(r, 4, mcap * sizeof *merged);
    if (!merged) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        alvis_gles_light *gl = &r->sc.lights[l];
        gl->fvpl_first = mtotal;
        gl->fvpl_count = alvis_vpl_merge(&gl->light, gl->vpls, gl->vpl_count,
                                         (gl->vstats.base_x + 1) / 2, (gl->vstats.base_y + 1) / 2,
                                         merged + mtotal, (int)(mcap - (size_t)mtotal));
        mtotal += gl->fvpl_count;
    }
    int chunks = mtotal > 0 ? (mtotal + ALVIS_GLES_F_CHUNK - 1) / ALVIS_GLES_F_CHUNK : 1;
    size_t cmp_bytes = (size_t)chunks * ALVIS_GLES_COMPACT_VEC4 * 4 * sizeof(float);
    float *cmp = alvis_gles__vpl_tmp(r, 5, cmp_bytes);
    if (!cmp) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    memset(cmp, 0, cmp_bytes);
    for (int i = 0; i < mtotal; i++) {
        float *c = cmp + ((size_t)(i / ALVIS_GLES_F_CHUNK) * ALVIS_GLES_COMPACT_VEC4 +
                          (size_t)(i % ALVIS_GLES_F_CHUNK) * 3) * 4;
        memcpy(c, merged[i].position, 12);
        c[3] = merged[i].area;
        memcpy(c + 4, merged[i].power, 12);
        c[7] = (float)merged[i].light;
        memcpy(c + 8, merged[i].rect, 16);
    }
    r->vpl.f_chunks = chunks;
    r->vpl.merged_total = mtotal;
    r->vpl.merged_bytes = (uint64_t)chunks * ALVIS_GLES_COMPACT_VEC4 * 16;
    if (!r->vpl.ubo_merged) glGenBuffers(1, &r->vpl.ubo_merged);
    glBindBuffer(GL_UNIFORM_BUFFER, r->vpl.ubo_merged);
    glBufferData(GL_UNIFORM_BUFFER, (GLsizeiptr)chunks * ALVIS_GLES_COMPACT_VEC4 * 16, cmp,
                 GL_DYNAMIC_DRAW);
    /* which records each merged VPL sums, for the GPU power path */
    return alvis_gles__members_upload(r);
}

/* What the planner and the passes read of the records: the hash of what visibility depends
 * on, the total power and the dark VPLs. */
static void record_facts(alvis_renderer *r, const float *rec, int total) {
    /* FNV-1a over positions, rectangles and subset ranges: what visibility depends on */
    uint64_t hsh = 1469598103934665603ull;
    double pw = 0.0;
    int dark = 0;
    for (int i = 0; i < total; i++) {
        const float *q = rec + (size_t)i * ALVIS_VPL_FLOATS;
        const float *ps = q + ALVIS_VPL_POSITION, *rc = q + ALVIS_VPL_RECT;
        const float key[8] = {ps[0], ps[1], ps[2], q[ALVIS_VPL_SUBSET], rc[0], rc[1], rc[2], rc[3]};
        const unsigned char *b = (const unsigned char *)key;
        for (size_t k = 0; k < sizeof key; k++) hsh = (hsh ^ b[k]) * 1099511628211ull;
    }
    for (int i = 0; i < total; i++) {
        const float *q = rec + (size_t)i * ALVIS_VPL_FLOATS;
        const float *c = q + ALVIS_VPL_POWER;
        pw += (double)c[0] + (double)c[1] + (double)c[2];
    }
    for (int i = 0; i < total; i++) {
        const float *q = rec + (size_t)i * ALVIS_VPL_FLOATS;
        const float *c = q + ALVIS_VPL_POWER;
        dark += c[0] == 0.0f && c[1] == 0.0f && c[2] == 0.0f;
    }
    r->vpl.total = total;
    r->vpl.hash = hsh ^ (uint64_t)total;
    r->vpl.power = pw;
    r->vpl.dark = dark;
}

/* Every light's records, the (light, subset) ranges with their scale and the powers alone
 * for the cached gather (a uniform block: 1 vec4 per VPL). */
static alvis_status upload_records(alvis_renderer *r) {
    int total = 0;
    for (uint32_t l = 0; l < r->sc.light_count; l++) total += r->sc.lights[l].vpl_count;
    int subsets = r->p.tile_w * r->p.tile_h;
    size_t lights = r->sc.light_count ? r->sc.light_count : 1;
    float *rec = alvis_gles__vpl_tmp(r, 6, (size_t)(total + 1) * ALVIS_VPL_FLOATS * sizeof(float));
    int32_t *rg = alvis_gles__vpl_tmp(r, 7, lights * (size_t)subsets * 4 * sizeof(int32_t));
    float *pw4 = alvis_gles__vpl_tmp(r, 8, (size_t)ALVIS_GLES_COMPACT_VEC4 * 4 * sizeof(float));
    if (!rec || !rg || !pw4) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    memset(rg, 0, lights * (size_t)subsets * 4 * sizeof(int32_t));
    memset(pw4, 0, (size_t)ALVIS_GLES_COMPACT_VEC4 * 4 * sizeof(float));
    int base = 0;
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        alvis_gles_light *gl = &r->sc.lights[l];
        for (int i = 0; i < gl->vpl_count; i++)
            alvis_vpl_pack(&gl->vpls[i], rec + (size_t)(base + i) * ALVIS_VPL_FLOATS);
        for (int k = 0; k < subsets; k++) {
            int first = 0, n = 0;
            alvis_interleave_range(gl->vpls, gl->vpl_count, k, &first, &n);
            float scale = subset_scale(&gl->ilv);
            int32_t *q = rg + ((size_t)l * (size_t)subsets + (size_t)k) * 4;
            q[0] = base + first;
            q[1] = n;
            memcpy(&q[2], &scale, sizeof scale);
        }
        base += gl->vpl_count;
    }
    r->vpl.subset_most = 0;
    for (int k = 0; k < subsets; k++) {
        int m = 0;
        for (uint32_t l = 0; l < r->sc.light_count; l++)
            m += rg[((size_t)l * (size_t)subsets + (size_t)k) * 4 + 1];
        if (m > r->vpl.subset_most) r->vpl.subset_most = m;
    }
    for (int i = 0; i < total && i < ALVIS_GLES_COMPACT_VEC4; i++)
        memcpy(pw4 + (size_t)i * 4, rec + (size_t)i * ALVIS_VPL_FLOATS + ALVIS_VPL_POWER, 12);
    if (!r->vpl.ubo_power) glGenBuffers(1, &r->vpl.ubo_power);
    glBindBuffer(GL_UNIFORM_BUFFER, r->vpl.ubo_power);
    glBufferData(GL_UNIFORM_BUFFER, (GLsizeiptr)ALVIS_GLES_COMPACT_VEC4 * 16, pw4, GL_DYNAMIC_DRAW);
    r->vpl.power_ok = total <= ALVIS_GLES_COMPACT_VEC4;
    if (!r->vpl.ssbo) glGenBuffers(1, &r->vpl.ssbo);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vpl.ssbo);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)((size_t)(total + 1) * ALVIS_VPL_FLOATS * 4),
                 rec, GL_DYNAMIC_DRAW);
    if (!r->vpl.ranges) glGenBuffers(1, &r->vpl.ranges);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vpl.ranges);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)(lights * (size_t)subsets * 16), rg,
                 GL_DYNAMIC_DRAW);
    r->vpl.bytes = (uint64_t)(total + 1) * ALVIS_VPL_FLOATS * 4 + (uint64_t)lights * (uint64_t)subsets * 16 +
                   (uint64_t)ALVIS_GLES_COMPACT_VEC4 * 16; /* and the powers' block */
    record_facts(r, rec, total);
    return ALVIS_OK;
}

/* The lights' rectangles for the shaders (the Lights block: origin + two-sided, edges,
 * normal), every frame that runs the passes: 4 KB at most. */
static void upload_lights(alvis_renderer *r) {
    float u[ALVIS_GLES_LIGHTS_BLOCK_BYTES / 4];
    memset(u, 0, sizeof u);
    for (uint32_t l = 0; l < r->sc.light_count && l < ALVIS_GLES_MAX_LIGHTS; l++) {
        const alvis_light *li = &r->sc.lights[l].light;
        float *q = u + l * 16;
        memcpy(q, li->origin, 12);
        q[3] = li->two_sided ? 1.0f : 0.0f;
        memcpy(q + 4, li->edge_s, 12);
        memcpy(q + 8, li->edge_t, 12);
        memcpy(q + 12, li->normal, 12);
    }
    if (!r->vpl.ubo_lights) glGenBuffers(1, &r->vpl.ubo_lights);
    glBindBuffer(GL_UNIFORM_BUFFER, r->vpl.ubo_lights);
    /* the memory plan counts it as ALVIS_GLES_LIGHTS_BLOCK_BYTES (memplan.h) */
    glBufferData(GL_UNIFORM_BUFFER, (GLsizeiptr)ALVIS_GLES_LIGHTS_BLOCK_BYTES, u, GL_DYNAMIC_DRAW);
}

/* The planner's bit of light l (lights from 31 on share bit 31). */
static uint32_t light_bit(uint32_t l) { return 1u << (l < 31 ? l : 31); }

/* Light l shows the same app texture as light k, whose small image this update already read:
 * a copy of it instead of another downsample and readback (a wall's panels on one video). */
static int copy_small_image(alvis_renderer *r, uint32_t l, uint32_t k) {
    alvis_gles_light *gl = &r->sc.lights[l];
    const alvis_gles_light *o = &r->sc.lights[k];
    if (!o->app_tex || o->shared_from || o->app_tex != gl->app_tex || o->app_w != gl->app_w ||
        o->app_h != gl->app_h || o->app_srgb != gl->app_srgb || !o->small_rgb ||
        o->image.rgb != o->small_rgb)
        return 0;
    size_t n = (size_t)o->small_w * (size_t)o->small_h * 3;
    if (!gl->small_rgb || gl->small_w != o->small_w || gl->small_h != o->small_h) {
        /* the buffer holds 4 floats a texel, as light_small_image's readback needs */
        glDeleteFramebuffers(1, &gl->small_fbo);
        glDeleteTextures(1, &gl->small_tex);
        gl->small_fbo = gl->small_tex = 0; /* light_small_image makes its own again */
        free(gl->small_rgb);
        gl->small_rgb = malloc(n / 3 * 4 * sizeof(float));
        if (!gl->small_rgb) return 0;
        gl->small_w = o->small_w;
        gl->small_h = o->small_h;
    }
    memcpy(gl->small_rgb, o->small_rgb, n * sizeof(float));
    gl->image.width = o->small_w;
    gl->image.height = o->small_h;
    gl->image.rgb = gl->small_rgb;
    gl->light.image = &gl->image;
    return 1;
}

alvis_status alvis_gles__vpls_update(alvis_renderer *r, uint32_t reselect, int *reselected,
                                     uint32_t *skipped) {
    int any = 0;
    alvis_status st = ALVIS_OK;
    if (reselect && alvis_gles__powers_eligible(r, reselect)) {
        /* only fixed-strata texture lights have new content: their powers on the GPU, no
         * readback, no selection, nothing allocated (pass_vpl_power.c) */
        st = alvis_gles__powers_update(r, reselect);
        if (st != ALVIS_OK) return st;
        for (uint32_t l = 0; l < r->sc.light_count; l++)
            *skipped += (uint32_t)r->sc.lights[l].vstats.dark_strata;
        *reselected = 1;
        upload_lights(r);
        return alvis_gles__check("gles: VPL powers", r->err, sizeof r->err);
    }
    /* core's selection reads every light's image: the ones the GPU path left are read back
     * (and selected again: their CPU records hold older powers) */
    for (uint32_t l = 0; l < r->sc.light_count; l++)
        if (r->sc.lights[l].image_stale) reselect |= light_bit(l);
    for (uint32_t l = 0; l < r->sc.light_count && st == ALVIS_OK; l++) {
        if (!(reselect & light_bit(l)) && r->sc.lights[l].vpls) continue;
        int copied = 0;
        for (uint32_t k = 0; k < l && !copied && r->sc.lights[l].app_tex; k++)
            copied = ((reselect & light_bit(k)) || !r->sc.lights[k].vpls) && copy_small_image(r, l, k);
        if (!copied) st = light_image(r, l);
    }
    if (st == ALVIS_OK && reselect) st = share_budget(r);
    /* a light whose content or share changed is selected again */
    for (uint32_t l = 0; l < r->sc.light_count && st == ALVIS_OK; l++) {
        alvis_gles_light *gl = &r->sc.lights[l];
        if (!(reselect & light_bit(l)) && gl->vpls && gl->share == gl->share_selected) continue;
        any = 1;
        st = select_light(r, l);
    }
    if (st != ALVIS_OK) return st;
    /* one set of subsets for all lights: each light's turn is the VPLs before it */
    int dealt = 0, subsets = r->p.tile_w * r->p.tile_h;
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        alvis_gles_light *gl = &r->sc.lights[l];
        if (gl->dealt != dealt) {
            alvis_vpl_deal_rotate(gl->vpls, gl->vpl_count, dealt - gl->dealt + subsets, &gl->ilv);
            gl->dealt = dealt;
            any = 1;
        }
        dealt = (dealt + gl->vpl_count) % subsets;
    }
    for (uint32_t l = 0; l < r->sc.light_count; l++) *skipped += (uint32_t)r->sc.lights[l].vstats.dark_strata;
    *reselected = any;
    upload_lights(r);
    if (!any && r->vpl.ssbo) return ALVIS_OK;
    st = upload_records(r);
    if (st == ALVIS_OK) st = upload_merged(r);
    if (st != ALVIS_OK) return st;
    return alvis_gles__check("gles: VPL upload", r->err, sizeof r->err);
}

/* Lights whose VPLs are stale: content new since their selection, or none selected yet. */
uint32_t alvis_gles__vpls_stale(const alvis_renderer *r) {
    uint32_t m = 0;
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        const alvis_gles_light *gl = &r->sc.lights[l];
        if (gl->selected_serial != gl->content_serial || !gl->vpls) m |= light_bit(l);
    }
    return m;
}

/* Chunk c of the merged VPLs: its uniform-block range and each light's part of it (first
 * relative to the chunk, count; lights outside it get 0). */
void alvis_gles__bind_f_chunk(const alvis_renderer *r, const alvis_gles_program *p, int c) {
    const GLsizeiptr bytes = (GLsizeiptr)ALVIS_GLES_COMPACT_VEC4 * 16;
    glBindBufferRange(GL_UNIFORM_BUFFER, ALVIS_GLES_BLOCK_MERGED, r->vpl.ubo_merged,
                      (GLintptr)c * bytes, bytes);
    int lo = c * ALVIS_GLES_F_CHUNK, n = r->vpl.merged_total - lo;
    if (n < 0) n = 0;
    if (n > ALVIS_GLES_F_CHUNK) n = ALVIS_GLES_F_CHUNK;
    glUniform1i(ALVIS_UNI(p, u_f_count), r->vpl.power > 0.0 ? n : 0);
    glUniform1i(ALVIS_UNI(p, u_f_base), lo);
}

void alvis_gles__bind_vpls(const alvis_renderer *r, const alvis_gles_program *p) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r->vpl.ssbo);
    glUniform1i(ALVIS_UNI(p, u_light_count), r->vpl.power > 0.0 ? (int)r->sc.light_count : 0);
    alvis_gles__bind_f_chunk(r, p, 0);
    glBindBufferBase(GL_UNIFORM_BUFFER, ALVIS_GLES_BLOCK_LIGHTS, r->vpl.ubo_lights);
    glUniform1i(ALVIS_UNI(p, u_near), r->p.near_field);
    glUniform1f(ALVIS_UNI(p, u_near_k), r->p.near_k);
}

/* The VPL buffers and each light's downsample target and VPLs. */
void alvis_gles__vpls_free(alvis_renderer *r) {
    glDeleteBuffers(1, &r->vpl.ssbo);
    glDeleteBuffers(1, &r->vpl.ranges);
    glDeleteBuffers(1, &r->vpl.ubo_merged);
    glDeleteBuffers(1, &r->vpl.ubo_power);
    glDeleteBuffers(1, &r->vpl.ubo_lights);
    glDeleteBuffers(1, &r->vpl.members);
    alvis_gles__powers_free(r);
    r->vpl.ssbo = r->vpl.ranges = r->vpl.ubo_merged = r->vpl.ubo_power = r->vpl.ubo_lights = 0;
    r->vpl.members = 0;
    r->vpl.members_ok = 0;
    r->vpl.bytes = r->vpl.merged_bytes = 0;
    for (int k = 0; k < ALVIS_GLES_VPL_TMP; k++) {
        free(r->vpl.tmp[k]);
        r->vpl.tmp[k] = NULL;
        r->vpl.tmp_cap[k] = 0;
    }
    for (uint32_t i = 0; i < r->sc.light_count; i++) {
        alvis_gles_light *l = &r->sc.lights[i];
        glDeleteTextures(1, &l->small_tex);
        glDeleteFramebuffers(1, &l->small_fbo);
        free(l->small_rgb);
        free(l->vpls);
        l->small_tex = l->small_fbo = 0;
        l->small_rgb = NULL;
        l->vpls = NULL;
        l->image_stale = l->force_cpu = 0;
    }
}

/* ---- light content shared by the panels of one material (issue 19) ---- */

void alvis_gles__light_share(alvis_renderer *r, uint32_t l, uint32_t owner) {
    alvis_gles_light *gl = &r->sc.lights[l];
    const alvis_gles_light *o = &r->sc.lights[owner];
    if (l == owner || o->shared_from || !o->tex) return;
    /* the G-buffer draws it with the owner's texture as if it were the app's (linear) */
    gl->shared_from = (int)owner + 1;
    gl->app_tex = o->tex;
    gl->app_w = o->tex_w;
    gl->app_h = o->tex_h;
    gl->app_srgb = 0;
    gl->image = o->image;
    gl->light.image = &gl->image;
    gl->content_serial++;
    r->light_serial++;
}

alvis_status alvis_gles__light_unshare(alvis_renderer *r, uint32_t l) {
    alvis_gles_light *gl = &r->sc.lights[l];
    if (gl->shared_from) {
        gl->shared_from = 0;
        gl->app_tex = 0;
        gl->light.image = NULL;
        gl->image.rgb = NULL;
        gl->image.width = gl->image.height = 0;
    }
    const alvis_gles_light *o = &r->sc.lights[l];
    for (uint32_t k = 0; k < r->sc.light_count; k++) {
        alvis_gles_light *sk = &r->sc.lights[k];
        if (sk->shared_from != (int)l + 1) continue;
        sk->shared_from = 0;
        sk->app_tex = 0;
        sk->image.rgb = NULL;
        sk->image.width = sk->image.height = 0;
        alvis_status st = alvis_gles__set_light_pixels(r, k, o->pixels, o->image.width,
                                                          o->image.height);
        if (st != ALVIS_OK) return st;
    }
    return ALVIS_OK;
}

/* The lights whose mesh uses the material, in *first (the first of them); their count. */
static int material_lights(const alvis_renderer *r, uint32_t material, uint32_t *first) {
    int n = 0;
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        uint32_t mi = r->sc.lights[l].light.mesh;
        if (mi >= r->sc.mesh_count || r->sc.meshes[mi].material != (int)material) continue;
        if (!n++) *first = l;
    }
    return n;
}

static int uses_material(const alvis_renderer *r, uint32_t l, uint32_t material) {
    uint32_t mi = r->sc.lights[l].light.mesh;
    return mi < r->sc.mesh_count && r->sc.meshes[mi].material == (int)material;
}

/* API hook: wrapped by alvis_renderer_set_material_light_pixels (gles/api.c) */
alvis_status alvis_gles__set_material_light_pixels(alvis_renderer *r, uint32_t material,
                                                   const float *rgb, int width, int height) {
    uint32_t first = 0;
    if (!r) return ALVIS_E_ARGUMENT;
    if (!material_lights(r, material, &first))
        return alvis_gles__fail(r, ALVIS_E_NOT_FOUND, "gles: no light has material %u",
                                (unsigned)material);
    /* lights of the material showing another light's content stop; the ones showing the
     * first light's are set aside while it is set (so it gives them no copies) */
    uint64_t kept = 0;
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        alvis_gles_light *gl = &r->sc.lights[l];
        if (!uses_material(r, l, material) || !gl->shared_from) continue;
        if (l != first && gl->shared_from == (int)first + 1) {
            kept |= 1ull << l;
            gl->shared_from = 0;
            continue;
        }
        alvis_status st = alvis_gles__light_unshare(r, l);
        if (st != ALVIS_OK) return st;
    }
    alvis_gles_light *o = &r->sc.lights[first];
    uint64_t serial = o->content_serial;
    alvis_status st = alvis_gles__set_light_pixels(r, first, rgb, width, height);
    /* one upload (the first light's); the others show it through their own UVs; the ones set
     * aside stay as they were when its content did not change (a paused video) */
    for (uint32_t l = first + 1; l < r->sc.light_count; l++) {
        if (!uses_material(r, l, material)) continue;
        alvis_gles_light *gl = &r->sc.lights[l];
        if ((kept >> l) & 1u) {
            gl->shared_from = (int)first + 1;
            if (o->content_serial == serial && gl->app_tex == o->tex) continue;
            gl->shared_from = 0;
        }
        if (st == ALVIS_OK) alvis_gles__light_share(r, l, first);
    }
    return st;
}

/* API hook: wrapped by alvis_renderer_set_material_light_texture (gles/api.c) */
alvis_status alvis_gles__set_material_light_texture(alvis_renderer *r, uint32_t material,
                                                    unsigned int texture, int width, int height,
                                                    alvis_texture_encoding encoding) {
    uint32_t first = 0;
    if (!r) return ALVIS_E_ARGUMENT;
    if (!material_lights(r, material, &first))
        return alvis_gles__fail(r, ALVIS_E_NOT_FOUND, "gles: no light has material %u",
                                (unsigned)material);
    /* the app's texture is shared by name: nothing is uploaded */
    for (uint32_t l = first; l < r->sc.light_count; l++) {
        uint32_t mi = r->sc.lights[l].light.mesh;
        if (mi >= r->sc.mesh_count || r->sc.meshes[mi].material != (int)material) continue;
        alvis_status st = alvis_gles__set_light_texture(r, l, texture, width, height, encoding);
        if (st != ALVIS_OK) return st;
    }
    return ALVIS_OK;
}
