#version 460
// Tone mapping: HDR linear in, display-referred linear [0, 1] out. OPERATOR selects the
// curve at pipeline-build time (0 clamp, 1 reinhard, 2 reinhard_extended, 3 aces,
// 4 hable, 5 pbr_neutral, 6 agx). Everything is evaluated in fp32: the rational fits
// overflow fp16 long before the 65504 an RGBA16F input can hold.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "tonemap_ops.glsl"
#ifndef OPERATOR
#define OPERATOR 3
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
layout(push_constant) uniform Params { float white; } pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(dst))) return;
    vec4 c = imageLoad(src, p);
    // The input is sanitised at the graph's entry, but a node in between may not be:
    // NaN -> 0 explicitly (max(NaN, 0) may return either operand).
    vec3 x = max(ag_sanitize(c.rgb), vec3(0.0));
#if OPERATOR == 0
    vec3 y = min(x, vec3(1.0));
#elif OPERATOR == 1
    vec3 y = ag_reinhard(x);
#elif OPERATOR == 2
    vec3 y = min(ag_reinhard_extended(x, pc.white), vec3(1.0));
#elif OPERATOR == 3
    vec3 y = ag_aces_fitted(x);
#elif OPERATOR == 4
    vec3 y = min(ag_hable(x), vec3(1.0));
#elif OPERATOR == 5
    vec3 y = min(ag_pbr_neutral(x), vec3(1.0));
#else
    vec3 y = ag_agx(x);
#endif
    imageStore(dst, p, vec4(y, c.a));
}
