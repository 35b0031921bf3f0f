#pragma once
// An EXR sequence played in a loop (`--input 'shot/beauty.####.exr' --frames A-B --fps F`,
// the CLI's patterns and ranges: samples/cli/frame_range.h). The playback clock advances by
// each frame's wall-clock time, or by exactly 1/60 s per presented frame in a scripted run
// (--frames N), so a test sees what a 60 Hz display shows; the frame shown is
// floor(clock * fps), wrapped around the sequence. Space pauses. Every frame must have the
// first one's size and channels; decoded frames stay in memory up to a budget, so a short
// sequence reads each file once.
#include "engine/pipeline.h"
#include "samples/cli/frame_range.h"

#include <functional>
#include <map>
#include <string>

namespace viewer {

class SequencePlayer {
  public:
    // `first`: the sequence's first frame, already read (it sized the graph).
    SequencePlayer(ag::cli::SequenceInput seq, double fps, ag::FrameInputs first);

    // Moves the clock on by dt_s seconds (not while paused); true if the frame shown changed.
    bool advance(double dt_s);
    void toggle_pause() { paused_ = !paused_; }
    bool paused() const { return paused_; }

    size_t index() const { return index_; } // into the sequence, 0-based
    size_t size() const { return seq_.frames.size(); }
    int64_t frame_number() const { return seq_.frames[index_]; }
    const std::string& path() const { return seq_.paths[index_]; }
    double fps() const { return fps_; }

    // The pixels of the frame shown. Reads (and caches) its file; a file that is missing,
    // broken or of another size or other channels than the first throws ag::Error
    // (InputData) naming it, and the player stays usable.
    const ag::FrameInputs& pixels();

  private:
    ag::cli::SequenceInput seq_;
    double fps_;
    double clock_s_ = 0;
    size_t index_ = 0;
    bool paused_ = false;
    std::map<size_t, ag::FrameInputs> cache_;
    uint64_t cached_bytes_ = 0;
};

// One EXR frame as the viewer's scene inputs (the CLI's channel mapping); world-space
// normals are dropped (the screen-space nodes reconstruct normals from depth). `note`
// gets the mapping used. Throws ag::Error (InputData) naming the file.
ag::FrameInputs read_exr_frame(const std::string& path, std::string* note = nullptr);

} // namespace viewer
