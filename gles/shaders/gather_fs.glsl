// Interleaved gather: each pixel sums its VPL subset's contributions (alvis_gather_vpl) with
// voxel visibility (coarse classes first, fine march where needed). Outputs, each scaled to
// the whole light: 0 = shadowed sum S, 1 = the same subset unshadowed U (for the filter's
// ratio estimator). Mirrors core/render_cpu.c.
layout(std430, binding = 1) readonly buffer Ranges { ivec4 ranges[]; }; // first, count, scale bits
layout(std430, binding = 3) readonly buffer Classes { uint classes[]; };
// g_pos, g_col: the G-buffer (common.glsl)
uniform int u_tile_w, u_tile_h, u_subsets;
uniform int u_subset_of[ALVIS_TILE_MAX * ALVIS_TILE_MAX];
uniform int u_offset_of[ALVIS_TILE_MAX * ALVIS_TILE_MAX];
// Program variants fix these at compile time (ALVIS_VARIANT_VIS, ALVIS_VARIANT_CACHE): llvmpipe
// runs a big shader much slower even where uniform branches skip its code, so each frame runs
// only the code its features need.
#ifdef ALVIS_VARIANT_VIS
#define u_visibility ALVIS_VARIANT_VIS
#else
uniform int u_visibility; // 0 none, 1 voxel march
#endif
uniform int u_coarse;     // 1: use the coarse classes
uniform float u_eps;
uniform ivec3 u_coarse_res;
uniform int u_coarse_factor;
uniform int u_cluster_count;      // all lights
uniform int u_clusters_per_light; // kx * ky
layout(location = 0) out vec4 o_e;
layout(location = 1) out vec4 o_u;
// Visibility cache (static geometry and camera, fixed VPL positions): bit b of the 128 is the
// visibility of VPL b of this pixel's subset over all lights (light l's VPL j is b = the VPLs
// of the lights before l in this subset + j; the lights deal into one set of subsets, so a
// subset holds about budget / subsets VPLs however many lights there are). u_cache 1 = march and write the
// bits, 2 = read them instead of marching (visibility does not depend on the video).
layout(location = 2) out uvec4 o_vis;
#ifdef ALVIS_VARIANT_CACHE
#define u_cache ALVIS_VARIANT_CACHE
#else
uniform int u_cache;
#endif
// VPLs [u_chunk_begin, u_chunk_begin + u_chunk_len) of each subset: the gather is split into
// passes (added by blending) so no invocation runs more loop iterations than llvmpipe allows
uniform int u_chunk_begin, u_chunk_len;
// with the cache also the geometric factor k of each subset VPL (floats per pixel, over all
// lights: u_kper, indexed as the bits): written with the bits, then read instead of computing
// geometry
layout(std430, binding = 4) buffer GeomCache { float kcache[]; };
uniform int u_kper, u_width;
// the VPL powers alone, as uniforms (cheaper reads than the records' storage buffer)
layout(std140) uniform VplPower { vec4 vpow[ALVIS_GLES_COMPACT_VEC4]; };
uniform highp usampler2D u_vis;
// Progressive refinement (u_cache 3): VPL j of subset k belongs to step (j + k) % u_refine_steps
// (subsets are dealt along the light's Morton order, so a tile's pixels together sample the
// whole light at every step, not the same few patches). Step u_refine_done is marched now
// and its factors and bits added to the cache (steps before it come from u_vis and the
// factor cache); later steps are left out of S and U (ALVIS_VARIANT_RATIO 1, for the ratio
// filter) or of S, whose marched part is scaled to the whole subset (ALVIS_VARIANT_RATIO 0).
uniform int u_refine_steps, u_refine_done;
// Incremental re-march (u_cache 4: only meshes moved since the cache was written, camera and
// VPL positions held): the boxes they swept (world: the cells their voxels can occupy then
// or now), the G-buffer the cache was written for, and the counters (pairs marched again,
// contributing pairs of gathered pixels).
#if defined(ALVIS_VARIANT_CACHE) && ALVIS_VARIANT_CACHE == 4
uniform int u_box_count;
uniform vec3 u_box_lo[ALVIS_GLES_SWEPT_MAX], u_box_hi[ALVIS_GLES_SWEPT_MAX];
uniform highp usampler2D u_prev_g; // gpos_hash of g_pos (common.glsl) then (gprev_fs.glsl)
layout(std430, binding = 5) buffer IncrCount { uint incr_count[]; };
#endif


// bit b of the pixel's cache bits (b >= 128: none)
bool bit_get(uvec4 bits, int b) { return b < 128 && (bits[b >> 5] & (1u << uint(b & 31))) != 0u; }
void bit_set(inout uvec4 bits, int b) { if (b < 128) bits[b >> 5] |= 1u << uint(b & 31); }
void bit_clear(inout uvec4 bits, int b) { if (b < 128) bits[b >> 5] &= ~(1u << uint(b & 31)); }

// The geometric factor of VPL i (light l) at this pixel, for frames that reuse the bits: kept
// per pixel (ALVIS_GLES_KCACHE 1, ALVIS_FLAG_KEEP_FACTORS: 4 bytes a subset VPL) or computed
// again from the VPL record by the same gather_k the frame that wrote the bits ran (0, the
// default: no per-pixel factor storage)
float k_load(int kbase, int l, int i, vec3 x, vec3 n) {
#if ALVIS_GLES_KCACHE
    return kcache[kbase + i];
#else
    float kf;
    gather_k(l, x, n, vpl[i * VPL_VEC4].xyz, vpl[i * VPL_VEC4 + 2].w, vpl[i * VPL_VEC4 + 3], u_near_k, kf);
    return kf;
#endif
}

#if defined(ALVIS_VARIANT_CACHE) && ALVIS_VARIANT_CACHE == 2 && !ALVIS_GLES_KCACHE
// The cached frame's factors without the cache, in two parts: gather_k's point-VPL term in the
// VPL loop (*near: the pair needs the near-field integral instead), and the integral after it
// for those pairs alone (k_near), in a loop only their lanes enter. With the integral's code in
// the VPL loop llvmpipe's gather ran 6x slower than reading kept factors, even where no pair
// needed it; split it runs within noise of them (doc/design-notes.md, GPU memory).
float k_far(int l, int i, vec3 x, vec3 n, out bool near) {
    vec3 y = vpl[i * VPL_VEC4].xyz;
    vec3 d = y - x;
    float r2 = dot(d, d);
    float h = dot(u_l_normal(l), x - y);
    h = u_l_two(l) ? abs(h) : h;
    float r = sqrt(r2);
    float cos_x = dot(n, d) / r;
    bool lit = r2 > 1e-12 && h > 0.0 && cos_x > 0.0;
    near = lit && u_near != 0 && !(r2 >= u_near_k * u_near_k * vpl[i * VPL_VEC4 + 2].w);
    return lit && !near ? cos_x * (h / r) / r2 : 0.0;
}
float k_near(int l, int i, vec3 x, vec3 n) {
    float kf;
    gather_k(l, x, n, vpl[i * VPL_VEC4].xyz, vpl[i * VPL_VEC4 + 2].w, vpl[i * VPL_VEC4 + 3], u_near_k, kf);
    return kf;
}
#endif
void k_store(int kbase, int i, float kf) {
#if ALVIS_GLES_KCACHE
    kcache[kbase + i] = kf;
#endif
}

uint class_of(ivec3 cell, int cluster) {
    int ci = (cell.z * u_coarse_res.y + cell.y) * u_coarse_res.x + cell.x;
    uint pair = uint(ci) * uint(u_cluster_count) + uint(cluster);
    return (classes[pair >> 4] >> ((pair & 15u) * 2u)) & 3u;
}

// The march: over the occupancy levels (vox_march_hier; u_hier_levels 0 makes it the fine
// DDA), or, in the ALVIS_VARIANT_FINE programs, vox_march itself (the fine-march reference).
bool march(vec3 a, vec3 b, bool use_box, ivec3 lo, ivec3 hi, inout uint steps) {
#ifdef ALVIS_VARIANT_FINE
    return vox_march(a, b, use_box, lo, hi, steps);
#else
    return vox_march_hier(a, b, use_box, lo, hi, steps);
#endif
}

// alvis_voxel_visible_classified
bool visible(vec3 a, vec3 b, int cluster, inout uint steps) {
    ivec3 v = ivec3(floor((a - u_vox_origin) * u_vox_inv_cell));
    bool inside = all(greaterThanEqual(v, ivec3(0))) && all(lessThan(v, u_vox_res));
    if (u_coarse != 0 && inside && cluster >= 0) {
        ivec3 c = v / u_coarse_factor;
        if (class_of(c, cluster) == 1u) { // ALVIS_VIS_UNOCCLUDED
            ivec3 lo = (c - 1) * u_coarse_factor;
            ivec3 hi = (c + 2) * u_coarse_factor - 1;
            return !march(a, b, true, lo, hi, steps);
        }
    }
    return !march(a, b, false, ivec3(0), ivec3(0), steps);
}

// The visibility of VPL (y, normal ln, rectangle q3, cluster number clf) from receiver (x, n):
// the endpoint moved to the pixel's stratified point of the rectangle (off.x < 0: the VPL
// itself), both ends pushed off their surfaces by u_eps, then visible().
bool vpl_visible(int l, vec3 x, vec3 n, vec3 y, vec3 ln, vec4 q3, float clf, vec2 off,
                 inout uint steps) {
    vec3 yv = y;
    if (off.x >= 0.0)
        yv = u_l_origin(l) + (q3.x + off.x * (q3.z - q3.x)) * u_l_es(l) +
             (q3.y + off.y * (q3.w - q3.y)) * u_l_et(l);
    vec3 ny = dot(ln, x - y) >= 0.0 ? ln : -ln;
    vec3 a = x + n * u_eps;
    vec3 b = yv + ny * u_eps;
    int cl = int(clf);
    int cluster = cl >= 0 ? l * u_clusters_per_light + cl : -1;
    return visible(a, b, cluster, steps);
}

#if defined(ALVIS_VARIANT_CACHE) && ALVIS_VARIANT_CACHE == 4
// Does segment [a, b] meet a swept box? (slabs; the boxes' growth dwarfs the rounding here)
bool segment_swept(vec3 a, vec3 b) {
    vec3 d = b - a;
    for (int i = 0; i < u_box_count; i++) {
        float t0 = 0.0, t1 = 1.0;
        for (int k = 0; k < 3; k++) {
            if (d[k] == 0.0) {
                if (a[k] < u_box_lo[i][k] || a[k] > u_box_hi[i][k]) t0 = 2.0;
            } else {
                float ta = (u_box_lo[i][k] - a[k]) / d[k], tb = (u_box_hi[i][k] - a[k]) / d[k];
                t0 = max(t0, min(ta, tb));
                t1 = min(t1, max(ta, tb));
            }
        }
        if (t0 <= t1) return true;
    }
    return false;
}

// Can a segment from a to light l (to any point of its rectangle pushed off by u_eps) meet a
// swept box? Every such segment lies in the union over t in [0, 1] of a + t (L - a), L the
// rectangle's box grown by u_eps: per axis two linear conditions on t, per box.
bool light_swept(int l, vec3 a) {
    vec3 c0 = u_l_origin(l), c1 = c0 + u_l_es(l), c2 = c0 + u_l_et(l), c3 = c1 + u_l_et(l);
    vec3 llo = min(min(c0, c1), min(c2, c3)) - vec3(u_eps), lhi = max(max(c0, c1), max(c2, c3)) + vec3(u_eps);
    vec3 dlo = llo - a, dhi = lhi - a;
    for (int i = 0; i < u_box_count; i++) {
        float t0 = 0.0, t1 = 1.0;
        for (int k = 0; k < 3; k++) {
            // a + t dlo <= hi and a + t dhi >= lo
            float u = u_box_hi[i][k] - a[k], v = u_box_lo[i][k] - a[k];
            if (dlo[k] > 0.0) t1 = min(t1, u / dlo[k]);
            else if (dlo[k] < 0.0) t0 = max(t0, u / dlo[k]);
            else if (u < 0.0) t0 = 2.0;
            if (dhi[k] > 0.0) t0 = max(t0, v / dhi[k]);
            else if (dhi[k] < 0.0) t1 = min(t1, v / dhi[k]);
            else if (v > 0.0) t0 = 2.0;
        }
        if (t0 <= t1) return true;
    }
    return false;
}

// The segment vpl_visible marches, for the swept-box test only (the march itself goes
// through vpl_visible, so its answer is the full path's bit for bit).
bool vpl_swept(int l, vec3 x, vec3 n, vec3 y, vec3 ln, vec4 q3, vec2 off) {
    vec3 yv = y;
    if (off.x >= 0.0)
        yv = u_l_origin(l) + (q3.x + off.x * (q3.z - q3.x)) * u_l_es(l) +
             (q3.y + off.y * (q3.w - q3.y)) * u_l_et(l);
    vec3 ny = dot(ln, x - y) >= 0.0 ? ln : -ln;
    return segment_swept(x + n * u_eps, yv + ny * u_eps);
}
#endif

#if ALVIS_VARIANT_MRES
// Multiresolution gather (pass_multires.c; built only with desc.multires > 0): u_mres_need says
// which pixels (u_mres_level 0) or level-L texels of the atlas (rows from u_mres_y0) the
// composite reads; a texel is gathered at its representative point with the subset of its own
// tile position (I, J) (core/multires.c)
// (u_mres_level -1: the level-0 pixels the need pass listed, u_mres_cw a row, into a compact
// target, so every SIMD lane gathers; pass_multires.c scatters them to the pixels)
uniform int u_mres_level, u_mres_y0, u_mres_cw;
uniform highp sampler2D u_mres_pos, u_mres_nrm;
uniform highp usampler2D u_mres_need;
layout(std430, binding = 6) readonly buffer MresList { uint mres_list_count; uint mres_list[]; };
#endif
void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 P, N;
#if ALVIS_VARIANT_MRES
    bool mres_skip;
    if (u_mres_level < 0) {
        int k = px.y * u_mres_cw + px.x;
        mres_skip = uint(k) >= mres_list_count;
        if (!mres_skip) px = ivec2(int(mres_list[k] & 0xFFFFu), int(mres_list[k] >> 16));
    } else {
        mres_skip = texelFetch(u_mres_need, px, 0).x == 0u;
    }
    if (mres_skip) {
        P = vec4(0.0);
        N = vec4(0.0);
    } else if (u_mres_level > 0) {
        P = vec4(texelFetch(u_mres_pos, px, 0).xyz, 1.0);
        N = texelFetch(u_mres_nrm, px, 0);
        px.y -= u_mres_y0;
    } else {
        gb_read(px, P, N);
    }
#else
    gb_read(px, P, N);
#endif
    if (P.w != 1.0) { // background or emissive: no gather
        o_e = vec4(0.0);
        o_u = vec4(0.0);
        o_vis = uvec4(0u);
        return;
    }
    vec3 x = P.xyz;
    vec3 n = N.xyz;
    int k = (px.y % u_tile_h) * u_tile_w + (px.x % u_tile_w);
    int subset = u_subset_of[k];
    int o = u_offset_of[k];
    vec2 off = u_subsets > 1 ? vec2((float(o % u_tile_w) + 0.5) / float(u_tile_w),
                                    (float(o / u_tile_w) + 0.5) / float(u_tile_h))
                             : vec2(-1.0);
    vec3 E = vec3(0.0), EU = vec3(0.0);
    uint steps = 0u;
    bool read_bits = u_cache == 2 || u_cache == 4 || (u_cache == 3 && u_refine_done > 0);
    uvec4 bits_in = read_bits ? texelFetch(u_vis, px, 0) : uvec4(0u);
    uvec4 bits_out = u_cache == 3 ? bits_in : uvec4(0u);
#if defined(ALVIS_VARIANT_CACHE) && ALVIS_VARIANT_CACHE == 4
    // a pixel the moved meshes covered then or now shows another surface: all its pairs are
    // marched (as u_cache 1)
    // (a hash of the packed values: the position's float bits and the octahedral normal)
    bool fresh = gpos_hash(texelFetch(g_pos, px, 0)) != texelFetch(u_prev_g, px, 0).x;
    uint marched = 0u, pairs = 0u;
    bits_out = fresh ? uvec4(0u) : bits_in;
#endif
    int jb = 0; // this subset's VPLs of the lights before l (the bits' and factors' index)
    for (int l = 0; l < u_light_count; l++) {
        ivec4 rg = ranges[l * u_subsets + subset];
        float scale = intBitsToFloat(rg.z);
        vec3 sum = vec3(0.0), usum = vec3(0.0);
        // a pass takes VPLs [u_chunk_begin, + u_chunk_len) of the subset over all lights
        int i_begin = rg.x + clamp(u_chunk_begin - jb, 0, rg.y);
        int i_end = rg.x + clamp(u_chunk_begin + u_chunk_len - jb, 0, rg.y);
        int kbase = (px.y * u_width + px.x) * u_kper + jb - rg.x;
        uint nearmask = 0u; // (cached frames without kept factors: pairs i_begin + bit, k_near)
#if defined(ALVIS_VARIANT_CACHE) && ALVIS_VARIANT_CACHE == 3
        // 1. this step's VPLs, j = j0, j0 + K, ... ((j + subset) % K == done): factor into the
        //    cache, march into the bits. A loop over these alone keeps every SIMD lane marching
        //    in every iteration (a per-VPL test in a loop over all would march whenever any
        //    lane does).
        // (no negative operand: % of negatives is undefined in GLSL ES)
        int K = u_refine_steps, j0 = (u_refine_done + K - subset % K) % K;
        for (int j = j0; j < rg.y; j += K) {
            int i = rg.x + j;
            vec4 q0 = vpl[i * VPL_VEC4], q1 = vpl[i * VPL_VEC4 + 1], q2 = vpl[i * VPL_VEC4 + 2];
            vec4 q3 = vpl[i * VPL_VEC4 + 3];
            vec3 y = q0.xyz, ln = q1.xyz;
            float kf;
            bool contributes = gather_k(l, x, n, y, q2.w, q3, u_near_k, kf);
            k_store(kbase, i, kf);
            if (!contributes) continue;
            if (jb + j < 128 && vpl_visible(l, x, n, y, ln, q3, vpl[i * VPL_VEC4 + 4].x, off, steps))
                bit_set(bits_out, jb + j);
        }
        // 2. the steps so far, summed in VPL order from the cache as a cached frame sums them
        //    (so the last step's frame is the full-quality one bit for bit)
#if ALVIS_VARIANT_RATIO
        // the ratio filter divides the window's S by its U: both over the marched steps
        for (int i = rg.x; i < rg.x + rg.y; i++) {
            int j = i - rg.x;
            if ((j + subset) % K > u_refine_done) continue;
            vec3 c = vpow[i].xyz * k_load(kbase, l, i, x, n);
            usum += c;
            if (bit_get(bits_out, jb + j)) sum += c;
        }
#else
        // the paper's filter averages S itself: the marched steps' visible fraction times the
        // subset's whole unshadowed sum (the steps not marched yet: factors computed here)
        vec3 psum = vec3(0.0);
        for (int i = rg.x; i < rg.x + rg.y; i++) {
            int j = i - rg.x;
            float kf;
            bool done = (j + subset) % K <= u_refine_done;
            if (done) kf = k_load(kbase, l, i, x, n);
            else gather_k(l, x, n, vpl[i * VPL_VEC4].xyz, vpl[i * VPL_VEC4 + 2].w,
                          vpl[i * VPL_VEC4 + 3], u_near_k, kf);
            vec3 c = vpow[i].xyz * kf;
            usum += c;
            if (!done) continue;
            psum += c;
            if (bit_get(bits_out, jb + j)) sum += c;
        }
        if (u_refine_done + 1 < K) // (a channel none of the marched VPLs lights: visible)
            sum = vec3(psum.r > 0.0 ? sum.r * (usum.r / psum.r) : usum.r,
                       psum.g > 0.0 ? sum.g * (usum.g / psum.g) : usum.g,
                       psum.b > 0.0 ? sum.b * (usum.b / psum.b) : usum.b);
#endif
#elif defined(ALVIS_VARIANT_CACHE) && ALVIS_VARIANT_CACHE == 4
        // Each part is a loop that only its lanes enter: llvmpipe runs the code of an `if`
        // for the whole SIMD group (masked) but skips a loop no lane is in.
        // 1. a pixel showing the surface the cache was written for: which pairs' segments
        //    meet a swept box (a zero factor contributes nothing whatever its bit)
        //    (none where no segment to the light can: most of the image)
        // (the bits are over the pixel's whole subset: bit jb + j for VPL j of light l; the
        // pairs to redo go 32 at a time)
        bool near = !fresh && light_swept(l, x + n * u_eps);
        for (int j0 = 0; near && j0 < rg.y; j0 += 32) {
            uint redo = 0u;
            int jn = min(rg.y - j0, 32);
            for (int jj = 0; jj < jn; jj++) {
                int i = rg.x + j0 + jj;
                if (k_load(kbase, l, i, x, n) == 0.0) continue;
                if (vpl_swept(l, x, n, vpl[i * VPL_VEC4].xyz, vpl[i * VPL_VEC4 + 1].xyz,
                              vpl[i * VPL_VEC4 + 3], off))
                    redo |= 1u << uint(jj);
            }
            // 2. march only those, one set bit at a time (a SIMD group runs as many marches
            //    as its busiest lane needs, not one for every VPL some lane needs)
            while (redo != 0u) {
                int jj = findLSB(redo);
                redo &= redo - 1u;
                int j = j0 + jj, i = rg.x + j;
                marched++;
                if (vpl_visible(l, x, n, vpl[i * VPL_VEC4].xyz, vpl[i * VPL_VEC4 + 1].xyz,
                                vpl[i * VPL_VEC4 + 3], vpl[i * VPL_VEC4 + 4].x, off, steps))
                    bit_set(bits_out, jb + j);
                else
                    bit_clear(bits_out, jb + j);
            }
        }
        // 3. its sums from the cached factors, in VPL order as a cached frame sums them
        for (int i = rg.x; !fresh && i < rg.x + rg.y; i++) {
            float kc = k_load(kbase, l, i, x, n);
            if (kc != 0.0) pairs++;
            vec3 cc = vpow[i].xyz * kc;
            usum += cc;
            if (bit_get(bits_out, jb + i - rg.x)) sum += cc;
        }
        // 4. a pixel the moved meshes covered then or now: every pair, as u_cache 1
        for (int i = rg.x; fresh && i < rg.x + rg.y; i++) {
            vec4 q0 = vpl[i * VPL_VEC4], q1 = vpl[i * VPL_VEC4 + 1], q2 = vpl[i * VPL_VEC4 + 2];
            vec4 q3 = vpl[i * VPL_VEC4 + 3], q4 = vpl[i * VPL_VEC4 + 4];
            float kf;
            bool contributes = gather_k(l, x, n, q0.xyz, q2.w, q3, u_near_k, kf);
            k_store(kbase, i, kf);
            if (!contributes) continue;
            pairs++;
            marched++;
            vec3 c = q2.xyz * kf;
            usum += c;
            if (!vpl_visible(l, x, n, q0.xyz, q1.xyz, q3, q4.x, off, steps)) continue;
            bit_set(bits_out, jb + i - rg.x);
            sum += c;
        }
#else
        for (int i = i_begin; i < i_end; i++) {
            int b = jb + i - rg.x;
            if (u_cache == 2) {
                /* new light content, same geometry: power * cached k, the cached visibility */
#if defined(ALVIS_VARIANT_CACHE) && ALVIS_VARIANT_CACHE == 2 && !ALVIS_GLES_KCACHE
                bool near;
                vec3 cc = vpow[i].xyz * k_far(l, i, x, n, near);
                if (near) nearmask |= 1u << uint(i - i_begin);
#else
                vec3 cc = vpow[i].xyz * k_load(kbase, l, i, x, n);
#endif
                usum += cc;
                if (bit_get(bits_in, b)) sum += cc;
                continue;
            }
#endif
#if !defined(ALVIS_VARIANT_CACHE) || (ALVIS_VARIANT_CACHE != 2 && ALVIS_VARIANT_CACHE != 3 && ALVIS_VARIANT_CACHE != 4)
            /* (the cached-frame variant of this program is built without what follows: a
             * small shader runs markedly faster on llvmpipe) */
            vec4 q0 = vpl[i * VPL_VEC4], q1 = vpl[i * VPL_VEC4 + 1], q2 = vpl[i * VPL_VEC4 + 2];
            vec4 q3 = vpl[i * VPL_VEC4 + 3], q4 = vpl[i * VPL_VEC4 + 4];
            vec3 y = q0.xyz, ln = q1.xyz;
            float kf;
            bool contributes = gather_k(l, x, n, y, q2.w, q3, u_near_k, kf);
            if (u_cache == 1) k_store(kbase, i, kf);
            if (!contributes) continue;
            vec3 c = q2.xyz * kf;
            usum += c;
            if (u_visibility != 0 && (u_cache == 1 || c.r > 0.0 || c.g > 0.0 || c.b > 0.0)) {
                if (!vpl_visible(l, x, n, y, ln, q3, q4.x, off, steps)) continue;
                bit_set(bits_out, b);
            }
            sum += c;
#endif
#if !defined(ALVIS_VARIANT_CACHE) || (ALVIS_VARIANT_CACHE != 3 && ALVIS_VARIANT_CACHE != 4)
        }
#endif
#if defined(ALVIS_VARIANT_CACHE) && ALVIS_VARIANT_CACHE == 2 && !ALVIS_GLES_KCACHE
        while (nearmask != 0u) { // (a subset with the cache: at most 32 VPLs)
            int i = i_begin + findLSB(nearmask);
            nearmask &= nearmask - 1u;
            vec3 cc = vpow[i].xyz * k_near(l, i, x, n);
            usum += cc;
            if (bit_get(bits_in, jb + i - rg.x)) sum += cc;
        }
#endif
        E += sum * scale;
        EU += usum * scale;
        jb += rg.y;
    }
#if defined(ALVIS_VARIANT_CACHE) && ALVIS_VARIANT_CACHE == 4
    if (marched > 0u) atomicAdd(incr_count[0], marched);
    if (pairs > 0u) atomicAdd(incr_count[1], pairs);
#endif
    o_e = vec4(E, 1.0);
    o_u = vec4(EU, 1.0);
    o_vis = bits_out;
}
