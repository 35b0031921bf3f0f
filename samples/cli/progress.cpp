#include "samples/cli/progress.h"

#include <cstdio>

namespace ag::cli {

namespace {

std::string clock_text(double s) {
    const long t = long(s + 0.5);
    char b[32];
    if (t >= 3600)
        std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    else
        std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
    return b;
}

} // namespace

void Progress::end_line() {
    if (live_) std::fputs("\n", stderr);
    live_ = false;
}

double Progress::elapsed_s() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
}

void Progress::stage(const std::string& what) {
    if (quiet_) return;
    if (terminal_) {
        std::fprintf(stderr, "\r\033[Kafterglow: %s...", what.c_str());
        live_ = true;
    } else {
        std::fprintf(stderr, "afterglow: %s\n", what.c_str());
    }
    std::fflush(stderr);
}

void Progress::message(const std::string& line) {
    if (quiet_) return;
    end_line();
    std::fprintf(stderr, "%s\n", line.c_str());
}

void Progress::frame_done(int64_t frame, const std::vector<std::string>& written, double gpu_ms,
                          const std::string& detail) {
    ++done_;
    const auto now = Clock::now();
    const double frame_s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    if (quiet_ || total_ < 2) return;
    const double elapsed = elapsed_s();
    const double fps = elapsed > 0 ? double(done_) / elapsed : 0;
    const double eta = fps > 0 ? double(total_ - done_) / fps : 0;
    if (terminal_) {
        std::fprintf(stderr, "\r\033[Kframe %lld (%zu/%zu)  %.2f frames/s  ETA %s  GPU %.1f ms%s",
                     static_cast<long long>(frame), done_, total_, fps, clock_text(eta).c_str(),
                     gpu_ms, detail.empty() ? "" : ("  " + detail).c_str());
        live_ = true;
        if (done_ == total_) end_line();
    } else {
        std::string files;
        for (const std::string& w : written)
            files += (files.empty() ? "" : ", ") + w;
        std::fprintf(
            stderr, "frame %lld (%zu/%zu) %.2f s, GPU %.1f ms, %.2f frames/s, ETA %s: %s%s\n",
            static_cast<long long>(frame), done_, total_, frame_s, gpu_ms, fps,
            clock_text(eta).c_str(), files.c_str(), detail.empty() ? "" : ("; " + detail).c_str());
    }
    std::fflush(stderr);
}

void Progress::frame_failed(int64_t frame, const std::string& why) {
    ++done_;
    last_ = Clock::now();
    if (quiet_) return;
    end_line();
    std::fprintf(stderr, "frame %lld (%zu/%zu) FAILED: %s\n", static_cast<long long>(frame), done_,
                 total_, why.c_str());
}

} // namespace ag::cli
