#pragma once
// fp64 reference of the posterize node (passes/posterize.cpp), written from its definition:
// clamp to [0, 1], optionally sRGB-encode, round to levels - 1 steps, decode.
#include "support/reference.h"

#include <algorithm>
#include <cmath>

namespace ag::ref {

// `at_tie` is set when the scaled value lies within `tie` of a rounding boundary, where
// fp32 and fp64 may round to neighbouring levels.
inline double posterize(double v, int levels, bool encoded, bool* at_tie = nullptr,
                        double tie = 1e-4) {
    double x = std::clamp(v, 0.0, 1.0);
    if (encoded) x = srgb_encode(x);
    const double scaled = x * (levels - 1);
    if (at_tie) *at_tie = std::abs(scaled - std::floor(scaled) - 0.5) < tie;
    const double q = std::floor(scaled + 0.5) / (levels - 1);
    return encoded ? srgb_decode(q) : q;
}

} // namespace ag::ref
