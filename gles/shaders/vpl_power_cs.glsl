// The VPL powers of one light from its small light image, on the GPU (fixed strata: the
// positions, rectangles and order stay core's, only the powers follow the content), so a new
// video frame needs no readback. Two steps (u_step):
//   0: one invocation per record [u_first, u_first + u_count): its power is the exact box
//      integral of the nearest-clamped texels its (s,t) rectangle covers, as core/vpl.c
//      alvis__integrate (axis-aligned uv map; non-finite or negative texels read as 0), times
//      the light's area and radiance; written to the record and to the powers' block
//   1: one invocation per merged VPL of F [u_first, u_first + u_count): the sum of its
//      members' powers (the list alvis_vpl_merge's grouping gives, built at selection), in
//      member order, as alvis_vpl_merge adds them
//   2: one invocation: light u_base's total power (its records [u_first, u_first + u_count)
//      summed) into Powers[u_base] (bound to the totals' buffer), for the share check
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Records { float rec[]; };
layout(std430, binding = 1) writeonly buffer Powers { vec4 pw4[]; };
layout(std430, binding = 2) buffer Merged { float mrg[]; };
layout(std430, binding = 3) readonly buffer Members { int mem[]; }; // per merged: first, count; then indices
uniform highp sampler2D u_img;
uniform int u_step, u_first, u_count, u_base; // u_base: where the member index list starts in mem
uniform vec2 u_l_uv0, u_l_uvs, u_l_uvt;
uniform vec3 u_l_radiance;
uniform float u_area; // the light's area

vec3 texel(ivec2 p) {
    vec3 c = texelFetch(u_img, p, 0).rgb;
    for (int k = 0; k < 3; k++)
        if (isnan(c[k]) || isinf(c[k]) || c[k] < 0.0) c[k] = 0.0;
    return c;
}

// the overlap of [a, b] with texel x of an n-texel axis (the end texels reach to infinity)
float overlap(float a, float b, int n, int x) {
    float lo = x == 0 ? a : max(a, float(x) / float(n));
    float hi = x == n - 1 ? b : min(b, float(x + 1) / float(n));
    return hi > lo ? hi - lo : 0.0;
}

vec3 integrate(vec4 r) {
    ivec2 sz = textureSize(u_img, 0);
    float ua = u_l_uv0.x + r.x * u_l_uvs.x, ub = u_l_uv0.x + r.z * u_l_uvs.x;
    float va = u_l_uv0.y + r.y * u_l_uvt.y, vb = u_l_uv0.y + r.w * u_l_uvt.y;
    if (ua > ub) { float t = ua; ua = ub; ub = t; }
    if (va > vb) { float t = va; va = vb; vb = t; }
    float du = ub - ua, dv = vb - va;
    int x0 = clamp(int(floor(ua * float(sz.x))), 0, sz.x - 1);
    int x1 = clamp(int(floor(ub * float(sz.x))), 0, sz.x - 1);
    int y0 = clamp(int(floor(va * float(sz.y))), 0, sz.y - 1);
    int y1 = clamp(int(floor(vb * float(sz.y))), 0, sz.y - 1);
    vec3 acc = vec3(0.0);
    float wsum = 0.0;
    for (int y = y0; y <= y1; y++) {
        float wy = dv > 0.0 ? overlap(va, vb, sz.y, y) : 1.0;
        if (wy <= 0.0) continue;
        for (int x = x0; x <= x1; x++) {
            float wx = du > 0.0 ? overlap(ua, ub, sz.x, x) : 1.0;
            if (wx <= 0.0) continue;
            acc += wx * wy * texel(ivec2(x, y));
            wsum += wx * wy;
        }
    }
    float scale = u_area * (r.z - r.x) * (r.w - r.y);
    return wsum > 0.0 ? scale * u_l_radiance * acc / wsum : vec3(0.0);
}

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (u_step == 2) {
        if (i != 0) return;
        vec3 t = vec3(0.0);
        for (int k = 0; k < u_count; k++) {
            int o = (u_first + k) * ALVIS_VPL_FLOATS + ALVIS_VPL_POWER;
            t += vec3(rec[o], rec[o + 1], rec[o + 2]);
        }
        pw4[u_base] = vec4(t, 1.0);
        return;
    }
    if (i >= u_count) return;
    i += u_first;
    if (u_step == 0) {
        int o = i * ALVIS_VPL_FLOATS;
        vec4 r = vec4(rec[o + ALVIS_VPL_RECT], rec[o + ALVIS_VPL_RECT + 1], rec[o + ALVIS_VPL_RECT + 2],
                      rec[o + ALVIS_VPL_RECT + 3]);
        vec3 p = integrate(r);
        for (int k = 0; k < 3; k++) rec[o + ALVIS_VPL_POWER + k] = p[k];
        if (i < ALVIS_GLES_COMPACT_VEC4) pw4[i] = vec4(p, 0.0);
        return;
    }
    // merged VPL i: record (i / chunk) * COMPACT_VEC4 + (i % chunk) * 3 vec4s, power in the second
    int first = mem[2 * i], n = mem[2 * i + 1];
    vec3 p = vec3(0.0);
    for (int k = 0; k < n; k++) {
        int o = mem[u_base + first + k] * ALVIS_VPL_FLOATS + ALVIS_VPL_POWER;
        p += vec3(rec[o], rec[o + 1], rec[o + 2]);
    }
    int chunk = ALVIS_GLES_COMPACT_VEC4 / 3;
    int v = ((i / chunk) * ALVIS_GLES_COMPACT_VEC4 + (i % chunk) * 3 + 1) * 4;
    for (int k = 0; k < 3; k++) mrg[v + k] = p[k];
}
