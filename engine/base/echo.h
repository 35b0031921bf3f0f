#pragma once
// Text from a file or the command line, made safe to echo in a message: control
// characters (C0, DEL, C1) and bytes that are not UTF-8 become \xNN (\n, \t, \r, \0 as
// such), so nothing the user did not type reaches the terminal as an escape sequence and a
// NUL cannot cut the message short; and long text is cut to `cap` bytes with its length
// said, so a 1 GB path does not make a 1 GB message.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace ag::config {

constexpr size_t kEchoCap = 200;

// Length of the well-formed UTF-8 sequence at s[i] that encodes a printable code point
// (>= U+00A0), or 0.
inline size_t printable_utf8(std::string_view s, size_t i) {
    const auto b = [&](size_t k) { return uint8_t(s[k]); };
    const uint8_t c = b(i);
    size_t n = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c < 0xE0 ? 2 : 0;
    if (n == 0 || i + n > s.size()) return 0;
    uint32_t cp = c & (n == 2 ? 0x1F : n == 3 ? 0x0F : 0x07);
    for (size_t k = 1; k < n; ++k) {
        if ((b(i + k) & 0xC0) != 0x80) return 0;
        cp = (cp << 6) | (b(i + k) & 0x3F);
    }
    const bool overlong = (n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000);
    if (overlong || cp < 0xA0 || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
    return n;
}

inline std::string echo(std::string_view s, size_t cap = kEchoCap) {
    std::string out;
    const size_t shown = s.size() > cap ? cap : s.size();
    for (size_t i = 0; i < shown;) {
        const uint8_t c = uint8_t(s[i]);
        if (c >= 0x20 && c < 0x7F) {
            out += char(c);
            ++i;
        } else if (const size_t n = c >= 0x80 ? printable_utf8(s, i) : 0; n && i + n <= shown) {
            out.append(s.substr(i, n));
            i += n;
        } else {
            static const char* hex = "0123456789abcdef";
            out += c == '\n' ? "\\n" : c == '\t' ? "\\t" : c == '\r' ? "\\r" : c == 0 ? "\\0" : "";
            if (c != '\n' && c != '\t' && c != '\r' && c != 0) {
                out += "\\x";
                out += hex[c >> 4];
                out += hex[c & 15];
            }
            ++i;
        }
    }
    if (shown < s.size()) out += "... (" + std::to_string(s.size()) + " bytes)";
    return out;
}

// A whole message for the terminal: as echo(), but line breaks are kept (messages use
// them) and the cap is wider.
inline std::string printable_message(std::string_view s) {
    std::string out;
    size_t start = 0;
    for (size_t nl; (nl = s.find('\n', start)) != std::string_view::npos; start = nl + 1)
        out += echo(s.substr(start, nl - start), 4096) + "\n";
    return out + echo(s.substr(start), 4096);
}

} // namespace ag::config
