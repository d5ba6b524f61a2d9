/* GPU memory (issue 18) and the half-float targets (issue 17.3) on llvmpipe: the memory plan
 * against what GL says was allocated (texture formats and sizes read back with
 * glGetTexLevelParameteriv, buffer sizes with glGetBufferParameteri64v), the pre-create query
 * against the renderer's plan and alvis_renderer_gpu_bytes, a GPU budget that drops caches and
 * still renders the CPU path's image, a budget that refuses before allocating, and the half
 * targets and a strict GLES 3.1 context (MESA_GLES_VERSION_OVERRIDE=3.1, a child process)
 * against the CPU path. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <GLES3/gl31.h>

#include "alvis.h"
#include "alvis_context.h"
#include "gles_vs_cpu.h"
#include "harness.h"
#include "lights_scenes.h"
#include "renderer_internal.h"

#define W 64
#define H 48

static alvis_context *ctx;

/* bytes of a texture as GL reports it (the formats the renderer uses) */
static uint64_t gl_tex_bytes(GLuint tex, GLenum *format) {
    if (!tex) return 0;
    GLint w = 0, h = 0, f = 0;
    glBindTexture(GL_TEXTURE_2D, tex);
    glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_WIDTH, &w);
    glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_HEIGHT, &h);
    glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_INTERNAL_FORMAT, &f);
    int bpp = f == GL_RGBA32F || f == GL_RGBA32UI ? 16
            : f == GL_RGBA16F || f == GL_RG32UI || f == GL_RGBA16UI ? 8
            : f == GL_R32UI || f == GL_RG16UI || f == GL_RGBA8UI ? 4
            : f == GL_R16UI || f == GL_RG8UI ? 2 : f == GL_R8UI ? 1 : -1000000;
    if (format) *format = (GLenum)f;
    return (uint64_t)w * (uint64_t)h * (uint64_t)bpp;
}

static uint64_t gl_buf_bytes(GLuint buf) {
    if (!buf) return 0;
    GLint64 n = 0;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, buf);
    glGetBufferParameteri64v(GL_SHADER_STORAGE_BUFFER, GL_BUFFER_SIZE, &n);
    return (uint64_t)n;
}

/* Every per-size object against its plan item: the formats GL holds and their bytes. */
static void plan_matches_gl(alvis_renderer *r, const alvis_memory_plan *m) {
    GLenum f = 0;
    uint64_t g = 0;
    for (int i = 2; i >= 0; i--) g += gl_tex_bytes(r->tg.tex_g[i], i ? NULL : &f);
    CHECK(g == m->item[ALVIS_MEMORY_GBUFFER].bytes);
    CHECK(f == m->item[ALVIS_MEMORY_GBUFFER].format);
    GLint rw = 0, rh = 0;
    glBindRenderbuffer(GL_RENDERBUFFER, r->tg.rb_depth);
    glGetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_WIDTH, &rw);
    glGetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_HEIGHT, &rh);
    CHECK((uint64_t)rw * (uint64_t)rh * 4 == m->item[ALVIS_MEMORY_DEPTH].bytes);
    uint64_t su = gl_tex_bytes(r->tg.tex_e, &f) + gl_tex_bytes(r->tg.tex_u, NULL);
    CHECK(su == m->item[ALVIS_MEMORY_GATHER].bytes);
    CHECK(f == m->item[ALVIS_MEMORY_GATHER].format);
    CHECK(gl_tex_bytes(r->tg.tex_out, &f) == m->item[ALVIS_MEMORY_OUTPUT].bytes);
    CHECK(f == m->item[ALVIS_MEMORY_OUTPUT].format);
    CHECK(gl_tex_bytes(r->tg.tex_f, NULL) == m->item[ALVIS_MEMORY_F_SAMPLES].bytes);
    CHECK(gl_tex_bytes(r->tg.tex_vis[0], &f) == m->item[ALVIS_MEMORY_VIS_BITS].bytes);
    CHECK(f == m->item[ALVIS_MEMORY_VIS_BITS].format);
    CHECK(gl_tex_bytes(r->tg.tex_vis[1], NULL) == alvis_gles__mem_kept(r, ALVIS_MEMORY_VIS_BITS2));
    CHECK(gl_tex_bytes(r->tg.tex_gprev, &f) == alvis_gles__mem_kept(r, ALVIS_MEMORY_GBUFFER_PREV));
    if (r->tg.tex_gprev) CHECK(f == m->item[ALVIS_MEMORY_GBUFFER_PREV].format);
    CHECK(gl_buf_bytes(r->tg.ssbo_flist) + gl_buf_bytes(r->tg.flist_over) ==
          alvis_gles__mem_kept(r, ALVIS_MEMORY_F_LIST));
    CHECK(gl_buf_bytes(r->ga.kcache) == alvis_gles__mem_kept(r, ALVIS_MEMORY_VIS_FACTORS));
    CHECK(gl_buf_bytes(r->ga.fcache) == alvis_gles__mem_kept(r, ALVIS_MEMORY_F_FACTORS));
    uint64_t mr = gl_buf_bytes(r->mr.ssbo_list);
    const GLuint mt[] = {r->mr.tex_pos, r->mr.tex_nrm, r->mr.tex_need, r->mr.tex_e, r->mr.tex_u,
                         r->mr.tex_f, r->mr.tex_lvl, r->mr.tex_need0, r->mr.tex_ce, r->mr.tex_cu};
    for (size_t i = 0; i < sizeof mt / sizeof mt[0]; i++) mr += gl_tex_bytes(mt[i], NULL);
    CHECK(mr == m->item[ALVIS_MEMORY_MULTIRES].bytes);
    uint64_t sum = 0;
    for (int i = 0; i < ALVIS_MEMORY_ITEM_COUNT; i++)
        if (!m->item[i].dropped) sum += m->item[i].bytes;
    CHECK(sum == m->bytes);
}

/* The pre-create query, the renderer's plan after a frame, GL's objects and gpu_bytes agree. */
static void test_plan_is_allocation(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.refine_steps = 4; /* every item present (the visibility factors: kept) */
    d.flags = ALVIS_FLAG_KEEP_FACTORS;
    alvis_memory_plan pre, m;
    CHECK(alvis_renderer_plan_bytes(&d, W, H, 1, &pre) == ALVIS_OK);
    CHECK(alvis_renderer_plan_bytes(&d, 0, H, 1, &m) == ALVIS_E_ARGUMENT);
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_E_NOT_FOUND); /* no frame yet */
    alvis_frame_stats st;
    float *img = render(r, W, H, &st);
    CHECK(img != NULL);
    CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK);
    plan_matches_gl(r, &m);
    for (int i = 0; i < ALVIS_MEMORY_ITEM_COUNT; i++) {
        if (pre.item[i].bytes != m.item[i].bytes)
            fprintf(stderr, "     %s: pre-create %llu, renderer %llu\n", m.item[i].name,
                    (unsigned long long)pre.item[i].bytes, (unsigned long long)m.item[i].bytes);
        CHECK(pre.item[i].bytes == m.item[i].bytes); /* a square light at the full budget */
        /* every item is in use here but the incremental re-march's copy (not with refinement) */
        CHECK(i == ALVIS_MEMORY_GBUFFER_PREV || i == ALVIS_MEMORY_MULTIRES ? m.item[i].bytes == 0
                                                                           : m.item[i].bytes > 0);
    }
    CHECK(m.bytes == pre.bytes && !m.dropped && st.memory_dropped == 0 && m.fits);
    CHECK(m.scene_bytes > 0);
    CHECK(alvis_renderer_gpu_bytes(r) == m.bytes + m.scene_bytes);
    printf("     %dx%d: %llu bytes (%.1f a pixel) + scene %llu = gpu_bytes %llu\n", W, H,
           (unsigned long long)m.bytes, m.bytes_per_pixel, (unsigned long long)m.scene_bytes,
           (unsigned long long)alvis_renderer_gpu_bytes(r));
    /* a new size: the plan and the objects follow */
    free(img);
    img = render(r, W / 2, H / 2, NULL);
    CHECK(img != NULL);
    CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK && m.width == W / 2);
    plan_matches_gl(r, &m);
    CHECK(alvis_renderer_gpu_bytes(r) == m.bytes + m.scene_bytes);
    free(img);
    alvis_renderer_destroy(r);
    /* without refinement and kept factors (the default): the incremental re-march's second
     * bits and G-buffer hash, no factors */
    d.refine_steps = 0;
    d.flags = 0;
    CHECK(alvis_renderer_plan_bytes(&d, W, H, 1, &pre) == ALVIS_OK);
    r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    img = render(r, W, H, NULL);
    CHECK(img != NULL);
    CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK);
    CHECK(m.item[ALVIS_MEMORY_GBUFFER_PREV].bytes == 4ull * W * H && r->tg.tex_gprev);
    CHECK(m.item[ALVIS_MEMORY_GBUFFER_PREV].format == GL_R32UI);
    CHECK(m.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 0 && r->ga.kcache == 0);
    /* targets auto: RGBA16F (llvmpipe renders them) */
    CHECK(m.targets == ALVIS_TARGETS_HALF && m.item[ALVIS_MEMORY_GATHER].format == GL_RGBA16F);
    CHECK(m.item[ALVIS_MEMORY_VIS_BITS2].bytes > 0 && r->tg.tex_vis[1]);
    for (int i = 0; i < ALVIS_MEMORY_ITEM_COUNT; i++) CHECK(pre.item[i].bytes == m.item[i].bytes);
    plan_matches_gl(r, &m);
    CHECK(alvis_renderer_gpu_bytes(r) == m.bytes + m.scene_bytes);
    free(img);
    alvis_renderer_destroy(r);
}

/* The multiresolution gather's targets are in the plan (before create too), GL holds exactly
 * them, and gpu_bytes counts them; a new size follows. */
static void test_multires_bytes(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.multires = 2;
    d.voxel_res = 64;
    alvis_memory_plan pre, m;
    CHECK(alvis_renderer_plan_bytes(&d, W, H, 1, &pre) == ALVIS_OK);
    CHECK(pre.item[ALVIS_MEMORY_MULTIRES].bytes > 0);
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (!r) return;
    for (int k = 0; k < 2; k++) {
        int w = k ? W / 2 + 1 : W, h = k ? H / 2 + 1 : H; /* (odd sizes: the ceil rule) */
        float *img = render(r, w, h, NULL);
        CHECK(img != NULL);
        free(img);
        CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK && m.width == w);
        plan_matches_gl(r, &m);
        if (!k) CHECK(m.item[ALVIS_MEMORY_MULTIRES].bytes == pre.item[ALVIS_MEMORY_MULTIRES].bytes);
        CHECK(alvis_renderer_gpu_bytes(r) == m.bytes + m.scene_bytes);
        printf("     multires 2, %dx%d: %llu bytes of levels and lists\n", w, h,
               (unsigned long long)m.item[ALVIS_MEMORY_MULTIRES].bytes);
    }
    alvis_renderer_destroy(r);
}

/* Many lights (issue 19): the 64-light ceiling (9 dark) and a 3 x 3 wall. The factor cache
 * and the bits follow the pixel's subset over all lights (not lights x a subset each), the
 * Lights block (4 KB) and the merged VPLs' block are counted in the scene's bytes, and the
 * plan is still exactly what GL holds. */
static void test_many_lights(void) {
    for (int k = 0; k < 2; k++) {
        alvis_scene *s = k ? wall_scene(3, 3, 0) : ceiling_scene();
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.vpls = 256; /* 16 subsets of 16 (the default before issue 15; 128 since), factors kept */
        d.flags = ALVIS_FLAG_KEEP_FACTORS;
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) return;
        CHECK(alvis_renderer_set_camera(r, &s->camera) == ALVIS_OK);
        float *img = render(r, W, H, NULL);
        CHECK(img != NULL);
        alvis_memory_plan m, pre;
        CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK);
        plan_matches_gl(r, &m);
        int most = r->vpl.subset_most;
        printf("     %u lights: a subset holds at most %d VPLs, vis factors %llu bytes\n",
               (unsigned)s->light_count, most,
               (unsigned long long)m.item[ALVIS_MEMORY_VIS_FACTORS].bytes);
        CHECK(most >= 1 && most <= 16);
        CHECK(m.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 4ull * W * H * (uint64_t)most);
        CHECK(m.item[ALVIS_MEMORY_VIS_BITS].format == GL_R16UI); /* 16 bits: the whole subset */
        CHECK(gl_buf_bytes(r->vpl.ubo_lights) == ALVIS_GLES_LIGHTS_BLOCK_BYTES);
        CHECK(gl_buf_bytes(r->vpl.ubo_merged) == r->vpl.merged_bytes);
        CHECK(alvis_renderer_gpu_bytes(r) == m.bytes + m.scene_bytes);
        /* the pre-create query for as many lights: the same bits and a bound on the factors */
        CHECK(alvis_renderer_plan_bytes(&d, W, H, (int)s->light_count, &pre) == ALVIS_OK);
        CHECK(pre.item[ALVIS_MEMORY_VIS_BITS].format == m.item[ALVIS_MEMORY_VIS_BITS].format);
        CHECK(pre.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 4ull * W * H * 16);
        CHECK(m.item[ALVIS_MEMORY_VIS_FACTORS].bytes <= pre.item[ALVIS_MEMORY_VIS_FACTORS].bytes);
        free(img);
        alvis_renderer_destroy(r);
    }
}

/* Renders two frames at a budget (the light's content set before each: the second is one the
 * visibility cache serves) and checks the images against the CPU path; returns the dropped
 * bits (-1 on a failure) and the plan. */
static int budget_render(const alvis_scene *s, uint64_t budget, unsigned flags,
                         alvis_memory_plan *m) {
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.gpu_budget = budget;
    d.flags = flags;
    alvis_renderer *r = make(s, &d);
    if (!r) return -1;
    alvis_frame_stats st;
    int dropped = -1;
    /* the scene's own light (no image): 1 x 1, then 2 x 2 texels of 1 */
    float one[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
    for (int f = 0; f < 2; f++) {
        CHECK(alvis_renderer_set_light_pixels(r, 0, one, 1 + f, 1 + f) == ALVIS_OK);
        float *img = render(r, W, H, &st);
        CHECK(img != NULL);
        if (!img) break;
        /* the CPU path at the grid the plan chose (the budget may lower it) */
        alvis_memory_plan now;
        alvis_renderer_desc dc = d;
        if (alvis_renderer_memory_plan(r, &now) == ALVIS_OK && now.voxel_res) dc.voxel_res = now.voxel_res;
        CHECK(gles_vs_cpu(s, &dc, img, W, H, f ? "budget, second frame" : "budget, first frame"));
        free(img);
        dropped = (int)st.memory_dropped;
        if (f) CHECK(st.vis_cached == !(st.memory_dropped & ALVIS_MEMORY_DROPPED_VIS_CACHE));
    }
    CHECK(alvis_renderer_memory_plan(r, m) == ALVIS_OK);
    CHECK(alvis_renderer_gpu_bytes(r) == m->bytes + m->scene_bytes && m->fits);
    /* the grid as planned: its buffers as GL holds them, its resolution in the stats */
    CHECK(gl_buf_bytes(r->vox.ssbo) + gl_buf_bytes(r->vox.ssbo_static) +
              gl_buf_bytes(r->vox.levels.ssbo) == m->voxel_bytes);
    CHECK(st.voxel_res[0] == m->voxel_res || st.voxel_res[1] == m->voxel_res ||
          st.voxel_res[2] == m->voxel_res);
    CHECK(!budget || alvis_renderer_gpu_bytes(r) <= budget);
    printf("     budget %llu: dropped %d, gpu_bytes %llu\n", (unsigned long long)budget, dropped,
           (unsigned long long)alvis_renderer_gpu_bytes(r));
    alvis_renderer_destroy(r);
    return dropped;
}

static void test_budget(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_memory_plan m, b;
    CHECK(budget_render(s, 0, 0, &m) == 0);
    uint64_t all = m.bytes + m.scene_bytes, scene = m.scene_bytes;
    uint64_t ff = m.item[ALVIS_MEMORY_F_FACTORS].bytes, fl = m.item[ALVIS_MEMORY_F_LIST].bytes;
    /* the incremental re-march's second bits and G-buffer hash */
    uint64_t ic = m.item[ALVIS_MEMORY_VIS_BITS2].bytes + m.item[ALVIS_MEMORY_GBUFFER_PREV].bytes;
    CHECK(ff > 0 && fl > 0 && ic > 0 && m.item[ALVIS_MEMORY_VIS_FACTORS].bytes == 0);
    /* room for everything: nothing dropped */
    CHECK(budget_render(s, all, 0, &b) == 0 && b.bytes == m.bytes);
    /* one byte short: the F factors go, the visibility cache stays */
    CHECK(budget_render(s, all - 1, 0, &b) == (int)ALVIS_MEMORY_DROPPED_F_FACTORS);
    CHECK(b.bytes == m.bytes - ff);
    /* then the incremental copies; the cache (the bits) stays: the second frame is cached */
    CHECK(budget_render(s, all - ff - 1, 0, &b) ==
          (int)(ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL));
    CHECK(b.bytes == m.bytes - ff - ic && b.bytes == m.required + fl);
    /* then the F list: the filter evaluates F itself */
    CHECK(budget_render(s, m.required + fl + scene - 1, 0, &b) ==
          (int)(ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL |
                ALVIS_MEMORY_DROPPED_F_LIST));
    CHECK(b.bytes == m.required && b.targets == ALVIS_TARGETS_HALF);
    /* kept factors go with the rest of the visibility cache (every frame marches) */
    alvis_memory_plan k;
    CHECK(budget_render(s, 0, ALVIS_FLAG_KEEP_FACTORS, &k) == 0);
    uint64_t vf = k.item[ALVIS_MEMORY_VIS_FACTORS].bytes;
    CHECK(vf > 0 && k.bytes == m.bytes + vf);
    CHECK(budget_render(s, k.bytes + scene - ff - ic - 1, ALVIS_FLAG_KEEP_FACTORS, &b) ==
          (int)(ALVIS_MEMORY_DROPPED_F_FACTORS | ALVIS_MEMORY_DROPPED_INCREMENTAL |
                ALVIS_MEMORY_DROPPED_VIS_CACHE));
    CHECK(b.bytes == m.required + fl);
    /* then the grid: 4 KB short of the size without caches at 512 voxels (the first frame's
     * 1 x 1 light texture is 48 bytes less than the second's 2 x 2: both frames short), the
     * largest grid at which the size fits (480: every cache kept, the grid 3 MB smaller), the
     * image the CPU path's at 480 voxels, the second frame cached */
    CHECK(m.voxel_res == 512 && m.voxel_bytes > 0 && m.voxel_bytes < scene);
    CHECK(budget_render(s, m.required + scene - 4096, 0, &b) == (int)ALVIS_MEMORY_DROPPED_VOXEL_RES);
    CHECK(b.voxel_res == 512 - ALVIS_VOXEL_RES_BUDGET_STEP && b.voxel_bytes < m.voxel_bytes);
    CHECK(b.bytes == m.bytes && b.scene_bytes == scene - m.voxel_bytes + b.voxel_bytes);
    printf("     grid lowered to %d voxels: %llu bytes (at 512: %llu)\n", b.voxel_res,
           (unsigned long long)b.voxel_bytes, (unsigned long long)m.voxel_bytes);
    /* one byte short: the first frame (its 1 x 1 light texture 48 bytes less) fits at 512
     * voxels, the second is lowered to 480 at the same size: it voxelizes again and marches
     * (the cached bits were the 512-voxel grid's), the CPU path's image at 480 */
    {
        alvis_renderer_desc dl;
        memset(&dl, 0, sizeof dl);
        dl.gpu_budget = m.required + scene - 1;
        alvis_renderer *r = make(s, &dl);
        CHECK(r != NULL);
        float one[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
        for (int f = 0; r && f < 2; f++) {
            CHECK(alvis_renderer_set_light_pixels(r, 0, one, 1 + f, 1 + f) == ALVIS_OK);
            alvis_frame_stats st;
            float *img = render(r, W, H, &st);
            alvis_memory_plan now;
            CHECK(img && alvis_renderer_memory_plan(r, &now) == ALVIS_OK);
            CHECK(now.voxel_res == (f ? 480 : 512) && st.voxelized == 1 && st.vis_cached == 0);
            dl.voxel_res = now.voxel_res;
            CHECK(img && gles_vs_cpu(s, &dl, img, W, H, f ? "grid lowered at frame 2" : "grid 512 at frame 1"));
            dl.voxel_res = 0;
            free(img);
        }
        alvis_renderer_destroy(r);
    }
    /* under what the size needs without caches and without the grid: refused, nothing of the
     * size made, nor a grid */
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.gpu_budget = m.required + scene - m.voxel_bytes - 1;
    alvis_renderer *r = make(s, &d);
    CHECK(r != NULL);
    if (r) {
        float one[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}; /* the light textures as above */
        CHECK(alvis_renderer_set_light_pixels(r, 0, one, 1, 1) == ALVIS_OK);
        CHECK(alvis_renderer_set_light_pixels(r, 0, one, 2, 2) == ALVIS_OK);
        alvis_frame_stats st;
        CHECK(alvis_renderer_render(r, 0, 0, 0, W, H, &st) == ALVIS_E_LIMIT);
        const char *e = alvis_renderer_last_error(r);
        printf("     refused: %s\n", e);
        CHECK(strstr(e, "budget") != NULL && strstr(e, "64x48") != NULL);
        CHECK(strstr(e, "voxel grid at 128") != NULL); /* the lowest grid tried */
        CHECK(r->tg.fbo_g == 0 && r->tg.ssbo_flist == 0 && r->ga.kcache == 0);
        CHECK(r->vox.ssbo == 0 && r->vox.levels.ssbo == 0); /* refused before voxelizing */
        CHECK(alvis_renderer_gpu_bytes(r) == alvis_gles__scene_bytes(r));
        CHECK(glGetError() == GL_NO_ERROR);
        alvis_renderer_destroy(r);
    }
}

/* The kiosk case: the default preset (512 voxels) at 1920x1080 in a budget of 128 MB.
 * The size with every cache dropped (114 MB) and the 512-voxel grid with its levels (18 MB)
 * are over, so the budget's last step lowers the grid to the largest resolution that fits (the
 * pre-create query for the scene says so first, to the byte). The renderer first draws a small
 * frame at 512 voxels, so the 1080p frames lower the grid of an existing scene; a small frame
 * after them gets the 512-voxel grid back (the first small frame's image again). Holds at most
 * the budget, and renders the image an unbudgeted renderer renders at the lowered grid (a
 * cached frame; that renderer is checked against the CPU path at 64x48 above): the drops
 * change the cost and the grid, nothing else. */
static void test_budget_1080p(void) {
    enum { BW = 1920, BH = 1080 };
    alvis_scene *s = build_scene(1, 4.0f);
    alvis_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.gpu_budget = 128000000;
    alvis_memory_plan pre, m;
    CHECK(alvis_renderer_plan_scene(&d, BW, BH, s, &pre) == ALVIS_OK && pre.fits);
    CHECK(pre.dropped & ALVIS_MEMORY_DROPPED_VOXEL_RES);
    CHECK(pre.voxel_res >= 256 && pre.voxel_res < 512 && pre.bytes + pre.voxel_bytes <= 128000000);
    printf("     pre-create, 1080p in 128 MB: %.1f MB + grid %.1f MB at %d voxels, dropped 0x%x\n",
           pre.bytes / 1e6, pre.voxel_bytes / 1e6, pre.voxel_res, pre.dropped);
    float *img[2] = {NULL, NULL}, *small[2] = {NULL, NULL};
    float one[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
    for (int k = 0; k < 2; k++) {
        /* k 0: no budget at the lowered grid (its levels, as the budgeted renderer keeps its
         * own from 512 voxels); k 1: the default preset in 128 MB */
        d.gpu_budget = k ? 128000000 : 0;
        d.voxel_res = k ? 0 : pre.voxel_res;
        d.flags = k || pre.voxel_res >= ALVIS_GLES_LEVELS_MIN_RES ? 0 : ALVIS_FLAG_HIER_MARCH;
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) return;
        alvis_frame_stats st;
        if (k) {
            small[0] = render(r, W, H, &st);
            CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK && m.voxel_res == 512 && !m.dropped);
        }
        for (int f = 0; f < 2; f++) {
            CHECK(alvis_renderer_set_light_pixels(r, 0, one, 1 + f, 1 + f) == ALVIS_OK);
            free(img[k]);
            img[k] = render(r, BW, BH, &st);
            CHECK(img[k] != NULL);
        }
        CHECK(st.memory_dropped == (k ? pre.dropped : 0u));
        CHECK(st.vis_cached == !(st.memory_dropped & ALVIS_MEMORY_DROPPED_VIS_CACHE));
        CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK);
        printf("     1080p, budget %s: %.1f MB (%.1f bytes a pixel + scene %.1f MB, grid %d voxels "
               "%.1f MB), dropped 0x%x\n",
               k ? "128 MB" : "none", alvis_renderer_gpu_bytes(r) / 1e6, m.bytes_per_pixel,
               m.scene_bytes / 1e6, m.voxel_res, m.voxel_bytes / 1e6, m.dropped);
        CHECK(m.voxel_res == pre.voxel_res);
        CHECK(st.voxel_res[0] == m.voxel_res || st.voxel_res[2] == m.voxel_res);
        if (k) {
            CHECK(alvis_renderer_gpu_bytes(r) <= 128000000 && m.fits);
            /* the query before create said as much */
            CHECK(m.bytes == pre.bytes && m.voxel_bytes == pre.voxel_bytes && m.dropped == pre.dropped);
            /* back to the small size: the whole grid again, the first small frame's image */
            CHECK(alvis_renderer_set_light_pixels(r, 0, one, 1, 1) == ALVIS_OK);
            small[1] = render(r, W, H, &st);
            CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK && m.voxel_res == 512 && !m.dropped);
            CHECK(small[0] && small[1] && !memcmp(small[0], small[1], (size_t)W * H * 12));
        } else {
            CHECK(m.bytes_per_pixel <= 96.0); /* the target */
        }
        alvis_renderer_destroy(r);
    }
    double worst = 0;
    for (size_t i = 0; img[0] && img[1] && i < (size_t)BW * BH * 3; i++) {
        double e = fabs((double)img[1][i] - (double)img[0][i]) / (fabs((double)img[0][i]) + 1e-4);
        if (e > worst) worst = e;
    }
    printf("     1080p in 128 MB against no budget at %d voxels: worst relative difference %.2g\n",
           pre.voxel_res, worst);
    CHECK(img[0] && img[1] && worst <= 1e-3);
    free(img[0]);
    free(img[1]);
    free(small[0]);
    free(small[1]);
}

/* The factors computed again (the default) against kept ones (ALVIS_FLAG_KEEP_FACTORS), in the
 * frame that writes the bits and a cached one, both against the CPU path: the scene's light
 * has a slab 5 cm under its edge, so cached frames take the near-field integral (k_near) for
 * some pairs as well as the point term. */
static void test_factors_recomputed(void) {
    tsb_reset();
    int fl = tsb_material(0.8f, 0.8f, 0.8f, 0, 0, 0, 0);
    int li = tsb_material(1, 1, 1, 4, 4, 4, 0);
    int ob = tsb_material(0.6f, 0.5f, 0.4f, 0, 0, 0, 0);
    const float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    tsb_quad(fl, f0, f1, f3);
    const float l0[3] = {-0.5f, 2, -0.5f}, l1[3] = {0.5f, 2, -0.5f}, l3[3] = {-0.5f, 2, 0.5f};
    tsb_quad(li, l0, l1, l3);
    const float lo[3] = {0.3f, 1.8f, -0.3f}, hi[3] = {0.9f, 1.95f, 0.3f};
    tsb_box(ob, lo, hi);
    const float eye[3] = {0, 3.2f, 3.8f}, at[3] = {0, 0.8f, 0};
    tsb_look_at(eye, at, 0.9f);
    alvis_scene *s = tsb_finish();
    /* the ratio estimator and the paper's filter (fast: S itself, not only S / U, so a wrong
     * factor shows in full) */
    for (int q = 0; q < 2; q++) {
    float *img[2][2] = {{NULL, NULL}, {NULL, NULL}};
    float one[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
    for (int k = 0; k < 2; k++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.quality = q ? ALVIS_QUALITY_FAST : ALVIS_QUALITY_DEFAULT;
        d.flags = k ? ALVIS_FLAG_KEEP_FACTORS : 0;
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) return;
        for (int f = 0; f < 2; f++) {
            alvis_frame_stats st;
            CHECK(alvis_renderer_set_light_pixels(r, 0, one, 1 + f, 1 + f) == ALVIS_OK);
            img[k][f] = render(r, W, H, &st);
            CHECK(img[k][f] != NULL && st.vis_cached == f);
            char what[64];
            snprintf(what, sizeof what, "%s factors, %s frame", k ? "kept" : "computed",
                     f ? "cached" : "first");
            CHECK(img[k][f] && gles_vs_cpu(s, &d, img[k][f], W, H, what));
        }
        alvis_memory_plan m;
        CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK);
        CHECK((m.item[ALVIS_MEMORY_VIS_FACTORS].bytes > 0) == k && (r->ga.kcache != 0) == k);
        alvis_renderer_destroy(r);
    }
    double worst = 0;
    for (size_t i = 0; img[0][1] && img[1][1] && i < (size_t)W * H * 3; i++) {
        double e = fabs((double)img[0][1][i] - (double)img[1][1][i]) / (fabs((double)img[1][1][i]) + 1e-4);
        if (e > worst) worst = e;
    }
    printf("     cached frame, computed against kept factors: worst relative difference %.2g\n", worst);
    CHECK(worst <= 1e-4);
    for (int k = 0; k < 2; k++)
        for (int f = 0; f < 2; f++) free(img[k][f]);
    }
}

/* Slats 3 cm wide, 3 cm apart, under the light, seen against the background: most pixels'
 * F samples include a background one, so F is evaluated there, not interpolated. */
static alvis_scene *slats_scene(void) {
    tsb_reset();
    int li = tsb_material(1, 1, 1, 4, 4, 4, 0);
    int ob = tsb_material(0.6f, 0.5f, 0.4f, 0, 0, 0, 0);
    const float l0[3] = {-0.5f, 2, -0.5f}, l1[3] = {0.5f, 2, -0.5f}, l3[3] = {-0.5f, 2, 0.5f};
    tsb_quad(li, l0, l1, l3);
    for (int i = 0; i < 50; i++) {
        const float lo[3] = {-2.0f, 0.78f, -1.5f + 0.06f * (float)i};
        const float hi[3] = {2.0f, 0.8f, -1.47f + 0.06f * (float)i};
        tsb_box(ob, lo, hi);
    }
    const float eye[3] = {0, 1.9f, 2.2f}, at[3] = {0, 0.8f, 0};
    tsb_look_at(eye, at, 0.9f);
    return tsb_finish();
}

/* The F list's bound (an 8th of the pixels, at least 8192): at 320x240 the slats list more
 * pixels than its 9598 entries, so the plain filter draws the image again; the image is the
 * one with F evaluated in the filter everywhere (ALVIS_FLAG_F_IN_FILTER, no list); the test
 * scene at 64x48 (room for every pixel) too. */
static void test_f_list_overflow(void) {
    static const int sz[2][2] = {{320, 240}, {64, 48}};
    for (int k = 0; k < 2; k++) {
        alvis_scene *s = k ? build_scene(1, 4.0f) : slats_scene();
        int w = sz[k][0], h = sz[k][1];
        float *img[2] = {NULL, NULL};
        uint32_t listed[2] = {0, 0};
        for (int m = 0; m < 2; m++) {
            alvis_renderer_desc d;
            memset(&d, 0, sizeof d);
            d.flags = ALVIS_FLAG_PROFILE | (m ? ALVIS_FLAG_F_IN_FILTER : 0);
            alvis_renderer *r = make(s, &d);
            CHECK(r != NULL);
            if (!r) return;
            alvis_frame_stats st;
            img[m] = render(r, w, h, &st);
            CHECK(img[m] != NULL);
            listed[m] = st.f_listed;
            alvis_memory_plan pl;
            CHECK(alvis_renderer_memory_plan(r, &pl) == ALVIS_OK);
            if (!m) CHECK(pl.item[ALVIS_MEMORY_F_LIST].bytes == 32 + 16 * alvis_gles__f_list_capacity(w, h, 1));
            alvis_renderer_destroy(r);
        }
        uint64_t cap = alvis_gles__f_list_capacity(w, h, 1);
        double worst = 0;
        for (size_t i = 0; img[0] && img[1] && i < (size_t)w * h * 3; i++) {
            double e = fabs((double)img[0][i] - (double)img[1][i]) / (fabs((double)img[1][i]) + 1e-4);
            if (e > worst) worst = e;
        }
        printf("     %dx%d: %u listed of %llu entries; against F in the filter: worst relative "
               "difference %.2g\n", w, h, listed[0], (unsigned long long)cap, worst);
        CHECK(listed[1] == 0);
        if (k == 0) CHECK(listed[0] == cap); /* full: the overflow path ran */
        else CHECK(listed[0] > 0 && listed[0] < cap);
        CHECK(img[0] && img[1] && worst <= 1e-5);
        free(img[0]);
        free(img[1]);
    }
}

/* RGBA16F targets: the CPU path's image within the GLES-vs-CPU tolerance, in those formats. */
static void test_half_targets(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    for (int q = 0; q < 2; q++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.targets = ALVIS_TARGETS_HALF;
        d.quality = q ? ALVIS_QUALITY_FAST : ALVIS_QUALITY_DEFAULT;
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) continue;
        float *img = render(r, W, H, NULL);
        CHECK(img && gles_vs_cpu(s, &d, img, W, H, q ? "half targets, fast" : "half targets"));
        alvis_memory_plan m;
        CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK && m.targets == ALVIS_TARGETS_HALF);
        CHECK(m.item[ALVIS_MEMORY_GATHER].format == GL_RGBA16F);
        plan_matches_gl(r, &m);
        free(img);
        alvis_renderer_destroy(r);
    }
}

/* The passes that add by blending, in RGBA16F: the gather split into passes (1536 VPLs at
 * every pixel) and F summed over merged-VPL chunks (16384 VPLs: 4096 merged, 4 chunks). */
static void test_half_blending(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    for (int c = 0; c < 2; c++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.targets = ALVIS_TARGETS_HALF;
        d.vpls = c ? 16384 : 1536;
        /* 128 voxels (the default before issue 15): at the presets' 512 the hierarchical
         * march's bound leaves few VPLs a pass, so 1536 a pixel take many more passes added in
         * half floats, and the bias measured -0.71% against the CPU (over the 0.5% tolerance;
         * -0.24% at 128) */
        d.voxel_res = 128;
        if (!c) d.tile_w = d.tile_h = 1;
        d.flags = ALVIS_FLAG_NO_SKIP | ALVIS_FLAG_NO_COARSE; /* (classes only skip steps) */
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) continue;
        float *img = render(r, 32, 24, NULL);
        CHECK(img && gles_vs_cpu(s, &d, img, 32, 24, c ? "half, 16384 VPLs" : "half, 1536 VPLs a pixel"));
        if (c) CHECK(r->vpl.f_chunks > 1);
        else CHECK(r->ga.passes > 1);
        free(img);
        alvis_renderer_destroy(r);
    }
}

/* targets auto by the gather's passes (ALVIS_GATHER_PASSES_FLOAT): the default's one pass
 * takes RGBA16F; 4096 VPLs (256 a subset of the 4 x 4 tile) at 512 voxels take many passes,
 * so RGBA32F, as the plan says and GL holds, the image the CPU path's (in halves those passes'
 * sum drifts low: tests/bench/measure_half_passes). The ratio estimator's F list is on, so the
 * fallback's program writes the output image in the plan's format. */
static void test_auto_many_passes(void) {
    alvis_scene *s = build_scene(1, 4.0f);
    for (int c = 0; c < 2; c++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.vpls = c ? 4096 : 0;
        alvis_memory_plan pre, m;
        CHECK(alvis_renderer_plan_scene(&d, W, H, s, &pre) == ALVIS_OK);
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) continue;
        alvis_frame_stats st;
        float *img = render(r, W, H, &st);
        CHECK(img && gles_vs_cpu(s, &d, img, W, H, c ? "auto, 4096 VPLs" : "auto, default"));
        CHECK(alvis_renderer_memory_plan(r, &m) == ALVIS_OK);
        printf("     auto, %d VPLs: %d gather passes, %s targets (pre-create: %d, %s)\n",
               st.vpls, m.gather_passes, m.targets == ALVIS_TARGETS_FLOAT ? "float" : "half",
               pre.gather_passes, pre.targets == ALVIS_TARGETS_FLOAT ? "float" : "half");
        CHECK(m.gather_passes == r->ga.passes && pre.gather_passes == m.gather_passes);
        CHECK(c ? m.gather_passes >= ALVIS_GATHER_PASSES_FLOAT : m.gather_passes == 1);
        const alvis_targets want = c ? ALVIS_TARGETS_FLOAT : ALVIS_TARGETS_HALF;
        CHECK(m.targets == want && pre.targets == want && m.bytes == pre.bytes);
        GLenum f = 0;
        gl_tex_bytes(r->tg.tex_out, &f);
        CHECK(f == (c ? GL_RGBA32F : GL_RGBA16F) && f == m.item[ALVIS_MEMORY_OUTPUT].format);
        /* the fallback's output image declared in that format (GLES wants them equal;
         * llvmpipe converts either way, so the image alone would not show it) */
        CHECK(r->tg.prog_half == (f == GL_RGBA16F));
        plan_matches_gl(r, &m);
        free(img);
        alvis_renderer_destroy(r);
    }
}

/* The strict 3.1 child: auto and half targets against the CPU path. */
static void test_strict_child(void) {
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    printf("     strict context: %s\n", (const char *)glGetString(GL_VERSION));
    CHECK(major == 3 && minor == 1);
    alvis_scene *s = build_scene(1, 4.0f);
    for (int t = 0; t < 2; t++) {
        alvis_renderer_desc d;
        memset(&d, 0, sizeof d);
        d.targets = t ? ALVIS_TARGETS_HALF : ALVIS_TARGETS_AUTO;
        alvis_renderer *r = make(s, &d);
        CHECK(r != NULL);
        if (!r) continue;
        float *img = render(r, W, H, NULL);
        CHECK(img && gles_vs_cpu(s, &d, img, W, H, t ? "3.1, half targets" : "3.1, auto targets"));
        free(img);
        alvis_renderer_destroy(r);
    }
}

static const char *self;

static void test_strict_31(void) {
    pid_t pid = fork();
    if (pid == 0) {
        setenv("MESA_GLES_VERSION_OVERRIDE", "3.1", 1);
        execl(self, self, "--strict", (char *)NULL);
        _exit(127);
    }
    int status = 0;
    CHECK(pid > 0 && waitpid(pid, &status, 0) == pid);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

int main(int argc, char **argv) {
    char err[256];
    self = argv[0];
    int strict = argc > 1 && !strcmp(argv[1], "--strict");
    if (alvis_context_create(ALVIS_CONTEXT_EGL_SURFACELESS, &ctx, err, sizeof err) != ALVIS_OK) {
        printf("SKIP gles: %s\n", err);
        TEST_MAIN_END();
    }
    if (strict) {
        RUN(test_strict_child);
    } else {
        RUN(test_plan_is_allocation);
        RUN(test_multires_bytes);
        RUN(test_many_lights);
        RUN(test_budget);
        RUN(test_budget_1080p);
        RUN(test_factors_recomputed);
        RUN(test_f_list_overflow);
        RUN(test_half_targets);
        RUN(test_half_blending);
        RUN(test_auto_many_passes);
        fflush(stdout);
        RUN(test_strict_31);
    }
    alvis_context_destroy(ctx);
    TEST_MAIN_END();
}
