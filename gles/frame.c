/* alvis gles: one frame (alvis_renderer_render): the planner says what it does, the passes do it. */
#define _POSIX_C_SOURCE 200809L
#include <string.h>
#include <time.h>

#include <GLES3/gl31.h>

#include "gl_util.h"
#include "renderer_internal.h"

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* Pass timing: glFinish-bracketed CPU time (llvmpipe has no timer queries). Only when the
 * caller asked for stats, so a kiosk frame is not serialized. */
static double mark(int timing, double *t) {
    if (!timing) return 0.0;
    glFinish();
    double n = now_ms(), d = n - *t;
    *t = n;
    return d;
}

alvis_status alvis_renderer_render(alvis_renderer *r, unsigned int framebuffer, int x, int y,
                                   int w, int h, alvis_frame_stats *stats) {
    alvis_frame_stats s;
    memset(&s, 0, sizeof s);
    if (!r) return ALVIS_E_ARGUMENT;
    if (!r->has_scene) return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: no scene set");
    GLint maxdim = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxdim);
    if (w < 1 || h < 1 || w > maxdim || h > maxdim)
        return alvis_gles__fail(r, ALVIS_E_LIMIT, "gles: size %dx%d outside 1..%d", w, h, maxdim);
    /* the app's fixed-function state must not reach the passes (a scissor left on would clip
     * them, a colour mask would drop writes); render() leaves these at their defaults */
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glDisable(GL_RASTERIZER_DISCARD);
    glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    glDisable(GL_SAMPLE_COVERAGE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glStencilMask(0xFFu);
    alvis_status st = alvis_gles__targets_ensure(r, w, h);
    if (st != ALVIS_OK) return st;
    int timing = stats != NULL;
    double t = timing ? (glFinish(), now_ms()) : 0.0, t_start = t;
    int skip = !(r->desc.flags & ALVIS_FLAG_NO_SKIP);
    if (skip && r->st.frame_valid && r->st.frame_full && r->st.frame_w == w && r->st.frame_h == h &&
        r->st.frame_camera == r->camera_serial && r->st.frame_geometry == r->geometry_serial &&
        r->st.frame_light == r->light_serial) {
        /* nothing changed: the previous frame again, at the cost of the present pass */
        alvis_gles__present(r, framebuffer, x, y, w, h);
        s.frame_reused = 1;
        s.refine_done = s.refine_steps = r->st.frame_refine_steps; /* converged */
        s.ms_filter = mark(timing, &t);
        s.ms_total = s.ms_filter;
        s.vpls = (uint32_t)r->vpl.total;
        memcpy(s.voxel_res, r->vox.grid.res, sizeof s.voxel_res);
        if (stats) *stats = s;
        return alvis_gles__check("gles: render", r->err, sizeof r->err);
    }
    uint32_t reselect = skip ? alvis_gles__vpls_stale(r) : ~0u;
    st = alvis_gles__vpls_update(r, reselect, &s.vpls_reselected, &s.strata_skipped);
    if (st != ALVIS_OK) return st;
    s.vpls = (uint32_t)r->vpl.total;
    s.ms_light = mark(timing, &t);
    int vis = r->p.visibility == ALVIS_VISIBILITY_VOXEL;
    if (vis && (r->st.geometry_dirty || !skip)) {
        st = alvis_gles__voxelize(r, skip, &s.triangles_voxelized);
        if (st != ALVIS_OK) return st;
        r->st.geometry_dirty = 0;
        r->st.classes_dirty = 1;
        s.voxelized = 1;
        r->st.march_work = 0.0;
    }
    s.ms_voxelize = mark(timing, &t);
    /* the G-buffer depends on camera and geometry, and at the lights' pixels on light content */
    int gbuf_keep = skip && r->st.gbuf_valid && r->st.gbuf_camera == r->camera_serial &&
                    r->st.gbuf_geometry == r->geometry_serial &&
                    r->st.gbuf_emitters <= ALVIS_GLES_MAX_EMITTERS;
    alvis_gles__gbuffer_draw(r, w, h, gbuf_keep);
    s.gbuffer_reused = gbuf_keep;
    r->st.gbuf_valid = 1;
    r->st.gbuf_camera = r->camera_serial;
    r->st.gbuf_geometry = r->geometry_serial;
    s.ms_gbuffer = mark(timing, &t);
    int cache = 0, most = 1, per_pass = 1;
    int passes = alvis_gles__gather_passes(r, &most, &per_pass); /* most: VPLs per subset */
    if (r->ga.vis_cache) {
        /* the geometric-factor caches: every subset VPL per pixel, every merged VPL per F
         * sample (sizes follow the VPL counts and the image) */
        int merged = 0;
        for (uint32_t l = 0; l < r->sc.light_count; l++) merged += r->sc.lights[l].fvpl_count;
        if (r->ga.kper != most || r->ga.fper != merged) r->st.vis_valid = 0;
        r->ga.kper = most;
        r->ga.fper = merged > 0 ? merged : 1;
        alvis_gles__gather_cache_buffer(r, &r->ga.kcache, &r->ga.kcache_cap,
                            (size_t)w * (size_t)h * r->sc.light_count * (size_t)most);
        alvis_gles__gather_cache_buffer(r, &r->ga.fcache, &r->ga.fcache_cap,
                            (size_t)((w + 1) / 2) * (size_t)((h + 1) / 2) * (size_t)r->ga.fper);
    }
    int refine = 0, refine_done = 0, fcache = 0; /* K of this frame; steps the cache holds */
    if (r->ga.vis_cache && passes <= 1 && r->vpl.power_ok) {
        int same = r->st.vis_valid && r->st.vis_camera == r->camera_serial &&
                   r->st.vis_geometry == r->geometry_serial && r->st.vis_vpl_hash == r->vpl.hash;
        refine = r->ga.refine_steps < most ? r->ga.refine_steps : most;
        if (refine < 2) refine = 0;
        /* A frame that marches writes the cache, so the frame after a change (a camera cut,
         * an object coming to rest) is already cached. Writing costs the marches of the VPLs
         * dark in this frame (the bits must hold every VPL for the next video frames) and
         * little else (measured: moving frames no slower): while things keep changing and
         * over 10% of the VPLs are dark, the frame marches only the lit ones and writes
         * nothing. */
        int steady = !r->st.frames_done || (r->st.last_camera == r->camera_serial &&
                                         r->st.last_geometry == r->geometry_serial &&
                                         r->st.last_vpl_hash == r->vpl.hash);
        cache = same ? 2 : (steady || r->vpl.dark * 10 <= r->vpl.total ? 1 : 0);
        if (refine) {
            /* progressive: a change restarts at step 0 (marched and written while moving, too);
             * each frame adds a step until the cache holds them all */
            if (!same) r->st.refine_have = 0;
            refine_done = r->st.refine_have < refine ? r->st.refine_have : refine;
            cache = refine_done < refine ? 3 : 2;
        }
        fcache = cache == 3 ? (refine_done ? 2 : 1) : cache;
        s.vis_cached = cache == 2;
    }
    r->st.last_camera = r->camera_serial;
    r->st.last_geometry = r->geometry_serial;
    r->st.last_vpl_hash = r->vpl.hash;
    r->st.frames_done++;
    /* The coarse classes only save fine-march steps (the same answers: they are only ever
     * conservative), and classifying costs about three frames' savings (llvmpipe: ~300 ms
     * against ~100 ms saved per full march of the demo at 640x360). So they are built for
     * the ALVIS_GLES_CLASSIFY_AFTER-th full march of this geometry (a refinement step counts
     * 1/K; the ones before march without them): a frame served by the visibility cache, a
     * single-frame render or geometry moving every frame never pays for them. */
    double work = !vis ? 0.0 : cache == 2 ? 0.0 : cache == 3 ? 1.0 / (double)refine : 1.0;
    double ms_setup = mark(timing, &t); /* the caches' buffers: counted with the gather */
    if (vis && r->p.coarse_visibility && (r->st.classes_dirty || !skip)) {
        if (!skip || (work > 0.0 && r->st.march_work + work >= ALVIS_GLES_CLASSIFY_AFTER - 1e-9)) {
            st = alvis_gles__classify(r);
            if (st != ALVIS_OK) return st;
            r->st.classes_dirty = 0;
            s.classified = 1;
        } else if (work > 0.0) {
            s.classify_deferred = 1;
        }
    }
    r->st.march_work += work;
    s.coarse_unoccluded_fraction = r->vox.unoccluded_fraction;
    s.ms_coarse = mark(timing, &t);
    alvis_gles__gather_draw(r, w, h, cache, refine_done, refine);
    /* the factor cache written now is read by later frames' draws */
    if (cache == 1 || cache == 3) glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    if (cache == 0) r->st.vis_valid = 0; /* its bits were overwritten */
    if (cache == 3) r->st.refine_have = refine_done + 1;
    s.refine_steps = refine ? refine : 1;
    s.refine_done = refine ? (cache == 3 ? refine_done + 1 : refine) : 1;
    if (cache == 1 || cache == 3) {
        r->st.vis_valid = 1;
        r->st.vis_camera = r->camera_serial;
        r->st.vis_geometry = r->geometry_serial;
        r->st.vis_vpl_hash = r->vpl.hash;
    }
    s.ms_gather = mark(timing, &t) + ms_setup;
    if (r->p.ratio && r->p.filter && r->p.tile_w * r->p.tile_h > 1) {
        alvis_gles__filter_f(r, w, h, fcache);
        if (fcache == 1) glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    }
    alvis_gles__filter_draw(r, w, h);
    alvis_gles__present(r, framebuffer, x, y, w, h);
    s.ms_filter = mark(timing, &t);
    s.ms_total = timing ? t - t_start : 0.0;
    memcpy(s.voxel_res, r->vox.grid.res, sizeof s.voxel_res);
    st = alvis_gles__check("gles: render", r->err, sizeof r->err);
    if (st != ALVIS_OK) return st;
    r->st.frame_valid = 1;
    r->st.frame_full = s.refine_done == s.refine_steps;
    r->st.frame_refine_steps = s.refine_steps;
    r->st.frame_w = w;
    r->st.frame_h = h;
    r->st.frame_camera = r->camera_serial;
    r->st.frame_geometry = r->geometry_serial;
    r->st.frame_light = r->light_serial;
    if (stats) *stats = s;
    return ALVIS_OK;
}
