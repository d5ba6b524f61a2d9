// G-buffer: world position, viewer-facing normal and albedo of the first surface per pixel.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_viewproj;
uniform mat4 u_model;   // applied on top of the imported world positions
uniform mat3 u_nmodel;  // inverse transpose of u_model's 3x3
out vec3 v_pos;
out vec3 v_nrm;
out vec2 v_uv;
void main() {
    vec4 w = u_model * vec4(a_pos, 1.0);
    v_pos = w.xyz;
    v_nrm = u_nmodel * a_nrm;
    v_uv = a_uv;
    gl_Position = u_viewproj * w;
}
