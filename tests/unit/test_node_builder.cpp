// The node layer's one builder and the registry it fills, as a new node's author meets them:
// a per-pixel node needs only its body (the kernel is generated, bit for bit what a
// hand-written .comp of the body computes), and a node type is registered by its own file
// (the build lists every `NodeType <name>_node()` under passes/).
#include "engine/config/config.h"
#include "engine/nodes/registry.h"
#include "engine/pipeline.h"
#include "support/vulkan_test.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <regex>
#include <set>

namespace ag {
namespace {

// exposure's body (shaders/include/pw_exposure.glsl, a scale) from its hand-written kernel
// (`shader`), or from the generated one (an empty `shader`).
nodes::NodeType scale_node(const std::string& type, const std::string& shader) {
    nodes::NodeType t;
    t.name = type;
    t.doc = "test only: the exposure body's scale";
    t.inputs = {{"color", "colour"}};
    t.outputs = {{"color", "colour x 0.75"}};
    t.build = [shader](nodes::BuildContext& ctx) {
        ctx.outputs["color"] =
            ctx.pointwise(shader, ctx.input("color"), {}, graph::push_bytes(0.75f),
                          graph::Format::RGBA32F, "exposure");
    };
    return t;
}

nodes::Registry test_registry() {
    nodes::Registry r = nodes::builtin_nodes();
    r.add(scale_node("scale_file", "exposure_apply.comp"));
    r.add(scale_node("scale_generated", ""));
    return r;
}

std::string graph_of(const std::vector<std::string>& types) {
    std::string passes, last = "scene.color";
    for (size_t i = 0; i < types.size(); ++i) {
        const std::string id = "s" + std::to_string(i);
        passes += std::string(i ? "," : "") + R"({"id": ")" + id + R"(", "type": ")" + types[i] +
                  R"(", "inputs": {"color": ")" + last + R"("}})";
        last = id + ".color";
    }
    return R"({"version": "1.0", "passes": [)" + passes + R"(], "outputs": {"final": ")" + last +
           R"("}})";
}

class NodeBuilder : public test::VulkanTest {
  protected:
    Image run(const std::vector<std::string>& types, const Image& in,
              std::vector<std::string>* labels = nullptr, size_t* fused = nullptr) {
        const nodes::Registry reg = test_registry();
        config::SceneInfo info;
        info.width = in.width;
        info.height = in.height;
        Pipeline p(*ctx, *shaders, config::parse(graph_of(types), "builder.json", reg), info);
        if (labels)
            for (const graph::Step& s : p.plan().steps)
                labels->push_back(p.plan().graph.passes()[s.pass].label());
        if (fused) *fused = p.plan().fused.size();
        FrameInputs f;
        f.color = in;
        p.run(f);
        return p.output("final");
    }
};

// Eighths from 0 to 100, exact in fp16 (the input sanitiser's format), at an odd size.
Image test_image() {
    Image im(13, 7, 4);
    for (size_t i = 0; i < im.data.size(); ++i)
        im.data[i] = float((i * 37) % 800) / 8.0f;
    return im;
}

} // namespace

TEST_F(NodeBuilder, AGeneratedPointwiseKernelComputesWhatItsHandWrittenOneDoes) {
    const Image in = test_image();
    std::vector<std::string> labels;
    const Image generated = run({"scale_generated"}, in, &labels);
    const Image file = run({"scale_file"}, in);
    EXPECT_NE(std::find(labels.begin(), labels.end(), "pw_exposure.comp"), labels.end())
        << "the generated kernel is named after its body in plans";
    ASSERT_EQ(generated.data.size(), file.data.size());
    for (size_t i = 0; i < file.data.size(); ++i)
        ASSERT_EQ(generated.data[i], file.data[i]) << "value " << i;
    for (size_t i : {size_t(4), size_t(133)})
        EXPECT_EQ(file.data[i], in.data[i] * 0.75f) << "and it is the scale";
}

TEST_F(NodeBuilder, GeneratedKernelsFuseLikeHandWrittenOnes) {
    const Image in = test_image();
    size_t fused = 0;
    const Image generated = run({"scale_generated", "scale_generated"}, in, nullptr, &fused);
    EXPECT_EQ(fused, 1u);
    const Image file = run({"scale_file", "scale_file"}, in);
    for (size_t i = 0; i < file.data.size(); ++i)
        ASSERT_EQ(generated.data[i], file.data[i]) << "value " << i;
}

// The registry holds exactly the node types passes/ defines: the build's list cannot miss a
// file's node (nor keep one whose file is gone).
TEST(NodeRegistry, EveryNodeTypeDefinedUnderPassesIsRegistered) {
    namespace fs = std::filesystem;
    const fs::path passes = fs::path(AG_SOURCE_SHADER_DIR).parent_path() / "passes";
    const std::regex def("^NodeType ([a-z0-9_]+)_node\\(\\) \\{");
    std::set<std::string> defined;
    for (const auto& e : fs::directory_iterator(passes)) {
        if (e.path().extension() != ".cpp") continue;
        std::ifstream f(e.path());
        std::smatch m;
        for (std::string line; std::getline(f, line);)
            if (std::regex_search(line, m, def)) defined.insert(m[1]);
    }
    const std::vector<std::string> names = nodes::builtin_nodes().names();
    EXPECT_EQ(std::set<std::string>(names.begin(), names.end()), defined);
    EXPECT_EQ(names.size(), defined.size()) << "each once";
    ASSERT_FALSE(names.empty());
    EXPECT_EQ(names.front(), "gbuffer") << "documentation order: the lecture's pipeline";
    // posterize is in no order list: it follows the lecture's nodes, the last of which is
    // sharpen.
    const auto at = [&](const char* n) { return std::find(names.begin(), names.end(), n); };
    EXPECT_LT(at("sharpen"), at("posterize"));
}

} // namespace ag
