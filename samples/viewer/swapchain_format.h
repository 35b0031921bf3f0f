#pragma once
// The viewer's swapchain format and colour space (issue 28, item 3): HDR10 (SMPTE ST 2084
// in A2B10G10R10) or scRGB (extended sRGB linear in fp16) when the surface offers it and the
// graph ends in that encoding, else 8-bit SDR. Pure functions of what Vulkan reported, so
// the tests feed them stubbed lists (lavapipe's surfaces offer no HDR colour space).
#include "engine/config/config.h"

#include <string>
#include <vector>
#include <vulkan/vulkan.h>

namespace viewer {

// What the graph's last node writes (its gamma node's curve), and for PQ the peak it clips
// to (the HDR10 metadata's mastering peak and MaxCLL).
struct GraphOutput {
    enum Encoding { Sdr, Pq, Scrgb } encoding = Sdr;
    double peak_nits = 1000;
};

// What the graph's first output is encoded in (its gamma node: samples/cli/output_encoding.h).
GraphOutput graph_output(const ag::config::GraphConfig& graph);

struct SwapchainChoice {
    VkSurfaceFormatKHR format{VK_FORMAT_UNDEFINED, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR};
    bool hdr = false; // an HDR colour space: set VK_EXT_hdr_metadata (hdr_metadata())
    std::string note; // one line for the screen and stdout: what was chosen, and why
};

// formats: vkGetPhysicalDeviceSurfaceFormatsKHR's list. format.format is UNDEFINED when not
// even an 8-bit RGBA/BGRA sRGB format is offered (the caller refuses to run).
SwapchainChoice choose_swapchain_format(const std::vector<VkSurfaceFormatKHR>& formats,
                                        const GraphOutput& graph);

// The static metadata of a chosen HDR swapchain (CTA-861.3 through VK_EXT_hdr_metadata): the
// primaries and D65 white of its colour space (BT.2020 for HDR10, BT.709 for scRGB), the
// peak as mastering maximum and MaxCLL, MaxFALL 0 (unknown).
VkHdrMetadataEXT hdr_metadata(const SwapchainChoice& choice, const GraphOutput& graph);

// The extensions among `available` that an HDR choice needs: the instance's
// VK_EXT_swapchain_colorspace (without it no HDR colour space is listed), the device's
// VK_EXT_hdr_metadata.
std::vector<const char*> hdr_extensions(const std::vector<VkExtensionProperties>& available,
                                        bool instance);

} // namespace viewer
