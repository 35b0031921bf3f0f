#pragma once
// Command-line values every CLI command parses the same way: an image size and an output
// file's kind. Kept here, beside the config's own checks, so the CLI's files only call them.
#include "engine/base/echo.h"
#include "engine/base/error.h"

#include <cstdint>
#include <filesystem>
#include <string>

namespace ag::config {

// "WxH", each side 1..max_side, digits only: sscanf's %lu would take "-18446744073709551615"
// (it negates modulo 2^64, giving 1) and leading spaces or '+'.
inline void parse_size_value(const std::string& s, uint32_t& w, uint32_t& h,
                             uint32_t max_side = 16384) {
    const auto bad = [&] {
        fail_config("--size " + echo(s) + ": expected WxH with each side 1.." +
                    std::to_string(max_side));
    };
    uint64_t v[2] = {0, 0};
    size_t i = 0;
    for (int k = 0; k < 2; ++k) {
        const size_t start = i;
        while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
            v[k] = v[k] * 10 + uint64_t(s[i] - '0');
            if (v[k] > max_side) bad();
            ++i;
        }
        if (i == start || v[k] == 0) bad();
        if (k == 0) {
            if (i >= s.size() || s[i] != 'x') bad();
            ++i;
        }
    }
    if (i != s.size()) bad();
    w = uint32_t(v[0]);
    h = uint32_t(v[1]);
}

// The extension of path in lower case (".PNG" and ".png" are the same kind of file).
inline std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    return ext;
}

} // namespace ag::config
