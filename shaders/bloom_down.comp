#version 460
// One downsample of the bloom pyramid: Jimenez 2014, "Next Generation Post Processing in
// Call of Duty: Advanced Warfare" (SIGGRAPH course). Thirteen bilinear taps around the
// destination texel's centre, read as five overlapping 4x4 boxes: the inner box weighs 1/2,
// the four corner boxes 1/8 each. Every tap sits on a texel corner, so each is the exact
// mean of a 2x2 block and the whole filter is a fixed 6x6 kernel on the source texels.
//   FIRST 1         reads the node input (sanitise, threshold per pixel) through the stretch
//                   onto the pyramid's domain `domain` (see below)
//   KARIS 1         (FIRST only) weight each box by 1 / (1 + luma) (Karis' average): a lone
//                   firefly can no longer dominate the pyramid
//   KERNEL_LINEAR 1 the 13 bilinear taps away from the borders (the method as published);
//                   otherwise one imageLoad per texel, which lavapipe runs several times faster
// Energy: every level is exactly half the one above (a side of 1 stays 1), borders reflect
// (half-sample) and the kernel is symmetric; destination centres (odd source coordinates)
// map onto themselves under both reflections, so each source texel hands out exactly its
// share - nothing is lost or gained at any border. The frame itself is rarely a multiple of
// 2^levels: it is stretched onto the domain (top * 2^n texels per axis) by a box resample,
// domain texel t = the mean of the frame over [t, t+1) / s, s = domain / frame. That keeps
// both the energy and a flat field exactly (zero padding would keep only the energy and leave
// a step where the padding folds back; floor-sized levels keep neither).
#extension GL_GOOGLE_include_directive : require
#include "bloom.glsl"
#ifndef FIRST
#define FIRST 0
#endif
#ifndef KARIS
#define KARIS 0
#endif
#ifndef KERNEL_LINEAR
#define KERNEL_LINEAR 0
#endif
#if KERNEL_LINEAR && FIRST
#error "the first level thresholds per texel: it reads with imageLoad"
#endif
layout(local_size_x = 8, local_size_y = 8) in;
#if KERNEL_LINEAR
layout(binding = 0) uniform sampler2D src;
vec3 load_src(ivec2 q) { return texelFetch(src, q, 0).rgb; }
#else
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
vec3 load_src(ivec2 q) { return imageLoad(src, q).rgb; }
#endif
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    ivec2 size;   // the source (FIRST: the frame)
    ivec2 domain; // FIRST: the stretched domain the frame covers; otherwise = size
    float threshold, knee;
} pc;

// The three 4-texel boxes along one axis of the 6-texel footprint (source texels 2d-2 ..
// 2d+3): the centred one, and the ones shifted by -1 and +1.
const float kBoxC[6] = float[6](0.0, 0.25, 0.25, 0.25, 0.25, 0.0);
const float kBoxM[6] = float[6](0.25, 0.25, 0.25, 0.25, 0.0, 0.0);
const float kBoxP[6] = float[6](0.0, 0.0, 0.25, 0.25, 0.25, 0.25);

// FIRST: the footprint's six domain texels are 6 / s frame pixels; s >= 2/3 (the node keeps
// the stretch within [2/3, 3/2]), so at most 10 pixels per axis.
const int kSpan = 10;
struct Axis {
    int first, count;
    float c[kSpan], m[kSpan], p[kSpan]; // each box composed with the resample, per pixel
};

Axis axis_weights(int d, int frame, int domain) {
    Axis a;
    for (int i = 0; i < kSpan; ++i) a.c[i] = a.m[i] = a.p[i] = 0.0;
    float inv_s = float(frame) / float(domain), s = float(domain) / float(frame);
    a.first = int(floor(float(2 * d - 2) * inv_s));
    a.count = min(int(ceil(float(2 * d + 4) * inv_s)) - a.first, kSpan);
    for (int t = 0; t < 6; ++t) {
        // Domain texel 2d-2+t covers frame [t0, t1); weights s * overlap sum to 1.
        float t0 = float(2 * d - 2 + t) * inv_s, t1 = t0 + inv_s;
        for (int x = int(floor(t0)); float(x) < t1; ++x) {
            float w = s * (min(t1, float(x + 1)) - max(t0, float(x)));
            int i = x - a.first;
            if (w > 0.0 && i >= 0 && i < kSpan) {
                a.c[i] += kBoxC[t] * w;
                a.m[i] += kBoxM[t] * w;
                a.p[i] += kBoxP[t] * w;
            }
        }
    }
    return a;
}

#if FIRST
vec3 down_first(ivec2 d) {
    Axis ax = axis_weights(d.x, pc.size.x, pc.domain.x);
    Axis ay = axis_weights(d.y, pc.size.y, pc.domain.y);
    vec3 c0 = vec3(0.0), mm = vec3(0.0), pm = vec3(0.0), mp = vec3(0.0), pp = vec3(0.0);
    for (int j = 0; j < ay.count; ++j) {
        int y = bloom_reflect(ay.first + j, pc.size.y);
        for (int i = 0; i < ax.count; ++i) {
            ivec2 q = ivec2(bloom_reflect(ax.first + i, pc.size.x), y);
            vec3 v = bloom_prefilter(bloom_clean(load_src(q)), pc.threshold, pc.knee);
            c0 += (ax.c[i] * ay.c[j]) * v;
            mm += (ax.m[i] * ay.m[j]) * v;
            pm += (ax.p[i] * ay.m[j]) * v;
            mp += (ax.m[i] * ay.p[j]) * v;
            pp += (ax.p[i] * ay.p[j]) * v;
        }
    }
#if KARIS
    float w0 = 0.5 / (1.0 + ag_luminance(c0));
    float w1 = 0.125 / (1.0 + ag_luminance(mm)), w2 = 0.125 / (1.0 + ag_luminance(pm));
    float w3 = 0.125 / (1.0 + ag_luminance(mp)), w4 = 0.125 / (1.0 + ag_luminance(pp));
    return (w0 * c0 + w1 * mm + w2 * pm + w3 * mp + w4 * pp) / (w0 + w1 + w2 + w3 + w4);
#else
    return 0.5 * c0 + 0.125 * (mm + pm + mp + pp);
#endif
}
#endif

vec3 down_load(ivec2 d) {
    ivec2 origin = 2 * d - 2;
    vec3 sum = vec3(0.0);
    for (int j = 0; j < 6; ++j) {
        float sj = kBoxM[j] + kBoxP[j];
        int y = bloom_reflect(origin.y + j, pc.size.y);
        for (int i = 0; i < 6; ++i) {
            float w = 0.5 * kBoxC[i] * kBoxC[j] + 0.125 * (kBoxM[i] + kBoxP[i]) * sj;
            sum += w * load_src(ivec2(bloom_reflect(origin.x + i, pc.size.x), y));
        }
    }
    return sum;
}

void main() {
    ivec2 d = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(d, imageSize(dst))) return;
    vec3 v;
#if FIRST
    v = down_first(d);
#elif KERNEL_LINEAR
    ivec2 origin = 2 * d - 2;
    if (all(greaterThanEqual(origin, ivec2(0))) && all(lessThan(origin + 5, pc.size))) {
        vec2 inv = 1.0 / vec2(pc.size), c = vec2(2 * d + 1);
        v = 0.125 * (texture(src, c * inv).rgb + texture(src, (c + vec2(-1, -1)) * inv).rgb +
                     texture(src, (c + vec2(1, -1)) * inv).rgb +
                     texture(src, (c + vec2(-1, 1)) * inv).rgb +
                     texture(src, (c + vec2(1, 1)) * inv).rgb);
        v += 0.0625 * (texture(src, (c + vec2(-2, 0)) * inv).rgb +
                       texture(src, (c + vec2(2, 0)) * inv).rgb +
                       texture(src, (c + vec2(0, -2)) * inv).rgb +
                       texture(src, (c + vec2(0, 2)) * inv).rgb);
        v += 0.03125 * (texture(src, (c + vec2(-2, -2)) * inv).rgb +
                        texture(src, (c + vec2(2, -2)) * inv).rgb +
                        texture(src, (c + vec2(-2, 2)) * inv).rgb +
                        texture(src, (c + vec2(2, 2)) * inv).rgb);
    } else {
        v = down_load(d);
    }
#else
    v = down_load(d);
#endif
    imageStore(dst, d, bloom_store_value(v, 1.0));
}
