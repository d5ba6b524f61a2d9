// The incremental re-march's record of the G-buffer its visibility cache was written for: the
// hash of target 0 (g_pos, common.glsl: the position's float bits and the octahedral normal)
// at every pixel; gather_fs (ALVIS_VARIANT_CACHE 4) marches a pixel whose hash now differs
layout(location = 0) out highp uint o_hash;
void main() { o_hash = gpos_hash(texelFetch(g_pos, ivec2(gl_FragCoord.xy), 0)); }
