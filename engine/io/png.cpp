#include "engine/io/png.h"

#include "engine/base/error.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_limits.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <type_traits>
#include <vector>

// stb is third-party code: keep its warnings out of ours, and make every stb function
// static so another translation unit embedding stb cannot clash with this one at link time.
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#endif
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace ag {

namespace {

// Same limits as the EXR reader: a bigger image is a mistake or an attack, not a frame.
constexpr int kMaxSide = 16384;

uint8_t quantise(float v) {
    if (std::isnan(v)) return 0; // explicit: clamp passes NaN through and lround(NaN) means nothing
    return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

template <typename T>
Image load_rgba(const std::string& path, int want_w, int want_h, float scale) {
    int w = 0, h = 0, n = 0;
    T* px = nullptr;
    if constexpr (std::is_same_v<T, stbi_us>)
        px = stbi_load_16(path.c_str(), &w, &h, &n, 4);
    else
        px = stbi_load(path.c_str(), &w, &h, &n, 4);
    if (!px) fail_input(path + ": cannot read PNG: " + stbi_failure_reason());
    // The file could change between stbi_info and the load; never trust the old size.
    if (w != want_w || h != want_h) {
        stbi_image_free(px);
        fail_input(path + ": PNG changed while it was being read");
    }
    Image img(uint32_t(w), uint32_t(h), 4);
    for (size_t i = 0; i < img.data.size(); ++i)
        img.data[i] = float(px[i]) / scale;
    stbi_image_free(px);
    return img;
}

} // namespace

void write_png(const std::string& path, const Image& img) {
    if (img.channels != 1 && img.channels != 3 && img.channels != 4)
        fail_runtime(path + ": a PNG needs 1, 3 or 4 channels, the image has " +
                     std::to_string(img.channels));
    if (img.width == 0 || img.height == 0)
        fail_runtime(path + ": cannot write an empty image as PNG");
    if (img.width > uint32_t(kMaxSide) || img.height > uint32_t(kMaxSide))
        fail_runtime(path + ": image too large for PNG output (" + std::to_string(img.width) + "x" +
                     std::to_string(img.height) + ")");
    if (img.data.size() != img.pixel_count() * img.channels)
        fail_runtime(path + ": image data size does not match its dimensions");

    std::vector<uint8_t> bytes(img.data.size());
    std::transform(img.data.begin(), img.data.end(), bytes.begin(), quantise);

    // Encode in memory: stbi_write_png ignores fwrite/fclose errors, so the file itself is
    // written by the checked helper.
    std::vector<uint8_t> png;
    const auto append = [](void* ctx, void* data, int size) {
        auto* out = static_cast<std::vector<uint8_t>*>(ctx);
        out->insert(out->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
    };
    const int w = int(img.width), h = int(img.height), comp = int(img.channels);
    if (!stbi_write_png_to_func(append, &png, w, h, comp, bytes.data(), w * comp))
        fail_runtime(path + ": PNG encoding failed");
    write_file_atomic(path, png.data(), png.size());
}

Image read_png(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail_input(path + ": file not found");
    if (!std::filesystem::is_regular_file(path, ec)) fail_input(path + ": not a regular file");

    // Check the header first so an absurd size is refused before anything is allocated.
    int w = 0, h = 0, n = 0;
    if (!stbi_info(path.c_str(), &w, &h, &n))
        fail_input(path + ": cannot read PNG: " + stbi_failure_reason());
    if (w <= 0 || h <= 0 || w > kMaxSide || h > kMaxSide)
        fail_input(path + ": unsupported PNG size " + std::to_string(w) + "x" + std::to_string(h) +
                   " (at most " + std::to_string(kMaxSide) + " per side)");
    check_8bit_image(path, "the PNG header", uint64_t(w), uint64_t(h),
                     uint64_t(std::filesystem::file_size(path, ec)));

    // 16-bit files keep their precision; 8-bit files divide by 255 so a written value q
    // reads back as exactly q / 255.
    if (stbi_is_16_bit(path.c_str())) return load_rgba<stbi_us>(path, w, h, 65535.0f);
    return load_rgba<stbi_uc>(path, w, h, 255.0f);
}

} // namespace ag
