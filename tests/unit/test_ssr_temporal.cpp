// ssr's temporal path (temporal auto/on) against the ray-traced mirror reflection over
// frames: a still camera after 1 and 4 frames, a moving camera (disoccluded pixels apart), a
// cut, non-finite inputs, and the single-frame path kept exact where the history is not valid.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "support/ssr_temporal_measures.h"
#include "support/test_scenes.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

using namespace ag;
namespace st = ag::test::ssr_temporal;

namespace {

class SsrTemporal : public test::VulkanTest {};

// The temporal path (temporal off is the default).
constexpr const char* kAuto = R"({"temporal": "auto"})";

void print(const char* what, size_t frame, const test::SsrScore& s) {
    std::printf("%-28s frame %zu: truth hits %zu, misses %.4f, false hits %.4f, rmse %.4f, "
                "on-screen found %.4f, off %.4f\n",
                what, frame, s.truth_hits, st::misses(s), st::false_share(s), s.rmse,
                s.visible_hit_rate(), s.off_share());
}

struct Case {
    const char* name;
    scene::Scene scene;
    uint32_t w, h;
};

std::vector<Case> cases() {
    return {{"demo", scene::demo_scene(), 128, 72},
            {"mirror_floor", test::mirror_floor_scene(), 128, 96}};
}

} // namespace

// The first frame of temporal auto is the single-frame path, pixel for pixel (a still
// `afterglow run` keeps today's quality); after 4 still frames every pixel has traced its
// own ray (at temporal_max_steps 32) and the errors are no worse than the single frame's.
// Measured at these sizes (frame 4 of auto against the single frame):
//   demo:         on-screen hits found 0.953 / 0.927, false hits 3.5 % / 6.8 %, both-hit
//                 pixels off by > 0.1 11.9 % / 19.3 %, rmse 0.375 / 0.354, misses of all true
//                 hits 0.290 / 0.296
//   mirror floor: found 0.989 / 0.983, false 0.69 % / 1.28 %, off 2.3 % / 5.8 %, rmse 0.117 /
//                 0.130, misses 0.150 / 0.142
// The radiance is judged by the share of pixels off by > 0.1 (the wrong surface) and by the
// RMSE within 10 %: at this size the RMSE is a handful of lamp pixels (emission 12: one wrong
// pixel adds ~0.19 on the demo), so a pixel more or less moves it by more than the method
// does. The misses of all true hits may grow by 0.01: those are hits whose point is off
// screen, which the single frame's upsample finds by spreading a neighbour's ray; the
// full-resolution trace misses them too (0.144 on the mirror floor).
TEST_F(SsrTemporal, StillCameraAfterFourFramesIsNoWorseThanOneSingleFrame) {
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name);
        const std::vector<st::Frame> frames =
            st::trace_path(c.scene, st::still(c.scene, 4), c.w, c.h);
        const auto off = st::run(*ctx, *shaders, frames, R"({"temporal": "off"})");
        const auto aut = st::run(*ctx, *shaders, frames, kAuto);
        for (size_t i = 0; i < frames.size(); ++i) {
            print((std::string(c.name) + " off").c_str(), i + 1, off[i].all);
            print((std::string(c.name) + " auto").c_str(), i + 1, aut[i].all);
        }
        EXPECT_EQ(aut[0].reflection.data, off[0].reflection.data);
        const test::SsrScore &a = aut[3].all, &o = off[3].all;
        ASSERT_GT(o.visible, 1000u);
        EXPECT_TRUE(a.finite);
        EXPECT_GE(a.visible_hit_rate(), o.visible_hit_rate());
        EXPECT_LE(a.false_hits, o.false_hits);
        EXPECT_LE(a.off_share(), o.off_share());
        EXPECT_LE(a.rmse, 1.1 * o.rmse);
        EXPECT_LE(st::misses(a), st::misses(o) + 0.01);
        // Each frame of the 4 traced its own pixels: the errors fall from frame 1 to 4.
        EXPECT_LT(a.off_share(), aut[0].all.off_share());
    }
}

// Why temporal is not the default: on llvmpipe its steady frame costs what resolution full
// costs (docs/performance.md, the bench), and one full-resolution frame is at least as close
// to the truth as 4 still temporal frames, which converge to it (each pixel's own ray on
// fewer steps). Measured at these sizes, full / temporal after 4: demo rmse 0.272 / 0.375,
// misses 0.273 / 0.290, false hits 0.033 / 0.035 per true hit; mirror floor 0.104 / 0.117,
// 0.144 / 0.150, 0.0057 / 0.0069. Asserted without slack: each measure of full is at most
// temporal's (the smallest margin, the mirror floor's misses, is 4 %).
TEST_F(SsrTemporal, OneFullResolutionFrameIsNoWorseThanFourTemporalFrames) {
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name);
        const std::vector<st::Frame> frames =
            st::trace_path(c.scene, st::still(c.scene, 4), c.w, c.h);
        const auto full = st::run(*ctx, *shaders, {frames[0]}, R"({"resolution": "full"})");
        const auto aut = st::run(*ctx, *shaders, frames, kAuto);
        const test::SsrScore &f = full[0].all, &a = aut[3].all;
        print((std::string(c.name) + " full").c_str(), 1, f);
        print((std::string(c.name) + " auto").c_str(), 4, a);
        ASSERT_GT(f.truth_hits, 1000u);
        EXPECT_LE(f.rmse, a.rmse);
        EXPECT_LE(st::misses(f), st::misses(a));
        EXPECT_LE(st::false_share(f), st::false_share(a));
    }
}

// Along a moving camera (a sideways dolly of 4 cm a frame, about a pixel of motion at these
// sizes) the history follows the reflected points. Means over frames 4-8 (auto against the
// single frame), measured:
//   demo:         found 0.927 / 0.931, false 4.2 % / 6.4 %, off 13.7 % / 19.4 %, rmse 0.319 /
//                 0.288, misses 0.260 / 0.238 (worse: not asserted, see docs/performance.md);
//                 disoccluded pixels (frames 2-8, 445 true hits) misses 0.31 / 0.31
//   mirror floor: found 0.989 / 0.981, false 0.84 % / 1.18 %, off 3.7 % / 5.9 %, rmse 0.151 /
//                 0.139, misses 0.156 / 0.155; disoccluded misses 0.21 / 0.21
// And on the mirror floor at 12 cm a frame (about 3 px of motion): found 0.982 / 0.977, false
// 1.0 % / 1.5 %, off 3.7 % / 5.8 %, rmse 0.144 / 0.153 (0.177 when the history is found by the
// surface point instead of the reflected one), disoccluded misses 0.26 / 0.22.
// Asserted: as many on-screen hits found within 0.01, fewer false hits, fewer pixels off, the
// RMSE within 15 % at 4 cm a frame (the lamp pixels, as above, and the nearest-texel
// reprojection's half-pixel shifts) and no worse at 12 cm, the disoccluded pixels' misses
// within 0.05 of the single frame's (they have no history: their estimate is this frame's
// rays alone, from other pixels of the block, on the temporal path's 32 steps).
TEST_F(SsrTemporal, MovingCameraIsNoWorseThanTheSingleFrame) {
    struct Moving {
        Case c;
        float step_m;
        double rmse_factor;
    };
    const std::vector<Case> cs = cases();
    const Moving moving[] = {{cs[0], 0.04f, 1.15}, {cs[1], 0.04f, 1.15}, {cs[1], 0.12f, 1.0}};
    for (const auto& [c, step_m, rmse_factor] : moving) {
        SCOPED_TRACE(std::string(c.name) + " at " + std::to_string(step_m) + " m a frame");
        const std::vector<st::Frame> frames =
            st::trace_path(c.scene, st::strafe(c.scene, 8, step_m), c.w, c.h);
        const auto off = st::run(*ctx, *shaders, frames, R"({"temporal": "off"})");
        const auto aut = st::run(*ctx, *shaders, frames, kAuto);
        struct Mean {
            double found = 0, fals = 0, off = 0, rmse = 0, miss = 0, dis_miss = 0;
            size_t dis_hits = 0;
        };
        auto mean = [&](const std::vector<st::FrameScore>& r) {
            Mean m;
            for (size_t i = 3; i < r.size(); ++i) {
                m.found += r[i].all.visible_hit_rate() / 5;
                m.fals += st::false_share(r[i].all) / 5;
                m.off += r[i].all.off_share() / 5;
                m.rmse += r[i].all.rmse / 5;
                m.miss += st::misses(r[i].all) / 5;
            }
            size_t missed = 0;
            for (size_t i = 1; i < r.size(); ++i) {
                m.dis_hits += r[i].disoccluded.truth_hits;
                missed += r[i].disoccluded.truth_hits - r[i].disoccluded.found;
            }
            m.dis_miss = m.dis_hits ? double(missed) / double(m.dis_hits) : 0.0;
            return m;
        };
        const Mean a = mean(aut), o = mean(off);
        std::printf("%s moving %.2f m a frame, frames 4-8, auto / off: found %.4f / %.4f, false "
                    "%.4f / %.4f, "
                    "off %.4f / %.4f, rmse %.4f / %.4f, misses %.4f / %.4f; disoccluded (%zu "
                    "true hits) misses %.4f / %.4f\n",
                    c.name, step_m, a.found, o.found, a.fals, o.fals, a.off, o.off, a.rmse, o.rmse,
                    a.miss, o.miss, a.dis_hits, a.dis_miss, o.dis_miss);
        ASSERT_GT(a.dis_hits, 200u);
        EXPECT_GE(a.found, o.found - 0.01);
        EXPECT_LE(a.fals, o.fals);
        EXPECT_LE(a.off, o.off);
        EXPECT_LE(a.rmse, rmse_factor * o.rmse);
        EXPECT_LE(a.dis_miss, o.dis_miss + 0.05);
    }
}

// A cut (history_valid 0: here a resize to the same size, which rebuilds the graph) resets
// the history: the next frame is the single-frame path's, pixel for pixel, whatever the
// frames before showed.
TEST_F(SsrTemporal, ACutResetsTheHistory) {
    const scene::Scene a = scene::demo_scene(), b = test::mirror_floor_scene();
    const uint32_t w = 96, h = 64;
    const std::vector<st::Frame> fa = st::trace_path(a, st::still(a, 3), w, h);
    const std::vector<st::Frame> fb = st::trace_path(b, st::still(b, 1), w, h);
    const test::PrimaryInput in = test::primary_input(fb[0].primary, fb[0].camera);
    auto frame = [](const st::Frame& f) {
        FrameInputs fi = test::primary_input(f.primary, f.camera).frame;
        fi.camera_pose = f.camera.world_from_camera;
        return fi;
    };
    Pipeline fresh(*ctx, *shaders, config::parse(st::graph(R"({"temporal": "off"})"), "t"),
                   in.info);
    fresh.run(frame(fb[0]));
    Pipeline p(*ctx, *shaders, config::parse(st::graph(kAuto), "t"), in.info);
    for (const st::Frame& f : fa)
        p.run(frame(f));
    ASSERT_EQ(p.resize(w, h), "");
    p.run(frame(fb[0]));
    EXPECT_EQ(p.output("reflection").data, fresh.output("reflection").data);
}

// A cut inside a sequence (no reset: the demo scene, then the mirror floor, under one camera)
// finds most pixels' history on another surface and drops it (the plane test). Measured, the
// frame after the cut against the single frame on its own: on-screen hits found 0.908 /
// 0.983, off by > 0.1 10.6 % / 6.6 %, false hits 2.0 % / 1.5 %; keeping every history (no
// plane test) 0.587, 39 %, 13 %. Not all: where both scenes have a floor on the same plane the
// history passes until the pixel's own ray restarts it (within 4 frames), and the pixels
// without history get this frame's rays from other pixels of their block, on 32 steps.
// Asserted with room for those: found within 0.1, off at most twice, false hits within 1 %.
TEST_F(SsrTemporal, ACutWithinASequenceKeepsNoHistory) {
    const scene::Scene a = scene::demo_scene(), b = test::mirror_floor_scene();
    const uint32_t w = 96, h = 64;
    std::vector<st::Frame> frames = st::trace_path(a, st::still(b, 4), w, h);
    std::vector<st::Frame> cut = st::trace_path(b, st::still(b, 1), w, h);
    frames.push_back(std::move(cut[0]));
    const auto seq = st::run(*ctx, *shaders, frames, kAuto);
    const auto single = st::run(*ctx, *shaders, {frames.back()}, R"({"temporal": "off"})");
    const test::SsrScore &s = seq.back().all, &o = single[0].all;
    print("after the cut", 5, s);
    print("single frame", 1, o);
    ASSERT_GT(o.found, 500u);
    EXPECT_GE(s.visible_hit_rate(), o.visible_hit_rate() - 0.1);
    EXPECT_LE(s.off_share(), 2.0 * o.off_share());
    EXPECT_LE(st::false_share(s), st::false_share(o) + 0.01);
}

// temporal on at resolution full is refused with a message naming it; auto and off trace
// every pixel there and keep no history; the default (off) keeps none either.
TEST_F(SsrTemporal, TemporalOnNeedsHalfResolution) {
    const scene::Scene s = test::mirror_floor_scene();
    config::SceneInfo info;
    info.width = 16;
    info.height = 8;
    info.slots = {"color", "depth", "normal"};
    info.camera = s.camera;
    try {
        Pipeline p(*ctx, *shaders,
                   config::parse(st::graph(R"({"temporal": "on", "resolution": "full"})"), "t"),
                   info);
        ADD_FAILURE() << "temporal on at resolution full must not build";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("temporal"), std::string::npos) << e.what();
    }
    for (const char* params : {"{}", R"({"resolution": "full"})", R"({"temporal": "off"})"}) {
        const config::BuiltGraph built =
            config::build_graph(config::parse(st::graph(params), "t"), info);
        EXPECT_EQ(built.graph.find_resource("fx.history.prev"), graph::kNoResource) << params;
    }
    const config::BuiltGraph built =
        config::build_graph(config::parse(st::graph(kAuto), "t"), info);
    EXPECT_NE(built.graph.find_resource("fx.history.prev"), graph::kNoResource);
}

// NaN and Inf in the colour, depth and normals of one frame never reach the history: every
// later frame is finite, and once each pixel has traced its own ray again (4 frames) no
// outlier is left (the sanitised Inf, 65504, restarts the mean: a changed hit), every value
// within the range of the clean input's colours.
TEST_F(SsrTemporal, NonFiniteInputsNeverPoisonTheHistory) {
    const scene::Scene s = test::mirror_floor_scene();
    const uint32_t w = 96, h = 64;
    const std::vector<st::Frame> frames = st::trace_path(s, st::still(s, 1), w, h);
    const st::Frame& f = frames[0];
    std::vector<FrameInputs> clean(9, test::primary_input(f.primary, f.camera).frame);
    std::vector<FrameInputs> dirty = clean;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    const float bad[] = {nan, inf, -inf};
    for (uint32_t y = 20; y < 44; ++y)
        for (uint32_t x = 30; x < 70; ++x) {
            const float v = bad[(x + y) % 3];
            float* c = dirty[2].color.at(x, y);
            c[x % 4] = v;
            if (x % 5 == 0) dirty[2].depth->at(x, y)[0] = v;
            if (x % 7 == 0) dirty[2].normal->at(x, y)[y % 3] = v;
        }
    const std::vector<st::Frame> still = st::trace_path(s, st::still(s, 9), w, h);
    const auto a = st::run(*ctx, *shaders, still, kAuto, &clean);
    const auto b = st::run(*ctx, *shaders, still, kAuto, &dirty);
    for (size_t i = 0; i < b.size(); ++i) {
        SCOPED_TRACE(i);
        EXPECT_TRUE(b[i].all.finite);
        for (float v : b[i].reflection.data)
            ASSERT_TRUE(std::isfinite(v));
    }
    float top = 0;
    for (float v : clean[0].color.data)
        top = std::max(top, v);
    for (size_t i = 7; i < b.size(); ++i) {
        size_t differ = 0;
        float worst = 0;
        for (size_t k = 0; k < b[i].reflection.data.size(); ++k) {
            worst = std::max(worst, b[i].reflection.data[k]);
            differ += std::abs(a[i].reflection.data[k] - b[i].reflection.data[k]) > 1e-3f;
        }
        std::printf("frame %zu: %zu values differ from the clean run, largest %.3f (input %.3f)\n",
                    i, differ, worst, top);
        EXPECT_LE(worst, top * 1.001f);
    }
}
