#include "engine/io/exr_header.h"

#include "engine/config/echo.h"
#include "engine/error.h"

#include <cstdio>
#include <memory>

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
        if (int32_t(size) < 0 || size > left)
            fail_input(config::echo(path) + ": header attribute '" + config::echo(name, 60) +
                       "' (" + config::echo(type, 40) + ") claims " +
                       std::to_string(int32_t(size)) + " bytes, but the file has " +
                       std::to_string(left) + " after it");
        if (std::fseek(f.get(), long(size), SEEK_CUR) != 0) return;
        in.pos += size;
    }
}

} // namespace ag
