// Compute voxelizer: one invocation per occluder triangle, the loops of alvis__voxelize_one.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Tris { vec4 tri_verts[]; };   // 3 per triangle
layout(std430, binding = 1) readonly buffer MeshXf { mat4 mesh_xf[]; };
layout(std430, binding = 2) buffer Voxels { uint vox_words[]; };
uniform uint u_tri_first, u_tri_count; // the triangles [first, first + count) of Tris
uniform int u_use_xf; // 0: all transforms are identity (skip the multiply: exact positions)

vec3 to_voxel_units(vec4 p) {
    vec3 w = p.xyz;
    if (u_use_xf != 0) w = (mesh_xf[int(p.w)] * vec4(p.xyz, 1.0)).xyz;
    return (w - u_vox_origin) * u_vox_inv_cell;
}

void main() {
    if (gl_GlobalInvocationID.x >= u_tri_count) return;
    uint t = u_tri_first + gl_GlobalInvocationID.x;
    vec3 u0 = to_voxel_units(tri_verts[3u * t]);
    vec3 u1 = to_voxel_units(tri_verts[3u * t + 1u]);
    vec3 u2 = to_voxel_units(tri_verts[3u * t + 2u]);
    ivec3 b0, b1;
    vec3 n;
    float d, nsum;
    if (!vox_tri_setup(u0, u1, u2, b0, b1, n, d, nsum)) return;
    for (int y = b0[1]; y <= b1[1]; y++)
        for (int x = b0[0]; x <= b1[0]; x++) {
            ivec2 zr = vox_column_range(x, y, b0, b1, n, d, nsum);
            for (int z = zr.x; z <= zr.y; z++) {
                vec3 c = vec3(float(x) + 0.5, float(y) + 0.5, float(z) + 0.5);
                if (tri_box_overlap(c, vec3(0.5), ALVIS_VOXEL_SLACK, u_vox_thin != 0, u0, u1, u2))
                    atomicOr(vox_words[vox_word_index(ivec3(x, y, z))],
                             1u << uint(ALVIS_VOXEL_BIT_INDEX(z)));
            }
        }
}
