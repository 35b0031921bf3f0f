#version 460
// The naive bloom: threshold, then the 2D Gaussian gathered directly, (2R+1)^2 taps per
// pixel, then add. The same PSF as the separable method (the 2D Gaussian is the product of
// two 1D ones); it exists as the benchmark's baseline for what separability buys.
#extension GL_GOOGLE_include_directive : require
#include "bloom.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
layout(binding = 1, AG_FMT_dst) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    float g0; // 1D centre weight (1 / sum of the 1D weights)
    float r0; // g(1) / g(0) = exp(-1 / (2 sigma^2))
    float c;  // exp(-1 / sigma^2)
    int radius;
    float threshold, knee, intensity;
} pc;

vec3 tap(ivec2 q, ivec2 size) {
    q = ivec2(bloom_reflect(q.x, size.x), bloom_reflect(q.y, size.y));
    return bloom_prefilter(bloom_clean(imageLoad(src, q).rgb), pc.threshold, pc.knee);
}

// The largest radius the node allows this method (radius_px <= 16, truncated at 4 sigma).
const int kMaxRadius = 64;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(dst);
    if (ag_outside(p, size)) return;
    int R = min(pc.radius, kMaxRadius);
    // The 1D weights, incrementally as in bloom_gauss.comp.
    float w[kMaxRadius + 1];
    float g = pc.g0, r = pc.r0;
    for (int k = 0; k <= R; ++k) {
        w[k] = g;
        g *= r;
        r *= pc.c;
    }
    vec3 sum = vec3(0.0);
    for (int dy = -R; dy <= R; ++dy) {
        float wy = w[abs(dy)];
        for (int dx = -R; dx <= R; ++dx)
            sum += (wy * w[abs(dx)]) * tap(p + ivec2(dx, dy), size);
    }
    vec4 b = imageLoad(src, p);
    imageStore(dst, p, vec4(bloom_blend(bloom_clean(b.rgb), pc.intensity * sum),
                            bloom_clean_alpha(b.a)));
}
