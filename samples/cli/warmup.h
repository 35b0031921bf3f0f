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
//   trail: the history's gap shrinks by (1 - a) per frame, a = 1 - (1 - alpha)^(60 dt);
//     the gap is taken as at most 1 (display-referred after tone mapping), so W is the
//     least k with (1 - a)^k <= 0.5/255.
//   exposure (auto, progressive): the EV gap shrinks by 2^(-dt speed) per frame, speed the
//     slower of speed_up and speed_down; from a gap of kExposureGapEv (a cut from interior
//     to daylight) to below log2(1 + 0.5/255) EV, half a code at white.
// Nodes without history (film grain is seeded per frame, not carried) need none.
inline constexpr double kExposureGapEv = 10.0;
WarmUp warm_up_frames(const config::GraphConfig& config, double dt_s);

} // namespace ag::cli
