#pragma once
// The nesting depth of JSON text, found without parsing it, so recursive consumers
// (tinygltf's extras, recursive copies and dumps) are never handed text deep enough to
// overflow the stack.
#include <cstddef>
#include <string_view>

namespace ag::config {

// The byte offset of the first '[' or '{' nested deeper than max_depth, or npos. Strings
// are skipped as a parser skips them (and // and /* */ comments, which configs allow);
// anything malformed is left to the parser.
inline size_t first_too_deep(std::string_view text, size_t max_depth) {
    size_t depth = 0;
    for (size_t i = 0; i < text.size(); ++i) {
        const char ch = text[i];
        if (ch == '"') {
            for (++i; i < text.size() && text[i] != '"'; ++i)
                if (text[i] == '\\') ++i;
        } else if (ch == '/' && i + 1 < text.size() && text[i + 1] == '/') {
            while (i < text.size() && text[i] != '\n')
                ++i;
        } else if (ch == '/' && i + 1 < text.size() && text[i + 1] == '*') {
            const size_t end = text.find("*/", i + 2);
            i = end == std::string_view::npos ? text.size() : end + 1;
        } else if (ch == '[' || ch == '{') {
            if (++depth > max_depth) return i;
        } else if ((ch == ']' || ch == '}') && depth > 0) {
            --depth;
        }
    }
    return std::string_view::npos;
}

} // namespace ag::config
