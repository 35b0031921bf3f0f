#include "engine/io/exr_header.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <memory>
#include <string_view>
#include <utility>

namespace ag {

namespace {

constexpr uint32_t kMagic = 20000630; // the first four bytes, little-endian
constexpr uint32_t kMultipartFlag = 0x1000;
constexpr size_t kMaxName = 256; // long names are at most 255 bytes and a NUL

struct File {
    std::FILE* f;
    uint64_t pos = 0;

    // A NUL-terminated name, or false (end of file, or longer than kMaxName).
    bool name(std::string& out) {
        out.clear();
        for (int c; (c = std::fgetc(f)) != EOF;) {
            ++pos;
            if (c == 0) return true;
            if (out.size() + 1 >= kMaxName) return false;
            out += char(c);
        }
        return false;
    }
    bool u32(uint32_t& v) {
        unsigned char b[4];
        if (std::fread(b, 1, 4, f) != 4) return false;
        pos += 4;
        v = uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
        return true;
    }
};

// The bytes OpenEXR 3.1 reads for a value of these types whatever the size field says
// (its typed readers read the type's layout, not `size`). Skipping `size` instead leaves
// the scan out of step with the reader, which then takes what follows for another
// attribute: a fuzzed chlist led OpenEXR to a 1.6 GB "opaque" one this scan never saw.
constexpr std::pair<std::string_view, uint32_t> kFixedSize[] = {
    {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
    {"compression", 1}, {"double", 8},   {"envmap", 1},
    {"float", 4},       {"int", 4},      {"keycode", 28},
    {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
    {"m44f", 64},       {"m44d", 128},   {"rational", 8},
    {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
    {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
    {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};

} // namespace

void check_exr_header_sizes(const std::string& path, uint64_t file_bytes) {
    const std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"),
                                                            &std::fclose);
    if (!f) return; // the reader's open says why
    File in{f.get()};
    uint32_t magic = 0, version = 0;
    if (!in.u32(magic) || magic != kMagic || !in.u32(version)) return;
    const bool multipart = (version & kMultipartFlag) != 0;
    std::string name, type;
    for (bool first_of_header = true;;) {
        if (!in.name(name)) return;
        if (name.empty()) {
            // The end of a header; a multi-part file ends with an empty one.
            if (!multipart || first_of_header) return;
            first_of_header = true;
            continue;
        }
        first_of_header = false;
        uint32_t size = 0;
        if (!in.name(type) || !in.u32(size)) return;
        const uint64_t left = file_bytes > in.pos ? file_bytes - in.pos : 0;
        const auto claim = [&](const std::string& what) {
            fail_input(config::echo(path) + ": header attribute '" + config::echo(name, 60) +
                       "' (" + config::echo(type, 40) + ") claims " + what + ", but the file has " +
                       std::to_string(left) + " bytes after it");
        };
        if (int32_t(size) < 0) claim(std::to_string(int32_t(size)) + " bytes");
        uint64_t skip = size;
        if (const auto* t = std::find_if(std::begin(kFixedSize), std::end(kFixedSize),
                                         [&](const auto& e) { return e.first == type; });
            t != std::end(kFixedSize)) {
            skip = t->second;
        } else if (type == "chlist") {
            // Channels (a name, then 16 bytes) up to an empty name, as OpenEXR reads them.
            std::string channel;
            for (;;) {
                if (!in.name(channel)) return;
                if (channel.empty()) break;
                if (std::fseek(f.get(), 16, SEEK_CUR) != 0) return;
                in.pos += 16;
            }
            skip = 0;
        } else if (type == "preview") {
            // Its width and height size the pixels OpenEXR allocates (4 bytes each).
            uint32_t w = 0, h = 0;
            if (!in.u32(w) || !in.u32(h)) return;
            skip = 4 * uint64_t(w) * h;
            if (skip + 8 > left)
                claim(std::to_string(w) + "x" + std::to_string(h) + " preview pixels");
        } else if (size > left) {
            claim(std::to_string(size) + " bytes"); // strings, vectors, opaque types
        }
        if (skip > left || std::fseek(f.get(), long(skip), SEEK_CUR) != 0) return;
        in.pos += skip;
    }
}

} // namespace ag
