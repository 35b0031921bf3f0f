#pragma once
// CIEDE2000 colour difference, as written out step by step in Sharma, Wu & Dalal, "The
// CIEDE2000 Color-Difference Formula: Implementation Notes, Supplementary Test Data, and
// Mathematical Observations", Color Research & Application 30(1), 2005 (eqs. 1-22),
// including their notes on hue when a chroma is zero.
#include "engine/io/image.h"
#include "engine/metrics/colour.h"

#include <vector>

namespace ag::metrics {

// Delta E 2000 between two CIELAB colours; kL = kC = kH = 1 is the reference condition.
double ciede2000(const Vec3& lab1, const Vec3& lab2, double kL = 1.0, double kC = 1.0,
                 double kH = 1.0);

// Per pixel, between two display-encoded sRGB images (values clamped to [0,1], alpha
// ignored), CIELAB with D65 white: width*height values. Sizes must match
// (std::invalid_argument otherwise).
std::vector<float> ciede2000_map(const Image& a, const Image& b);

} // namespace ag::metrics
