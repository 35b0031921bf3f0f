#pragma once
// Where the presented pixels come from: the ONE place that runs the graph for a frame.
//
// Today this is afterglow's CPU-image path (ag::Pipeline::run, then output() reads the
// result back to host memory) on the engine's own headless device; the presenter uploads
// the bytes into the swapchain image on its own device. When the embedding API's
// record(VkCommandBuffer) path lands (issue 11), this becomes: adopt the presenter's
// device, record the graph into the presenter's command buffer with the swapchain image
// (or a blit source) as the graph's output, and drop the readback.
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
