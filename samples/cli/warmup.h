#pragma once
// Warm-up frames for a shard of a sequence: a temporal node (trail, eye adaptation) carries
// history from frame to frame, so a shard that starts cold differs from a single run that
// arrived at that frame warm. Rendering W frames before the shard's first (and writing
// none of them) brings the history within tolerance; W is computed from the nodes'
// parameters and dt = step / fps.
#include "engine/config/config.h"

#include <cstdint>
#include <string>
#include <vector>

namespace ag::cli {

struct WarmUp {
    int64_t frames = 0;               // the most any node needs
    std::vector<std::string> reasons; // one line per temporal node
};

// Tolerance: each temporal node's remaining difference must fall below half an 8-bit code
// of the display output, so two nodes in series stay within one code:
//   trail: the history's gap shrinks by (1 - a) per frame, a = 1 - (1 - alpha)^(60 dt).
//     The trail runs on linear HDR: its history is a mix of the frames it saw, which are
//     half floats (the graph's input is sanitised to [0, 65504], the images between nodes
//     are rgba16f), so the gap starts at up to kTrailGap. What follows the trail (exposure,
//     a tone curve, the display encoding) may magnify a linear difference: by at most
//     kTailGain, taken as 2^16 (10 EV of gain, a tone curve's slope of 4 and sRGB's 12.92
//     make 2^15.7; a pure 1/2.2 power, Hoelder-continuous rather than Lipschitz, moves by
//     at most d^(1/2.2) = 3.7e-4 for the d = 3e-8 this leaves, under a fifth of a code).
//     W is the least k with kTrailGap (1 - a)^k <= 0.5/255 / kTailGain. (Taking the gap as
//     at most 1, display-referred, missed by 3-4 codes on a 50x highlight, issue 29.)
//   exposure (auto, progressive): the EV gap shrinks by 2^(-dt speed) per frame, speed the
//     slower of speed_up and speed_down; from a gap of kExposureGapEv (a cut from interior
//     to daylight) to below log2(1 + 0.5/255) EV, half a code at white.
//   taa (shaders/taa.comp): its history lives in the 1/(1 + luma)-weighted YCoCg space,
//     luma in [0, 1), so a cold and a warm history differ by at most 1 there; both are
//     clipped to the same frame's box (toward its centre: taken as not widening the gap,
//     which the shard test checks) and blended with the same frame, so the gap shrinks by
//     (1 - feedback) per frame, whatever dt. Back in linear light a gap d grows by the inverse
//     weighting's slope 1 / (1 - luma)^2 (2^16 at a linear luma of 255) and the tail's; kTailGain
//     stands for both (a highlight above 255 in front of a steep tail may keep a code of
//     difference). W is the least k with (1 - feedback)^k <= 0.5/255 / kTailGain: 136 frames at the
//     default 0.12. (The CLI's sequences are EXR frames, which nothing jitters.)
// Nodes without history (film grain is seeded per frame, not carried) need none.
inline constexpr double kExposureGapEv = 10.0;
inline constexpr double kTrailGap = 65504.0;
inline constexpr double kTailGain = 65536.0;
WarmUp warm_up_frames(const config::GraphConfig& config, double dt_s);

} // namespace ag::cli
