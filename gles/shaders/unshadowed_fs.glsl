// F of the ratio estimator at the even pixels (2i, 2j) only: a half-resolution pass, so every
// SIMD lane does useful work (core: the gather stores the same samples). w = 1 marks a sample
// on a lit surface.
uniform sampler2D g_pos;
uniform sampler2D g_nrm;
layout(location = 0) out vec4 o_f;
void main() {
    ivec2 q = 2 * ivec2(gl_FragCoord.xy);
    ivec2 sz = textureSize(g_pos, 0);
    if (any(greaterThanEqual(q, sz))) { o_f = vec4(0.0); return; }
    vec4 P = texelFetch(g_pos, q, 0);
    if (P.w != 1.0) { o_f = vec4(0.0); return; }
    o_f = vec4(unshadowed_all(P.xyz, texelFetch(g_nrm, q, 0).xyz), 1.0);
}
