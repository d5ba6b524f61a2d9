// Geometry-aware filter over the interleave tile window and composite (alvis_filter_weight,
// core/render_cpu.c): radiance = albedo / pi * E_filtered; emissive pixels show emission.
uniform sampler2D g_pos;
uniform sampler2D g_nrm;
uniform sampler2D g_col;
uniform sampler2D u_e;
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
        vec3 acc = E;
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
                    wsum += w;
                }
            }
        E = acc / wsum;
    }
    vec3 o = col / 3.14159265358979 * E;
    // never NaN or Inf on screen (as core): a non-finite value becomes 0
    bvec3 bad = bvec3(isnan(o.r) || isinf(o.r), isnan(o.g) || isinf(o.g), isnan(o.b) || isinf(o.b));
    o_col = vec4(mix(o, vec3(0.0), bvec3(bad)), 1.0);
}
