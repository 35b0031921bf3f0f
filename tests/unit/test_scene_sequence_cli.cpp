// `afterglow run --scene shot.gltf --frames A-B` as a user meets it: an animated glTF plays
// (frame f at (f - A) / fps), one output per frame, the raster's motion matching the
// animation's closed form; --camera-path moves the demo scene's camera; bad paths and
// misplaced options get the CLI's exit codes (2 arguments, 3 input). Tiny frames (64x48).
#include "engine/io/exr.h"
#include "support/cli_checks.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using ag::test::run_cli;
using nlohmann::json;

namespace {

constexpr uint32_t kW = 64, kH = 48;
constexpr double kYfov = 0.5, kCameraZ = 5, kSlide = 1.0; // the quad slides 1 m in 1 s

class SceneSequenceCli : public ag::test::ScratchDir {
  protected:
    // A 2 m quad at z = 0 facing a camera at z = 5, sliding +X by kSlide over [0, 1] s; with
    // `shrink`, scaled from 1 to 0 instead (singular at 1 s).
    std::string animated_gltf(bool shrink = false) const {
        const std::vector<float> pos = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
        const std::vector<float> nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
        const std::vector<uint16_t> idx = {0, 1, 2, 0, 2, 3};
        const std::vector<float> times = {0, 1};
        const std::vector<float> moves = shrink ? std::vector<float>{1, 1, 1, 0, 0, 0}
                                                : std::vector<float>{0, 0, 0, float(kSlide), 0, 0};
        std::vector<uint8_t> bin;
        auto put = [&](const void* p, size_t n) {
            const size_t at = bin.size();
            bin.resize(at + n);
            std::memcpy(bin.data() + at, p, n);
            return at;
        };
        const size_t o_pos = put(pos.data(), 48), o_nrm = put(nrm.data(), 48),
                     o_idx = put(idx.data(), 12), o_t = put(times.data(), 8),
                     o_m = put(moves.data(), 24);
        write("shot.bin", bin);
        auto view = [](size_t at, size_t n) {
            return json{{"buffer", 0}, {"byteOffset", at}, {"byteLength", n}};
        };
        json j = {
            {"asset", {{"version", "2.0"}}},
            {"scene", 0},
            {"scenes", {{{"nodes", {0, 1}}}}},
            {"nodes", {{{"mesh", 0}}, {{"camera", 0}, {"translation", {0, 0, kCameraZ}}}}},
            {"cameras",
             {{{"type", "perspective"}, {"perspective", {{"yfov", kYfov}, {"znear", 0.1}}}}}},
            {"meshes",
             {{{"primitives",
                {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}}}}}}},
            {"buffers", {{{"uri", "shot.bin"}, {"byteLength", bin.size()}}}},
            {"bufferViews",
             {view(o_pos, 48), view(o_nrm, 48), view(o_idx, 12), view(o_t, 8), view(o_m, 24)}},
            {"accessors",
             {{{"bufferView", 0},
               {"componentType", 5126},
               {"count", 4},
               {"type", "VEC3"},
               {"min", {-1, -1, 0}},
               {"max", {1, 1, 0}}},
              {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
              {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}},
              {{"bufferView", 3},
               {"componentType", 5126},
               {"count", 2},
               {"type", "SCALAR"},
               {"min", {0}},
               {"max", {1}}},
              {{"bufferView", 4}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}}}},
            {"animations",
             {{{"channels",
                {{{"sampler", 0},
                  {"target", {{"node", 0}, {"path", shrink ? "scale" : "translation"}}}}}},
               {"samplers", {{{"input", 3}, {"output", 4}}}}}}}};
        return write(shrink ? "shrink.gltf" : "shot.gltf", j.dump(1));
    }
    // frames 1-3 at 2 fps of `shot` into dir/c.####.exr (colour) and dir/m.####.exr (motion).
    ag::test::CommandResult run(const std::string& shot, const std::string& dir,
                                std::vector<std::string> extra = {}) const {
        std::vector<std::string> args = {"run",      "--scene",
                                         shot,       "--graph",
                                         graph(),    "--frames",
                                         "1-3",      "--fps",
                                         "2",        "--size",
                                         "64x48",    "--quiet",
                                         "--output", "final=" + file(dir + "/c.####.exr"),
                                         "--output", "motion=" + file(dir + "/m.####.exr")};
        args.insert(args.end(), extra.begin(), extra.end());
        return run_cli(args);
    }
    bool exists(const std::string& name) const { return std::filesystem::exists(file(name)); }
    std::string graph() const {
        return write("graph.json", R"({"version": "1.0", "passes": [],
            "outputs": {"final": "scene.color", "motion": "scene.motion"}})");
    }
};

} // namespace

// Frames 1-3 at 2 fps are the animation at 0, 0.5 and 1 s: three different images, and
// from the second frame on the quad's pixels moved by -f * 0.5 m / 5 m (f = W / (2 tan of
// half the horizontal field)): the surface was that far left a frame before. The first
// frame has no previous one: no motion. Tolerance 0.01 px: the EXR holds half floats
// (steps of 0.004 at 4-8 px).
TEST_F(SceneSequenceCli, AnAnimatedGltfPlaysAndItsMotionMatches) {
    const auto r =
        run_cli({"run", "--scene", animated_gltf(), "--graph", graph(), "--frames", "1-3", "--fps",
                 "2", "--size", "64x48", "--quiet", "--output", "final=" + file("c.####.exr"),
                 "--output", "motion=" + file("m.####.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("wrote 3 frames"), std::string::npos) << r.out;
    std::vector<ag::ExrFrame> color, motion;
    for (int f = 1; f <= 3; ++f) {
        color.push_back(ag::read_exr(file("c.000" + std::to_string(f) + ".exr")));
        motion.push_back(ag::read_exr(file("m.000" + std::to_string(f) + ".exr")));
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b)
            EXPECT_NE(color[size_t(a)].channels["R"], color[size_t(b)].channels["R"])
                << "frames " << a + 1 << " and " << b + 1 << " are the same image";
    const double f_px = kW / (2 * std::tan(0.5 * kYfov) * double(kW) / kH);
    const double expect = -f_px * (kSlide / 2) / kCameraZ;
    for (size_t k = 0; k < 3; ++k) {
        const std::vector<float>& mx = motion[k].channels["R"];
        const std::vector<float>& valid = motion[k].channels["A"];
        int on_quad = 0;
        for (size_t i = 0; i < mx.size(); ++i) {
            if (color[k].channels["R"][i] <= color[k].channels["R"][0] + 1e-3f) continue; // sky
            ++on_quad;
            ASSERT_NEAR(mx[i], k == 0 ? 0.0 : expect, 1e-2) << "frame " << k + 1 << " pixel " << i;
            ASSERT_EQ(valid[i], 1.0f);
        }
        EXPECT_GT(on_quad, 200) << "frame " << k + 1;
    }
}

// The demo scene's camera moved by a path: the frames differ and the still courtyard moves
// on screen (motion from the camera alone); the run's log names the path.
TEST_F(SceneSequenceCli, ACameraPathMovesTheDemoScenesCamera) {
    const std::string cam = write("path.json", R"({"times": "frames", "keys": [
        {"time": 0, "position": [0, 1.6, 6], "look_at": [0, 1, 0]},
        {"time": 1, "position": [0.3, 1.6, 6], "look_at": [0, 1, 0]}]})");
    const auto r = run_cli({"run", "--graph", graph(), "--camera-path", cam, "--frames", "0-1",
                            "--size", "64x48", "--output", "final=" + file("pc.#.exr"), "--output",
                            "motion=" + file("pm.#.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("camera path"), std::string::npos) << r.out;
    const ag::ExrFrame c0 = ag::read_exr(file("pc.0.exr")), c1 = ag::read_exr(file("pc.1.exr"));
    EXPECT_NE(c0.channels.at("R"), c1.channels.at("R"));
    const ag::ExrFrame m1 = ag::read_exr(file("pm.1.exr"));
    double most = 0;
    for (float v : m1.channels.at("R"))
        most = std::max(most, std::fabs(double(v)));
    EXPECT_GT(most, 0.5) << "the camera moved 0.3 m sideways: the scene moves on screen";
}

TEST_F(SceneSequenceCli, BadPathsAndMisplacedOptionsGetTheirExitCodes) {
    const std::string bad = write("bad.json", R"({"keys": [{"time": 0, "position": [0, 0]}]})");
    auto r = run_cli({"run", "--camera-path", bad, "--frames", "0-1", "--size", "64x48", "--output",
                      file("x.#.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_NE(r.out.find(bad + ": /keys/0"), std::string::npos) << r.out;
    r = run_cli({"run", "--camera-path", file("absent.json"), "--frames", "0-1", "--size", "64x48",
                 "--output", file("x.#.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_NE(r.out.find("absent.json"), std::string::npos) << r.out;
    r = run_cli({"run", "--camera-path", bad, "--size", "64x48", "--output", file("x.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("--camera-path needs --frames"), std::string::npos) << r.out;
    r = run_cli({"run", "--test-frame", "--frames", "0-1", "--output", file("x.#.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    r = run_cli({"run", "--frames", "0-2x", "--output", file("x.#.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_FALSE(std::ifstream(file("x.0.png"))) << "nothing written on an error";
}

// As for an --input sequence: a frame whose input is bad (here the animation scales the
// quad to 0 at frame 3, a singular object pose) stops the run with exit 3 naming it, after
// the frames before it were written; --keep-going renders the rest and lists it.
TEST_F(SceneSequenceCli, KeepGoingListsAFrameWithABadPoseAndRendersTheRest) {
    const std::string shot = animated_gltf(true);
    auto r = run(shot, "stop");
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "frame 3: object pose 1: the matrix is singular");
    EXPECT_TRUE(exists("stop/c.0002.exr"));
    EXPECT_FALSE(exists("stop/c.0003.exr"));
    r = run(shot, "kept", {"--keep-going"});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "1 of 3 frames failed:\n  frame 3: object pose 1");
    EXPECT_HAS(r.out, "wrote 2 frames");
    EXPECT_TRUE(exists("kept/c.0001.exr") && exists("kept/m.0002.exr"));
    EXPECT_FALSE(exists("kept/c.0003.exr") || exists("kept/m.0003.exr"));
}

// --resume renders only the frame whose outputs are missing, after one warm-up frame (its
// motion is from the frame before, which a cold start would not have: zero), and equals
// the full run exactly.
TEST_F(SceneSequenceCli, ResumeRendersWhatIsMissingAndEqualsAFullRun) {
    const std::string shot = animated_gltf();
    auto r = run(shot, "full");
    ASSERT_EQ(r.status, 0) << r.out;
    std::filesystem::copy(file("full"), file("resumed"));
    for (const char* f : {"resumed/c.0002.exr", "resumed/m.0002.exr"})
        std::filesystem::remove(file(f));
    r = run(shot, "resumed", {"--resume"});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "wrote 1 frames");
    EXPECT_HAS(r.out, "2 frames already complete; 1 warm-up frames first");
    for (const char* f : {"c.0002.exr", "m.0002.exr"}) {
        const ag::ExrFrame want = ag::read_exr(file(std::string("full/") + f));
        const ag::ExrFrame got = ag::read_exr(file(std::string("resumed/") + f));
        for (const char* c : {"R", "G", "B", "A"})
            EXPECT_EQ(got.channels.at(c), want.channels.at(c)) << f << " channel " << c;
    }
    // Everything complete: nothing to do.
    r = run(shot, "resumed", {"--resume"});
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "nothing to render");
}
