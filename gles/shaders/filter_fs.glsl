// Geometry-aware filter over the interleave tile window and composite (alvis_filter_weight,
// core/render_cpu.c): radiance = albedo / pi * E_filtered; emissive pixels show emission.
// Paper filter (u_ratio 0): E_filtered = sum w S / sum w.
// Ratio estimator (u_ratio 1, beyond the paper; Heitz, Hill, McGuire 2018): the filter
// estimates only the visible fraction, E_filtered = F * (sum w S) / (sum w U), with F the
// unshadowed sum over every VPL at this pixel (no marching, so cheap) and U each subset's
// unshadowed sum: the unshadowed part is then exact at every pixel (no filter blur of the
// lighting gradient, no tile pattern), and only the shadow is filtered.
uniform sampler2D g_pos;
uniform sampler2D g_nrm;
uniform sampler2D g_col;
uniform sampler2D u_e;
uniform sampler2D u_u;
uniform int u_ratio;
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
uniform int u_filter;
uniform int u_tile_w, u_tile_h;
uniform float u_plane_tol, u_normal_min;
layout(location = 0) out vec4 o_col;

float filter_weight(vec3 xp, vec3 np, float depth_p, vec3 xq, vec3 nq) {
    if (!(depth_p > 0.0)) return 0.0;
    float wp = max(0.0, 1.0 - abs(dot(np, xq - xp)) / (u_plane_tol * depth_p));
    float c = dot(np, nq);
    float wn = c > u_normal_min ? (c - u_normal_min) / (1.0 - u_normal_min) : 0.0;
    return wp * wn;
}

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

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 P = texelFetch(g_pos, px, 0);
    vec3 col = texelFetch(g_col, px, 0).rgb;
    if (P.w == 0.0) { o_col = vec4(0.0, 0.0, 0.0, 1.0); return; }
    if (P.w == 2.0) {
        bvec3 bad = bvec3(isnan(col.r) || isinf(col.r), isnan(col.g) || isinf(col.g), isnan(col.b) || isinf(col.b));
        o_col = vec4(mix(col, vec3(0.0), bad), 1.0);
        return;
    }
    vec3 E = texelFetch(u_e, px, 0).rgb;
    if (u_filter != 0) {
        vec4 N = texelFetch(g_nrm, px, 0);
        ivec2 sz = textureSize(u_e, 0);
        vec3 acc = E, uacc = texelFetch(u_u, px, 0).rgb;
        float wsum = 1.0;
        // the tile window around the pixel, shifted inside the image so it still holds one
        // pixel of each tile position (each subset once), as core/render_cpu.c
        int x0 = px.x - u_tile_w / 2, y0 = px.y - u_tile_h / 2;
        x0 = max(min(x0, sz.x - u_tile_w), 0);
        y0 = max(min(y0, sz.y - u_tile_h), 0);
        for (int j = 0; j < u_tile_h; j++)
            for (int i = 0; i < u_tile_w; i++) {
                ivec2 q = ivec2(x0 + i, y0 + j);
                if (q == px || any(greaterThanEqual(q, sz))) continue;
                vec4 Pq = texelFetch(g_pos, q, 0);
                if (Pq.w != 1.0) continue;
                float w = filter_weight(P.xyz, N.xyz, N.w, Pq.xyz, texelFetch(g_nrm, q, 0).xyz);
                if (w > 0.0) {
                    acc += w * texelFetch(u_e, q, 0).rgb;
                    uacc += w * texelFetch(u_u, q, 0).rgb;
                    wsum += w;
                }
            }
        E = acc / wsum;
        if (u_ratio != 0) {
            vec3 F = unshadowed_all(P.xyz, N.xyz);
            // per channel; a channel no subset in the window lights keeps the plain average
            for (int c = 0; c < 3; c++)
                if (uacc[c] > 0.0) E[c] = F[c] * min(acc[c] / uacc[c], 1.0);
        }
    }
    vec3 o = col / 3.14159265358979 * E;
    // never NaN or Inf on screen (as core): a non-finite value becomes 0
    bvec3 bad = bvec3(isnan(o.r) || isinf(o.r), isnan(o.g) || isinf(o.g), isnan(o.b) || isinf(o.b));
    o_col = vec4(mix(o, vec3(0.0), bvec3(bad)), 1.0);
}
