// The G-buffer (layout: common.glsl, "the G-buffer"): the world position, the unit shading
// normal facing the viewer, the distance to the camera (negative: emissive surface; 0 is left
// on background by the clear) and the albedo (lit surface) or emitted radiance (emissive).
// Conventions as core/render_cpu.c: interpolated normal flipped to face the viewer, nearest
// texel lookups with clamp, emission only towards an emitting side.
in vec3 v_pos;
in vec3 v_nrm;
in vec2 v_uv;
layout(location = 0) out uvec4 o_pos;
layout(location = 1) out uvec2 o_col;
uniform vec3 u_cam;
uniform vec3 u_base;
uniform int u_has_tex;
uniform sampler2D u_tex;
uniform int u_emissive;      // 1: this mesh is a light
uniform vec3 u_l_origin, u_l_dual_s, u_l_dual_t, u_l_normal, u_l_radiance;
uniform vec2 u_l_uv0, u_l_uvs, u_l_uvt;
uniform int u_l_two_sided;
uniform int u_l_has_tex;
uniform int u_l_srgb;
uniform sampler2D u_l_tex;

vec3 fetch_clamped(sampler2D t, vec2 uv) {
    ivec2 sz = textureSize(t, 0);
    // non-finite uv reads texel 0 (as alvis_image_fetch)
    if (!(uv.x == uv.x) || !(uv.y == uv.y) || abs(uv.x) > 1e30 || abs(uv.y) > 1e30) uv = vec2(0.0);
    ivec2 ij = ivec2(floor(uv * vec2(sz)));
    ij = clamp(ij, ivec2(0), sz - 1);
    return texelFetch(t, ij, 0).rgb;
}

vec3 srgb_to_linear(vec3 c) {
    vec3 lo = c / 12.92;
    vec3 hi = pow((c + 0.055) / 1.055, vec3(2.4));
    return mix(hi, lo, vec3(lessThanEqual(c, vec3(0.04045))));
}

void main() {
    vec3 n = normalize(v_nrm);
    vec3 to_cam = u_cam - v_pos;
    float dist = length(to_cam);
    if (dot(n, to_cam) < 0.0) n = -n;
    if (u_emissive != 0) {
        vec3 d = v_pos - u_l_origin;
        float s = dot(d, u_l_dual_s), t = dot(d, u_l_dual_t);
        vec3 L = u_l_radiance;
        if (u_l_has_tex != 0) {
            vec3 c = fetch_clamped(u_l_tex, u_l_uv0 + s * u_l_uvs + t * u_l_uvt);
            if (u_l_srgb != 0) c = srgb_to_linear(c);
            L *= c;
        }
        bool front = dot(u_l_normal, to_cam) > 0.0;
        if (!front && u_l_two_sided == 0) L = vec3(0.0);
        o_pos = uvec4(floatBitsToUint(v_pos), gb_pack_normal(n));
        o_col = uvec2(half_nearest(L.r) | half_nearest(L.g) << 16,
                      half_nearest(L.b) | (packHalf2x16(vec2(0.0, -dist)) & 0xFFFF0000u));
        return;
    }
    vec3 albedo = u_base;
    if (u_has_tex != 0) albedo *= fetch_clamped(u_tex, v_uv);
    o_pos = uvec4(floatBitsToUint(v_pos), gb_pack_normal(n));
    o_col = uvec2(packUnorm2x16(albedo.rg),
                  (packUnorm2x16(vec2(albedo.b, 0.0)) & 0xFFFFu) | (packHalf2x16(vec2(0.0, dist)) & 0xFFFF0000u));
}
