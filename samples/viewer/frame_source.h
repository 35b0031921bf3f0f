#pragma once
// The CPU-image path (ag::Pipeline::run, then output() reads the result back to host
// memory), for the window-free, in-process GraphSession tests only. The window itself
// records the graph on the GPU path: record_frames.h.
#include "engine/pipeline.h"
#include "samples/viewer/presenter.h"

#include <string>

namespace viewer {

// Runs one frame and returns its first output as 8-bit RGBA: each value becomes
// round(clamp(v, 0, 1) * 255) (NaN: 0), exactly as ag::write_png does, so a screenshot of
// an unscaled frame equals `afterglow run --output x.png` byte for byte.
Pixels produce_frame(ag::Pipeline& pipeline, const ag::FrameInputs& inputs);

// The same conversion on its own (also for the A/B view's second image).
Pixels to_pixels(const ag::Image& image);

} // namespace viewer
