// The F of the ratio estimator (included by filter_fs and unshadowed_fs): every VPL of
// every light at x, unshadowed (alvis_gather_vpl without visibility).
#define VPL_VEC4 (ALVIS_VPL_FLOATS / 4)
layout(std430, binding = 0) readonly buffer Vpls { vec4 vpl[]; };
// compact copy for the unshadowed loop: [2i] = position, area; [2i+1] = power (uniform reads
// are much cheaper than storage-buffer reads on llvmpipe)
layout(std140) uniform VplCompact { vec4 vplc[ALVIS_GLES_COMPACT_VEC4]; };
uniform vec3 u_l_normal[ALVIS_GLES_MAX_LIGHTS];
uniform int u_light_count;
uniform int u_l_first[ALVIS_GLES_MAX_LIGHTS];
uniform int u_l_count[ALVIS_GLES_MAX_LIGHTS];
uniform int u_l_two[ALVIS_GLES_MAX_LIGHTS];
uniform vec3 u_l_origin[ALVIS_GLES_MAX_LIGHTS];
uniform vec3 u_l_es[ALVIS_GLES_MAX_LIGHTS];
uniform vec3 u_l_et[ALVIS_GLES_MAX_LIGHTS];
uniform int u_near;
uniform float u_near_k;

// F: every VPL of every light, unshadowed (alvis_gather_vpl without visibility)
vec3 unshadowed_all(vec3 x, vec3 n) {
    vec3 F = vec3(0.0);
    for (int l = 0; l < u_light_count; l++)
        for (int i = u_l_first[l]; i < u_l_first[l] + u_l_count[l]; i++) {
            vec4 q0 = vplc[2 * i], q2 = vplc[2 * i + 1];
            vec3 y = q0.xyz, ln = u_l_normal[l], power = q2.xyz;
            float area = q0.w;
            vec3 d = y - x;
            float r2 = dot(d, d);
            if (r2 <= 1e-12) continue;
            float h = dot(ln, x - y);
            if (u_l_two[l] != 0) h = abs(h);
            else if (h <= 0.0) continue;
            float r = sqrt(r2);
            float cos_x = dot(n, d) / r;
            if (cos_x <= 0.0) continue;
            if (u_near == 0 || r2 >= u_near_k * u_near_k * area) {
                F += power * (cos_x * (h / r) / r2);
            } else {
                vec4 q3 = vpl[i * VPL_VEC4 + 3];
                vec3 rect[4];
                rect[0] = u_l_origin[l] + q3.x * u_l_es[l] + q3.y * u_l_et[l];
                rect[1] = u_l_origin[l] + q3.z * u_l_es[l] + q3.y * u_l_et[l];
                rect[2] = u_l_origin[l] + q3.z * u_l_es[l] + q3.w * u_l_et[l];
                rect[3] = u_l_origin[l] + q3.x * u_l_es[l] + q3.w * u_l_et[l];
                F += (power / area) * rect_cosine_integral(rect, x, n);
            }
        }
    return F;
}

