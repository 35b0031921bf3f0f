// Run-time GLSL compilation: includes, defines, the disk cache and error messages.
#include "engine/base/error.h"
#include "engine/vk/shader_compiler.h"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <unistd.h>

using namespace ag;
namespace fs = std::filesystem;

namespace {

struct TempShaders {
    fs::path dir = fs::temp_directory_path() / ("ag_shaders_" + std::to_string(::getpid()));
    TempShaders() {
        fs::create_directories(dir / "include");
        std::ofstream(dir / "include" / "value.glsl") << "const float VALUE = 2.0;\n";
        std::ofstream(dir / "ok.comp")
            << "#version 460\n#extension GL_GOOGLE_include_directive : require\n"
               "#include \"value.glsl\"\nlayout(local_size_x = 1) in;\n"
               "layout(binding = 0) buffer B { float v[]; } b;\n"
               "void main() { b.v[0] = VALUE * FACTOR; }\n";
        std::ofstream(dir / "broken.comp") << "#version 460\nlayout(local_size_x = 1) in;\n"
                                              "void main() { undeclared_thing = 1; }\n";
    }
    ~TempShaders() { fs::remove_all(dir); }
};

} // namespace

TEST(ShaderCompiler, CompilesWithIncludesAndDefinesAndCachesOnDisk) {
    TempShaders t;
    const std::string cache = (t.dir / "cache").string();
    std::vector<uint32_t> first;
    {
        vk::ShaderCompiler c(t.dir.string(), cache);
        first = c.compile("ok.comp", {"FACTOR=3.0"});
        ASSERT_GT(first.size(), 5u);
        EXPECT_EQ(first[0], 0x07230203u);
        EXPECT_EQ(c.compiles(), 1u);
        EXPECT_EQ(c.disk_hits(), 0u);
    }
    vk::ShaderCompiler again(t.dir.string(), cache);
    EXPECT_EQ(again.compile("ok.comp", {"FACTOR=3.0"}), first);
    EXPECT_EQ(again.disk_hits(), 1u);
    EXPECT_EQ(again.compiles(), 0u);
    // Another define, or a changed include, is another program.
    again.compile("ok.comp", {"FACTOR=4.0"});
    EXPECT_EQ(again.compiles(), 1u);
    std::ofstream(t.dir / "include" / "value.glsl") << "const float VALUE = 5.0;\n";
    vk::ShaderCompiler changed(t.dir.string(), cache);
    changed.compile("ok.comp", {"FACTOR=3.0"});
    EXPECT_EQ(changed.compiles(), 1u);
}

TEST(ShaderCompiler, ErrorsNameTheFileAndTheProblem) {
    TempShaders t;
    vk::ShaderCompiler c(t.dir.string(), "");
    try {
        c.compile("broken.comp", {});
        FAIL() << "compiled a broken shader";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("broken.comp"), std::string::npos) << m;
        EXPECT_NE(m.find("undeclared_thing"), std::string::npos) << m;
    }
    EXPECT_THROW(c.compile("missing.comp", {}), Error);
}
