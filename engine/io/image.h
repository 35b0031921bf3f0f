#pragma once
// A CPU-side float image: the currency between file I/O, upload and readback.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ag {

struct Image {
    uint32_t width = 0;
    uint32_t height = 0;
    uint32_t channels = 4;   // 1 (depth), 3 or 4
    std::vector<float> data; // row-major, top row first, channels interleaved

    Image() = default;
    Image(uint32_t w, uint32_t h, uint32_t c, float fill = 0.0f)
        : width(w), height(h), channels(c), data(size_t(w) * h * c, fill) {}
    float* at(uint32_t x, uint32_t y) { return &data[(size_t(y) * width + x) * channels]; }
    const float* at(uint32_t x, uint32_t y) const {
        return &data[(size_t(y) * width + x) * channels];
    }
    size_t pixel_count() const { return size_t(width) * height; }
};

} // namespace ag
