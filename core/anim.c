/* alvis core: keyframe sampling (LINEAR / STEP / CUBICSPLINE, glTF 2.0 semantics), node poses,
 * and moving a scene's meshes, lights and camera to a pose. See alvis_anim.h. */
#include "alvis_anim.h"

#include <cglm/cglm.h>
#include <math.h>
#include <string.h>

int alvis_anim_components(int path) {
    switch (path) {
    case ALVIS_ANIM_TRANSLATION:
    case ALVIS_ANIM_SCALE: return 3;
    case ALVIS_ANIM_ROTATION: return 4;
    default: return 0;
    }
}

alvis_status alvis_anim_validate(alvis_animation *a, uint32_t *bad_channel) {
    uint32_t i, k;
    float dur = 0.0f;
    if (bad_channel) *bad_channel = UINT32_MAX;
    if (!a || (a->node_count && !a->nodes) || (a->channel_count && !a->channels))
        return ALVIS_E_ARGUMENT;
    for (i = 0; i < a->node_count; i++)
        if (a->nodes[i].parent >= (int32_t)i || a->nodes[i].parent < -1) return ALVIS_E_ARGUMENT;
    for (i = 0; i < a->channel_count; i++) {
        const alvis_anim_channel *c = &a->channels[i];
        int comps = alvis_anim_components(c->path);
        uint32_t per_key = (uint32_t)comps * (c->interpolation == ALVIS_ANIM_CUBICSPLINE ? 3u : 1u);
        if (bad_channel) *bad_channel = i;
        if (c->node >= a->node_count || comps == 0 || c->interpolation < ALVIS_ANIM_LINEAR ||
            c->interpolation > ALVIS_ANIM_CUBICSPLINE || c->key_count == 0 || !c->times ||
            !c->values || a->nodes[c->node].has_matrix)
            return ALVIS_E_ARGUMENT;
        for (k = 0; k < c->key_count; k++) {
            if (!isfinite(c->times[k])) return ALVIS_E_NON_FINITE;
            if (c->times[k] < 0.0f || (k && !(c->times[k] > c->times[k - 1]))) return ALVIS_E_PARSE;
        }
        for (k = 0; k < c->key_count * per_key; k++)
            if (!isfinite(c->values[k])) return ALVIS_E_NON_FINITE;
        if (c->times[c->key_count - 1] > dur) dur = c->times[c->key_count - 1];
    }
    if (bad_channel) *bad_channel = UINT32_MAX;
    a->duration = dur;
    return ALVIS_OK;
}

static void alvis__quat_normalize(float q[4]) {
    float n = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    int k;
    if (n > 0.0f && isfinite(n))
        for (k = 0; k < 4; k++) q[k] /= n;
    else
        q[0] = q[1] = q[2] = q[3] = 0.0f;
}

void alvis_quat_slerp(const float a[4], const float b[4], float s, float dest[4]) {
    float d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3], sign = 1.0f, wa, wb;
    int k;
    if (d < 0.0f) { /* shortest path: q and -q are the same rotation */
        d = -d;
        sign = -1.0f;
    }
    if (d > 0.9995f) { /* nearly equal: lerp (sin ratio is ill-conditioned) */
        wa = 1.0f - s;
        wb = s;
    } else {
        float th = acosf(d), st = sinf(th);
        wa = sinf((1.0f - s) * th) / st;
        wb = sinf(s * th) / st;
    }
    for (k = 0; k < 4; k++) dest[k] = wa * a[k] + sign * wb * b[k];
    alvis__quat_normalize(dest);
}

void alvis_trs_matrix(const float t[3], const float r[4], const float s[3], float dest[16]) {
    float x = r[0], y = r[1], z = r[2], w = r[3];
    float m[9];
    int c, k;
    m[0] = 1 - 2 * (y * y + z * z); m[1] = 2 * (x * y + z * w);     m[2] = 2 * (x * z - y * w);
    m[3] = 2 * (x * y - z * w);     m[4] = 1 - 2 * (x * x + z * z); m[5] = 2 * (y * z + x * w);
    m[6] = 2 * (x * z + y * w);     m[7] = 2 * (y * z - x * w);     m[8] = 1 - 2 * (x * x + y * y);
    for (c = 0; c < 3; c++) {
        for (k = 0; k < 3; k++) dest[c * 4 + k] = m[c * 3 + k] * s[c];
        dest[c * 4 + 3] = 0.0f;
    }
    dest[12] = t[0];
    dest[13] = t[1];
    dest[14] = t[2];
    dest[15] = 1.0f;
}

/* Index k of the interval [times[k], times[k+1]) holding t (0 <= k < n - 1); n >= 2. */
static uint32_t alvis__interval(const float *times, uint32_t n, float t) {
    uint32_t lo = 0, hi = n - 1; /* times[lo] <= t < times[hi] */
    while (hi - lo > 1) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (times[mid] <= t) lo = mid;
        else hi = mid;
    }
    return lo;
}

void alvis_anim_sample(const alvis_anim_channel *c, float t, float dest[4]) {
    int comps = alvis_anim_components(c->path), cubic = c->interpolation == ALVIS_ANIM_CUBICSPLINE;
    uint32_t n = c->key_count, stride = (uint32_t)comps * (cubic ? 3u : 1u), k;
    const float *v = c->values + (cubic ? comps : 0); /* value of key 0 */
    int j;
    dest[0] = dest[1] = dest[2] = dest[3] = 0.0f;
    if (comps == 0 || n == 0) return;
    if (!(t > c->times[0]) || n == 1) { /* before the first key, or NaN */
        for (j = 0; j < comps; j++) dest[j] = v[j];
    } else if (t >= c->times[n - 1]) {
        for (j = 0; j < comps; j++) dest[j] = v[(size_t)(n - 1) * stride + j];
    } else {
        float t0, t1, dt, s;
        const float *a, *b;
        k = alvis__interval(c->times, n, t);
        t0 = c->times[k];
        t1 = c->times[k + 1];
        dt = t1 - t0;
        s = (t - t0) / dt;
        a = v + (size_t)k * stride;
        b = v + (size_t)(k + 1) * stride;
        if (c->interpolation == ALVIS_ANIM_STEP) {
            for (j = 0; j < comps; j++) dest[j] = a[j];
        } else if (cubic) {
            const float *out_a = a + comps, *in_b = b - comps;
            float s2 = s * s, s3 = s2 * s;
            float h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
                  h11 = s3 - s2;
            for (j = 0; j < comps; j++)
                dest[j] = h00 * a[j] + h10 * dt * out_a[j] + h01 * b[j] + h11 * dt * in_b[j];
        } else if (c->path == ALVIS_ANIM_ROTATION) {
            alvis_quat_slerp(a, b, s, dest);
        } else {
            for (j = 0; j < comps; j++) dest[j] = a[j] + s * (b[j] - a[j]);
        }
    }
    if (c->path == ALVIS_ANIM_ROTATION) alvis__quat_normalize(dest);
}

double alvis_anim_loop_time(const alvis_animation *a, double seconds) {
    double d = a ? (double)a->duration : 0.0, r;
    if (!(d > 0.0) || !isfinite(seconds)) return isfinite(seconds) ? seconds : 0.0;
    r = fmod(seconds, d);
    return r < 0.0 ? r + d : r;
}

/* column-major dest = a * b (dest may not alias) */
float alvis_mat4_normal_cofactors(const float *w, float *nm) {
    nm[0] = w[5] * w[10] - w[6] * w[9];
    nm[1] = w[6] * w[8] - w[4] * w[10];
    nm[2] = w[4] * w[9] - w[5] * w[8];
    nm[3] = w[9] * w[2] - w[10] * w[1];
    nm[4] = w[10] * w[0] - w[8] * w[2];
    nm[5] = w[8] * w[1] - w[9] * w[0];
    nm[6] = w[1] * w[6] - w[2] * w[5];
    nm[7] = w[2] * w[4] - w[0] * w[6];
    nm[8] = w[0] * w[5] - w[1] * w[4];
    return w[0] * nm[0] + w[1] * nm[1] + w[2] * nm[2];
}

void alvis_mat4_mul(const float *a, const float *b, float *dest) {
    int r, c, k;
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++) {
            float s = 0.0f;
            for (k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
            dest[c * 4 + r] = s;
        }
}

void alvis_anim_pose(const alvis_animation *a, float t, alvis_anim_trs *scratch,
                     float *world_dest) {
    uint32_t i;
    for (i = 0; i < a->node_count; i++) {
        const alvis_anim_node *nd = &a->nodes[i];
        memcpy(scratch[i].t, nd->translation, sizeof scratch[i].t);
        memcpy(scratch[i].r, nd->rotation, sizeof scratch[i].r);
        memcpy(scratch[i].s, nd->scale, sizeof scratch[i].s);
    }
    for (i = 0; i < a->channel_count; i++) {
        const alvis_anim_channel *c = &a->channels[i];
        float v[4];
        alvis_anim_sample(c, t, v);
        if (c->path == ALVIS_ANIM_TRANSLATION) memcpy(scratch[c->node].t, v, sizeof(float) * 3);
        else if (c->path == ALVIS_ANIM_SCALE) memcpy(scratch[c->node].s, v, sizeof(float) * 3);
        else memcpy(scratch[c->node].r, v, sizeof(float) * 4);
    }
    for (i = 0; i < a->node_count; i++) {
        const alvis_anim_node *nd = &a->nodes[i];
        float local[16];
        if (nd->has_matrix) memcpy(local, nd->matrix, sizeof local);
        else alvis_trs_matrix(scratch[i].t, scratch[i].r, scratch[i].s, local);
        if (nd->parent >= 0) alvis_mat4_mul(world_dest + (size_t)nd->parent * 16, local, world_dest + (size_t)i * 16);
        else memcpy(world_dest + (size_t)i * 16, local, sizeof local);
    }
}

void alvis_anim_moving_nodes(const alvis_animation *a, uint8_t *dest) {
    uint32_t i;
    memset(dest, 0, a->node_count);
    for (i = 0; i < a->channel_count; i++)
        if (a->channels[i].node < a->node_count) dest[a->channels[i].node] = 1;
    for (i = 0; i < a->node_count; i++) /* parents come first */
        if (a->nodes[i].parent >= 0 && dest[a->nodes[i].parent]) dest[i] = 1;
}

static void alvis__grow(float *bmin, float *bmax, const float *p) {
    int k;
    for (k = 0; k < 3; k++) {
        if (p[k] < bmin[k]) bmin[k] = p[k];
        if (p[k] > bmax[k]) bmax[k] = p[k];
    }
}

/* Moves mesh m's vertices and normals to delta times the rest arrays. */
static void alvis__move_mesh(alvis_scene *sc, const alvis_anim_binding *b, uint32_t m,
                             const float *delta) {
    const alvis_mesh *me = &sc->meshes[m];
    const float *w = delta;
    float nm[9], det, sgn;
    uint32_t v;
    int k;
    det = alvis_mat4_normal_cofactors(w, nm);
    sgn = det < 0.0f ? -1.0f : 1.0f;
    for (v = me->first_vertex; v < me->first_vertex + me->vertex_count && v < sc->vertex_count; v++) {
        const float *p = b->rest_positions + (size_t)v * 3;
        float *op = sc->positions + (size_t)v * 3;
        for (k = 0; k < 3; k++) op[k] = w[k] * p[0] + w[4 + k] * p[1] + w[8 + k] * p[2] + w[12 + k];
        if (b->rest_normals && sc->normals) {
            const float *q = b->rest_normals + (size_t)v * 3;
            float *on = sc->normals + (size_t)v * 3, len;
            for (k = 0; k < 3; k++) on[k] = sgn * (nm[k] * q[0] + nm[3 + k] * q[1] + nm[6 + k] * q[2]);
            len = sqrtf(on[0] * on[0] + on[1] * on[1] + on[2] * on[2]);
            if (len > 0.0f && isfinite(len))
                for (k = 0; k < 3; k++) on[k] /= len;
            else
                memcpy(on, q, sizeof(float) * 3);
        }
    }
}

alvis_status alvis_scene_apply_pose(alvis_scene *sc, const alvis_animation *a,
                                    const alvis_anim_binding *b, const float *world,
                                    float *mesh_delta_dest, uint32_t *bad_mesh) {
    static const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    uint32_t m, l, t;
    alvis_status result = ALVIS_OK;
    if (bad_mesh) *bad_mesh = UINT32_MAX;
    if (!sc || !a || !b || !world || !b->mesh_node || !b->rest_world || !b->rest_positions ||
        !b->moving)
        return ALVIS_E_ARGUMENT;
    memcpy(sc->bounds_min, b->rest_bounds_min, sizeof sc->bounds_min);
    memcpy(sc->bounds_max, b->rest_bounds_max, sizeof sc->bounds_max);
    for (m = 0; m < sc->mesh_count; m++) {
        int32_t nd = b->mesh_node[m];
        float delta[16];
        alvis_mesh *me = &sc->meshes[m];
        if (nd < 0 || (uint32_t)nd >= a->node_count || !b->moving[nd]) {
            if (mesh_delta_dest) memcpy(mesh_delta_dest + (size_t)m * 16, identity, sizeof identity);
            continue;
        }
        {
            mat4 rest, inv, cur, d;
            memcpy(rest, b->rest_world + (size_t)m * 16, sizeof rest);
            memcpy(cur, world + (size_t)nd * 16, sizeof cur);
            glm_mat4_inv(rest, inv);
            glm_mat4_mul(cur, inv, d);
            memcpy(delta, d, sizeof delta);
        }
        alvis__move_mesh(sc, b, m, delta);
        memcpy(me->world, world + (size_t)nd * 16, sizeof me->world);
        if (mesh_delta_dest) memcpy(mesh_delta_dest + (size_t)m * 16, delta, sizeof delta);
        for (t = me->first_triangle; t < me->first_triangle + me->triangle_count; t++) {
            const uint32_t *ix = sc->indices + (size_t)t * 3;
            int k;
            if (ix[0] == ix[1] && ix[1] == ix[2]) continue;
            for (k = 0; k < 3; k++)
                if (ix[k] < sc->vertex_count) alvis__grow(sc->bounds_min, sc->bounds_max, sc->positions + (size_t)ix[k] * 3);
        }
    }
    for (l = 0; l < sc->light_count; l++) {
        alvis_light moved;
        const alvis_image *img = sc->lights[l].image;
        uint32_t lm = sc->lights[l].mesh;
        alvis_status st;
        if (lm >= sc->mesh_count || b->mesh_node[lm] < 0 || !b->moving[b->mesh_node[lm]]) continue;
        st = alvis_light_from_mesh(sc, lm, &moved);
        if (st != ALVIS_OK) {
            if (result == ALVIS_OK) {
                result = st;
                if (bad_mesh) *bad_mesh = lm;
            }
            continue;
        }
        moved.image = img;
        sc->lights[l] = moved;
    }
    if (b->camera_node >= 0 && (uint32_t)b->camera_node < a->node_count && b->moving[b->camera_node]) {
        float w[16];
        int col, k;
        memcpy(w, world + (size_t)b->camera_node * 16, sizeof w);
        for (col = 0; col < 3; col++) { /* rotation without scale, as the importer does */
            float len = sqrtf(w[col * 4] * w[col * 4] + w[col * 4 + 1] * w[col * 4 + 1] +
                              w[col * 4 + 2] * w[col * 4 + 2]);
            if (len > 0.0f)
                for (k = 0; k < 3; k++) w[col * 4 + k] /= len;
            w[col * 4 + 3] = 0.0f;
        }
        w[15] = 1.0f;
        memcpy(sc->camera.world, w, sizeof w);
    }
    return result;
}
