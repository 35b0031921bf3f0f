#version 460
// One downsample of the bloom pyramid: Jimenez 2014, "Next Generation Post Processing in
// Call of Duty: Advanced Warfare" (SIGGRAPH course). Thirteen bilinear taps around the
// destination texel's centre, read as five overlapping 4x4 boxes: the inner box weighs 1/2,
// the four corner boxes 1/8 each. Every tap sits on a texel corner, so each is the exact
// mean of a 2x2 block and the whole filter is a fixed 6x6 kernel on the source texels.
//   FIRST 1         reads the node input (sanitise, threshold per pixel) through the stretch
//                   onto the pyramid's domain `domain` (see below); 2x2 texels an invocation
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

#if FIRST
// The footprint's six domain texels cover 6 / s frame pixels per axis; the node passes how
// many pixels that can touch (SPAN_X, SPAN_Y: 6 without a stretch, else ceil(6 / s) + 1).
// The loops have these constant bounds, so they unroll and every weight stays in a register.
#ifndef SPAN_X
#define SPAN_X 6
#endif
#ifndef SPAN_Y
#define SPAN_Y 6
#endif

// Weight of frame pixel x in a box of four domain texels starting at domain texel t0:
// 1/4 per texel times the texel's (stretched) overlap with the pixel, in closed form.
float box_weight(float x, float t0, float inv_s) {
    return max(0.0, min(x + 1.0, (t0 + 4.0) * inv_s) - max(x, t0 * inv_s)) * 0.25 / inv_s;
}

// The first level runs 2x2 destination texels per invocation (the node dispatches a quarter
// of the invocations): their footprints overlap, so each frame pixel is loaded and
// prefiltered once for the block, not once per texel (the loads and the threshold per
// load are what this pass costs on lavapipe). Per axis the two footprints start at most
// two frame pixels apart (2 / s <= 2), so SPAN + 2 pixels from the first one's cover both;
// box_weight is exact everywhere (0 outside a box). Separable: each row is first summed
// with the x weights of both texels' three boxes, then the rows with the y weights.
#define BX (SPAN_X + 2)
#define BY (SPAN_Y + 2)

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

// Box sums of one destination texel: the centred box, then (x, y) shifted by (-,-), (+,-),
// (-,+), (+,+).
struct Boxes {
    vec3 c0, mm, pm, mp, pp;
};

void add_row(inout Boxes o, float yc, float ym, float yp, vec3 rc, vec3 rm, vec3 rp) {
    o.c0 += yc * rc;
    o.mm += ym * rm;
    o.pm += ym * rp;
    o.mp += yp * rm;
    o.pp += yp * rp;
}

void down_first_block(ivec2 d0, out vec3 v00, out vec3 v10, out vec3 v01, out vec3 v11) {
    vec2 inv_s = vec2(pc.size) / vec2(pc.domain);
    ivec2 first = ivec2(floor(vec2(2 * d0 - 2) * inv_s));
    // Per axis and texel a of the block: the centred box starts at domain texel 2d-1, the
    // shifted ones at 2d-2, 2d.
    float xc0[BX], xm0[BX], xp0[BX], xc1[BX], xp1[BX]; // texel x+1's "-" box is xp0
    int xs[BX];
    for (int i = 0; i < BX; ++i) {
        float x = float(first.x + i);
        xc0[i] = box_weight(x, float(2 * d0.x - 1), inv_s.x);
        xm0[i] = box_weight(x, float(2 * d0.x - 2), inv_s.x);
        xp0[i] = box_weight(x, float(2 * d0.x), inv_s.x);
        xc1[i] = box_weight(x, float(2 * d0.x + 1), inv_s.x);
        xp1[i] = box_weight(x, float(2 * d0.x + 2), inv_s.x);
        xs[i] = bloom_reflect(first.x + i, pc.size.x);
    }
    Boxes b00 = Boxes(vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0));
    Boxes b10 = b00, b01 = b00, b11 = b00;
    for (int j = 0; j < BY; ++j) {
        float y = float(first.y + j);
        int row = bloom_reflect(first.y + j, pc.size.y);
        vec3 rc0 = vec3(0.0), rm0 = vec3(0.0), rp0 = vec3(0.0);
        vec3 rc1 = vec3(0.0), rp1 = vec3(0.0);
        for (int i = 0; i < BX; ++i) {
            vec3 v = bloom_prefilter(bloom_clean(load_src(ivec2(xs[i], row))), pc.threshold,
                                     pc.knee);
            rc0 += xc0[i] * v;
            rm0 += xm0[i] * v;
            rp0 += xp0[i] * v;
            rc1 += xc1[i] * v;
            rp1 += xp1[i] * v;
        }
        float yc0 = box_weight(y, float(2 * d0.y - 1), inv_s.y);
        float ym0 = box_weight(y, float(2 * d0.y - 2), inv_s.y);
        float yp0 = box_weight(y, float(2 * d0.y), inv_s.y);
        float yc1 = box_weight(y, float(2 * d0.y + 1), inv_s.y);
        float yp1 = box_weight(y, float(2 * d0.y + 2), inv_s.y);
        add_row(b00, yc0, ym0, yp0, rc0, rm0, rp0);
        add_row(b10, yc0, ym0, yp0, rc1, rp0, rp1);
        add_row(b01, yc1, yp0, yp1, rc0, rm0, rp0); // texel y+1: its "-" box starts at 2d
        add_row(b11, yc1, yp0, yp1, rc1, rp0, rp1);
    }
    v00 = karis_mix(b00.c0, b00.mm, b00.pm, b00.mp, b00.pp);
    v10 = karis_mix(b10.c0, b10.mm, b10.pm, b10.mp, b10.pp);
    v01 = karis_mix(b01.c0, b01.mm, b01.pm, b01.mp, b01.pp);
    v11 = karis_mix(b11.c0, b11.mm, b11.pm, b11.mp, b11.pp);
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

void store_if_inside(ivec2 d, vec3 v) {
    if (!ag_outside(d, imageSize(dst))) imageStore(dst, d, bloom_store_value(v, 1.0));
}

void main() {
#if FIRST
    ivec2 d0 = 2 * ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(d0, imageSize(dst))) return;
    vec3 v00, v10, v01, v11;
    down_first_block(d0, v00, v10, v01, v11);
    store_if_inside(d0, v00);
    store_if_inside(d0 + ivec2(1, 0), v10);
    store_if_inside(d0 + ivec2(0, 1), v01);
    store_if_inside(d0 + ivec2(1, 1), v11);
#else
    ivec2 d = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(d, imageSize(dst))) return;
    vec3 v;
#if KERNEL_LINEAR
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
#endif
}
