#include "samples/cli/frame_range.h"

#include "engine/base/echo.h"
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

// The frames whose files the pattern names exactly (its padding), sorted.
std::vector<int64_t> frames_on_disk(const FramePattern& pattern) {
    std::vector<int64_t> frames;
    const fs::path dir = fs::path(pattern.prefix).parent_path();
    const std::string head = fs::path(pattern.prefix + "0").filename().string();
    const std::string name_prefix = head.substr(0, head.size() - 1);
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir.empty() ? "." : dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.size() <= name_prefix.size() + pattern.suffix.size() ||
            name.compare(0, name_prefix.size(), name_prefix) != 0 ||
            !name.ends_with(pattern.suffix) || !e.is_regular_file(ec))
            continue;
        int64_t n = 0;
        const std::string digits = name.substr(
            name_prefix.size(), name.size() - name_prefix.size() - pattern.suffix.size());
        if (parse_int(digits, n) && fs::path(frame_path(pattern, n)).filename().string() == name)
            frames.push_back(n);
    }
    std::sort(frames.begin(), frames.end());
    return frames;
}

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
            // The same cap as %Nd: a frame number is at most 12 digits (parse_int), and
            // frame_path's buffer holds that.
            if (j - i > kMaxFramePadding)
                fail_config(what + " " + config::echo(path) + ": " + std::to_string(j - i) +
                            " # in a frame token; the padding is at most " +
                            std::to_string(kMaxFramePadding));
            add(i, j, int(j - i));
            i = j - 1;
        } else if (path[i] == '%') {
            size_t j = i + 1;
            while (j < path.size() && std::isdigit(static_cast<unsigned char>(path[j])))
                ++j;
            if (j < path.size() && path[j] == 'd') {
                const std::string digits = path.substr(i + 1, j - i - 1);
                // Three digits or more are over the cap (and could overflow stoi).
                const int width = digits.size() > 2 ? int(kMaxFramePadding) + 1
                                  : digits.empty()  ? 0
                                                    : std::stoi(digits);
                if (width > int(kMaxFramePadding))
                    fail_config(what + " " + config::echo(path) + ": frame padding over " +
                                std::to_string(kMaxFramePadding));
                add(i, j + 1, width);
                i = j;
            }
        }
    }
    return found;
}

std::string frame_path(const FramePattern& p, int64_t frame) {
    char digits[32]; // 12 digits of padding, or 20 of a negative int64, fit
    std::snprintf(digits, sizeof digits, "%0*lld", std::min(p.width, int(kMaxFramePadding)),
                  static_cast<long long>(frame));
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
    if ((r.last - r.first) / r.step >= kMaxFrames)
        fail_config(bad + " (at most " + std::to_string(kMaxFrames) + " frames)");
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
        }
        // One listing of the directory, not a stat per frame: a range of a million frames
        // that do not exist costs what the directory holds.
        const std::vector<int64_t> on_disk = frames_on_disk(*pattern);
        if (!range) {
            if (on_disk.empty()) fail_input("--input " + input + ": the pattern matches no file");
            check_no_holes(on_disk, "--input " + input);
            seq.frames = on_disk;
        }
        for (int64_t f : seq.frames) {
            seq.paths.push_back(frame_path(*pattern, f));
            seq.found.push_back(std::binary_search(on_disk.begin(), on_disk.end(), f));
        }
        if (std::find(seq.found.begin(), seq.found.end(), true) == seq.found.end())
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
            seq.found.push_back(it != numbered.end());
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
        seq.found = {fs::is_regular_file(input, ec)};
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
    // Below 1e-3 the time step (STEP / fps, a float) runs past what the temporal nodes
    // integrate meaningfully, and 1e-300 would make it infinite.
    if (s.empty() || *end != '\0' || !std::isfinite(fps) || fps < 1e-3 || fps > 1e6)
        fail_config("--fps " + config::echo(s) +
                    ": expected a number of frames per second from 0.001 to 1000000");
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
    if (!id) return std::nullopt;
    // In an array: each variable must be there and be a number, or the task would silently
    // render the whole range (or another task's chunk).
    int64_t i = 0, n = 0, m = 0, step = 1;
    const auto number = [&](const char* name, bool required, int64_t& v) {
        const char* text = getenv(name);
        if (!text && !required) return std::string();
        if (!text)
            fail_config(std::string("SLURM_ARRAY_TASK_ID is set but ") + name +
                        " is not (a Slurm job array sets both; use --shard I/N outside one)");
        if (!parse_int(text, v))
            fail_config(std::string(name) + "=" + config::echo(text) +
                        ": expected a whole number (a Slurm job array variable)");
        return std::string(text);
    };
    number("SLURM_ARRAY_TASK_ID", true, i);
    const std::string count = number("SLURM_ARRAY_TASK_COUNT", true, n);
    const std::string min = number("SLURM_ARRAY_TASK_MIN", true, m);
    const std::string step_text = number("SLURM_ARRAY_TASK_STEP", false, step);
    if (n < 1 || i < m || (!step_text.empty() && step < 1))
        fail_config(std::string("Slurm array variables: SLURM_ARRAY_TASK_ID=") + config::echo(id) +
                    " SLURM_ARRAY_TASK_COUNT=" + count + " SLURM_ARRAY_TASK_MIN=" + min +
                    ": expected MIN <= ID and COUNT >= 1");
    Shard s{(i - m) / step, n};
    if (s.index >= s.count)
        fail_config("Slurm array task " + config::echo(id) + " is past SLURM_ARRAY_TASK_COUNT=" +
                    count + " (an array with holes, such as --array=0,5? use --shard I/N)");
    return s;
}

std::pair<size_t, size_t> shard_chunk(size_t n, const Shard& s) {
    const auto k = size_t(s.index), c = size_t(s.count);
    return {k * n / c, (k + 1) * n / c};
}

std::pair<size_t, size_t> parse_chunk(const std::string& s, const std::vector<int64_t>& frames) {
    const std::string flag = "--chunk " + config::echo(s);
    int64_t a = 0, b = 0;
    const size_t dash = s.find('-');
    bool ok = false;
    if (dash == std::string::npos) {
        ok = parse_int(s, a);
        b = a;
    } else {
        ok = parse_int(s.substr(0, dash), a) && parse_int(s.substr(dash + 1), b);
    }
    if (!ok || b < a)
        fail_config(flag + ": expected A-B with 0 <= A <= B, or one frame A (the chunk's first "
                           "and last frame, inside the --frames range)");
    if (frames.empty()) fail_config(flag + ": the sequence has no frames");
    std::string range = range_text(frames);
    if (frames.size() > 1 && frames[1] - frames[0] > 1)
        range += "x" + std::to_string(frames[1] - frames[0]);
    const auto index = [&](int64_t f) {
        const auto it = std::lower_bound(frames.begin(), frames.end(), f);
        if (it == frames.end() || *it != f)
            fail_config(flag + ": frame " + std::to_string(f) + " is not a frame of the range " +
                        range +
                        " (a chunk is a sub-range of --frames, which gives the warm-up "
                        "frames before it)");
        return size_t(it - frames.begin());
    };
    const size_t first = index(a);
    return {first, index(b) + 1};
}

} // namespace ag::cli
