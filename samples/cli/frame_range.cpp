#include "samples/cli/frame_range.h"

#include "engine/base/error.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

namespace fs = std::filesystem;

namespace ag::cli {

namespace {

bool parse_int(const std::string& s, int64_t& v) {
    if (s.empty() || s.size() > 12) return false;
    for (char c : s)
        if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    v = std::stoll(s);
    return true;
}

std::string lower(std::string s) {
    for (char& c : s)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Frame number of a file name: its last run of digits.
std::optional<int64_t> trailing_number(const std::string& stem) {
    size_t end = stem.find_last_of("0123456789");
    if (end == std::string::npos) return std::nullopt;
    size_t begin = end;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1])))
        --begin;
    int64_t v = 0;
    if (!parse_int(stem.substr(begin, end - begin + 1), v)) return std::nullopt;
    return v;
}

std::string range_text(const std::vector<int64_t>& f) {
    return f.size() == 1 ? std::to_string(f.front())
                         : std::to_string(f.front()) + "-" + std::to_string(f.back());
}

// Sorted frames found on disk: they must run without holes (step 1).
void check_no_holes(const std::vector<int64_t>& frames, const std::string& what) {
    for (size_t i = 1; i < frames.size(); ++i)
        if (frames[i] != frames[i - 1] + 1)
            fail_input(what + ": frame " + std::to_string(frames[i - 1] + 1) +
                       " is missing (found frames " + range_text(frames) +
                       " with holes; --frames A-BxSTEP selects a stepped range)");
}

} // namespace

std::optional<FramePattern> find_frame_token(const std::string& path, const std::string& what) {
    std::optional<FramePattern> found;
    auto add = [&](size_t begin, size_t end, int width) {
        if (found) fail_config(what + " " + path + ": more than one frame token (#### or %04d)");
        found = FramePattern{path.substr(0, begin), path.substr(end), width};
    };
    for (size_t i = 0; i < path.size(); ++i) {
        if (path[i] == '#') {
            size_t j = i;
            while (j < path.size() && path[j] == '#')
                ++j;
            add(i, j, int(j - i));
            i = j - 1;
        } else if (path[i] == '%') {
            size_t j = i + 1;
            while (j < path.size() && std::isdigit(static_cast<unsigned char>(path[j])))
                ++j;
            if (j < path.size() && path[j] == 'd') {
                const std::string digits = path.substr(i + 1, j - i - 1);
                const int width = digits.empty() ? 0 : std::stoi(digits);
                if (width > 12) fail_config(what + " " + path + ": frame padding over 12");
                add(i, j + 1, width);
                i = j;
            }
        }
    }
    return found;
}

std::string frame_path(const FramePattern& p, int64_t frame) {
    char digits[32];
    std::snprintf(digits, sizeof digits, "%0*lld", p.width, static_cast<long long>(frame));
    return p.prefix + digits + p.suffix;
}

std::vector<int64_t> FrameRange::frames() const {
    std::vector<int64_t> f;
    for (int64_t i = first; i <= last; i += step)
        f.push_back(i);
    return f;
}

FrameRange parse_frame_range(const std::string& s) {
    FrameRange r;
    const std::string bad = "--frames " + s +
                            ": expected A-B or A-BxSTEP with 0 <= A <= B, "
                            "STEP >= 1 (e.g. 1001-1100x2), or one frame";
    std::string body = s;
    const size_t x = body.find('x');
    if (x != std::string::npos) {
        if (!parse_int(body.substr(x + 1), r.step) || r.step < 1) fail_config(bad);
        body = body.substr(0, x);
    }
    const size_t dash = body.find('-');
    if (dash == std::string::npos) {
        if (!parse_int(body, r.first) || x != std::string::npos) fail_config(bad);
        r.last = r.first;
    } else if (!parse_int(body.substr(0, dash), r.first) ||
               !parse_int(body.substr(dash + 1), r.last) || r.last < r.first) {
        fail_config(bad);
    }
    if ((r.last - r.first) / r.step > 10'000'000) fail_config(bad + " (too many frames)");
    return r;
}

SequenceInput resolve_sequence(const std::string& input, const std::string& frames) {
    SequenceInput seq;
    std::optional<FrameRange> range;
    if (!frames.empty()) range = parse_frame_range(frames);
    const std::optional<FramePattern> pattern = find_frame_token(input, "--input");
    std::error_code ec;
    if (pattern) {
        if (range) {
            seq.frames = range->frames();
            seq.step = range->step;
        } else {
            // Every frame on disk that the pattern matches, which must run without holes.
            const fs::path dir = fs::path(pattern->prefix).parent_path();
            const std::string head = fs::path(pattern->prefix + "0").filename().string();
            const std::string name_prefix = head.substr(0, head.size() - 1);
            for (const auto& e : fs::directory_iterator(dir.empty() ? "." : dir, ec)) {
                const std::string name = e.path().filename().string();
                if (name.size() <= name_prefix.size() + pattern->suffix.size() ||
                    name.compare(0, name_prefix.size(), name_prefix) != 0 ||
                    !name.ends_with(pattern->suffix))
                    continue;
                int64_t n = 0;
                const std::string digits = name.substr(
                    name_prefix.size(), name.size() - name_prefix.size() - pattern->suffix.size());
                // Exactly the pattern's spelling of n (its padding), nothing else.
                if (parse_int(digits, n) &&
                    fs::path(frame_path(*pattern, n)).filename().string() == name)
                    seq.frames.push_back(n);
            }
            if (seq.frames.empty())
                fail_input("--input " + input + ": the pattern matches no file");
            std::sort(seq.frames.begin(), seq.frames.end());
            check_no_holes(seq.frames, "--input " + input);
        }
        for (int64_t f : seq.frames)
            seq.paths.push_back(frame_path(*pattern, f));
        if (range && std::none_of(seq.paths.begin(), seq.paths.end(),
                                  [](const std::string& p) { return fs::exists(p); }))
            fail_input("--input " + input + ": the pattern matches no file for frames " + frames);
    } else if (fs::is_directory(input, ec)) {
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(input, ec))
            if (e.is_regular_file() && lower(e.path().extension().string()) == ".exr")
                files.push_back(e.path());
        if (files.empty()) fail_input("--input " + input + ": the directory holds no .exr file");
        std::sort(files.begin(), files.end());
        // Numbered by their names if every name carries a distinct number, else 1..N.
        std::map<int64_t, std::string> numbered;
        for (const fs::path& f : files)
            if (auto n = trailing_number(f.stem().string())) numbered[*n] = f.string();
        if (numbered.size() != files.size()) {
            numbered.clear();
            for (size_t i = 0; i < files.size(); ++i)
                numbered[int64_t(i) + 1] = files[i].string();
        }
        std::vector<int64_t> found;
        for (auto& [n, p] : numbered)
            found.push_back(n);
        if (range) {
            seq.frames = range->frames();
            seq.step = range->step;
        } else {
            check_no_holes(found, "--input " + input);
            seq.frames = found;
        }
        for (int64_t f : seq.frames) {
            auto it = numbered.find(f);
            // A frame the directory lacks: a path that names it, reported when it is read.
            seq.paths.push_back(
                it != numbered.end()
                    ? it->second
                    : (fs::path(input) / ("frame " + std::to_string(f) + " (not in the directory)"))
                          .string());
        }
    } else {
        if (range && range->first != range->last)
            fail_config("--frames " + frames + ": --input " + input +
                        " is one file; a sequence needs a frame token (#### or %04d) or a "
                        "directory");
        seq.numbered = false;
        seq.frames = {range ? range->first : 0};
        seq.paths = {input};
    }
    seq.description =
        input + (seq.frames.size() > 1 ? ", frames " + range_text(seq.frames) +
                                             (seq.step > 1 ? "x" + std::to_string(seq.step) : "")
                                       : "");
    return seq;
}

double parse_fps(const std::string& s) {
    char* end = nullptr;
    const double fps = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || !std::isfinite(fps) || fps <= 0 || fps > 1e6)
        fail_config("--fps " + s + ": expected a number of frames per second > 0");
    return fps;
}

Shard parse_shard(const std::string& s) {
    Shard sh;
    const size_t slash = s.find('/');
    if (slash == std::string::npos || !parse_int(s.substr(0, slash), sh.index) ||
        !parse_int(s.substr(slash + 1), sh.count) || sh.count < 1 || sh.index >= sh.count)
        fail_config("--shard " + s + ": expected I/N with 0 <= I < N (I counts from 0)");
    return sh;
}

std::optional<Shard> shard_from_slurm(const std::function<const char*(const char*)>& getenv) {
    const char* id = getenv("SLURM_ARRAY_TASK_ID");
    const char* count = getenv("SLURM_ARRAY_TASK_COUNT");
    const char* min = getenv("SLURM_ARRAY_TASK_MIN");
    if (!id || !count || !min) return std::nullopt;
    const char* step_text = getenv("SLURM_ARRAY_TASK_STEP");
    int64_t i = 0, n = 0, m = 0, step = 1;
    if (!parse_int(id, i) || !parse_int(count, n) || !parse_int(min, m) || n < 1 || i < m ||
        (step_text && (!parse_int(step_text, step) || step < 1)))
        fail_config(std::string("Slurm array variables: SLURM_ARRAY_TASK_ID=") + id +
                    " SLURM_ARRAY_TASK_COUNT=" + count + " SLURM_ARRAY_TASK_MIN=" + min +
                    ": expected MIN <= ID and COUNT >= 1");
    Shard s{(i - m) / step, n};
    if (s.index >= s.count)
        fail_config("Slurm array task " + std::string(id) + " is past SLURM_ARRAY_TASK_COUNT=" +
                    count + " (an array with holes, such as --array=0,5? use --shard I/N)");
    return s;
}

std::pair<size_t, size_t> shard_chunk(size_t n, const Shard& s) {
    const auto k = size_t(s.index), c = size_t(s.count);
    return {k * n / c, (k + 1) * n / c};
}

} // namespace ag::cli
