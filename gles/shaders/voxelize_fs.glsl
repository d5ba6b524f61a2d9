// Fragment voxelizer, fragment stage: column (x, y) = this fragment; the z loop and the test
// of alvis__voxelize_one; atomicOr into the grid (GLES has no logic op).
layout(std430, binding = 2) buffer Voxels { uint vox_words[]; };
flat in vec3 f_u0;
flat in vec3 f_u1;
flat in vec3 f_u2;
flat in ivec3 f_b0;
flat in ivec3 f_b1;
layout(location = 0) out vec4 o_unused;

void main() {
    int x = int(gl_FragCoord.x), y = int(gl_FragCoord.y);
    o_unused = vec4(0.0);
    if (x < f_b0.x || x > f_b1.x || y < f_b0.y || y > f_b1.y) return;
    vec3 e0 = f_u1 - f_u0, e1 = f_u2 - f_u0, n;
    n[0] = e0[1] * e1[2] - e0[2] * e1[1];
    n[1] = e0[2] * e1[0] - e0[0] * e1[2];
    n[2] = e0[0] * e1[1] - e0[1] * e1[0];
    float d = n[0] * f_u0[0] + n[1] * f_u0[1] + n[2] * f_u0[2];
    float nsum = abs(n[0]) + abs(n[1]) + abs(n[2]);
    ivec2 zr = vox_column_range(x, y, f_b0, f_b1, n, d, nsum);
    for (int z = zr.x; z <= zr.y; z++) {
        vec3 c = vec3(float(x) + 0.5, float(y) + 0.5, float(z) + 0.5);
        if (tri_box_overlap(c, vec3(0.5), ALVIS_VOXEL_SLACK, u_vox_thin != 0, f_u0, f_u1, f_u2))
            atomicOr(vox_words[vox_word_index(ivec3(x, y, z))],
                     1u << uint(ALVIS_VOXEL_BIT_INDEX(z)));
    }
}
