/* alvis gles: the voxel grid (GPU voxelizers; the static meshes' voxels kept while only
 * dynamic meshes move) and the coarse classes (core on the CPU, over threads, from a readback). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>
#include <cglm/cglm.h>
#include <pthread.h>
#include <unistd.h>

#include "gl_util.h"
#include "renderer_internal.h"

static int identity(const float *m) {
    static const float id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    return !memcmp(m, id, sizeof id);
}

int alvis_gles__grid_res(const alvis_renderer *r) { return r->vox.res > 0 ? r->vox.res : r->p.voxel_res; }

/* (the memory plan asks it at each resolution it tries: r as const void *) */
void alvis_gles__grid_bounds(const void *rv, int res, float bmin[3], float bmax[3]) {
    const alvis_renderer *r = rv;
    memcpy(bmin, r->sc.bounds_min, 12);
    memcpy(bmax, r->sc.bounds_max, 12);
    /* the scene's cell: a moved mesh within half of it past the scene's bounds is still inside
     * the grid (its padding is a cell), so the grid stays as it is (h-incr: a ball rolling on
     * the floor, its bounds a rounding below it, moved the whole grid every frame); further
     * out the bounds grow in steps of 4 cells, so small moves keep the grid */
    float e = 0.0f;
    for (int k = 0; k < 3; k++) e = fmaxf(e, bmax[k] - bmin[k]);
    float cell = e / (float)(res - 2 * ALVIS_VOXEL_PAD_CELLS), step = 4.0f * cell;
    float smin[3], smax[3];
    memcpy(smin, bmin, 12);
    memcpy(smax, bmax, 12);
    for (uint32_t m = 0; m < r->sc.mesh_count; m++) {
        const alvis_gles_mesh *gm = &r->sc.meshes[m];
        if (identity(gm->transform) || !gm->has_box) continue;
        float lo[3], hi[3];
        alvis_gles__mesh_bounds(gm, gm->transform, lo, hi);
        for (int k = 0; k < 3; k++) {
            if (lo[k] < smin[k] - 0.5f * cell)
                bmin[k] = fminf(bmin[k], smin[k] - step * ceilf((smin[k] - lo[k]) / step));
            if (hi[k] > smax[k] + 0.5f * cell)
                bmax[k] = fmaxf(bmax[k], smax[k] + step * ceilf((hi[k] - smax[k]) / step));
        }
    }
}

/* Voxelizes the occluder triangles [first, first + count) into buf (ORed into what it holds). */
static void voxelize_range(alvis_renderer *r, GLuint buf, uint32_t first, uint32_t count) {
    const alvis_voxel_grid *g = &r->vox.grid;
    int use_xf = 0;
    for (uint32_t m = 0; m < r->sc.mesh_count; m++)
        if (!identity(r->sc.meshes[m].transform)) use_xf = 1;
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r->sc.ssbo_tris);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, r->sc.ssbo_mesh_xf);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, buf);
    const alvis_gles_program *p = &r->prog[r->use_fragment_voxelizer ? ALVIS_GLES_P_VOX_FS : ALVIS_GLES_P_VOX_CS];
    glUseProgram(p->id);
    glUniform3fv(ALVIS_UNI(p, u_vox_origin), 1, g->origin);
    glUniform1f(ALVIS_UNI(p, u_vox_inv_cell), g->inv_cell);
    glUniform3i(ALVIS_UNI(p, u_vox_res), g->res[0], g->res[1], g->res[2]);
    glUniform1i(ALVIS_UNI(p, u_use_xf), use_xf);
    glUniform1i(ALVIS_UNI(p, u_vox_thin), g->thin);
    if (count) {
        if (r->use_fragment_voxelizer) {
            GLuint fbo;
            glUniform1i(ALVIS_UNI(p, u_tri_first), (GLint)first);
            glGenFramebuffers(1, &fbo);
            glBindFramebuffer(GL_FRAMEBUFFER, fbo);
            glFramebufferParameteri(GL_FRAMEBUFFER, GL_FRAMEBUFFER_DEFAULT_WIDTH, g->res[0]);
            glFramebufferParameteri(GL_FRAMEBUFFER, GL_FRAMEBUFFER_DEFAULT_HEIGHT, g->res[1]);
            glViewport(0, 0, g->res[0], g->res[1]);
            glDisable(GL_DEPTH_TEST);
            glDisable(GL_CULL_FACE);
            glBindVertexArray(r->empty_vao);
            glDrawArrays(GL_TRIANGLES, 0, (GLsizei)(count * 6));
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            glDeleteFramebuffers(1, &fbo);
        } else {
            glUniform1ui(ALVIS_UNI(p, u_tri_first), first);
            glUniform1ui(ALVIS_UNI(p, u_tri_count), count);
            glDispatchCompute((count + 63) / 64, 1, 1);
        }
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

alvis_status alvis_gles__inset_dirs(alvis_renderer *r, const alvis_scene *s, float **dirs) {
    *dirs = NULL;
    if (!r->p.voxel_inset || r->p.visibility != ALVIS_VISIBILITY_VOXEL || !s->vertex_count) return ALVIS_OK;
    size_t sb = alvis_inset_scratch_bytes(s);
    float *d = malloc((size_t)s->vertex_count * 3 * sizeof(float));
    float *th = malloc((s->mesh_count ? s->mesh_count : 1) * sizeof(float));
    void *scratch = malloc(sb ? sb : 1);
    uint32_t insets = 0;
    alvis_status st = d && th && scratch ? alvis_scene_inset_dirs(s, scratch, sb, d, th, &insets)
                                         : ALVIS_E_NO_MEMORY;
    free(scratch);
    if (st != ALVIS_OK || !insets) {
        free(d);
        free(th);
        return st == ALVIS_OK ? ALVIS_OK : alvis_gles__fail(r, st, "gles: scene: inset: %s", alvis_status_message(st));
    }
    free(r->sc.occ_thick);
    r->sc.occ_thick = th;
    *dirs = d;
    return ALVIS_OK;
}

/* ssbo_tris inset for grid g's cell: each vertex p - depth_m * m with its mesh's depth, the
 * expression of core's alvis_scene_inset_apply on the kept rest positions, so the CPU
 * voxelizer fed the same floats sets the same voxels */
static alvis_status inset_occluders(alvis_renderer *r, const alvis_voxel_grid *g) {
    size_t n = (size_t)r->sc.occluder_count * 12;
    if (!r->sc.occ_dirs || g->cell == r->sc.occ_cell || !n) return ALVIS_OK;
    float *tb = malloc(n * sizeof(float));
    if (!tb) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    for (size_t i = 0; i < n; i += 4) {
        uint32_t m = (uint32_t)r->sc.occ_rest[i + 3];
        float depth = m < r->sc.mesh_count ? alvis_inset_depth(r->sc.occ_thick[m], g->cell) : 0.0f;
        for (size_t c = 0; c < 3; c++) tb[i + c] = r->sc.occ_rest[i + c] - depth * r->sc.occ_dirs[i + c];
        tb[i + 3] = r->sc.occ_rest[i + 3];
    }
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->sc.ssbo_tris);
    glBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, (GLsizeiptr)(n * sizeof(float)), tb);
    free(tb);
    r->sc.occ_cell = g->cell; /* (a new cell is a new grid: the kept static voxels no longer match) */
    return ALVIS_OK;
}

static int same_grid(const alvis_voxel_grid *a, const alvis_voxel_grid *b) {
    return !memcmp(a->res, b->res, sizeof a->res) && !memcmp(a->origin, b->origin, sizeof a->origin) &&
           a->cell == b->cell && a->word_count == b->word_count && a->thin == b->thin;
}

/* The voxel grid. With dynamic meshes in the scene the static meshes' voxels are kept in a
 * buffer of their own; a frame where only dynamic meshes moved (and the grid's bounds held)
 * copies it and voxelizes the dynamic meshes' triangles on top: the same grid bit for bit as
 * voxelizing everything (voxelization ORs independent triangles). *count: triangles voxelized. */
static alvis_status grid_setup(const alvis_renderer *r, alvis_voxel_grid *g) {
    float bmin[3], bmax[3];
    int res = alvis_gles__grid_res(r);
    alvis_status st;
    alvis_gles__grid_bounds(r, res, bmin, bmax);
    st = alvis_voxel_grid_setup(bmin, bmax, res, NULL, 0, g);
    g->thin = r->p.voxel_thin != 0; /* (desc.flags applied by alvis_desc_params) */
    return st;
}

/* The kept static voxels are this frame's: the same grid and static transforms. */
int alvis_gles__voxels_static_match(const alvis_renderer *r) {
    alvis_voxel_grid g;
    if (!r->vox.static_valid || r->vox.static_serial != r->sc.static_serial) return 0;
    return grid_setup(r, &g) == ALVIS_E_CAPACITY && same_grid(&r->vox.static_grid, &g);
}

alvis_status alvis_gles__voxelize(alvis_renderer *r, alvis_gles_voxelize_mode mode, uint32_t *count) {
    alvis_voxel_grid g;
    alvis_status st = grid_setup(r, &g);
    if (st != ALVIS_E_CAPACITY)
        return alvis_gles__fail(r, st, "gles: voxel grid: %s", alvis_status_message(st));
    GLint max_ssbo = 0;
    glGetIntegerv(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_ssbo);
    if ((uint64_t)g.word_count * 4 > (uint64_t)(unsigned)max_ssbo)
        return alvis_gles__fail(r, ALVIS_E_LIMIT,
                                "gles: voxel grid of %zu words exceeds the SSBO limit (%d bytes)",
                                g.word_count, max_ssbo);
    if (!r->vox.cpu_words || r->vox.grid.word_count != g.word_count) {
        free(r->vox.cpu_words);
        r->vox.cpu_words = calloc(g.word_count, 4);
        if (!r->vox.cpu_words) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    } else {
        memset(r->vox.cpu_words, 0, g.word_count * 4);
    }
    g.words = r->vox.cpu_words;
    g.word_capacity = g.word_count;
    if ((st = inset_occluders(r, &g)) != ALVIS_OK) return st;
    r->vox.grid = g;
    r->vox.generation++; /* a classification of the grid before is stale */
    GLsizeiptr bytes = (GLsizeiptr)(g.word_count * 4);
    if (!r->vox.ssbo) glGenBuffers(1, &r->vox.ssbo);
    r->vox.bytes = (uint64_t)g.word_count * 4;
    uint32_t dyn_first = r->sc.occluder_static, dyn_count = r->sc.occluder_count - r->sc.occluder_static;
    if (!dyn_count) {
        /* no dynamic meshes: voxelize everything into the grid */
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vox.ssbo);
        glBufferData(GL_SHADER_STORAGE_BUFFER, bytes, r->vox.cpu_words, GL_DYNAMIC_DRAW);
        voxelize_range(r, r->vox.ssbo, 0, r->sc.occluder_count);
        *count = r->sc.occluder_count;
        return alvis_gles__check("gles: voxelize", r->err, sizeof r->err);
    }
    *count = dyn_count;
    if (mode != ALVIS_GLES_VOX_DYNAMIC) {
        if (!r->vox.ssbo_static) glGenBuffers(1, &r->vox.ssbo_static);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vox.ssbo_static);
        glBufferData(GL_SHADER_STORAGE_BUFFER, bytes, r->vox.cpu_words, GL_DYNAMIC_COPY);
        voxelize_range(r, r->vox.ssbo_static, 0, r->sc.occluder_static);
        r->vox.static_grid = g;
        r->vox.static_serial = r->sc.static_serial;
        r->vox.static_valid = 1;
        *count += r->sc.occluder_static;
    }
    r->vox.bytes *= 2;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vox.ssbo);
    glBufferData(GL_SHADER_STORAGE_BUFFER, bytes, NULL, GL_DYNAMIC_DRAW);
    glBindBuffer(GL_COPY_READ_BUFFER, r->vox.ssbo_static);
    glBindBuffer(GL_COPY_WRITE_BUFFER, r->vox.ssbo);
    glCopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, 0, 0, bytes);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    voxelize_range(r, r->vox.ssbo, dyn_first, dyn_count);
    return alvis_gles__check("gles: voxelize", r->err, sizeof r->err);
}

/* ---- the coarse classes, off the render thread ----
 * The frame the planner says classify maps the grid back (a few hundred KB) and starts a
 * worker thread on its own copy of everything it reads (grid, lights, parameters) and writes
 * (coarse flags, mask, classes); frames go on marching without classes. The start of each
 * later frame polls it (alvis_gles__classify_poll): a finished job of the current grid
 * (generation: voxelizations so far) has its classes uploaded, one of an older grid is
 * discarded. The worker splits the cells over the cores but one (the frames drawn meanwhile
 * keep it), in slices, and stops between slices when destroy (or a newer job) cancels it.
 * (Idle priority was tried: on a loaded CPU renderer the job then never finished.) */
typedef struct alvis_gles_classify_job {
    pthread_t th;
    int threaded;
    pthread_mutex_t mu;
    int done, cancel; /* under mu */
    uint64_t generation;
    alvis_voxel_grid grid; /* words: this job's copy */
    alvis_coarse_grid coarse;
    uint8_t *flags, *mask;
    uint32_t *classes;
    size_t cells, class_words, unocc, masked;
    alvis_light lights[ALVIS_GLES_MAX_LIGHTS];
    uint32_t light_count, cluster_count;
    int kx, ky, factor;
    float eps;
    int background; /* off the render thread: one core left to the frames */
    alvis_status st;
} classify_job;

typedef struct range_job {
    classify_job *j;
    size_t begin, end, unocc;
    alvis_status st;
} range_job;

/* A worker with a stack of its own size: core's classification keeps ~64 KiB of pyramids and
 * candidate lists on the stack (core/coarse_classify.c), more than some libcs' default thread stack
 * (musl: 128 KiB, with the rest of the call chain). 1 if started. */
static int spawn(pthread_t *th, void *(*fn)(void *), void *arg) {
    pthread_attr_t a;
    int ok;
    if (pthread_attr_init(&a) != 0) return 0;
    pthread_attr_setstacksize(&a, (size_t)1 << 20);
    ok = pthread_create(th, &a, fn, arg) == 0;
    pthread_attr_destroy(&a);
    return ok;
}

static int cancelled(classify_job *j) {
    pthread_mutex_lock(&j->mu);
    int c = j->cancel;
    pthread_mutex_unlock(&j->mu);
    return c;
}

/* a split point c must make c * cluster_count a multiple of 16 (neighbouring pairs share
 * 32-bit class words) */
static size_t aligned(const classify_job *j, size_t c) {
    while (c < j->cells && (c * j->cluster_count) % 16) c++;
    return c;
}

static void *range_run(void *arg) {
    range_job *q = arg;
    classify_job *j = q->j;
    size_t slice = (q->end - q->begin) / 16 + 1;
    for (size_t c = q->begin; c < q->end && q->st == ALVIS_OK;) {
        size_t e = aligned(j, c + slice);
        if (e > q->end) e = q->end;
        size_t u = 0;
        if (cancelled(j)) {
            q->st = ALVIS_E_ARGUMENT; /* (discarded) */
            break;
        }
        q->st = alvis_coarse_classify_range(&j->grid, &j->coarse, j->lights, j->light_count, j->kx,
                                            j->ky, j->eps, j->mask, c, e, j->classes, j->class_words, &u);
        q->unocc += u;
        c = e;
    }
    return NULL;
}

static void *classify_run(void *arg) {
    classify_job *j = arg;
    j->st = alvis_coarse_build(&j->grid, j->factor, j->flags, j->cells, &j->coarse);
    if (j->st == ALVIS_OK) {
        alvis_coarse_mask_near_occupied(&j->coarse, j->mask);
        enum { MAX_JOBS = 16 };
        long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
        if (j->background && ncpu > 1) ncpu--;
        int jobs = ncpu < 1 ? 1 : (ncpu > MAX_JOBS ? MAX_JOBS : (int)ncpu);
        range_job q[MAX_JOBS];
        pthread_t th[MAX_JOBS];
        int started[MAX_JOBS];
        size_t prev = 0;
        for (int i = 0; i < jobs; i++) {
            size_t end = i == jobs - 1 ? j->cells : aligned(j, j->cells * (size_t)(i + 1) / (size_t)jobs);
            if (end < prev) end = prev;
            q[i].j = j;
            q[i].begin = prev;
            q[i].end = end;
            q[i].unocc = 0;
            q[i].st = ALVIS_OK;
            prev = end;
            started[i] = i > 0 && spawn(&th[i], range_run, &q[i]);
        }
        for (int i = 0; i < jobs; i++)
            if (!started[i]) range_run(&q[i]);
        for (int i = 0; i < jobs; i++) {
            if (started[i]) pthread_join(th[i], NULL);
            j->unocc += q[i].unocc;
            if (q[i].st != ALVIS_OK) j->st = q[i].st;
        }
        for (size_t c = 0; c < j->cells; c++) j->masked += j->mask[c] != 0;
    }
    pthread_mutex_lock(&j->mu);
    j->done = 1;
    pthread_mutex_unlock(&j->mu);
    return NULL;
}

static void job_free(classify_job *j) {
    if (!j) return;
    pthread_mutex_destroy(&j->mu);
    free(j->grid.words);
    free(j->flags);
    free(j->mask);
    free(j->classes);
    free(j);
}

/* Cancels and joins the running job (if any) and frees it. */
static void job_stop(alvis_renderer *r) {
    classify_job *j = r->vox.job;
    if (!j) return;
    pthread_mutex_lock(&j->mu);
    j->cancel = 1;
    pthread_mutex_unlock(&j->mu);
    if (j->threaded) pthread_join(j->th, NULL);
    job_free(j);
    r->vox.job = NULL;
}

/* The job's classes become the gather's (its buffers move into r->vox). */
static alvis_status job_install(alvis_renderer *r, classify_job *j) {
    if (j->st != ALVIS_OK)
        return alvis_gles__fail(r, j->st, "gles: coarse classes: %s", alvis_status_message(j->st));
    free(r->vox.coarse_flags);
    free(r->vox.cell_mask);
    free(r->vox.classes);
    r->vox.coarse_flags = j->flags;
    r->vox.cell_mask = j->mask;
    r->vox.classes = j->classes;
    j->flags = j->mask = NULL;
    j->classes = NULL;
    r->vox.coarse = j->coarse;
    r->vox.cluster_count = j->cluster_count;
    r->vox.class_words = j->class_words;
    r->vox.unoccluded_fraction = j->masked && j->cluster_count
                                     ? (double)j->unocc / ((double)j->masked * (double)j->cluster_count)
                                     : 0.0;
    size_t words = j->class_words ? j->class_words : 1;
    if (!r->vox.ssbo_classes) glGenBuffers(1, &r->vox.ssbo_classes);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vox.ssbo_classes);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)(words * 4), r->vox.classes, GL_DYNAMIC_DRAW);
    r->vox.class_bytes = (uint64_t)words * 4;
    return alvis_gles__check("gles: classes", r->err, sizeof r->err);
}

alvis_status alvis_gles__classify_poll(alvis_renderer *r) {
    classify_job *j = r->vox.job;
    if (!j) return ALVIS_OK;
    pthread_mutex_lock(&j->mu);
    int done = j->done;
    pthread_mutex_unlock(&j->mu);
    if (!done) return ALVIS_OK;
    if (j->threaded) pthread_join(j->th, NULL);
    j->threaded = 0;
    r->vox.job = NULL;
    alvis_status st = ALVIS_OK;
    if (j->generation == r->vox.generation) { /* else an older grid's: discarded */
        st = job_install(r, j);
        r->vox.classes_ready = st == ALVIS_OK;
    }
    job_free(j);
    return st;
}

static classify_job *job_new(alvis_renderer *r) {
    classify_job *j = calloc(1, sizeof *j);
    if (!j) return NULL;
    pthread_mutex_init(&j->mu, NULL);
    j->generation = r->vox.generation;
    j->grid = r->vox.grid;
    j->factor = r->p.coarse_factor;
    j->kx = r->p.cluster_x;
    j->ky = r->p.cluster_y;
    j->light_count = r->sc.light_count;
    j->cluster_count = r->sc.light_count * (uint32_t)(j->kx * j->ky);
    j->eps = ALVIS_VOXEL_OFFSET_CELLS_OF(r->vox.grid.thin) * r->vox.grid.cell;
    for (uint32_t l = 0; l < r->sc.light_count; l++) {
        j->lights[l] = r->sc.lights[l].light;
        j->lights[l].image = NULL; /* (geometry only; the image is the render thread's) */
    }
    j->cells = alvis_coarse_cell_count(&r->vox.grid, j->factor);
    j->class_words = alvis_vis_class_words(j->cells, j->cluster_count ? j->cluster_count : 1);
    j->grid.words = malloc(r->vox.grid.word_count * 4 + 4);
    j->flags = malloc(j->cells ? j->cells : 1);
    j->mask = malloc(j->cells ? j->cells : 1);
    j->classes = calloc(j->class_words ? j->class_words : 1, 4);
    if (!j->grid.words || !j->flags || !j->mask || !j->classes) {
        job_free(j);
        return NULL;
    }
    return j;
}

alvis_status alvis_gles__classify(alvis_renderer *r, int wait) {
    job_stop(r); /* an older grid's (the planner waits for it; NO_SKIP does not) */
    classify_job *j = job_new(r);
    if (!j) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: out of memory");
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vox.ssbo);
    const void *m = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0,
                                     (GLsizeiptr)(r->vox.grid.word_count * 4), GL_MAP_READ_BIT);
    if (!m) {
        job_free(j);
        return alvis_gles__fail(r, ALVIS_E_GL, "gles: cannot map the voxel grid");
    }
    memcpy(j->grid.words, m, r->vox.grid.word_count * 4);
    glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
    j->grid.word_capacity = r->vox.grid.word_count;
    r->vox.job = j;
    j->background = !wait;
    j->threaded = !wait && spawn(&j->th, classify_run, j);
    if (!j->threaded) classify_run(j);
    if (!wait) return ALVIS_OK;
    alvis_status st = alvis_gles__classify_poll(r);
    r->vox.classes_ready = 0; /* (used this frame: the planner's commit marks them current) */
    return st;
}

int alvis_gles__classify_busy(const alvis_renderer *r) { return r->vox.job != NULL; }

alvis_status alvis_gles__read_voxels(alvis_renderer *r, uint32_t *dest, size_t cap,
                                     alvis_voxel_grid *grid) {
    if (!r->vox.ssbo) return ALVIS_E_ARGUMENT;
    if (cap < r->vox.grid.word_count) return ALVIS_E_CAPACITY;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->vox.ssbo);
    const void *m = glMapBufferRange(GL_SHADER_STORAGE_BUFFER, 0,
                                     (GLsizeiptr)(r->vox.grid.word_count * 4), GL_MAP_READ_BIT);
    if (!m) return ALVIS_E_GL;
    memcpy(dest, m, r->vox.grid.word_count * 4);
    glUnmapBuffer(GL_SHADER_STORAGE_BUFFER);
    if (grid) {
        *grid = r->vox.grid;
        grid->words = dest;
        grid->word_capacity = cap;
    }
    return ALVIS_OK;
}

/* The grids' buffers and the classification's CPU copies. */
void alvis_gles__voxels_free(alvis_renderer *r) {
    job_stop(r); /* joins the worker */
    r->vox.classes_ready = 0;
    glDeleteBuffers(1, &r->vox.ssbo);
    glDeleteBuffers(1, &r->vox.ssbo_static);
    glDeleteBuffers(1, &r->vox.ssbo_classes);
    r->vox.ssbo = r->vox.ssbo_static = r->vox.ssbo_classes = 0;
    r->vox.static_valid = 0;
    free(r->vox.cpu_words);
    free(r->vox.coarse_flags);
    free(r->vox.classes);
    free(r->vox.cell_mask);
    r->vox.cpu_words = NULL;
    r->vox.coarse_flags = NULL;
    r->vox.classes = NULL;
    r->vox.cell_mask = NULL;
}
