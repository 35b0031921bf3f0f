#include "samples/viewer/sequence_player.h"

#include "engine/base/error.h"
#include "engine/io/exr.h"

#include <cmath>
#include <iterator>

namespace viewer {

namespace {

// Decoded frames kept for the next loop: enough for a few seconds of 1080p.
constexpr uint64_t kCacheBytes = 1ull << 30;

uint64_t bytes_of(const ag::FrameInputs& f) {
    uint64_t b = f.color.data.size();
    if (f.depth) b += f.depth->data.size();
    if (f.normal) b += f.normal->data.size();
    return b * sizeof(float);
}

} // namespace

ag::FrameInputs read_exr_frame(const std::string& path, std::string* note) {
    ag::SceneFrame sf = ag::map_exr_channels(ag::read_exr(path), path, {});
    if (note) *note = sf.mapping;
    if (sf.normal && sf.normals_world_space) {
        sf.normal.reset();
        if (note) *note += "; world-space normals ignored";
    }
    ag::FrameInputs f;
    f.color = std::move(sf.color);
    f.depth = std::move(sf.depth);
    f.normal = std::move(sf.normal);
    return f;
}

SequencePlayer::SequencePlayer(ag::cli::SequenceInput seq, double fps, ag::FrameInputs first)
    : seq_(std::move(seq)), fps_(fps) {
    first.shot_frame = uint32_t(seq_.frames.front());
    cached_bytes_ = bytes_of(first);
    cache_.emplace(0, std::move(first));
}

bool SequencePlayer::advance(double dt_s) {
    if (paused_) return false;
    clock_s_ += dt_s;
    // A tiny bias so that k / 60 s at 60 fps is frame k despite rounding in the sum.
    const double shown = std::floor(clock_s_ * fps_ + 1e-6);
    const size_t next = size_t(std::fmod(shown, double(size())));
    const bool changed = next != index_;
    index_ = next;
    return changed;
}

const ag::FrameInputs& SequencePlayer::pixels() {
    if (auto it = cache_.find(index_); it != cache_.end()) return it->second;
    ag::FrameInputs f = read_exr_frame(path());
    const ag::FrameInputs& first = cache_.at(0);
    auto same = [](const auto& a, const auto& b) {
        return bool(a) == bool(b) && (!a || (a->width == b->width && a->height == b->height));
    };
    if (f.color.width != first.color.width || f.color.height != first.color.height ||
        !same(f.depth, first.depth) || !same(f.normal, first.normal))
        ag::fail_input(path() + ": " + std::to_string(f.color.width) + "x" +
                       std::to_string(f.color.height) + (f.depth ? " with depth" : "") +
                       (f.normal ? " with normals" : "") + ", unlike the sequence's first frame " +
                       seq_.paths.front() + " (" + std::to_string(first.color.width) + "x" +
                       std::to_string(first.color.height) + (first.depth ? " with depth" : "") +
                       (first.normal ? " with normals" : "") + ")");
    f.shot_frame = uint32_t(frame_number());
    const uint64_t bytes = bytes_of(f);
    if (cached_bytes_ + bytes > kCacheBytes) {
        cache_.erase(std::next(cache_.begin()), cache_.end()); // keep the first frame
        cached_bytes_ = bytes_of(cache_.at(0));
    }
    cached_bytes_ += bytes;
    return cache_.emplace(index_, std::move(f)).first->second;
}

} // namespace viewer
