// Host images described and checked (issue 24, item 2): Pipeline::host_requirements says
// what a bound image must be, and record() turns each host mistake (wrong format, wrong
// size, a missing usage flag, a field left undescribed, a binding left out, a name the graph
// does not have) into one ag::Error that names the binding as the host named it, before it
// records anything. Under
// validation and synchronisation validation (the fixture fails on any message), so a
// refused frame leaves nothing half-recorded for the layers to find. Also: every Vulkan
// object afterglow creates carries a debug-utils name.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/graph/host_targets.h"
#include "engine/pipeline.h"
#include "engine/shipped/shipped.h"
#include "samples/embed/host.h"
#include "support/vulkan_test.h"

#include <set>

using namespace ag;

namespace {

constexpr uint32_t kW = 64, kH = 48;

const graph::Access kUndefined{VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE,
                               VK_IMAGE_LAYOUT_UNDEFINED};
// The host wrote its inputs in a compute shader, in GENERAL (docs/embedding.md).
const graph::Access kHostWrites{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL};
const graph::Access kCopyRead{VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                              VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL};

class HostImages : public test::VulkanTest {
  protected:
    // minimal.json: scene.color → gamma "out" → output "final" (the resource "out.color").
    Pipeline make(VkFormat final_format = VK_FORMAT_UNDEFINED,
                  const std::string& config = "minimal.json") {
        config::SceneInfo scene;
        scene.width = kW;
        scene.height = kH;
        EmbedOptions embed;
        embed.images = {{"scene.color", kHostWrites, kHostWrites},
                        {"final", kUndefined, kCopyRead, final_format}};
        return Pipeline(*ctx, *shaders, shipped::load_config(config), scene, embed);
    }
    host::Image image(VkFormat format, uint32_t w, uint32_t h, VkImageUsageFlags usage) {
        made.push_back(
            host::make_image(ctx->physical_device(), ctx->device(), format, w, h, usage));
        return made.back();
    }
    static graph::HostImage described(const host::Image& i, VkImageUsageFlags usage) {
        return {i.image, i.view, i.format, {i.width, i.height}, usage};
    }
    // The message of the ag::Error record() throws for these images ("" if none).
    std::string record_error(Pipeline& p, const std::map<std::string, graph::HostImage>& images) {
        try {
            ctx->submit_and_wait([&](VkCommandBuffer cmd) { p.record(cmd, 0, images); });
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    }
    void TearDown() override {
        for (host::Image& i : made)
            host::destroy(ctx->device(), i);
        test::VulkanTest::TearDown();
    }
    std::vector<host::Image> made;
    static constexpr VkImageUsageFlags kStorage =
        VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
        VK_IMAGE_USAGE_TRANSFER_DST_BIT;
};

bool has(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

TEST_F(HostImages, RequirementsNameFormatSizeUsageAndLayouts) {
    Pipeline p = make();
    const HostRequirements in = p.host_requirements("scene.color");
    EXPECT_EQ(in.format, VK_FORMAT_R32G32B32A32_SFLOAT); // the colour slot's storage
    EXPECT_EQ(in.formats, std::vector<VkFormat>{VK_FORMAT_R32G32B32A32_SFLOAT});
    EXPECT_EQ(in.extent.width, kW);
    EXPECT_EQ(in.extent.height, kH);
    EXPECT_TRUE(in.usage & VK_IMAGE_USAGE_STORAGE_BIT) << graph::image_usage_names(in.usage);
    EXPECT_EQ(in.before.layout, VK_IMAGE_LAYOUT_GENERAL);
    EXPECT_EQ(in.after.access, VkAccessFlags2(VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT));
    const HostRequirements out = p.host_requirements("final");
    EXPECT_EQ(out.format, p.host_format("final"));
    EXPECT_EQ(out.usage, VkImageUsageFlags(VK_IMAGE_USAGE_STORAGE_BIT)); // the last pass writes it
    EXPECT_EQ(out.after.layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    EXPECT_GT(out.formats.size(), 1u); // an output may be bound in other formats
    // An sRGB output is written by a copy: it needs TRANSFER_DST, not STORAGE.
    Pipeline srgb = make(VK_FORMAT_R8G8B8A8_SRGB);
    const HostRequirements copied = srgb.host_requirements("final");
    EXPECT_EQ(copied.format, VK_FORMAT_R8G8B8A8_SRGB);
    EXPECT_EQ(copied.usage, VkImageUsageFlags(VK_IMAGE_USAGE_TRANSFER_DST_BIT));
    try {
        p.host_requirements("scene.depth");
        FAIL() << "a name that is not bound";
    } catch (const Error& e) {
        EXPECT_TRUE(has(e.what(), "'scene.depth': not bound")) << e.what();
    }
}

TEST_F(HostImages, AWrongFormatNamesTheBindingAndBothFormats) {
    Pipeline p = make();
    const host::Image color = image(VK_FORMAT_R16G16B16A16_SFLOAT, kW, kH, kStorage);
    const host::Image out = image(p.host_format("final"), kW, kH, kStorage);
    const std::string e = record_error(
        p, {{"scene.color", described(color, kStorage)}, {"final", described(out, kStorage)}});
    EXPECT_TRUE(has(e, "host image 'scene.color': format VK_FORMAT_R16G16B16A16_SFLOAT, "
                       "expected VK_FORMAT_R32G32B32A32_SFLOAT"))
        << e;
}

TEST_F(HostImages, AHalfSizeInputNamesBothSizes) {
    Pipeline p = make();
    const host::Image color = image(VK_FORMAT_R32G32B32A32_SFLOAT, kW / 2, kH / 2, kStorage);
    const host::Image out = image(p.host_format("final"), kW, kH, kStorage);
    const std::string e = record_error(
        p, {{"scene.color", described(color, kStorage)}, {"final", described(out, kStorage)}});
    EXPECT_TRUE(has(e, "host image 'scene.color': size 32x24, expected 64x48")) << e;
}

TEST_F(HostImages, AMissingStorageUsageIsNamedBeforeTheValidationLayerSeesIt) {
    Pipeline p = make();
    const VkImageUsageFlags no_storage = kStorage & ~VkImageUsageFlags(VK_IMAGE_USAGE_STORAGE_BIT);
    const host::Image color = image(VK_FORMAT_R32G32B32A32_SFLOAT, kW, kH, kStorage);
    const host::Image out = image(p.host_format("final"), kW, kH, no_storage);
    const std::string e = record_error(
        p, {{"scene.color", described(color, kStorage)}, {"final", described(out, no_storage)}});
    EXPECT_TRUE(has(e, "host image 'final': usage ")) << e;
    EXPECT_TRUE(has(e, " lacks STORAGE (needed: STORAGE)")) << e;
}

// Vulkan cannot be asked an image's format, size or usage: each HostImage field is
// required, and one left at its default names the binding, the field and the value
// host_requirements gives, before anything is recorded.
TEST_F(HostImages, AFieldLeftAtItsDefaultNamesTheFieldAndWhatIsNeeded) {
    Pipeline p = make();
    const host::Image color = image(VK_FORMAT_R32G32B32A32_SFLOAT, kW, kH, kStorage);
    const host::Image out = image(p.host_format("final"), kW, kH, kStorage);
    const graph::HostImage in = described(color, kStorage), fin = described(out, kStorage);
    const auto error_with = [&](auto change, const char* binding) {
        graph::HostImage a = in, b = fin;
        change(std::string(binding) == "final" ? b : a);
        return record_error(p, {{"scene.color", a}, {"final", b}});
    };
    const std::string format =
        error_with([](graph::HostImage& i) { i.format = VK_FORMAT_UNDEFINED; }, "final");
    EXPECT_TRUE(has(format, "record: host image 'final': HostImage::format is not set; "
                            "host_requirements(\"final\") needs VK_FORMAT_R32G32B32A32_SFLOAT"))
        << format;
    const std::string extent = error_with(
        [](graph::HostImage& i) {
            i.extent = {kW, 0};
        },
        "scene.color");
    EXPECT_TRUE(has(extent, "host image 'scene.color': HostImage::extent is not set; "
                            "host_requirements(\"scene.color\") needs 64x48"))
        << extent;
    const std::string usage = error_with([](graph::HostImage& i) { i.usage = 0; }, "final");
    EXPECT_TRUE(has(usage, "host image 'final': HostImage::usage is not set; "
                           "host_requirements(\"final\") needs at least STORAGE"))
        << usage;
    // {image, view} alone, as hosts wrote before the fields were required: the first one.
    const std::string bare = record_error(
        p, {{"scene.color", {color.image, color.view}}, {"final", {out.image, out.view}}});
    EXPECT_TRUE(has(bare, "HostImage::format is not set")) << bare;
}

TEST_F(HostImages, AMissingOrUnknownBindingIsNamedAsTheHostNamedIt) {
    Pipeline p = make();
    const host::Image color = image(VK_FORMAT_R32G32B32A32_SFLOAT, kW, kH, kStorage);
    const host::Image out = image(p.host_format("final"), kW, kH, kStorage);
    // The output left out: named 'final', never by its resource ('out.color').
    const std::string missing = record_error(p, {{"scene.color", described(color, kStorage)}});
    EXPECT_TRUE(has(missing, "no host image given for 'final'")) << missing;
    EXPECT_FALSE(has(missing, "out.color")) << missing;
    // A misspelt output: the graph's names in the message.
    const std::string unknown = record_error(p, {{"scene.color", described(color, kStorage)},
                                                 {"final", described(out, kStorage)},
                                                 {"finale", described(out, kStorage)}});
    EXPECT_TRUE(has(unknown, "host image 'finale': not an output or scene input")) << unknown;
    EXPECT_TRUE(has(unknown, "final")) << unknown;
}

TEST_F(HostImages, DescribedImagesThatFitRecordAndEveryObjectIsNamed) {
    // The default graph: images, views and buffers of the executor's own besides the host's.
    Pipeline p = make(VK_FORMAT_UNDEFINED, "default.json");
    const host::Image color = image(VK_FORMAT_R32G32B32A32_SFLOAT, kW, kH, kStorage);
    const host::Image out = image(p.host_format("final"), kW, kH, kStorage);
    // The host's part: the input in GENERAL after a compute write (kHostWrites); the
    // output enters UNDEFINED (the graph's first barrier discards it).
    ctx->submit_and_wait([&](VkCommandBuffer cmd) {
        host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
                      VK_PIPELINE_STAGE_2_NONE, 0, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
        p.record(
            cmd, 0,
            {{"scene.color", described(color, kStorage)}, {"final", described(out, kStorage)}});
    });
    // Validation (with debug utils) is on in every test: each kind of object the executor
    // and the context make carries a name, and the pass's pipeline its pass name.
    std::set<VkObjectType> named;
    std::set<std::string> pipelines;
    for (auto& [handle, what] : ctx->object_names()) {
        EXPECT_FALSE(what.second.empty()) << "an empty name on object type " << what.first;
        named.insert(what.first);
        if (what.first == VK_OBJECT_TYPE_PIPELINE) pipelines.insert(what.second);
    }
    for (VkObjectType t :
         {VK_OBJECT_TYPE_IMAGE, VK_OBJECT_TYPE_IMAGE_VIEW, VK_OBJECT_TYPE_DEVICE_MEMORY,
          VK_OBJECT_TYPE_BUFFER, VK_OBJECT_TYPE_PIPELINE, VK_OBJECT_TYPE_PIPELINE_LAYOUT,
          VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, VK_OBJECT_TYPE_DESCRIPTOR_SET,
          VK_OBJECT_TYPE_DESCRIPTOR_POOL, VK_OBJECT_TYPE_SHADER_MODULE, VK_OBJECT_TYPE_SAMPLER,
          VK_OBJECT_TYPE_COMMAND_POOL, VK_OBJECT_TYPE_FENCE})
        EXPECT_TRUE(named.count(t)) << "no object of VkObjectType " << t << " is named";
    // Steps of one shape share a pipeline (named by the first), so: every pipeline is named
    // by a pass of the plan.
    std::set<std::string> passes;
    for (const graph::Step& s : p.plan().steps)
        passes.insert(p.plan().graph.passes()[s.pass].name);
    EXPECT_FALSE(pipelines.empty());
    for (const std::string& name : pipelines)
        EXPECT_TRUE(passes.count(name)) << "pipeline named '" << name << "', not a pass";
}

} // namespace

// Boundary states per frame (HostImage::before/after): frame 0's input was cleared by a
// transfer and is in TRANSFER_DST, frame 1's written by a shader in GENERAL as the pipeline
// was built; frame 0's output is left for a fragment shader to sample, frame 1's as built
// for a copy. Sync validation checks each frame's host barriers against afterglow's, and
// both frames' pixels are the same graph's result (minimal.json: gamma of a flat 0.25).
TEST_F(HostImages, BoundaryStatesCanChangeFromFrameToFrame) {
    Pipeline p = make();
    const host::Image color = image(VK_FORMAT_R32G32B32A32_SFLOAT, kW, kH, kStorage);
    const host::Image out = image(p.host_format("final"), kW, kH, kStorage);
    ASSERT_EQ(out.format, VK_FORMAT_R32G32B32A32_SFLOAT) << "minimal.json's output";
    host::Buffer readback =
        host::make_host_buffer(ctx->physical_device(), ctx->device(), VkDeviceSize(kW) * kH * 16,
                               VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    const graph::Access cleared{VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL};
    const graph::Access sampled{VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                                VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    std::vector<float> first;
    for (int frame = 0; frame < 2; ++frame) {
        graph::HostImage in = described(color, kStorage), fin = described(out, kStorage);
        ctx->submit_and_wait([&](VkCommandBuffer cmd) {
            const VkClearColorValue quarter{{0.25f, 0.25f, 0.25f, 1.0f}};
            const VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
            host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_UNDEFINED,
                          VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_NONE, 0,
                          VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
            vkCmdClearColorImage(cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &quarter,
                                 1, &all);
            if (frame == 0) {
                in.before = cleared;
                fin.after = sampled;
            } else // as built: the host's shader wrote it in GENERAL
                host::barrier(
                    cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL,
                    VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                    VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
            p.record(cmd, uint64_t(frame), {{"scene.color", in}, {"final", fin}});
            const graph::Access left = frame == 0 ? sampled : kCopyRead;
            if (frame == 0)
                host::barrier(cmd, out.image, left.layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                              left.stage, left.access, VK_PIPELINE_STAGE_2_COPY_BIT,
                              VK_ACCESS_2_TRANSFER_READ_BIT);
            host::copy_to_buffer(cmd, out, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback);
        });
        const auto* px = static_cast<const float*>(readback.mapped);
        std::vector<float> got(px, px + size_t(kW) * kH * 4);
        if (frame == 0)
            first = got;
        else
            EXPECT_EQ(got, first) << "the same result whatever state the images came in";
        EXPECT_GT(got[0], 0.25f) << "the graph's gamma raised the quarter";
    }
    // `after` UNDEFINED is refused before anything is recorded.
    graph::HostImage bad = described(out, kStorage);
    bad.after = kUndefined;
    EXPECT_TRUE(has(record_error(p, {{"scene.color", described(color, kStorage)}, {"final", bad}}),
                    "'final': its `after` layout is UNDEFINED"));
    host::destroy(ctx->device(), readback);
}
