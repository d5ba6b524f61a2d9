// One level of the occupancy hierarchy (alvis_voxel_hier_build, core/voxel_hier.c): each
// invocation writes word (x, y, row zw) of the level as the OR of the 2 x 2 columns of word
// rows 2 zw and 2 zw + 1 of the level below, pairs of z bits folded into one. Same words as
// core. The level below is the fine grid (u_from_fine 1) or an earlier range of Levels.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(std430, binding = 0) readonly buffer Fine { uint fine_words[]; };
layout(std430, binding = 1) buffer Levels { uint lvl_words[]; };
uniform int u_from_fine;
uniform ivec3 u_res_below, u_res; // cells per axis
uniform int u_off_below, u_off;   // word offsets into Levels

uint even_bits(uint x) {
    x &= 0x55555555u;
    x = (x | (x >> 1)) & 0x33333333u;
    x = (x | (x >> 2)) & 0x0f0f0f0fu;
    x = (x | (x >> 4)) & 0x00ff00ffu;
    x = (x | (x >> 8)) & 0x0000ffffu;
    return x;
}

uint below_word(int x, int y, int zw) {
    if (x >= u_res_below.x || y >= u_res_below.y || zw >= (u_res_below.z + 31) / 32) return 0u;
    int i = (zw * u_res_below.y + y) * u_res_below.x + x;
    return u_from_fine != 0 ? fine_words[i] : lvl_words[u_off_below + i];
}

void main() {
    int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
    int zw = int(gl_GlobalInvocationID.z);
    if (x >= u_res.x || y >= u_res.y || zw >= (u_res.z + 31) / 32) return;
    uint o0 = 0u, o1 = 0u;
    for (int dy = 0; dy < 2; dy++)
        for (int dx = 0; dx < 2; dx++) {
            o0 |= below_word(2 * x + dx, 2 * y + dy, 2 * zw);
            o1 |= below_word(2 * x + dx, 2 * y + dy, 2 * zw + 1);
        }
    lvl_words[u_off + (zw * u_res.y + y) * u_res.x + x] =
        even_bits(o0 | (o0 >> 1)) | (even_bits(o1 | (o1 >> 1)) << 16);
}
