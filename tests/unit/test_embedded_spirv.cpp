// SPIR-V compiled at build time and linked into the library (engine/vk/embedded_spirv.h,
// samples/spirv_table): the shipped graphs run with glslang switched off, to the pixels the
// runtime compiler gives, from the same words; anything not embedded (a user's shader, an
// edited one) misses and is compiled, or with glslang off is one error naming it.
#include "engine/base/error.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "engine/shipped/shipped.h"
#include "engine/vk/embedded_spirv.h"
#include "support/scratch_dir.h"
#include "support/vulkan_test.h"

#include <cstdlib>
#include <filesystem>

using namespace ag;

namespace {

constexpr vk::ShaderSources kEmbeddedOnly{.embedded = true, .runtime = false};
constexpr vk::ShaderSources kGlslangOnly{.embedded = false, .runtime = true};

std::string disk_cache() {
    const char* c = std::getenv("AFTERGLOW_SHADER_CACHE");
    return c ? c : "";
}

class EmbeddedSpirv : public test::VulkanTest {
  protected:
    // The CLI's default input, the demo scene rendered by the graph, at one of the sizes the
    // table is built for: the G-buffer's two shaders take the frame size as a define
    // (passes/gbuffer.cpp), so a rendered scene of another size compiles those at run time.
    std::map<std::string, Image> run(vk::ShaderCompiler& compiler, const std::string& config) {
        const scene::Scene demo = scene::demo_scene();
        config::SceneInfo info{.width = 256, .height = 256};
        info.scene = &demo;
        info.camera = demo.camera;
        Pipeline p(*ctx, compiler, shipped::load_config(config), info);
        p.run({});
        std::map<std::string, Image> out;
        for (const auto& [name, id] : p.outputs())
            out[name] = p.output(name);
        return out;
    }
    void same_pixels_and_words(const std::string& config) {
        vk::ShaderCompiler embedded("", "", kEmbeddedOnly);
        vk::ShaderCompiler glslang("", disk_cache(), kGlslangOnly);
        const auto got = run(embedded, config), want = run(glslang, config);
        EXPECT_EQ(embedded.compiles(), 0u);
        EXPECT_GT(embedded.embedded_hits(), 0u);
        ASSERT_EQ(got.size(), want.size());
        for (const auto& [name, image] : want)
            EXPECT_EQ(got.at(name).data, image.data) << config << " output " << name;
        // Not only alike: the very modules glslang makes of the same permutations.
        const auto table = embedded.modules(), compiled = glslang.modules();
        EXPECT_EQ(table.size(), compiled.size());
        for (const auto& [key, words] : table) {
            ASSERT_TRUE(compiled.count(key)) << config << ": module " << key;
            EXPECT_EQ(words, compiled.at(key)) << config << ": module " << key;
        }
    }
};

} // namespace

TEST_F(EmbeddedSpirv, TheDefaultGraphRunsWithGlslangOff) {
    same_pixels_and_words("default.json");
}

TEST_F(EmbeddedSpirv, TheLectureGraphRunsWithGlslangOff) {
    same_pixels_and_words("lecture.json");
}

// A user's shader is not in the table: glslang compiles it, or with glslang off the error
// names it. An edited copy of a shipped shader (AFTERGLOW_SHADER_DIR) misses too, while
// the unedited source tree hits: the table is found by content, not by name.
class EmbeddedSpirvMisses : public test::ScratchDir {};

TEST_F(EmbeddedSpirvMisses, UserAndEditedShadersAreCompiledOrNamed) {
    EXPECT_FALSE(vk::embedded::modules().empty());
    const std::string glsl = "#version 460\nlayout(local_size_x = 1) in;\nvoid main() {}\n";
    vk::ShaderCompiler off("", "", kEmbeddedOnly);
    try {
        off.compile_source("user.comp", glsl, {});
        FAIL() << "a shader not in the table compiled with glslang off";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("afterglow:shaders/user.comp"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("not built into the library"), std::string::npos)
            << e.what();
    }
    vk::ShaderCompiler on("", "");
    EXPECT_FALSE(on.compile_source("user.comp", glsl, {}).empty());
    EXPECT_EQ(on.compiles(), 1u);

    // The shipped graphs' input sanitiser, as their plans name it for an EXR's colour.
    const std::vector<std::string> defines = {"AG_FMT_src=rgba32f", "AG_FMT_dst=rgba16f"};
    const std::string shader = "sanitize.comp";
    vk::ShaderCompiler source_tree(AG_SOURCE_SHADER_DIR, "", kEmbeddedOnly);
    EXPECT_FALSE(source_tree.compile(shader, defines).empty());
    EXPECT_EQ(source_tree.embedded_hits(), 1u);

    std::filesystem::copy(AG_SOURCE_SHADER_DIR, file("shaders"),
                          std::filesystem::copy_options::recursive);
    const auto text = shipped::shader(shader);
    ASSERT_TRUE(text.has_value());
    write("shaders/" + shader, std::string(*text) + "\n// edited\n");
    vk::ShaderCompiler edited(file("shaders"), "");
    EXPECT_FALSE(edited.compile(shader, defines).empty());
    EXPECT_EQ(edited.embedded_hits(), 0u);
    EXPECT_EQ(edited.compiles(), 1u);
}

TEST_F(EmbeddedSpirvMisses, AnUnknownSourceSettingIsAConfigErrorNamingTheVariable) {
    ::setenv("AFTERGLOW_SPIRV", "bogus\x1b", 1);
    try {
        vk::ShaderCompiler c;
        FAIL() << "AFTERGLOW_SPIRV=bogus accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("AFTERGLOW_SPIRV: expected embedded, runtime or any"),
                  std::string::npos)
            << e.what();
        EXPECT_EQ(std::string(e.what()).find('\x1b'), std::string::npos) << "echoed unescaped";
    }
    ::setenv("AFTERGLOW_SPIRV", "embedded", 1);
    vk::ShaderCompiler embedded_only;
    EXPECT_THROW(embedded_only.compile_source("user.comp", "#version 460\nvoid main() {}\n", {}),
                 Error);
    ::unsetenv("AFTERGLOW_SPIRV");
}
