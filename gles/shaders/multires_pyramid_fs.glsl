// Multiresolution gather, stage 0 (core/multires.c alvis__rep and alvis__classify): level
// u_mres_level texel (I, J) = (x, y - u_mres_y0) of the levels' atlas (pass_multires.c). Its
// representative point is the 2 x 2 mean of its children's, level by level from the pixels
// (accumulated here in Morton order straight from the G-buffer, the children in the order
// (0,0), (1,0), (0,1), (1,1), the normal renormalized after each level: the CPU's sums in the
// same order); it is flat when every pixel of its block grown by one pixel (clipped to the
// image) is a surface on its plane (ALVIS_MULTIRES_PLANE_TOL) and normal
// (ALVIS_MULTIRES_NORMAL_MIN). Out: 0 position, w depth (0: no representative point);
// 1 normal, w 1 when is_flat.
// g_pos, g_col: the G-buffer (common.glsl)
uniform int u_mres_level, u_mres_y0;
layout(location = 0) out vec4 o_pos;
layout(location = 1) out vec4 o_nrm;

void main() {
    int L = u_mres_level, s = 1 << L;
    int I = int(gl_FragCoord.x), J = int(gl_FragCoord.y) - u_mres_y0;
    ivec2 sz = textureSize(g_pos, 0);
    vec3 ap[ALVIS_MULTIRES_LEVELS_MAX + 1], an[ALVIS_MULTIRES_LEVELS_MAX + 1];
    float ad[ALVIS_MULTIRES_LEVELS_MAX + 1];
    vec3 cp = vec3(0.0), cn = vec3(0.0);
    float cd = 0.0;
    bool ok = true;
    for (int k = 0; k < s * s && ok; k++) {
        int x = 0, y = 0;
        for (int b = 0; b < L; b++) {
            x |= ((k >> (2 * b)) & 1) << b;
            y |= ((k >> (2 * b + 1)) & 1) << b;
        }
        ivec2 q = ivec2(I * s + x, J * s + y);
        if (q.x >= sz.x || q.y >= sz.y) { ok = false; break; }
        vec4 P, N;
        gb_read(q, P, N);
        if (P.w != 1.0) { ok = false; break; }
        cp = P.xyz;
        cn = N.xyz;
        cd = N.w;
        // child k of level 0 goes into level 1's sum; a fourth child completes its parent,
        // which goes into the level above, and so on
        int kk = k;
        for (int m = 1; m <= L; m++) {
            int c = kk & 3;
            if (c == 0) {
                ap[m] = cp;
                an[m] = cn;
                ad[m] = cd;
            } else {
                ap[m] += cp;
                an[m] += cn;
                ad[m] += cd;
            }
            if (c != 3) break;
            cp = ap[m] * 0.25;
            cd = ad[m] * 0.25;
            float len = sqrt(dot(an[m], an[m]));
            if (!(len > 0.0)) { ok = false; break; }
            cn = an[m] / len;
            kk >>= 2;
        }
    }
    bool is_flat = ok && cd > 0.0;
    int a0 = max(I * s - 1, 0), a1 = min(I * s + s, sz.x - 1);
    int b0 = max(J * s - 1, 0), b1 = min(J * s + s, sz.y - 1);
    for (int b = b0; is_flat && b <= b1; b++)
        for (int a = a0; is_flat && a <= a1; a++) {
            vec4 P, N;
            gb_read(ivec2(a, b), P, N);
            if (P.w != 1.0 || !(abs(dot(cn, P.xyz - cp)) <= ALVIS_MULTIRES_PLANE_TOL * cd) ||
                !(dot(cn, N.xyz) >= ALVIS_MULTIRES_NORMAL_MIN))
                is_flat = false;
        }
    o_pos = vec4(cp, ok ? cd : 0.0);
    o_nrm = vec4(cn, is_flat ? 1.0 : 0.0);
}
