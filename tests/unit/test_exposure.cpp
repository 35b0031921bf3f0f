// The exposure node's metering against an fp64 CPU histogram / percentile / log-average of
// the same (stored, sanitised) image, read back from the node's result buffer.
#include "engine/base/error.h"
#include "engine/scene/test_frame.h"
#include "passes/exposure.h"
#include "support/hdr_reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <random>

namespace ag {
namespace {

struct Result {
    float scale, ev100, metered_log2, weight;
};

std::string exposure_graph(const std::string& params) {
    return R"({"version": "1.0", "passes": [{"id": "e", "type": "exposure",
        "inputs": {"color": "scene.color"}, "params": )" +
           params + R"(}], "outputs": {"final": "e.color"}})";
}

struct Metered {
    Result r;
    Image stored; // what the node read: the sanitiser's RGBA16F copy
    Image out;
    std::vector<uint32_t> histogram;
};

constexpr double kBinWidth = 20.0 / 256; // the default range [-10, 10] EV in 256 bins

class Exposure : public test::VulkanTest {
  protected:
    Metered meter(const std::string& params, const Image& in, bool histogram) {
        std::vector<std::string> exports = {"scene.color.sanitized", "e.exposure"};
        if (histogram) exports.push_back("e.histogram");
        const test::GraphRun run =
            test::run_graph(*ctx, *shaders, exposure_graph(params), in, exports);
        Metered m;
        m.r = run.buffer<Result>("e.exposure").at(0);
        m.stored = run.image("scene.color.sanitized");
        m.out = run.output();
        if (histogram) m.histogram = run.buffer<uint32_t>("e.histogram");
        return m;
    }
};

Image grey(uint32_t w, uint32_t h, const std::vector<double>& values) {
    Image img(w, h, 4, 1.0f);
    for (size_t i = 0; i < img.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c)
            img.data[i * 4 + c] = float(values[i]);
    return img;
}

// A 64x64 frame whose histogram is known by construction: four equal groups of grey pixels
// (shuffled over the frame) at the centres of bins 77, 115, 141 and 166.
Image known_histogram_frame(std::vector<double>& centres) {
    const int bins[4] = {77, 115, 141, 166};
    centres.clear();
    std::vector<double> values;
    for (int b : bins) {
        centres.push_back(-10.0 + (b + 0.5) * kBinWidth);
        for (int i = 0; i < 1024; ++i)
            values.push_back(std::exp2(centres.back()));
    }
    std::shuffle(values.begin(), values.end(), std::mt19937(7));
    return grey(64, 64, values);
}

TEST_F(Exposure, HistogramOfAKnownFrameGivesTheAnalyticPercentileMean) {
    std::vector<double> c;
    const Image in = known_histogram_frame(c);
    const Metered m = meter(R"({"mode": "auto_histogram"})", in, true);
    // fp16 storage moves each value by < 2^-10 relative, 0.0014 stops: far from the bin
    // edges (half a bin is 0.039 stops), so every pixel lands in its bin, weight 64 each.
    for (int b = 0; b < 256; ++b) {
        const bool used = b == 77 || b == 115 || b == 141 || b == 166;
        EXPECT_EQ(m.histogram[b], used ? 1024u * 64u : 0u) << "bin " << b;
    }
    // Window 50..95 %: all of the third group (25 %) and 20 % out of the fourth.
    const double expect = (0.25 * c[2] + 0.20 * c[3]) / 0.45;
    // fp32 sums of 256 terms of at most ~2^26 * 10: relative 1e-6 → 1e-5 stops.
    EXPECT_NEAR(m.r.metered_log2, expect, 1e-5);
    EXPECT_NEAR(m.r.ev100, expect + 3.0, 1e-5);
    EXPECT_NEAR(m.r.scale, 0.18 / std::exp2(expect), 1e-5 * m.r.scale);
    EXPECT_EQ(m.r.weight, 4096.0f * 64.0f);

    // Against the exact fp64 percentile mean of the stored pixels (no bins): the bins hold
    // each pixel at its bin centre, so the two differ by at most half a bin.
    ref::Meter rm;
    const double exact = ref::percentile_mean_exact(ref::log_samples(m.stored, rm), rm);
    EXPECT_NEAR(m.r.metered_log2, exact, kBinWidth / 2);
    std::printf("[ exposure ] known histogram: GPU %.6f, analytic %.6f, exact (unbinned) %.6f "
                "stops\n",
                m.r.metered_log2, expect, exact);

    // The apply pass used that scale on the same frame.
    EXPECT_NEAR(m.out.at(5, 5)[0], m.stored.at(5, 5)[0] * m.r.scale,
                test::half_ulp(m.out.at(5, 5)[0]));
}

TEST_F(Exposure, HistogramOfANaturalFrameMatchesTheFp64Reference) {
    const Image in = make_test_frame(160, 90);
    for (double centre : {0.0, 0.8}) {
        for (auto [low, high] : {std::pair{50.0, 95.0}, std::pair{10.0, 90.0}}) {
            SCOPED_TRACE("centre " + std::to_string(centre) + " window " + std::to_string(low));
            const std::string params = R"({"mode": "auto_histogram", "centre_weight": )" +
                                       std::to_string(centre) + R"(, "low_percent": )" +
                                       std::to_string(low) + R"(, "high_percent": )" +
                                       std::to_string(high) + "}";
            const Metered m = meter(params, in, true);
            ref::Meter rm;
            rm.centre = centre;
            rm.low = low / 100;
            rm.high = high / 100;
            const auto samples = ref::log_samples(m.stored, rm);
            const double binned = ref::percentile_mean_binned(samples, rm);
            const double exact = ref::percentile_mean_exact(samples, rm);
            // Same bins in fp64: only fp32 rounding (luminance, log2, sums) differs; a pixel
            // within 1e-6 stops of a bin edge may land one bin over, moving the mean by
            // 0.078 / 14400 each. 2e-4 stops allows a few dozen such pixels.
            EXPECT_NEAR(m.r.metered_log2, binned, 2e-4);
            // Against the unbinned percentile mean: half a bin, plus the 1/64 fixed-point
            // weights (up to 1/128 relative per pixel) when centre weighting is on.
            EXPECT_NEAR(m.r.metered_log2, exact, kBinWidth / 2 + (centre > 0 ? 0.01 : 0));
            EXPECT_NEAR(m.r.scale, ref::exposure_scale(m.r.metered_log2, rm), 1e-5 * m.r.scale);
            std::printf("[ exposure ] test frame, centre %.1f, window %g-%g %%: GPU %.6f, fp64 "
                        "binned %.6f (|d| %.2g), exact %.6f (|d| %.2g, half bin %.3g)\n",
                        centre, low, high, m.r.metered_log2, binned,
                        std::abs(m.r.metered_log2 - binned), exact,
                        std::abs(m.r.metered_log2 - exact), kBinWidth / 2);
        }
    }
}

TEST_F(Exposure, AverageOfANaturalFrameMatchesTheFp64LogAverage) {
    const Image in = make_test_frame(160, 90);
    for (double centre : {0.0, 0.8}) {
        const Metered m =
            meter(R"({"mode": "auto_average", "centre_weight": )" + std::to_string(centre) + "}",
                  in, false);
        ref::Meter rm;
        rm.centre = centre;
        const double expect = ref::log_average_log2(m.stored, rm);
        // fp32 partial sums of ~56 terms per lane, then a tree: relative 1e-6 of the sum.
        EXPECT_NEAR(m.r.metered_log2, expect, 1e-4) << "centre " << centre;
        EXPECT_NEAR(m.r.scale, ref::exposure_scale(expect, rm), 1e-4 * m.r.scale);
        std::printf("[ exposure ] log-average, centre %.1f: GPU %.6f, fp64 %.6f stops (|d| %.2g)\n",
                    centre, m.r.metered_log2, expect, std::abs(m.r.metered_log2 - expect));
    }
}

TEST_F(Exposure, AllBlackFrameGivesAFiniteClampedExposure) {
    const Image in(48, 32, 4, 0.0f);
    for (const char* mode : {"auto_histogram", "auto_average"}) {
        SCOPED_TRACE(mode);
        const Metered m = meter(std::string(R"({"mode": ")") + mode + "\"}", in,
                                std::string(mode) == "auto_histogram");
        ASSERT_TRUE(std::isfinite(m.r.scale));
        ASSERT_TRUE(std::isfinite(m.r.metered_log2));
        // Black meters as the bottom of the range: the lowest bin's centre, or ln(delta).
        const double metered =
            std::string(mode) == "auto_histogram" ? -10.0 + kBinWidth / 2 : std::log2(1e-4);
        EXPECT_NEAR(m.r.metered_log2, metered, 1e-5);
        // ... and the exposure stops at min_ev = -6: 0.18 / (2^-6 * 12.5 / 100) = 92.16.
        EXPECT_FLOAT_EQ(m.r.ev100, -6.0f);
        EXPECT_NEAR(m.r.scale, 92.16, 1e-4);
        for (float v : m.out.data)
            ASSERT_TRUE(std::isfinite(v));
        EXPECT_EQ(m.out.at(3, 3)[1], 0.0f);
    }
}

TEST_F(Exposure, OneNanPixelMetersAsBlackAfterSanitising) {
    Image in = make_test_frame(96, 54);
    in.at(40, 20)[1] = std::numeric_limits<float>::quiet_NaN();
    in.at(41, 20)[0] = std::numeric_limits<float>::infinity();
    for (const char* mode : {"auto_histogram", "auto_average"}) {
        SCOPED_TRACE(mode);
        const Metered m = meter(std::string(R"({"mode": ")") + mode + "\"}", in, false);
        ASSERT_TRUE(std::isfinite(m.r.scale));
        // The sanitiser made the NaN 0 and the Inf 65504; the meter sees exactly that.
        EXPECT_EQ(m.stored.at(40, 20)[1], 0.0f);
        EXPECT_EQ(m.stored.at(41, 20)[0], 65504.0f);
        ref::Meter rm;
        const double expect = std::string(mode) == "auto_histogram"
                                  ? ref::percentile_mean_binned(ref::log_samples(m.stored, rm), rm)
                                  : ref::log_average_log2(m.stored, rm);
        EXPECT_NEAR(m.r.metered_log2, expect, 2e-4);
        for (float v : m.out.data)
            ASSERT_TRUE(std::isfinite(v));
    }
}

TEST_F(Exposure, TinyAndOddSizesMeterEveryPixel) {
    // Fewer pixels than metering lanes (256 groups x 256): every pixel still counts once.
    for (auto [w, h] : {std::pair{1u, 1u}, std::pair{3u, 7u}, std::pair{4096u, 1u}}) {
        const Image in(w, h, 4, 0.25f);
        const Metered hist = meter(R"({"mode": "auto_histogram"})", in, true);
        EXPECT_EQ(hist.r.weight, float(w * h * 64)) << w << "x" << h;
        // One value: the window is all in its bin, log2 0.25 = -2 → bin 102, centre -1.99.
        EXPECT_NEAR(hist.r.metered_log2, -10.0 + 102.5 * kBinWidth, 1e-5);
        const Metered avg = meter(R"({"mode": "auto_average"})", in, false);
        EXPECT_NEAR(avg.r.metered_log2, std::log2(0.25 + 1e-4), 1e-5) << w << "x" << h;
    }
}

TEST_F(Exposure, FixedModeIsExactAndZeroCompensationChangesNothing) {
    const Image in = make_test_frame(32, 18);
    const test::GraphRun same =
        test::run_graph(*ctx, *shaders, exposure_graph(R"({})"), in, {"scene.color.sanitized"});
    EXPECT_EQ(same.output().data, same.image("scene.color.sanitized").data);
    const test::GraphRun two =
        test::run_graph(*ctx, *shaders, exposure_graph(R"({"compensation_ev": 1, "ev100": 3})"), in,
                        {"scene.color.sanitized"});
    const Image stored = two.image("scene.color.sanitized"), out = two.output();
    const double scale = 2.0 / (1.2 * 8.0);
    for (size_t i = 0; i < out.data.size(); i += 4)
        EXPECT_NEAR(out.data[i], stored.data[i] * scale, test::half_ulp(stored.data[i] * scale));
}

TEST_F(Exposure, BadWindowIsAConfigErrorNamingThePass) {
    const Image in(8, 8, 4, 0.5f);
    try {
        meter(R"({"mode": "auto_histogram", "low_percent": 90, "high_percent": 40})", in, false);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("pass 'e'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("low_percent"), std::string::npos) << e.what();
    }
}

// ---- temporal adaptation (CPU; the shader's ag_adapt_ev mirrors it) ------------------------

TEST(ExposureAdaptation, IsFrameRateIndependentAndConverges) {
    // Exact solution of dEV/dt = (target - EV) * speed * ln 2: the gap halves every 1/speed s.
    auto exact = [](double ev0, double target, double t, double speed) {
        return target + (ev0 - target) * std::exp2(-t * speed);
    };
    for (double fps : {24.0, 60.0, 144.0, 1000.0}) {
        double ev = 0;
        for (int i = 0; i < int(fps); ++i) // one second towards +4 at speed_up 3
            ev = nodes::exposure_adapt_ev(ev, 4.0, 1.0 / fps, 3.0, 1.0);
        EXPECT_NEAR(ev, exact(0, 4, 1.0, 3.0), 1e-9) << fps << " fps";
        double down = 4;
        for (int i = 0; i < int(fps); ++i) // one second back towards 0 at speed_down 1
            down = nodes::exposure_adapt_ev(down, 0.0, 1.0 / fps, 3.0, 1.0);
        EXPECT_NEAR(down, exact(4, 0, 1.0, 1.0), 1e-9) << fps << " fps";
    }
    // Irregular frame times give the same point as one step of their sum.
    double ev = -2;
    for (double dt : {0.013, 0.051, 0.002, 0.1, 0.034})
        ev = nodes::exposure_adapt_ev(ev, 1.0, dt, 2.0, 0.5);
    EXPECT_NEAR(ev, nodes::exposure_adapt_ev(-2, 1.0, 0.2, 2.0, 0.5), 1e-12);
    // A long time (or a single image) converges; no time changes nothing.
    EXPECT_NEAR(nodes::exposure_adapt_ev(-3, 5, 100.0, 1.0, 1.0), 5.0, 1e-12);
    EXPECT_EQ(nodes::exposure_adapt_ev(-3, 5, 0.0, 1.0, 1.0), -3.0);
}

} // namespace
} // namespace ag
