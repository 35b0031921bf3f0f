#version 460
// Temporal anti-aliasing (passes/taa.cpp) after Karis 2014, "High Quality Temporal
// Supersampling" (SIGGRAPH course): each frame's jittered sample (engine/nodes/jitter.h) is
// blended into a history that is reprojected by the scene's motion, resampled with a
// Catmull-Rom filter and clipped to the current frame's neighbourhood.
//
// Working space: YCoCg of the colour weighted by 1 / (1 + luma) (Karis's anti-flicker
// weighting: blending these values and dividing by the weighted luma back out is exactly
// the 1/(1+L)-weighted mean of the linear samples, so one bright sub-pixel sample cannot
// dominate and flicker). Its luma lies in [0, 1), so every blend stays bounded.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "view.glsl"
#define AG_FRAME_BINDING 7
#include "frame.glsl"
// HAS_MOTION: the scene's motion is wired (else the image stands still); HAS_DEPTH: its
// depth is, for the disocclusion test and the front-most pixel's motion.
#ifndef HAS_MOTION
#define HAS_MOTION 0
#endif
#ifndef HAS_DEPTH
#define HAS_DEPTH 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_src_img) uniform readonly image2D src_img;
layout(binding = 1, AG_FMT_history_prev) uniform readonly image2D history_prev;
layout(binding = 2, AG_FMT_history_next) uniform writeonly image2D history_next;
layout(binding = 3, AG_FMT_dst_img) uniform writeonly image2D dst_img;
// The per-pixel standard deviation of the working-space samples the history has taken (rgb;
// fp16 holds a deviation of ~1e-3 to 11 bits, where its square would be subnormal).
layout(binding = 9, AG_FMT_variance_prev) uniform readonly image2D variance_prev;
layout(binding = 10, AG_FMT_variance_next) uniform writeonly image2D variance_next;
#if HAS_MOTION
layout(binding = 4, AG_FMT_motion_img) uniform readonly image2D motion_img;
#endif
#if HAS_DEPTH
layout(binding = 5, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 6, AG_FMT_depth_prev) uniform readonly image2D depth_prev;
layout(binding = 8, AG_FMT_depth_next) uniform writeonly image2D depth_next;
#endif
layout(push_constant) uniform Params {
    float feedback;        // the current frame's weight (Filament's 0.12)
    float clip_gamma;      // the variance box's half-width in standard deviations
    float depth_tolerance; // relative depth change that counts as a disocclusion
    float still_clip_gamma; // the box's half-width where nothing moves
    float temporal_gamma;   // the width, in the history's own standard deviations, that a
                            // still pixel's sample may lie from the history and keep it
} pc;

vec3 to_ycocg(vec3 c) {
    return vec3(0.25 * c.r + 0.5 * c.g + 0.25 * c.b, 0.5 * c.r - 0.5 * c.b,
                -0.25 * c.r + 0.5 * c.g - 0.25 * c.b);
}
vec3 from_ycocg(vec3 y) { return vec3(y.x + y.y - y.z, y.x + y.z, y.x - y.y - y.z); }

// Linear HDR -> the working space, and back. NaN -> 0 and the half range first
// (ag_sanitize): an intermediate can hold Inf, and the history must never.
vec3 weigh(vec3 c) {
    c = max(ag_sanitize(c), vec3(0.0));
    vec3 y = to_ycocg(c);
    return y / (1.0 + y.x);
}
vec3 unweigh(vec3 y) { return from_ycocg(y / max(1.0 - y.x, 1.0 / (1.0 + AG_HALF_MAX))); }

ivec2 clamp_px(ivec2 p, ivec2 size) { return clamp(p, ivec2(0), size - 1); }

// Catmull-Rom weights (Catmull & Rom 1974, B-spline family with B = 0, C = 0.5) of the four
// taps around a sample at fraction t past the second.
vec4 catmull_rom(float t) {
    float t2 = t * t, t3 = t2 * t;
    return vec4(-0.5 * t3 + t2 - 0.5 * t, 1.5 * t3 - 2.5 * t2 + 1.0, -1.5 * t3 + 2.0 * t2 + 0.5 * t,
                0.5 * t3 - 0.5 * t2);
}

// The history at image point q (pixel units, centres at + 0.5), a 4x4 Catmull-Rom resample
// of the working-space history; the edge texels repeat.
vec3 history_at(vec2 q, ivec2 size) {
    vec2 f = q - 0.5;
    ivec2 i0 = ivec2(floor(f));
    vec2 t = f - vec2(i0);
    vec4 wx = catmull_rom(t.x), wy = catmull_rom(t.y);
    vec3 sum = vec3(0.0);
    for (int j = 0; j < 4; ++j) {
        vec3 row = vec3(0.0);
        for (int i = 0; i < 4; ++i)
            row += wx[i] * imageLoad(history_prev, clamp_px(i0 + ivec2(i - 1, j - 1), size)).xyz;
        sum += wy[j] * row;
    }
    return sum;
}

// Karis's clip: the history moved toward the box's centre until it lies inside (a clamp
// per axis would change its hue; this keeps the direction).
vec3 clip_to_box(vec3 h, vec3 lo, vec3 hi) {
    vec3 c = 0.5 * (hi + lo), e = 0.5 * (hi - lo) + 1e-7;
    vec3 v = h - c;
    vec3 a = abs(v / e);
    float m = max(a.x, max(a.y, a.z));
    return m > 1.0 ? c + v / m : h;
}

#if HAS_DEPTH
float depth_at(ivec2 p) {
    float d = imageLoad(depth_img, p).r;
    return ag_is_sky(d) ? 1e10 : d; // NaN, zero, negative and Inf are the sky (view.glsl)
}
#endif

void main() {
    ivec2 size = imageSize(dst_img);
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, size)) return;

    // The 3x3 neighbourhood: its moments (Salvi 2016, "An Excursion in Temporal
    // Supersampling", GDC) and its min/max, in the working space; and the
    // front-most pixel, whose motion the pixel takes (Karis: an edge moves with the
    // foreground, so the silhouette's history is found).
    vec4 centre = imageLoad(src_img, p);
    vec3 cur = weigh(centre.rgb);
    vec3 m1 = vec3(0.0), m2 = vec3(0.0), lo = vec3(1e30), hi = vec3(-1e30);
    ivec2 front = p;
#if HAS_DEPTH
    float front_d = depth_at(p), back_d = front_d;
#endif
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            ivec2 q = clamp_px(p + ivec2(dx, dy), size);
            vec3 c = (dx == 0 && dy == 0) ? cur : weigh(imageLoad(src_img, q).rgb);
            m1 += c;
            m2 += c * c;
            lo = min(lo, c);
            hi = max(hi, c);
#if HAS_DEPTH
            float d = depth_at(q);
            back_d = max(back_d, d);
            if (d < front_d) {
                front_d = d;
                front = q;
            }
#endif
        }

#if HAS_MOTION
    vec2 motion = imageLoad(motion_img, front).xy;
#else
    vec2 motion = vec2(0.0);
#endif
    vec2 q = vec2(p) + 0.5 + motion; // where this surface was in the previous frame
    // The variance box. Moving (a pixel or more of motion), Salvi's: clip_gamma standard
    // deviations, no wider than the neighbourhood's own range. Still, the jitter alone
    // changes a pixel's samples, and one frame's 3x3 need not show what the others did (an
    // edge's far side, a sub-pixel line), so the box is still_clip_gamma wide and not cut
    // to the range; in between, the two are mixed by the motion's length.
    vec3 mu = m1 / 9.0, sigma = sqrt(max(m2 / 9.0 - mu * mu, vec3(0.0)));
    float still = 1.0 - clamp(length(motion), 0.0, 1.0);
    float g = mix(pc.clip_gamma, pc.still_clip_gamma, still);
    vec3 box_lo = mix(max(lo, mu - g * sigma), mu - g * sigma, still);
    vec3 box_hi = mix(min(hi, mu + g * sigma), mu + g * sigma, still);
    // History is rejected on the first frame or after a reset, for motion that is not a
    // number (NaN and Inf are sanitised to "no history"), off the image, and where the
    // depths this frame's 3x3 spans and those of the previous frame's 3x3 around q do not
    // meet within depth_tolerance: the surface here was hidden there (a disocclusion).
    // Ranges, not one depth each: the jitter moves an edge, or a sub-pixel-thin line, in and
    // out of a pixel from frame to frame, and a pixel-by-pixel test would reset it each time.
    bool valid = ag_frame.history_valid != 0u && all(lessThan(abs(motion), vec2(1e6))) &&
                 all(greaterThanEqual(q, vec2(0.0))) && all(lessThanEqual(q, vec2(size)));
#if HAS_DEPTH
    if (valid) {
        ivec2 b = ivec2(floor(q));
        float prev_lo = 1e30, prev_hi = 0.0;
        for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
                float dp = imageLoad(depth_prev, clamp_px(b + ivec2(i, j), size)).r;
                prev_lo = min(prev_lo, dp);
                prev_hi = max(prev_hi, dp);
            }
        valid = prev_lo <= back_d * (1.0 + pc.depth_tolerance) &&
                prev_hi >= front_d * (1.0 - pc.depth_tolerance);
    }
#endif

    // history.w counts the frames the history holds (0 after a reset): until 1 / (n + 1)
    // falls to the feedback, frames average uniformly, so a fresh history takes the mean of
    // the 8 jitter phases after 8 frames instead of an exponential tail of its first frame
    // (the first frame of a plain blend still weighs 0.88^15 = 15% after 16).
    //
    // A still pixel's box also spans the history's own spread: the samples it has taken
    // over the jitter phases have a variance (kept beside it, updated as West 1979's
    // weighted running variance, the temporal moments of Schied et al. 2017's SVGF), and a
    // history whose mean lies within temporal_gamma of its standard deviations of this
    // frame's sample is one this sample could belong to. Without it, a phase that misses a
    // sub-pixel feature shows a flat 3x3 (a box of width zero) and snaps the history to
    // itself. A real change (light, an image without motion) lies outside both and is
    // clipped, and the variance then grows by at most the clipped distance. Only pixels
    // moving less than a quarter pixel take it in full (none from 0.25 px on): along a
    // moving path it let a disoccluded pixel's new history ghost (measured on the orbit:
    // 0.0578 against 0.0523 there, docs/performance.md).
    vec3 result = cur, variance = vec3(0.0);
    float n = 0.0;
    if (valid) {
        ivec2 b = clamp_px(ivec2(floor(q)), size);
        vec3 h = history_at(q, size);
        vec3 sd_prev = max(imageLoad(variance_prev, b).rgb, vec3(0.0));
        float still_t = 1.0 - clamp(4.0 * length(motion), 0.0, 1.0);
        vec3 spread = still_t * pc.temporal_gamma * sd_prev;
        h = clip_to_box(h, min(box_lo, cur - spread), max(box_hi, cur + spread));
        n = imageLoad(history_prev, b).w;
        float a = max(pc.feedback, 1.0 / (n + 1.0));
        vec3 d = cur - h;
        result = mix(h, cur, a);
        variance = (1.0 - a) * (sd_prev * sd_prev + a * d * d);
    }
    imageStore(history_next, p, vec4(result, min(n + 1.0, 1024.0)));
    imageStore(variance_next, p, vec4(sqrt(variance), 0.0));
#if HAS_DEPTH
    imageStore(depth_next, p, vec4(depth_at(p)));
#endif
    float alpha = isnan(centre.a) ? 1.0 : clamp(centre.a, 0.0, 1.0);
    imageStore(dst_img, p, vec4(min(unweigh(result), vec3(AG_HALF_MAX)), alpha));
}
