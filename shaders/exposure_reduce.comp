#version 460
// Metering, step 2 (one invocation): the metered mean log2 luminance, from the histogram's
// percentile window (HISTOGRAM) or from the log-average partial sums, → EV100 → the
// exposure scale the apply pass reads.
//
// Histogram: the mean of the bins between the low and the high percentile of the weighted
// count (Unreal's and Unity's "filtering" window), partial bins counted in part, each bin
// at its centre: a bin is (max - min) / 256 stops wide, so the result is within half a bin
// of the exact percentile mean of the same image.
//
// EV100 = log2(L * 100 / 12.5) (the reflected-light meter equation, K = 12.5; Lagarde &
// de Rousiers 2014), clamped to [min_ev, max_ev]; the scale maps the luminance of that
// EV100 to `key` (0.18 = middle grey), times 2^compensation_ev.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 1) in;
#ifdef HISTOGRAM
layout(std430, binding = 0) readonly buffer Histogram { uint bins[256]; } histogram;
#else
layout(std430, binding = 0) readonly buffer Partials { vec2 sums[]; } partials;
#endif
layout(std430, binding = 1) writeonly buffer Result {
    float scale;        // what exposure_apply multiplies by
    float ev100;        // after the clamp
    float metered_log2; // mean log2 luminance before the clamp
    float weight;       // total metering weight (fixed point for the histogram)
} result;
layout(push_constant) uniform Params {
    float min_log2, bin_width; // histogram range
    float low, high;           // percentile window, fractions
    float log2_key;            // log2(key) + compensation_ev
    float min_ev, max_ev;
    uint partial_count;
    float speed_up, speed_down; // ADAPT
} pc;
#ifdef ADAPT
// The adapted EV100: last frame's (history, zeros before the first frame) and this one's.
layout(std430, binding = 2) readonly buffer Prev { float ev100; } prev;
layout(std430, binding = 3) writeonly buffer Next { float ev100; } next;
#define AG_FRAME_BINDING 4
#include "frame.glsl"
#endif

// Temporal adaptation (ADAPT; the adapted EV100 is a history buffer): moves the current
// EV100 towards the metered one by the fraction 1 - 2^(-dt * speed) per frame, so n frames
// of dt/n adapt exactly as far as one frame of dt (frame-rate independent); speed_up when
// the scene gets brighter (target above current), speed_down when it gets darker, in
// halvings of the remaining gap per second. Mirrors ag::nodes::exposure_adapt_ev (CPU,
// unit-tested). A single image has no history: it uses the converged value.
float ag_adapt_ev(float current, float target, float dt_s, float speed_up, float speed_down) {
    float speed = target > current ? speed_up : speed_down;
    return current + (target - current) * (1.0 - exp2(-dt_s * speed));
}

void main() {
    float mean_log2 = pc.min_log2, total = 0.0;
#ifdef HISTOGRAM
    for (uint b = 0u; b < 256u; ++b)
        total += float(histogram.bins[b]);
    const float lo = total * pc.low, hi = total * pc.high;
    float cum = 0.0, sum = 0.0, wsum = 0.0;
    for (uint b = 0u; b < 256u; ++b) {
        const float c = float(histogram.bins[b]);
        const float inside = min(cum + c, hi) - max(cum, lo);
        if (inside > 0.0) {
            sum += inside * (pc.min_log2 + (float(b) + 0.5) * pc.bin_width);
            wsum += inside;
        }
        cum += c;
    }
    // An empty window (no weight at all) meters as black, the darkest the range allows.
    if (wsum > 0.0) mean_log2 = sum / wsum;
#else
    float sum = 0.0;
    for (uint g = 0u; g < pc.partial_count; ++g) {
        sum += partials.sums[g].x;
        total += partials.sums[g].y;
    }
    if (total > 0.0) mean_log2 = sum / total * 1.4426950408889634; // ln → log2
#endif
    const float metered_ev = mean_log2 + 3.0; // log2(100 / 12.5)
    const float target_ev = min(max(metered_ev, pc.min_ev), pc.max_ev);
#ifdef ADAPT
    // No history yet (the first frame, a single image): start converged.
    const float ev100 = ag_frame.history_valid != 0u
                            ? ag_adapt_ev(prev.ev100, target_ev, ag_frame.dt_s, pc.speed_up,
                                          pc.speed_down)
                            : target_ev;
    next.ev100 = ev100;
#else
    const float ev100 = target_ev;
#endif
    result.scale = exp2(pc.log2_key - (ev100 - 3.0));
    result.ev100 = ev100;
    result.metered_log2 = mean_log2;
    result.weight = total;
}
