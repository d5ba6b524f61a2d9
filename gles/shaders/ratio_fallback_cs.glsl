// The ratio estimator at the pixels whose F could not be interpolated (filter_fs listed them
// with their filtered fractions): F evaluated over every merged VPL, composited as filter_fs,
// written into the output image. ALVIS_VARIANT_ARGS: one invocation writes the indirect
// dispatch size for the list.
#if ALVIS_VARIANT_ARGS
layout(local_size_x = 1) in;
#else
layout(local_size_x = 64) in;
#endif
layout(std430, binding = 5) buffer FallbackList { uint f_count; uint f_args[3]; uvec4 f_item[]; };
#if !ALVIS_VARIANT_ARGS
uniform highp sampler2D g_pos;
uniform highp sampler2D g_nrm;
uniform highp sampler2D g_col;
layout(rgba32f, binding = 0) writeonly uniform highp image2D u_out;
uniform int u_chunk, u_chunks, u_acc;
#endif

void main() {
#if ALVIS_VARIANT_ARGS
    f_args[0] = (f_count + 63u) / 64u;
    f_args[1] = 1u;
    f_args[2] = 1u;
#else
    uint i = gl_GlobalInvocationID.x;
    if (i >= f_count) return;
    uvec4 it = f_item[i];
    ivec2 p = ivec2(int(it.x & 0x3FFFu), int((it.x >> 14) & 0x3FFFu));
    uint plain = it.x >> 28;
    vec3 frac = uintBitsToFloat(it.yzw);
    vec3 F = unshadowed_all(texelFetch(g_pos, p, 0).xyz, texelFetch(g_nrm, p, 0).xyz);
    // F over more merged VPLs than one uniform block holds: one dispatch a chunk, the partial
    // sums kept at f_item[u_acc + i] until the last chunk composites
    if (u_chunk > 0) F += uintBitsToFloat(f_item[uint(u_acc) + i].xyz);
    if (u_chunk + 1 < u_chunks) {
        f_item[uint(u_acc) + i] = uvec4(floatBitsToUint(F), 0u);
        return;
    }
    vec3 E = ratio_irradiance(frac, plain, F);
    imageStore(u_out, p, vec4(finite_or_zero(texelFetch(g_col, p, 0).rgb / 3.14159265358979 * E), 1.0));
#endif
}
