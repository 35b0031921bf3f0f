// motion_blur (McGuire et al. 2012) on an analytic frame: a bright square moving in front of
// a still textured background (tests/support/motion_blur_reference.h), its colour, depth
// and motion given as the scene, against the square's shutter average in fp64; the still
// background, a closed shutter, NaN/Inf and over-long motion, tiny sizes, and a scene
// without motion.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "support/graph_run.h"
#include "support/motion_blur_reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <limits>
#include <string>

using namespace ag;

namespace {

std::string graph_json(const std::string& params = "{}") {
    return R"({"version": "1.0", "passes": [{"id": "mb", "type": "motion_blur",
      "inputs": {"color": "scene.color", "motion": "scene.motion", "depth": "scene.depth"},
      "params": )" +
           params + R"(}], "outputs": {"color": "mb.color", "in": "scene.color"}})";
}

struct Result {
    Image out, in; // the blurred frame, and the input as the graph stored it (RGBA16F)
};

class MotionBlur : public test::VulkanTest {
  protected:
    Result run(const mbref::Frame& f, const std::string& params = "{}") {
        config::SceneInfo info;
        info.width = f.color.width;
        info.height = f.color.height;
        info.slots = {"color", "depth", "motion"};
        Pipeline p(*ctx, *shaders, config::parse(graph_json(params), "motion_blur.json"), info);
        FrameInputs in;
        in.color = f.color;
        in.depth = f.depth;
        in.slots["motion"] = f.motion;
        p.run(in);
        return {p.output("color"), p.output("in")};
    }
};

bool same_rgb(const Image& a, const Image& b, uint32_t x, uint32_t y, double tol = 0) {
    for (int k = 0; k < 3; ++k)
        if (!(std::abs(double(a.at(x, y)[k]) - double(b.at(x, y)[k])) <= tol)) return false;
    return true;
}

} // namespace

// The square (24 px, 25.3 px a frame) under a 180-degree shutter smears 6.3 px each way.
// The sharp frame's error against the shutter average is the whole smear; the filter must
// remove a good part of it: at most 0.8 of it may be left. Measured 0.635 (RMSE 0.169
// against the sharp frame's 0.267). The paper's filter is "plausible", not exact, and its
// error here is a bias, not noise (31 samples do no better): inside the moving square next
// to its silhouette the cylinder term weighs the square's own samples 2-4x a revealed
// background sample, so the square stays nearly opaque where the truth is half background
// (5.3 against 3.4 of 6.0 at its left edge), and the trail outside rises too fast. The
// bound leaves room for that bias and for fp16 and jitter, and fails a filter that blurs
// too little, too far or not at all (ratio 1).
TEST_F(MotionBlur, AMovingSquareComesCloseToItsShutterAverage) {
    const mbref::MovingSquare sq;
    const Result r = run(mbref::frame(sq));
    const Image truth = mbref::truth(sq, 0.5);
    const double sharp = mbref::rmse_rgb(r.in, truth), blurred = mbref::rmse_rgb(r.out, truth);
    std::printf("moving square: RMSE sharp %.4f, blurred %.4f (ratio %.3f)\n", sharp, blurred,
                blurred / sharp);
    EXPECT_GT(sharp, 0.1) << "the scene must blur visibly for the comparison to mean anything";
    EXPECT_LT(blurred, 0.8 * sharp) << "sharp " << sharp << ", blurred " << blurred;
}

// The blur reaches as far as the shutter sweeps the square, and no further. Every pixel
// whose truth is pure background and which lies more than 1.5 px from the swept area (the
// pixel grid rounds the square's edges) keeps its input exactly: a still background stays
// sharp. Every background pixel the square covers for more than a tenth of the shutter
// takes some of its colour. Tiles of 8 px (max_radius_px 8, above the 6.3 px half blur)
// put the sweep across tile borders both ways (the square's top edge is one), so a blur
// that does not reach into neighbouring tiles fails here.
TEST_F(MotionBlur, TheBlurReachesTheSweepAndTheStillBackgroundStaysSharp) {
    const mbref::MovingSquare sq;
    const Result r = run(mbref::frame(sq), R"({"max_radius_px": 8})");
    const double half = 0.25; // a 180-degree shutter: tau in [-1/4, 1/4]
    size_t kept = 0, swept = 0;
    for (uint32_t y = 0; y < sq.height; ++y)
        for (uint32_t x = 0; x < sq.width; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            bool near = false;
            for (double dy = -1.5; dy <= 1.5 && !near; dy += 0.5)
                for (double dx = -1.5; dx <= 1.5 && !near; dx += 0.5)
                    near = sq.covered_time(px + dx, py + dy, -half, half) > 0;
            if (!near) {
                ASSERT_TRUE(same_rgb(r.out, r.in, x, y))
                    << "background changed at " << x << "," << y;
                ++kept;
            }
            const double f = sq.covered_time(px, py, -half, half) / (2 * half);
            if (!sq.covers(px, py, 0.0) && f > 0.1) {
                ++swept;
                double gain = 0;
                for (int k = 0; k < 3; ++k)
                    gain += r.out.at(x, y)[k] - r.in.at(x, y)[k];
                ASSERT_GT(gain, 0.05)
                    << "no trail at " << x << "," << y << " (covered " << f << ")";
            }
        }
    EXPECT_GT(kept, size_t(sq.width * sq.height / 2));
    EXPECT_GT(swept, 100u);
}

// A closed shutter is no blur: the output is the input, bit for bit.
TEST_F(MotionBlur, AClosedShutterIsTheIdentity) {
    const mbref::MovingSquare sq;
    const Result r = run(mbref::frame(sq), R"({"shutter": 0})");
    for (uint32_t y = 0; y < sq.height; ++y)
        for (uint32_t x = 0; x < sq.width; ++x)
            ASSERT_TRUE(same_rgb(r.out, r.in, x, y)) << x << "," << y;
}

// NaN or Inf motion has no direction: those pixels blur as if their motion were 0 (the
// same frame with 0 there gives the same output, bit for bit), and nothing non-finite
// reaches the output.
TEST_F(MotionBlur, NanAndInfMotionIsNoBlur) {
    const mbref::MovingSquare sq;
    mbref::Frame bad = mbref::frame(sq), zero = bad;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    const float patches[4][2] = {{nan, 0}, {inf, 0}, {-inf, nan}, {3, inf}};
    for (int k = 0; k < 4; ++k)
        for (uint32_t y = 4; y < 12; ++y)
            for (uint32_t x = 10 + 28 * uint32_t(k); x < 18 + 28 * uint32_t(k); ++x) {
                bad.motion.at(x, y)[0] = patches[k][0];
                bad.motion.at(x, y)[1] = patches[k][1];
                zero.motion.at(x, y)[0] = zero.motion.at(x, y)[1] = 0;
            }
    // And inside the moving square, where the gather reads them as neighbours.
    for (uint32_t y = 40; y < 46; ++y)
        for (uint32_t x = 48; x < 54; ++x) {
            bad.motion.at(x, y)[0] = nan;
            zero.motion.at(x, y)[0] = zero.motion.at(x, y)[1] = 0;
        }
    const Result a = run(bad), b = run(zero);
    for (uint32_t y = 0; y < sq.height; ++y)
        for (uint32_t x = 0; x < sq.width; ++x) {
            for (int k = 0; k < 4; ++k)
                ASSERT_TRUE(std::isfinite(a.out.at(x, y)[k])) << x << "," << y;
            ASSERT_TRUE(same_rgb(a.out, b.out, x, y)) << x << "," << y;
        }
}

// Motion longer than max_radius_px keeps its direction and is cut to it: a square moving
// 1e30 px a frame (and one moving 400 px) blurs like one whose half blur is exactly the
// maximum radius (8 px here: motion 32 px at shutter 0.5). Equal up to the rounding of the
// cut vector (fp32) carried through an fp16 store: 2 ulps of the brightest value.
TEST_F(MotionBlur, MotionLongerThanTheMaxRadiusIsCutToIt) {
    mbref::MovingSquare sq;
    const std::string params = R"({"max_radius_px": 8})";
    const double dir[2] = {0.8, 0.6};
    auto with_speed = [&](double speed) {
        sq.vx = dir[0] * speed;
        sq.vy = dir[1] * speed;
        return run(mbref::frame(sq), params).out;
    };
    const Image at_limit = with_speed(32), far = with_speed(400), huge = with_speed(1e30);
    const Image slower = with_speed(24);
    const double tol = 2 * test::half_ulp(6.0);
    size_t differs = 0;
    for (uint32_t y = 0; y < sq.height; ++y)
        for (uint32_t x = 0; x < sq.width; ++x) {
            ASSERT_TRUE(same_rgb(far, at_limit, x, y, tol)) << x << "," << y;
            ASSERT_TRUE(same_rgb(huge, at_limit, x, y, tol)) << x << "," << y;
            differs += !same_rgb(slower, at_limit, x, y, tol);
        }
    EXPECT_GT(differs, 50u) << "a blur below the limit must differ from one at it";
}

// Tiny and odd sizes: a frame smaller than one tile, and one pixel.
TEST_F(MotionBlur, TinyAndOddSizesRun) {
    for (auto [w, h] : {std::pair{3u, 7u}, std::pair{1u, 1u}, std::pair{37u, 5u}}) {
        mbref::MovingSquare sq;
        sq.width = w;
        sq.height = h;
        sq.cx = 0.5 * w;
        sq.cy = 0.5 * h;
        sq.side = 2;
        const Result r = run(mbref::frame(sq));
        for (float v : r.out.data)
            ASSERT_TRUE(std::isfinite(v)) << w << "x" << h;
    }
}

// A scene without motion (an image with depth, no camera to derive it): the config is
// refused, one message naming the pass and scene.motion, exit code 2.
TEST_F(MotionBlur, WithoutMotionTheConfigSaysSo) {
    config::SceneInfo info;
    info.width = 32;
    info.height = 16;
    info.slots = {"color", "depth"};
    try {
        Pipeline p(*ctx, *shaders, config::parse(graph_json(), "motion_blur.json"), info);
        FAIL() << "built without motion";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_EQ(e.exit_code(), 2) << m;
        EXPECT_NE(m.find("pass 'mb'"), std::string::npos) << m;
        EXPECT_NE(m.find("scene.motion"), std::string::npos) << m;
        EXPECT_NE(m.find("motion_blur.json"), std::string::npos) << m;
    }
}
