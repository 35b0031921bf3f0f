#version 460
// One axis of the exact separable Gaussian of the lecture's bloom (threshold, blur, add).
//   AXIS 0/1        horizontal / vertical
//   PREFILTER 1     threshold every tap of the (unsanitised) node input as it is read
//   COMPOSITE 1     write blend(base, intensity * blur) instead of the blur
//   KERNEL_LINEAR 1 paired taps through the bilinear sampler (half the taps; the offsets are
//                   quantised to the sampler's sub-texel precision, so only near-exact)
// Weights: the sampled Gaussian exp(-k^2 / 2 sigma^2), |k| <= radius = ceil(4 sigma),
// normalised on the CPU; computed here incrementally, g(k+1) = g(k) * r(k), r(k+1) = r(k) * c
// (Turkowski, "Incremental computation of the Gaussian", GPU Gems 3, ch. 24). Borders reflect
// (bloom_reflect), which keeps the energy of a pixel at the edge.
#extension GL_GOOGLE_include_directive : require
#include "bloom.glsl"
#ifndef AXIS
#define AXIS 0
#endif
#ifndef PREFILTER
#define PREFILTER 0
#endif
#ifndef COMPOSITE
#define COMPOSITE 0
#endif
#ifndef KERNEL_LINEAR
#define KERNEL_LINEAR 0
#endif
#if KERNEL_LINEAR && PREFILTER
#error "bilinear taps would average before the (non-linear) threshold: prefilter in its own pass"
#endif
layout(local_size_x = 8, local_size_y = 8) in;
#if KERNEL_LINEAR
layout(binding = 0) uniform sampler2D src;
vec3 load_src(ivec2 q) { return texelFetch(src, q, 0).rgb; }
#else
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
vec3 load_src(ivec2 q) { return imageLoad(src, q).rgb; }
#endif
layout(binding = 1, AG_FMT_dst) uniform writeonly image2D dst;
#if COMPOSITE
layout(binding = 2, AG_FMT_base) uniform readonly image2D base;
#endif
layout(push_constant) uniform Params {
    float g0; // centre weight (1 / sum of all weights)
    float r0; // g(1) / g(0) = exp(-1 / (2 sigma^2))
    float c;  // exp(-1 / sigma^2)
    int radius;
    float threshold, knee, intensity;
} pc;

#if AXIS == 0
const ivec2 kDir = ivec2(1, 0);
#else
const ivec2 kDir = ivec2(0, 1);
#endif

vec3 tap(ivec2 q) {
#if PREFILTER
    return bloom_prefilter(bloom_clean(load_src(q)), pc.threshold, pc.knee);
#else
    return load_src(q);
#endif
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(dst);
    if (ag_outside(p, size)) return;
    int x = p[AXIS], len = size[AXIS], R = pc.radius;

    vec3 sum = pc.g0 * tap(p);
    float g = pc.g0, r = pc.r0;
    // One more texel than the radius: a paired bilinear tap may touch it.
    if (x - R - 1 >= 0 && x + R + 1 < len) {
#if KERNEL_LINEAR
        vec2 inv = 1.0 / vec2(size), centre = vec2(p) + 0.5;
        for (int k = 1; k <= R; k += 2) {
            g *= r;
            r *= pc.c;
            float ga = g, gb = 0.0;
            if (k + 1 <= R) {
                g *= r;
                r *= pc.c;
                gb = g;
            }
            float w = ga + gb;
            if (w > 0.0) {
                vec2 o = (float(k) + gb / w) * vec2(kDir);
                sum += w * (texture(src, (centre + o) * inv).rgb +
                            texture(src, (centre - o) * inv).rgb);
            }
        }
#else
        for (int k = 1; k <= R; ++k) {
            g *= r;
            r *= pc.c;
            sum += g * (tap(p + k * kDir) + tap(p - k * kDir));
        }
#endif
    } else {
        // Near a border: one tap per weight through the reflection.
        for (int k = 1; k <= R; ++k) {
            g *= r;
            r *= pc.c;
            ivec2 a = p, b = p;
            a[AXIS] = bloom_reflect(x + k, len);
            b[AXIS] = bloom_reflect(x - k, len);
            sum += g * (tap(a) + tap(b));
        }
    }
#if COMPOSITE
    vec4 b = imageLoad(base, p);
    imageStore(dst, p, vec4(bloom_blend(bloom_clean(b.rgb), pc.intensity * sum),
                            bloom_clean_alpha(b.a)));
#else
    imageStore(dst, p, bloom_store_value(sum, 1.0));
#endif
}
