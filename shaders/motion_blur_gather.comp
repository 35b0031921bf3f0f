#version 460
// motion_blur: the reconstruction filter of McGuire, Hennessy, Bukowski & Osman 2012 ("A
// Reconstruction Filter for Plausible Motion Blur", I3D). Each pixel X gathers SAMPLES
// pixels Y along its tile neighbourhood's dominant blur vector vN, at t in (-1, 1) (the
// shutter is centred on the frame, so the blur reaches both ways), with per-pixel jittered
// offsets. Each Y counts by how its blur and X's overlap:
//   - Y in front of X (soft depth compare) and Y's own blur reaching X: Y smears over X;
//   - Y behind X and X's blur reaching Y: X's blur reveals the background Y;
//   - both blurring alike (cylinders): both spread over each other (a uniformly moving
//     surface);
// X itself weighs 1 / |V[X]|. Tiles with no blur (|vN| <= half a pixel) copy X as it is,
// so a still background stays sharp.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "view.glsl"
#include "motion_blur.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_color_img) uniform readonly image2D color_img;
layout(binding = 1, AG_FMT_motion_img) uniform readonly image2D motion_img;
layout(binding = 2, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 3, AG_FMT_neighbor_img) uniform readonly image2D neighbor_img;
layout(binding = 4, AG_FMT_out_img) uniform writeonly image2D out_img;
layout(push_constant) uniform Push {
    float half_shutter;
    float max_radius;
    float soft_depth;
    int tile;
} pc;

#ifndef SAMPLES
#define SAMPLES 15
#endif

// The paper's floor on a blur radius: half a pixel (no division by zero, and a still pixel
// covers itself).
const float kMinRadius = 0.5;

// Planar depth in metres; the sky (NaN, Inf, <= 0, >= 1e9) is 1e9, finite, so the soft
// compare of sky with sky is 1, not NaN.
float depth_at(ivec2 q) {
    float d = imageLoad(depth_img, q).r;
    return ag_is_sky(d) ? AG_SKY_DEPTH : d;
}

// How much a surface at depth za lies in front of one at zb: 1 when nearer or level, down
// to 0 soft_depth metres behind (the paper's softDepthCompare).
float in_front(float za, float zb) { return clamp(1.0 - (za - zb) / pc.soft_depth, 0.0, 1.0); }
// A blur of radius r reaching distance d: the cone fades with d, the cylinder is flat
// with soft edges (the paper's cone and cylinder).
float cone(float d, float r) { return clamp(1.0 - d / r, 0.0, 1.0); }
float cylinder(float d, float r) { return 1.0 - smoothstep(0.95 * r, 1.05 * r, d); }

// Interleaved gradient noise (Jimenez 2014, "Next Generation Post Processing in Call of
// Duty: Advanced Warfare"), in [-0.5, 0.5): neighbours' offsets differ, so the banding of
// few samples turns into fine noise. A function of the pixel alone: frames and shards
// reproduce.
float jitter(ivec2 p) {
    return fract(52.9829189 * fract(dot(vec2(p), vec2(0.06711056, 0.00583715)))) - 0.5;
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(out_img);
    if (ag_outside(p, size)) return;
    vec4 cx = imageLoad(color_img, p);
    vec2 vn = imageLoad(neighbor_img, p / pc.tile).xy;
    if (length(vn) <= kMinRadius + 1e-3) {
        imageStore(out_img, p, cx);
        return;
    }
    float rx = max(length(ag_mb_velocity(imageLoad(motion_img, p), pc.half_shutter,
                                         pc.max_radius)),
                   kMinRadius);
    float zx = depth_at(p);
    float weight = 1.0 / rx;
    vec4 sum = cx * weight;
    float j = jitter(p);
    for (int i = 0; i < SAMPLES; ++i) {
        // An odd count's middle sample would be X again: X has its own weight.
        if (SAMPLES % 2 == 1 && i == (SAMPLES - 1) / 2) continue;
        float t = mix(-1.0, 1.0, (float(i) + j + 1.0) / float(SAMPLES + 1));
        ivec2 y = clamp(ivec2(floor(vec2(p) + 0.5 + vn * t)), ivec2(0), size - 1);
        float d = length(vec2(y - p));
        float ry = max(length(ag_mb_velocity(imageLoad(motion_img, y), pc.half_shutter,
                                             pc.max_radius)),
                       kMinRadius);
        float zy = depth_at(y);
        float a = in_front(zy, zx) * cone(d, ry) + in_front(zx, zy) * cone(d, rx) +
                  cylinder(d, ry) * cylinder(d, rx) * 2.0;
        weight += a;
        sum += a * imageLoad(color_img, y);
    }
    imageStore(out_img, p, sum / weight);
}
