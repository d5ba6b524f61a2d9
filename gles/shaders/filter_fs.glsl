// Geometry-aware filter over the interleave tile window and composite (alvis_filter_weight,
// core/render_cpu.c): radiance = albedo / pi * E_filtered; emissive pixels show emission.
// Paper filter (ALVIS_VARIANT_RATIO 0): E_filtered = sum w S / sum w.
// Ratio estimator (ALVIS_VARIANT_RATIO 1, beyond the paper; Heitz, Hill, McGuire 2018): the filter
// estimates only the visible fraction, E_filtered = F * (sum w S) / (sum w U), with F the
// unshadowed sum over every VPL at this pixel (no marching, so cheap) and U each subset's
// unshadowed sum: the unshadowed part is then exact at every pixel (no filter blur of the
// lighting gradient, no tile pattern), and only the shadow is filtered.
// g_pos, g_col: the G-buffer (common.glsl)
uniform sampler2D u_e;
uniform sampler2D u_u;
uniform sampler2D u_f; // F at the even pixels (unshadowed_fs)
#if defined(ALVIS_VARIANT_LIST) && ALVIS_VARIANT_LIST
// The pixels whose F is evaluated, not interpolated (ratio_fallback_cs.glsl): x | y << 14 |
// the plain-channel mask << 28, and the filtered fractions (their bits). A compute pass over
// the list then runs the loop over every merged VPL with all its SIMD lanes busy, and this
// shader stays small (llvmpipe runs a big shader slowly even where it branches around its
// code).
layout(std430, binding = 5) buffer FallbackList { uint f_count; uint f_args[3]; uvec4 f_item[]; };
// the list's overflow: a draw-indirect command (count, instances, first, 0) the renderer
// zeroes the count of; a pixel that finds the list full sets it to 3, and the plain filter
// (ALVIS_VARIANT_LIST 0, F evaluated in the filter) draws the whole image again
layout(std430, binding = 6) buffer FallbackOverflow { uint f_over[4]; };
#endif

uniform int u_filter;
uniform vec2 u_f_interp; // F's interpolation test: least sample weight, most spread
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

#if !defined(ALVIS_VARIANT_RATIO) || ALVIS_VARIANT_RATIO != 0
// F at pixel p, as core/render_cpu.c alvis__ratio_f: interpolated from the even-pixel samples
// where that is safe (every sample the bilinear weights use exists, lies on p's surface with
// filter weight > u_f_interp.x, and they agree within u_f_interp.y: ALVIS_F_INTERP_MIN_WEIGHT
// and _MAX_SPREAD, or the _STRICT_ pair with ALVIS_FLAG_F_STRICT);
// false where F must be evaluated.
bool ratio_f(ivec2 p, vec3 xp, vec3 np, float depth, out vec3 F) {
    ivec2 sz = textureSize(g_pos, 0);
    vec3 acc = vec3(0.0);
    float ws = 0.0, lo = 1e30, hi = 0.0;
    F = vec3(0.0);
    for (int dj = 0; dj < 2; dj++)
        for (int di = 0; di < 2; di++) {
            ivec2 q = 2 * (p / 2) + 2 * ivec2(di, dj);
            float bx = 1.0 - float(abs(p.x - q.x)) * 0.5, by = 1.0 - float(abs(p.y - q.y)) * 0.5;
            if (bx <= 0.0 || by <= 0.0) continue;
            if (q.x >= sz.x || q.y >= sz.y) return false;
            vec4 fs = texelFetch(u_f, q / 2, 0);
            if (fs.w != 1.0) return false;
            float w = 1.0;
            if (q != p) {
                vec4 Pq, Nq;
                gb_read(q, Pq, Nq);
                w = filter_weight(xp, np, depth, Pq.xyz, Nq.xyz);
            }
            if (!(w > u_f_interp.x)) return false;
            w *= bx * by;
            acc += w * fs.rgb;
            ws += w;
            float y = fs.r + fs.g + fs.b;
            lo = min(lo, y);
            hi = max(hi, y);
        }
    if (!(ws > 0.0 && hi <= lo * u_f_interp.y)) return false;
    F = acc / ws;
    return true;
}

#endif

#if ALVIS_VARIANT_MRES
// Multiresolution gather (pass_multires.c; core/multires.c alvis_cpu__mres_irradiance): a pixel
// of level L >= 1 takes the sliding box (tile_w x tile_h texels, shifted inside the level) over
// the level's gathered texels, each weighed by its overlap and (but the pixel's own) the
// geometry weight; F bilinear between the four texel centres around it where that is safe,
// else as a level-0 pixel's (ratio_f, the fallback)
uniform highp usampler2D u_mres_lvl, u_mres_need; // each pixel's level; the atlas's gathered texels
uniform highp sampler2D u_mres_pos, u_mres_nrm, u_mres_e, u_mres_u, u_mres_f;
uniform int u_mres_levels, u_mres_debug;
uniform int u_mres_off[ALVIS_MULTIRES_LEVELS_MAX + 1];

// the level-L box sums (S, U, weights) of pixel px
void mres_sums(ivec2 px, int L, vec4 P, vec4 N, out vec3 acc, out vec3 uacc, out float ws) {
    ivec2 n = (textureSize(g_pos, 0) + (1 << L) - 1) >> L;
    bool filt = u_filter != 0 && u_tile_w * u_tile_h > 1;
    int tw = filt ? u_tile_w : 1, th = filt ? u_tile_h : 1;
    float ax, bx, ay, by;
    mres_box(px.x, L, n.x, tw, ax, bx);
    mres_box(px.y, L, n.y, th, ay, by);
    acc = vec3(0.0);
    uacc = vec3(0.0);
    ws = 0.0;
    for (int J = int(floor(ay + 0.5)); J <= int(ceil(by - 0.5)); J++)
        for (int I = int(floor(ax + 0.5)); I <= int(ceil(bx - 0.5)); I++) {
            float w = mres_overlap(I, ax, bx) * mres_overlap(J, ay, by);
            if (!(w > 0.0) || I < 0 || J < 0 || I >= n.x || J >= n.y) continue;
            ivec2 t = ivec2(I, J + u_mres_off[L]);
            if (texelFetch(u_mres_need, t, 0).x == 0u) continue;
            if (I != px.x >> L || J != px.y >> L) {
                vec4 Pt = texelFetch(u_mres_pos, t, 0);
                w *= filter_weight(P.xyz, N.xyz, N.w, Pt.xyz, texelFetch(u_mres_nrm, t, 0).xyz);
            }
            if (!(w > 0.0)) continue;
            acc += w * texelFetch(u_mres_e, t, 0).rgb;
            uacc += w * texelFetch(u_mres_u, t, 0).rgb;
            ws += w;
        }
}

// F bilinear between the level's four texel centres around px where each one with a weight
// is inside, gathered, on the pixel's surface and they agree (else false: ratio_f)
bool mres_f(ivec2 px, int L, vec4 P, vec4 N, out vec3 F) {
    ivec2 n = (textureSize(g_pos, 0) + (1 << L) - 1) >> L;
    float cx = (float(px.x) + 0.5) / float(1 << L) - 0.5;
    float cy = (float(px.y) + 0.5) / float(1 << L) - 0.5;
    int I0 = int(floor(cx)), J0 = int(floor(cy));
    vec3 acc = vec3(0.0);
    float fw = 0.0, lo = 1e30, hi = 0.0;
    F = vec3(0.0);
    for (int c = 0; c < 4; c++) {
        int ti = I0 + (c & 1), tj = J0 + (c >> 1);
        float wb = ((c & 1) != 0 ? cx - float(I0) : 1.0 - (cx - float(I0))) *
                   ((c >> 1) != 0 ? cy - float(J0) : 1.0 - (cy - float(J0)));
        if (!(wb > 0.0)) continue;
        if (ti < 0 || tj < 0 || ti >= n.x || tj >= n.y) return false;
        ivec2 t = ivec2(ti, tj + u_mres_off[L]);
        if (texelFetch(u_mres_need, t, 0).x == 0u) return false;
        float w = filter_weight(P.xyz, N.xyz, N.w, texelFetch(u_mres_pos, t, 0).xyz,
                                texelFetch(u_mres_nrm, t, 0).xyz);
        if (!(w > u_f_interp.x)) return false;
        w *= wb;
        vec3 f = texelFetch(u_mres_f, t, 0).rgb;
        acc += w * f;
        fw += w;
        float y = f.r + f.g + f.b;
        lo = min(lo, y);
        hi = max(hi, y);
    }
    if (!(fw > 0.0 && hi <= lo * u_f_interp.y)) return false;
    F = acc / fw;
    return true;
}
#endif

#if !defined(ALVIS_VARIANT_RATIO) || ALVIS_VARIANT_RATIO != 0
// The ratio estimator's irradiance from the window's shadowed and unshadowed sums acc / uacc
// (per channel; a channel no subset in the window lights keeps the plain average E): E = F *
// frac. F: f where have_f (the multires level's), else F at the even samples (ratio_f), else
// every merged VPL's (or, with the list, the pixel is listed for ratio_fallback_cs: false, and
// the filter writes 0 there, which the fallback pass overwrites).
bool ratio_resolve(ivec2 px, vec4 P, vec4 N, vec3 acc, vec3 uacc, bool have_f, vec3 f,
                   inout vec3 E) {
    vec3 frac = E, F = f;
    uint plain = 0u;
    for (int c = 0; c < 3; c++) {
        if (uacc[c] > 0.0) frac[c] = min(acc[c] / uacc[c], 1.0);
        else plain |= 1u << uint(c);
    }
    if (!have_f && !ratio_f(px, P.xyz, N.xyz, N.w, F)) {
#if defined(ALVIS_VARIANT_LIST) && ALVIS_VARIANT_LIST
        // the list holds f_item.length() entries (memplan.c: one a pixel with more than one
        // merged-VPL chunk, else a bound): a pixel past it takes back its count (so f_count
        // ends at most the length: the count never falls below it once it got there, each
        // index under it goes to one pixel) and asks for the redraw
        uint k = atomicAdd(f_count, 1u);
        if (k < uint(f_item.length()))
            f_item[k] = uvec4(uint(px.x) | uint(px.y) << 14 | plain << 28, floatBitsToUint(frac));
        else {
            atomicAdd(f_count, 0xFFFFFFFFu);
            f_over[0] = 3u;
        }
        return false;
#else
        F = unshadowed_all(P.xyz, N.xyz);
#endif
    }
    E = ratio_irradiance(frac, plain, F);
    return true;
}
#endif

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 P, N;
    gb_read(px, P, N);
    vec3 col = gb_col(px);
    if (P.w == 0.0) { o_col = vec4(0.0, 0.0, 0.0, 1.0); return; }
#if ALVIS_VARIANT_MRES
    int mres_lv = int(texelFetch(u_mres_lvl, px, 0).x);
    if (u_mres_debug != 0) {
        float g = P.w == 2.0 ? 0.0 : float(mres_lv + 1) / float(u_mres_levels + 1);
        o_col = vec4(g, g, g, 1.0);
        return;
    }
#endif
    if (P.w == 2.0) {
        o_col = vec4(finite_or_zero(col), 1.0);
        return;
    }
    vec3 E = texelFetch(u_e, px, 0).rgb;
#if ALVIS_VARIANT_MRES
    vec3 mres_F = vec3(0.0);
    if (mres_lv > 0) {
        vec3 acc, uacc;
        float wsum;
        mres_sums(px, mres_lv, P, N, acc, uacc, wsum);
        E = wsum > 0.0 ? acc / wsum : vec3(0.0);
#if !defined(ALVIS_VARIANT_RATIO) || ALVIS_VARIANT_RATIO != 0
        if (u_filter != 0 && u_tile_w * u_tile_h > 1) {
            bool fok = mres_f(px, mres_lv, P, N, mres_F);
            if (!ratio_resolve(px, P, N, acc, uacc, fok, mres_F, E)) {
                o_col = vec4(0.0, 0.0, 0.0, 1.0);
                return;
            }
        }
#endif
        o_col = vec4(finite_or_zero(col / 3.14159265358979 * E), 1.0);
        return;
    }
#endif
    if (u_filter != 0) {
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
                vec4 Pq, Nq;
                gb_read(q, Pq, Nq);
                if (Pq.w != 1.0) continue;
                float w = filter_weight(P.xyz, N.xyz, N.w, Pq.xyz, Nq.xyz);
                if (w > 0.0) {
                    acc += w * texelFetch(u_e, q, 0).rgb;
                    uacc += w * texelFetch(u_u, q, 0).rgb;
                    wsum += w;
                }
            }
        E = acc / wsum;
#if !defined(ALVIS_VARIANT_RATIO) || ALVIS_VARIANT_RATIO != 0
        if (!ratio_resolve(px, P, N, acc, uacc, false, vec3(0.0), E)) {
            o_col = vec4(0.0, 0.0, 0.0, 1.0);
            return;
        }
#endif
    }
    o_col = vec4(finite_or_zero(col / 3.14159265358979 * E), 1.0);
}
