#pragma once
// What the metrics share below the metric itself: reading a pixel's RGB out of an
// ag::Image, one-channel float planes, and separable convolution with mirrored borders.
#include "engine/io/image.h"
#include "engine/metrics/colour.h"

#include <cstdint>
#include <vector>

namespace ag::metrics {

// Throws std::invalid_argument unless a and b have the same width and height and 1, 3 or
// 4 channels each.
void require_same_size(const Image& a, const Image& b);

// Pixel i's RGB (a grey image repeats its one channel; alpha is ignored).
Vec3 pixel_rgb(const Image& img, size_t i);
// The same, each value clamped to [0,1] (NaN becomes 0): display-encoded values.
Vec3 display_rgb(const Image& img, size_t i);

struct Plane {
    uint32_t width = 0, height = 0;
    std::vector<float> v; // row-major
    Plane() = default;
    Plane(uint32_t w, uint32_t h) : width(w), height(h), v(size_t(w) * h, 0.0f) {}
    float& at(uint32_t x, uint32_t y) { return v[size_t(y) * width + x]; }
    float at(uint32_t x, uint32_t y) const { return v[size_t(y) * width + x]; }
};

// Mirrors an index into [0, n): ... 1 0 | 0 1 ... n-1 | n-1 n-2 ... (the border sample is
// repeated, like MATLAB's 'symmetric' padding), for any distance outside.
int64_t mirror_index(int64_t i, int64_t n);

// `in` convolved with kx along rows, then ky along columns (odd lengths, centred), output
// the size of the input, borders mirrored. Accumulates in double.
Plane convolve_separable(const Plane& in, const std::vector<double>& kx,
                         const std::vector<double>& ky);

} // namespace ag::metrics
