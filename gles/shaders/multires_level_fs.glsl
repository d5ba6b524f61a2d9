// Multiresolution gather: each pixel's level (core/multires.c alvis__pixel_level), the largest
// L <= u_mres_levels whose block is flat; 255 for background and emissive pixels. With
// fragment storage buffers also the surface pixels per level (the stats).
// g_pos, g_col: the G-buffer (common.glsl)
uniform highp sampler2D u_mres_nrm; // the levels' atlas: normal, w 1 when flat
uniform int u_mres_levels;
uniform int u_mres_off[ALVIS_MULTIRES_LEVELS_MAX + 1]; // level L's first atlas row
#if ALVIS_VARIANT_COUNT
layout(std430, binding = 5) buffer MresCount { uint mres_count[ALVIS_MULTIRES_LEVELS_MAX + 1]; };
#endif
layout(location = 0) out uvec4 o_lvl;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 P, N;
    gb_read(px, P, N);
    if (P.w != 1.0) { o_lvl = uvec4(255u); return; }
    int lv = 0;
    for (int L = u_mres_levels; L >= 1 && lv == 0; L--)
        if (texelFetch(u_mres_nrm, ivec2(px.x >> L, (px.y >> L) + u_mres_off[L]), 0).w == 1.0)
            lv = L;
#if ALVIS_VARIANT_COUNT
    atomicAdd(mres_count[lv], 1u);
#endif
    o_lvl = uvec4(uint(lv));
}
