// The viewer's swapchain choice (samples/viewer/swapchain_format.h) against stubbed lists of
// surface formats: lavapipe's surfaces offer no HDR colour space, so the lists here are the
// ones HDR displays report (an HDR10 monitor on Windows/NVIDIA lists A2B10G10R10 with
// HDR10_ST2084 and fp16 with EXTENDED_SRGB_LINEAR beside the 8-bit sRGB formats).
#include "samples/viewer/swapchain_format.h"

#include "engine/config/config.h"
#include "engine/config/shipped_config.h"

#include <cstring>
#include <gtest/gtest.h>

using namespace viewer;

namespace {

const VkSurfaceFormatKHR kBgra8{VK_FORMAT_B8G8R8A8_UNORM, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR};
const VkSurfaceFormatKHR kRgba8Srgb{VK_FORMAT_R8G8B8A8_SRGB, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR};
const VkSurfaceFormatKHR kHdr10{VK_FORMAT_A2B10G10R10_UNORM_PACK32,
                                VK_COLOR_SPACE_HDR10_ST2084_EXT};
const VkSurfaceFormatKHR kScrgb{VK_FORMAT_R16G16B16A16_SFLOAT,
                                VK_COLOR_SPACE_EXTENDED_SRGB_LINEAR_EXT};
// Traps: the right format in the wrong colour space, and the other 10-bit order.
const VkSurfaceFormatKHR k10BitSdr{VK_FORMAT_A2B10G10R10_UNORM_PACK32,
                                   VK_COLOR_SPACE_SRGB_NONLINEAR_KHR};
const VkSurfaceFormatKHR kFp16Sdr{VK_FORMAT_R16G16B16A16_SFLOAT, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR};
const VkSurfaceFormatKHR kHdr10Argb{VK_FORMAT_A2R10G10B10_UNORM_PACK32,
                                    VK_COLOR_SPACE_HDR10_ST2084_EXT};

const std::vector<VkSurfaceFormatKHR> kHdrDisplay = {kBgra8, kRgba8Srgb, k10BitSdr, kHdr10, kScrgb};
const std::vector<VkSurfaceFormatKHR> kSdrDisplay = {kBgra8, kRgba8Srgb, k10BitSdr, kFp16Sdr,
                                                     kHdr10Argb};

bool same(const VkSurfaceFormatKHR& a, const VkSurfaceFormatKHR& b) {
    return a.format == b.format && a.colorSpace == b.colorSpace;
}

TEST(HdrSwapchain, AnHdrGraphOnAnHdrDisplayGetsItsSwapchain) {
    SwapchainChoice c = choose_swapchain_format(kHdrDisplay, {GraphOutput::Pq, 1000});
    EXPECT_TRUE(same(c.format, kHdr10));
    EXPECT_TRUE(c.hdr);
    EXPECT_EQ(c.note, "HDR10 swapchain (ST 2084, A2B10G10R10_UNORM)");
    c = choose_swapchain_format(kHdrDisplay, {GraphOutput::Scrgb, 1000});
    EXPECT_TRUE(same(c.format, kScrgb));
    EXPECT_TRUE(c.hdr);
    EXPECT_NE(c.note.find("scRGB"), std::string::npos);
}

TEST(HdrSwapchain, AnSdrGraphStaysSdrWhateverTheDisplayOffers) {
    const SwapchainChoice c = choose_swapchain_format(kHdrDisplay, {GraphOutput::Sdr, 1000});
    EXPECT_TRUE(same(c.format, kBgra8)) << "UNORM first, as before";
    EXPECT_FALSE(c.hdr);
    EXPECT_EQ(c.note, "SDR swapchain (8-bit sRGB)");
    // Only sRGB formats: the first in the viewer's order.
    EXPECT_TRUE(same(choose_swapchain_format({kRgba8Srgb}, {}).format, kRgba8Srgb));
}

TEST(HdrSwapchain, WithoutTheHdrColourSpaceItFallsBackToSdrAndSaysSo) {
    // 10-bit and fp16 formats in the SDR colour space, and the ARGB order of HDR10 (which
    // HostBinding does not take), are not HDR10 or scRGB swapchains.
    for (GraphOutput::Encoding e : {GraphOutput::Pq, GraphOutput::Scrgb}) {
        const SwapchainChoice c = choose_swapchain_format(kSdrDisplay, {e, 1000});
        EXPECT_TRUE(same(c.format, kBgra8));
        EXPECT_FALSE(c.hdr);
        EXPECT_NE(c.note.find("SDR fallback"), std::string::npos) << c.note;
        EXPECT_NE(c.note.find(e == GraphOutput::Pq ? "ends in PQ" : "ends in scRGB"),
                  std::string::npos)
            << c.note;
    }
    // Lavapipe under Xvfb: the 8-bit formats alone.
    const SwapchainChoice lvp = choose_swapchain_format({kBgra8, kRgba8Srgb}, {GraphOutput::Pq});
    EXPECT_TRUE(same(lvp.format, kBgra8));
    EXPECT_NE(lvp.note.find("no HDR10 (ST 2084 + A2B10G10R10) swapchain"), std::string::npos);
    // Nothing usable at all: UNDEFINED, which the presenter refuses.
    EXPECT_EQ(choose_swapchain_format({k10BitSdr}, {}).format.format, VK_FORMAT_UNDEFINED);
    EXPECT_EQ(choose_swapchain_format({}, {GraphOutput::Pq}).format.format, VK_FORMAT_UNDEFINED);
}

TEST(HdrSwapchain, MetadataNamesTheSwapchainsPrimariesAndTheGraphsPeak) {
    const GraphOutput pq{GraphOutput::Pq, 600};
    VkHdrMetadataEXT m = hdr_metadata(choose_swapchain_format(kHdrDisplay, pq), pq);
    EXPECT_EQ(m.sType, VK_STRUCTURE_TYPE_HDR_METADATA_EXT);
    EXPECT_FLOAT_EQ(m.displayPrimaryRed.x, 0.708f); // BT.2020
    EXPECT_FLOAT_EQ(m.displayPrimaryGreen.y, 0.797f);
    EXPECT_FLOAT_EQ(m.whitePoint.x, 0.3127f);
    EXPECT_FLOAT_EQ(m.maxLuminance, 600.0f);
    EXPECT_FLOAT_EQ(m.maxContentLightLevel, 600.0f);
    EXPECT_FLOAT_EQ(m.maxFrameAverageLightLevel, 0.0f) << "unknown";
    const GraphOutput sc{GraphOutput::Scrgb, 1000};
    m = hdr_metadata(choose_swapchain_format(kHdrDisplay, sc), sc);
    EXPECT_FLOAT_EQ(m.displayPrimaryRed.x, 0.64f); // BT.709
}

TEST(HdrSwapchain, ExtensionsAreAskedForOnlyWhereOffered) {
    VkExtensionProperties colorspace{}, metadata{}, other{};
    std::strcpy(colorspace.extensionName, VK_EXT_SWAPCHAIN_COLOR_SPACE_EXTENSION_NAME);
    std::strcpy(metadata.extensionName, VK_EXT_HDR_METADATA_EXTENSION_NAME);
    std::strcpy(other.extensionName, "VK_KHR_surface");
    auto only = [](const std::vector<const char*>& v) {
        return v.size() == 1 ? std::string(v[0]) : std::to_string(v.size()) + " names";
    };
    EXPECT_EQ(only(hdr_extensions({other, colorspace}, true)),
              VK_EXT_SWAPCHAIN_COLOR_SPACE_EXTENSION_NAME);
    EXPECT_EQ(only(hdr_extensions({other, metadata}, false)), VK_EXT_HDR_METADATA_EXTENSION_NAME);
    EXPECT_TRUE(hdr_extensions({other, metadata}, true).empty());
    EXPECT_TRUE(hdr_extensions({other}, false).empty());
}

TEST(HdrSwapchain, TheGraphsGammaNodeSaysWhatItEndsIn) {
    auto output_of = [](const std::string& params) {
        return graph_output(ag::config::parse(
            R"({"version": "1.0", "passes": [{"id": "g", "type": "gamma",
                "inputs": {"color": "scene.color"}, "params": )" +
                params + R"(}], "outputs": {"final": "g.color"}})",
            "g.json"));
    };
    GraphOutput g = output_of(R"({"curve": "pq", "peak_nits": 600})");
    EXPECT_EQ(g.encoding, GraphOutput::Pq);
    EXPECT_EQ(g.peak_nits, 600);
    EXPECT_EQ(output_of(R"({"curve": "scrgb"})").encoding, GraphOutput::Scrgb);
    EXPECT_EQ(output_of(R"({"curve": "hlg"})").encoding, GraphOutput::Sdr) << "no HLG swapchain";
    EXPECT_EQ(output_of(R"({"curve": "pq", "direction": "decode"})").encoding, GraphOutput::Sdr);
    EXPECT_EQ(graph_output(ag::shipped::load_config("default.json")).encoding, GraphOutput::Sdr);
}

} // namespace
