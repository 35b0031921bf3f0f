#pragma once
// Sub-pixel jitter for temporal anti-aliasing (Karis 2014, "High Quality Temporal
// Supersampling"): the Halton (2, 3) low-discrepancy sequence (Halton 1964), points 1..8,
// kJitterPhases = 8 phases, frame f takes point 1 + f mod 8. Offsets are in pixels, centred
// on the pixel: each axis minus the mean of its 8 points (x: 0.4453125, y: 0.5), so the 8
// phases average to the pixel centre exactly (centring on 0.5 would leave x 0.055 px off,
// a bias a converged history keeps) and every |j| < 0.5.
//
// The convention (FrameConstants::jitter_px, shaders/gbuffer.vert): the projection is
// offset so the image moves by +j pixels (x right, y down), gl_Position.xy += 2 j / size · w;
// pixel centre p + 0.5 then sees the unjittered image point p + 0.5 - j. A host that renders
// its own G-buffer applies the same offsets (jitter_for_frame) to its projection; who picks
// the offset of a frame: engine/frame_jitter.h.
#include <array>
#include <cstdint>

namespace ag::nodes {

inline constexpr uint32_t kJitterPhases = 8;

// The radical inverse of i in `base` (the Halton sequence's i-th coordinate), in [0, 1).
constexpr double radical_inverse(uint32_t base, uint32_t i) {
    double inv = 1.0 / base, f = inv, r = 0.0;
    for (; i > 0; i /= base, f *= inv)
        r += f * double(i % base);
    return r;
}

// The mean of the 8 points of one axis, which the offsets are centred on.
constexpr double jitter_centre(uint32_t base) {
    double sum = 0.0;
    for (uint32_t i = 1; i <= kJitterPhases; ++i)
        sum += radical_inverse(base, i);
    return sum / kJitterPhases;
}

// Frame `frame`'s offset in pixels (x, y), phase frame mod kJitterPhases.
constexpr std::array<float, 2> jitter_for_frame(uint64_t frame) {
    const uint32_t i = 1 + uint32_t(frame % kJitterPhases);
    return {float(radical_inverse(2, i) - jitter_centre(2)),
            float(radical_inverse(3, i) - jitter_centre(3))};
}

} // namespace ag::nodes
