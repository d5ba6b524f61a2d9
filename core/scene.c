/* alvis core: status messages, scene finalisation, parallelogram lights, camera rays. */
#include "alvis_base.h"

#include <cglm/cglm.h>
#include <math.h>
#include <string.h>

static const char *const alvis__messages[] = {
#define ALVIS__MSG(id, msg) msg,
    ALVIS_STATUS_LIST(ALVIS__MSG)
#undef ALVIS__MSG
};

const char *alvis_status_message(alvis_status s) {
    if ((int)s < 0 || (int)s >= ALVIS_STATUS_COUNT) return "unknown status";
    return alvis__messages[s];
}

static int alvis__finite3(const float *v) {
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

void alvis_image_fetch(const alvis_image *img, float u, float v, float dest[3]) {
    int x, y;
    const float *p;
    if (!img || !img->rgb || img->width <= 0 || img->height <= 0) {
        dest[0] = dest[1] = dest[2] = 1.0f;
        return;
    }
    if (!isfinite(u)) u = 0.0f;
    if (!isfinite(v)) v = 0.0f;
    /* clamp before the int conversion: huge floats do not fit an int */
    u = u < 0.0f ? 0.0f : (u > 1.0f ? 1.0f : u);
    v = v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
    x = (int)(u * (float)img->width);
    y = (int)(v * (float)img->height);
    if (x >= img->width) x = img->width - 1;
    if (y >= img->height) y = img->height - 1;
    p = img->rgb + ((size_t)y * (size_t)img->width + (size_t)x) * 3;
    dest[0] = p[0];
    dest[1] = p[1];
    dest[2] = p[2];
}

void alvis_light_radiance(const alvis_light *l, float s, float t, float dest[3]) {
    float tex[3];
    float u = l->uv_origin[0] + s * l->uv_s[0] + t * l->uv_t[0];
    float v = l->uv_origin[1] + s * l->uv_s[1] + t * l->uv_t[1];
    alvis_image_fetch(l->image, u, v, tex);
    dest[0] = l->radiance[0] * tex[0];
    dest[1] = l->radiance[1] * tex[1];
    dest[2] = l->radiance[2] * tex[2];
}

int alvis_material_is_emissive(const alvis_material *m) {
    return m->emissive[0] > 0.0f || m->emissive[1] > 0.0f || m->emissive[2] > 0.0f;
}

static void alvis__tri(const alvis_scene *sc, uint32_t t, float **a, float **b, float **c) {
    const uint32_t *ix = sc->indices + (size_t)t * 3;
    *a = sc->positions + (size_t)ix[0] * 3;
    *b = sc->positions + (size_t)ix[1] * 3;
    *c = sc->positions + (size_t)ix[2] * 3;
}

/* Solves the affine map world = P0 + (u - u0) * dPdu + (v - v0) * dPdv from one triangle. */
static int alvis__uv_frame(const float *pa, const float *pb, const float *pc, const float *ta,
                           const float *tb, const float *tc, vec3 dpdu, vec3 dpdv) {
    float du1 = tb[0] - ta[0], dv1 = tb[1] - ta[1];
    float du2 = tc[0] - ta[0], dv2 = tc[1] - ta[1];
    float det = du1 * dv2 - du2 * dv1;
    vec3 e1, e2;
    int k;
    if (!(fabsf(det) > 1e-12f)) return 0;
    glm_vec3_sub((float *)pb, (float *)pa, e1);
    glm_vec3_sub((float *)pc, (float *)pa, e2);
    for (k = 0; k < 3; k++) {
        dpdu[k] = (dv2 * e1[k] - dv1 * e2[k]) / det;
        dpdv[k] = (-du2 * e1[k] + du1 * e2[k]) / det;
    }
    return 1;
}

alvis_status alvis_light_from_mesh(const alvis_scene *sc, uint32_t mi, alvis_light *L) {
    const alvis_mesh *m;
    const alvis_material *mat;
    uint32_t t, best = 0, k;
    float best_area = -1.0f, total_area = 0.0f, extent, tol;
    vec3 n, bmin, bmax, dpdu, dpdv, s_axis, t_axis;
    float *a, *b, *c;
    int have_uv = 0;
    float u0 = 0, u1 = 0, v0 = 0, v1 = 0, pa_u = 0, pa_v = 0;

    if (!sc || !L || mi >= sc->mesh_count) return ALVIS_E_ARGUMENT;
    m = &sc->meshes[mi];
    if (m->material < 0 || (uint32_t)m->material >= sc->material_count) return ALVIS_E_ARGUMENT;
    mat = &sc->materials[m->material];
    memset(L, 0, sizeof *L);
    memcpy(L->name, m->name, sizeof L->name);
    L->name[ALVIS_NAME_MAX - 1] = 0;
    L->mesh = mi;
    if (m->triangle_count == 0) return ALVIS_E_DEGENERATE;

    glm_vec3_broadcast(FLT_MAX, bmin);
    glm_vec3_broadcast(-FLT_MAX, bmax);
    for (t = m->first_triangle; t < m->first_triangle + m->triangle_count; t++) {
        vec3 e1, e2, cr;
        float ar;
        alvis__tri(sc, t, &a, &b, &c);
        if (!alvis__finite3(a) || !alvis__finite3(b) || !alvis__finite3(c))
            return ALVIS_E_NON_FINITE;
        glm_vec3_sub(b, a, e1);
        glm_vec3_sub(c, a, e2);
        glm_vec3_cross(e1, e2, cr);
        ar = 0.5f * glm_vec3_norm(cr);
        total_area += ar;
        if (ar > best_area) { best_area = ar; best = t; }
        glm_vec3_minv(bmin, a, bmin); glm_vec3_maxv(bmax, a, bmax);
        glm_vec3_minv(bmin, b, bmin); glm_vec3_maxv(bmax, b, bmax);
        glm_vec3_minv(bmin, c, bmin); glm_vec3_maxv(bmax, c, bmax);
    }
    extent = glm_vec3_distance(bmin, bmax);
    if (!(best_area > 0.0f) || !(extent > 0.0f)) return ALVIS_E_DEGENERATE;
    tol = 1e-4f * extent;

    /* plane and facing from the largest triangle; every triangle must face the same way */
    {
        vec3 e1, e2;
        alvis__tri(sc, best, &a, &b, &c);
        glm_vec3_sub(b, a, e1);
        glm_vec3_sub(c, a, e2);
        glm_vec3_crossn(e1, e2, n);
    }
    for (t = m->first_triangle; t < m->first_triangle + m->triangle_count; t++) {
        vec3 e1, e2, cr;
        float *p[3];
        int j;
        alvis__tri(sc, t, &p[0], &p[1], &p[2]);
        for (j = 0; j < 3; j++) {
            vec3 d;
            glm_vec3_sub(p[j], a, d);
            if (fabsf(glm_vec3_dot(d, n)) > tol) return ALVIS_E_NOT_PLANAR;
        }
        glm_vec3_sub(p[1], p[0], e1);
        glm_vec3_sub(p[2], p[0], e2);
        glm_vec3_cross(e1, e2, cr);
        if (glm_vec3_dot(cr, n) < -1e-6f * glm_vec3_norm(cr) - 1e-12f) return ALVIS_E_NOT_PLANAR;
    }

    /* uv frame from the largest triangle, if it has a non-degenerate uv triangle */
    if (sc->uvs) {
        const uint32_t *ix = sc->indices + (size_t)best * 3;
        const float *ta = sc->uvs + (size_t)ix[0] * 2, *tb = sc->uvs + (size_t)ix[1] * 2,
                    *tc = sc->uvs + (size_t)ix[2] * 2;
        alvis__tri(sc, best, &a, &b, &c);
        have_uv = alvis__uv_frame(a, b, c, ta, tb, tc, dpdu, dpdv);
        pa_u = ta[0];
        pa_v = ta[1];
    }
    if (have_uv) {
        float *pa = a;
        u0 = v0 = FLT_MAX;
        u1 = v1 = -FLT_MAX;
        for (t = m->first_triangle; t < m->first_triangle + m->triangle_count; t++) {
            for (k = 0; k < 3; k++) {
                uint32_t vi = sc->indices[(size_t)t * 3 + k];
                const float *p = sc->positions + (size_t)vi * 3, *uv = sc->uvs + (size_t)vi * 2;
                vec3 q;
                int j;
                for (j = 0; j < 3; j++)
                    q[j] = pa[j] + (uv[0] - pa_u) * dpdu[j] + (uv[1] - pa_v) * dpdv[j];
                if (glm_vec3_distance(q, (float *)p) > 10.0f * tol) return ALVIS_E_UV_NOT_AFFINE;
                if (uv[0] < u0) u0 = uv[0];
                if (uv[0] > u1) u1 = uv[0];
                if (uv[1] < v0) v0 = uv[1];
                if (uv[1] > v1) v1 = uv[1];
            }
        }
        for (k = 0; k < 3; k++) {
            L->origin[k] = pa[k] + (u0 - pa_u) * dpdu[k] + (v0 - pa_v) * dpdv[k];
            L->edge_s[k] = dpdu[k] * (u1 - u0);
            L->edge_t[k] = dpdv[k] * (v1 - v0);
        }
        L->uv_origin[0] = u0;
        L->uv_origin[1] = v0;
        L->uv_s[0] = u1 - u0;
        L->uv_t[1] = v1 - v0;
    } else {
        /* without uv: the smallest bounding rectangle whose side runs along a triangle edge
         * (a parallelogram's rectangle has one; tried over the first 64 triangles) */
        float best_rect = FLT_MAX, s0 = 0, s1 = 0, t0 = 0, t1 = 0;
        uint32_t tlast = m->first_triangle + (m->triangle_count < 64 ? m->triangle_count : 64);
        alvis__tri(sc, best, &a, &b, &c);
        for (t = m->first_triangle; t < tlast; t++) {
            float *p[3];
            int j;
            alvis__tri(sc, t, &p[0], &p[1], &p[2]);
            for (j = 0; j < 3; j++) {
                vec3 e, sa, ta;
                float a0 = FLT_MAX, a1 = -FLT_MAX, b0 = FLT_MAX, b1 = -FLT_MAX;
                uint32_t t2;
                glm_vec3_sub(p[(j + 1) % 3], p[j], e);
                if (!(glm_vec3_norm(e) > 0.0f)) continue;
                glm_vec3_normalize_to(e, sa);
                glm_vec3_crossn(n, sa, ta);
                for (t2 = m->first_triangle; t2 < m->first_triangle + m->triangle_count; t2++) {
                    for (k = 0; k < 3; k++) {
                        const float *q = sc->positions + (size_t)sc->indices[(size_t)t2 * 3 + k] * 3;
                        vec3 d;
                        float ps, pt;
                        glm_vec3_sub((float *)q, a, d);
                        ps = glm_vec3_dot(d, sa);
                        pt = glm_vec3_dot(d, ta);
                        if (ps < a0) a0 = ps;
                        if (ps > a1) a1 = ps;
                        if (pt < b0) b0 = pt;
                        if (pt > b1) b1 = pt;
                    }
                }
                if ((a1 - a0) * (b1 - b0) < best_rect) {
                    best_rect = (a1 - a0) * (b1 - b0);
                    s0 = a0; s1 = a1; t0 = b0; t1 = b1;
                    glm_vec3_copy(sa, s_axis);
                    glm_vec3_copy(ta, t_axis);
                }
            }
        }
        for (k = 0; k < 3; k++) {
            L->origin[k] = a[k] + s0 * s_axis[k] + t0 * t_axis[k];
            L->edge_s[k] = s_axis[k] * (s1 - s0);
            L->edge_t[k] = t_axis[k] * (t1 - t0);
        }
        L->uv_s[0] = 1.0f;
        L->uv_t[1] = 1.0f;
    }
    {
        vec3 cr;
        glm_vec3_cross(L->edge_s, L->edge_t, cr);
        L->area = glm_vec3_norm(cr);
    }
    if (!(L->area > 0.0f)) return ALVIS_E_DEGENERATE;
    if (fabsf(L->area - total_area) > 1e-3f * L->area) return ALVIS_E_NOT_PARALLELOGRAM;
    glm_vec3_copy(n, L->normal);
    glm_vec3_copy((float *)mat->emissive, L->radiance);
    L->image = (mat->emissive_image >= 0 && (uint32_t)mat->emissive_image < sc->image_count)
                   ? &sc->images[mat->emissive_image]
                   : NULL;
    L->two_sided = mat->double_sided;
    return ALVIS_OK;
}

alvis_status alvis_scene_finalize(alvis_scene *sc, uint32_t *bad_mesh) {
    uint32_t mi, t, k;
    int any = 0;
    if (!sc) return ALVIS_E_ARGUMENT;
    if (sc->vertex_count > sc->vertex_capacity || sc->triangle_count > sc->triangle_capacity ||
        sc->mesh_count > sc->mesh_capacity || sc->material_count > sc->material_capacity ||
        sc->image_count > sc->image_capacity)
        return ALVIS_E_CAPACITY;
    if (sc->triangle_count && (!sc->indices || !sc->tri_mesh || !sc->positions))
        return ALVIS_E_ARGUMENT;
    for (t = 0; t < sc->triangle_count; t++) sc->tri_mesh[t] = 0;
    for (mi = 0; mi < sc->mesh_count; mi++) {
        const alvis_mesh *m = &sc->meshes[mi];
        if (m->first_triangle > sc->triangle_count ||
            m->triangle_count > sc->triangle_count - m->first_triangle ||
            m->material < 0 || (uint32_t)m->material >= sc->material_count)
            return ALVIS_E_ARGUMENT;
        for (t = m->first_triangle; t < m->first_triangle + m->triangle_count; t++)
            sc->tri_mesh[t] = mi;
    }
    sc->degenerate_triangles = 0;
    for (t = 0; t < sc->triangle_count; t++) {
        uint32_t *ix = sc->indices + (size_t)t * 3;
        int bad = 0;
        for (k = 0; k < 3; k++)
            if (ix[k] >= sc->vertex_count || !alvis__finite3(sc->positions + (size_t)ix[k] * 3))
                bad = 1;
        if (!bad) {
            vec3 e1, e2, cr;
            glm_vec3_sub(sc->positions + (size_t)ix[1] * 3, sc->positions + (size_t)ix[0] * 3, e1);
            glm_vec3_sub(sc->positions + (size_t)ix[2] * 3, sc->positions + (size_t)ix[0] * 3, e2);
            glm_vec3_cross(e1, e2, cr);
            if (!(glm_vec3_norm(cr) > 0.0f)) bad = 2;
        }
        if (bad == 1) {
            ix[0] = ix[1] = ix[2] = 0; /* vertex 0 may be bad too: degenerate either way */
        }
        if (bad) sc->degenerate_triangles++;
    }
    /* normals: fill non-finite or zero ones from the face normal of a triangle using them */
    if (sc->normals) {
        for (t = 0; t < sc->triangle_count; t++) {
            uint32_t *ix = sc->indices + (size_t)t * 3;
            for (k = 0; k < 3; k++) {
                float *nv = sc->normals + (size_t)ix[k] * 3;
                if (ix[k] >= sc->vertex_count) continue;
                if (!alvis__finite3(nv) || !(glm_vec3_norm(nv) > 0.0f)) {
                    vec3 e1, e2;
                    glm_vec3_sub(sc->positions + (size_t)ix[1] * 3,
                                 sc->positions + (size_t)ix[0] * 3, e1);
                    glm_vec3_sub(sc->positions + (size_t)ix[2] * 3,
                                 sc->positions + (size_t)ix[0] * 3, e2);
                    glm_vec3_crossn(e1, e2, nv);
                    if (!alvis__finite3(nv)) glm_vec3_zero(nv);
                } else {
                    glm_vec3_normalize(nv);
                }
            }
        }
    }
    glm_vec3_zero(sc->bounds_min);
    glm_vec3_zero(sc->bounds_max);
    for (t = 0; t < sc->triangle_count; t++) {
        const uint32_t *ix = sc->indices + (size_t)t * 3;
        if (ix[0] == ix[1] && ix[1] == ix[2]) continue;
        for (k = 0; k < 3; k++) {
            float *p = sc->positions + (size_t)ix[k] * 3;
            if (!any) {
                glm_vec3_copy(p, sc->bounds_min);
                glm_vec3_copy(p, sc->bounds_max);
                any = 1;
            }
            glm_vec3_minv(sc->bounds_min, p, sc->bounds_min);
            glm_vec3_maxv(sc->bounds_max, p, sc->bounds_max);
        }
    }
    sc->light_count = 0;
    for (mi = 0; mi < sc->mesh_count; mi++) {
        alvis_status st;
        if (!alvis_material_is_emissive(&sc->materials[sc->meshes[mi].material])) continue;
        if (sc->meshes[mi].triangle_count == 0) continue;
        if (sc->light_count >= sc->light_capacity) {
            if (bad_mesh) *bad_mesh = mi;
            return ALVIS_E_CAPACITY;
        }
        st = alvis_light_from_mesh(sc, mi, &sc->lights[sc->light_count]);
        if (st != ALVIS_OK) {
            if (bad_mesh) *bad_mesh = mi;
            return st;
        }
        sc->light_count++;
    }
    return ALVIS_OK;
}

void alvis_camera_ray(const alvis_camera *cam, int width, int height, float px, float py,
                      float org[3], float dir[3]) {
    float th = tanf(0.5f * cam->yfov);
    float aspect = (float)width / (float)(height > 0 ? height : 1);
    float x = (2.0f * px / (float)width - 1.0f) * th * aspect;
    float y = (1.0f - 2.0f * py / (float)height) * th;
    const float *w = cam->world;
    vec3 d;
    d[0] = w[0] * x + w[4] * y - w[8];
    d[1] = w[1] * x + w[5] * y - w[9];
    d[2] = w[2] * x + w[6] * y - w[10];
    glm_vec3_normalize(d);
    org[0] = w[12];
    org[1] = w[13];
    org[2] = w[14];
    dir[0] = d[0];
    dir[1] = d[1];
    dir[2] = d[2];
}

void alvis_camera_fit(const float bmin[3], const float bmax[3], alvis_camera *dest) {
    vec3 c;
    float r = 0.5f * glm_vec3_distance((float *)bmin, (float *)bmax);
    if (!(r > 0.0f) || !isfinite(r)) r = 1.0f;
    glm_vec3_center((float *)bmin, (float *)bmax, c);
    memset(dest, 0, sizeof *dest);
    dest->yfov = 0.8f;
    dest->world[0] = dest->world[5] = dest->world[10] = dest->world[15] = 1.0f;
    dest->world[12] = c[0];
    dest->world[13] = c[1];
    dest->world[14] = c[2] + r / tanf(0.4f) + r;
    dest->znear = 0.01f * r;
    dest->zfar = 10.0f * r;
}
