// The kernel of one pointwise pass on its own (its .comp defines AG_PW_FN, AG_PW_PARAMS and
// AG_PW_ID, then includes its body and this): load, the body, store. A fused chain gets
// the same kernel from engine/graph/fusion.cpp, with one call per member instead.
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_ag_pw_src) uniform readonly image2D ag_pw_src;
layout(binding = 1, AG_FMT_ag_pw_dst) uniform writeonly image2D ag_pw_dst;
layout(push_constant) uniform AgPwPush { AG_PW_PARAMS prm; } ag_pw_pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(ag_pw_dst);
    if (ag_outside(p, size)) return;
    imageStore(ag_pw_dst, p, AG_PW_FN(imageLoad(ag_pw_src, p), p, size, ag_pw_pc.prm));
}
