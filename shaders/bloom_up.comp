#version 460
// One upsample of the bloom pyramid (Jimenez 2014): a 3x3 tent ([1 2 1] x [1 2 1] / 16)
// of bilinear taps one low-resolution texel apart, around the high-resolution texel centre.
// Progressive accumulation keeps a running weighted mean, so no store can overflow half:
//   dst = a * mix + b * up(low)          (a = w_k / S_k, b = S_k+1 / S_k)
//   COMPOSITE 1: dst = blend(base, b * light) at full resolution, where the light is the
//   upsample onto the pyramid's stretched domain (`domain`, see bloom_down.comp) resampled
//   back onto the frame: pixel x = mean of the domain over [x s, (x+1) s), s = domain / frame;
//   one invocation per 2x2 frame pixels (light_block).
//   KERNEL_LINEAR 1: the 9 bilinear taps away from the borders (the published method);
//   otherwise the same filter as 4x4 imageLoads (separable weights [1 5 7 3] / 16 for even
//   and [3 7 5 1] / 16 for odd texels), several times faster on lavapipe.
// Energy: low-resolution borders reflect (half-sample) and the filter is symmetric, so each
// low texel spreads exactly its value times the area ratio; so does the box resample of
// the stretch.
#extension GL_GOOGLE_include_directive : require
#include "bloom.glsl"
#ifndef COMPOSITE
#define COMPOSITE 0
#endif
#ifndef KERNEL_LINEAR
#define KERNEL_LINEAR 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
#if KERNEL_LINEAR
layout(binding = 0) uniform sampler2D low;
vec3 load_low(ivec2 q) { return texelFetch(low, q, 0).rgb; }
#else
layout(binding = 0, AG_FMT_0) uniform readonly image2D low;
vec3 load_low(ivec2 q) { return imageLoad(low, q).rgb; }
#endif
// COMPOSITE: the node input; otherwise this level's downsample.
layout(binding = 1, AG_FMT_1) uniform readonly image2D other;
layout(binding = 2, AG_FMT_2) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    ivec2 low_size;
    ivec2 size;   // the destination image
    ivec2 domain; // COMPOSITE: the stretched domain the low level halves; otherwise = size
    float a, b;
} pc;

const float kEven[4] = float[4](1.0 / 16.0, 5.0 / 16.0, 7.0 / 16.0, 3.0 / 16.0);
const float kOdd[4] = float[4](3.0 / 16.0, 7.0 / 16.0, 5.0 / 16.0, 1.0 / 16.0);

vec3 up_load(ivec2 p) {
    ivec2 odd = p & 1;
    ivec2 first = (p >> 1) - 2 + odd; // even: m-2 .. m+1, odd: m-1 .. m+2
    int xs[4];
    float wx[4];
    for (int i = 0; i < 4; ++i) {
        xs[i] = bloom_reflect(first.x + i, pc.low_size.x);
        wx[i] = odd.x == 1 ? kOdd[i] : kEven[i];
    }
    vec3 sum = vec3(0.0);
    for (int j = 0; j < 4; ++j) {
        float wy = odd.y == 1 ? kOdd[j] : kEven[j];
        int y = bloom_reflect(first.y + j, pc.low_size.y);
        for (int i = 0; i < 4; ++i)
            sum += (wx[i] * wy) * load_low(ivec2(xs[i], y));
    }
    return sum;
}

vec3 up(ivec2 p) {
#if KERNEL_LINEAR
    // Clamp-to-edge equals the reflection for the texels just outside (-1 and size).
    ivec2 first = (p >> 1) - 2 + (p & 1);
    if (all(greaterThanEqual(first, ivec2(-1))) && all(lessThanEqual(first + 3, pc.low_size))) {
        vec2 inv = 1.0 / vec2(pc.low_size), u = (vec2(p) + 0.5) * 0.5;
        vec3 s = 4.0 * texture(low, u * inv).rgb;
        s += 2.0 * (texture(low, (u + vec2(-1, 0)) * inv).rgb +
                    texture(low, (u + vec2(1, 0)) * inv).rgb +
                    texture(low, (u + vec2(0, -1)) * inv).rgb +
                    texture(low, (u + vec2(0, 1)) * inv).rgb);
        s += texture(low, (u + vec2(-1, -1)) * inv).rgb +
             texture(low, (u + vec2(1, -1)) * inv).rgb +
             texture(low, (u + vec2(-1, 1)) * inv).rgb + texture(low, (u + vec2(1, 1)) * inv).rgb;
        return s * (1.0 / 16.0);
    }
#endif
    return up_load(p);
}

#if COMPOSITE
// Frame pixel x covers the domain texels [x s, (x+1) s), s = domain / frame < 2, so at most
// three of them, whose tents reach 5 low texels (SPAN_X, SPAN_Y: 4 without a stretch, else
// 5). Constant loop bounds: everything unrolls into registers.
#ifndef SPAN_X
#define SPAN_X 4
#endif
#ifndef SPAN_Y
#define SPAN_Y 4
#endif

// The tent upsample as one kernel: domain texel j takes low texel q with weight
// (8 - |2(2q - j) + 1|) / 16 (the [1 5 7 3] / 16 and [3 7 5 1] / 16 above).
float tent(int q, int j) { return max(0.0, 8.0 - abs(float(4 * q - 2 * j + 1))) * (1.0 / 16.0); }

// Weight of low texel q for frame pixel x: its tent weights over the covered domain texels,
// each times the fraction of the pixel it covers.
float pixel_weight(int q, int j0, float lo, float hi, float inv_s) {
    float w = 0.0;
    for (int k = 0; k < 3; ++k) {
        float j = float(j0 + k);
        w += max(0.0, min(hi, j + 1.0) - max(lo, j)) * inv_s * tent(q, j0 + k);
    }
    return w;
}

// The composite runs 2x2 frame pixels per invocation (the node dispatches a quarter of the
// invocations): neighbouring pixels share most of their low texels, so each low texel is
// loaded once for the block instead of once per pixel (imageLoad dominates this pass on
// lavapipe). Per axis the block's two pixels start their spans at most one low texel apart
// (j0 grows by at most 2 per pixel since s < 2), so SPAN + 1 texels from the first pixel's
// first cover both; a texel outside one pixel's reach has weight exactly 0 there, so each
// pixel's sum is the single-pixel gather's, term for term, with exact zeros between.
void light_block(ivec2 p0, out vec3 l00, out vec3 l10, out vec3 l01, out vec3 l11) {
    vec2 s = vec2(pc.domain) / vec2(pc.size), inv_s = 1.0 / s;
    vec2 lo0 = vec2(p0) * s, lo1 = vec2(p0 + 1) * s;
    ivec2 j00 = ivec2(floor(lo0)), j01 = ivec2(floor(lo1));
    ivec2 first = (j00 - 3) >> 1;
    float wx0[SPAN_X + 1], wx1[SPAN_X + 1];
    int xs[SPAN_X + 1];
    for (int i = 0; i <= SPAN_X; ++i) {
        wx0[i] = pixel_weight(first.x + i, j00.x, lo0.x, lo0.x + s.x, inv_s.x);
        wx1[i] = pixel_weight(first.x + i, j01.x, lo1.x, lo1.x + s.x, inv_s.x);
        xs[i] = bloom_reflect(first.x + i, pc.low_size.x);
    }
    l00 = l10 = l01 = l11 = vec3(0.0);
    for (int j = 0; j <= SPAN_Y; ++j) {
        float wy0 = pixel_weight(first.y + j, j00.y, lo0.y, lo0.y + s.y, inv_s.y);
        float wy1 = pixel_weight(first.y + j, j01.y, lo1.y, lo1.y + s.y, inv_s.y);
        int row = bloom_reflect(first.y + j, pc.low_size.y);
        for (int i = 0; i <= SPAN_X; ++i) {
            vec3 v = load_low(ivec2(xs[i], row));
            l00 += (wx0[i] * wy0) * v;
            l10 += (wx1[i] * wy0) * v;
            l01 += (wx0[i] * wy1) * v;
            l11 += (wx1[i] * wy1) * v;
        }
    }
}

void composite_store(ivec2 p, vec3 light) {
    if (ag_outside(p, pc.size)) return;
    vec4 c = imageLoad(other, p);
    imageStore(dst, p, vec4(bloom_blend(bloom_clean(c.rgb), pc.b * light), bloom_clean_alpha(c.a)));
}
#endif

void main() {
#if COMPOSITE
    ivec2 p = 2 * ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, pc.size)) return;
    vec3 l00, l10, l01, l11;
    light_block(p, l00, l10, l01, l11);
    composite_store(p, l00);
    composite_store(p + ivec2(1, 0), l10);
    composite_store(p + ivec2(0, 1), l01);
    composite_store(p + ivec2(1, 1), l11);
#else
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, pc.size)) return;
    imageStore(dst, p, bloom_store_value(pc.a * imageLoad(other, p).rgb + pc.b * up(p), 1.0));
#endif
}
