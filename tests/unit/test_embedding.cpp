// Embedding: afterglow on a host's device and images, recorded into the host's command
// buffers. The recorded path is checked against the CPU path on the same frames (same
// shaders, same device: any difference is the boundary's), under validation and
// synchronisation validation (the fixture fails on any message), with no host-visible
// memory left in the executor.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/io/half.h"
#include "engine/pipeline.h"
#include "engine/shipped/shipped.h"
#include "samples/embed/described.h"
#include "samples/embed/host.h"
#include "support/vulkan_test.h"

#include <algorithm>
#include <cmath>

using namespace ag;

namespace {

class EmbeddingTest : public test::VulkanTest {
  protected:
    // Records four frames of `config` and runs them on the CPU path; the frames are shot
    // frames first_shot, first_shot + 1, ...; returns the largest difference.
    float recorded_vs_cpu(const config::GraphConfig& config, uint32_t first_shot);
};

// An HDR frame with a range of values (0 .. ~12) and structure for bloom and exposure.
Image hdr_frame(uint32_t w, uint32_t h, int frame) {
    Image img(w, h, 4);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            float* p = img.at(x, y);
            const float u = (x + 0.5f) / w, v = (y + 0.5f) / h;
            const bool light =
                std::abs(u - 0.3f - 0.1f * frame) < 0.06f && std::abs(v - 0.5f) < 0.06f;
            p[0] = light ? 12.0f : 0.6f * u;
            p[1] = light ? 10.0f : 0.4f * v;
            p[2] = light ? 8.0f : 0.2f + 0.1f * std::sin(9.0f * u);
            p[3] = 1.0f;
        }
    return img;
}

// The texel bytes of `img` in `format`, as the CPU path converts them.
std::vector<uint8_t> texels(const Image& img, VkFormat format) {
    std::vector<uint8_t> out;
    for (float v : img.data) {
        if (format == VK_FORMAT_R32G32B32A32_SFLOAT) {
            uint8_t b[4];
            std::memcpy(b, &v, 4);
            out.insert(out.end(), b, b + 4);
        } else if (format == VK_FORMAT_R16G16B16A16_SFLOAT) {
            const uint16_t hv = float_to_half(v);
            uint8_t b[2];
            std::memcpy(b, &hv, 2);
            out.insert(out.end(), b, b + 2);
        } else {
            ADD_FAILURE() << "unexpected input format " << format;
            return {};
        }
    }
    return out;
}

float texel(const uint8_t* p, VkFormat format, size_t i) {
    if (format == VK_FORMAT_R8G8B8A8_UNORM) return p[i] / 255.0f;
    if (format == VK_FORMAT_R16G16B16A16_SFLOAT) {
        uint16_t h;
        std::memcpy(&h, p + 2 * i, 2);
        return half_to_float(h);
    }
    float f;
    std::memcpy(&f, p + 4 * i, 4);
    return f;
}

size_t texel_bytes(VkFormat f) {
    return f == VK_FORMAT_R8G8B8A8_UNORM ? 4 : f == VK_FORMAT_R16G16B16A16_SFLOAT ? 8 : 16;
}

} // namespace

float EmbeddingTest::recorded_vs_cpu(const config::GraphConfig& config, uint32_t first_shot) {
    const uint32_t w = 64, h = 48;
    const int frames = 4;
    config::SceneInfo scene;
    scene.width = w;
    scene.height = h;

    // The host's images and their states at the boundary.
    EmbedOptions embed;
    embed.frames_in_flight = 2;
    embed.images = {{"scene.color",
                     {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL},
                     {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL}},
                    {"final",
                     {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
                     {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL}}};
    Pipeline gpu(*ctx, *shaders, config, scene, embed);
    Pipeline cpu(*ctx, *shaders, config, scene);
    EXPECT_EQ(gpu.host_visible_bytes(), 0u) << "the recorded path keeps staging memory";
    EXPECT_GT(cpu.host_visible_bytes(), 0u);

    const VkFormat in_format = gpu.host_format("scene.color");
    const VkFormat out_format = gpu.host_format("final");
    VkPhysicalDevice pd = ctx->physical_device();
    VkDevice d = ctx->device();
    host::Image color = host::make_image(
        pd, d, in_format, w, h,
        VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT);
    host::Image out[2];
    for (auto& o : out)
        o = host::make_image(pd, d, out_format, w, h,
                             VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_STORAGE_BIT |
                                 VK_IMAGE_USAGE_SAMPLED_BIT);
    host::Buffer upload = host::make_host_buffer(pd, d, size_t(w) * h * texel_bytes(in_format),
                                                 VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    host::Buffer readback = host::make_host_buffer(pd, d, size_t(w) * h * texel_bytes(out_format),
                                                   VK_BUFFER_USAGE_TRANSFER_DST_BIT);

    float worst = 0;
    for (int k = 0; k < frames; ++k) {
        const Image frame = hdr_frame(w, h, k);
        const float dt = 1.0f / (30.0f + 10.0f * k);
        const uint32_t shot = first_shot + uint32_t(k);
        cpu.run({.color = frame, .dt_s = dt, .shot_frame = shot});
        const Image want = cpu.output("final");

        const std::vector<uint8_t> bytes = texels(frame, in_format);
        EXPECT_EQ(bytes.size(), upload.bytes);
        if (bytes.size() != upload.bytes) break;
        std::memcpy(upload.mapped, bytes.data(), bytes.size());
        host::Image& target = out[k % 2];
        ctx->submit_and_wait([&](VkCommandBuffer cmd) {
            if (k == 0)
                host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_UNDEFINED,
                              VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_NONE, 0,
                              VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
            host::copy_from_buffer(cmd, upload, color, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
            gpu.record(
                cmd, uint64_t(k),
                {{"scene.color", host::described(color)}, {"final", host::described(target)}}, dt,
                shot);
            host::copy_to_buffer(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback);
        });
        EXPECT_EQ(want.data.size(), size_t(w) * h * 4);
        if (want.data.size() != size_t(w) * h * 4) break;
        const auto* got = static_cast<const uint8_t*>(readback.mapped);
        for (size_t i = 0; i < want.data.size(); ++i)
            worst = std::max(worst, std::abs(texel(got, out_format, i) - want.data[i]));
        // Timings of the frame the host has seen finish; a later one is not recorded yet.
        if (ctx->properties().limits.timestampComputeAndGraphics) {
            EXPECT_EQ(gpu.frame_timings(uint64_t(k)).size(), gpu.plan().steps.size());
            EXPECT_TRUE(gpu.frame_timings(uint64_t(k + 1)).empty());
        }
    }
    host::destroy(d, color);
    for (auto& o : out)
        host::destroy(d, o);
    host::destroy(d, upload);
    host::destroy(d, readback);
    return worst;
}

TEST_F(EmbeddingTest, RecordedFramesMatchTheCpuPathWithNoHostVisibleMemory) {
    // Same shaders on the same device and the same input bytes: the paths differ only at
    // the boundary, so the result may differ by at most one code in 8 bits.
    const float worst = recorded_vs_cpu(shipped::load_config("default.json"), 0);
    EXPECT_LE(worst * 255.0f, 1.0f) << "largest difference " << worst;
}

TEST_F(EmbeddingTest, RecordedFilmGrainFollowsTheShotFrameAsTheCpuPathDoes) {
    // record() writes the shot frame into the inline frame constants as run() uploads it:
    // the same grain on both paths for shot frames 1001..1004. Same shaders and input bytes,
    // so the paths should agree exactly; allowed: one fp16 ulp of the largest output
    // (12 (1 + 0.2 * 2 sqrt 3) < 32: 2^-6). Recorded without the shot frame, the grain
    // (intensity 0.2) differs by about 0.2 of the colour and this fails (checked).
    const char* json = R"({"version": "1.0", "passes": [
        {"id": "grain", "type": "film_grain", "inputs": {"color": "scene.color"},
         "params": {"intensity": 0.2, "grain_size_px": 1}}],
      "outputs": {"final": "grain.color"}})";
    const float worst = recorded_vs_cpu(config::parse(json, "grain.json"), 1001);
    EXPECT_LE(worst, std::exp2(-6.0f)) << "largest difference " << worst;
}

TEST_F(EmbeddingTest, RecordRefusesAMissingHostImageAndTheCpuPath) {
    config::SceneInfo scene;
    scene.width = 32;
    scene.height = 32;
    EmbedOptions embed;
    embed.images = {{"final",
                     {VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
                     {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL}}};
    Pipeline gpu(*ctx, *shaders, shipped::load_config("minimal.json"), scene, embed);
    EXPECT_THROW(gpu.run({.color = Image(32, 32, 4)}), Error);
    try {
        ctx->submit_and_wait([&](VkCommandBuffer cmd) { gpu.record(cmd, 0, {}); });
        FAIL() << "record without the host image";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no host image given for"), std::string::npos)
            << e.what();
    }
    EmbedOptions wrong = embed;
    wrong.images[0].name = "finale";
    try {
        Pipeline p(*ctx, *shaders, shipped::load_config("minimal.json"), scene, wrong);
        FAIL() << "a binding to no output";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("host image 'finale'"), std::string::npos) << e.what();
    }
}
