/* alvis gles: the GL-free checks of the public API (see validate.h): desc fields, the filter
 * mode, the thread's last error and the registry of live renderers. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis_layout.h"
#include "alvis_voxel.h"
#include "alvis_vpl.h"
#include "validate.h"

#define KNOWN_FLAGS                                                                          \
    (ALVIS_FLAG_NO_SHADOWS | ALVIS_FLAG_NO_COARSE | ALVIS_FLAG_NO_FILTER |                   \
     ALVIS_FLAG_NO_NEAR_FIELD | ALVIS_FLAG_LINEAR_OUTPUT | ALVIS_FLAG_NO_SKIP |              \
     ALVIS_FLAG_NO_RATIO | ALVIS_FLAG_VPL_CENTROID | ALVIS_FLAG_RATIO | ALVIS_FLAG_PROFILE | \
     ALVIS_FLAG_FINE_MARCH | ALVIS_FLAG_HIER_MARCH | ALVIS_FLAG_NO_INCREMENTAL | \
     ALVIS_FLAG_F_IN_FILTER | ALVIS_FLAG_F_STRICT | ALVIS_FLAG_KEEP_FACTORS | \
     ALVIS_FLAG_VOXEL_THIN | ALVIS_FLAG_VOXEL_CONSERVATIVE | ALVIS_FLAG_NO_INSET)
#define FILTER_FLAGS (ALVIS_FLAG_NO_FILTER | ALVIS_FLAG_NO_RATIO | ALVIS_FLAG_RATIO)

/* 0 (the preset) or lo..hi; else the message names the field */
static int range(const char *field, int v, int lo, int hi, char *msg, size_t cap) {
    if (v == 0 || (v >= lo && v <= hi)) return 1;
    snprintf(msg, cap, "gles: desc.%s %d outside %d..%d (0: the preset's)", field, v, lo, hi);
    return 0;
}

alvis_status alvis_gles__validate_desc(const alvis_renderer_desc *d, char *msg, size_t cap) {
    if (cap) msg[0] = '\0';
    if (!d) return ALVIS_OK;
    int ok = 1;
    if ((int)d->quality < ALVIS_QUALITY_DEFAULT || (int)d->quality > ALVIS_QUALITY_HIGH) {
        snprintf(msg, cap, "gles: desc.quality %d is not an alvis_quality", (int)d->quality);
        return ALVIS_E_ARGUMENT;
    }
    ok = ok && range("vpls", d->vpls, 1, ALVIS_GLES_VPLS_MAX, msg, cap);
    ok = ok && range("tile_w", d->tile_w, 1, ALVIS_TILE_MAX, msg, cap);
    ok = ok && range("tile_h", d->tile_h, 1, ALVIS_TILE_MAX, msg, cap);
    ok = ok && range("voxel_res", d->voxel_res, ALVIS_VOXEL_RES_MIN, ALVIS_VOXEL_RES_MAX, msg, cap);
    ok = ok && range("refine_steps", d->refine_steps, 0, ALVIS_GLES_REFINE_MAX, msg, cap);
    ok = ok && range("multires", d->multires, 0, ALVIS_MULTIRES_LEVELS_MAX, msg, cap);
    if (!ok) return ALVIS_E_ARGUMENT;
    if (d->coarse_factor != 0 && d->coarse_factor != 2 && d->coarse_factor != 4 &&
        d->coarse_factor != 8) {
        snprintf(msg, cap, "gles: desc.coarse_factor %d is not 2, 4 or 8 (0: the preset's)",
                 d->coarse_factor);
        return ALVIS_E_ARGUMENT;
    }
    if ((int)d->targets < ALVIS_TARGETS_AUTO || (int)d->targets > ALVIS_TARGETS_HALF) {
        snprintf(msg, cap, "gles: desc.targets %d is not an alvis_targets", (int)d->targets);
        return ALVIS_E_ARGUMENT;
    }
    if ((int)d->voxelizer < ALVIS_VOXELIZER_AUTO || (int)d->voxelizer > ALVIS_VOXELIZER_COMPUTE) {
        snprintf(msg, cap, "gles: desc.voxelizer %d is not an alvis_voxelizer", (int)d->voxelizer);
        return ALVIS_E_ARGUMENT;
    }
    if ((int)d->filter < ALVIS_FILTER_DEFAULT || (int)d->filter > ALVIS_FILTER_NONE) {
        snprintf(msg, cap, "gles: desc.filter %d is not an alvis_filter_mode", (int)d->filter);
        return ALVIS_E_ARGUMENT;
    }
    if (d->flags & ~(unsigned)KNOWN_FLAGS) {
        snprintf(msg, cap, "gles: desc.flags 0x%x has unknown bits 0x%x", d->flags,
                 d->flags & ~(unsigned)KNOWN_FLAGS);
        return ALVIS_E_ARGUMENT;
    }
    if ((d->flags & ALVIS_FLAG_VOXEL_THIN) && (d->flags & ALVIS_FLAG_VOXEL_CONSERVATIVE)) {
        snprintf(msg, cap, "gles: desc.flags: ALVIS_FLAG_VOXEL_THIN contradicts "
                 "ALVIS_FLAG_VOXEL_CONSERVATIVE");
        return ALVIS_E_ARGUMENT;
    }
    unsigned ff = d->flags & FILTER_FLAGS;
    if ((ff & ALVIS_FLAG_RATIO) && (ff & (ALVIS_FLAG_NO_RATIO | ALVIS_FLAG_NO_FILTER))) {
        snprintf(msg, cap, "gles: desc.flags: ALVIS_FLAG_RATIO contradicts ALVIS_FLAG_%s "
                 "(set desc.filter instead)", ff & ALVIS_FLAG_NO_RATIO ? "NO_RATIO" : "NO_FILTER");
        return ALVIS_E_ARGUMENT;
    }
    if (ff && d->filter != ALVIS_FILTER_DEFAULT) {
        snprintf(msg, cap, "gles: desc.filter %d and the deprecated filter flags 0x%x both set "
                 "(use desc.filter alone)", (int)d->filter, ff);
        return ALVIS_E_ARGUMENT;
    }
    return ALVIS_OK;
}

alvis_filter_mode alvis_gles__desc_filter(const alvis_renderer_desc *d) {
    if (!d) return ALVIS_FILTER_DEFAULT;
    if (d->filter != ALVIS_FILTER_DEFAULT) return d->filter;
    /* the flags' old precedence (NO_FILTER, then NO_RATIO over RATIO) for descs create refuses
     * but alvis_desc_params still resolves */
    if (d->flags & ALVIS_FLAG_NO_FILTER) return ALVIS_FILTER_NONE;
    if (d->flags & ALVIS_FLAG_NO_RATIO) return ALVIS_FILTER_PAPER;
    if (d->flags & ALVIS_FLAG_RATIO) return ALVIS_FILTER_RATIO;
    return ALVIS_FILTER_DEFAULT;
}

void alvis_gles__apply_filter(const alvis_renderer_desc *d, alvis_render_params *p) {
    switch (alvis_gles__desc_filter(d)) {
    case ALVIS_FILTER_PAPER: p->filter = 1; p->ratio = 0; break;
    case ALVIS_FILTER_RATIO: p->filter = 1; p->ratio = 1; break;
    case ALVIS_FILTER_NONE: p->filter = 0; break;
    case ALVIS_FILTER_DEFAULT: break;
    }
    if (d->flags & ALVIS_FLAG_F_STRICT) p->f_interp_strict = 1;
}

/* ---- the calling thread's last failure ----
 * A pthread key rather than __thread: thread-local storage in a shared object is reached
 * through __tls_get_addr, which would add the dynamic loader (ld-linux) to libalvis.so's
 * NEEDED, and libalvis needs libGLESv2, libm and libc only (pthread keys are libc's). */

#define THREAD_ERR_CAP 512
static pthread_key_t err_key;
static pthread_once_t err_once = PTHREAD_ONCE_INIT;
static int err_key_ok;

static void err_key_make(void) { err_key_ok = pthread_key_create(&err_key, free) == 0; }

/* This thread's buffer (NULL: out of memory, or no key). */
static char *thread_buffer(int create) {
    pthread_once(&err_once, err_key_make);
    if (!err_key_ok) return NULL;
    char *b = pthread_getspecific(err_key);
    if (!b && create) {
        b = calloc(1, THREAD_ERR_CAP);
        if (b && pthread_setspecific(err_key, b) != 0) {
            free(b);
            b = NULL;
        }
    }
    return b;
}

void alvis_gles__set_thread_error(const char *msg) {
    char *b = thread_buffer(msg && msg[0]); /* clearing a message never set allocates nothing */
    if (b) snprintf(b, THREAD_ERR_CAP, "%s", msg ? msg : "");
}

const char *alvis_gles__thread_error(void) {
    const char *b = thread_buffer(0);
    return b ? b : "";
}

/* ---- live renderers ---- */

static pthread_mutex_t reg_lock = PTHREAD_MUTEX_INITIALIZER;
static const alvis_renderer **reg;
static size_t reg_count, reg_cap;

int alvis_gles__register(const alvis_renderer *r) {
    int ok = 1;
    pthread_mutex_lock(&reg_lock);
    if (reg_count == reg_cap) {
        size_t cap = reg_cap ? 2 * reg_cap : 16;
        const alvis_renderer **n = realloc((void *)reg, cap * sizeof *n);
        if (n) {
            reg = n;
            reg_cap = cap;
        } else {
            ok = 0;
        }
    }
    if (ok) reg[reg_count++] = r;
    pthread_mutex_unlock(&reg_lock);
    return ok;
}

void alvis_gles__unregister(const alvis_renderer *r) {
    pthread_mutex_lock(&reg_lock);
    for (size_t i = 0; i < reg_count; i++)
        if (reg[i] == r) {
            reg[i] = reg[--reg_count];
            break;
        }
    if (!reg_count) { /* the last one gone: nothing left for a leak checker */
        free((void *)reg);
        reg = NULL;
        reg_cap = 0;
    }
    pthread_mutex_unlock(&reg_lock);
}

int alvis_gles__live(const alvis_renderer *r) {
    int live = 0;
    if (!r) return 0;
    pthread_mutex_lock(&reg_lock);
    for (size_t i = 0; i < reg_count && !live; i++) live = reg[i] == r;
    pthread_mutex_unlock(&reg_lock);
    return live;
}
