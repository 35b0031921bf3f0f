#version 460
// One downsample of the bloom pyramid: Jimenez 2014, "Next Generation Post Processing in
// Call of Duty: Advanced Warfare" (SIGGRAPH course). Thirteen bilinear taps around the
// destination texel's centre, read as five overlapping 4x4 boxes: the inner box weighs 1/2,
// the four corner boxes 1/8 each. Every tap sits on a texel corner, so each is the exact
// mean of a 2x2 block and the whole filter is a fixed 6x6 kernel on the source texels.
//   FIRST 1         reads the node input (sanitise, threshold per pixel) through the stretch
//                   onto the pyramid's domain `domain` (see below); BLOCK x BLOCK texels an
//                   invocation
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
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
vec3 load_src(ivec2 q) { return imageLoad(src, q).rgb; }
#endif
layout(binding = 1, AG_FMT_dst) uniform writeonly image2D dst;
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

#if !KERNEL_LINEAR
// The loads kernel runs BLOCK x BLOCK destination texels per invocation (the node dispatches
// 1/BLOCK^2 of the invocations): their footprints overlap, so each frame pixel is loaded and
// prefiltered once for the block, not once per texel (the loads and the threshold per load
// are what this pass costs on lavapipe). The block's footprint is 2 BLOCK + 4 domain texels
// per axis; the node passes how many frame pixels that can touch (SPAN_X, SPAN_Y: 2 BLOCK + 4
// without a stretch, else ceil((2 BLOCK + 4) / s) + 1), constant loop bounds, so the loops
// unroll and every weight stays in a register. box_weight is exact everywhere (0 outside a
// box), so a pixel outside one texel's reach adds exactly 0 to it.
#ifndef BLOCK
#define BLOCK 2
#endif
#ifndef SPAN_X
#define SPAN_X (2 * BLOCK + 4)
#endif
#ifndef SPAN_Y
#define SPAN_Y (2 * BLOCK + 4)
#endif
// Destination texel d uses the boxes of four domain texels starting at 2d-2 ("-"), 2d-1
// (centred) and 2d ("+"): along an axis the block's texels share 2 BLOCK + 1 box starts,
// 2 d0 - 2 + b for b = 0 .. 2 BLOCK; texel a's are b = 2a, 2a + 1, 2a + 2.
#define NB (2 * BLOCK + 1)

// Weight of frame pixel x in a box of four domain texels starting at domain texel t0:
// 1/4 per texel times the texel's (stretched) overlap with the pixel, in closed form.
float box_weight(float x, float t0, float inv_s) {
    return max(0.0, min(x + 1.0, (t0 + 4.0) * inv_s) - max(x, t0 * inv_s)) * 0.25 / inv_s;
}

vec3 karis_mix(vec3 c0, vec3 mm, vec3 pm, vec3 mp, vec3 pp) {
#if KARIS
    float w0 = 0.5 / (1.0 + ag_luminance(c0));
    float w1 = 0.125 / (1.0 + ag_luminance(mm)), w2 = 0.125 / (1.0 + ag_luminance(pm));
    float w3 = 0.125 / (1.0 + ag_luminance(mp)), w4 = 0.125 / (1.0 + ag_luminance(pp));
    return (w0 * c0 + w1 * mm + w2 * pm + w3 * mp + w4 * pp) / (w0 + w1 + w2 + w3 + w4);
#else
    return 0.5 * c0 + 0.125 * (mm + pm + mp + pp);
#endif
}

// Separable: each row is summed with the x weights of the NB boxes, then the rows into the
// 2D box sums a texel uses - (odd, odd) starts for the centred boxes, (even, even) ones for
// the four shifted ones; the other parities are never needed.
void down_block(ivec2 d0) {
    vec2 inv_s = vec2(pc.size) / vec2(pc.domain);
    ivec2 first = ivec2(floor(vec2(2 * d0 - 2) * inv_s));
    float xw[NB][SPAN_X];
    int xs[SPAN_X];
    for (int i = 0; i < SPAN_X; ++i) {
        float x = float(first.x + i);
        for (int b = 0; b < NB; ++b)
            xw[b][i] = box_weight(x, float(2 * d0.x - 2 + b), inv_s.x);
        xs[i] = bloom_reflect(first.x + i, pc.size.x);
    }
    vec3 odd[BLOCK][BLOCK], even[BLOCK + 1][BLOCK + 1];
    for (int b = 0; b < BLOCK; ++b)
        for (int a = 0; a < BLOCK; ++a)
            odd[b][a] = vec3(0.0);
    for (int b = 0; b <= BLOCK; ++b)
        for (int a = 0; a <= BLOCK; ++a)
            even[b][a] = vec3(0.0);
    for (int j = 0; j < SPAN_Y; ++j) {
        float y = float(first.y + j);
        int row = bloom_reflect(first.y + j, pc.size.y);
        vec3 r[NB];
        for (int b = 0; b < NB; ++b)
            r[b] = vec3(0.0);
        for (int i = 0; i < SPAN_X; ++i) {
#if FIRST
            vec3 v = bloom_prefilter(bloom_clean(load_src(ivec2(xs[i], row))), pc.threshold,
                                     pc.knee);
#else
            vec3 v = load_src(ivec2(xs[i], row));
#endif
            for (int b = 0; b < NB; ++b)
                r[b] += xw[b][i] * v;
        }
        for (int b = 0; b <= BLOCK; ++b) {
            float we = box_weight(y, float(2 * d0.y - 2 + 2 * b), inv_s.y);
            for (int a = 0; a <= BLOCK; ++a)
                even[b][a] += we * r[2 * a];
            if (b == BLOCK) break;
            float wo = box_weight(y, float(2 * d0.y - 1 + 2 * b), inv_s.y);
            for (int a = 0; a < BLOCK; ++a)
                odd[b][a] += wo * r[2 * a + 1];
        }
    }
    for (int b = 0; b < BLOCK; ++b)
        for (int a = 0; a < BLOCK; ++a) {
            ivec2 d = d0 + ivec2(a, b);
            if (ag_outside(d, imageSize(dst))) continue;
            vec3 v = karis_mix(odd[b][a], even[b][a], even[b][a + 1], even[b + 1][a],
                               even[b + 1][a + 1]);
            imageStore(dst, d, bloom_store_value(v, 1.0));
        }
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
#if !KERNEL_LINEAR
    ivec2 d0 = BLOCK * ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(d0, imageSize(dst))) return;
    down_block(d0);
#else
    ivec2 d = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(d, imageSize(dst))) return;
    vec3 v;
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
    imageStore(dst, d, bloom_store_value(v, 1.0));
#endif
}
