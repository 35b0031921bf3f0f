#version 460
// ssao's guide from wired depth and normals (passes/ssao.h ssao_guide): xyz the
// camera-facing unit normal, w the depth (ag_ssao_guide_depth: the sky is +Inf), so each
// later tap is one imageLoad and needs no normalisation. A sky pixel's normal is never read.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "ssao.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 1, AG_FMT_normal_img) uniform readonly image2D normal_img;
layout(binding = 2, AG_FMT_guide_img) uniform writeonly image2D guide_img;
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size;
} pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(guide_img))) return;
    float d = imageLoad(depth_img, p).r;
    vec3 n = vec3(0.0);
    if (!ag_is_sky(d)) {
        vec3 P = ag_view_position(vec2(p) + 0.5, d, pc.tan_half, pc.size);
        n = ag_ssao_normal(imageLoad(normal_img, p).xyz, P);
    }
    imageStore(guide_img, p, vec4(n, ag_ssao_guide_depth(d)));
}
