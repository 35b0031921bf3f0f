#pragma once
// The set of metrics `afterglow compare`, the benchmark and the tests report for two
// images: RMSE and max difference, CIEDE2000 and FLIP as distributions over the pixels,
// and mean SSIM.
//
// Encodings: a display-encoded image (PNG) holds sRGB values in [0,1]; a linear one (EXR)
// holds scene-linear values. If both are display-encoded, RMSE and max are over the
// display-encoded RGB values and FLIP is LDR-FLIP. If either is linear, the other is
// decoded from sRGB, RMSE and max are over linear RGB and FLIP is HDR-FLIP. CIEDE2000 and
// SSIM always see display-encoded values (linear ones clamped to [0,1] and sRGB-encoded).
// Alpha is ignored; a grey image counts as R = G = B.
#include "engine/io/image.h"

#include <vector>

namespace ag::metrics {

enum class Encoding { Display, Linear };

// Mean and nearest-rank percentiles (the smallest value with at least p % of the values
// at or below it) of a set of values.
struct Distribution {
    double mean = 0.0, p95 = 0.0, p99 = 0.0, max = 0.0;
};
Distribution distribution(std::vector<float> values);

struct Comparison {
    bool linear = false; // RMSE/max in linear light and HDR-FLIP (else display, LDR-FLIP)
    double ppd = 0.0;    // FLIP's viewing condition
    double rmse = 0.0, max_abs = 0.0;
    Distribution de2000, flip;
    double ssim = 0.0;                       // NaN for an image under 11x11
    std::vector<float> flip_map, de2000_map; // per pixel, row-major
};

// `reference` is FLIP's reference (HDR-FLIP takes its exposure range from it). Sizes must
// match (std::invalid_argument otherwise).
Comparison compare(const Image& reference, Encoding reference_encoding, const Image& test,
                   Encoding test_encoding, double ppd);

// The display-referred subset the benchmark reports: mean FLIP (LDR) and p99 CIEDE2000 of
// two display-encoded images.
struct Perceptual {
    double flip_mean = 0.0, de2000_p99 = 0.0;
};
Perceptual perceptual(const Image& reference_display, const Image& test_display);

} // namespace ag::metrics
