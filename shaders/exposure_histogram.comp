#version 460
// Metering, step 1: a 256-bin histogram of log2 luminance over [min_log2, max_log2]
// (out-of-range and black pixels clamp into the end bins, so nothing is lost and log2(0)
// never happens). Each pixel adds its centre weight in fixed point (64 = weight 1).
// A fixed number of workgroups strides over the image: each builds its histogram in
// shared memory (uncontended on a CPU driver, fast on a GPU) and adds it to the global one
// with one atomicAdd per bin, so the cost of the global atomics does not grow with the image.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 256) in;
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
layout(std430, binding = 1) buffer Histogram { uint bins[256]; } histogram;
layout(push_constant) uniform Params {
    float min_log2;
    float bins_per_stop; // 256 / (max_log2 - min_log2)
    float centre_weight; // 0: uniform; 1: the corners count for nothing
} pc;

shared uint local_bins[256];

// 1 - amount * r^2, r = 0 at the centre and 1 at the corners.
uint fixed_weight(ivec2 p, ivec2 size) {
    vec2 d = (vec2(p) + 0.5) / vec2(size) - 0.5;
    float w = 1.0 - pc.centre_weight * min(dot(d, d) * 2.0, 1.0);
    return uint(w * 64.0 + 0.5);
}

void main() {
    const uint lane = gl_LocalInvocationIndex;
    local_bins[lane] = 0u;
    barrier();
    const ivec2 size = imageSize(src);
    const uint n = uint(size.x) * uint(size.y);
    const uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    for (uint i = gl_GlobalInvocationID.x; i < n; i += stride) {
        const ivec2 p = ivec2(i % uint(size.x), i / uint(size.x));
        // Sanitised again here: one NaN must not pick a bin at random.
        const float l = ag_luminance(ag_sanitize(imageLoad(src, p).rgb));
        float t = l > 0.0 ? (log2(l) - pc.min_log2) * pc.bins_per_stop : 0.0;
        const uint bin = min(uint(min(max(t, 0.0), 255.0)), 255u);
        atomicAdd(local_bins[bin], fixed_weight(p, size));
    }
    barrier();
    const uint count = local_bins[lane];
    if (count != 0u) atomicAdd(histogram.bins[lane], count);
}
