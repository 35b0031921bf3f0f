#pragma once
// What an image file's header may claim before anything is allocated for it. A header is
// a few bytes an attacker writes freely: a 67 KB EXR claiming 16384^2 x 64 channels made
// the reader allocate ~19 GB, a 783 KB PNG of 16384^2 cost 5 GB. Every claim is checked
// against a stated limit and against what a file of its size can hold.
#include "engine/base/echo.h"
#include "engine/base/json_messages.h"
#include "engine/base/error.h"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>

namespace ag {

// Decoded (float) bytes any one image file may need: 4 GiB, a 16384^2 RGBA float frame.
constexpr uint64_t kMaxDecodedBytes = uint64_t(4) << 30;
// 8-bit images (PNG inputs, glTF textures): at most 2^26 pixels (8192 x 8192).
constexpr uint64_t kMaxPngPixels = uint64_t(1) << 26;
// Below this many decoded bytes the file size is not consulted: small images are cheap.
constexpr uint64_t kFreeDecodedBytes = uint64_t(64) << 20;
// The most decoded float bytes per file byte a real file reaches: zlib's deflate cannot
// compress better than ~1032:1; in an EXR one stored half becomes a 4-byte float (x2, and
// the rest is margin for RLE and PIZ's run-length codes on flat images); in a PNG one
// stored grey byte becomes four 4-byte floats (x16).
constexpr uint64_t kMaxExpansionExr = 4096;
constexpr uint64_t kMaxExpansion8Bit = 16 * 1032;

// Throws ag::Error (InputData) "<path>: <what> claims WxH with N channels (B bytes
// decoded): <why>" when the claim is over kMaxDecodedBytes, or over max_expansion times
// file_bytes (when that is above kFreeDecodedBytes).
inline void check_claimed_size(const std::string& path, const std::string& what, uint64_t w,
                               uint64_t h, uint64_t channels, uint64_t file_bytes,
                               uint64_t max_expansion = kMaxExpansionExr) {
    // In double: w * h * channels * 4 may not fit 64 bits for a forged header.
    const double bytes = double(w) * double(h) * double(channels) * 4.0;
    const std::string claim = config::echo(path) + ": " + what + " claims " + std::to_string(w) +
                              "x" + std::to_string(h) + " with " + std::to_string(channels) +
                              (channels == 1 ? " channel (" : " channels (") +
                              config::number_text(bytes) + " bytes decoded)";
    if (bytes > double(kMaxDecodedBytes))
        fail_input(claim + ", over the limit of " + std::to_string(kMaxDecodedBytes >> 30) +
                   " GiB per image");
    if (bytes > double(kFreeDecodedBytes) && bytes / double(max_expansion) > double(file_bytes))
        fail_input(claim + ", more than a file of " + std::to_string(file_bytes) +
                   " bytes can hold (truncated or forged header?)");
}

struct ImageHeader {
    uint32_t width = 0, height = 0;
};

// Width and height from a PNG's IHDR or a JPEG's SOF marker, without decoding; nullopt
// when the bytes are neither (the decoder then reports what they are).
inline std::optional<ImageHeader> peek_image_header(const unsigned char* p, size_t n) {
    const auto be32 = [&](size_t at) {
        return uint32_t(p[at]) << 24 | uint32_t(p[at + 1]) << 16 | uint32_t(p[at + 2]) << 8 |
               uint32_t(p[at + 3]);
    };
    static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (n >= 24 && std::equal(png, png + 8, p)) return ImageHeader{be32(16), be32(20)};
    if (n >= 4 && p[0] == 0xFF && p[1] == 0xD8) {
        // Walk the marker segments to the first start-of-frame (C0..CF but C4, C8, CC).
        for (size_t i = 2; i + 9 < n;) {
            if (p[i] != 0xFF) return std::nullopt;
            const unsigned char m = p[i + 1];
            if (m == 0xFF) {
                ++i;
                continue;
            }
            const size_t len = size_t(p[i + 2]) << 8 | p[i + 3];
            if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC)
                return ImageHeader{uint32_t(p[i + 7]) << 8 | p[i + 8],
                                   uint32_t(p[i + 5]) << 8 | p[i + 6]};
            if (len < 2) return std::nullopt;
            i += 2 + len;
        }
    }
    return std::nullopt;
}

// An 8-bit image's claim (PNG input, glTF texture): kMaxPngPixels, then check_claimed_size
// for 4 decoded channels.
inline void check_8bit_image(const std::string& path, const std::string& what, uint64_t w,
                             uint64_t h, uint64_t file_bytes) {
    if (double(w) * double(h) > double(kMaxPngPixels))
        fail_input(config::echo(path) + ": " + what + " claims " + std::to_string(w) + "x" +
                   std::to_string(h) + " pixels, over the limit of " +
                   std::to_string(kMaxPngPixels) + " (8192 x 8192)");
    check_claimed_size(path, what, w, h, 4, file_bytes, kMaxExpansion8Bit);
}

} // namespace ag
