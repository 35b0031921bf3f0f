// What ships inside the library: shaders (compiled at run time from the built-in GLSL) and
// the graph configs, so that an installed or moved program reads no source tree.
#include "engine/config/shipped_config.h"
#include "engine/base/error.h"
#include "engine/shipped/shipped.h"
#include "engine/vk/shader_compiler.h"

#include <gtest/gtest.h>

using namespace ag;

TEST(Shipped, ShadersAndConfigsAreBuiltIntoTheLibrary) {
    // The default compiler reads no directory: every source comes from the library.
    vk::ShaderCompiler c("", "");
    EXPECT_TRUE(c.shader_dir().empty());
    EXPECT_FALSE(c.compile("bloom_down.comp", {"AG_FMT_src=rgba16f", "AG_FMT_dst=rgba16f"}).empty());
    EXPECT_TRUE(shipped::shader("include/common.glsl").has_value());
    EXPECT_EQ(shipped::load_config("default.json").nodes.size(), 5u);
    try {
        shipped::load_config("nope.json");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("default.json"), std::string::npos) << e.what();
    }
    // Generated GLSL compiles from a string.
    const std::string glsl = "#version 460\nlayout(local_size_x = 1) in;\nvoid main() {}\n";
    EXPECT_FALSE(c.compile_source("generated.comp", glsl, {}).empty());
}
