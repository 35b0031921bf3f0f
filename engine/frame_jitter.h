#pragma once
// Which sub-pixel jitter a frame gets (the sequence: engine/nodes/jitter.h).
//
// A graph wants jitter when an enabled node has a flag parameter `jitter` that is on (taa
// declares one, default on): the declaration sits in the node's own parameter table, so a
// host's own node types can declare it too, and a user can turn it off per node.
//
// Who picks: the host, when it passes a jitter_px other than (0, 0) (FrameInputs, FrameValues:
// its own wins; (0, 0) is the default and means "none given"). Otherwise the pipeline, in
// run() and record() alike (so the CLI and the viewer's recorded frames get it too): where
// the graph wants jitter and the pipeline renders the scene itself (its G-buffer is the only
// image it can jitter; an image or EXR input is taken as it is, unjittered), the sequence's
// offset for the pipeline's frame count, jitter_for_frame(frames run before this one).
#include "engine/config/builder.h"
#include "engine/config/config.h"

#include <array>
#include <cstdint>

namespace ag {

bool wants_jitter(const config::GraphConfig& config);

// The jitter_px of frame `frame_count` (frames this pipeline ran before it), by the rule
// above; `host` is what the host passed.
std::array<float, 2> frame_jitter(const config::GraphConfig& config, const config::SceneInfo& scene,
                                  std::array<float, 2> host, uint64_t frame_count);

} // namespace ag
