#include "engine/io/png.h"

#include "engine/base/error.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_limits.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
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
uint16_t quantise16(float v) {
    if (std::isnan(v)) return 0;
    return static_cast<uint16_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f));
}

void check_writable(const std::string& path, const Image& img) {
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
}

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8)
        out.push_back(uint8_t(v >> shift));
}

void put_chunk(std::vector<uint8_t>& png, const char* type, const std::vector<uint8_t>& data) {
    put_u32(png, uint32_t(data.size()));
    const size_t start = png.size();
    png.insert(png.end(), type, type + 4);
    png.insert(png.end(), data.begin(), data.end());
    put_u32(png, stbiw__crc32(png.data() + start, int(png.size() - start)));
}

// PNG's fixed point: x 100000.
uint32_t png_fixed(double v) {
    return uint32_t(std::lround(v * 100000.0));
}

// cHRM, gAMA and cICP before the pixels (PNG 3rd edition: cICP precedes IDAT).
void put_colour_chunks(std::vector<uint8_t>& png, const ColourEncoding& c) {
    const Chromaticities ch = chromaticities(c.primaries);
    std::vector<uint8_t> chrm;
    for (int i : {3, 0, 1, 2}) // white first, then red, green, blue
        for (int j = 0; j < 2; ++j)
            put_u32(chrm, png_fixed(ch.xy[i][j]));
    put_chunk(png, "cHRM", chrm);
    // gAMA is a pure power: sRGB's is its customary 1/2.2; PQ and HLG have none.
    if (c.transfer == Transfer::Srgb || c.transfer == Transfer::Power) {
        std::vector<uint8_t> gama;
        put_u32(gama, png_fixed(1.0 / (c.transfer == Transfer::Srgb ? 2.2 : c.gamma)));
        put_chunk(png, "gAMA", gama);
    }
    if (const uint8_t transfer = h273_transfer(c))
        put_chunk(png, "cICP", {h273_primaries(c.primaries), transfer, 0, 1}); // RGB, full range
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
    check_writable(path, img);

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

void write_png(const std::string& path, const Image& img, const ColourEncoding& colour, int bits) {
    check_writable(path, img);
    if (colour.transfer == Transfer::Linear)
        fail_config(path + ": a PNG holds values in [0, 1]; scRGB (linear, extended range) "
                           "needs an .exr output");
    if (bits == 0) bits = is_hdr(colour) || colour.primaries == Primaries::Bt2020 ? 16 : 8;
    if (bits != 8 && bits != 16)
        fail_config(path + ": a PNG is written with 8 or 16 bits, not " + std::to_string(bits));
    if (bits == 8 && is_hdr(colour))
        fail_config(path + ": an 8-bit PNG of " + (colour.transfer == Transfer::Pq ? "PQ" : "HLG") +
                    " data would band visibly (ITU-R BT.2100 specifies 10 or 12 bits); write "
                    "it with 16 bits");
    // Raw scanlines: each a filter byte (1: Sub, which suits smooth images) and big-endian
    // samples; stb's deflate takes an int length.
    const size_t bpp = size_t(img.channels) * size_t(bits / 8);
    const size_t stride = size_t(img.width) * bpp;
    const size_t raw_bytes = (stride + 1) * img.height;
    if (raw_bytes > size_t(INT_MAX))
        fail_runtime(path + ": image too large for a " + std::to_string(bits) + "-bit PNG (" +
                     std::to_string(img.width) + "x" + std::to_string(img.height) + ", " +
                     std::to_string(raw_bytes >> 20) + " MiB of scanlines; at most 2 GiB)");
    std::vector<uint8_t> raw(raw_bytes);
    std::vector<uint8_t> row(stride);
    for (uint32_t y = 0; y < img.height; ++y) {
        const float* src = img.at(0, y);
        for (size_t i = 0; i < size_t(img.width) * img.channels; ++i) {
            if (bits == 16) {
                const uint16_t q = quantise16(src[i]);
                row[2 * i] = uint8_t(q >> 8);
                row[2 * i + 1] = uint8_t(q);
            } else {
                row[i] = quantise(src[i]);
            }
        }
        uint8_t* dst = &raw[y * (stride + 1)];
        dst[0] = 1;
        for (size_t i = 0; i < stride; ++i)
            dst[1 + i] = uint8_t(row[i] - (i >= bpp ? row[i - bpp] : 0));
    }
    int zlen = 0;
    unsigned char* z = stbi_zlib_compress(raw.data(), int(raw.size()), &zlen, 8);
    if (!z) fail_runtime(path + ": PNG compression failed");
    std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    std::vector<uint8_t> ihdr;
    put_u32(ihdr, img.width);
    put_u32(ihdr, img.height);
    const uint8_t colour_type = img.channels == 1 ? 0 : img.channels == 3 ? 2 : 6;
    ihdr.insert(ihdr.end(), {uint8_t(bits), colour_type, 0, 0, 0});
    put_chunk(png, "IHDR", ihdr);
    put_colour_chunks(png, colour);
    put_chunk(png, "IDAT", std::vector<uint8_t>(z, z + zlen));
    std::free(z); // stb allocates with malloc
    put_chunk(png, "IEND", {});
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
