// Copies the linear radiance to the app's framebuffer, sRGB-encoded unless u_linear.
// The image is stored with row 0 at the top; GL's y runs upwards.
uniform sampler2D u_img;
uniform int u_linear;
uniform ivec4 u_viewport;
out vec4 o_col;
vec3 linear_to_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    vec3 lo = c * 12.92;
    vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(hi, lo, vec3(lessThanEqual(c, vec3(0.0031308))));
}
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy) - u_viewport.xy;
    ivec2 sz = textureSize(u_img, 0);
    vec3 c = texelFetch(u_img, ivec2(p.x, sz.y - 1 - p.y), 0).rgb;
    o_col = vec4(u_linear != 0 ? c : linear_to_srgb(c), 1.0);
}
