// Shared GLSL: line-by-line ports of core's voxel routines (core/voxel.c), the gather formula
// (core/render_cpu.c, alvis_gather_vpl) and the filter weight. Same statements, same order, so
// the GPU and CPU paths agree (bit for bit for the voxelizer; to float rounding elsewhere).

// ---- voxel grid (core/alvis_voxel.h) ----
uniform vec3 u_vox_origin;
uniform float u_vox_inv_cell;
uniform ivec3 u_vox_res;
uniform int u_vox_thin; // alvis_voxel_grid.thin (the voxelizers)

uint vox_word_index(ivec3 v) {
    return uint(ALVIS_VOXEL_WORD_INDEX(v.x, v.y, v.z, u_vox_res.x, u_vox_res.y));
}

int ifloor_c(float u) {
    float f = floor(u);
    if (f < -1.0e6) return -1000000;
    if (f > 1.0e6) return 1000000;
    return int(f);
}

// alvis__support: the box's (sum) or its inner diamond's (thin: max) support along a.
float cell_support(vec3 h, vec3 a, bool thin) {
    float s0 = h[0] * abs(a[0]), s1 = h[1] * abs(a[1]), s2 = h[2] * abs(a[2]);
    if (thin) return max(s0, max(s1, s2));
    return s0 + s1 + s2;
}

// alvis_tri_cell_overlap (Akenine-Moller, 13 axes; thin: the inner diamond), in voxel units.
bool tri_box_overlap(vec3 center, vec3 half_, float slack, bool thin, vec3 v0, vec3 v1, vec3 v2) {
    vec3 h = half_ + vec3(slack);
    vec3 v[3];
    v[0] = v0 - center;
    v[1] = v1 - center;
    v[2] = v2 - center;
    for (int k = 0; k < 3; k++) {
        float lo = min(v[0][k], min(v[1][k], v[2][k]));
        float hi = max(v[0][k], max(v[1][k], v[2][k]));
        if (lo > h[k] || hi < -h[k]) return false;
    }
    vec3 e[3];
    e[0] = v[1] - v[0];
    e[1] = v[2] - v[1];
    e[2] = v[0] - v[2];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            vec3 ax = vec3(0.0);
            int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
            ax[j1] = -e[i][j2];
            ax[j2] = e[i][j1];
            float p0 = ax[0] * v[0][0] + ax[1] * v[0][1] + ax[2] * v[0][2];
            float p1 = ax[0] * v[1][0] + ax[1] * v[1][1] + ax[2] * v[1][2];
            float p2 = ax[0] * v[2][0] + ax[1] * v[2][1] + ax[2] * v[2][2];
            float lo = min(p0, min(p1, p2));
            float hi = max(p0, max(p1, p2));
            float r = cell_support(h, ax, thin);
            if (lo > r || hi < -r) return false;
        }
    vec3 nrm;
    nrm[0] = e[0][1] * e[1][2] - e[0][2] * e[1][1];
    nrm[1] = e[0][2] * e[1][0] - e[0][0] * e[1][2];
    nrm[2] = e[0][0] * e[1][1] - e[0][1] * e[1][0];
    if (thin) {
        float s = nrm[0] * v[0][0] + nrm[1] * v[0][1] + nrm[2] * v[0][2];
        float r = cell_support(h, nrm, thin);
        return !(s > r || s < -r);
    }
    vec3 vmin, vmax;
    for (int k = 0; k < 3; k++) {
        if (nrm[k] > 0.0) {
            vmin[k] = -h[k] - v[0][k];
            vmax[k] = h[k] - v[0][k];
        } else {
            vmin[k] = h[k] - v[0][k];
            vmax[k] = -h[k] - v[0][k];
        }
    }
    if (nrm[0] * vmin[0] + nrm[1] * vmin[1] + nrm[2] * vmin[2] > 0.0) return false;
    if (nrm[0] * vmax[0] + nrm[1] * vmax[1] + nrm[2] * vmax[2] < 0.0) return false;
    return true;
}


// Per-triangle setup of alvis__voxelize_one: returns false for zero area or no overlap with
// the grid; b0/b1 the clamped voxel box, n/d/nsum the plane.
bool vox_tri_setup(vec3 u0, vec3 u1, vec3 u2, out ivec3 b0, out ivec3 b1, out vec3 n,
                   out float d, out float nsum) {
    vec3 e0 = u1 - u0, e1 = u2 - u0;
    n[0] = e0[1] * e1[2] - e0[2] * e1[1];
    n[1] = e0[2] * e1[0] - e0[0] * e1[2];
    n[2] = e0[0] * e1[1] - e0[1] * e1[0];
    d = 0.0;
    nsum = 0.0;
    b0 = ivec3(0);
    b1 = ivec3(-1);
    if (n[0] == 0.0 && n[1] == 0.0 && n[2] == 0.0) return false;
    d = n[0] * u0[0] + n[1] * u0[1] + n[2] * u0[2];
    nsum = abs(n[0]) + abs(n[1]) + abs(n[2]);
    for (int k = 0; k < 3; k++) {
        float lo = min(u0[k], min(u1[k], u2[k]));
        float hi = max(u0[k], max(u1[k], u2[k]));
        b0[k] = ifloor_c(lo - ALVIS_VOXEL_SLACK);
        b1[k] = ifloor_c(hi + ALVIS_VOXEL_SLACK);
        if (b1[k] < 0 || b0[k] >= u_vox_res[k]) return false;
        b0[k] = clamp(b0[k], 0, u_vox_res[k] - 1);
        b1[k] = clamp(b1[k], 0, u_vox_res[k] - 1);
    }
    return true;
}

// The z range of column (x, y) to test (alvis__voxelize_one).
ivec2 vox_column_range(int x, int y, ivec3 b0, ivec3 b1, vec3 n, float d, float nsum) {
    int z0 = b0[2], z1 = b1[2];
    if (abs(n[2]) > 1e-3 * nsum) {
        float X0 = float(x), X1 = float(x + 1), Y0 = float(y), Y1 = float(y + 1);
        float za = (d - n[0] * X0 - n[1] * Y0) / n[2];
        float zb = (d - n[0] * X1 - n[1] * Y0) / n[2];
        float zc = (d - n[0] * X0 - n[1] * Y1) / n[2];
        float zd = (d - n[0] * X1 - n[1] * Y1) / n[2];
        float zlo = min(min(za, zb), min(zc, zd)) - 0.01;
        float zhi = max(max(za, zb), max(zc, zd)) + 0.01;
        int c0 = ifloor_c(zlo), c1 = ifloor_c(zhi);
        if (c0 > z0) z0 = c0;
        if (c1 < z1) z1 = c1;
    }
    return ivec2(z0, z1);
}

// Lambert's polygon formula for a rectangle clipped to the receiver's upper half-space
// (alvis_polygon_cosine_integral, in float).
float rect_cosine_integral(vec3 p[4], vec3 x, vec3 n) {
    vec3 c[8];
    int m = 0;
    for (int i = 0; i < 4; i++) {
        vec3 a = p[i], b = p[(i + 1) % 4];
        float da = dot(a - x, n), db = dot(b - x, n);
        if (da >= 0.0) c[m++] = a;
        if ((da >= 0.0) != (db >= 0.0)) c[m++] = mix(a, b, da / (da - db));
    }
    if (m < 3) return 0.0;
    float sum = 0.0;
    for (int i = 0; i < m; i++) {
        vec3 u = c[i] - x, v = c[(i + 1) % m] - x;
        float lu = length(u), lv = length(v);
        if (!(lu > 0.0) || !(lv > 0.0)) continue;
        vec3 cr = cross(u, v);
        float lc = length(cr);
        if (!(lc > 0.0)) continue;
        float th = atan(lc, dot(u, v));
        sum += th * dot(cr, n) / lc;
    }
    return 0.5 * abs(sum);
}

#ifdef ALVIS_VOXEL_READ
layout(std430, binding = 2) readonly buffer Voxels { uint vox_words[]; };

#define MARCH_BIG 1.0e30

// alvis__march: 1 if a set voxel lies on [a, b]; use_box limits it to the voxel box [lo, hi].
bool vox_march(vec3 a, vec3 b, bool use_box, ivec3 lo, ivec3 hi, inout uint steps) {
    vec3 A, D, tmax;
    float t0 = 0.0, t1 = 1.0;
    ivec3 v, stp;
    int n = 0;
    for (int k = 0; k < 3; k++) {
        float B = (b[k] - u_vox_origin[k]) * u_vox_inv_cell;
        A[k] = (a[k] - u_vox_origin[k]) * u_vox_inv_cell;
        D[k] = B - A[k];
    }
    for (int k = 0; k < 3; k++) {
        float r = float(u_vox_res[k]);
        if (D[k] == 0.0) {
            if (A[k] < 0.0 || A[k] >= r) return false;
        } else {
            float ta = (0.0 - A[k]) / D[k];
            float tb = (r - A[k]) / D[k];
            t0 = max(t0, min(ta, tb));
            t1 = min(t1, max(ta, tb));
        }
    }
    if (t0 > t1) return false;
    for (int k = 0; k < 3; k++) {
        float p = A[k] + D[k] * t0;
        v[k] = clamp(ifloor_c(p), 0, u_vox_res[k] - 1);
        if (D[k] > 0.0) {
            stp[k] = 1;
            tmax[k] = (float(v[k] + 1) - A[k]) / D[k];
        } else if (D[k] < 0.0) {
            stp[k] = -1;
            tmax[k] = (float(v[k]) - A[k]) / D[k];
        } else {
            stp[k] = 0;
            tmax[k] = MARCH_BIG;
        }
    }
    int nmax = u_vox_res.x + u_vox_res.y + u_vox_res.z + 3;
    while (n < nmax) {
        if (any(lessThan(v, ivec3(0))) || any(greaterThanEqual(v, u_vox_res))) break;
        if (use_box && (any(lessThan(v, lo)) || any(greaterThan(v, hi)))) break;
        n++;
        if (((vox_words[vox_word_index(v)] >> uint(ALVIS_VOXEL_BIT_INDEX(v.z))) & 1u) != 0u) {
            steps += uint(n);
            return true;
        }
        int m = 0;
        if (tmax[1] < tmax[m]) m = 1;
        if (tmax[2] < tmax[m]) m = 2;
        // half-open voxels (as core): a -step exactly at the end leaves the segment
        if (tmax[m] > t1 || (tmax[m] == t1 && stp[m] < 0)) break;
        v[m] += stp[m];
        tmax[m] = (float(stp[m] > 0 ? v[m] + 1 : v[m]) - A[m]) / D[m];
    }
    steps += uint(n);
    return false;
}

// ---- occupancy levels (core/alvis_voxel.h "occupancy hierarchy", gles/pass_voxel_levels.c)
// Level L (1..u_hier_levels): one bit per 2^L-cube of fine voxels, the fine word layout with
// res u_hier_res[L], from word u_hier_off[L] of lvl_words; level 0 is a copy of the fine grid
// at offset 0. u_hier_levels 0: the fine march. The levels' buffer is bound at the fine grid's
// binding 2 (ALVIS_GLES_VOXEL_LEVELS_BINDING): its level 0 is the fine grid word for word, so
// vox_words reads the same there, and the gather keeps its six bindings (0..5; binding 5 is
// the incremental re-march's counter, which a binding of its own for the levels overlapped).
#define lvl_words vox_words
uniform int u_hier_levels;
uniform ivec3 u_hier_res[8]; // ALVIS_VOXEL_HIER_LEVELS_MAX + 1 <= 8 (checked in the pass)
uniform int u_hier_off[8];

// the fine DDA's next-boundary parameter of axis k in voxel c
float tnext_h(vec3 A, vec3 D, ivec3 stp, int k, int c) {
    return (float(stp[k] > 0 ? c + 1 : c) - A[k]) / D[k];
}

// axis k's crossing out of voxel c comes before the event (T, m) in the fine DDA
bool before_h(vec3 A, vec3 D, ivec3 stp, int k, int c, float T, int m) {
    float tk = tnext_h(A, D, stp, k, c);
    return tk < T || (tk == T && k < m);
}

// alvis__hmarch (core/voxel_hier.c), statement by statement: vox_march's answer, jumping over
// empty blocks to the state the fine DDA reaches at its first voxel outside them. At most
// 2 * (res sum + 3) loop iterations (gather_passes sizes the passes by it).
bool vox_march_hier(vec3 a, vec3 b, bool use_box, ivec3 lo, ivec3 hi, inout uint steps) {
    vec3 A, D;
    float t0 = 0.0, t1 = 1.0;
    ivec3 v, stp;
    int n = 0;
    for (int k = 0; k < 3; k++) {
        float B = (b[k] - u_vox_origin[k]) * u_vox_inv_cell;
        A[k] = (a[k] - u_vox_origin[k]) * u_vox_inv_cell;
        D[k] = B - A[k];
    }
    for (int k = 0; k < 3; k++) {
        float r = float(u_vox_res[k]);
        if (D[k] == 0.0) {
            if (A[k] < 0.0 || A[k] >= r) return false;
        } else {
            float ta = (0.0 - A[k]) / D[k];
            float tb = (r - A[k]) / D[k];
            t0 = max(t0, min(ta, tb));
            t1 = min(t1, max(ta, tb));
        }
    }
    if (t0 > t1) return false;
    for (int k = 0; k < 3; k++) {
        float p = A[k] + D[k] * t0;
        v[k] = clamp(ifloor_c(p), 0, u_vox_res[k] - 1);
        stp[k] = D[k] > 0.0 ? 1 : (D[k] < 0.0 ? -1 : 0);
    }
    int top = u_hier_levels, lvl = min(1, u_hier_levels);
    int nmax = 2 * (u_vox_res.x + u_vox_res.y + u_vox_res.z + 3);
    // one path for all lanes: every iteration advances out of the current block, level 0
    // being the voxel itself (then exactly the fine DDA's step)
    while (n < nmax) {
        if (any(lessThan(v, ivec3(0))) || any(greaterThanEqual(v, u_vox_res))) break;
        if (use_box && (any(lessThan(v, lo)) || any(greaterThan(v, hi)))) break;
        n++;
        // one read for every level: level 0 is a copy of the fine grid in the same buffer
        ivec3 bc = v >> lvl, r = u_hier_res[lvl];
        uint w = lvl_words[u_hier_off[lvl] + ALVIS_VOXEL_WORD_INDEX(bc.x, bc.y, bc.z, r.x, r.y)];
        if (((w >> uint(bc.z & 31)) & 1u) != 0u) {
            if (lvl == 0) {
                steps += uint(n);
                return true;
            }
            lvl--; // occupied: look closer
            continue;
        }
        int size = 1 << lvl;
        ivec3 bl = bc << lvl;
        vec3 te;
        for (int k = 0; k < 3; k++)
            te[k] = stp[k] != 0 ? tnext_h(A, D, stp, k, stp[k] > 0 ? bl[k] + size - 1 : bl[k])
                                : MARCH_BIG;
        int m = 0;
        if (te[1] < te[m]) m = 1;
        if (te[2] < te[m]) m = 2;
        float T = te[m];
        if (T > t1 || (T == t1 && lvl == 0 && stp[m] < 0)) break;
        if (T == t1 && lvl > 0) { // a block exit exactly at the end: decide it finer
            lvl--;
            continue;
        }
        ivec3 nv = v;
        bool ok = true;
        for (int k = 0; k < 3; k++) {
            if (k == m) {
                nv[k] = stp[k] > 0 ? bl[k] + size : bl[k] - 1;
            } else if (stp[k] != 0) {
                int cmin = stp[k] > 0 ? v[k] : bl[k];
                int cmax = stp[k] > 0 ? bl[k] + size - 1 : v[k];
                int c = clamp(ifloor_c(A[k] + D[k] * T), cmin, cmax);
                if (before_h(A, D, stp, k, c, T, m) ||
                    (c != v[k] && !before_h(A, D, stp, k, c - stp[k], T, m)))
                    ok = false;
                nv[k] = c;
            }
        }
        if (!ok) { // the estimate is off (rare): a smaller block
            lvl--;
            continue;
        }
        if (lvl == 0) {
            if ((v[m] >> 1) != (nv[m] >> 1) && top > 0) lvl = 1; // a new 2^3 block
        } else if (lvl < top) {
            lvl++;
        }
        v = nv;
    }
    steps += uint(n);
    return false;
}
#endif

// Never NaN or Inf on screen (as core): a non-finite channel becomes 0 (filter_fs,
// ratio_fallback_cs).
vec3 finite_or_zero(vec3 v) {
    bvec3 bad = bvec3(isnan(v.r) || isinf(v.r), isnan(v.g) || isinf(v.g), isnan(v.b) || isinf(v.b));
    return mix(v, vec3(0.0), bad);
}

// The ratio estimator's irradiance from the filtered fractions: E = F * frac per channel,
// except the channels in `plain` (no subset in the window lit them), which hold E itself.
vec3 ratio_irradiance(vec3 frac, uint plain, vec3 F) {
    vec3 E = frac;
    for (int c = 0; c < 3; c++)
        if ((plain & (1u << uint(c))) == 0u) E[c] = F[c] * frac[c];
    return E;
}

// ---- the G-buffer (gbuffer_fs.glsl writes it, pass_targets.c makes it): two integer targets,
// which every GLES 3.x renders (no float-target extension needed) ----
//   g_pos RGBA32UI: xyz the world position's float bits, w the unit normal facing the viewer
//                   (octahedral, two snorm16)
//   g_col RG32UI:   x the colour's r, g and y's low half its b: the albedo of a lit surface in
//                   unorm16s, the emitted radiance of an emissive one in halves; y's high half
//                   the distance to the camera as a half, negative on an emissive surface; 0
//                   (the clear value) on background
uniform highp usampler2D g_pos;
uniform highp usampler2D g_col;

// v as a half (low 16 bits), rounded to the nearest: packHalf2x16 may truncate (llvmpipe
// does), which biases every stored value low by half a unit in the last place on average
uint half_nearest(float v) {
    uint h = packHalf2x16(vec2(v, 0.0)) & 0xFFFFu;
    float a = unpackHalf2x16(h).x, b = unpackHalf2x16(h + 1u).x;
    return abs(b - v) < abs(v - a) ? h + 1u : h;
}

uint gb_pack_normal(vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    vec2 e = n.xy;
    if (n.z < 0.0) e = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return packSnorm2x16(e);
}

vec3 gb_unpack_normal(uint u) {
    vec2 e = unpackSnorm2x16(u);
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    float t = max(-n.z, 0.0);
    n.x += n.x >= 0.0 ? -t : t;
    n.y += n.y >= 0.0 ? -t : t;
    return normalize(n);
}

// P: position, w the kind (0 background, 1 lit surface, 2 emissive); N: normal, w distance
void gb_read(ivec2 p, out vec4 P, out vec4 N) {
    uvec4 a = texelFetch(g_pos, p, 0);
    float d = unpackHalf2x16(texelFetch(g_col, p, 0).y).y;
    P = vec4(uintBitsToFloat(a.xyz), d > 0.0 ? 1.0 : d < 0.0 ? 2.0 : 0.0);
    N = vec4(gb_unpack_normal(a.w), abs(d));
}

vec3 gb_col(ivec2 p) {
    uvec2 c = texelFetch(g_col, p, 0).xy;
    if ((c.y & 0x80000000u) != 0u) return vec3(unpackHalf2x16(c.x), unpackHalf2x16(c.y).x);
    return vec3(unpackUnorm2x16(c.x), unpackUnorm2x16(c.y & 0xFFFFu).x);
}

// A 32-bit hash of a G-buffer target-0 texel (murmur3's mix): the incremental re-march keeps
// it per pixel for the target its visibility cache was written for (gprev_fs.glsl) instead of
// a copy of the texel (4 bytes, not 16)
uint gpos_hash(uvec4 a) {
    uint h = 0x2545F491u;
    for (int i = 0; i < 4; i++) {
        uint k = a[i] * 0xCC9E2D51u;
        k = (k << 15) | (k >> 17);
        h ^= k * 0x1B873593u;
        h = ((h << 13) | (h >> 19)) * 5u + 0xE6546B64u;
    }
    h ^= h >> 16;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13;
    h *= 0xC2B2AE35u;
    return h ^ (h >> 16);
}

#if ALVIS_VARIANT_MRES
// The multiresolution gather's sliding box of a level-L pixel along one axis (core/multires.c,
// its sliding box): pixel c of n level texels, a box tw texels wide about the pixel's centre
// in level units, shifted inside [-0.5, n - 0.5]; and texel K's overlap with [a, b]. Shared by
// filter_fs.glsl (the composite) and multires_need_fs.glsl (which texels it reads).
void mres_box(int c, int L, int n, int tw, out float a, out float b) {
    float cx = (float(c) + 0.5) / float(1 << L) - 0.5;
    a = cx - 0.5 * float(tw);
    b = cx + 0.5 * float(tw);
    if (b > float(n) - 0.5) {
        a -= b - (float(n) - 0.5);
        b = float(n) - 0.5;
    }
    if (a < -0.5) {
        b += -0.5 - a;
        a = -0.5;
    }
}

float mres_overlap(int K, float a, float b) {
    float lo = max(float(K) - 0.5, a), hi = min(float(K) + 0.5, b);
    return hi > lo ? hi - lo : 0.0;
}
#endif
