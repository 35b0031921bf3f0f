#include "samples/viewer/swapchain_format.h"

#include "samples/cli/output_encoding.h"

#include <cstring>

namespace viewer {

namespace {

bool offered(const std::vector<VkSurfaceFormatKHR>& formats, VkFormat f, VkColorSpaceKHR cs) {
    for (const VkSurfaceFormatKHR& s : formats)
        if (s.format == f && s.colorSpace == cs) return true;
    return false;
}

} // namespace

GraphOutput graph_output(const ag::config::GraphConfig& graph) {
    GraphOutput g;
    if (graph.outputs.empty()) return g;
    const auto e = ag::cli::output_encoding(graph, graph.outputs.front().first);
    if (e && e->transfer == ag::Transfer::Pq) g = {GraphOutput::Pq, e->peak_nits};
    if (e && e->transfer == ag::Transfer::Linear) g.encoding = GraphOutput::Scrgb;
    return g;
}

SwapchainChoice choose_swapchain_format(const std::vector<VkSurfaceFormatKHR>& formats,
                                        const GraphOutput& graph) {
    SwapchainChoice c;
    if (graph.encoding == GraphOutput::Pq &&
        offered(formats, VK_FORMAT_A2B10G10R10_UNORM_PACK32, VK_COLOR_SPACE_HDR10_ST2084_EXT)) {
        c.format = {VK_FORMAT_A2B10G10R10_UNORM_PACK32, VK_COLOR_SPACE_HDR10_ST2084_EXT};
        c.hdr = true;
        c.note = "HDR10 swapchain (ST 2084, A2B10G10R10_UNORM)";
        return c;
    }
    if (graph.encoding == GraphOutput::Scrgb &&
        offered(formats, VK_FORMAT_R16G16B16A16_SFLOAT, VK_COLOR_SPACE_EXTENDED_SRGB_LINEAR_EXT)) {
        c.format = {VK_FORMAT_R16G16B16A16_SFLOAT, VK_COLOR_SPACE_EXTENDED_SRGB_LINEAR_EXT};
        c.hdr = true;
        c.note = "scRGB swapchain (extended sRGB linear, R16G16B16A16_SFLOAT)";
        return c;
    }
    // UNORM first: an SDR graph's output is display-encoded already (its gamma node), so the
    // bytes go in unchanged and the screen shows them as they are.
    for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM,
                          VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB})
        if (offered(formats, want, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR)) {
            c.format = {want, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR};
            break;
        }
    if (graph.encoding == GraphOutput::Sdr)
        c.note = "SDR swapchain (8-bit sRGB)";
    else
        c.note = std::string("SDR fallback: the graph ends in ") +
                 (graph.encoding == GraphOutput::Pq ? "PQ" : "scRGB") +
                 " but the display offers no " +
                 (graph.encoding == GraphOutput::Pq ? "HDR10 (ST 2084 + A2B10G10R10)"
                                                    : "scRGB (extended sRGB linear + fp16)") +
                 " swapchain; the picture is shown as sRGB and looks wrong (use curve srgb)";
    return c;
}

VkHdrMetadataEXT hdr_metadata(const SwapchainChoice& choice, const GraphOutput& graph) {
    const bool hdr10 = choice.format.colorSpace == VK_COLOR_SPACE_HDR10_ST2084_EXT;
    // BT.2020 or BT.709 primaries, D65.
    const float p[4][2] = {{hdr10 ? 0.708f : 0.640f, hdr10 ? 0.292f : 0.330f},
                           {hdr10 ? 0.170f : 0.300f, hdr10 ? 0.797f : 0.600f},
                           {hdr10 ? 0.131f : 0.150f, hdr10 ? 0.046f : 0.060f},
                           {0.3127f, 0.3290f}};
    VkHdrMetadataEXT m{VK_STRUCTURE_TYPE_HDR_METADATA_EXT};
    m.displayPrimaryRed = {p[0][0], p[0][1]};
    m.displayPrimaryGreen = {p[1][0], p[1][1]};
    m.displayPrimaryBlue = {p[2][0], p[2][1]};
    m.whitePoint = {p[3][0], p[3][1]};
    m.maxLuminance = float(graph.peak_nits);
    m.minLuminance = 0.0f;
    m.maxContentLightLevel = float(graph.peak_nits); // the gamma node clips there
    m.maxFrameAverageLightLevel = 0.0f;              // unknown
    return m;
}

std::vector<const char*> hdr_extensions(const std::vector<VkExtensionProperties>& available,
                                        bool instance) {
    const char* want =
        instance ? VK_EXT_SWAPCHAIN_COLOR_SPACE_EXTENSION_NAME : VK_EXT_HDR_METADATA_EXTENSION_NAME;
    for (const VkExtensionProperties& e : available)
        if (std::strcmp(e.extensionName, want) == 0) return {want};
    return {};
}

} // namespace viewer
