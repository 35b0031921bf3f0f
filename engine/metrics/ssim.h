#pragma once
// SSIM, the structural similarity index of Wang, Bovik, Sheikh & Simoncelli, "Image
// Quality Assessment: From Error Visibility to Structural Similarity", IEEE TIP 13(4),
// 2004, with the paper's settings: an 11x11 circular-symmetric Gaussian window of
// sigma 1.5 (normalised to sum 1), K1 = 0.01, K2 = 0.03, dynamic range L = 1.
//
// It is computed on luma, Y' = 0.298936 R' + 0.587043 G' + 0.114021 B' of the display-
// encoded values clamped to [0,1] (MATLAB's rgb2gray, Rec. 601 weights summing to 1: the
// single channel the paper's own code is run on), and the map covers only the positions
// where the whole
// window lies inside the image (the paper's code's 'valid' filtering); no downsampling.
#include "engine/io/image.h"

#include <vector>

namespace ag::metrics {

constexpr uint32_t kSsimWindow = 11;

struct SsimResult {
    double mean = 0.0;  // mean SSIM over the map; NaN for an image under 11x11
    uint32_t width = 0; // the map's size: (w - 10) x (h - 10)
    uint32_t height = 0;
    std::vector<float> map;
};

// Sizes must match (std::invalid_argument otherwise).
SsimResult ssim(const Image& a, const Image& b);

} // namespace ag::metrics
