#pragma once
// The viewer's own barriers around the graph (the presenter's copies and blits, the upload
// of an EXR input, the probe's and the scopes' buffers): the engine's helpers
// (engine/vk/barrier.h), with the stages first, as the viewer's call sites read.
#include "engine/vk/barrier.h"

namespace viewer {

inline void image_barrier(VkCommandBuffer cmd, VkImage image, VkPipelineStageFlags2 src_stage,
                          VkAccessFlags2 src_access, VkPipelineStageFlags2 dst_stage,
                          VkAccessFlags2 dst_access, VkImageLayout from, VkImageLayout to) {
    ag::vk::image_barrier(cmd, image, from, to, src_stage, src_access, dst_stage, dst_access);
}

using ag::vk::memory_barrier;

} // namespace viewer
