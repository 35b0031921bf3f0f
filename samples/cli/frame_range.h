#pragma once
// Frame numbers of a sequence: file-name patterns with a frame token (#### or printf %04d),
// --frames ranges (A-B[xSTEP]), directory inputs, and the contiguous chunk of a shard
// (--shard I/N, or a Slurm job array's environment).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ag::cli {

// A frame token pads to at most this many digits (#### or %0Nd alike).
inline constexpr size_t kMaxFramePadding = 12;
// A --frames range holds at most this many frames (11.5 hours at 24 fps): each costs a
// path in memory and a line in a --keep-going report, bounded by this.
inline constexpr int64_t kMaxFrames = 1'000'000;

// A path with one frame token: "####" (zero-padded to the number of #) or "%d" / "%0Nd".
struct FramePattern {
    std::string prefix, suffix;
    int width = 0; // zero-padding
};
// The pattern in `path`, or nullopt if it has no frame token. Two tokens are an error
// (ag::Error Config) naming `what` (e.g. "--output").
std::optional<FramePattern> find_frame_token(const std::string& path, const std::string& what);
std::string frame_path(const FramePattern& p, int64_t frame);

// "1001-1100", "1001-1100x2" or a single frame "1001". Throws ag::Error (Config).
struct FrameRange {
    int64_t first = 0, last = 0, step = 1;
    std::vector<int64_t> frames() const;
};
FrameRange parse_frame_range(const std::string& s);

// --fps: frames per second > 0. Throws ag::Error (Config).
double parse_fps(const std::string& s);

// The frames of a sequence and the file of each.
struct SequenceInput {
    std::vector<int64_t> frames;
    std::vector<std::string> paths;
    std::vector<bool> found; // per frame: its file was there when the input was listed
    bool numbered = true;    // false for a single file (no frame token, not a directory)
    int64_t step = 1;        // between consecutive frames (the temporal nodes' dt is step / fps)
    std::string description; // "shot/beauty.####.exr, frames 1001-1024"
};
// `input` a pattern, a directory (its sorted .exr files, numbered by the last run of
// digits in their names, or 1..N when the names do not carry distinct numbers) or a single
// file (frame 0); `frames` the --frames value or empty (every frame found). Throws
// ag::Error: InputData for a pattern or directory that matches nothing and for a found
// range with holes (naming the first missing frame); Config for --frames without a
// pattern or a directory.
SequenceInput resolve_sequence(const std::string& input, const std::string& frames);
// The frames on disk whose file names are the pattern's spelling of them, sorted: one
// listing of the pattern's directory.
std::vector<int64_t> frames_on_disk(const FramePattern& pattern);

// A shard: the index-th (0-based) of count contiguous chunks.
struct Shard {
    int64_t index = 0, count = 1;
};
Shard parse_shard(const std::string& s); // "I/N"; throws ag::Error (Config)
// A Slurm job array's task (SLURM_ARRAY_TASK_ID, _COUNT, _MIN and _STEP if set), read
// through getenv; nullopt when not in an array.
std::optional<Shard> shard_from_slurm(const std::function<const char*(const char*)>& getenv);
// [begin, end) of the shard's chunk of `n` frames: chunk k is [k n / N, (k+1) n / N).
std::pair<size_t, size_t> shard_chunk(size_t n, const Shard& s);

// --chunk A-B (or one frame A): the frames A to B of a sequence whose frames are `frames`
// (ascending: the --frames range, or the input's), as [begin, end) indexes into them. A and
// B must both be frames of the sequence, so a farm's chunk is a sub-range of the full range
// that warm-up frames can reach back into. Throws ag::Error (Config) naming --chunk and its
// value, and the sequence's range.
std::pair<size_t, size_t> parse_chunk(const std::string& s, const std::vector<int64_t>& frames);

} // namespace ag::cli
