#pragma once
// Progress on stderr (DESIGN.md "The CLI"): on a terminal one live line (frame i/N,
// frames/s, ETA) rewritten in place; otherwise one plain line per frame, for farm logs;
// nothing with --quiet. Stages of a long single frame (building, compiling shaders,
// rendering, writing) are said as they start.
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace ag::cli {

class Progress {
  public:
    Progress(bool quiet, bool terminal) : quiet_(quiet), terminal_(terminal) {}
    ~Progress() { end_line(); }
    void stage(const std::string& what);
    void start(size_t total) {
        total_ = total;
        start_ = last_ = Clock::now();
    }
    // detail: appended to the line (the slowest passes, with --timings), may be empty.
    void frame_done(int64_t frame, const std::vector<std::string>& written, double gpu_ms,
                    const std::string& detail = "");
    void frame_failed(int64_t frame, const std::string& why);
    void message(const std::string& line); // a line that stays (notes, warnings)
    void finish() { end_line(); }          // ends a live line, if one is on screen
    double elapsed_s() const;
    size_t done() const { return done_; }

  private:
    using Clock = std::chrono::steady_clock;
    void end_line();
    bool quiet_, terminal_;
    bool live_ = false; // a live line is on screen, not yet ended
    size_t total_ = 0, done_ = 0;
    Clock::time_point start_ = Clock::now(), last_ = Clock::now();
};

} // namespace ag::cli
