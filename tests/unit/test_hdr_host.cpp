// HostBinding takes the formats HDR swapchains use (issue 28, item 3): A2B10G10R10_UNORM_PACK32
// (HDR10) and R16G16B16A16_SFLOAT (scRGB) as outputs, written by the graph's last pass as
// storage images. Recorded into a host command buffer under validation and synchronisation
// validation (the fixture fails on any message), read back by the host and compared with the
// CPU path's pixels of the same graph.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/graph/host_targets.h"
#include "engine/io/half.h"
#include "engine/pipeline.h"
#include "samples/embed/host.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstring>
#include <gtest/gtest.h>

using namespace ag;

namespace {

constexpr uint32_t kW = 64, kH = 8;

std::string graph(const std::string& curve) {
    return R"({"version": "1.0", "passes": [{"id": "out", "type": "gamma",
        "inputs": {"color": "scene.color"}, "params": {"curve": ")" +
           curve + R"("}}], "outputs": {"final": "out.color"}})";
}

// Linear light from black to past the 1000 cd/m² peak (1.0 = 203 cd/m²), in four hues.
Image input() {
    Image img(kW, kH, 4, 1.0f);
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const float v = x == 0 ? 0.0f : std::exp2(float(x) / 4.0f - 10.0f);
            img.at(x, y)[0] = v;
            img.at(x, y)[1] = v * float(1 + y % 4) / 4.0f;
            img.at(x, y)[2] = v * float(4 - y % 4) / 4.0f;
        }
    return img;
}

class HdrHost : public test::VulkanTest {
  protected:
    // The host's frame: upload `in` into its RGBA32F input, record the graph with "final"
    // bound to an image of `format`, copy that image into a buffer; its bytes.
    std::vector<uint8_t> record(Pipeline& p, VkFormat format, const Image& in) {
        const VkPhysicalDevice pd = ctx->physical_device();
        const VkDevice d = ctx->device();
        const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT |
                                        VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                        VK_IMAGE_USAGE_TRANSFER_DST_BIT;
        host::Image color = host::make_image(pd, d, VK_FORMAT_R32G32B32A32_SFLOAT, kW, kH, usage);
        host::Image out = host::make_image(pd, d, format, kW, kH, usage);
        host::Buffer up =
            host::make_host_buffer(pd, d, in.data.size() * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
        const size_t texel = format == VK_FORMAT_A2B10G10R10_UNORM_PACK32 ? 4 : 8;
        host::Buffer down = host::make_host_buffer(pd, d, size_t(kW) * kH * texel,
                                                   VK_BUFFER_USAGE_TRANSFER_DST_BIT);
        std::memcpy(up.mapped, in.data.data(), in.data.size() * 4);
        ctx->submit_and_wait([&](VkCommandBuffer cmd) {
            host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_UNDEFINED,
                          VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_NONE, 0,
                          VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
            host::copy_from_buffer(cmd, up, color, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
            host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                          VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                          VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                          VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
            p.record(cmd, 0,
                     {{"scene.color", {color.image, color.view, color.format, {kW, kH}, usage}},
                      {"final", {out.image, out.view, out.format, {kW, kH}, usage}}});
            // The graph leaves "final" as its `after` state says: TRANSFER_SRC for a copy.
            host::copy_to_buffer(cmd, out, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, down);
        });
        const auto* bytes = static_cast<const uint8_t*>(down.mapped);
        std::vector<uint8_t> result(bytes, bytes + down.bytes);
        host::destroy(d, color);
        host::destroy(d, out);
        host::destroy(d, up);
        host::destroy(d, down);
        return result;
    }
    Pipeline make(const std::string& curve, VkFormat format) {
        config::SceneInfo scene;
        scene.width = kW;
        scene.height = kH;
        EmbedOptions embed;
        const graph::Access writes{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                   VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL};
        embed.images = {{"scene.color", writes, writes},
                        {"final",
                         {VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
                         {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                          VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL},
                         format}};
        return Pipeline(*ctx, *shaders, config::parse(graph(curve), "hdr.json"), scene, embed);
    }
    Image cpu(const std::string& curve) {
        config::SceneInfo scene;
        scene.width = kW;
        scene.height = kH;
        Pipeline p(*ctx, *shaders, config::parse(graph(curve), "hdr.json"), scene);
        FrameInputs f;
        f.color = input();
        p.run(f);
        return p.output("final");
    }
};

TEST_F(HdrHost, Hdr10OutputIsWrittenAsTenBitCodesOfThePqSignal) {
    Pipeline p = make("pq", VK_FORMAT_A2B10G10R10_UNORM_PACK32);
    const HostRequirements req = p.host_requirements("final");
    EXPECT_EQ(req.format, VK_FORMAT_A2B10G10R10_UNORM_PACK32);
    EXPECT_TRUE(req.usage & VK_IMAGE_USAGE_STORAGE_BIT) << "a storage image: no copy pass";
    const graph::Step& last = p.plan().steps.back();
    EXPECT_NE(p.plan().graph.passes()[last.pass].kind(), graph::PassKind::Copy);
    const std::vector<uint8_t> bytes = record(p, req.format, input());
    const Image ref = cpu("pq"); // the same pass into RGBA32F
    double worst = 0;
    int distinct = 0, previous = -1;
    for (uint32_t i = 0; i < kW * kH; ++i) {
        uint32_t word;
        std::memcpy(&word, &bytes[i * 4], 4);
        for (uint32_t c = 0; c < 3; ++c) {
            const double code = double(word >> (10 * c) & 1023u);
            // Vulkan's float → UNORM conversion may give either neighbour of v * 1023.
            const double want = ref.data[i * 4 + c] * 1023.0;
            worst = std::max(worst, std::abs(code - want));
            EXPECT_LE(std::abs(code - want), 1.0) << "texel " << i << " channel " << c;
        }
        EXPECT_EQ(word >> 30, 3u) << "alpha 1 is the 2-bit code 3";
        if (i < kW && int(word & 1023u) != previous) {
            ++distinct;
            previous = int(word & 1023u);
        }
    }
    EXPECT_GT(distinct, 40) << "the ramp spans the codes, not one value";
    std::printf("[ hdr host ] A2B10G10R10: max %.3g codes from the CPU path's PQ signal x 1023\n",
                worst);
}

TEST_F(HdrHost, ScrgbOutputInHalfFloatIsTheCpuPathsBitForBit) {
    Pipeline p = make("scrgb", VK_FORMAT_R16G16B16A16_SFLOAT);
    EXPECT_EQ(p.host_requirements("final").format, VK_FORMAT_R16G16B16A16_SFLOAT);
    const std::vector<uint8_t> bytes = record(p, VK_FORMAT_R16G16B16A16_SFLOAT, input());
    const Image ref = cpu("scrgb"); // RGBA16F in the graph too: the same store
    for (uint32_t i = 0; i < kW * kH * 4; ++i) {
        uint16_t h;
        std::memcpy(&h, &bytes[i * 2], 2);
        EXPECT_EQ(half_to_float(h), ref.data[i]) << "value " << i;
    }
    // scRGB's 1.0 is 80 cd/m²: input 1.0 (203 cd/m²) is 2.54.
    EXPECT_NEAR(ref.at(40, 0)[0], 203.0 / 80, 0.01);
}

TEST_F(HdrHost, TheHdrFormatsAreListedAndAnotherTenBitOrderIsNamedAsRefused) {
    const std::vector<VkFormat> f = graph::host_output_formats();
    EXPECT_NE(std::find(f.begin(), f.end(), VK_FORMAT_A2B10G10R10_UNORM_PACK32), f.end());
    EXPECT_NE(std::find(f.begin(), f.end(), VK_FORMAT_R16G16B16A16_SFLOAT), f.end());
    try {
        make("pq", VK_FORMAT_A2R10G10B10_UNORM_PACK32); // no storage on most devices
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("VK_FORMAT_A2B10G10R10_UNORM_PACK32"),
                  std::string::npos)
            << e.what();
    }
}

} // namespace
