#pragma once
// The compiler's host phase (docs/embedding.md, "Output formats"): a host output image in a
// format other than its graph resource's. RGBA16F, RGBA32F and RGBA8 UNORM are storage
// formats: the resource is retyped and its last pass writes straight into the host image.
// R8G8B8A8_SRGB cannot be a storage image: the resource becomes the graph's own RGBA8 image
// (its values are display-encoded already) and a copy pass moves its bytes into the host
// image unchanged. B8G8R8A8 UNORM/SRGB: a pointwise swizzle (fused into the last chain)
// writes B, G, R, A into an RGBA8 image first, then the same copy. The plan's host entry then
// names the copy's destination; its barriers are placed and verified like any others.
#include "engine/graph/plan.h"

#include <vector>

namespace ag::graph {

// Does any host image differ from its resource's format?
bool host_targets_differ(const Graph& g, const std::vector<HostBoundary>& host);
// Rewrites g and host as above; throws ag::Error (Config) naming the resource and the format
// for a host input of another format, a format it cannot write, or an output other passes read.
void retarget_host_outputs(Graph& g, std::vector<HostBoundary>& host);
// "VK_FORMAT_R8G8B8A8_SRGB" for the formats above and the graph's own, else "VkFormat <n>".
std::string vk_format_name(VkFormat f);
// The formats a host binding of an output may name (a host input takes its resource's).
std::vector<VkFormat> host_output_formats();

// The usage flags the host image of boundary `h` must have been created with: what the
// plan's steps do with its physical image (STORAGE, SAMPLED, TRANSFER_SRC/DST). 0 when
// every pass touching it was culled.
VkImageUsageFlags host_usage(const Plan& plan, const HostBoundary& h);
// "STORAGE|TRANSFER_SRC" (Vulkan's names without VK_IMAGE_USAGE_ and _BIT); "none" for 0.
std::string image_usage_names(VkImageUsageFlags usage);

} // namespace ag::graph
