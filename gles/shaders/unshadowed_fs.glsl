// F of the ratio estimator at the even pixels (2i, 2j) only: a half-resolution pass, so every
// SIMD lane does useful work (core: the gather stores the same samples). w = 1 marks a sample
// on a lit surface.
// g_pos, g_col: the G-buffer (common.glsl)
layout(location = 0) out vec4 o_f;
// the merged VPLs' factors at this sample (f_factor: halves, two a word; u_fcache 1 write,
// 2 read; u_fper factors per sample, a sample's first in a word of its own), cached like the
// gather's while geometry and camera stay
layout(std430, binding = 4) buffer FCache { uint fcache[]; };
float fc_load(int e) {
    vec2 h = unpackHalf2x16(fcache[e >> 1]);
    return (e & 1) == 0 ? h.x : h.y;
}
void fc_store(int e, float v) {
    uint h = packHalf2x16(vec2(v, 0.0)), w = fcache[e >> 1]; // v is a half: exact
    fcache[e >> 1] = (e & 1) == 0 ? (w & 0xFFFF0000u) | h : (w & 0xFFFFu) | (h << 16);
}
uniform int u_fcache, u_fper;
uniform int u_f_base; // the merged-VPL chunk's first index (F sums chunk by chunk)
#if ALVIS_VARIANT_MRES
// Multiresolution gather (pass_multires.c): u_mres_level 0, the samples of the pixels
// u_mres_need marks only; L >= 1, F at the level's texels the composite reads (the atlas)
uniform int u_mres_level;
uniform highp sampler2D u_mres_pos, u_mres_nrm;
uniform highp usampler2D u_mres_need;
#endif
void main() {
#if ALVIS_VARIANT_MRES
    if (u_mres_level > 0) {
        ivec2 c = ivec2(gl_FragCoord.xy);
        if (texelFetch(u_mres_need, c, 0).x == 0u) { o_f = vec4(0.0); return; }
        o_f = vec4(unshadowed_all(texelFetch(u_mres_pos, c, 0).xyz, texelFetch(u_mres_nrm, c, 0).xyz), 1.0);
        return;
    }
#endif
    ivec2 q = 2 * ivec2(gl_FragCoord.xy);
    ivec2 sz = textureSize(g_pos, 0);
    if (any(greaterThanEqual(q, sz))) { o_f = vec4(0.0); return; }
#if ALVIS_VARIANT_MRES
    if (texelFetch(u_mres_need, q, 0).x == 0u) { o_f = vec4(0.0); return; }
#endif
    vec4 P, N;
    gb_read(q, P, N);
    if (P.w != 1.0) { o_f = vec4(0.0); return; }
#if !defined(ALVIS_VARIANT_CACHE) || ALVIS_VARIANT_CACHE != 2
    if (u_fcache == 0) {
        o_f = vec4(unshadowed_all(P.xyz, N.xyz), 1.0);
        return;
    }
#endif
    int stride = (u_fper + 1) & ~1;
    int base = (int(gl_FragCoord.y) * ((sz.x + 1) / 2) + int(gl_FragCoord.x)) * stride + u_f_base;
    vec3 x = P.xyz, n = N.xyz, F = vec3(0.0);
    for (int i = 0; i < u_f_count; i++) {
        vec4 q0 = vplc[3 * i], q2 = vplc[3 * i + 1];
        int l = int(q2.w);
        float k;
        if (u_fcache == 2) {
            k = fc_load(base + i);
        } else {
#if !defined(ALVIS_VARIANT_CACHE) || ALVIS_VARIANT_CACHE != 2
            k = f_factor(l, x, n, q0, vplc[3 * i + 2]);
            fc_store(base + i, k);
#else
            k = 0.0;
#endif
        }
        F += f_term(q2.xyz, q0.w, k);
    }
    o_f = vec4(F, 1.0);
}
