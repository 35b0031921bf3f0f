// Run-time GLSL compilation: includes, defines, the disk cache and error messages.
#include "engine/base/error.h"
#include "engine/vk/shader_compiler.h"

#include <cstring>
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

namespace {

// The one file a compile left in the cache directory.
fs::path only_cached_file(const std::string& cache) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(cache))
        files.push_back(e.path());
    EXPECT_EQ(files.size(), 1u);
    return files.empty() ? fs::path() : files.front();
}

std::string read_all(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_all(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

} // namespace

// Issue 29 item 1: every kind of damage to a cached file is caught by the header's key and
// SPIR-V hash, compiled again (the result equals a fresh compile) and rewritten (the next
// compiler finds it good). Checked live: with read_cached reduced to the old magic-number
// test, the flipped, zeroed and foreign files are returned as hits and this test fails.
TEST(ShaderCompiler, DamagedCacheFilesAreCompiledAgainAndRewritten) {
    TempShaders t;
    std::ofstream(t.dir / "other.comp") << "#version 460\nlayout(local_size_x = 2) in;\n"
                                           "layout(binding = 0) buffer B { float v[]; } b;\n"
                                           "void main() { b.v[1] = 7.0; }\n";
    const std::string other_cache = (t.dir / "other-cache").string();
    vk::ShaderCompiler(t.dir.string(), other_cache).compile("other.comp", {});
    const std::string foreign = read_all(only_cached_file(other_cache));

    const std::string cache = (t.dir / "cache").string();
    const std::vector<uint32_t> fresh =
        vk::ShaderCompiler(t.dir.string(), "").compile("ok.comp", {"FACTOR=3.0"});
    vk::ShaderCompiler(t.dir.string(), cache).compile("ok.comp", {"FACTOR=3.0"});
    const fs::path file = only_cached_file(cache);
    const std::string good = read_all(file);
    ASSERT_GT(good.size(), 64u);

    std::string flipped = good, zeroed = good;
    flipped[good.size() / 2] = char(flipped[good.size() / 2] ^ 0x5a);
    std::fill(zeroed.begin() + 40, zeroed.end(), '\0'); // header kept, body zeroed
    std::string wrapped = good; // a word count that, times 4, wraps round to the size
    const uint64_t words = (uint64_t(1) << 62) + (good.size() - 32) / 4;
    std::memcpy(wrapped.data() + 24, &words, 8);
    const std::vector<std::pair<const char*, std::string>> damage = {
        {"cut to half", good.substr(0, good.size() / 2)},
        {"a byte flipped", flipped},
        {"the body zeroed", zeroed},
        {"a word count that wraps", wrapped},
        {"another shader's file", foreign},
        {"a short file (a full disk's)",
         good.substr(0, 4096 < good.size() ? 4096 : good.size() - 4)},
        {"empty", ""},
    };
    for (const auto& [what, bytes] : damage) {
        SCOPED_TRACE(what);
        write_all(file, bytes);
        vk::ShaderCompiler c(t.dir.string(), cache);
        EXPECT_EQ(c.compile("ok.comp", {"FACTOR=3.0"}), fresh);
        EXPECT_EQ(c.disk_hits(), 0u);
        EXPECT_EQ(c.disk_misses(), 1u);
        EXPECT_EQ(c.compiles(), 1u);
        EXPECT_EQ(read_all(file), good); // rewritten whole
        vk::ShaderCompiler again(t.dir.string(), cache);
        EXPECT_EQ(again.compile("ok.comp", {"FACTOR=3.0"}), fresh);
        EXPECT_EQ(again.disk_hits(), 1u);
    }
    // fresh (after a driver refused a module) compiles and rewrites even a good file.
    vk::ShaderCompiler c(t.dir.string(), cache);
    c.compile("ok.comp", {"FACTOR=3.0"});
    EXPECT_EQ(c.compile("ok.comp", {"FACTOR=3.0"}, true), fresh);
    EXPECT_EQ(c.compiles(), 1u);
    EXPECT_EQ(c.disk_hits(), 1u);
}
