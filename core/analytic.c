/* alvis core: Lambert's polygon formula and convex polygon clipping. */
#include "alvis_analytic.h"

#include <cglm/cglm.h>
#include <math.h>

int alvis_polygon_clip_plane(const float (*poly)[3], int n, const float p0[3], const float pn[3],
                             float (*dest)[3], int cap) {
    int i, m = 0;
    if (n < 1 || n > ALVIS_POLY_MAX) return 0;
    for (i = 0; i < n; i++) {
        const float *a = poly[i], *b = poly[(i + 1) % n];
        float da = (a[0] - p0[0]) * pn[0] + (a[1] - p0[1]) * pn[1] + (a[2] - p0[2]) * pn[2];
        float db = (b[0] - p0[0]) * pn[0] + (b[1] - p0[1]) * pn[1] + (b[2] - p0[2]) * pn[2];
        if (!isfinite(da) || !isfinite(db)) return 0;
        if (da >= 0.0f) {
            if (m >= cap) return 0;
            glm_vec3_copy((float *)a, dest[m++]);
        }
        if ((da >= 0.0f) != (db >= 0.0f)) {
            float t = da / (da - db);
            if (m >= cap) return 0;
            glm_vec3_lerp((float *)a, (float *)b, t, dest[m++]);
        }
    }
    return m >= 3 ? m : 0;
}

float alvis_polygon_cosine_integral(const float (*poly)[3], int n, const float x[3],
                                    const float nx[3]) {
    float clipped[ALVIS_POLY_MAX + 8][3];
    double sum = 0.0;
    int m, i;
    if (n < 3 || n > ALVIS_POLY_MAX) return 0.0f;
    m = alvis_polygon_clip_plane(poly, n, x, nx, clipped, ALVIS_POLY_MAX + 8);
    for (i = 0; i < m; i++) {
        /* double precision: near the polygon the angles come from nearly parallel vectors */
        double u[3], v[3], c[3], lu, lv, lc, th;
        int k;
        for (k = 0; k < 3; k++) {
            u[k] = (double)clipped[i][k] - x[k];
            v[k] = (double)clipped[(i + 1) % m][k] - x[k];
        }
        lu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        lv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (!(lu > 0.0) || !(lv > 0.0)) continue; /* a vertex at x contributes nothing */
        c[0] = u[1] * v[2] - u[2] * v[1];
        c[1] = u[2] * v[0] - u[0] * v[2];
        c[2] = u[0] * v[1] - u[1] * v[0];
        lc = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        if (!(lc > 0.0)) continue; /* edge through x (x on the polygon's plane) */
        th = atan2(lc, u[0] * v[0] + u[1] * v[1] + u[2] * v[2]);
        sum += th * (c[0] * nx[0] + c[1] * nx[1] + c[2] * nx[2]) / lc;
    }
    sum = 0.5 * fabs(sum);
    return isfinite(sum) ? (float)sum : 0.0f;
}

int alvis_polygon_clip_convex(const float (*subject)[3], int ns, const float (*clip)[3], int nc,
                              const float normal[3], float (*dest)[3], int cap) {
    float buf[2][ALVIS_POLY_MAX][3];
    int i, m = ns, cur = 0, k;
    float wind;
    vec3 centroid = {0, 0, 0};
    if (ns < 3 || nc < 3 || ns > ALVIS_POLY_MAX || nc > ALVIS_POLY_MAX) return 0;
    for (i = 0; i < ns; i++) glm_vec3_copy((float *)subject[i], buf[0][i]);
    for (i = 0; i < nc; i++) glm_vec3_add(centroid, (float *)clip[i], centroid);
    glm_vec3_scale(centroid, 1.0f / (float)nc, centroid);
    for (i = 0; i < nc && m >= 3; i++) {
        vec3 e, inward, d;
        glm_vec3_sub((float *)clip[(i + 1) % nc], (float *)clip[i], e);
        glm_vec3_cross((float *)normal, e, inward);
        glm_vec3_sub(centroid, (float *)clip[i], d);
        wind = glm_vec3_dot(inward, d);
        if (wind < 0.0f) glm_vec3_negate(inward);
        m = alvis_polygon_clip_plane((const float(*)[3])buf[cur], m, clip[i], inward, buf[1 - cur],
                                     ALVIS_POLY_MAX);
        cur = 1 - cur;
    }
    if (m < 3 || m > cap) return 0;
    for (k = 0; k < m; k++) glm_vec3_copy(buf[cur][k], dest[k]);
    return m;
}

float alvis_polygon_area(const float (*poly)[3], int n) {
    vec3 acc = {0, 0, 0};
    int i;
    if (n < 3) return 0.0f;
    for (i = 1; i + 1 < n; i++) {
        vec3 e1, e2, c;
        glm_vec3_sub((float *)poly[i], (float *)poly[0], e1);
        glm_vec3_sub((float *)poly[i + 1], (float *)poly[0], e2);
        glm_vec3_cross(e1, e2, c);
        glm_vec3_add(acc, c, acc);
    }
    return 0.5f * glm_vec3_norm(acc);
}
