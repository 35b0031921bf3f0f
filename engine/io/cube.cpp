#include "engine/io/cube.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/io/atomic_file.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace ag {

namespace {

// The specification limits lines to 250 bytes; allow more, but never read an unbounded line
// (a file without newlines must not grow one string without limit).
constexpr size_t kMaxLine = 4096;

const char* kKeywords = "TITLE, LUT_3D_SIZE, LUT_1D_SIZE, DOMAIN_MIN, DOMAIN_MAX, "
                        "LUT_1D_INPUT_RANGE, LUT_3D_INPUT_RANGE";
const char* kChannel[3] = {"red", "green", "blue"};

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t'))
            ++i;
        size_t j = i;
        while (j < s.size() && s[j] != ' ' && s[j] != '\t')
            ++j;
        if (j > i) out.push_back(s.substr(i, j - i));
        i = j;
    }
    return out;
}

// A number token as from_chars reads it (no hex); a leading '+' is allowed too. Returns
// false if the token is not entirely a number. NaN and infinities parse: callers reject them
// with their own message.
bool to_double(const std::string& t, double& v) {
    const char* b = t.data();
    const char* e = b + t.size();
    if (b != e && *b == '+') ++b;
    if (b == e) return false;
    const auto r = std::from_chars(b, e, v, std::chars_format::general);
    return r.ec == std::errc() && r.ptr == e;
}

class Parser {
  public:
    Parser(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

    CubeLut run() {
        std::string line;
        while (next_line(line))
            handle(line);
        if (!size_line_)
            fail(line_, "no LUT_3D_SIZE or LUT_1D_SIZE in the file" +
                            std::string(line_ == 0 ? " (it is empty)" : ""));
        if (count_ < lut_.entries())
            fail(line_, "the table ends after " + std::to_string(count_) + " of the " +
                            std::to_string(lut_.entries()) + " entries " + size_keyword() +
                            " (line " + std::to_string(size_line_) + ") needs");
        return std::move(lut_);
    }

  private:
    [[noreturn]] void fail(size_t line, const std::string& what) const {
        // Tokens from the file are in `what`: escaped and capped (echo.h), so a file that is
        // not a LUT cannot drive the terminal or fill the screen.
        fail_input(config::echo(name_) + ":" + std::to_string(line) + ": " +
                   config::echo(what, 300));
    }

    // One line without its terminator (\n, \r\n or a lone \r at the end).
    bool next_line(std::string& line) {
        line.clear();
        std::streambuf* sb = in_.rdbuf();
        bool any = false;
        for (;;) {
            const int c = sb->sbumpc();
            if (c == std::char_traits<char>::eof()) break;
            any = true;
            if (c == '\n') break;
            if (line.size() >= kMaxLine)
                fail(line_ + 1, "line longer than " + std::to_string(kMaxLine) +
                                    " characters (is this a .cube file?)");
            line.push_back(char(c));
        }
        if (!any) return false;
        ++line_;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        return true;
    }

    std::string size_keyword() const {
        return std::string(lut_.is_3d ? "LUT_3D_SIZE " : "LUT_1D_SIZE ") +
               std::to_string(lut_.size);
    }

    void handle(std::string line) {
        size_t start = line.find_first_not_of(" \t");
        if (start == std::string::npos || line[start] == '#') return;
        // TITLE's quoted text may hold '#'; everywhere else '#' starts a comment.
        if (line.compare(start, 5, "TITLE") == 0 &&
            (line.size() == start + 5 || line[start + 5] == ' ' || line[start + 5] == '\t')) {
            keyword_line("TITLE");
            title(line.substr(start + 5));
            return;
        }
        if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        const std::vector<std::string> t = split(line);
        if (t.empty()) return;
        double probe = 0;
        const char c0 = t[0][0];
        const bool keyword = ((c0 >= 'A' && c0 <= 'Z') || (c0 >= 'a' && c0 <= 'z')) &&
                             !to_double(t[0], probe); // "nan 0 0" is a (bad) data line
        if (keyword)
            keyword_tokens(t);
        else
            data(t);
    }

    void keyword_line(const std::string& k) {
        if (data_line_)
            fail(line_, "keyword " + k + " after the table began on line " +
                            std::to_string(data_line_) + " (keywords come first)");
    }

    void title(const std::string& rest) {
        if (title_line_)
            fail(line_, "TITLE given twice (first on line " + std::to_string(title_line_) + ")");
        title_line_ = line_;
        const size_t b = rest.find_first_not_of(" \t");
        if (b == std::string::npos) return; // an empty title
        if (rest[b] == '"') {
            const size_t e = rest.find('"', b + 1);
            if (e == std::string::npos) fail(line_, "TITLE: the closing quote is missing");
            lut_.title = rest.substr(b + 1, e - b - 1);
            const size_t after = rest.find_first_not_of(" \t", e + 1);
            if (after != std::string::npos && rest[after] != '#')
                fail(line_, "TITLE: unexpected text after the closing quote");
        } else {
            std::string s = rest.substr(b);
            while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
                s.pop_back();
            lut_.title = s;
        }
    }

    double number(const std::string& t, const std::string& what) const {
        double v = 0;
        if (!to_double(t, v)) fail(line_, what + ": '" + t + "' is not a number");
        if (!std::isfinite(v)) fail(line_, what + ": '" + t + "' is not a finite number");
        if (std::abs(v) > double(std::numeric_limits<float>::max()))
            fail(line_, what + ": " + t + " is outside the range of a float");
        return v;
    }

    void expect_count(const std::vector<std::string>& t, size_t n, const std::string& what) {
        if (t.size() - 1 != n)
            fail(line_, t[0] + " needs " + what + ", got " + std::to_string(t.size() - 1) +
                            (t.size() - 1 == 1 ? " value" : " values"));
    }

    void keyword_tokens(const std::vector<std::string>& t) {
        const std::string& k = t[0];
        const bool size3 = k == "LUT_3D_SIZE", size1 = k == "LUT_1D_SIZE";
        const bool dmin = k == "DOMAIN_MIN", dmax = k == "DOMAIN_MAX";
        const bool range = k == "LUT_1D_INPUT_RANGE" || k == "LUT_3D_INPUT_RANGE";
        // Quoted only when it looks like a keyword: a file that is no LUT at all (a path to
        // /etc/passwd, "root:x:0:0:...") must not have its content shown in the message.
        const bool word = k.size() <= 32 && std::all_of(k.begin(), k.end(), [](char c) {
                              return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                          });
        if (!size3 && !size1 && !dmin && !dmax && !range && !word)
            fail(line_, "not a .cube keyword or table line (expected one of " +
                            std::string(kKeywords) + ")");
        if (!size3 && !size1 && !dmin && !dmax && !range)
            fail(line_, "unknown keyword '" + k + "' (expected one of " + kKeywords + ")");
        keyword_line(k);
        if (size3 || size1) {
            if (size_line_)
                fail(line_, k + " given, but " + size_keyword() + " was already given on line " +
                                std::to_string(size_line_) + ": a file holds one table");
            expect_count(t, 1, "one integer");
            const double v = number(t[1], k);
            const uint32_t max = size3 ? kCubeMax3D : kCubeMax1D;
            if (v != std::floor(v)) fail(line_, k + " " + t[1] + " is not an integer");
            if (v < 2 || v > max)
                fail(line_, k + " " + t[1] + " is out of range (2.." + std::to_string(max) + ")");
            lut_.is_3d = size3;
            lut_.size = uint32_t(v);
            size_line_ = line_;
            lut_.data.reserve(lut_.entries() * 3);
            return;
        }
        if (range) {
            if (domain_line_[0] || domain_line_[1])
                fail(line_, k + " and DOMAIN_MIN/DOMAIN_MAX both set the domain (line " +
                                std::to_string(std::max(domain_line_[0], domain_line_[1])) + ")");
            expect_count(t, 2, "two numbers (min max)");
            const float lo = float(number(t[1], k)), hi = float(number(t[2], k));
            lut_.domain_min = {lo, lo, lo};
            lut_.domain_max = {hi, hi, hi};
            domain_line_[0] = domain_line_[1] = line_;
            check_domain(line_);
            return;
        }
        const int which = dmin ? 0 : 1;
        if (domain_line_[which])
            fail(line_,
                 k + " given twice (first on line " + std::to_string(domain_line_[which]) + ")");
        expect_count(t, 3, "three numbers (r g b)");
        std::array<float, 3>& d = dmin ? lut_.domain_min : lut_.domain_max;
        for (int c = 0; c < 3; ++c)
            d[c] = float(number(t[1 + c], k));
        domain_line_[which] = line_;
        if (domain_line_[1 - which]) check_domain(line_);
    }

    // With one of DOMAIN_MIN / DOMAIN_MAX given, the other keeps its default.
    void check_domain(size_t line) const {
        for (int c = 0; c < 3; ++c)
            if (!(lut_.domain_min[c] < lut_.domain_max[c])) {
                std::ostringstream o;
                o << "the domain is empty in " << kChannel[c] << ": DOMAIN_MIN "
                  << lut_.domain_min[c] << " is not below DOMAIN_MAX " << lut_.domain_max[c];
                fail(line, o.str());
            }
    }

    void data(const std::vector<std::string>& t) {
        if (!size_line_)
            fail(line_, "table data before LUT_3D_SIZE or LUT_1D_SIZE (the size comes first)");
        if (!data_line_) {
            data_line_ = line_;
            if (domain_line_[0] != domain_line_[1])
                check_domain(std::max(domain_line_[0], domain_line_[1]));
        }
        if (count_ == lut_.entries())
            fail(line_, "more than the " + std::to_string(lut_.entries()) + " entries " +
                            size_keyword() + " (line " + std::to_string(size_line_) + ") needs");
        if (t.size() != 3)
            fail(line_, "expected three numbers (r g b), got " + std::to_string(t.size()) +
                            (t.size() == 1 ? " value" : " values"));
        for (int c = 0; c < 3; ++c)
            lut_.data.push_back(float(number(t[c], std::string(kChannel[c]) + " value")));
        ++count_;
    }

    std::istream& in_;
    std::string name_;
    CubeLut lut_;
    size_t line_ = 0, size_line_ = 0, data_line_ = 0, title_line_ = 0;
    size_t domain_line_[2] = {0, 0};
    size_t count_ = 0;
};

std::string format_value(float v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, double(v));
    std::string s = buf;
    if (s.find('.') != std::string::npos) {
        while (s.back() == '0')
            s.pop_back();
        if (s.back() == '.') s.pop_back();
    }
    if (s == "-0") s = "0";
    return s;
}

} // namespace

CubeLut parse_cube(const std::string& text, const std::string& name) {
    std::istringstream in(text);
    return Parser(in, name).run();
}

CubeLut read_cube(const std::string& path) {
    std::error_code ec;
    // Not a FIFO, device or directory: /dev/zero would never end.
    if (!std::filesystem::is_regular_file(path, ec)) {
        if (!std::filesystem::exists(path, ec)) fail_input(path + ": no such .cube file");
        fail_input(path + ": not a regular file");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) fail_input(path + ": cannot open the .cube file");
    return Parser(in, path).run();
}

std::string cube_text(const CubeLut& lut, int decimals) {
    std::string s;
    s.reserve(lut.entries() * 3 * size_t(decimals + 3) + 256);
    // A title cannot hold a quote: the format has no escape for it.
    std::string title = lut.title;
    for (char& c : title)
        if (c == '"' || c == '\n' || c == '\r') c = '\'';
    if (!title.empty()) s += "TITLE \"" + title + "\"\n";
    s += "# written by afterglow\n";
    s += std::string(lut.is_3d ? "LUT_3D_SIZE " : "LUT_1D_SIZE ") + std::to_string(lut.size) + "\n";
    auto triple = [&](const char* key, const std::array<float, 3>& v) {
        s += std::string(key) + " " + format_value(v[0], 9) + " " + format_value(v[1], 9) + " " +
             format_value(v[2], 9) + "\n";
    };
    triple("DOMAIN_MIN", lut.domain_min);
    triple("DOMAIN_MAX", lut.domain_max);
    for (size_t i = 0; i < lut.entries(); ++i) {
        s += format_value(lut.data[3 * i], decimals);
        s += ' ';
        s += format_value(lut.data[3 * i + 1], decimals);
        s += ' ';
        s += format_value(lut.data[3 * i + 2], decimals);
        s += '\n';
    }
    return s;
}

void write_cube(const std::string& path, const CubeLut& lut, int decimals) {
    if (lut.size < 2 || lut.size > (lut.is_3d ? kCubeMax3D : kCubeMax1D) ||
        lut.data.size() != lut.entries() * 3)
        fail_runtime(path + ": cannot write a malformed LUT (size " + std::to_string(lut.size) +
                     ", " + std::to_string(lut.data.size()) + " values)");
    const std::string text = cube_text(lut, decimals);
    write_file_atomic(path, text.data(), text.size());
}

CubeLut identity_cube(uint32_t size) {
    CubeLut lut;
    lut.title = "identity " + std::to_string(size);
    lut.size = size;
    lut.data.resize(lut.entries() * 3);
    const double scale = 1.0 / double(size - 1);
    for (uint32_t b = 0; b < size; ++b)
        for (uint32_t g = 0; g < size; ++g)
            for (uint32_t r = 0; r < size; ++r) {
                float* e = &lut.data[3 * (r + size_t(size) * (g + size_t(size) * b))];
                e[0] = float(r * scale);
                e[1] = float(g * scale);
                e[2] = float(b * scale);
            }
    return lut;
}

} // namespace ag
