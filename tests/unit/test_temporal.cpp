// State across frames: history resources (graph::Graph::add_history) through the executor,
// the trail node's feedback against its fp64 recurrence, and exposure adaptation against
// the CPU adaptation step, over several frames with irregular frame times. Every frame runs
// under validation and synchronisation validation, which sees the end-of-frame copy and the
// next frame's reads.
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/io/half.h"
#include "engine/pipeline.h"
#include "passes/exposure.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <gtest/gtest.h>
#include <random>

namespace ag {
namespace {

class Temporal : public test::VulkanTest {
  protected:
    Pipeline make(const std::string& pass_json, uint32_t w, uint32_t h) {
        config::SceneInfo info;
        info.width = w;
        info.height = h;
        return Pipeline(*ctx, *shaders,
                        config::parse(R"({"version": "1.0", "passes": [)" + pass_json +
                                          R"(], "outputs": {"final": "fx.color"}})",
                                      "temporal-test"),
                        info);
    }
};

Image random_image(uint32_t w, uint32_t h, unsigned seed, float scale) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, scale);
    Image img(w, h, 4, 1.0f);
    for (size_t i = 0; i < img.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c)
            img.data[i * 4 + c] = u(rng);
    return img;
}

// fp16 of a value (the sanitiser stores the input as RGBA16F before the node reads it).
double as_fp16(double v) {
    return double(half_to_float(float_to_half(float(v))));
}

} // namespace

// x_0 = t_0; x_k = x_{k-1} + a_k (t_k - x_{k-1}), a_k = 1 - (1 - alpha)^(60 dt_k), in fp64.
// The history is fp32 (a few ulps of error after five frames). Two fp16 stores of 2^-10
// relative each (lavapipe rounds toward zero; the reference rounds the input to nearest):
// the sanitised input and the output; plus 1e-6 absolute for the fp32 sums.
TEST_F(Temporal, TrailFollowsItsRecurrenceOverIrregularFrames) {
    // Odd: the history covers every pixel, and the kernel's 4x1 blocks of the last column
    // hold one pixel inside the image (37 = 9 * 4 + 1).
    const uint32_t w = 37, h = 21;
    const double alpha = 0.3;
    Pipeline p = make(R"({"id": "fx", "type": "trail", "inputs": {"color": "scene.color"},
                          "params": {"alpha": 0.3}})",
                      w, h);
    const double dts[] = {1 / 60.0, 1 / 30.0, 1 / 144.0, 0.0, 0.25};
    std::vector<double> x;
    for (int k = 0; k < 5; ++k) {
        SCOPED_TRACE("frame " + std::to_string(k));
        FrameInputs in;
        in.color = random_image(w, h, unsigned(k + 1), 10.0f);
        in.dt_s = float(dts[k]);
        p.run(in);
        const Image out = p.output("final");
        const double a = k == 0 ? 1.0 : 1.0 - std::pow(1.0 - alpha, 60.0 * dts[k]);
        if (x.empty()) x.assign(in.color.data.size(), 0.0);
        double worst = 0;
        for (size_t i = 0; i < x.size(); ++i) {
            if (i % 4 == 3) continue;
            const double t = as_fp16(in.color.data[i]);
            x[i] = k == 0 ? t : x[i] + a * (t - x[i]);
            const double err = std::abs(out.data[i] - x[i]);
            worst = std::max(worst, err / (2 * x[i] / 1024 + 1e-6));
        }
        EXPECT_LE(worst, 1.0);
    }
}

// Two frames of dt/2 land where one frame of dt does, for a target that stays put.
TEST_F(Temporal, TrailIsFrameRateIndependent) {
    const uint32_t w = 8, h = 8;
    const std::string pass = R"({"id": "fx", "type": "trail", "inputs": {"color": "scene.color"},
                                 "params": {"alpha": 0.1}})";
    Image black(w, h, 4, 0.0f), white(w, h, 4, 4.0f);
    Pipeline once = make(pass, w, h), twice = make(pass, w, h);
    once.run({black, {}, {}, 0.1f});
    once.run({white, {}, {}, 0.1f});
    twice.run({black, {}, {}, 0.1f});
    twice.run({white, {}, {}, 0.05f});
    twice.run({white, {}, {}, 0.05f});
    const double want = 4.0 * (1.0 - std::pow(0.9, 6.0)); // 60 * 0.1 = 6 steps of 1/60 s
    EXPECT_NEAR(once.output("final").at(3, 3)[0], want, want / 1024);
    EXPECT_NEAR(twice.output("final").at(3, 3)[0], want, want / 1024);
}

// A reload starts the history afresh: the first frame after it is its own input.
TEST_F(Temporal, ReloadStartsANewHistory) {
    const uint32_t w = 4, h = 4;
    const std::string pass = R"({"id": "fx", "type": "trail", "inputs": {"color": "scene.color"},
                                 "params": {"alpha": 0.1}})";
    Pipeline p = make(pass, w, h);
    p.run({Image(w, h, 4, 2.0f), {}, {}, 1 / 60.0f});
    p.run({Image(w, h, 4, 0.0f), {}, {}, 1 / 60.0f});
    EXPECT_NEAR(p.output("final").at(0, 0)[0], 1.8f, 2e-3f);
    const std::string path = testing::TempDir() + "/afterglow-trail-reload.json";
    {
        std::ofstream f(path);
        f << R"({"version": "1.0", "passes": [)" << pass
          << R"(], "outputs": {"final": "fx.color"}})";
    }
    ASSERT_EQ(p.reload(path), "");
    p.run({Image(w, h, 4, 0.5f), {}, {}, 1 / 60.0f});
    EXPECT_EQ(p.output("final").at(0, 0)[0], 0.5f);
    std::remove(path.c_str());
}

// auto_average on flat frames: the metered EV100 of luminance L is log2(delta + L) + 3; the
// node starts converged, then adapts by the CPU step (speed_up 2, speed_down 1 halvings
// per second). The output is L * 0.18 / 2^(EV - 3): compared in relative terms, 2e-3 (the
// fp16 output, one store, plus the fp32 exp2/log2 of the metering).
TEST_F(Temporal, ExposureAdaptsProgressivelyAndFrameRateIndependently) {
    const uint32_t w = 16, h = 9;
    Pipeline p = make(R"({"id": "fx", "type": "exposure", "inputs": {"color": "scene.color"},
                          "params": {"mode": "auto_average"}})",
                      w, h);
    auto target = [](double lum) { return std::log2(1e-4 + lum) + 3.0; };
    struct Frame {
        double lum, dt;
    };
    const Frame frames[] = {{0.0625, 0.1}, {0.75, 0.1}, {0.75, 0.3}, {0.75, 0.0}, {0.0625, 0.2}};
    double ev = 0;
    for (size_t k = 0; k < std::size(frames); ++k) {
        SCOPED_TRACE("frame " + std::to_string(k));
        const Frame& f = frames[k];
        p.run({Image(w, h, 4, float(f.lum)), {}, {}, float(f.dt)});
        ev = k == 0 ? target(f.lum) : nodes::exposure_adapt_ev(ev, target(f.lum), f.dt, 2.0, 1.0);
        const double scale = 0.18 / std::exp2(ev - 3.0);
        const double got = p.output("final").at(5, 4)[1] / f.lum;
        EXPECT_NEAR(got / scale, 1.0, 2e-3) << "ev " << ev;
    }
    // The adaptation moved: frame 1 is neither frame 0's exposure nor converged.
    EXPECT_GT(std::abs(ev - target(0.0625)), 0.1);
}

TEST_F(Temporal, FixedAdaptationFollowsEachFrameAtOnce) {
    const uint32_t w = 8, h = 8;
    Pipeline p = make(R"({"id": "fx", "type": "exposure", "inputs": {"color": "scene.color"},
                          "params": {"mode": "auto_average", "adaptation": "fixed"}})",
                      w, h);
    p.run({Image(w, h, 4, 0.0625f), {}, {}, 0.1f});
    p.run({Image(w, h, 4, 0.75f), {}, {}, 0.1f});
    const double scale = 0.18 / std::exp2(std::log2(1e-4 + 0.75));
    EXPECT_NEAR(p.output("final").at(1, 1)[0] / 0.75 / scale, 1.0, 2e-3);
    // No history pair in the graph at all.
    for (const graph::Resource& r : p.plan().graph.resources())
        EXPECT_FALSE(r.history) << r.name;
}

TEST(History, PairsAreCheckedWhenDeclared) {
    graph::Graph g;
    graph::ImageDesc d;
    d.size = graph::SizeSpec::absolute(4, 4);
    const graph::ResourceId a = g.import_image("a", d), b = g.create_image("b", d);
    const graph::ResourceId c = g.create_image("c", d);
    EXPECT_THROW(g.add_history(b, c), Error); // prev must be imported
    EXPECT_THROW(g.add_history(a, a), Error); // next must not be
    graph::ImageDesc f = d;
    f.format = graph::Format::RGBA32F;
    EXPECT_THROW(g.add_history(a, g.create_image("f", f)), Error);
    EXPECT_THROW(g.add_history(a, g.create_buffer("buf", 16)), Error);
    g.add_history(a, b);
    EXPECT_TRUE(g.resource(a).history && g.resource(b).history);
    EXPECT_TRUE(g.resource(a).exported && g.resource(b).exported); // kept, never aliased
}

} // namespace ag
