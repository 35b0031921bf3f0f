// Motion from EXR inputs and from the host (issue 22, item 1). The oracle for the sign is
// the pictures themselves: a square moved by a known shift between two frames, its motion
// written the way Blender's EXR writer names and signs the Vector pass (Cycles:
// previous - current raster position, raster y up; engine/io/exr_layers.h), or the way
// Nuke's backward/forward u/v layers do; the slot's motion must lead every pixel of the
// square in this frame onto the square in the previous frame (docs/scene-input.md:
// p + motion = where it was). Bad motion (NaN, wrong size, a wrong --channels) is one
// clear error. The host binds scene.motion on both paths.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/io/exr.h"
#include "engine/io/exr_layers.h"
#include "engine/pipeline.h"
#include "samples/embed/host.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"
#include "support/vulkan_test.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

using namespace ag;

namespace {

constexpr uint32_t kW = 40, kH = 30;
// The square's top-left corner (EXR rows, top down) in the previous and this frame: 3 px
// right and 2 px up on screen.
constexpr int kPrevX = 10, kPrevY = 14, kDx = 3, kDy = -2, kSide = 8;

bool in_square(int x, int y, int x0, int y0) {
    return x >= x0 && x < x0 + kSide && y >= y0 && y < y0 + kSide;
}

// The file's channels: colour, and for every pixel of the square (its other pixels are
// still) the motion `motion` writes in its convention, given the shift in EXR rows (y down).
using Channels = std::map<std::string, std::vector<float>>;
Channels frame_with(const std::function<void(Channels&, size_t, float dx, float dy)>& motion,
                    const std::vector<std::string>& color) {
    Channels c;
    for (const std::string& ch : color)
        c[ch].assign(size_t(kW) * kH, 1.0f);
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const bool moving = in_square(int(x), int(y), kPrevX + kDx, kPrevY + kDy);
            motion(c, size_t(y) * kW + x, moving ? float(kDx) : 0.0f, moving ? float(kDy) : 0.0f);
        }
    return c;
}

// Blender (Cycles' primitive_motion_vector): X, Y = previous - current, Z, W = current -
// next, raster y up; the square moves at a constant velocity, so next - current = the shift.
Channels blender_file() {
    return frame_with(
        [](Channels& c, size_t i, float dx, float dy) {
            for (const char* ch : {"X", "Y", "Z", "W"})
                c[std::string("ViewLayer.Vector.") + ch].resize(size_t(kW) * kH);
            c["ViewLayer.Vector.X"][i] = -dx;
            c["ViewLayer.Vector.Y"][i] = dy; // -(-dy): previous - current, y up
            c["ViewLayer.Vector.Z"][i] = -dx;
            c["ViewLayer.Vector.W"][i] = dy;
        },
        {"ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B",
         "ViewLayer.Combined.A"});
}

// Nuke: backward = previous - current, forward = next - current, pixels, y up.
Channels nuke_file(bool backward) {
    return frame_with(
        [&](Channels& c, size_t i, float dx, float dy) {
            const std::string side = backward ? "backward." : "forward.";
            c[side + "u"].resize(size_t(kW) * kH);
            c[side + "v"].resize(size_t(kW) * kH);
            c[side + "u"][i] = backward ? -dx : dx;
            c[side + "v"][i] = backward ? dy : -dy;
        },
        {"rgba.red", "rgba.green", "rgba.blue", "rgba.alpha"});
}

class ExrMotion : public test::ScratchDir {
  protected:
    // The file's motion as the slot holds it, read the way the CLI reads the file.
    Image read_motion(const std::string& path, const ChannelOverrides& ov = {}) {
        const ExrFrame f = read_exr(path, ov);
        const auto m = find_motion_channels(f.channel_names, ov.motion);
        if (!m) throw std::runtime_error("no motion found in " + path);
        description = m->description;
        return motion_image(f, path, *m);
    }
    std::string write_file(const std::string& name, const Channels& c) {
        write_exr_channels(file(name), kW, kH, c, /*half=*/false);
        return file(name);
    }
    std::string description;
};

// Every pixel of the square in this frame lands, by its motion, on the square in the
// previous frame; still pixels have motion 0 and .w = 1.
void expect_leads_to_previous(const Image& m) {
    ASSERT_EQ(m.channels, 4u);
    int moving = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const float* v = m.at(x, y);
            EXPECT_EQ(v[3], 1.0f);
            if (!in_square(int(x), int(y), kPrevX + kDx, kPrevY + kDy)) {
                EXPECT_EQ(v[0], 0.0f);
                EXPECT_EQ(v[1], 0.0f);
                continue;
            }
            ++moving;
            const float px = float(x) + v[0], py = float(y) + v[1];
            EXPECT_TRUE(in_square(int(std::lround(px)), int(std::lround(py)), kPrevX, kPrevY))
                << "pixel (" << x << ", " << y << ") + motion (" << v[0] << ", " << v[1]
                << ") is off the previous square";
            // Exactly the shift back (the values are small integers, exact in fp32).
            EXPECT_EQ(v[0], float(-kDx));
            EXPECT_EQ(v[1], float(-kDy));
        }
    EXPECT_EQ(moving, kSide * kSide);
}

TEST_F(ExrMotion, BlenderVectorPassLeadsEachPixelToThePreviousFrame) {
    const std::string path = write_file("blender.exr", blender_file());
    expect_leads_to_previous(read_motion(path));
    EXPECT_NE(description.find("Blender Vector pass"), std::string::npos) << description;
    // Only X and Y are decoded: Z and W (towards the next frame) stay on disk.
    const ExrFrame f = read_exr(path, ChannelOverrides{});
    EXPECT_TRUE(f.channels.count("ViewLayer.Vector.X"));
    EXPECT_FALSE(f.channels.count("ViewLayer.Vector.Z"));
}

TEST_F(ExrMotion, NukeBackwardAndForwardLayersLeadToThePreviousFrame) {
    expect_leads_to_previous(read_motion(write_file("back.exr", nuke_file(true))));
    expect_leads_to_previous(read_motion(write_file("fwd.exr", nuke_file(false))));
    EXPECT_NE(description.find("constant-velocity guess"), std::string::npos) << description;
}

TEST_F(ExrMotion, ChosenChannelsKeepTheirPassConventionOrAreTakenAsGiven) {
    Channels c = blender_file();
    // The same motion already in the slot's convention, under names of no known pass.
    c["mv.x"].assign(size_t(kW) * kH, 0.0f);
    c["mv.y"].assign(size_t(kW) * kH, 0.0f);
    for (size_t i = 0; i < size_t(kW) * kH; ++i) {
        c["mv.x"][i] = c["ViewLayer.Vector.X"][i];
        c["mv.y"][i] = -c["ViewLayer.Vector.Y"][i];
    }
    const std::string path = write_file("chosen.exr", c);
    ChannelOverrides ov;
    ov.motion = {"mv.x", "mv.y"};
    expect_leads_to_previous(read_motion(path, ov));
    ov.motion = {"ViewLayer.Vector.X", "ViewLayer.Vector.Y"};
    expect_leads_to_previous(read_motion(path, ov));
    ov.motion = {"mv.x"};
    EXPECT_THROW(read_motion(path, ov), Error);
    ov.motion = {"mv.x", "nope.y"};
    try {
        read_motion(path, ov);
        FAIL() << "a motion channel the file does not have";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("motion channel 'nope.y' is not in the file"),
                  std::string::npos)
            << e.what();
    }
}

TEST_F(ExrMotion, NonFiniteMotionIsRefusedNamingFileChannelAndPixel) {
    Channels c = blender_file();
    c["ViewLayer.Vector.Y"][size_t(7) * kW + 5] = std::numeric_limits<float>::quiet_NaN();
    const std::string path = write_file("nan.exr", c);
    try {
        read_motion(path);
        FAIL() << "NaN motion was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::InputData);
        EXPECT_NE(std::string(e.what()).find(path + ": motion channel 'ViewLayer.Vector.Y' "
                                                    "holds NaN at pixel (5, 7)"),
                  std::string::npos)
            << e.what();
    }
}

TEST_F(ExrMotion, TheCliSaysWhichMotionItReadsAndRefusesBadMotion) {
    const std::string good = write_file("blender.exr", blender_file());
    test::CommandResult r = test::run_cli({"plan", "--input", good});
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("motion=ViewLayer.Vector.X,ViewLayer.Vector.Y (Blender Vector pass: y "
                         "flipped)"),
              std::string::npos)
        << r.out;
    r = test::run_cli({"plan", "--input", good, "--channels", "motion=ViewLayer.Vector.X"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("motion takes 2 channel names"), std::string::npos) << r.out;
    r = test::run_cli({"plan", "--input", good, "--channels", "speed=X,Y"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("no slot 'speed'"), std::string::npos) << r.out;
    Channels c = blender_file();
    c["ViewLayer.Vector.X"][3] = std::numeric_limits<float>::infinity();
    r = test::run_cli({"plan", "--input", write_file("inf.exr", c)});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_NE(r.out.find("holds Inf at pixel (3, 0)"), std::string::npos) << r.out;
}

const char* kMotionOut = R"({"version": "1.0",
  "passes": [{"id": "g", "type": "gamma", "inputs": {"color": "scene.color"}}],
  "outputs": {"final": "g.color", "motion": "scene.motion"}})";

class HostMotion : public test::VulkanTest {
  protected:
    static config::SceneInfo scene() {
        config::SceneInfo info;
        info.width = kW;
        info.height = kH;
        info.slots = {"color", "motion"};
        return info;
    }
};

TEST_F(HostMotion, FrameInputsSlotsCarryTheHostsMotionUnchanged) {
    Pipeline p(*ctx, *shaders, config::parse(kMotionOut, "motion.json"), scene());
    FrameInputs in;
    in.color = Image(kW, kH, 4, 0.5f);
    Image motion(kW, kH, 4, 0.0f);
    for (size_t i = 0; i < motion.pixel_count(); ++i) {
        motion.data[i * 4 + 0] = float(i % 7) - 3.25f; // exact in fp32, not in fp16
        motion.data[i * 4 + 1] = 1000.5f - float(i % 5);
        motion.data[i * 4 + 3] = 1.0f;
    }
    in.slots["motion"] = motion;
    p.run(in);
    const Image out = p.output("motion");
    ASSERT_EQ(out.data.size(), motion.data.size());
    EXPECT_EQ(out.data, motion.data); // stored as RGBA32F: bit for bit
    EXPECT_TRUE(std::none_of(p.notes().begin(), p.notes().end(), [](const std::string& n) {
        return n.find("derived") != std::string::npos;
    })) << "the host's motion was replaced by derived motion";

    in.slots["motion"] = Image(kW / 2, kH / 2, 4, 0.0f);
    EXPECT_THROW(p.run(in), Error) << "a half-size motion image";
    // A host's non-finite motion is passed on, as it is on the GPU path where afterglow
    // cannot read it: the nodes that read motion take it as unknown (no history, no blur;
    // Taa.NonFiniteMotionOrColourDoesNotPoisonTheHistory, MotionBlur.NanAndInfMotionIsNoBlur).
    motion.data[4 * 9 + 1] = std::numeric_limits<float>::quiet_NaN();
    in.slots["motion"] = motion;
    EXPECT_NO_THROW(p.run(in));
}

TEST_F(HostMotion, AHostImageBindsSceneMotionOnTheGpuPath) {
    const char* json = R"({"version": "1.0",
      "passes": [{"id": "m", "type": "gamma", "inputs": {"color": "scene.motion"}}],
      "outputs": {"final": "m.color"}})";
    const graph::Access undefined{VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE,
                                  VK_IMAGE_LAYOUT_UNDEFINED};
    EmbedOptions embed;
    const graph::Access host_writes{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                    VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL};
    embed.images = {{"scene.motion", host_writes, host_writes}, {"final", undefined, host_writes}};
    config::SceneInfo info = scene();
    info.slots = {"motion"};
    Pipeline p(*ctx, *shaders, config::parse(json, "m.json"), info, embed);
    const HostRequirements req = p.host_requirements("scene.motion");
    EXPECT_EQ(req.format, VK_FORMAT_R32G32B32A32_SFLOAT);
    EXPECT_TRUE(req.usage & VK_IMAGE_USAGE_STORAGE_BIT);
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    host::Image motion =
        host::make_image(ctx->physical_device(), ctx->device(), req.format, kW, kH, usage);
    host::Image out = host::make_image(ctx->physical_device(), ctx->device(),
                                       p.host_format("final"), kW, kH, usage);
    ctx->submit_and_wait([&](VkCommandBuffer cmd) {
        host::barrier(cmd, motion.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
                      VK_PIPELINE_STAGE_2_NONE, 0, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
        p.record(cmd, 0,
                 {{"scene.motion", {motion.image, motion.view, req.format, {kW, kH}, usage}},
                  {"final", {out.image, out.view, out.format, {kW, kH}, usage}}});
    });
    host::destroy(ctx->device(), motion);
    host::destroy(ctx->device(), out);
}

} // namespace
