#pragma once
// Pieces of the messages about JSON files (graph configs, camera files): what a value is,
// a number as a user wrote it, and the line:column of a byte offset.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

namespace ag::config {

// "a number", "an array", ... for "expected X, got <type_of(v)>".
template <class J> std::string type_of(const J& j) {
    if (j.is_null()) return "null";
    if (j.is_boolean()) return "a boolean";
    if (j.is_number_integer() || j.is_number_unsigned()) return "an integer";
    if (j.is_number()) return "a number";
    if (j.is_string()) return "a string";
    if (j.is_array()) return "an array";
    return "an object";
}

// Integers without a fraction, others in the fewest digits that read back as the same
// double (so 1000.0000001 is never shown as "1000" beside a bound of 1000), infinities by
// name.
inline std::string number_text(double v) {
    if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
    if (v == std::floor(v) && std::fabs(v) < 1e15) return std::to_string(int64_t(v));
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
    return std::string(buf, r.ptr);
}

// 1-based "line:column" of byte `offset` in `text`.
inline std::string line_column(const std::string& text, size_t offset) {
    size_t line = 1, col = 1;
    for (size_t i = 0; i < offset && i < text.size(); ++i) {
        if (text[i] == '\n')
            ++line, col = 1;
        else
            ++col;
    }
    return std::to_string(line) + ":" + std::to_string(col);
}

} // namespace ag::config
