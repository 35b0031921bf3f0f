// The SPIR-V reflection (engine/vk/spirv_reflect.h) and the binding by name the executor
// makes with it at pipeline build (engine/graph/spirv_interface.h): each kind of mismatch is
// caught with a message naming the pass, the shader and the binding or member, both sides;
// every shipped config passes; a corrupt word stream is an ag::Error, never a crash.
#include "engine/base/error.h"
#include "engine/config/builder.h"
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/graph/spirv_interface.h"
#include "engine/vk/shader_compiler.h"
#include "engine/vk/spirv_reflect.h"
#include "support/vulkan_test.h"

#include <filesystem>
#include <gtest/gtest.h>
#include <random>

namespace fs = std::filesystem;
using namespace ag;
using graph::Format;
using graph::Usage;

namespace {

// std430 push constants: the mat4 takes 64 bytes, the float[3] 3 * 4 (ArrayStride 4), so
// the block ends at 76; the workgroup is 8x8 like the dispatch's default tile.
const char* const kShader = R"(#version 460
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rgba16f) uniform readonly image2D src;
layout(binding = 1) uniform sampler2D lut;
layout(binding = 2) uniform Ubo { vec4 tint; } ubo;
layout(binding = 3, std430) readonly buffer Table { float v[]; } table;
layout(binding = 4, rgba16f) uniform writeonly image2D dst;
layout(push_constant) uniform Push { mat4 m; float f[3]; } pc;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    vec4 c = imageLoad(src, p) + texture(lut, vec2(0.5)) + ubo.tint + table.v[0];
    imageStore(dst, p, pc.m * c + pc.f[2]);
}
)";

std::vector<uint32_t> compile(const std::string& name, const std::string& glsl) {
    vk::ShaderCompiler c("", ""); // no disk cache: the test's sources are its own
    return c.compile_source(name, glsl, {});
}

const std::vector<uint32_t>& shader_words() {
    static const std::vector<uint32_t> words = compile("iface.comp", kShader);
    return words;
}

// The C++ side of kShader's push block, as a pass author writes it.
struct Push {
    float m[16];
    float f[3];
};

// A graph whose one pass matches kShader; tests break one side of it.
struct Fixture {
    graph::Graph g;
    graph::Pass pass;
    Fixture(Format src_format = Format::RGBA16F) {
        const auto src = g.import_image("src", {src_format, graph::SizeSpec::absolute(16, 16)});
        const auto lut = g.import_image("lut", {Format::RGBA8, graph::SizeSpec::absolute(4, 4)});
        const auto ubo = g.import_buffer("ubo", 16);
        const auto table = g.import_buffer("table", 64);
        const auto dst =
            g.create_image("dst", {Format::RGBA16F, graph::SizeSpec::absolute(16, 16)});
        pass.name = "t.pass";
        pass.compute()->shader = "iface.comp";
        pass.uses = {{"src", src, Usage::StorageRead},
                     {"lut", lut, Usage::Sampled},
                     {"ubo", ubo, Usage::Uniform},
                     {"table", table, Usage::BufferRead},
                     {"dst", dst, Usage::StorageWrite}};
        pass.compute()->push_constants.assign(76, 0);
        pass.compute()->push_members = {AG_PUSH_MEMBER(Push, m), AG_PUSH_MEMBER(Push, f)};
        pass.compute()->dispatch.cover = dst;
    }
    std::vector<uint32_t> bind() const {
        return graph::bind_shader_interface(
            g, pass,
            {{pass.compute()->shader, vk::reflect_spirv(shader_words(), pass.compute()->shader)}});
    }
};

std::string error_of(const Fixture& f) {
    try {
        f.bind();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Runtime);
        return e.what();
    }
    return "";
}

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

} // namespace

TEST(SpirvInterface, ReadsBindingsPushBlockAndWorkgroup) {
    const vk::ShaderInterface s = vk::reflect_spirv(shader_words(), "iface.comp");
    ASSERT_EQ(s.bindings.size(), 5u);
    std::map<std::string, vk::ShaderBinding> by;
    for (const auto& b : s.bindings)
        by[b.name] = b;
    EXPECT_EQ(by["src"].kind, vk::BindingKind::StorageImage);
    EXPECT_EQ(by["src"].binding, 0u);
    EXPECT_EQ(graph::spirv_format_name(by["src"].image_format), "rgba16f");
    EXPECT_EQ(by["src"].access, vk::Access::ReadOnly);
    EXPECT_EQ(by["lut"].kind, vk::BindingKind::SampledImage);
    EXPECT_EQ(by["lut"].binding, 1u);
    EXPECT_EQ(by["ubo"].kind, vk::BindingKind::UniformBuffer);
    EXPECT_EQ(by["table"].kind, vk::BindingKind::StorageBuffer);
    EXPECT_EQ(by["table"].access, vk::Access::ReadOnly);
    EXPECT_EQ(by["dst"].kind, vk::BindingKind::StorageImage);
    EXPECT_EQ(by["dst"].binding, 4u);
    EXPECT_EQ(by["dst"].access, vk::Access::WriteOnly);
    for (const auto& b : s.bindings)
        EXPECT_EQ(b.set, 0u);
    EXPECT_TRUE(s.has_push_constants);
    EXPECT_EQ(s.push_constant_bytes, 76u);
    ASSERT_EQ(s.push_members.size(), 2u);
    EXPECT_EQ(s.push_members[0].name, "m");
    EXPECT_EQ(s.push_members[0].offset, 0u);
    EXPECT_EQ(s.push_members[0].scalar, vk::Scalar::Float);
    EXPECT_EQ(s.push_members[0].count, 16u);
    EXPECT_EQ(s.push_members[1].name, "f");
    EXPECT_EQ(s.push_members[1].offset, 64u);
    EXPECT_EQ(s.push_members[1].count, 3u);
    EXPECT_TRUE(s.compute);
    EXPECT_EQ(s.local_size[0], 8u);
    EXPECT_EQ(s.local_size[1], 8u);
    EXPECT_EQ(s.local_size[2], 1u);
    Fixture f;
    EXPECT_EQ(f.bind(), (std::vector<uint32_t>{0, 1, 2, 3, 4}));
}

// The uses bind by name, so their order is free: the binding numbers follow the names.
TEST(SpirvInterface, UsesBindByNameInAnyOrder) {
    Fixture f;
    std::swap(f.pass.uses[0], f.pass.uses[4]);
    std::swap(f.pass.uses[1], f.pass.uses[2]);
    EXPECT_EQ(f.bind(), (std::vector<uint32_t>{4, 2, 1, 3, 0}));
}

TEST(SpirvInterface, BindingKindMismatchNamesPassShaderBindingAndBothSides) {
    Fixture f;
    f.pass.uses[1].usage = Usage::Uniform;
    EXPECT_HAS(error_of(f), "pass 't.pass' (iface.comp): binding 1 ('lut') is a sampled image in "
                            "the shader, the pass binds 'lut' as a uniform buffer (uniform)");
}

TEST(SpirvInterface, ADescriptorThePassDoesNotBind) {
    Fixture f;
    f.pass.uses.pop_back();
    EXPECT_HAS(error_of(f), "pass 't.pass' (iface.comp): binding 4 ('dst') is a storage image in "
                            "the shader, the pass binds nothing to 'dst'");
    Fixture g; // a misspelt name: the shader's variable has no use
    g.pass.uses[4].binding = "dest";
    EXPECT_HAS(error_of(g), "binding 4 ('dst') is a storage image in the shader, the pass binds "
                            "nothing to 'dst'");
}

TEST(SpirvInterface, AUseNamingNoVariable) {
    Fixture f;
    f.pass.uses.push_back({"extra", f.pass.uses[0].resource, Usage::StorageRead});
    EXPECT_HAS(error_of(f), "pass 't.pass' (iface.comp): the pass binds 'src' to 'extra', the "
                            "shader declares no descriptor of that name");
}

TEST(SpirvInterface, NamesMustBeGivenOnceAndByEveryUse) {
    Fixture f;
    f.pass.uses[3].binding = "src";
    EXPECT_HAS(error_of(f), "pass 't.pass': uses 0 and 3 both bind 'src'");
    Fixture g;
    g.pass.uses[2].binding.clear();
    EXPECT_HAS(error_of(g), "pass 't.pass': use 2 ('ubo') names no shader variable, its other "
                            "uses do");
}

TEST(SpirvInterface, StorageImageFormatMismatch) {
    Fixture f(Format::RGBA32F);
    EXPECT_HAS(error_of(f), "pass 't.pass' (iface.comp): binding 0 ('src') is a storage image of "
                            "format rgba16f in the shader, the pass binds 'src' as rgba32f");
}

// readonly / writeonly in the shader must be what the use says the pass does.
TEST(SpirvInterface, AccessMismatch) {
    Fixture f;
    f.pass.uses[0].usage = Usage::ReadWrite;
    EXPECT_HAS(error_of(f), "binding 0 ('src') is a storage image declared readonly in the "
                            "shader, the pass binds 'src' read_write, which needs it read-write");
    Fixture g;
    g.pass.uses[3].usage = Usage::BufferWrite;
    EXPECT_HAS(error_of(g), "binding 3 ('table') is a storage buffer declared readonly in the "
                            "shader, the pass binds 'table' buffer_write, which needs it "
                            "writeonly");
}

// Each side of the push block broken once: a name, an offset, a type, a member only one
// side has.
TEST(SpirvInterface, PushMembersByNameOffsetAndType) {
    const std::string at = "pass 't.pass' (iface.comp): push-constant member ";
    Fixture f;
    f.pass.compute()->push_members[1].name = "g";
    EXPECT_HAS(error_of(f), at + "'f' (GLSL: offset 64, float x3) is not in the pass's C++ "
                                 "push struct");
    Fixture g;
    g.pass.compute()->push_members[1].offset = 68;
    EXPECT_HAS(error_of(g), at + "'f' (GLSL: offset 64, float x3) differs from the C++ member "
                                 "(offset 68, float x3)");
    Fixture h;
    h.pass.compute()->push_members[1].scalar = vk::Scalar::Int;
    EXPECT_HAS(error_of(h), "differs from the C++ member (offset 64, int x3)");
    Fixture k;
    k.pass.compute()->push_members[0].count = 12;
    EXPECT_HAS(error_of(k), at + "'m' (GLSL: offset 0, float x16) differs from the C++ member "
                                 "(offset 0, float x12)");
    Fixture c;
    c.pass.compute()->push_members.push_back({"extra", 76, vk::Scalar::Float, 1});
    EXPECT_HAS(error_of(c), "pass 't.pass' (iface.comp): the C++ push struct's member 'extra' is "
                            "not in the shader's push-constant block");
    Fixture none; // no member table: the size alone is checked
    none.pass.compute()->push_members.clear();
    EXPECT_NO_THROW(none.bind());
}

// AG_PUSH_MEMBER reads the C++ struct's layout.
TEST(SpirvInterface, PushMemberTableOfAStruct) {
    struct S {
        float a[2];
        int32_t b;
        uint32_t c;
        float d;
    };
    const graph::PushMember a = AG_PUSH_MEMBER(S, a), b = AG_PUSH_MEMBER(S, b),
                            c = AG_PUSH_MEMBER(S, c), d = AG_PUSH_MEMBER(S, d);
    EXPECT_EQ(a.name, "a");
    EXPECT_EQ(a.count, 2u);
    EXPECT_EQ(a.scalar, vk::Scalar::Float);
    EXPECT_EQ(b.offset, 8u);
    EXPECT_EQ(b.scalar, vk::Scalar::Int);
    EXPECT_EQ(c.offset, 12u);
    EXPECT_EQ(c.scalar, vk::Scalar::Uint);
    EXPECT_EQ(d.offset, 16u);
    EXPECT_EQ(d.count, 1u);
}

// The executor pushes exactly pass.compute()->push_constants.size() bytes: fewer than the block
// ends at is an error, more (a C++ struct's tail padding) is not.
TEST(SpirvInterface, PushConstantBlockLargerThanTheBytesPushed) {
    Fixture f;
    f.pass.compute()->push_constants.resize(72);
    EXPECT_HAS(error_of(f), "pass 't.pass' (iface.comp): its push-constant block is 76 bytes in "
                            "the shader, the pass pushes 72");
    f.pass.compute()->push_constants.clear();
    EXPECT_HAS(error_of(f), "the pass pushes 0");
    f.pass.compute()->push_constants.resize(80);
    EXPECT_NO_THROW(f.bind());
}

// The dispatch's tile must be a whole number of workgroups per side: 16x16 covers an 8x8
// group at 2x2 texels an invocation (bloom's first level), 4x4 or 12x8 does not.
TEST(SpirvInterface, WorkgroupSizeAgainstTheDispatchTile) {
    Fixture f;
    f.pass.compute()->dispatch.local_x = f.pass.compute()->dispatch.local_y = 16;
    EXPECT_NO_THROW(f.bind());
    f.pass.compute()->dispatch.local_x = f.pass.compute()->dispatch.local_y = 4;
    EXPECT_HAS(error_of(f), "pass 't.pass' (iface.comp): its workgroup is 8x8x1 in the shader, "
                            "the pass dispatches over 'dst' in tiles of 4x4 texels");
    f.pass.compute()->dispatch.local_x = 12;
    f.pass.compute()->dispatch.local_y = 8;
    EXPECT_HAS(error_of(f), "tiles of 12x8");
    // Fixed group counts assume no tile.
    f.pass.compute()->dispatch.cover = graph::kNoResource;
    EXPECT_NO_THROW(f.bind());
}

// glslang writes local_size_x_id as LocalSizeId or a WorkgroupSize constant: either is read.
TEST(SpirvInterface, WorkgroupSizeFromSpecialisationConstants) {
    const auto words = compile("spec.comp", R"(#version 460
layout(local_size_x_id = 0, local_size_y = 4) in;
layout(binding = 0, r32f) uniform writeonly image2D dst;
void main() { imageStore(dst, ivec2(gl_GlobalInvocationID.xy), vec4(gl_WorkGroupSize.x)); }
)");
    const vk::ShaderInterface s = vk::reflect_spirv(words, "spec.comp");
    EXPECT_EQ(s.local_size[0], 1u); // the specialisation constant's default
    EXPECT_EQ(s.local_size[1], 4u);
    EXPECT_FALSE(s.has_push_constants);
}

TEST(SpirvInterface, CorruptWordStreamIsAnError) {
    const std::vector<uint32_t>& good = shader_words();
    auto expect_error = [](const std::vector<uint32_t>& w, const std::string& part) {
        try {
            vk::reflect_spirv(w, "bad.comp");
            ADD_FAILURE() << "no error for " << part;
        } catch (const Error& e) {
            EXPECT_HAS(e.what(), "shader bad.comp: its SPIR-V " + part);
        }
    };
    expect_error({}, "has 0 words");
    std::vector<uint32_t> w = good;
    w[0] = 0x03022307u;
    expect_error(w, "does not start with the SPIR-V magic number");
    w = good;
    w.resize(6); // the first instruction (OpCapability, two words) cut after its opcode word
    expect_error(w, "is not valid (");
    // Every prefix: an ag::Error or a result, never a read past the end (ASan builds see
    // that) nor another exception.
    for (size_t n = 0; n < good.size(); ++n) {
        try {
            vk::reflect_spirv(std::vector<uint32_t>(good.begin(), good.begin() + long(n)), "p");
        } catch (const Error&) {
        }
    }
    // Words overwritten at random (a corrupt cache file): the same.
    std::mt19937 rng(16);
    for (int trial = 0; trial < 400; ++trial) {
        w = good;
        for (int k = 0; k < 3; ++k)
            w[5 + rng() % (w.size() - 5)] = rng() % 4 ? rng() % 64 : rng();
        try {
            vk::reflect_spirv(w, "r");
        } catch (const Error&) {
        }
    }
}

namespace {

class SpirvInterfaceVk : public test::VulkanTest {};

} // namespace

// Every shipped config builds its pipelines, so every shipped shader matches its pass (the
// check runs in Executor's pipeline build), and a broken pass fails that build by name.
TEST_F(SpirvInterfaceVk, ShippedConfigsPassAndABrokenPassFailsThePipelineBuild) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(AG_SOURCE_CONFIG_DIR)) {
        if (e.path().extension() != ".json") continue;
        SCOPED_TRACE(e.path().string());
        config::SceneInfo scene; // every input, and a camera with a lens (as `validate`)
        scene.width = scene.height = 64;
        scene.slots = {config::scene_slots().begin(), config::scene_slots().end()};
        scene.camera = scene::Camera{};
        scene.camera->f_stop = 2.8f;
        scene.camera->focus_distance_m = 5.0f;
        const config::BuiltGraph built = config::build_graph(config::load_file(e.path()), scene);
        EXPECT_NO_THROW(graph::Executor(*ctx, *shaders, graph::compile(built.graph)));
        ++n;
    }
    EXPECT_GT(n, 10);

    const std::string path = std::string(AG_SOURCE_CONFIG_DIR) + "/minimal.json";
    config::SceneInfo scene;
    scene.width = scene.height = 64;
    config::BuiltGraph built = config::build_graph(config::load_file(path), scene);
    for (graph::Pass& p : built.graph.passes())
        if (graph::ComputeWork* c = p.compute(); c && !c->push_constants.empty())
            c->push_constants.resize(c->push_constants.size() - 4);
    try {
        graph::Executor exec(*ctx, *shaders, graph::compile(built.graph));
        ADD_FAILURE() << "the pipeline build took a pass pushing too few bytes";
    } catch (const Error& e) {
        EXPECT_HAS(e.what(), "its push-constant block is");
    }
}
