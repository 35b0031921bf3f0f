#include "samples/cli/lut_commands.h"

#include "engine/config/cli_values.h"
#include "engine/base/error.h"
#include "engine/io/cube.h"
#include "engine/io/png.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace ag::cli {

const char* const kLutUsage =
    R"(  afterglow lut embed --input shot.png | --size WxH --output strip.png [--lut-size 16|32]
                  an identity colour-cube strip in the top-left corner, to grade elsewhere
  afterglow lut extract --input graded.png --output grade.cube
                  the graded strip as a .cube (color_grade with "shaper": "srgb")
)";

namespace {

// Marker row: 8 magic bits, the cube size in 8 bits (MSB first), then 1, 0, 1, 0, ...
// to the strip's full width. One pixel per bit: PNG pixels are not resampled.
constexpr int kMagic[8] = {1, 0, 1, 1, 0, 0, 1, 0};
constexpr uint32_t kMinSize = 8, kMaxSize = 64; // N^2 >= 64 pixels hold the 16 header bits
constexpr uint32_t kHeaderBits = 16;

int marker_bit(uint32_t x, uint32_t n) {
    if (x < 8) return kMagic[x];
    if (x < kHeaderBits) return int((n >> (15 - x)) & 1u);
    return int((x - kHeaderBits + 1) & 1u); // 1, 0, 1, 0, ...
}

constexpr uint32_t kMaxEmbedSide = 8192;

std::string size_text(uint32_t w, uint32_t h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

struct LutArgs {
    std::string sub;
    std::map<std::string, std::string> values;
    std::string get(const std::string& k) const {
        auto it = values.find(k);
        return it == values.end() ? "" : it->second;
    }
    bool has(const std::string& k) const { return values.count(k) > 0; }
};

LutArgs parse(int argc, char** argv) {
    LutArgs a;
    if (argc < 3) fail_config(std::string("lut: expected embed or extract\nusage:\n") + kLutUsage);
    a.sub = argv[2];
    std::vector<std::string> options;
    if (a.sub == "embed")
        options = {"--input", "--size", "--output", "--lut-size"};
    else if (a.sub == "extract")
        options = {"--input", "--output"};
    else
        fail_config("lut: unknown subcommand '" + a.sub +
                    "' (expected embed or extract)\nusage:\n" + kLutUsage);
    for (int i = 3; i < argc; ++i) {
        const std::string s = argv[i];
        if (std::find(options.begin(), options.end(), s) == options.end()) {
            std::string valid;
            for (const std::string& o : options)
                valid += (valid.empty() ? "" : ", ") + o;
            fail_config("lut " + a.sub + ": unknown argument '" + s + "' (valid: " + valid + ")");
        }
        if (i + 1 >= argc) fail_config("lut " + a.sub + ": " + s + " needs a value");
        if (a.has(s)) fail_config("lut " + a.sub + ": " + s + " given twice");
        a.values[s] = argv[++i];
    }
    if (!a.has("--output")) fail_config("lut " + a.sub + ": --output is required");
    return a;
}

void expect_extension(const std::string& path, const std::string& ext, const std::string& what) {
    if (config::lower_extension(path) != ext)
        fail_config(what + " " + path + ": expected a " + ext + " file");
}

int embed(const LutArgs& a) {
    const std::string output = a.get("--output");
    expect_extension(output, ".png", "--output");
    uint32_t n = 16;
    if (a.has("--lut-size")) {
        const std::string s = a.get("--lut-size");
        unsigned long v = 0;
        char extra = 0;
        if (std::sscanf(s.c_str(), "%lu%c", &v, &extra) != 1 || v < kMinSize || v > kMaxSize)
            fail_config("--lut-size " + s + ": expected an integer " + std::to_string(kMinSize) +
                        ".." + std::to_string(kMaxSize) + " (16 or 32 are usual)");
        n = uint32_t(v);
    }
    if (a.has("--input") == a.has("--size"))
        fail_config("lut embed: give either --input shot.png or --size WxH");
    Image img;
    std::string from;
    if (a.has("--input")) {
        from = a.get("--input");
        img = read_png(from);
    } else {
        uint32_t w = 0, h = 0;
        // A new strip image is made in memory (16 bytes a pixel) and written as a PNG: at
        // 16384x16384 that was 34 s and 6 GB. 8192 a side holds an 8K UHD (7680) frame.
        config::parse_size_value(a.get("--size"), w, h, kMaxEmbedSide);
        img = Image(w, h, 4, 0.5f);
        for (size_t i = 3; i < img.data.size(); i += 4)
            img.data[i] = 1.0f;
        from = "a new " + size_text(img.width, img.height) + " image";
    }
    if (img.width < n * n || img.height < n + 1)
        fail_input((a.has("--input") ? from + " is " : "--size ") +
                   size_text(img.width, img.height) + ": a " + std::to_string(n) +
                   "-entry colour cube strip needs at least " + size_text(n * n, n + 1) +
                   " pixels");
    for (uint32_t x = 0; x < n * n; ++x) {
        float* m = img.at(x, 0);
        m[0] = m[1] = m[2] = float(marker_bit(x, n));
        m[3] = 1.0f;
        for (uint32_t g = 0; g < n; ++g) {
            float* p = img.at(x, g + 1);
            p[0] = float(x % n) / float(n - 1);
            p[1] = float(g) / float(n - 1);
            p[2] = float(x / n) / float(n - 1);
            p[3] = 1.0f;
        }
    }
    write_png(output, img);
    std::cout << "wrote " << output << ": " << from << " with a " << n
              << "^3 identity colour cube (" << size_text(n * n, n + 1) << " pixels, top-left)\n";
    return 0;
}

float grey(const Image& img, uint32_t x) {
    const float* p = img.at(x, 0);
    return (p[0] + p[1] + p[2]) / 3.0f;
}

int extract(const LutArgs& a) {
    if (!a.has("--input")) fail_config("lut extract: --input graded.png is required");
    const std::string input = a.get("--input"), output = a.get("--output");
    expect_extension(output, ".cube", "--output");
    const Image img = read_png(input);
    const std::string no_strip = input + ": no colour-cube strip in the top-left corner (";
    const std::string hint = "; make one with `afterglow lut embed`)";
    if (img.width < kMinSize * kMinSize || img.height < kMinSize + 1)
        fail_input(input + " is " + size_text(img.width, img.height) +
                   ": too small to hold a colour-cube strip (at least " +
                   size_text(kMinSize * kMinSize, kMinSize + 1) + ")");
    // The magic bits set the threshold: any grade that keeps white brighter than black
    // (by a usable margin) leaves the marker readable.
    float ones = 0, zeros = 0;
    for (uint32_t x = 0; x < 8; ++x)
        (kMagic[x] ? ones : zeros) += grey(img, x) / 4.0f;
    const float threshold = 0.5f * (ones + zeros);
    if (ones - zeros < 0.1f) fail_input(no_strip + "row 0 holds no black-and-white marker" + hint);
    auto read_bits = [&](uint32_t from, uint32_t to, uint32_t n) {
        for (uint32_t x = from; x < to; ++x) {
            if (int(grey(img, x) > threshold) != marker_bit(x, n))
                fail_input(no_strip + "marker pixel " + std::to_string(x) + " of row 0 is wrong" +
                           hint);
        }
    };
    read_bits(0, 8, 0);
    uint32_t n = 0;
    for (uint32_t x = 8; x < kHeaderBits; ++x)
        n = n << 1 | uint32_t(grey(img, x) > threshold);
    if (n < kMinSize || n > kMaxSize)
        fail_input(no_strip + "the marker's size field reads " + std::to_string(n) + hint);
    if (img.width < n * n || img.height < n + 1)
        fail_input(input + " is " + size_text(img.width, img.height) + ": its marker announces a " +
                   std::to_string(n) + "-entry strip, which needs " + size_text(n * n, n + 1) +
                   " pixels (was the image cropped?)");
    read_bits(kHeaderBits, n * n, n);

    CubeLut lut;
    lut.title = "afterglow colour cube from " + std::filesystem::path(input).filename().string() +
                " (sRGB-encoded in and out)";
    lut.size = n;
    lut.data.resize(lut.entries() * 3);
    for (uint32_t b = 0; b < n; ++b)
        for (uint32_t g = 0; g < n; ++g)
            for (uint32_t r = 0; r < n; ++r) {
                const float* p = img.at(b * n + r, g + 1);
                float* e = &lut.data[3 * (r + size_t(n) * (g + size_t(n) * b))];
                e[0] = p[0], e[1] = p[1], e[2] = p[2];
            }
    write_cube(output, lut);
    std::cout << "wrote " << output << ": LUT_3D_SIZE " << n << " from " << input << "\n";
    return 0;
}

} // namespace

int lut_command(int argc, char** argv) {
    const LutArgs a = parse(argc, argv);
    return a.sub == "embed" ? embed(a) : extract(a);
}

} // namespace ag::cli
