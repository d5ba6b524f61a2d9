// Multiresolution gather: which texels the composite reads, so only those are gathered
// (core/multires.c alvis__needed and alvis__needed0). u_mres_level 0: the pixels (the full-size
// target), a surface pixel read by a level-0 pixel's filter window or, even, as its F sample;
// L >= 1: the atlas rows of level L, a flat texel read by the sliding box of a pixel of a
// texel selected at L (flat, no flat block above). Out: 1 gather, 0 not.
uniform highp sampler2D u_mres_nrm;  // the levels' atlas: normal, w 1 when flat
uniform highp usampler2D u_mres_lvl; // each pixel's level (255: not a surface)
uniform int u_mres_level, u_mres_levels, u_mres_y0;
uniform int u_mres_off[ALVIS_MULTIRES_LEVELS_MAX + 1];
uniform int u_tile_w, u_tile_h, u_filter; // u_filter: filter on and a tile above 1 x 1
uniform int u_mres_ratio;                 // the ratio estimator (F samples)
layout(location = 0) out uvec4 o_need;
#if ALVIS_VARIANT_LIST
// level 0: the pixels to gather, listed (x | y << 16) so the gather's SIMD lanes are all
// pixels that gather (pass_multires.c); the need is then 1 + the pixel's list index
layout(std430, binding = 6) buffer MresList { uint mres_list_count; uint mres_list[]; };
#endif

ivec2 lsize(int L) {
    ivec2 sz = textureSize(u_mres_lvl, 0);
    return (sz + (1 << L) - 1) >> L;
}

bool flat_at(int L, int I, int J) {
    return texelFetch(u_mres_nrm, ivec2(I, J + u_mres_off[L]), 0).w == 1.0;
}

bool selected(int L, int I, int J) {
    ivec2 n = lsize(L);
    if (I < 0 || J < 0 || I >= n.x || J >= n.y || !flat_at(L, I, J)) return false;
    for (int M = L + 1; M <= u_mres_levels; M++)
        if (flat_at(M, I >> (M - L), J >> (M - L))) return false;
    return true;
}

bool reads(int T, int X, int L, int n, int tw) {
    float a0, b0, a1, b1;
    int s = 1 << L;
    mres_box(T * s, L, n, tw, a0, b0);
    mres_box(T * s + s - 1, L, n, tw, a1, b1);
    return mres_overlap(X, a0, b1) > 0.0;
}

bool selected0(ivec2 q, ivec2 sz) {
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, sz))) return false;
    return texelFetch(u_mres_lvl, q, 0).x == 0u;
}

int win0(int c, int n, int tw) { return max(min(c - tw / 2, n - tw), 0); }

bool needed0(ivec2 p) {
    ivec2 sz = textureSize(u_mres_lvl, 0);
    if (texelFetch(u_mres_lvl, p, 0).x == 255u) return false;
    if (u_filter == 0) return selected0(p, sz);
    int tw = u_tile_w, th = u_tile_h, rx = max(tw, 2), ry = max(th, 2);
    bool fsample = u_mres_ratio != 0 && (p.x & 1) == 0 && (p.y & 1) == 0;
    // away from the borders every candidate's window is [t - tw / 2, + tw): only the tw x th
    // pixels t whose window holds p, and the 3 x 3 of an F sample, can say yes (the same
    // answer as the loop below, in a fifth of the reads)
    if (p.x - rx - tw / 2 >= 0 && p.x + rx - tw / 2 <= sz.x - tw && p.y - ry - th / 2 >= 0 &&
        p.y + ry - th / 2 <= sz.y - th) {
        for (int dy = th / 2 - th + 1; dy <= th / 2; dy++)
            for (int dx = tw / 2 - tw + 1; dx <= tw / 2; dx++)
                if (texelFetch(u_mres_lvl, p + ivec2(dx, dy), 0).x == 0u) return true;
        if (fsample)
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++)
                    if (texelFetch(u_mres_lvl, p + ivec2(dx, dy), 0).x == 0u) return true;
        return false;
    }
    for (int dy = -ry; dy <= ry; dy++)
        for (int dx = -rx; dx <= rx; dx++) {
            ivec2 t = p + ivec2(dx, dy);
            if (!selected0(t, sz)) continue;
            int x0 = win0(t.x, sz.x, tw), y0 = win0(t.y, sz.y, th);
            bool inside = x0 <= p.x && p.x < x0 + tw && y0 <= p.y && p.y < y0 + th;
            if (inside || (fsample && abs(dx) <= 1 && abs(dy) <= 1)) return true;
        }
    return false;
}

bool needed(int L, int I, int J) {
    if (!flat_at(L, I, J)) return false;
    int tw = u_filter != 0 ? u_tile_w : 1, th = u_filter != 0 ? u_tile_h : 1;
    ivec2 n = lsize(L);
    for (int dJ = -th - 1; dJ <= th + 1; dJ++)
        for (int dI = -tw - 1; dI <= tw + 1; dI++)
            if (selected(L, I + dI, J + dJ) && reads(I + dI, I, L, n.x, tw) &&
                reads(J + dJ, J, L, n.y, th))
                return true;
    return false;
}

void main() {
    ivec2 c = ivec2(gl_FragCoord.xy);
    bool need = u_mres_level == 0 ? needed0(c) : needed(u_mres_level, c.x, c.y - u_mres_y0);
#if ALVIS_VARIANT_LIST
    if (need && u_mres_level == 0) {
        uint k = atomicAdd(mres_list_count, 1u);
        mres_list[k] = uint(c.x) | uint(c.y) << 16;
        o_need = uvec4(k + 1u);
        return;
    }
#endif
    o_need = uvec4(need ? 1u : 0u);
}
