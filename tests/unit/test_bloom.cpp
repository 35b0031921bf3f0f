// Bloom and glow on lavapipe against the fp64 references in support/bloom_reference.h: the
// exact convolution of the thresholded image with the target PSF (Gaussian), the pyramid's
// operator computed independently in fp64, energy, shape, borders, odd sizes, 1x1,
// non-finite input and black frames.
//
// Error model behind every tolerance: images between passes are RGBA16F. Each store rounds
// with relative error <= 2^-10 (kStore, one ulp): lavapipe's fp16 stores round toward zero
// (measured: every error here is negative, up to 1.4 ulp after two stores, beyond the
// 2 x 2^-11 that rounding to nearest would allow). All weights are positive, so a chain of
// m stores has relative error <= m * 2^-10 of the value (first order). fp32 sums add ~1e-6
// relative, which kFloor covers.
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/pipeline.h"
#include "engine/scene/test_frame.h"
#include "engine/nodes/node.h"
#include "support/bloom_psf.h"
#include "support/bloom_reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <limits>
#include <string>
#include <vector>

using namespace ag;
namespace rb = ag::ref::bloom;
using nlohmann::json;

namespace {

constexpr double kStore = 1.0 / 1024; // 2^-10: one fp16 store, round toward zero
constexpr double kFloor = 1e-6;       // absolute: fp32 sums, fp16 subnormal spacing (6e-8)

struct Case {
    int w, h, x, y;
};

std::string name(const Case& c) {
    char s[64];
    std::snprintf(s, sizeof s, "%dx%d @(%d,%d)", c.w, c.h, c.x, c.y);
    return s;
}

Image constant_image(int w, int h, float v) {
    Image img(uint32_t(w), uint32_t(h), 4, v);
    for (size_t i = 3; i < img.data.size(); i += 4)
        img.data[i] = 1.0f;
    return img;
}

Image impulse(const Case& c, float value, float background = 0.0f) {
    Image img = constant_image(c.w, c.h, background);
    for (int ch = 0; ch < 3; ++ch)
        img.at(uint32_t(c.x), uint32_t(c.y))[ch] = value;
    return img;
}

rb::Plane channel(const Image& img, int ch) {
    rb::Plane p(int(img.width), int(img.height));
    for (int y = 0; y < p.h; ++y)
        for (int x = 0; x < p.w; ++x)
            p.at(x, y) = img.at(uint32_t(x), uint32_t(y))[ch];
    return p;
}

// Sum over the frame of (out - in) in channel ch: the light the node added.
double added_energy(const Image& out, const Image& in, int ch) {
    return channel(out, ch).sum() - channel(in, ch).sum();
}

struct Errors {
    double max_abs = 0, worst_ratio = 0; // worst_ratio: max |err| / tolerance
    double rmse = 0;
};

// Compares channel ch of `out` with `ref` pixel by pixel, tolerance(ref value) per pixel.
template <class Tol> Errors compare(const Image& out, const rb::Plane& ref, int ch, Tol tol) {
    Errors e;
    double sq = 0;
    for (int y = 0; y < ref.h; ++y)
        for (int x = 0; x < ref.w; ++x) {
            const double r = ref.at(x, y);
            const double d = std::fabs(out.at(uint32_t(x), uint32_t(y))[ch] - r);
            e.max_abs = std::max(e.max_abs, d);
            e.worst_ratio = std::max(e.worst_ratio, d / tol(x, y, r));
            sq += d * d;
        }
    e.rmse = std::sqrt(sq / double(ref.v.size()));
    return e;
}

} // namespace

class Bloom : public test::VulkanTest {
  protected:
    // Builds node `type` directly on an imported image (no graph sanitiser in front of it),
    // runs it once and reads its output back.
    Image run(const std::string& type, const json& params, const Image& input,
              graph::Format format = graph::Format::RGBA32F) {
        const nodes::NodeType* t = nodes::builtin_nodes().find(type);
        EXPECT_NE(t, nullptr);
        json full = json::object();
        for (const nodes::ParamSpec& p : t->params)
            if (!p.default_value.is_null()) full[p.name] = p.default_value;
        for (auto& [k, v] : params.items())
            full[k] = v;
        graph::Graph g;
        graph::ImageDesc d;
        d.format = format;
        d.size = graph::SizeSpec::absolute(input.width, input.height);
        const graph::ResourceId in = g.import_image("in", d);
        nodes::BuildContext bc{g, "n", {{"color", in}}, nodes::Params(full), "", {}};
        bc.type = t;
        t->build(bc);
        const graph::ResourceId out = bc.outputs.at("color");
        g.mark_output(out);
        graph::Executor ex(*ctx, *shaders, graph::compile(g));
        ex.upload("in", input);
        ex.run();
        return ex.download(g.resource(out).name);
    }
};

// ---- gaussian: the lecture's method ---------------------------------------------------------

// A unit impulse of height A: output = input + intensity * (A - threshold) * G(sigma), with G
// the sampled Gaussian truncated at 4 sigma (the node's kernel), mirrored at the borders.
// Tolerance per pixel: 2 x 2^-10 of the reference (the horizontal pass's fp16 store, then
// the output's, whose value includes the input) plus kFloor. The untruncated Gaussian differs by
// at most the kernel's weight beyond 4 sigma: exp(-8) = 3.4e-4 of the peak.
TEST_F(Bloom, GaussianImpulseIsTheExactConvolution) {
    const double sigma = 3.0, intensity = 0.5, threshold = 1.0, a = 101.0;
    const int radius = int(std::ceil(4 * sigma));
    const Case cases[] = {{64, 64, 32, 32}, {63, 37, 30, 18}, {63, 37, 0, 0},   {63, 37, 62, 36},
                          {63, 37, 0, 20},  {64, 64, 63, 10}, {256, 64, 3, 60}, {1, 1, 0, 0}};
    for (const Case& c : cases) {
        SCOPED_TRACE(name(c));
        const Image in = impulse(c, float(a));
        const Image out = run("bloom",
                              {{"method", "gaussian"},
                               {"radius_px", sigma},
                               {"intensity", intensity},
                               {"threshold", threshold}},
                              in);
        const double light = intensity * (a - threshold);
        const rb::Plane psf = rb::gaussian_psf(c.w, c.h, c.x, c.y, sigma, radius);
        rb::Plane ref = psf;
        for (double& v : ref.v)
            v *= light;
        ref.at(c.x, c.y) += a;
        for (int ch = 0; ch < 3; ++ch) {
            const Errors e =
                compare(out, ref, ch, [&](int, int, double r) { return 2 * kStore * r + kFloor; });
            EXPECT_LE(e.worst_ratio, 1.0) << "max abs error " << e.max_abs;
            // Energy: two stores, and the rounding of the impulse pixel (of a + peak).
            const double energy = added_energy(out, in, ch) / light;
            EXPECT_NEAR(energy, 1.0, 2 * kStore + kStore * (a + light) / light);
            if (ch == 0) {
                const rb::Plane exact = rb::gaussian_psf(c.w, c.h, c.x, c.y, sigma, -1);
                double sq = 0, worst = 0;
                for (int y = 0; y < c.h; ++y)
                    for (int x = 0; x < c.w; ++x) {
                        const double bloom =
                            out.at(uint32_t(x), uint32_t(y))[0] - (x == c.x && y == c.y ? a : 0.0);
                        const double d = bloom / light - exact.at(x, y);
                        sq += d * d;
                        if (x != c.x || y != c.y) worst = std::max(worst, std::fabs(d));
                    }
                const double peak = exact.max();
                const double rmse = std::sqrt(sq / double(exact.v.size())) / peak;
                std::printf("[bloom gaussian] %s: max err/ref %.2e of tolerance, energy-1 %.2e, "
                            "vs untruncated G: RMSE %.2e, max %.2e of peak\n",
                            name(c).c_str(), e.worst_ratio, energy - 1, rmse, worst / peak);
                EXPECT_LE(worst / peak, 3.4e-4 + 4 * kStore);
                EXPECT_LE(rmse, 1e-3);
            }
        }
    }
}

// naive_2d: the same truncated Gaussian as one 2D gather. Against the same exact
// convolution; one fp16 store (the output) instead of two, so 1 x 2^-10 of the reference.
// A radius beyond what the gather allows is a clear config error.
TEST_F(Bloom, Naive2dImpulseIsTheExactConvolution) {
    const double sigma = 2.5, intensity = 0.5, threshold = 1.0, a = 101.0;
    const int radius = int(std::ceil(4 * sigma));
    const Case cases[] = {{48, 40, 24, 20}, {33, 17, 0, 16}, {1, 1, 0, 0}};
    for (const Case& c : cases) {
        SCOPED_TRACE(name(c));
        const Image in = impulse(c, float(a));
        const Image out = run("bloom",
                              {{"method", "naive_2d"},
                               {"radius_px", sigma},
                               {"intensity", intensity},
                               {"threshold", threshold}},
                              in);
        const double light = intensity * (a - threshold);
        rb::Plane ref = rb::gaussian_psf(c.w, c.h, c.x, c.y, sigma, radius);
        for (double& v : ref.v)
            v *= light;
        ref.at(c.x, c.y) += a;
        for (int ch = 0; ch < 3; ++ch) {
            const Errors e =
                compare(out, ref, ch, [&](int, int, double r) { return kStore * r + kFloor; });
            EXPECT_LE(e.worst_ratio, 1.0) << "max abs error " << e.max_abs;
        }
    }
    EXPECT_THROW(
        run("bloom", {{"method", "naive_2d"}, {"radius_px", 17}}, impulse({8, 8, 4, 4}, 2)), Error);
}

// Soft knee (quadratic between t-k and t+k) and the hue-keeping brightness mode.
TEST_F(Bloom, GaussianThresholdKneeAndBrightnessMode) {
    const double sigma = 2.0, t = 1.0;
    const Case c{64, 64, 20, 30};
    const int radius = int(std::ceil(4 * sigma));
    const rb::Plane psf = rb::gaussian_psf(c.w, c.h, c.x, c.y, sigma, radius);
    auto check = [&](const Image& in, const Image& out, const double light[3]) {
        for (int ch = 0; ch < 3; ++ch) {
            rb::Plane ref = psf;
            for (double& v : ref.v)
                v *= light[ch];
            ref.at(c.x, c.y) += in.at(uint32_t(c.x), uint32_t(c.y))[ch];
            const Errors e =
                compare(out, ref, ch, [&](int, int, double r) { return 2 * kStore * r + kFloor; });
            EXPECT_LE(e.worst_ratio, 1.0) << "channel " << ch << ": max abs error " << e.max_abs;
        }
    };
    {
        SCOPED_TRACE("knee");
        const double a = 1.3, k = 0.5;
        const Image in = impulse(c, float(a));
        const Image out =
            run("bloom",
                {{"method", "gaussian"}, {"radius_px", sigma}, {"threshold", t}, {"knee", k}}, in);
        const double l = rb::soft_threshold(a, t, k); // (a - t + k)^2 / 4k = 0.32
        ASSERT_NEAR(l, 0.32, 1e-12);
        const double light[3] = {l, l, l};
        check(in, out, light);
    }
    const float rgb[3] = {3.0f, 2.0f, 1.5f};
    Image in = impulse(c, 0.0f);
    for (int ch = 0; ch < 3; ++ch)
        in.at(uint32_t(c.x), uint32_t(c.y))[ch] = rgb[ch];
    {
        SCOPED_TRACE("channel");
        const Image out =
            run("bloom", {{"method", "gaussian"}, {"radius_px", sigma}, {"threshold", t}}, in);
        const double light[3] = {2.0, 1.0, 0.5};
        check(in, out, light);
    }
    {
        SCOPED_TRACE("brightness");
        const Image out = run("bloom",
                              {{"method", "gaussian"},
                               {"radius_px", sigma},
                               {"threshold", t},
                               {"threshold_mode", "brightness"}},
                              in);
        const double s = (3.0 - t) / 3.0; // the brightest channel's threshold, as a scale
        const double light[3] = {3.0 * s, 2.0 * s, 1.5 * s};
        check(in, out, light);
    }
}

// Paired bilinear taps: the pair's offset goes through the sampler's sub-texel precision
// (lavapipe: 8 bits), which misplaces up to 1/512 of a pair's weight by one texel: bounded
// by 2^-9 of the peak light on top of the fp16 tolerance.
TEST_F(Bloom, GaussianLinearKernelIsNearExact) {
    const double sigma = 3.0, a = 11.0;
    const int radius = int(std::ceil(4 * sigma));
    for (const Case& c : {Case{64, 64, 32, 32}, Case{63, 37, 0, 36}, Case{63, 37, 40, 5}}) {
        SCOPED_TRACE(name(c));
        const Image in = impulse(c, float(a));
        const Image out =
            run("bloom", {{"method", "gaussian"}, {"radius_px", sigma}, {"kernel", "linear"}}, in);
        rb::Plane ref = rb::gaussian_psf(c.w, c.h, c.x, c.y, sigma, radius);
        const double peak = (a - 1) * ref.max();
        for (double& v : ref.v)
            v *= a - 1;
        ref.at(c.x, c.y) += a;
        const Errors e = compare(
            out, ref, 1, [&](int, int, double r) { return 2 * kStore * r + peak / 512 + kFloor; });
        double worst = 0; // away from the impulse pixel, as a fraction of the peak light
        for (int y = 0; y < c.h; ++y)
            for (int x = 0; x < c.w; ++x)
                if (x != c.x || y != c.y)
                    worst = std::max(worst,
                                     std::fabs(out.at(uint32_t(x), uint32_t(y))[1] - ref.at(x, y)));
        std::printf("[bloom gaussian linear] %s: %.2f of tolerance, max error %.2e of the peak\n",
                    name(c).c_str(), e.worst_ratio, worst / peak);
        EXPECT_LE(e.worst_ratio, 1.0);
        EXPECT_NEAR(added_energy(out, in, 1) / (a - 1), 1.0, 2e-3);
    }
}

// ---- pyramid: Jimenez 2014 --------------------------------------------------------------------

// Energy of an impulse anywhere (borders, corners, odd sizes, 1x1) and the PSF against the
// operator in fp64. Tolerance per pixel: a store per level down and up and the output's,
// (2L-1) * 2^-10 of the light plus 2^-10 of the output, plus kFloor.
TEST_F(Bloom, PyramidImpulseKeepsEnergyAndMatchesTheReference) {
    const double a = 101.0, t = 1.0, intensity = 1.0;
    const Case cases[] = {{64, 64, 32, 32}, {63, 37, 30, 18},    {63, 37, 0, 0},
                          {63, 37, 62, 36}, {63, 37, 62, 0},     {64, 64, 0, 31},
                          {1, 1, 0, 0},     {256, 144, 128, 72}, {255, 143, 254, 1}};
    for (const Case& c : cases) {
        SCOPED_TRACE(name(c));
        const int levels = std::min(6, std::max(rb::halvings(c.w), rb::halvings(c.h)));
        const Image in = impulse(c, float(a));
        const Image out = run("bloom",
                              {{"method", "pyramid"},
                               {"karis", false},
                               {"levels", 6},
                               {"threshold", t},
                               {"intensity", intensity}},
                              in);
        const double light = intensity * (a - t);
        rb::Plane unit(c.w, c.h);
        unit.at(c.x, c.y) = 1.0;
        rb::Plane psf =
            levels == 0
                ? unit
                : rb::pyramid_light(unit, std::vector<double>(size_t(levels), 1.0 / levels), false);
        rb::Plane ref = psf;
        for (double& v : ref.v)
            v *= light;
        ref.at(c.x, c.y) += a;
        const double stores = std::max(1.0, 2.0 * levels - 1.0);
        Errors e{};
        for (int ch = 0; ch < 3; ++ch) {
            const Errors ec = compare(out, ref, ch, [&](int x, int y, double r) {
                const double l = r - (x == c.x && y == c.y ? a : 0.0);
                return stores * kStore * l + kStore * r + kFloor;
            });
            if (ch == 0) e = ec;
            EXPECT_LE(ec.worst_ratio, 1.0) << "channel " << ch << ": max abs " << ec.max_abs;
            const double energy = added_energy(out, in, ch) / light;
            EXPECT_NEAR(energy, 1.0, stores * kStore + kStore * (a + light) / light);
        }
        const double energy = added_energy(out, in, 0) / light;
        // The target: the mixture of Gaussians with the levels' variances (approximate by
        // nature: the pyramid is shift-variant and its levels are only nearly Gaussian).
        double rmse = 0, worst = 0, peak = 0;
        if (levels > 0) {
            const rb::Plane target = rb::pyramid_target_psf(
                c.w, c.h, c.x, c.y, std::vector<double>(size_t(levels), 1.0 / levels));
            peak = target.max();
            double sq = 0;
            for (int y = 0; y < c.h; ++y)
                for (int x = 0; x < c.w; ++x) {
                    const double bloom =
                        (out.at(uint32_t(x), uint32_t(y))[0] - (x == c.x && y == c.y ? a : 0.0)) /
                        light;
                    const double d = bloom - target.at(x, y);
                    sq += d * d;
                    worst = std::max(worst, std::fabs(d));
                }
            rmse = std::sqrt(sq / double(target.v.size())) / peak;
            EXPECT_LE(rmse, 0.02);
            EXPECT_LE(worst / peak, 0.2);
        }
        std::printf("[bloom pyramid] %s L=%d: vs fp64 pyramid max abs %.2e (%.2f of tolerance), "
                    "energy-1 %.2e; vs Gaussian-mixture target RMSE %.2e, max %.2e of peak\n",
                    name(c).c_str(), levels, e.max_abs, e.worst_ratio, energy - 1, rmse,
                    peak > 0 ? worst / peak : 0.0);
    }
}

// The blocked passes (4x4 texels per downsample invocation, 2x2 per upsample, level 1 stored
// with the composite's tent blur so that the composite is a bilinear step; levels = 1 keeps
// the composite's full tent) against the fp64 operator, on frames where the blocks' edges
// matter: odd sizes (blocks partly outside), a squeeze (90 px onto a 64-texel domain: each
// domain texel spans 1.4 frame pixels, the widest footprint), a stretch, and every depth
// from 1 to 7 levels. Bright pixels scattered over the frame (borders and corners included)
// light every part of each block at once. Tolerance as in
// PyramidImpulseKeepsEnergyAndMatchesTheReference: (2L - 1) stores of 2^-10 of the light plus
// one of the output, plus kFloor.
TEST_F(Bloom, PyramidBlocksMatchTheOperatorAtEveryDepthAndStretch) {
    const double t = 1.0;
    for (const auto& [w, h] : {std::pair{90, 45}, std::pair{37, 63}, std::pair{100, 50}})
        for (int levels : {1, 2, 3, 7}) {
            SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + " levels " +
                         std::to_string(levels));
            Image in = constant_image(w, h, 0.5f); // below the threshold: no light
            const int pts[][2] = {
                {0, 0},         {w - 1, h - 1},         {w - 1, 0}, {0, h / 2}, {w / 2, h / 3},
                {w / 3, h - 2}, {w / 2 + 1, h / 3 + 1}, {7, 5}};
            rb::Plane thr(w, h);
            int n = 0;
            for (const auto& q : pts) {
                const float a = float(20 + 13 * n++);
                for (int ch = 0; ch < 3; ++ch)
                    in.at(uint32_t(q[0]), uint32_t(q[1]))[ch] = a;
                thr.at(q[0], q[1]) = a - t;
            }
            const Image out = run("bloom",
                                  {{"method", "pyramid"},
                                   {"karis", false},
                                   {"levels", levels},
                                   {"threshold", t},
                                   {"intensity", 1.0}},
                                  in);
            const int used = std::min(levels, std::max(rb::halvings(w), rb::halvings(h)));
            const rb::Plane light =
                rb::pyramid_light(thr, std::vector<double>(size_t(used), 1.0 / used), false);
            const double stores = std::max(1.0, 2.0 * used - 1.0);
            for (int ch = 0; ch < 3; ++ch) {
                rb::Plane ref = light;
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x)
                        ref.at(x, y) += in.at(uint32_t(x), uint32_t(y))[ch];
                const Errors e = compare(out, ref, ch, [&](int x, int y, double r) {
                    return stores * kStore * light.at(x, y) + kStore * r + kFloor;
                });
                EXPECT_LE(e.worst_ratio, 1.0) << "channel " << ch << ": max abs " << e.max_abs;
                if (ch == 0)
                    std::printf("[bloom blocks] %dx%d L=%d: max abs %.2e (%.2f of tolerance)\n", w,
                                h, used, e.max_abs, e.worst_ratio);
            }
        }
}

// The pyramid against its definition (issue 15): the fp64 PSF that Jimenez's 13-tap
// downsample and 3x3 tent upsample produce, derived from the filters' tap weights by the
// noble identities (support/bloom_psf.h), not by running a pyramid. A 512x512 frame (no
// stretch), the impulse at its centre, 5 levels: the PSF stays 186 px from every border.
// Two variants: the bloom (the mean of all five levels) and glow with level 5 alone (the
// deepest: four deeper-level downsamples). The gate is the PSF's second moment
// <(x^2 + y^2) / 2> against the fp64 PSF's (which must equal the closed form 1.5 (4^k - 1)
// per level): it averages the per-pixel fp16 rounding away. What it must see: changing the
// deeper levels' five-box weights from 1/2, 1/8 to 0.52, 0.12 (energy kept) moves the fp64
// moment by -0.60 % (bloom and level 5 alike); that change was made in
// shaders/bloom_down.comp once and this test failed (measured -0.78 % / -0.62 %), the only
// bloom test to fail. Error budget:
// lavapipe's fp16 stores round toward zero, up to 2^-10 each, and a deeper level passes
// more stores (2k - 1), so the mean over levels leans to the shallow ones: measured
// -0.18 % (bloom), -0.01 % (level 5 alone). Tolerance 0.3 %: over the measured, under half
// the change. The per-pixel relative L2 distance is printed too (measured 2.5e-3 / 1.4e-2:
// the per-pixel fp16 noise of a PSF spread over 10^4 pixels, so no per-pixel gate here; the
// per-pixel operator is PyramidImpulseKeepsEnergyAndMatchesTheReference's).
constexpr double kMomentTol = 3e-3;

TEST_F(Bloom, PyramidIsThePsfOfItsDefinedFilters) {
    namespace bp = ref::bloom_psf;
    const int w = 512, levels = 5, p = 256;
    ASSERT_LE(bp::reach(levels), p - 1);
    const double a = 101.0;
    const Image in = impulse({w, w, p, p}, float(a));
    const bp::DownTaps taps, changed{0.12, 0.13, 0.06, 0.03}; // 5 boxes at 0.52 / 0.12
    struct Variant {
        const char* what;
        json params;
        std::vector<double> weights; // per level
    };
    const Variant variants[] = {
        {"bloom, 5 levels",
         {{"method", "pyramid"}, {"karis", false}, {"levels", levels}, {"threshold", 1.0}},
         std::vector<double>(levels, 1.0 / levels)},
        {"glow, level 5 alone",
         {{"karis", false}, {"level3", 0}, {"level5", 1.0}, {"threshold", 1.0}},
         {0, 0, 0, 0, 1.0}},
    };
    for (const Variant& v : variants) {
        SCOPED_TRACE(v.what);
        const Image out = run(v.params.contains("method") ? "bloom" : "glow", v.params, in);
        std::vector<double> ref(size_t(w) * w, 0.0), alt(ref.size(), 0.0);
        double variance = 0;
        for (int k = 1; k <= levels; ++k) {
            if (v.weights[size_t(k - 1)] == 0) continue;
            const std::vector<double> l = bp::level_psf(taps, taps, k, w, w, p, p);
            const std::vector<double> m = bp::level_psf(taps, changed, k, w, w, p, p);
            for (size_t i = 0; i < ref.size(); ++i) {
                ref[i] += v.weights[size_t(k - 1)] * l[i];
                alt[i] += v.weights[size_t(k - 1)] * m[i];
            }
            variance += v.weights[size_t(k - 1)] * 1.5 * (std::pow(4.0, k) - 1.0);
        }
        double energy = 0;
        for (int y = 0; y < w; ++y)
            for (int x = 0; x < w; ++x)
                energy += out.at(uint32_t(x), uint32_t(y))[0] - (x == p && y == p ? a : 0.0);
        double se = 0, sr = 0, salt = 0, m2 = 0, m2_ref = 0;
        for (int y = 0; y < w; ++y)
            for (int x = 0; x < w; ++x) {
                const size_t i = size_t(y) * w + size_t(x);
                const double g =
                    (out.at(uint32_t(x), uint32_t(y))[0] - (x == p && y == p ? a : 0.0)) / energy;
                se += (g - ref[i]) * (g - ref[i]);
                salt += (alt[i] - ref[i]) * (alt[i] - ref[i]);
                sr += ref[i] * ref[i];
                const double r2 = 0.5 * ((x - p) * (x - p) + (y - p) * (y - p));
                m2 += g * r2;
                m2_ref += ref[i] * r2;
            }
        const double dist = std::sqrt(se / sr), change = std::sqrt(salt / sr);
        std::printf("[bloom pyramid] %s vs its defined PSF: relative L2 %.2e (0.52/0.12 kernel "
                    "moves the PSF by %.2e); <r^2>/2 %.3f, fp64 %.3f, closed form %.3f; "
                    "energy-1 %.2e\n",
                    v.what, dist, change, m2, m2_ref, variance, energy / (a - 1.0) - 1.0);
        EXPECT_NEAR(m2_ref, variance, 1e-6 * variance) << "the fp64 PSF vs the closed form";
        double m2_alt = 0;
        for (int y = 0; y < w; ++y)
            for (int x = 0; x < w; ++x)
                m2_alt +=
                    alt[size_t(y) * w + size_t(x)] * 0.5 * ((x - p) * (x - p) + (y - p) * (y - p));
        std::printf("[bloom pyramid] %s: moment %+.3f %% of the fp64 PSF's (the 0.52/0.12 kernel: "
                    "%+.3f %%)\n",
                    v.what, 100 * (m2 / m2_ref - 1), 100 * (m2_alt / m2_ref - 1));
        EXPECT_GT(std::fabs(m2_alt / m2_ref - 1), kMomentTol) << "the gate could not see it";
        EXPECT_NEAR(m2 / m2_ref, 1.0, kMomentTol);
    }
}

// Roughly radial: the PSF's x and y second moments agree, and its cos(4 theta) component
// (what a square, box-like kernel would have) is small.
TEST_F(Bloom, PyramidPsfIsRoughlyRadial) {
    const Case c{128, 128, 64, 64};
    const Image in = impulse(c, 2.0f);
    const Image out = run("bloom", {{"method", "pyramid"}, {"karis", false}, {"levels", 4}}, in);
    double mxx = 0, myy = 0, m4 = 0, mr2 = 0;
    for (int y = 0; y < c.h; ++y)
        for (int x = 0; x < c.w; ++x) {
            const double v = out.at(uint32_t(x), uint32_t(y))[0] - (x == c.x && y == c.y ? 2 : 0);
            const double dx = x - c.x, dy = y - c.y, r2 = dx * dx + dy * dy;
            mxx += v * dx * dx;
            myy += v * dy * dy;
            mr2 += v * r2;
            if (r2 > 0)
                m4 += v * r2 * (dx * dx * dx * dx - 6 * dx * dx * dy * dy + dy * dy * dy * dy) /
                      (r2 * r2); // r^2 cos(4 theta)
        }
    std::printf("[bloom pyramid] radial: <x^2>/<y^2> = %.4f, cos(4 theta) moment %.2e\n", mxx / myy,
                m4 / mr2);
    EXPECT_NEAR(mxx / myy, 1.0, 0.01);
    EXPECT_LE(std::fabs(m4 / mr2), 0.05);
}

// The published bilinear taps give the same operator as the per-texel loads (every tap
// sits on a texel corner or at 1/4, 3/4, exact at any sub-texel precision).
TEST_F(Bloom, PyramidLinearKernelMatchesLoads) {
    Image in = constant_image(63, 37, 0.2f);
    for (const Case& c :
         {Case{63, 37, 30, 18}, Case{63, 37, 0, 0}, Case{63, 37, 62, 36}, Case{63, 37, 10, 30}})
        for (int ch = 0; ch < 3; ++ch)
            in.at(uint32_t(c.x), uint32_t(c.y))[ch] = float(5 + c.x % 7 + ch);
    const json base = {{"method", "pyramid"}, {"karis", false}, {"levels", 6}};
    json lin = base;
    lin["kernel"] = "linear";
    const Image a = run("bloom", base, in), b = run("bloom", lin, in);
    // Both round alike; measured against the added light, 11 stores of 2^-10 each.
    double worst = 0, light = 0;
    for (size_t i = 0; i < a.data.size(); ++i) {
        worst = std::max(worst, double(std::fabs(a.data[i] - b.data[i])));
        if (i % 4 != 3) light = std::max(light, double(a.data[i] - in.data[i]));
    }
    std::printf("[bloom pyramid linear] max difference to loads %.2e of the peak light\n",
                worst / light);
    EXPECT_LE(worst, 11 * kStore * light);
}

// Karis' average keeps a flat field exactly (all five boxes weigh the same) and takes most
// of the energy of a lone firefly away, as designed - not all: the level-1 texel whose centre
// 2x2 holds the firefly has it in all five boxes, weighs them equally, and passes its 1/4 of
// the energy on. The fp64 reference applies the same average.
TEST_F(Bloom, KarisAverageKeepsFlatFieldsAndTamesFireflies) {
    for (const Case& c : {Case{64, 64, 0, 0}, Case{63, 37, 0, 0}}) {
        SCOPED_TRACE(name(c));
        const Image flat = constant_image(c.w, c.h, 5.0f);
        const Image out = run("bloom", {{"method", "pyramid"}, {"karis", true}}, flat);
        double worst = 0;
        for (uint32_t y = 0; y < flat.height; ++y)
            for (uint32_t x = 0; x < flat.width; ++x)
                worst = std::max(worst, std::fabs(out.at(x, y)[1] - 9.0) / 9.0);
        EXPECT_LE(worst, 12 * kStore);
    }
    const Case c{64, 64, 31, 33};
    const Image firefly = impulse(c, 1001.0f);
    const Image with = run("bloom", {{"method", "pyramid"}, {"karis", true}}, firefly);
    const Image without = run("bloom", {{"method", "pyramid"}, {"karis", false}}, firefly);
    const double e_with = added_energy(with, firefly, 0),
                 e_without = added_energy(without, firefly, 0);
    std::printf("[bloom pyramid] firefly energy with Karis / without: %.4f\n", e_with / e_without);
    EXPECT_NEAR(e_without, 1000.0, 1000.0 * 12 * kStore);
    EXPECT_GT(e_with, 0.25 * e_without);
    EXPECT_LT(e_with, 0.35 * e_without);
    rb::Plane unit(c.w, c.h);
    unit.at(c.x, c.y) = 1000.0;
    rb::Plane ref = rb::pyramid_light(unit, std::vector<double>(6, 1.0 / 6), true);
    ref.at(c.x, c.y) += 1001.0;
    const Errors e = compare(with, ref, 0, [&](int x, int y, double r) {
        return 11 * kStore * (r - (x == c.x && y == c.y ? 1001.0 : 0.0)) + kStore * r + kFloor;
    });
    EXPECT_LE(e.worst_ratio, 1.0) << "max abs " << e.max_abs;
}

// ---- glow ---------------------------------------------------------------------------------------

TEST_F(Bloom, GlowIsTheWeightedSumOfLevels) {
    const Case c{64, 64, 20, 40};
    const double a = 11.0, t = 1.0, intensity = 0.8;
    rb::Plane unit(c.w, c.h);
    unit.at(c.x, c.y) = a - t;
    auto check = [&](const Image& in, const Image& out, const std::vector<double>& w, int mode,
                     double energy) {
        const rb::Plane light = rb::pyramid_light(unit, w, false);
        const double stores = 2.0 * double(w.size()) - 1.0;
        for (int ch = 0; ch < 3; ++ch) {
            rb::Plane ref(c.w, c.h);
            const rb::Plane base = channel(in, ch);
            for (size_t i = 0; i < ref.v.size(); ++i)
                ref.v[i] = rb::blend(base.v[i], intensity * light.v[i], mode);
            const Errors e = compare(out, ref, ch, [&](int x, int y, double r) {
                return stores * kStore * (r - base.at(x, y)) + kStore * r + kFloor;
            });
            EXPECT_LE(e.worst_ratio, 1.0) << "channel " << ch << ": max abs " << e.max_abs;
        }
        if (mode == 0) {
            EXPECT_NEAR(added_energy(out, in, 0) / (intensity * (a - t)), energy, 12 * kStore);
        }
    };
    const Image in = impulse(c, float(a));
    {
        SCOPED_TRACE("defaults: levels 3 and 5, additive");
        check(in, run("glow", {{"karis", false}}, in), {0, 0, 1, 0, 1}, 0, 2.0);
    }
    {
        SCOPED_TRACE("normalized");
        check(in, run("glow", {{"karis", false}, {"normalized", true}}, in), {0, 0, 0.5, 0, 0.5}, 0,
              1.0);
    }
    {
        SCOPED_TRACE("level 7 on a 64x64 frame folds onto level 6");
        check(
            in,
            run("glow",
                {{"karis", false}, {"level3", 0}, {"level5", 0}, {"level1", 0.5}, {"level7", 1.0}},
                in),
            {0.5, 0, 0, 0, 0, 1.0}, 0, 1.5);
    }
    {
        SCOPED_TRACE("screen");
        const Image grey = impulse(c, float(a), 0.25f);
        const Image out =
            run("glow", {{"karis", false}, {"blend", "screen"}, {"threshold", t}}, grey);
        check(grey, out, {0, 0, 1, 0, 1}, 1, 0.0);
        // HDR above 1 is left alone by the screen blend.
        EXPECT_NEAR(out.at(uint32_t(c.x), uint32_t(c.y))[0], a, kStore * a);
    }
}

// ---- hard cases -------------------------------------------------------------------------------

// NaN, +-Inf, 65504 next to 0, 1e30 and negative light, fed to the node directly (no graph
// sanitiser in front), in fp32 and in fp16 (where 1e30 becomes Inf): the output is finite,
// within [0, 65504], and exactly what the sanitised frame gives.
TEST_F(Bloom, NonFiniteAndHugeInputsGiveFiniteOutput) {
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    Image dirty = constant_image(64, 64, 0.0f), clean = dirty;
    struct Special {
        uint32_t x, y;
        float v, sanitised;
    };
    const Special specials[] = {{10, 10, nan, 0.0f},  {20, 20, inf, 65504.0f},
                                {30, 30, -inf, 0.0f}, {40, 40, 65504.0f, 65504.0f},
                                {41, 40, 0.0f, 0.0f}, {0, 63, 1e30f, 65504.0f},
                                {63, 0, -5.0f, 0.0f}, {50, 12, 65504.0f, 65504.0f}};
    for (const Special& s : specials)
        for (int ch = 0; ch < 3; ++ch) {
            dirty.at(s.x, s.y)[ch] = s.v;
            clean.at(s.x, s.y)[ch] = s.sanitised;
        }
    dirty.at(5, 5)[3] = nan;
    clean.at(5, 5)[3] = 1.0f;
    const std::pair<std::string, json> configs[] = {
        {"bloom", {{"method", "gaussian"}}},
        {"bloom", {{"method", "gaussian"}, {"kernel", "linear"}}},
        {"bloom", {{"method", "pyramid"}}},
        {"bloom", {{"method", "pyramid"}, {"karis", false}, {"kernel", "linear"}}},
        {"glow", {{"blend", "additive"}}},
        {"glow", {{"blend", "screen"}, {"knee", 0.5}}},
    };
    for (const auto& [type, params] : configs)
        for (graph::Format f : {graph::Format::RGBA32F, graph::Format::RGBA16F}) {
            SCOPED_TRACE(type + " " + params.dump() + " " + graph::format_name(f));
            const Image out = run(type, params, dirty, f), ref = run(type, params, clean, f);
            size_t bad = 0, differ = 0;
            for (size_t i = 0; i < out.data.size(); ++i) {
                if (!std::isfinite(out.data[i]) || out.data[i] < 0 || out.data[i] > 65504) ++bad;
                if (out.data[i] != ref.data[i]) ++differ;
            }
            EXPECT_EQ(bad, 0u);
            EXPECT_EQ(differ, 0u);
        }
}

TEST_F(Bloom, BlackFrameStaysBlack) {
    const Image black = constant_image(64, 48, 0.0f);
    const std::pair<std::string, json> configs[] = {
        {"bloom", {{"method", "gaussian"}}},
        {"bloom", {{"method", "gaussian"}, {"threshold", 0.0}, {"kernel", "linear"}}},
        {"bloom", {{"method", "pyramid"}, {"threshold", 0.0}}},
        {"bloom", {{"method", "pyramid"}, {"kernel", "linear"}}},
        {"glow", {{"threshold", 0.0}, {"blend", "screen"}}},
    };
    for (const auto& [type, params] : configs) {
        SCOPED_TRACE(type + " " + params.dump());
        const Image out = run(type, params, black);
        for (uint32_t y = 0; y < out.height; ++y)
            for (uint32_t x = 0; x < out.width; ++x)
                for (int ch = 0; ch < 3; ++ch)
                    ASSERT_EQ(out.at(x, y)[ch], 0.0f) << x << "," << y;
    }
}

// ---- the shipped configs ------------------------------------------------------------------------

TEST_F(Bloom, ShippedConfigsRunAndAddLight) {
    const std::string dir = AG_SOURCE_CONFIG_DIR;
    const Image frame = make_test_frame(96, 54);
    config::SceneInfo scene;
    scene.width = frame.width;
    scene.height = frame.height;
    for (const char* file : {"bloom.json", "glow.json", "default.json"}) {
        SCOPED_TRACE(file);
        config::GraphConfig with = config::load_file(dir + "/" + file);
        const config::NodeDesc* node = with.find("bloom");
        if (!node) node = with.find("glow");
        ASSERT_NE(node, nullptr);
        config::GraphConfig without = with;
        config::apply_override(without, node->id + ".intensity=0");
        // (Per pixel, the tone mapper's colour matrices may trade one channel for another, so
        // only the total is compared.)
        Pipeline a(*ctx, *shaders, with, scene), b(*ctx, *shaders, without, scene);
        a.run({frame, {}, {}});
        b.run({frame, {}, {}});
        const Image x = a.output("final"), y = b.output("final");
        double sum_x = 0, sum_y = 0;
        for (size_t i = 0; i < x.data.size(); ++i) {
            ASSERT_TRUE(std::isfinite(x.data[i]));
            sum_x += x.data[i];
            sum_y += y.data[i];
        }
        EXPECT_GT(sum_x, sum_y * 1.001);
    }
}
