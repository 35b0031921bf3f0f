// The compiler's host phase (engine/graph/host_targets.h): a host output in a format of its
// own. No device: the plans are compiled and replayed by the hazard verifier, which must
// accept them as placed and object when the copy's barrier is dropped.
#include "engine/base/error.h"
#include "engine/config/builder.h"
#include "engine/config/shipped_config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/verifier.h"

#include <gtest/gtest.h>

using namespace ag;
using namespace ag::graph;

namespace {

struct Compiled {
    config::BuiltGraph built;
    Plan plan;
};

// The default graph at 64x48 with scene.color and final bound to host images, final in
// `format`.
Compiled compile_with_host_output(VkFormat format, bool fusion = true) {
    config::SceneInfo scene;
    scene.width = 64;
    scene.height = 48;
    Compiled c;
    c.built = config::build_graph(shipped::load_config("default.json"), scene);
    CompileOptions options;
    options.fusion = fusion;
    const Access writes{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                        VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL};
    options.host.push_back({c.built.graph.find_resource("scene.color"), writes, writes});
    options.host.push_back(
        {c.built.outputs.at(0).second,
         {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
         {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
          VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL},
         format});
    c.plan = compile(c.built.graph, options);
    return c;
}

const Pass& last_pass(const Plan& p) {
    return p.graph.passes()[p.steps.back().pass];
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (auto& x : v)
        s += x + "\n";
    return s;
}

} // namespace

TEST(HostTargets, StorageFormatsRetypeTheOutputSoTheLastPassWritesTheHostImage) {
    for (auto [vk, want] : {std::pair{VK_FORMAT_R8G8B8A8_UNORM, Format::RGBA8},
                            std::pair{VK_FORMAT_R16G16B16A16_SFLOAT, Format::RGBA16F}}) {
        const Compiled c = compile_with_host_output(vk);
        const ResourceId out = c.plan.host.at(1).resource;
        EXPECT_EQ(out, c.built.outputs.at(0).second) << "no copy: the output itself is bound";
        EXPECT_EQ(c.plan.graph.resource(out).image.format, want);
        EXPECT_NE(last_pass(c.plan).kind(), PassKind::Copy);
        EXPECT_EQ(last_pass(c.plan).uses.at(1).resource, out);
        EXPECT_TRUE(verify(c.plan).empty()) << joined(verify(c.plan));
        // The caller's graph is untouched: the CPU path still reads back rgba32f.
        EXPECT_EQ(c.built.graph.resource(out).image.format, Format::RGBA32F);
    }
}

TEST(HostTargets, SrgbOutputGetsACopyPassWhoseBarriersTheVerifierChecks) {
    Compiled c = compile_with_host_output(VK_FORMAT_R8G8B8A8_SRGB);
    const ResourceId out = c.built.outputs.at(0).second;
    const Pass& copy = last_pass(c.plan);
    ASSERT_EQ(copy.kind(), PassKind::Copy);
    EXPECT_EQ(copy.uses.at(0).resource, out);
    EXPECT_EQ(c.plan.graph.resource(out).image.format, Format::RGBA8) << "written once, 8-bit";
    EXPECT_FALSE(c.plan.graph.resource(out).exported);
    EXPECT_EQ(copy.uses.at(1).resource, c.plan.host.at(1).resource);
    EXPECT_TRUE(c.plan.graph.resource(c.plan.host.at(1).resource).exported);
    EXPECT_EQ(c.plan.host.at(1).format, VK_FORMAT_R8G8B8A8_SRGB);
    ASSERT_TRUE(verify(c.plan).empty()) << joined(verify(c.plan));
    // The copy's barriers: the source from the last pass's storage write to TRANSFER_SRC,
    // the host image from the host's state to TRANSFER_DST. Drop each: the verifier objects.
    const std::vector<Barrier> placed = c.plan.steps.back().barriers;
    ASSERT_EQ(placed.size(), 2u);
    for (size_t i = 0; i < placed.size(); ++i) {
        c.plan.steps.back().barriers = placed;
        c.plan.steps.back().barriers.erase(c.plan.steps.back().barriers.begin() + long(i));
        EXPECT_FALSE(verify(c.plan).empty()) << "dropped barrier " << i;
    }
}

TEST(HostTargets, Bgra8OutputSwizzlesInsideTheFusedChainThenCopies) {
    const Compiled c = compile_with_host_output(VK_FORMAT_B8G8R8A8_SRGB);
    ASSERT_EQ(last_pass(c.plan).kind(), PassKind::Copy);
    bool fused = false;
    for (const FusedGroup& f : c.plan.fused)
        for (PassId m : f.members)
            fused = fused || c.plan.graph.passes()[m].compute()->pointwise == "host_swizzle";
    EXPECT_TRUE(fused) << "the swizzle costs no pass of its own";
    EXPECT_TRUE(verify(c.plan).empty()) << joined(verify(c.plan));
    const Compiled unfused = compile_with_host_output(VK_FORMAT_B8G8R8A8_UNORM, false);
    EXPECT_EQ(unfused.plan.graph.passes()[unfused.plan.steps.end()[-2].pass].compute()->pointwise,
              "host_swizzle");
    EXPECT_TRUE(verify(unfused.plan).empty()) << joined(verify(unfused.plan));
}

TEST(HostTargets, RefusalsNameTheImageAndTheFormats) {
    try {
        compile_with_host_output(VK_FORMAT_R16_SFLOAT);
        FAIL() << "no error";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(m.find("'out.color'"), std::string::npos) << m;
        EXPECT_NE(m.find("VK_FORMAT_R16_SFLOAT"), std::string::npos) << m;
        EXPECT_NE(m.find("VK_FORMAT_R8G8B8A8_SRGB"), std::string::npos) << m;
    }
    // An input is read in its graph format.
    config::SceneInfo scene;
    scene.width = scene.height = 16;
    const config::BuiltGraph built =
        config::build_graph(shipped::load_config("minimal.json"), scene);
    CompileOptions options;
    options.host.push_back(
        {built.graph.find_resource("scene.color"), {}, {}, VK_FORMAT_R16G16B16A16_SFLOAT});
    try {
        compile(built.graph, options);
        FAIL() << "no error";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'scene.color'"), std::string::npos) << m;
        EXPECT_NE(m.find("VK_FORMAT_R32G32B32A32_SFLOAT"), std::string::npos) << m;
    }
}
