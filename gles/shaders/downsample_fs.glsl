// Box-filtered downsample of the light's texture to the small image VPL selection reads:
// each output texel averages the source texels its footprint covers (nearest source texels,
// up to 16 x 16 per output texel, evenly spaced when the footprint is larger).
uniform sampler2D u_src;
uniform int u_srgb;
uniform ivec2 u_out_size;
layout(location = 0) out vec4 o_col;
vec3 srgb_to_linear(vec3 c) {
    vec3 lo = c / 12.92;
    vec3 hi = pow((c + 0.055) / 1.055, vec3(2.4));
    return mix(hi, lo, vec3(lessThanEqual(c, vec3(0.04045))));
}
void main() {
    ivec2 o = ivec2(gl_FragCoord.xy);
    ivec2 osz = textureSize(u_src, 0);
    vec2 fp = vec2(osz) / vec2(u_out_size);
    int nx = clamp(int(ceil(fp.x)), 1, 16), ny = clamp(int(ceil(fp.y)), 1, 16);
    vec3 acc = vec3(0.0);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            vec2 s = (vec2(o) + (vec2(i, j) + 0.5) / vec2(nx, ny)) * fp;
            ivec2 t = clamp(ivec2(floor(s)), ivec2(0), osz - 1);
            vec3 c = texelFetch(u_src, t, 0).rgb;
            if (u_srgb != 0) c = srgb_to_linear(c);
            acc += c;
        }
    o_col = vec4(acc / float(nx * ny), 1.0);
}
