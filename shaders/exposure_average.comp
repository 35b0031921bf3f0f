#version 460
// Metering for auto_average, step 1: per-workgroup partial sums of w * ln(delta + L) and
// of w (Reinhard et al. 2002's log-average; delta keeps ln(0) away on black pixels).
// A fixed number of workgroups strides over the image, then reduces in shared memory;
// exposure_reduce.comp adds the partials.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 256) in;
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
layout(std430, binding = 1) writeonly buffer Partials { vec2 sums[]; } partials;
layout(push_constant) uniform Params {
    float delta;
    float centre_weight;
} pc;

shared vec2 partial[256];

void main() {
    const uint lane = gl_LocalInvocationIndex;
    const ivec2 size = imageSize(src);
    const uint n = uint(size.x) * uint(size.y);
    const uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    vec2 acc = vec2(0.0);
    for (uint i = gl_GlobalInvocationID.x; i < n; i += stride) {
        const ivec2 p = ivec2(i % uint(size.x), i / uint(size.x));
        const float l = ag_luminance(ag_sanitize(imageLoad(src, p).rgb));
        const vec2 d = (vec2(p) + 0.5) / vec2(size) - 0.5;
        const float w = 1.0 - pc.centre_weight * min(dot(d, d) * 2.0, 1.0);
        acc += vec2(w * log(pc.delta + max(l, 0.0)), w);
    }
    partial[lane] = acc;
    for (uint k = gl_WorkGroupSize.x / 2u; k > 0u; k >>= 1u) {
        barrier();
        if (lane < k) partial[lane] += partial[lane + k];
    }
    if (lane == 0u) partials.sums[gl_WorkGroupID.x] = partial[0];
}
