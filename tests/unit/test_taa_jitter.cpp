// The sub-pixel jitter (engine/nodes/jitter.h): the Halton (2, 3) phases against values
// worked by hand, the G-buffer's jittered raster against the closed form of a tilted
// plane's depth, and who picks the offset (Pipeline: a host's own wins).
#include "engine/config/config.h"
#include "engine/frame_jitter.h"
#include "engine/nodes/jitter.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_math.h"
#include "support/taa_measures.h"
#include "support/vulkan_test.h"

#include <cmath>

using namespace ag;

// Halton points 1..8 by hand: base 2 digits reversed, 1/2 1/4 3/4 1/8 5/8 3/8 7/8 1/16 (mean
// 57/128); base 3, 1/3 2/3 1/9 4/9 7/9 2/9 5/9 8/9 (mean 1/2). Offsets are point - mean.
TEST(TaaJitter, PhasesAreTheCentredHaltonPoints) {
    const double x[8] = {64, 32, 96, 16, 80, 48, 112, 8}; // /128
    const double y[8] = {6, 12, 2, 8, 14, 4, 10, 16};     // /18
    double sx = 0, sy = 0;
    for (uint64_t f = 0; f < nodes::kJitterPhases; ++f) {
        const auto j = nodes::jitter_for_frame(f);
        EXPECT_FLOAT_EQ(j[0], float((x[f] - 57) / 128)) << "frame " << f;
        EXPECT_FLOAT_EQ(j[1], float((y[f] - 9) / 18)) << "frame " << f;
        EXPECT_LT(std::fabs(j[0]), 0.5f);
        EXPECT_LT(std::fabs(j[1]), 0.5f);
        sx += j[0];
        sy += j[1];
        // The sequence repeats every 8 frames.
        EXPECT_EQ(nodes::jitter_for_frame(f + 8 * 1000003), j);
    }
    EXPECT_NEAR(sx, 0.0, 1e-6) << "the 8 phases average to the pixel centre";
    EXPECT_NEAR(sy, 0.0, 1e-6);
}

namespace {

// A plane through (0, 0, -z0) facing the camera with normal n, tilted in x and y, filling
// the view: its planar depth along the ray through image point (u, v) (pixels) is closed
// form, n . (t dir) = n . (0, 0, -z0).
constexpr uint32_t kW = 64, kH = 48;
constexpr double kZ0 = 5.0, kYfov = 0.8;
constexpr double kN[3] = {0.6, -0.35, 0.71937473}; // unit length

scene::Scene tilted_plane() {
    scene::Scene s;
    s.name = "tilted";
    // Two tangents: e1 = normalize(Y x n), e2 = n x e1.
    const double l = std::hypot(kN[2], kN[0]);
    const double e1[3] = {kN[2] / l, 0, -kN[0] / l};
    const double e2[3] = {kN[1] * e1[2] - kN[2] * e1[1], kN[2] * e1[0] - kN[0] * e1[2],
                          kN[0] * e1[1] - kN[1] * e1[0]};
    const double r = 60;
    auto P = [&](double a, double b) {
        return scene::Vec3{float(a * e1[0] + b * e2[0]), float(a * e1[1] + b * e2[1]),
                           float(-kZ0 + a * e1[2] + b * e2[2])};
    };
    scene::Mesh m;
    m.positions = {P(-r, -r), P(r, -r), P(r, r), P(-r, r)};
    m.normals.assign(4, {float(kN[0]), float(kN[1]), float(kN[2])});
    m.indices = {0, 1, 2, 0, 2, 3};
    s.meshes.push_back(m);
    s.materials.push_back({});
    s.camera.yfov = float(kYfov);
    return s;
}

double plane_depth(double u, double v) {
    const double ty = std::tan(0.5 * kYfov), tx = ty * kW / kH;
    const double dx = (u / kW * 2 - 1) * tx, dy = -(v / kH * 2 - 1) * ty;
    return -kZ0 * kN[2] / (kN[0] * dx + kN[1] * dy - kN[2]);
}

config::SceneInfo info_for(const scene::Scene& s) {
    return test::taa::scene_info(s, kW, kH);
}

const char* kDepthGraph = R"({"version": "1.0", "passes": [],
  "outputs": {"depth": "scene.depth"}})";
const char* kTaaGraph = R"({"version": "1.0",
  "passes": [{"id": "aa", "type": "taa", "inputs": {"color": "scene.color"}}],
  "outputs": {"final": "aa.color", "depth": "scene.depth"}})";

class TaaJitterRaster : public test::VulkanTest {};

// The worst difference between the rendered depth and the plane's closed form seen through
// each pixel centre moved by -j (the convention: the image moves by +j).
double worst_error(const Image& depth, std::array<float, 2> j) {
    double worst = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const double want = plane_depth(x + 0.5 - j[0], y + 0.5 - j[1]);
            worst = std::max(worst, std::fabs(depth.at(x, y)[0] - want) / want);
        }
    return worst;
}

} // namespace

// The tilted plane's depth changes ~1-2% per pixel in x and ~1% in y, so a quarter-pixel
// offset moves it by ~0.3%: the render must match the offset closed form to 1e-4 relative (fp32
// interpolation of view positions) and miss the unjittered one by far more.
TEST_F(TaaJitterRaster, AJitteredRenderMovesByTheOffset) {
    const scene::Scene s = tilted_plane();
    Pipeline p(*ctx, *shaders, config::parse(kDepthGraph, "jitter.json"), info_for(s));
    EXPECT_FALSE(wants_jitter(p.config())) << "no node declares it";
    p.run({});
    EXPECT_LT(worst_error(p.output("depth"), {0, 0}), 1e-4) << "no node wants jitter: none";
    for (const std::array<float, 2> j :
         {std::array<float, 2>{0.25f, 0.0f}, {0.0f, -0.25f}, {-0.375f, 0.3125f}}) {
        FrameInputs in;
        in.jitter_px = j;
        p.run(in);
        const Image d = p.output("depth");
        EXPECT_LT(worst_error(d, j), 1e-4) << j[0] << "," << j[1];
        EXPECT_GT(worst_error(d, {0, 0}), 2e-3) << "the offset did move the image";
    }
}

// A graph with taa wants jitter: with none given, the pipeline takes the sequence's offset
// for its frame count; a host's own wins; taa with "jitter": false asks for none.
TEST_F(TaaJitterRaster, ThePipelinePicksTheSequenceUnlessTheHostGivesOne) {
    const scene::Scene s = tilted_plane();
    Pipeline p(*ctx, *shaders, config::parse(kTaaGraph, "jitter.json"), info_for(s));
    EXPECT_TRUE(wants_jitter(p.config()));
    for (uint64_t f = 0; f < 3; ++f) {
        p.run({});
        EXPECT_LT(worst_error(p.output("depth"), nodes::jitter_for_frame(f)), 1e-4) << f;
    }
    FrameInputs host;
    host.jitter_px = {0.125f, -0.25f};
    p.run(host);
    EXPECT_LT(worst_error(p.output("depth"), host.jitter_px), 1e-4) << "the host's own wins";

    config::GraphConfig off = config::parse(kTaaGraph, "jitter.json");
    off.nodes[0].params["jitter"] = false;
    Pipeline q(*ctx, *shaders, off, info_for(s));
    EXPECT_FALSE(wants_jitter(q.config()));
    q.run({});
    q.run({});
    EXPECT_LT(worst_error(q.output("depth"), {0, 0}), 1e-4) << "jitter off: none";
}

// Motion from depth under jitter (shaders/motion_from_depth.comp): a pixel's sample shows the
// unjittered point p + 0.5 - j, so its motion is that point's (docs/scene-input.md). A turn of
// 15 degrees under the sky (directions): the closed form at the unjittered point, in fp64,
// within 2e-3 px (test_motion.cpp's tolerance); at the pixel centre instead it is off by
// ~0.02 px (the turn's motion grows toward the image's sides).
TEST_F(TaaJitterRaster, MotionFromDepthIsTheUnjitteredPointsMotion) {
    const char* graph = R"({"version": "1.0", "passes": [],
      "outputs": {"motion": "scene.motion"}})";
    config::SceneInfo info;
    info.width = kW;
    info.height = kH;
    info.slots = {"color", "depth"};
    info.camera = scene::Camera{};
    info.camera->yfov = float(kYfov);
    Pipeline p(*ctx, *shaders, config::parse(graph, "motion.json"), info);
    const double yaw = 15.0 * 3.14159265358979 / 180.0, c = std::cos(yaw), sn = std::sin(yaw);
    scene::Mat4 turned = scene::identity();
    turned[0] = float(c), turned[2] = float(-sn), turned[8] = float(sn), turned[10] = float(c);
    FrameInputs f;
    f.color = Image(kW, kH, 4, 0.5f);
    f.depth = Image(kW, kH, 1, 1e10f);
    f.camera_pose = scene::identity();
    p.run(f);
    const std::array<float, 2> j = {0.375f, -0.3125f};
    f.camera_pose = turned;
    f.jitter_px = j;
    p.run(f);
    const Image m = p.output("motion");
    const double ty = std::tan(0.5 * kYfov), tx = ty * kW / kH;
    double worst = 0, worst_at_centre = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            auto motion_at = [&](double u, double v, double out[2]) {
                const double d[3] = {(u / kW * 2 - 1) * tx, -(v / kH * 2 - 1) * ty, -1};
                const double w[3] = {c * d[0] + sn * d[2], d[1], -sn * d[0] + c * d[2]};
                out[0] = (w[0] / -w[2] / tx * 0.5 + 0.5) * kW - u;
                out[1] = (-w[1] / -w[2] / ty * 0.5 + 0.5) * kH - v;
            };
            double want[2], centre[2];
            motion_at(x + 0.5 - j[0], y + 0.5 - j[1], want);
            motion_at(x + 0.5, y + 0.5, centre);
            const float* got = m.at(x, y);
            for (int i = 0; i < 2; ++i) {
                worst = std::max(worst, std::fabs(got[i] - want[i]));
                worst_at_centre = std::max(worst_at_centre, std::fabs(got[i] - centre[i]));
            }
        }
    EXPECT_LT(worst, 2e-3);
    EXPECT_GT(worst_at_centre, 1e-2) << "the jitter makes a difference here";
}
