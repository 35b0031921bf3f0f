#pragma once
// Scans of JSON text made without parsing it: the nesting depth, so recursive consumers
// (tinygltf's extras, recursive copies and dumps) are never handed text deep enough to
// overflow the stack; and keys repeated in one object, which parsers keep the last of
// silently (a file that says a thing twice is a mistake). Used for configs, glTF and
// camera files.
#include "engine/base/echo.h"
#include "engine/base/json_messages.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace ag::config {

// Whitespace and comments from i: the index of the next other character.
inline size_t skip_json_blank(std::string_view text, size_t i) {
    while (i < text.size()) {
        const char ch = text[i];
        if (ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r') {
            ++i;
        } else if (ch == '/' && i + 1 < text.size() && text[i + 1] == '/') {
            while (i < text.size() && text[i] != '\n')
                ++i;
        } else if (ch == '/' && i + 1 < text.size() && text[i + 1] == '*') {
            const size_t end = text.find("*/", i + 2);
            i = end == std::string_view::npos ? text.size() : end + 2;
        } else {
            break;
        }
    }
    return i;
}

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
        } else if (ch == '/' && i + 1 < text.size() && (text[i + 1] == '/' || text[i + 1] == '*')) {
            i = skip_json_blank(text, i) - 1;
        } else if (ch == '[' || ch == '{') {
            if (++depth > max_depth) return i;
        } else if ((ch == ']' || ch == '}') && depth > 0) {
            --depth;
        }
    }
    return std::string_view::npos;
}

struct DuplicateKey {
    size_t at = std::string_view::npos; // offset of the second use (npos: none)
    size_t first = std::string_view::npos;
    std::string key; // decoded ("\u0061" and "a" are one key)
};

// The first key used twice in one object. Strings and comments are skipped as a parser
// skips them; anything malformed is left to the parser. Its stack grows with the nesting:
// run first_too_deep first.
inline DuplicateKey first_duplicate_key(std::string_view text) {
    struct Level {
        bool object;
        std::unordered_map<std::string, size_t> keys; // key -> offset
    };
    std::vector<Level> stack;
    for (size_t i = 0; i < text.size(); ++i) {
        const char ch = text[i];
        if (ch == '"') {
            const size_t start = i;
            for (++i; i < text.size() && text[i] != '"'; ++i)
                if (text[i] == '\\') ++i;
            if (stack.empty() || !stack.back().object) continue;
            const size_t after = skip_json_blank(text, i + 1);
            if (after >= text.size() || text[after] != ':') continue;
            std::string key(text.substr(start, std::min(i, text.size() - 1) - start + 1));
            if (key.find('\\') != std::string::npos) {
                try {
                    key = nlohmann::json::parse(key).get<std::string>();
                } catch (const nlohmann::json::exception&) {
                    continue; // a bad escape: the parser reports it
                }
            } else {
                key = key.substr(1, key.size() - 2);
            }
            const auto [it, fresh] = stack.back().keys.emplace(key, start);
            if (!fresh) return {start, it->second, key};
        } else if (ch == '/' && i + 1 < text.size() && (text[i + 1] == '/' || text[i + 1] == '*')) {
            i = skip_json_blank(text, i) - 1;
        } else if (ch == '[' || ch == '{') {
            stack.push_back({ch == '{', {}});
        } else if ((ch == ']' || ch == '}') && !stack.empty()) {
            stack.pop_back();
        }
    }
    return {};
}

// "<line:col>: duplicate key 'k' (first at <line:col>); each key may appear once in an
// object", for a message that begins with the file's name.
inline std::string duplicate_key_message(const std::string& text, const DuplicateKey& d) {
    return line_column(text, d.at) + ": duplicate key '" + echo(d.key, 60) + "' (first at " +
           line_column(text, d.first) + "); each key may appear once in an object";
}

} // namespace ag::config
