#pragma once
// Adobe / DaVinci Resolve .cube look-up tables (Adobe "Cube LUT Specification 1.0", 2013):
// reading with line-numbered errors, and writing (the colour-cube workflow's output).
//
// Accepted: TITLE "text", LUT_3D_SIZE 2..256 or LUT_1D_SIZE 2..65536 (not both),
// DOMAIN_MIN / DOMAIN_MAX r g b (default 0 0 0 / 1 1 1, min < max per channel),
// Resolve's LUT_1D_INPUT_RANGE / LUT_3D_INPUT_RANGE lo hi (the same domain, one value
// for all channels), comments (# to the end of a line), blank lines, CRLF. Keywords come
// before the table; the table holds exactly size³ (3D) or size (1D) lines of three finite
// numbers, red index changing fastest, then green, then blue.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ag {

struct CubeLut {
    std::string title;
    uint32_t size = 0; // entries per axis (3D) or entries (1D)
    bool is_3d = true;
    std::array<float, 3> domain_min{0.0f, 0.0f, 0.0f};
    std::array<float, 3> domain_max{1.0f, 1.0f, 1.0f};
    // RGB triples. 3D: entry (r, g, b) at index r + size * (g + size * b); 1D: entry i.
    std::vector<float> data;

    size_t entries() const { return is_3d ? size_t(size) * size * size : size_t(size); }
    const float* at(uint32_t r, uint32_t g, uint32_t b) const {
        return &data[3 * (r + size_t(size) * (g + size_t(size) * b))];
    }
};

constexpr uint32_t kCubeMax3D = 256;
constexpr uint32_t kCubeMax1D = 65536;

// Every problem throws ag::Error (InputData) with "<name>:<line>: <what>" (line 0 when the
// problem is the file as a whole: cannot open, not a regular file).
CubeLut read_cube(const std::string& path);
CubeLut parse_cube(const std::string& text, const std::string& name);

// The file's text. `decimals` digits after the point, trailing zeros trimmed ("1", "0.5").
std::string cube_text(const CubeLut& lut, int decimals = 6);
// Writes atomically (whole or not at all); failures throw ag::Error (Runtime) naming path.
void write_cube(const std::string& path, const CubeLut& lut, int decimals = 6);

// The identity: entry (r, g, b) = (r, g, b) / (size - 1) over the default domain.
CubeLut identity_cube(uint32_t size);

} // namespace ag
