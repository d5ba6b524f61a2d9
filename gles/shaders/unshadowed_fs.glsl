// F of the ratio estimator at the even pixels (2i, 2j) only: a half-resolution pass, so every
// SIMD lane does useful work (core: the gather stores the same samples). w = 1 marks a sample
// on a lit surface.
uniform sampler2D g_pos;
uniform sampler2D g_nrm;
layout(location = 0) out vec4 o_f;
// the geometric factors of the merged VPLs at this sample (u_fcache 1 write, 2 read; u_fper
// floats per sample), cached like the gather's while geometry and camera stay
layout(std430, binding = 4) buffer FCache { float fcache[]; };
uniform int u_fcache, u_fper;
uniform int u_f_base; // the merged-VPL chunk's first index (F sums chunk by chunk)
void main() {
    ivec2 q = 2 * ivec2(gl_FragCoord.xy);
    ivec2 sz = textureSize(g_pos, 0);
    if (any(greaterThanEqual(q, sz))) { o_f = vec4(0.0); return; }
    vec4 P = texelFetch(g_pos, q, 0);
    if (P.w != 1.0) { o_f = vec4(0.0); return; }
#if !defined(ALVIS_VARIANT_CACHE) || ALVIS_VARIANT_CACHE != 2
    if (u_fcache == 0) {
        o_f = vec4(unshadowed_all(P.xyz, texelFetch(g_nrm, q, 0).xyz), 1.0);
        return;
    }
#endif
    int base = (int(gl_FragCoord.y) * ((sz.x + 1) / 2) + int(gl_FragCoord.x)) * u_fper + u_f_base;
    vec3 x = P.xyz, n = texelFetch(g_nrm, q, 0).xyz, F = vec3(0.0);
    for (int i = 0; i < u_f_count; i++) {
            vec4 q2 = vplc[3 * i + 1];
            int l = int(q2.w);
            float k;
            if (u_fcache == 2) {
                k = fcache[base + i];
            } else {
#if !defined(ALVIS_VARIANT_CACHE) || ALVIS_VARIANT_CACHE != 2
                vec4 q0 = vplc[3 * i];
                /* as unshadowed_all: merged VPLs get twice the near-field radius */
                if (!gather_k(l, x, n, q0.xyz, q0.w, vplc[3 * i + 2], 2.0 * u_near_k, k)) k = 0.0;
                fcache[base + i] = k;
#else
                k = 0.0;
#endif
            }
            F += q2.xyz * k;
    }
    o_f = vec4(F, 1.0);
}
