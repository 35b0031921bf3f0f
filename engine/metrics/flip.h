#pragma once
// FLIP, the error map of Andersson, Nilsson, Akenine-Möller, Oskarsson, Åström & Fairchild,
// "FLIP: A Difference Evaluator for Alternating Images", Proc. ACM Comput. Graph.
// Interact. Tech. 3(2), 2020 (HPG), written from the paper:
//   colour: both images in YCxCz, each channel filtered with the paper's spatial contrast
//   sensitivity functions (sums of Gaussians), back to linear RGB clamped to [0,1], to
//   CIELAB with the Hunt adjustment (a*, b* scaled by L*/100), the HyAB distance, and its
//   power 0.7 redistributed so that the first 40 % of the range (green-blue distance)
//   fills 95 % of the output;
//   features: edges (first derivative of a Gaussian) and points (second derivative) on
//   the normalised luminance, sigma = 0.5 * 0.082 degrees;
//   combined per pixel: dE = dE_colour ^ (1 - dE_feature).
// Borders are mirrored. LDR-FLIP takes display-encoded sRGB; HDR-FLIP takes linear
// values, tone-maps them at a range of exposures found from the reference (the paper's
// ACES fit, start/stop exposures mapping the maximum / the median luminance to 0.85) and
// keeps, per pixel, the largest LDR-FLIP over those exposures.
#include "engine/io/image.h"

#include <vector>

namespace ag::metrics {

// Pixels per degree of visual angle for a display `width_m` wide showing `width_px`
// pixels, seen from `distance_m`.
double pixels_per_degree(double distance_m, double width_m, double width_px);
// The paper's default viewing condition: a 0.7 m wide 4K (3840 px) monitor at 0.7 m,
// about 67 PPD.
double default_ppd();

// One value in [0,1] per pixel, row-major. reference/test: display-encoded sRGB (values
// clamped to [0,1], alpha ignored). Sizes must match (std::invalid_argument otherwise).
std::vector<float> flip_ldr(const Image& reference, const Image& test, double ppd);

struct HdrExposures {
    double start = 0.0, stop = 0.0; // log2 exposure compensations
    int count = 0;
};
// The exposure range HDR-FLIP uses for a linear reference image.
HdrExposures hdr_exposures(const Image& reference_linear);

// reference/test: linear RGB (negative values clamped to 0).
std::vector<float> flip_hdr(const Image& reference, const Image& test, double ppd);

// LDR-FLIP on linear RGB already in [0,1] (HDR-FLIP's per-exposure step; flip_ldr is
// this after decoding sRGB).
std::vector<float> flip_linear(const Image& reference, const Image& test, double ppd);

} // namespace ag::metrics
