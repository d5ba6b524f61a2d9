// Multiresolution gather: the listed level-0 pixels' S and U from the compact target back to
// their pixels (u_mres_need: 1 + the list index, 0 not gathered), zero elsewhere.
uniform highp usampler2D u_mres_need;
uniform highp sampler2D u_mres_e, u_mres_u; // the compact S and U, u_mres_cw a row
uniform int u_mres_cw;
layout(location = 0) out vec4 o_e;
layout(location = 1) out vec4 o_u;

void main() {
    uint s = texelFetch(u_mres_need, ivec2(gl_FragCoord.xy), 0).x;
    if (s == 0u) {
        o_e = vec4(0.0);
        o_u = vec4(0.0);
        return;
    }
    int k = int(s) - 1;
    ivec2 t = ivec2(k % u_mres_cw, k / u_mres_cw);
    o_e = texelFetch(u_mres_e, t, 0);
    o_u = texelFetch(u_mres_u, t, 0);
}
