/* alvis platform: the Embree 3 ground-truth renderer (see alvis_reference.h for what it
 * computes). Two Embree scenes share nothing but the input: the primary scene holds every
 * triangle (geometry 0 = non-emissive, 1 = emissive), the occlusion scene only the
 * non-emissive ones, so emissive meshes never shadow. Rows are handed to pthreads one at a
 * time; each pixel's result depends only on (seed, pixel, pass), not on the thread. */
#define _POSIX_C_SOURCE 200809L
#include <embree3/rtcore.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "alvis_reference.h"

#define ALVIS__PI 3.14159265358979323846
#define ALVIS__BATCH 256
#define ALVIS__MAX_THREADS 256

typedef struct alvis__lightinfo {
    int ns, nt;
    double w; /* area / (ns * nt) */
} alvis__lightinfo;

typedef struct alvis__ctx {
    const alvis_scene *sc;
    alvis_camera cam;
    int width, height, passes;
    uint32_t seed;
    float eps;
    RTCScene prim, occ;
    const uint32_t *map[2]; /* local primID -> scene triangle, per primary geometry */
    const int *mesh_light;  /* mesh -> light index, -1 none */
    const alvis__lightinfo *li;
    float *rgb, *se;
    /* row dispenser and merged statistics */
    pthread_mutex_t lock;
    int next_row;
    uint64_t rays;
    double sum_se, sum_mean;
} alvis__ctx;

static alvis_status alvis__fail(char *err, size_t errlen, alvis_status st, const char *what) {
    if (err && errlen) snprintf(err, errlen, "reference: %s", what);
    return st;
}

void alvis_reference_light_strata(const alvis_light *l, int strata, int *ns_dest, int *nt_dest) {
    int n[2], k;
    if (strata > 0) {
        n[0] = n[1] = strata > ALVIS_REFERENCE_MAX_STRATA ? ALVIS_REFERENCE_MAX_STRATA : strata;
    } else if (!l || !l->image || !l->image->rgb || l->image->width <= 0 ||
               l->image->height <= 0) {
        n[0] = n[1] = ALVIS_REFERENCE_CONST_STRATA;
    } else {
        const float *e[2] = {l->uv_s, l->uv_t};
        for (k = 0; k < 2; k++) {
            double texels = fabs((double)e[k][0]) * l->image->width +
                            fabs((double)e[k][1]) * l->image->height;
            int base, m;
            /* texels spanned, rounded up (a hair of slack for float uv) */
            if (!(texels >= 1.0)) base = 1;
            else if (texels > ALVIS_REFERENCE_MAX_STRATA) base = ALVIS_REFERENCE_MAX_STRATA;
            else base = (int)ceil(texels - 1e-3);
            m = base;
            while (m < ALVIS_REFERENCE_MIN_AUTO_STRATA) m += base;
            n[k] = m > ALVIS_REFERENCE_MAX_STRATA ? ALVIS_REFERENCE_MAX_STRATA : m;
        }
    }
    if (ns_dest) *ns_dest = n[0];
    if (nt_dest) *nt_dest = n[1];
}

/* ---- small helpers ---- */
static double alvis__now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t alvis__mix64(uint64_t z) { /* splitmix64 finaliser */
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static float alvis__rand(uint64_t *s) { /* uniform in [0, 1) */
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (float)(alvis__mix64(*s) >> 40) * (1.0f / 16777216.0f);
}

static float alvis__dot(const float *a, const float *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void alvis__cross(const float *a, const float *b, float *dest) {
    float x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2],
          z = a[0] * b[1] - a[1] * b[0];
    dest[0] = x;
    dest[1] = y;
    dest[2] = z;
}

static int alvis__normalize(float *v) {
    float l = sqrtf(alvis__dot(v, v));
    if (!(l > 0.0f) || !isfinite(l)) return 0;
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
    return 1;
}

/* ---- Embree scene setup ---- */
static RTCGeometry alvis__geometry(RTCDevice dev, const alvis_scene *sc, const uint32_t *tris,
                                   uint32_t count) {
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *v;
    unsigned *ix;
    uint32_t i;
    if (!g) return NULL;
    /* own copies: Embree wants vertex buffers padded past the last element */
    v = (float *)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                         3 * sizeof(float), sc->vertex_count ? sc->vertex_count : 1);
    ix = (unsigned *)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                             3 * sizeof(unsigned), count);
    if (!v || !ix) {
        rtcReleaseGeometry(g);
        return NULL;
    }
    if (sc->vertex_count) memcpy(v, sc->positions, (size_t)sc->vertex_count * 3 * sizeof(float));
    else v[0] = v[1] = v[2] = 0.0f;
    for (i = 0; i < count; i++) {
        const uint32_t *t = sc->indices + (size_t)tris[i] * 3;
        ix[i * 3] = t[0];
        ix[i * 3 + 1] = t[1];
        ix[i * 3 + 2] = t[2];
    }
    rtcCommitGeometry(g);
    return g;
}

/* ---- shading ---- */
typedef struct alvis__batch {
    struct RTCRay ray[ALVIS__BATCH];
    float w[ALVIS__BATCH][3];
    int n;
} alvis__batch;

static void alvis__flush(alvis__ctx *c, alvis__batch *b, double acc[3], uint64_t *rays) {
    struct RTCIntersectContext ictx;
    int i;
    if (!b->n) return;
    rtcInitIntersectContext(&ictx);
    rtcOccluded1M(c->occ, &ictx, b->ray, (unsigned)b->n, sizeof(struct RTCRay));
    for (i = 0; i < b->n; i++)
        if (b->ray[i].tfar >= 0.0f) { /* Embree sets tfar = -inf on occlusion */
            acc[0] += b->w[i][0];
            acc[1] += b->w[i][1];
            acc[2] += b->w[i][2];
        }
    *rays += (uint64_t)b->n;
    b->n = 0;
}

/* Irradiance estimate of one pass at x (shading normal n, geometric normal ng). */
static void alvis__irradiance(alvis__ctx *c, alvis__batch *b, const float x[3], const float n[3],
                              const float ng[3], uint64_t *rng, double dest[3],
                              uint64_t *rays) {
    const alvis_scene *sc = c->sc;
    uint32_t li;
    dest[0] = dest[1] = dest[2] = 0.0;
    b->n = 0;
    for (li = 0; li < sc->light_count; li++) {
        const alvis_light *L = &sc->lights[li];
        const alvis__lightinfo *inf = &c->li[li];
        int a, bb;
        for (bb = 0; bb < inf->nt; bb++)
            for (a = 0; a < inf->ns; a++) {
                float s = ((float)a + alvis__rand(rng)) / (float)inf->ns;
                float t = ((float)bb + alvis__rand(rng)) / (float)inf->nt;
                float y[3], d[3], r2, r, cx, cy, le[3], g, side, o[3], dd[3], len;
                struct RTCRay *ray;
                int k;
                if (s >= 1.0f) s = 0.99999994f;
                if (t >= 1.0f) t = 0.99999994f;
                for (k = 0; k < 3; k++) {
                    y[k] = L->origin[k] + s * L->edge_s[k] + t * L->edge_t[k];
                    d[k] = y[k] - x[k];
                }
                r2 = alvis__dot(d, d);
                if (!(r2 >= 1e-20f)) continue;
                r = sqrtf(r2);
                cx = alvis__dot(n, d) / r;
                if (!(cx > 0.0f)) continue;
                cy = -alvis__dot(L->normal, d) / r;
                if (L->two_sided) cy = fabsf(cy);
                if (!(cy > 0.0f)) continue;
                alvis_light_radiance(L, s, t, le);
                g = (float)(cx * cy / r2 * inf->w);
                ray = &b->ray[b->n];
                for (k = 0; k < 3; k++) b->w[b->n][k] = le[k] * g;
                if (!isfinite(b->w[b->n][0]) || !isfinite(b->w[b->n][1]) ||
                    !isfinite(b->w[b->n][2]))
                    continue;
                if (b->w[b->n][0] == 0.0f && b->w[b->n][1] == 0.0f && b->w[b->n][2] == 0.0f)
                    continue;
                side = alvis__dot(ng, d) >= 0.0f ? 1.0f : -1.0f;
                for (k = 0; k < 3; k++) {
                    o[k] = x[k] + side * c->eps * ng[k];
                    dd[k] = y[k] - o[k];
                }
                len = sqrtf(alvis__dot(dd, dd));
                ray->org_x = o[0];
                ray->org_y = o[1];
                ray->org_z = o[2];
                ray->dir_x = dd[0];
                ray->dir_y = dd[1];
                ray->dir_z = dd[2];
                ray->tnear = 0.0f;
                ray->tfar = len > c->eps ? 1.0f - c->eps / len : 0.0f;
                ray->time = 0.0f;
                ray->mask = 0xFFFFFFFFu;
                ray->id = 0;
                ray->flags = 0;
                if (ray->tfar <= 0.0f) { /* the sample touches x: nothing can be between */
                    dest[0] += b->w[b->n][0];
                    dest[1] += b->w[b->n][1];
                    dest[2] += b->w[b->n][2];
                    continue;
                }
                if (++b->n == ALVIS__BATCH) alvis__flush(c, b, dest, rays);
            }
    }
    alvis__flush(c, b, dest, rays);
}

static void alvis__pixel(alvis__ctx *c, alvis__batch *b, int i, int j, float out[3],
                         float se[3], double *se_mean, double *mean, uint64_t *rays) {
    const alvis_scene *sc = c->sc;
    struct RTCIntersectContext ictx;
    struct RTCRayHit rh;
    float org[3], dir[3];
    uint32_t tri, m;
    const alvis_material *mat;
    int k;
    out[0] = out[1] = out[2] = 0.0f;
    se[0] = se[1] = se[2] = 0.0f;
    *se_mean = *mean = 0.0;
    alvis_camera_ray(&c->cam, c->width, c->height, (float)i + 0.5f, (float)j + 0.5f, org, dir);
    memset(&rh, 0, sizeof rh);
    rh.ray.org_x = org[0];
    rh.ray.org_y = org[1];
    rh.ray.org_z = org[2];
    rh.ray.dir_x = dir[0];
    rh.ray.dir_y = dir[1];
    rh.ray.dir_z = dir[2];
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = INFINITY;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcInitIntersectContext(&ictx);
    rtcIntersect1(c->prim, &ictx, &rh);
    (*rays)++;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || rh.hit.geomID > 1) return;
    tri = c->map[rh.hit.geomID][rh.hit.primID];
    m = sc->tri_mesh[tri];
    mat = &sc->materials[sc->meshes[m].material];
    {
        const uint32_t *ix = sc->indices + (size_t)tri * 3;
        const float *p0 = sc->positions + (size_t)ix[0] * 3, *p1 = sc->positions + (size_t)ix[1] * 3,
                    *p2 = sc->positions + (size_t)ix[2] * 3;
        float bu = rh.hit.u, bv = rh.hit.v, bw = 1.0f - bu - bv;
        float x[3], e1[3], e2[3], ng[3], n[3], uv[2] = {0, 0}, alb[3];
        for (k = 0; k < 3; k++) {
            x[k] = bw * p0[k] + bu * p1[k] + bv * p2[k];
            e1[k] = p1[k] - p0[k];
            e2[k] = p2[k] - p0[k];
        }
        alvis__cross(e1, e2, ng);
        if (!alvis__normalize(ng)) return;

        if (rh.hit.geomID == 1) { /* a light's mesh shows its emission */
            int li = c->mesh_light[m];
            const alvis_light *L;
            float d[3], a11, a12, a22, b1, b2, det, s, t;
            if (li < 0) return;
            L = &sc->lights[li];
            if (!L->two_sided && !(-alvis__dot(L->normal, dir) > 0.0f)) return; /* back */
            for (k = 0; k < 3; k++) d[k] = x[k] - L->origin[k];
            a11 = alvis__dot(L->edge_s, L->edge_s);
            a12 = alvis__dot(L->edge_s, L->edge_t);
            a22 = alvis__dot(L->edge_t, L->edge_t);
            b1 = alvis__dot(d, L->edge_s);
            b2 = alvis__dot(d, L->edge_t);
            det = a11 * a22 - a12 * a12;
            if (!(det > 0.0f)) return;
            s = (b1 * a22 - b2 * a12) / det;
            t = (a11 * b2 - a12 * b1) / det;
            s = s < 0.0f ? 0.0f : (s > 1.0f ? 1.0f : s);
            t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
            alvis_light_radiance(L, s, t, out);
            for (k = 0; k < 3; k++)
                if (!isfinite(out[k])) out[k] = 0.0f;
            return; /* exact: not part of the stderr statistics */
        }

        if (sc->normals) {
            const float *n0 = sc->normals + (size_t)ix[0] * 3, *n1 = sc->normals + (size_t)ix[1] * 3,
                        *n2 = sc->normals + (size_t)ix[2] * 3;
            for (k = 0; k < 3; k++) n[k] = bw * n0[k] + bu * n1[k] + bv * n2[k];
            if (!alvis__normalize(n)) memcpy(n, ng, sizeof n);
        } else {
            memcpy(n, ng, sizeof n);
        }
        if (alvis__dot(n, dir) > 0.0f)
            for (k = 0; k < 3; k++) n[k] = -n[k];
        if (sc->uvs) {
            const float *t0 = sc->uvs + (size_t)ix[0] * 2, *t1 = sc->uvs + (size_t)ix[1] * 2,
                        *t2 = sc->uvs + (size_t)ix[2] * 2;
            uv[0] = bw * t0[0] + bu * t1[0] + bv * t2[0];
            uv[1] = bw * t0[1] + bu * t1[1] + bv * t2[1];
        }
        if (mat->base_color_image >= 0 && (uint32_t)mat->base_color_image < sc->image_count)
            alvis_image_fetch(&sc->images[mat->base_color_image], uv[0], uv[1], alb);
        else
            alb[0] = alb[1] = alb[2] = 1.0f;
        for (k = 0; k < 3; k++) alb[k] = (float)(mat->base_color[k] * alb[k] / ALVIS__PI);
        if (sc->light_count == 0) return;
        {
            double s1[4] = {0, 0, 0, 0}, s2[4] = {0, 0, 0, 0};
            int p, P = c->passes;
            uint64_t pix = (uint64_t)j * (uint64_t)c->width + (uint64_t)i;
            for (p = 0; p < P; p++) {
                uint64_t rng = alvis__mix64(alvis__mix64(((uint64_t)c->seed << 32) ^ pix) +
                                            (uint64_t)p);
                double e[3], v[4];
                alvis__irradiance(c, b, x, n, ng, &rng, e, rays);
                for (k = 0; k < 3; k++) v[k] = alb[k] * e[k];
                v[3] = (v[0] + v[1] + v[2]) / 3.0;
                for (k = 0; k < 4; k++) {
                    s1[k] += v[k];
                    s2[k] += v[k] * v[k];
                }
            }
            for (k = 0; k < 4; k++) {
                double mu = s1[k] / P, var = P > 1 ? (s2[k] - P * mu * mu) / (P - 1) : 0.0;
                double sek = var > 0.0 ? sqrt(var / P) : 0.0;
                if (!isfinite(mu)) mu = 0.0;
                if (!isfinite(sek)) sek = 0.0;
                if (k < 3) {
                    out[k] = (float)mu;
                    se[k] = (float)sek;
                } else {
                    *mean = mu;
                    *se_mean = sek;
                }
            }
        }
    }
}

static void *alvis__worker(void *arg) {
    alvis__ctx *c = (alvis__ctx *)arg;
    alvis__batch *b = (alvis__batch *)malloc(sizeof *b);
    uint64_t rays = 0;
    double sum_se = 0.0, sum_mean = 0.0;
    if (!b) return NULL; /* the other threads take its rows */
    for (;;) {
        int j, i;
        pthread_mutex_lock(&c->lock);
        j = c->next_row++;
        pthread_mutex_unlock(&c->lock);
        if (j >= c->height) break;
        for (i = 0; i < c->width; i++) {
            size_t o = ((size_t)j * (size_t)c->width + (size_t)i) * 3;
            float se[3];
            double sm, mu;
            alvis__pixel(c, b, i, j, c->rgb + o, se, &sm, &mu, &rays);
            if (c->se) memcpy(c->se + o, se, sizeof se);
            sum_se += sm;
            sum_mean += mu;
        }
    }
    free(b);
    pthread_mutex_lock(&c->lock);
    c->rays += rays;
    c->sum_se += sum_se;
    c->sum_mean += sum_mean;
    pthread_mutex_unlock(&c->lock);
    return NULL;
}

alvis_status alvis_reference_render(const alvis_scene *sc, const alvis_reference_desc *desc,
                                    float *rgb_dest, float *stderr_dest,
                                    alvis_reference_stats *stats, char *err, size_t errlen) {
    alvis__ctx c;
    RTCDevice dev = NULL;
    uint32_t *tris = NULL, nE = 0, nN = 0, t, i;
    int *mesh_light = NULL, nthreads, started = 0, k;
    alvis__lightinfo *li = NULL;
    pthread_t th[ALVIS__MAX_THREADS];
    alvis_status st = ALVIS_OK;
    double t0 = alvis__now(), diag;
    int max_strata = 0;

    if (stats) memset(stats, 0, sizeof *stats);
    if (!sc || !desc || !rgb_dest || desc->width < 1 || desc->height < 1 || desc->passes < 0 ||
        desc->strata < 0 || desc->threads < 0 ||
        (size_t)desc->width * (size_t)desc->height > ((size_t)1 << 28))
        return alvis__fail(err, errlen, ALVIS_E_ARGUMENT, "invalid arguments");
    if (sc->triangle_count && (!sc->indices || !sc->tri_mesh || !sc->positions))
        return alvis__fail(err, errlen, ALVIS_E_ARGUMENT, "scene is not finalized");

    memset(&c, 0, sizeof c);
    c.sc = sc;
    c.width = desc->width;
    c.height = desc->height;
    c.passes = desc->passes ? desc->passes : ALVIS_REFERENCE_DEFAULT_PASSES;
    c.seed = desc->seed;
    c.rgb = rgb_dest;
    c.se = stderr_dest;
    if (desc->camera) c.cam = *desc->camera;
    else if (sc->has_camera) c.cam = sc->camera;
    else alvis_camera_fit(sc->bounds_min, sc->bounds_max, &c.cam);
    {
        float d[3];
        for (k = 0; k < 3; k++) d[k] = sc->bounds_max[k] - sc->bounds_min[k];
        diag = sqrt((double)alvis__dot(d, d));
        if (!(diag > 0.0) || !isfinite(diag)) diag = 1.0;
        c.eps = (float)(1e-4 * diag);
    }
    memset(rgb_dest, 0, (size_t)c.width * (size_t)c.height * 3 * sizeof(float));
    if (stderr_dest)
        memset(stderr_dest, 0, (size_t)c.width * (size_t)c.height * 3 * sizeof(float));

    tris = (uint32_t *)malloc(((size_t)sc->triangle_count + 1) * sizeof *tris);
    mesh_light = (int *)malloc(((size_t)sc->mesh_count + 1) * sizeof *mesh_light);
    li = (alvis__lightinfo *)malloc(((size_t)sc->light_count + 1) * sizeof *li);
    if (!tris || !mesh_light || !li) {
        st = alvis__fail(err, errlen, ALVIS_E_NO_MEMORY, "out of memory");
        goto done;
    }
    for (i = 0; i < sc->mesh_count; i++) mesh_light[i] = -1;
    for (i = 0; i < sc->light_count; i++) {
        if (sc->lights[i].mesh < sc->mesh_count) mesh_light[sc->lights[i].mesh] = (int)i;
        alvis_reference_light_strata(&sc->lights[i], desc->strata, &li[i].ns, &li[i].nt);
        li[i].w = (double)sc->lights[i].area / ((double)li[i].ns * li[i].nt);
        if (li[i].ns > max_strata) max_strata = li[i].ns;
        if (li[i].nt > max_strata) max_strata = li[i].nt;
    }
    c.mesh_light = mesh_light;
    c.li = li;
    /* tris[0 .. nN) non-emissive, tris[nN .. nN+nE) emissive (filled from the back) */
    for (t = 0; t < sc->triangle_count; t++) {
        uint32_t m = sc->tri_mesh[t];
        int emissive = m < sc->mesh_count &&
                       alvis_material_is_emissive(&sc->materials[sc->meshes[m].material]);
        if (emissive) tris[sc->triangle_count - 1 - nE++] = t;
        else tris[nN++] = t;
    }
    c.map[0] = tris;
    c.map[1] = tris + nN;
    for (i = 0; i < nE / 2; i++) { /* back-filled: reverse into scene order */
        uint32_t tmp = tris[nN + i];
        tris[nN + i] = tris[nN + nE - 1 - i];
        tris[nN + nE - 1 - i] = tmp;
    }

    dev = rtcNewDevice(NULL);
    if (!dev) {
        st = alvis__fail(err, errlen, ALVIS_E_UNSUPPORTED, "cannot create an Embree device");
        goto done;
    }
    c.prim = rtcNewScene(dev);
    c.occ = rtcNewScene(dev);
    if (!c.prim || !c.occ) {
        st = alvis__fail(err, errlen, ALVIS_E_UNSUPPORTED, "cannot create an Embree scene");
        goto done;
    }
    {
        /* geometry 0 / 1 of the primary scene, geometry 0 of the occlusion scene; an empty
         * set gets no geometry at all */
        RTCGeometry g[3] = {NULL, NULL, NULL};
        uint32_t cnt[3] = {nN, nE, nN};
        RTCScene dst[3] = {c.prim, c.prim, c.occ};
        unsigned id[3] = {0, 1, 0};
        for (k = 0; k < 3; k++) {
            if (!cnt[k]) continue;
            g[k] = alvis__geometry(dev, sc, k == 1 ? c.map[1] : c.map[0], cnt[k]);
            if (!g[k]) {
                st = alvis__fail(err, errlen, ALVIS_E_NO_MEMORY, "cannot build Embree geometry");
                goto done;
            }
            rtcAttachGeometryByID(dst[k], g[k], id[k]);
            rtcReleaseGeometry(g[k]);
        }
    }
    rtcCommitScene(c.prim);
    rtcCommitScene(c.occ);
    if (rtcGetDeviceError(dev) != RTC_ERROR_NONE) {
        st = alvis__fail(err, errlen, ALVIS_E_UNSUPPORTED, "Embree failed to build the scene");
        goto done;
    }

    nthreads = desc->threads;
    if (nthreads == 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        nthreads = n > 0 ? (int)n : 1;
    }
    if (nthreads > ALVIS__MAX_THREADS) nthreads = ALVIS__MAX_THREADS;
    if (nthreads > c.height) nthreads = c.height;
    pthread_mutex_init(&c.lock, NULL);
    for (k = 0; k < nthreads; k++) {
        if (pthread_create(&th[k], NULL, alvis__worker, &c) != 0) break;
        started++;
    }
    if (started == 0) alvis__worker(&c); /* no thread could start: render here */
    for (k = 0; k < started; k++) pthread_join(th[k], NULL);
    pthread_mutex_destroy(&c.lock);
    if (c.next_row < c.height) { /* every worker failed to get its scratch */
        st = alvis__fail(err, errlen, ALVIS_E_NO_MEMORY, "out of memory");
        goto done;
    }

    if (stats) {
        stats->rays = c.rays;
        stats->seconds = alvis__now() - t0;
        stats->rays_per_second = stats->seconds > 0.0 ? (double)c.rays / stats->seconds : 0.0;
        stats->passes = c.passes;
        stats->max_strata = max_strata;
        if (c.passes < 2) stats->mean_rel_stderr = -1.0;
        else stats->mean_rel_stderr = c.sum_mean > 0.0 ? c.sum_se / c.sum_mean : 0.0;
    }
done:
    if (c.prim) rtcReleaseScene(c.prim);
    if (c.occ) rtcReleaseScene(c.occ);
    if (dev) rtcReleaseDevice(dev);
    free(tris);
    free(mesh_light);
    free(li);
    return st;
}
