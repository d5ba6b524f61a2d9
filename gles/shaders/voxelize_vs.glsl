// Fragment voxelizer, vertex stage: each occluder triangle becomes a quad over the voxel
// columns (x, y) of its clamped voxel box, in a res_x x res_y viewport; the fragment stage
// tests the column's voxels (no conservative rasterization needed: the quad covers every
// column centre of the box).
layout(std430, binding = 0) readonly buffer Tris { vec4 tri_verts[]; };
layout(std430, binding = 1) readonly buffer MeshXf { mat4 mesh_xf[]; };
uniform int u_use_xf;
uniform int u_tri_first; // the draw's first triangle of Tris
flat out vec3 f_u0;
flat out vec3 f_u1;
flat out vec3 f_u2;
flat out ivec3 f_b0;
flat out ivec3 f_b1;

vec3 to_voxel_units(vec4 p) {
    vec3 w = p.xyz;
    if (u_use_xf != 0) w = (mesh_xf[int(p.w)] * vec4(p.xyz, 1.0)).xyz;
    return (w - u_vox_origin) * u_vox_inv_cell;
}

void main() {
    int t = u_tri_first + gl_VertexID / 6, corner = gl_VertexID % 6;
    vec3 u0 = to_voxel_units(tri_verts[3 * t]);
    vec3 u1 = to_voxel_units(tri_verts[3 * t + 1]);
    vec3 u2 = to_voxel_units(tri_verts[3 * t + 2]);
    ivec3 b0, b1;
    vec3 n;
    float d, nsum;
    f_u0 = u0;
    f_u1 = u1;
    f_u2 = u2;
    if (!vox_tri_setup(u0, u1, u2, b0, b1, n, d, nsum)) {
        f_b0 = ivec3(0);
        f_b1 = ivec3(-1);
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0); // outside: culled
        return;
    }
    f_b0 = b0;
    f_b1 = b1;
    // corners of [b0.x, b1.x + 1] x [b0.y, b1.y + 1] in column units -> NDC
    const ivec2 q[6] = ivec2[6](ivec2(0, 0), ivec2(1, 0), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1),
                                ivec2(0, 1));
    vec2 c = vec2(q[corner].x == 0 ? b0.x : b1.x + 1, q[corner].y == 0 ? b0.y : b1.y + 1);
    gl_Position = vec4(c / vec2(u_vox_res.xy) * 2.0 - 1.0, 0.0, 1.0);
}
