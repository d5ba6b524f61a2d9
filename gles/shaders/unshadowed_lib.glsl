// The VPL records, the lights, the gather term (alvis_gather_vpl) and the F of the ratio
// estimator (every VPL of every light at x, unshadowed); included by gather_fs, filter_fs and
// unshadowed_fs.
#define VPL_VEC4 (ALVIS_VPL_FLOATS / 4)
// the shaders read a record as 5 vec4s: .xyz position .w subset, normal/light, power/area,
// rectangle, cluster/stratum (core/alvis_layout.h)
#if ALVIS_VPL_POSITION != 0 || ALVIS_VPL_NORMAL != 4 || ALVIS_VPL_POWER != 8 || ALVIS_VPL_AREA != 11 || ALVIS_VPL_RECT != 12 || ALVIS_VPL_CLUSTER != 16
#error VPL record layout changed: update the vec4 reads of gather_fs.glsl
#endif
layout(std430, binding = 0) readonly buffer Vpls { vec4 vpl[]; };
// the VPLs merged 2 x 2 (alvis_vpl_merge) for the unshadowed loop F, in a uniform block:
// [3i] = position, area; [3i+1] = power, light; [3i+2] = rectangle s0 t0 s1 t1
layout(std140) uniform VplCompact { vec4 vplc[ALVIS_GLES_COMPACT_VEC4]; };
// The lights, in a uniform block (ALVIS_GLES_MAX_LIGHTS x 64 bytes: 4 KB of the 16 KB every
// implementation allows): origin (.w 1 = two-sided), edges s and t, front normal.
struct AlvisLight { vec4 origin; vec4 es; vec4 et; vec4 normal; };
layout(std140) uniform Lights { AlvisLight u_lights[ALVIS_GLES_MAX_LIGHTS]; };
#define u_l_origin(l) u_lights[l].origin.xyz
#define u_l_es(l) u_lights[l].es.xyz
#define u_l_et(l) u_lights[l].et.xyz
#define u_l_normal(l) u_lights[l].normal.xyz
#define u_l_two(l) (u_lights[l].origin.w != 0.0)
uniform int u_light_count;
uniform int u_f_count; // merged VPLs in the bound chunk (each names its light: [3i+1].w)
uniform int u_near;
uniform float u_near_k;

// alvis_gather_vpl, split: the contribution of a VPL is power * k, with k a factor of geometry
// alone (cos_x cos_y / r^2, or near the VPL its rectangle's exact integral / area); false when
// it contributes nothing. The visibility cache stores k, so a frame of new light content is
// power * cached k, bit for bit what computing k again gives.
bool gather_k(int l, vec3 x, vec3 n, vec3 y, float area, vec4 q3, float near_k, out float k) {
    vec3 ln = u_l_normal(l);
    k = 0.0;
    vec3 d = y - x;
    float r2 = dot(d, d);
    if (r2 <= 1e-12) return false;
    float h = dot(ln, x - y);
    if (u_l_two(l)) h = abs(h);
    else if (h <= 0.0) return false;
    float r = sqrt(r2);
    float cos_x = dot(n, d) / r;
    if (cos_x <= 0.0) return false;
    if (u_near == 0 || r2 >= near_k * near_k * area) {
        k = cos_x * (h / r) / r2;
    } else {
        vec3 rect[4];
        rect[0] = u_l_origin(l) + q3.x * u_l_es(l) + q3.y * u_l_et(l);
        rect[1] = u_l_origin(l) + q3.z * u_l_es(l) + q3.y * u_l_et(l);
        rect[2] = u_l_origin(l) + q3.z * u_l_es(l) + q3.w * u_l_et(l);
        rect[3] = u_l_origin(l) + q3.x * u_l_es(l) + q3.w * u_l_et(l);
        k = rect_cosine_integral(rect, x, n) / area;
    }
    return true;
}

bool gather_vpl(int l, vec3 x, vec3 n, vec3 y, vec3 power, float area, vec4 q3, float near_k,
                out vec3 c) {
    float k;
    bool ok = gather_k(l, x, n, y, area, q3, near_k, k);
    c = power * k;
    return ok;
}

// F's factor of a merged VPL as the F samples' cache stores it (unshadowed_fs.glsl): k times
// the VPL's area (bounded: at most the rectangle's cosine integral, or 1 / (4 near_k^2) beyond
// the near field, so a half never overflows) rounded to the nearest half. Every path of F uses it, so
// F is the same bit for bit whether its factors come from the cache or not.
float f_factor(int l, vec3 x, vec3 n, vec4 q0, vec4 q3) {
    float k;
    if (!(q0.w > 0.0)) return 0.0;
    // merged VPLs are twice the size: twice the near-field radius (as core)
    if (!gather_k(l, x, n, q0.xyz, q0.w, q3, 2.0 * u_near_k, k)) return 0.0;
    return unpackHalf2x16(half_nearest(k * q0.w)).x;
}

// a merged VPL's term of F: power / area * its f_factor
vec3 f_term(vec3 power, float area, float f) { return f != 0.0 ? power / area * f : vec3(0.0); }

// F: every (merged) VPL of every light, unshadowed
vec3 unshadowed_all(vec3 x, vec3 n) {
    vec3 F = vec3(0.0);
    for (int i = 0; i < u_f_count; i++) {
        vec4 q0 = vplc[3 * i], q2 = vplc[3 * i + 1];
        F += f_term(q2.xyz, q0.w, f_factor(int(q2.w), x, n, q0, vplc[3 * i + 2]));
    }
    return F;
}
