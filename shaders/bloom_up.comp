#version 460
// One upsample of the bloom pyramid (Jimenez 2014): a 3x3 tent ([1 2 1] x [1 2 1] / 16)
// of bilinear taps one low-resolution texel apart, around the high-resolution texel centre.
// Progressive accumulation keeps a running weighted mean, so no store can overflow half:
//   dst = a * mix + b * up(low)          (a = w_k / S_k, b = S_k+1 / S_k)
//   COMPOSITE 1: dst = blend(base, b * light) at full resolution, where the light is the
//   upsample onto the pyramid's stretched domain (`domain`, see bloom_down.comp) resampled
//   back onto the frame: pixel x = mean of the domain over [x s, (x+1) s), s = domain / frame;
//   one invocation per 2x2 frame pixels (light_block).
//   PRE_TENT 1 (level 1 of a pyramid of 2 or more levels): dst = tent(a * mix + b * up(low)),
//   the level with the composite's tent already applied, 2x2 texels per invocation
//   (up_tent_block); the composite then needs only a bilinear step (see light_block).
//   BLOCK 1 (the other levels, loads kernel): 2x2 texels per invocation (up_block).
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
#ifndef PRE_TENT
#define PRE_TENT 0
#endif
#ifndef BLOCK
#define BLOCK 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
#if KERNEL_LINEAR
layout(binding = 0) uniform sampler2D low;
vec3 load_low(ivec2 q) { return texelFetch(low, q, 0).rgb; }
#else
layout(binding = 0, AG_FMT_low) uniform readonly image2D low;
vec3 load_low(ivec2 q) { return imageLoad(low, q).rgb; }
#endif
// COMPOSITE: the node input; otherwise this level's downsample.
layout(binding = 1, AG_FMT_other) uniform readonly image2D other;
layout(binding = 2, AG_FMT_dst) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    ivec2 low_size;
    ivec2 size;   // the destination image
    ivec2 domain; // COMPOSITE: the stretched domain the low level halves; otherwise = size
    float a, b;
} pc;

const float kEven[4] = float[4](1.0 / 16.0, 5.0 / 16.0, 7.0 / 16.0, 3.0 / 16.0);
const float kOdd[4] = float[4](3.0 / 16.0, 7.0 / 16.0, 5.0 / 16.0, 1.0 / 16.0);

// The tent upsample as one kernel: high texel j takes low texel q with weight
// (8 - |2(2q - j) + 1|) / 16 (the [1 5 7 3] / 16 and [3 7 5 1] / 16 below).
float tent(int q, int j) { return max(0.0, 8.0 - abs(float(4 * q - 2 * j + 1))) * (1.0 / 16.0); }

// The same tent as a 3x3 [1 2 1] / 4 blur at low resolution followed by a bilinear 2x
// upsample: high texel j takes blurred low texel q with weight (4 - |2j - 4q - 1|) / 4 (3/4 on
// the nearer, 1/4 on the other neighbour). Both are symmetric and the borders reflect
// half-sample at both resolutions, so the factorisation is exact at the borders too.
float bilinear_up(int q, int j) { return max(0.0, 4.0 - abs(float(2 * j - 4 * q - 1))) * 0.25; }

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

#if !COMPOSITE
// This level's own share, a * its downsample: glow's levels of weight 0 (a = 0, the same for
// every invocation) skip the load; the stored levels are finite, so the sum is unchanged.
vec3 own(ivec2 p) { return pc.a != 0.0 ? pc.a * imageLoad(other, p).rgb : vec3(0.0); }
#endif

#if BLOCK
// 2x2 texels per invocation: high texels 2n (low texels n-2 .. n+1) and 2n+1 (n-1 .. n+2)
// read the 5x5 low texels n-2 .. n+2 once for the block (tent is 0 outside a texel's reach).
void up_block(ivec2 n) {
    ivec2 n2 = 2 * n;
    vec3 s00 = vec3(0.0), s10 = vec3(0.0), s01 = vec3(0.0), s11 = vec3(0.0);
    for (int r = 0; r < 5; ++r) {
        int qy = n.y - 2 + r, row = bloom_reflect(qy, pc.low_size.y);
        vec3 h0 = vec3(0.0), h1 = vec3(0.0);
        for (int c = 0; c < 5; ++c) {
            int qx = n.x - 2 + c;
            vec3 v = load_low(ivec2(bloom_reflect(qx, pc.low_size.x), row));
            h0 += tent(qx, n2.x) * v;
            h1 += tent(qx, n2.x + 1) * v;
        }
        float w0 = tent(qy, n2.y), w1 = tent(qy, n2.y + 1);
        s00 += w0 * h0;
        s10 += w0 * h1;
        s01 += w1 * h0;
        s11 += w1 * h1;
    }
    vec3 s[4] = vec3[4](s00, s10, s01, s11);
    for (int k = 0; k < 4; ++k) {
        ivec2 d = n2 + ivec2(k & 1, k >> 1);
        if (!ag_outside(d, pc.size))
            imageStore(dst, d, bloom_store_value(own(d) + pc.b * s[k], 1.0));
    }
}
#endif

#if PRE_TENT && !COMPOSITE
// Level 1 with the composite's [1 2 1] / 4 blur applied (the tent's first factor, see
// bilinear_up): the composite's full-resolution gather shrinks from the tent's 4x4 (5x5 with a
// stretch) low texels per pixel to the bilinear step's 2x2 (3x3), at the price of this blur at
// half resolution. 2x2 output texels per invocation: they need level 1 at the 4x4 texels
// n2-1 .. n2+2 (reflected into the image), whose upsamples read the low texels n-2 .. n+2
// (5x5; the tent is exact, 0 outside a texel's reach), each loaded once for the block.
void up_tent_block(ivec2 n) {
    ivec2 n2 = 2 * n;
    int ly[4], lx[4];
    for (int i = 0; i < 4; ++i) {
        lx[i] = bloom_reflect(n2.x - 1 + i, pc.size.x);
        ly[i] = bloom_reflect(n2.y - 1 + i, pc.size.y);
    }
    // Rows of the low level, each upsampled along x onto the four level-1 columns.
    vec3 h[5][4];
    for (int r = 0; r < 5; ++r) {
        int row = bloom_reflect(n.y - 2 + r, pc.low_size.y);
        for (int i = 0; i < 4; ++i)
            h[r][i] = vec3(0.0);
        for (int c = 0; c < 5; ++c) {
            int q = n.x - 2 + c;
            vec3 v = load_low(ivec2(bloom_reflect(q, pc.low_size.x), row));
            for (int i = 0; i < 4; ++i)
                h[r][i] += tent(q, lx[i]) * v;
        }
    }
    // Level 1 (this level's downsample plus the upsample) at the 4x4 texels, blurred along x
    // into the two output columns as it goes.
    vec3 bx[4][2];
    for (int j = 0; j < 4; ++j) {
        vec3 l[4];
        for (int i = 0; i < 4; ++i) {
            vec3 u = vec3(0.0);
            for (int r = 0; r < 5; ++r)
                u += tent(n.y - 2 + r, ly[j]) * h[r][i];
            l[i] = own(ivec2(lx[i], ly[j])) + pc.b * u;
        }
        bx[j][0] = 0.25 * (l[0] + l[2]) + 0.5 * l[1];
        bx[j][1] = 0.25 * (l[1] + l[3]) + 0.5 * l[2];
    }
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
            ivec2 d = n2 + ivec2(a, b);
            vec3 t = 0.25 * (bx[b][a] + bx[b + 2][a]) + 0.5 * bx[b + 1][a];
            if (!ag_outside(d, pc.size)) imageStore(dst, d, bloom_store_value(t, 1.0));
        }
}
#endif

#if COMPOSITE
// Frame pixel x covers the domain texels [x s, (x+1) s), s = domain / frame < 2, so at most
// three of them, whose tents reach 5 low texels (SPAN_X, SPAN_Y: 4 without a stretch, else
// 5); with PRE_TENT the low level is already blurred and the bilinear step reaches 3 texels
// (2 without a stretch). Constant loop bounds: everything unrolls into registers.
#if PRE_TENT
float up_weight(int q, int j) { return bilinear_up(q, j); }
#define FIRST_REACH 1 // the lowest low texel domain texel j reaches is (j - FIRST_REACH) >> 1
#else
float up_weight(int q, int j) { return tent(q, j); }
#define FIRST_REACH 3
#endif
#ifndef SPAN_X
#define SPAN_X 4
#endif
#ifndef SPAN_Y
#define SPAN_Y 4
#endif


// Weight of low texel q for frame pixel x: its tent weights over the covered domain texels,
// each times the fraction of the pixel it covers.
float pixel_weight(int q, int j0, float lo, float hi, float inv_s) {
    float w = 0.0;
    for (int k = 0; k < 3; ++k) {
        float j = float(j0 + k);
        w += max(0.0, min(hi, j + 1.0) - max(lo, j)) * inv_s * up_weight(q, j0 + k);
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
// An axis without a stretch (s = 1) from the pre-blurred level: the pair's pixels 2m, 2m+1
// take low texels m-1, m, m+1 with the bilinear step's constant weights.
#define PLAIN_X (PRE_TENT && SPAN_X == 2)
#define PLAIN_Y (PRE_TENT && SPAN_Y == 2)
const float kPlain0[3] = float[3](0.25, 0.75, 0.0), kPlain1[3] = float[3](0.0, 0.75, 0.25);

void light_block(ivec2 p0, out vec3 l00, out vec3 l10, out vec3 l01, out vec3 l11) {
    vec2 s = vec2(pc.domain) / vec2(pc.size), inv_s = 1.0 / s;
    vec2 lo0 = vec2(p0) * s, lo1 = vec2(p0 + 1) * s;
    ivec2 j00 = ivec2(floor(lo0)), j01 = ivec2(floor(lo1));
    ivec2 first = (j00 - FIRST_REACH) >> 1;
    float wx0[SPAN_X + 1], wx1[SPAN_X + 1];
    int xs[SPAN_X + 1];
    for (int i = 0; i <= SPAN_X; ++i) {
#if PLAIN_X
        wx0[i] = kPlain0[i];
        wx1[i] = kPlain1[i];
#else
        wx0[i] = pixel_weight(first.x + i, j00.x, lo0.x, lo0.x + s.x, inv_s.x);
        wx1[i] = pixel_weight(first.x + i, j01.x, lo1.x, lo1.x + s.x, inv_s.x);
#endif
        xs[i] = bloom_reflect(first.x + i, pc.low_size.x);
    }
    l00 = l10 = l01 = l11 = vec3(0.0);
    // Separable: each row along x for both columns of the pair, then the rows along y.
    for (int j = 0; j <= SPAN_Y; ++j) {
#if PLAIN_Y
        float wy0 = kPlain0[j], wy1 = kPlain1[j];
#else
        float wy0 = pixel_weight(first.y + j, j00.y, lo0.y, lo0.y + s.y, inv_s.y);
        float wy1 = pixel_weight(first.y + j, j01.y, lo1.y, lo1.y + s.y, inv_s.y);
#endif
        int row = bloom_reflect(first.y + j, pc.low_size.y);
        vec3 h0 = vec3(0.0), h1 = vec3(0.0);
        for (int i = 0; i <= SPAN_X; ++i) {
            vec3 v = load_low(ivec2(xs[i], row));
            h0 += wx0[i] * v;
            h1 += wx1[i] * v;
        }
        l00 += wy0 * h0;
        l10 += wy0 * h1;
        l01 += wy1 * h0;
        l11 += wy1 * h1;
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
#elif PRE_TENT
    ivec2 n = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(2 * n, pc.size)) return;
    up_tent_block(n);
#elif BLOCK
    ivec2 n = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(2 * n, pc.size)) return;
    up_block(n);
#else
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, pc.size)) return;
    imageStore(dst, p, bloom_store_value(own(p) + pc.b * up(p), 1.0));
#endif
}
