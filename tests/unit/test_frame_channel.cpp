// The per-frame channel and the scene-slot table, end to end through Pipeline: a test-only
// node type in a registry of the test's own (the built-in types plus one) copies the frame
// constants into an RGBA32F image, so every member the pipeline fills is read back as the
// shader saw it, frame after frame, and checked against values computed here.
#include "engine/base/error.h"
#include "engine/base/scene_slots.h"
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_math.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <gtest/gtest.h>

namespace ag {
namespace {

// Writes member k of the frame constants (as floats, matrices flattened) to pixel k of a
// 64x1 image; scene.color passes through nothing (the probe ignores it).
const char* kProbeSource = R"(#version 460
#extension GL_GOOGLE_include_directive : require
#define AG_FRAME_BINDING 2
#include "frame.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
layout(binding = 1, AG_FMT_dst) uniform writeonly image2D dst;
void main() {
    int x = int(gl_GlobalInvocationID.x);
    if (gl_GlobalInvocationID.y != 0u || x >= 64) return;
    vec4 v = vec4(0);
    if (x == 0) v = vec4(ag_frame.dt_s, float(ag_frame.frame_index),
                         float(ag_frame.history_valid), float(ag_frame.shot_frame));
    else if (x == 1) v = vec4(ag_frame.jitter_px, ag_frame.time_s, 0);
    else if (x < 6) v = ag_frame.view_from_world[x - 2];
    else if (x < 10) v = ag_frame.prev_view_from_world[x - 6];
    else if (x < 14) v = ag_frame.clip_from_view[x - 10];
    imageStore(dst, ivec2(x, 0), v);
}
)";

nodes::Registry probe_registry() {
    nodes::Registry r = nodes::builtin_nodes();
    nodes::NodeType t;
    t.name = "frame_probe";
    t.doc = "test only: the frame constants as pixels";
    t.inputs = {{"color", "anything"}};
    t.outputs = {{"color", "64x1 RGBA32F: the frame constants"}};
    t.build = [](nodes::BuildContext& ctx) {
        graph::ImageDesc d;
        d.format = graph::Format::RGBA32F;
        d.size = graph::SizeSpec::absolute(64, 1);
        const graph::ResourceId out = ctx.graph.create_image(ctx.id + ".color", d);
        ctx.compute(
            "", {.shader = "frame_probe.comp",
                 .uses = {{"src", ctx.input("color"), graph::Usage::StorageRead},
                          {"dst", out, graph::Usage::StorageWrite},
                          {nodes::kFrameVariable, ctx.frame_constants(), graph::Usage::BufferRead}},
                 .cover = out,
                 .source = kProbeSource});
        ctx.outputs["color"] = out;
    };
    r.add(std::move(t));
    return r;
}

const char* kProbeGraph = R"({"version": "1.0",
  "passes": [{"id": "probe", "type": "frame_probe", "inputs": {"color": "scene.color"}}],
  "outputs": {"final": "probe.color"}})";

class FrameChannel : public test::VulkanTest {};

scene::Mat4 translation(float x, float y, float z) {
    scene::Mat4 m = scene::identity();
    m[12] = x;
    m[13] = y;
    m[14] = z;
    return m;
}

} // namespace

// Three frames with their own dt, jitter and camera pose: each member holds this frame's
// value (prev_view_from_world the last frame's; on the first, this frame's), time_s the
// sum of the earlier dt_s. Values are exact in fp32 (translations of small integers, dt
// sums of dyadic fractions), so the comparison is exact.
TEST_F(FrameChannel, EveryMemberArrivesAsThePipelineFilledIt) {
    const nodes::Registry types = probe_registry();
    config::SceneInfo info;
    info.width = 8;
    info.height = 4;
    scene::Camera cam;
    cam.yfov = 0.75f;
    cam.znear = 0.25f;
    info.camera = cam;
    Pipeline p(*ctx, *shaders, config::parse(kProbeGraph, "probe.json", types), info);

    const float dts[3] = {0.25f, 0.5f, 0.125f};
    const float jitter[3][2] = {{0.25f, -0.5f}, {-0.375f, 0.125f}, {0.0f, 0.0f}};
    const scene::Mat4 proj = scene::clip_from_view(cam, 8.0f / 4.0f);
    float time = 0, prev_x = 0;
    for (int f = 0; f < 3; ++f) {
        FrameInputs in;
        in.color = Image(8, 4, 4, 0.5f);
        in.dt_s = dts[f];
        in.shot_frame = uint32_t(1001 + f);
        in.jitter_px = {jitter[f][0], jitter[f][1]};
        in.camera_pose = translation(float(f + 1), 0, 0); // world from camera: view x = -(f+1)
        p.run(in);
        const Image out = p.output("final");
        auto px = [&](int x, int c) { return out.data[size_t(x) * 4 + size_t(c)]; };
        SCOPED_TRACE("frame " + std::to_string(f));
        EXPECT_EQ(px(0, 0), dts[f]);
        EXPECT_EQ(px(0, 1), float(f));
        EXPECT_EQ(px(0, 2), f > 0 ? 1.0f : 0.0f);
        EXPECT_EQ(px(0, 3), float(1001 + f));
        EXPECT_EQ(px(1, 0), jitter[f][0]);
        EXPECT_EQ(px(1, 1), jitter[f][1]);
        EXPECT_EQ(px(1, 2), time);
        const float view_x = -float(f + 1);
        EXPECT_EQ(px(5, 0), view_x);                   // view_from_world column 3, x
        EXPECT_EQ(px(9, 0), f == 0 ? view_x : prev_x); // prev_view_from_world column 3, x
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                EXPECT_EQ(px(10 + c, r), proj[size_t(c * 4 + r)]) << "clip_from_view " << c << r;
        time += dts[f];
        prev_x = view_x;
    }
}

TEST_F(FrameChannel, AJitterOfMoreThanAPixelIsAnInputError) {
    const nodes::Registry types = probe_registry();
    config::SceneInfo info;
    info.width = 8;
    info.height = 4;
    Pipeline p(*ctx, *shaders, config::parse(kProbeGraph, "probe.json", types), info);
    FrameInputs in;
    in.color = Image(8, 4, 4, 0.5f);
    in.jitter_px = {1.5f, 0.0f};
    try {
        p.run(in);
        FAIL() << "a jitter of 1.5 px ran";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::InputData);
        EXPECT_NE(std::string(e.what()).find("jitter_px"), std::string::npos) << e.what();
    }
}

// A node keeping a frame-sized history (taa) fed an image of another size (the probe's
// 64x1 against an 8x4 frame): one config error naming the pass and both sizes
// (engine/nodes/frame_size.h, which ssr's temporal path shares).
TEST_F(FrameChannel, AHistoryNodeFedAnotherSizeNamesBothSizes) {
    const nodes::Registry types = probe_registry();
    const char* graph = R"({"version": "1.0", "passes": [
      {"id": "probe", "type": "frame_probe", "inputs": {"color": "scene.color"}},
      {"id": "aa", "type": "taa", "inputs": {"color": "probe.color"}}],
      "outputs": {"final": "aa.color"}})";
    config::SceneInfo info;
    info.width = 8;
    info.height = 4;
    try {
        Pipeline p(*ctx, *shaders, config::parse(graph, "taa.json", types), info);
        FAIL() << "taa took a 64x1 colour on an 8x4 frame";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("pass 'aa' (taa): the colour is 64x1, the frame 8x4 "
                                             "(the history is the frame's size)"),
                  std::string::npos)
            << e.what();
    }
}

// A config checked against one registry builds from it: the built-in one has no
// frame_probe, and says so with the nearest names.
TEST(NodeRegistry, ConfigsAreCheckedAgainstTheRegistryTheyAreGiven) {
    const nodes::Registry types = probe_registry();
    EXPECT_NO_THROW(config::parse(kProbeGraph, "probe.json", types));
    try {
        config::parse(kProbeGraph, "probe.json");
        FAIL() << "the built-in registry took frame_probe";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("unknown node type 'frame_probe'"), std::string::npos)
            << e.what();
    }
    nodes::Registry twice = nodes::builtin_nodes();
    EXPECT_THROW(twice.add(*nodes::builtin_nodes().find("gamma")), Error);
}

// Every slot of the table is a valid reference, and FrameInputs refuses a name outside it.
TEST_F(FrameChannel, SceneSlotsAreOneTable) {
    for (const SceneSlot& s : kSceneSlots)
        EXPECT_NO_THROW(config::parse(std::string(R"({"version": "1.0", "passes": [{"id": "g",
            "type": "gamma", "inputs": {"color": "scene.color"}}], "outputs": {"final": "g.color",
            "x": "scene.)") + std::string(s.name) +
                                          R"("}})",
                                      "slots.json"))
            << s.name;
    config::SceneInfo info;
    info.width = 4;
    info.height = 4;
    Pipeline p(*ctx, *shaders,
               config::parse(R"({"version": "1.0", "passes": [{"id": "g", "type": "gamma",
                   "inputs": {"color": "scene.color"}}], "outputs": {"final": "g.color"}})",
                             "slots.json"),
               info);
    FrameInputs in;
    in.color = Image(4, 4, 4, 0.5f);
    in.slots["velocity"] = Image(4, 4, 4, 0.0f);
    try {
        p.run(in);
        FAIL() << "an unknown slot ran";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("velocity"), std::string::npos) << m;
        EXPECT_NE(m.find("motion"), std::string::npos) << m; // the known ones are listed
    }
}

} // namespace ag
