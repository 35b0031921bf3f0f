// The taa node (passes/taa.cpp, shaders/taa.comp) on host images, frame by frame, against
// an fp64 model of its blend: the history's feedback blend, reprojection by motion, the
// depth disocclusion test, the reset on a cut, and non-finite motion.
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "support/vulkan_test.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <vector>

using namespace ag;

namespace {

constexpr uint32_t kW = 48, kH = 40;

// The node's working space in fp64 (shaders/taa.comp): YCoCg over 1 + luma, and back.
struct Weighted {
    double y, co, cg;
};
Weighted weigh(const float* c) {
    const double r = c[0], g = c[1], b = c[2];
    const double y = 0.25 * r + 0.5 * g + 0.25 * b;
    return {y / (1 + y), (0.5 * r - 0.5 * b) / (1 + y), (-0.25 * r + 0.5 * g - 0.25 * b) / (1 + y)};
}
std::array<double, 3> unweigh(Weighted w) {
    const double s = 1 / (1 - w.y), y = w.y * s, co = w.co * s, cg = w.cg * s;
    return {y + co - cg, y + cg, y - co - cg};
}

// v on the fp16 grid (11 significant bits), so the graph's RGBA16F input holds it exactly.
float on_half_grid(float v) {
    int e = 0;
    const float m = std::frexp(v, &e);
    return std::ldexp(std::round(std::ldexp(m, 11)), e - 11);
}

// A texture of strong local contrast (a checker of two colours, varied per pixel), so the
// 3x3 box is wide and a slightly changed history stays inside it.
Image texture(float shift, float scale = 1.0f) {
    Image img(kW, kH, 4, 1.0f);
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const float u = float(x) - shift;
            const bool odd = (int(std::floor(u)) + int(y)) & 1;
            float* p = img.at(x, y);
            p[0] = scale * (odd ? 0.8f : 0.1f) + 0.002f * float(y);
            p[1] = scale * (odd ? 0.6f : 0.2f);
            p[2] = scale * (odd ? 0.3f : 0.05f) + 0.001f * std::max(u, 0.0f);
            for (int c = 0; c < 3; ++c)
                p[c] = on_half_grid(p[c]);
        }
    return img;
}

std::string taa_graph(const std::string& inputs, double feedback, double gamma) {
    return R"({"version": "1.0", "passes": [{"id": "aa", "type": "taa",
      "inputs": {"color": "scene.color")" +
           inputs + R"(}, "params": {"feedback": )" + std::to_string(feedback) +
           R"(, "clip_gamma": )" + std::to_string(gamma) + R"(, "still_clip_gamma": )" +
           std::to_string(gamma) + R"(}}],
      "outputs": {"final": "aa.color"}})";
}

config::SceneInfo host_scene(std::set<std::string> slots) {
    config::SceneInfo info;
    info.width = kW;
    info.height = kH;
    info.slots = std::move(slots);
    return info;
}

// The inputs lie on the fp16 grid (the graph's RGBA16F input holds them exactly); the output
// is RGBA16F, and lavapipe's conversion truncates: up to an ulp, 2^-10 relative, plus fp32
// through the working space (~1e-7) and fp64-vs-fp32 clip decisions: 1.1 * 2^-10.
constexpr double kTol = 1.1 / 1024;
bool near(double got, double want) {
    return std::fabs(got - want) <= kTol * std::fabs(want) + 1e-6;
}

// The node's default temporal_gamma: a still pixel's box also spans this many of the
// history's own standard deviations around the sample.
constexpr double kTemporalGamma = 2.0;

// One step of the node at zero motion in fp64 (shaders/taa.comp): the history clipped to the
// still variance box of this frame's 3x3 (edges repeat; mean +- gamma sigma, not cut to the
// 3x3's range) widened to the sample +- kTemporalGamma of the history's standard deviation,
// then blended by the feedback, and the history's variance updated (West 1979). `clipped`
// counts the pixels whose history the box moved.
std::vector<Weighted> taa_step(const std::vector<Weighted>& history,
                               std::vector<std::array<double, 3>>& variance, const Image& cur,
                               double feedback, double gamma, size_t& clipped) {
    std::vector<Weighted> out(history.size());
    clipped = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            double m1[3] = {}, m2[3] = {};
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const uint32_t qx = uint32_t(std::clamp(int(x) + dx, 0, int(kW) - 1));
                    const uint32_t qy = uint32_t(std::clamp(int(y) + dy, 0, int(kH) - 1));
                    const Weighted w = weigh(cur.at(qx, qy));
                    const double v[3] = {w.y, w.co, w.cg};
                    for (int c = 0; c < 3; ++c) {
                        m1[c] += v[c];
                        m2[c] += v[c] * v[c];
                    }
                }
            const Weighted hw = history[size_t(y) * kW + x];
            const Weighted cw = weigh(cur.at(x, y));
            const double cv[3] = {cw.y, cw.co, cw.cg};
            std::array<double, 3>& var = variance[size_t(y) * kW + x];
            double h[3] = {hw.y, hw.co, hw.cg}, centre[3], ext[3], worst = 0;
            for (int c = 0; c < 3; ++c) {
                const double mu = m1[c] / 9, sigma = std::sqrt(std::max(m2[c] / 9 - mu * mu, 0.0));
                const double spread = kTemporalGamma * std::sqrt(var[c]);
                const double blo = std::min(mu - gamma * sigma, cv[c] - spread);
                const double bhi = std::max(mu + gamma * sigma, cv[c] + spread);
                centre[c] = 0.5 * (blo + bhi);
                ext[c] = 0.5 * (bhi - blo) + 1e-7;
                worst = std::max(worst, std::fabs((h[c] - centre[c]) / ext[c]));
            }
            if (worst > 1) {
                ++clipped;
                for (int c = 0; c < 3; ++c)
                    h[c] = centre[c] + (h[c] - centre[c]) / worst;
            }
            for (int c = 0; c < 3; ++c) {
                const double d = cv[c] - h[c];
                var[c] = (1 - feedback) * (var[c] + feedback * d * d);
            }
            out[size_t(y) * kW + x] = {h[0] + feedback * (cw.y - h[0]),
                                       h[1] + feedback * (cw.co - h[1]),
                                       h[2] + feedback * (cw.cg - h[2])};
        }
    return out;
}

class Taa : public test::VulkanTest {
  protected:
    // taa reading the host's motion, and a first frame for it: the texture, standing still.
    Pipeline motion_pipeline(double gamma) {
        return Pipeline(
            *ctx, *shaders,
            config::parse(taa_graph(R"(, "motion": "scene.motion")", 0.12, gamma), "taa.json"),
            host_scene({"color", "motion"}));
    }
    static FrameInputs still_frame() {
        FrameInputs f;
        f.slots["motion"] = Image(kW, kH, 4, 0.0f);
        f.color = texture(0);
        return f;
    }
};

} // namespace

// Frame 1 is the input itself (no history yet); frames 2 to 5 match the fp64 model of
// the clip and the blend (1/2, 1/3, then the feedback 0.25), both where the box moves the
// history and where it does not; a rebuild (resize, the pipeline's cut: history_valid 0) starts
// over with the input.
TEST_F(Taa, BlendsTheClippedHistoryByTheFeedbackAndResetsOnACut) {
    const double feedback = 0.25, gamma = 1.0;
    Pipeline p(*ctx, *shaders, config::parse(taa_graph("", feedback, gamma), "taa.json"),
               host_scene({"color"}));
    const Image frames[5] = {texture(0), texture(0, 1.05f), texture(0, 0.9f), texture(0, 1.1f),
                             texture(0, 0.95f)};
    std::vector<Weighted> history;
    std::vector<std::array<double, 3>> variance(size_t(kW) * kH);
    size_t clipped_total = 0;
    for (int f = 0; f < 5; ++f) {
        p.run({.color = frames[f]});
        const Image out = p.output("final");
        if (f == 0) {
            for (uint32_t y = 0; y < kH; ++y)
                for (uint32_t x = 0; x < kW; ++x)
                    history.push_back(weigh(frames[0].at(x, y)));
        } else {
            size_t clipped = 0;
            // The history holds f frames: they average uniformly until 1 / (f + 1) < feedback.
            history = taa_step(history, variance, frames[f], std::max(feedback, 1.0 / (f + 1)),
                               gamma, clipped);
            clipped_total += clipped;
        }
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                const auto want = unweigh(history[size_t(y) * kW + x]);
                for (int c = 0; c < 3; ++c)
                    ASSERT_TRUE(near(out.at(x, y)[c], want[c]))
                        << "frame " << f << " " << x << "," << y << " ch " << c << ": "
                        << out.at(x, y)[c] << " vs " << want[c];
            }
    }
    EXPECT_GT(clipped_total, size_t(kW * kH / 4)) << "the box moved some histories";
    EXPECT_LT(clipped_total, size_t(4 * kW * kH)) << "and left others";
    ASSERT_EQ(p.resize(kW, kH), "");
    p.run({.color = frames[1]});
    const Image out = p.output("final");
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x)
            for (int c = 0; c < 3; ++c)
                ASSERT_TRUE(near(out.at(x, y)[c], frames[1].at(x, y)[c]))
                    << "after a cut: the input";
}

// The image moves 3 px right between frames and the motion says so (pixel + motion = where
// it was: -3): the reprojected history is the new frame itself (integer shift: the
// Catmull-Rom taps are 0, 1, 0, 0), so away from the left edge the output is the input.
// With the motion left out, the stale history shows.
TEST_F(Taa, ReprojectsTheHistoryByTheMotion) {
    auto run = [&](bool with_motion) {
        Pipeline p = motion_pipeline(4.0);
        FrameInputs f = still_frame();
        p.run(f);
        f.color = texture(3);
        if (with_motion)
            for (size_t i = 0; i < f.slots["motion"].pixel_count(); ++i)
                f.slots["motion"].data[i * 4] = -3.0f;
        p.run(f);
        double worst = 0;
        const Image out = p.output("final");
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 4; x < kW; ++x)
                for (int c = 0; c < 3; ++c)
                    worst =
                        std::max(worst, double(std::fabs(out.at(x, y)[c] - f.color.at(x, y)[c]) /
                                               f.color.at(x, y)[c]));
        return worst;
    };
    EXPECT_LT(run(true), kTol) << "the reprojected history is this frame";
    EXPECT_GT(run(false), 0.05) << "without motion the old image blends in";
}

// A near surface appears over part of the image (depth 5 m -> 2 m): there the previous
// frame's depth is nowhere near, so the history is rejected and the output is the input;
// elsewhere (depth unchanged) the history blends in.
TEST_F(Taa, RejectsTheHistoryWhereTheDepthSaysDisoccluded) {
    Pipeline p(*ctx, *shaders,
               config::parse(taa_graph(R"(, "depth": "scene.depth")", 0.25, 4.0), "taa.json"),
               host_scene({"color", "depth"}));
    FrameInputs f;
    f.color = texture(0);
    f.depth = Image(kW, kH, 1, 5.0f);
    p.run(f);
    f.color = texture(0, 1.05f);
    auto inside = [](uint32_t x, uint32_t y) { return x >= 16 && x < 32 && y >= 10 && y < 30; };
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x)
            if (inside(x, y)) f.depth->at(x, y)[0] = 2.0f;
    p.run(f);
    const Image out = p.output("final");
    size_t kept = 0, outside = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            // One pixel of margin: the front-most of the 3x3 decides a border pixel's depth.
            const bool deep_inside = x >= 17 && x < 31 && y >= 11 && y < 29;
            const bool deep_outside = !(x >= 15 && x < 33 && y >= 9 && y < 31);
            const double d = std::fabs(out.at(x, y)[1] - f.color.at(x, y)[1]) / f.color.at(x, y)[1];
            if (deep_inside) {
                ASSERT_LT(d, kTol) << x << "," << y << ": disoccluded, no history";
            }
            if (deep_outside) {
                ++outside;
                kept += d > 0.01;
            }
        }
    EXPECT_EQ(kept, outside) << "the history blends in where the depth did not change";
}

// Motion that is not a number, or infinite, means no previous position: the pixel takes
// this frame, nothing non-finite reaches the output or the history (the next frames stay
// finite), and the colour's NaN and Inf (sanitised by the graph's first pass) neither.
TEST_F(Taa, NonFiniteMotionOrColourDoesNotPoisonTheHistory) {
    Pipeline p = motion_pipeline(1.0);
    FrameInputs f = still_frame();
    p.run(f);
    Image& m = f.slots["motion"];
    const float bad[4] = {NAN, INFINITY, -INFINITY, 3e38f};
    for (int i = 0; i < 4; ++i)
        m.at(uint32_t(5 + 9 * i), 7)[i % 2] = bad[i];
    f.color.at(20, 20)[0] = NAN;
    f.color.at(21, 20)[1] = INFINITY;
    for (int frame = 0; frame < 3; ++frame) {
        p.run(f);
        const Image out = p.output("final");
        for (float v : out.data)
            ASSERT_TRUE(std::isfinite(v)) << "frame " << frame;
        if (frame == 0)
            for (int i = 0; i < 4; ++i) {
                const uint32_t x = uint32_t(5 + 9 * i);
                for (int c = 0; c < 3; ++c)
                    EXPECT_TRUE(near(out.at(x, 7)[c], f.color.at(x, 7)[c]))
                        << "bad motion " << bad[i] << ": no history at " << x;
            }
        m = Image(kW, kH, 4, 0.0f); // later frames: clean motion over the same history
    }
}
