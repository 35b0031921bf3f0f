// HDR display encodings of the gamma node (PQ, HLG, scRGB, the BT.2020 primaries) and the
// bt2390 tone map, against their fp64 closed forms (tests/support/hdr_display_reference.h).
// The encodings read scene.motion, an RGBA32F slot no sanitiser touches, so the node itself
// meets the hard cases: 0, negative light, NaN, ±Inf, 65504 and light above the peak.
#include "engine/base/error.h"
#include "support/hdr_display_reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <limits>

namespace ag {
namespace {

using ref::Vec3;

constexpr double kCode10 = 1.0 / 1023; // one code of a 10-bit signal
// What fp32 evaluation may cost a signal: PQ's chain of pow() reaches ~1e-5 of full scale
// (0.0094 codes measured), sRGB and HLG ~1e-7. Twice the worst, so the one-code requirement
// holds with room, while an error in a constant's 4th digit (a BT.2087 matrix entry off by
// 1e-3: 0.1-0.4 codes) fails.
constexpr double kSignalTol = 0.02 * kCode10;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

std::string gamma_graph(const std::string& params, const std::string& slot) {
    return R"({"version": "1.0", "passes": [{"id": "g", "type": "gamma", "inputs": {"color": ")" +
           slot + R"("}, "params": )" + params + R"(}], "outputs": {"final": "g.color"}})";
}

// Runs `json` with `input` as scene.motion (exactly as given: fp32, unsanitised).
Image run_raw(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& json,
              const Image& input, bool fusion = true) {
    config::SceneInfo scene;
    scene.width = input.width;
    scene.height = input.height;
    scene.slots = {"motion"};
    const config::BuiltGraph built = config::build_graph(config::parse(json, "hdr.json"), scene);
    graph::CompileOptions options;
    options.fusion = fusion;
    graph::Executor exec(ctx, shaders, graph::compile(built.graph, options));
    exec.upload(config::scene_resource("motion"), input);
    exec.run();
    return exec.download(built.graph.resource(built.outputs.at(0).second).name);
}

Image from_pixels(const std::vector<Vec3>& px) {
    Image img(uint32_t(px.size()), 1, 4, 1.0f);
    for (uint32_t x = 0; x < img.width; ++x)
        for (int c = 0; c < 3; ++c)
            img.at(x, 0)[c] = float(px[x][c]);
    return img;
}

// Linear light: 0, 2^-20 .. 2^8 in quarter stops as grey and in three hues (so the BT.2020
// matrix and HLG's luminance see unequal channels), then the hard cases.
std::vector<Vec3> linear_ramp() {
    std::vector<Vec3> px;
    const Vec3 hues[4] = {{1, 1, 1}, {1, 0.3, 0.05}, {0.1, 1, 0.2}, {0.05, 0.15, 1}};
    for (const Vec3& h : hues) {
        px.push_back({0, 0, 0});
        for (int q = -20 * 4; q <= 8 * 4; ++q) {
            const double v = std::exp2(q / 4.0);
            px.push_back({v * h[0], v * h[1], v * h[2]});
        }
    }
    // 203 cd/m² × 4.93 = the default 1000 cd/m² peak; 49.26 = 10000 cd/m².
    for (double v : {4.926, 4.93, 5.0, 49.26, 49.3, 1000.0, 65504.0})
        px.push_back({v, v, v});
    px.push_back({-1, -0.5, -65504});
    px.push_back({kNaN, 0.5, kNaN});
    px.push_back({kInf, 0.25, 0});
    px.push_back({kNaN, kInf, -kInf});
    px.push_back({65504, -1, 0.5});
    px.push_back({1e30, 1e-30, -1e30});
    return px;
}

struct Case {
    std::string params;
    ref::Encoding enc;
};

std::vector<Case> encode_cases() {
    auto enc = [](std::string curve, bool bt2020, double white = 203, double peak = 1000,
                  double gamma = 2.2) {
        return ref::Encoding{curve, bt2020, gamma, white, peak};
    };
    return {
        {R"({"curve": "srgb"})", enc("srgb", false)},
        {R"({"curve": "srgb", "primaries": "bt2020"})", enc("srgb", true)},
        {R"({"curve": "power", "gamma": 2.4, "primaries": "bt2020"})",
         enc("power", true, 203, 1000, 2.4)},
        {R"({"curve": "pq"})", enc("pq", true)}, // auto: BT.2020
        {R"({"curve": "pq", "primaries": "bt709", "reference_white_nits": 100,
             "peak_nits": 10000})",
         enc("pq", false, 100, 10000)},
        {R"({"curve": "hlg"})", enc("hlg", true)},
        {R"({"curve": "hlg", "peak_nits": 400, "reference_white_nits": 100})",
         enc("hlg", true, 100, 400)},
        {R"({"curve": "hlg", "primaries": "bt709", "peak_nits": 2000})",
         enc("hlg", false, 203, 2000)},
        {R"({"curve": "scrgb"})", enc("scrgb", false)},
        {R"({"curve": "scrgb", "reference_white_nits": 80})", enc("scrgb", false, 80)},
    };
}

class HdrEncodings : public test::VulkanTest {};

// Signals (fp32 out) to one 10-bit code; scRGB (fp16 out) to one fp16 step.
TEST_F(HdrEncodings, EveryEncodingMatchesItsClosedFormIncludingTheHardCases) {
    const std::vector<Vec3> px = linear_ramp();
    const Image in = from_pixels(px);
    for (const Case& k : encode_cases()) {
        SCOPED_TRACE(k.params);
        const Image out = run_raw(*ctx, *shaders, gamma_graph(k.params, "scene.motion"), in);
        const bool half = k.enc.curve == "scrgb";
        double max_err = 0;
        size_t codes_off = 0;
        for (uint32_t x = 0; x < in.width; ++x) {
            const float* i = in.at(x, 0);
            const Vec3 expect = ref::display_encode({i[0], i[1], i[2]}, k.enc);
            for (int c = 0; c < 3; ++c) {
                const double got = out.at(x, 0)[c];
                ASSERT_TRUE(std::isfinite(got)) << "pixel " << x << " channel " << c;
                const double err = std::abs(got - expect[c]);
                // scRGB: the RGBA16F store costs one ulp (either rounding), fp32 ~1e-6.
                const double tol =
                    half ? test::half_ulp(expect[c]) + 1e-6 * std::abs(expect[c]) : kSignalTol;
                max_err = std::max(max_err, half ? err / test::half_ulp(expect[c]) : err / kCode10);
                if (!half) codes_off += std::lround(got * 1023) != std::lround(expect[c] * 1023);
                EXPECT_LE(err, tol)
                    << "pixel " << x << " (" << i[0] << ", " << i[1] << ", " << i[2] << ") channel "
                    << c << ": got " << got << ", fp64 " << expect[c];
            }
        }
        std::printf("[ hdr enc  ] %-72s max %.3g %s, %zu of %u values in another 10-bit code\n",
                    k.params.c_str(), max_err, half ? "fp16 steps" : "10-bit codes", codes_off,
                    3 * in.width);
    }
}

TEST_F(HdrEncodings, HardCasesLandWhereTheContractSays) {
    const Image in = from_pixels({{kNaN, -1, 0}, {kInf, 65504, 4.926}, {-kInf, 0, 0}});
    const Image pq = run_raw(*ctx, *shaders, gamma_graph(R"({"curve": "pq"})", "scene.motion"), in);
    const double peak_signal = ref::pq_encode(0.1); // 1000 cd/m²
    EXPECT_NEAR(peak_signal, 0.7518, 1e-4);         // the ST 2084 table's 1000 cd/m²
    EXPECT_EQ(pq.at(0, 0)[0], pq.at(2, 0)[1]) << "NaN is black";
    EXPECT_EQ(pq.at(0, 0)[1], pq.at(2, 0)[1]) << "negative light is black";
    EXPECT_NEAR(pq.at(0, 0)[0], ref::pq_encode(0), 1e-6);
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(pq.at(1, 0)[c], peak_signal, kSignalTol) << "Inf, 65504 and the peak clip";
    const Image sc =
        run_raw(*ctx, *shaders, gamma_graph(R"({"curve": "scrgb"})", "scene.motion"), in);
    EXPECT_EQ(sc.at(0, 0)[0], 0.0f) << "NaN";
    EXPECT_NEAR(sc.at(0, 0)[1], -203.0 / 80, test::half_ulp(2.5)) << "scRGB keeps negatives";
    EXPECT_EQ(sc.at(1, 0)[0], 65504.0f) << "Inf stops at the fp16 maximum";
    EXPECT_EQ(sc.at(2, 0)[0], -65504.0f);
    // BT.2100's reference point: 203 cd/m² on a 1000 cd/m² HLG display is 75 % signal
    // (BT.2408), and PQ's 203 cd/m² is 58 %.
    const Image white = from_pixels({{1, 1, 1}});
    EXPECT_NEAR(run_raw(*ctx, *shaders, gamma_graph(R"({"curve": "hlg"})", "scene.motion"), white)
                    .at(0, 0)[1],
                0.75, 0.5 * kCode10 + 5e-4);
    EXPECT_NEAR(run_raw(*ctx, *shaders, gamma_graph(R"({"curve": "pq"})", "scene.motion"), white)
                    .at(0, 0)[1],
                0.58, 0.005);
}

// Decoding: every 10-bit code (grey and each channel alone), and the codes' hard cases, to
// one fp16 step of the decoded light; then decode → fp16 → encode gives every code back.
TEST_F(HdrEncodings, DecodeEveryTenBitCodeAndRoundTrip) {
    std::vector<Vec3> px;
    for (int code = 0; code < 1024; ++code) {
        const double s = code / 1023.0;
        px.push_back({s, s, s});
        px.push_back({s, 0, 0});
        px.push_back({0, s, 0.25});
        px.push_back({0.5, 0.1, s});
    }
    px.push_back({kNaN, -0.5, 2.0});
    px.push_back({kInf, -kInf, 1.0});
    const Image in = from_pixels(px);
    for (const Case& k : encode_cases()) {
        if (k.enc.curve == "scrgb" || k.enc.curve == "power") continue; // below
        SCOPED_TRACE(k.params);
        std::string params = k.params;
        params.insert(1, R"("direction": "decode", )");
        const Image out = run_raw(*ctx, *shaders, gamma_graph(params, "scene.motion"), in);
        double max_steps = 0;
        for (uint32_t x = 0; x < in.width; ++x) {
            const float* i = in.at(x, 0);
            const Vec3 expect = ref::display_decode({i[0], i[1], i[2]}, k.enc);
            // The light before BT.2020 → BT.709: the matrix passes on its error in absolute
            // terms, which a small (cancelled) result cannot absorb relatively.
            ref::Encoding no_matrix = k.enc;
            no_matrix.bt2020 = false;
            const Vec3 pre = ref::display_decode({i[0], i[1], i[2]}, no_matrix);
            const ref::Mat3 m = k.enc.bt2020 ? ref::inverse(ref::srgb_to_rec2020())
                                             : ref::Mat3{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
            for (int c = 0; c < 3; ++c) {
                const double got = out.at(x, 0)[c];
                const double scale = std::abs(m[c][0] * pre[0]) + std::abs(m[c][1] * pre[1]) +
                                     std::abs(m[c][2] * pre[2]);
                // The RGBA16F store: one ulp; fp32 PQ inversion: near the top its
                // denominator c2 - c3 p cancels to ~0.15, so one fp32 ulp of c3 p (1.1e-6) is
                // 7e-6 of it, and the ^(1/m1) = ^6.3 makes that ~5e-5 (seen at code 1020).
                const double tol = test::half_ulp(expect[c]) + 1e-4 * scale;
                max_steps =
                    std::max(max_steps, std::abs(got - expect[c]) / test::half_ulp(expect[c]));
                EXPECT_LE(std::abs(got - expect[c]), tol)
                    << "pixel " << x << " channel " << c << ": got " << got << ", fp64 "
                    << expect[c];
            }
        }
        // Decode then encode in one graph: the fp16 linear in between keeps every code.
        const std::string both = R"({"version": "1.0", "passes": [
            {"id": "lin", "type": "gamma", "inputs": {"color": "scene.motion"}, "params": )" +
                                 params + R"(},
            {"id": "enc", "type": "gamma", "inputs": {"color": "lin.color"}, "params": )" +
                                 k.params + R"(}], "outputs": {"final": "enc.color"}})";
        const Image rt = run_raw(*ctx, *shaders, both, in);
        // PQ above peak_nits clips when encoded again: those codes come back as the peak's.
        const double clip = k.enc.curve == "pq"
                                ? double(std::lround(ref::pq_encode(k.enc.peak_nits / 1e4) * 1023))
                                : 1023.0;
        double worst_codes = 0;
        for (uint32_t x = 0; x < 4 * 1024; x += 4) { // the grey pixels
            const double code = std::min(double(x / 4), clip);
            const double got = rt.at(x, 0)[1] * 1023;
            // Codes whose light the pipeline's fp16 cannot hold apart (below the fp16
            // normal range, ~2^-14 of white) may merge; PQ holds its first codes there.
            const double s_in = (x / 4) / 1023.0;
            const double light = ref::display_decode({s_in, s_in, s_in}, k.enc)[1];
            if (light < std::exp2(-14)) continue;
            worst_codes = std::max(worst_codes, std::abs(got - code));
            EXPECT_EQ(std::lround(got), code) << "code " << code;
        }
        std::printf("[ hdr dec  ] %-72s max %.3g fp16 steps; decode→encode max %.3g codes\n",
                    k.params.c_str(), max_steps, worst_codes);
    }
}

TEST_F(HdrEncodings, ScrgbDecodeIsTheScaleBack) {
    std::vector<Vec3> px;
    for (int q = -14 * 4; q <= 15 * 4; ++q)
        px.push_back({std::exp2(q / 4.0), -std::exp2(q / 8.0), 0});
    px.push_back({kNaN, kInf, -kInf});
    const Image in = from_pixels(px);
    const ref::Encoding e{"scrgb", false, 2.2, 203, 1000};
    const Image out =
        run_raw(*ctx, *shaders,
                gamma_graph(R"({"curve": "scrgb", "direction": "decode"})", "scene.motion"), in);
    for (uint32_t x = 0; x < in.width; ++x) {
        const float* i = in.at(x, 0);
        const Vec3 expect = ref::display_decode({i[0], i[1], i[2]}, e);
        for (int c = 0; c < 3; ++c)
            EXPECT_LE(std::abs(out.at(x, 0)[c] - expect[c]),
                      test::half_ulp(expect[c]) + 1e-6 * std::abs(expect[c]))
                << "pixel " << x << " channel " << c;
    }
}

TEST_F(HdrEncodings, ScrgbInBt2020IsRefusedAsAConfigError) {
    try {
        run_raw(*ctx, *shaders,
                gamma_graph(R"({"curve": "scrgb", "primaries": "bt2020"})", "scene.motion"),
                from_pixels({{0, 0, 0}}));
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("pass 'g': scrgb is linear BT.709"), std::string::npos)
            << e.what();
    }
}

// ---- the bt2390 tone map -----------------------------------------------------------------

std::string tonemap_graph(const std::string& params) {
    return R"({"version": "1.0", "passes": [{"id": "t", "type": "tonemap", "inputs": {"color": "scene.color"}, "params": )" +
           params + R"(}], "outputs": {"final": "t.color"}})";
}

TEST_F(HdrEncodings, Bt2390MatchesItsClosedFormFrom0To65504) {
    // 0, then 2^-16 .. 2^16 in 1/8 stops (ending at 65504), grey and three hues.
    std::vector<double> values = {0.0, 65504.0};
    for (int i = -16 * 8; i < 16 * 8; ++i)
        values.push_back(std::exp2(i / 8.0));
    const Vec3 hues[4] = {{1, 1, 1}, {1, 0.5, 0.1}, {0.05, 1, 0.3}, {0.2, 0.1, 1}};
    Image in(uint32_t(values.size()), 4, 4, 1.0f);
    for (uint32_t y = 0; y < 4; ++y)
        for (uint32_t x = 0; x < in.width; ++x)
            for (int c = 0; c < 3; ++c)
                in.at(x, y)[c] = float(values[x] * hues[y][c]);
    struct Peaks {
        double display, source, white;
    };
    for (const Peaks& pk :
         {Peaks{1000, 10000, 203}, Peaks{600, 4000, 100}, Peaks{4000, 4000, 203}}) {
        char params[160];
        std::snprintf(params, sizeof params,
                      R"({"operator": "bt2390", "peak_nits": %g, "source_peak_nits": %g, )"
                      R"("reference_white_nits": %g})",
                      pk.display, pk.source, pk.white);
        SCOPED_TRACE(params);
        const test::GraphRun run =
            test::run_graph(*ctx, *shaders, tonemap_graph(params), in, {"scene.color.sanitized"});
        const Image out = run.output(), stored = run.image("scene.color.sanitized");
        double max_steps = 0, top = 0;
        for (uint32_t y = 0; y < in.height; ++y)
            for (uint32_t x = 0; x < in.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    const double v = stored.at(x, y)[c];
                    const double expect =
                        ref::bt2390_nits(v * pk.white, pk.source, pk.display) / pk.white;
                    const double got = out.at(x, y)[c];
                    // RGBA16F out: one ulp; fp32 PQ there and back (the decode's ^6.3 of a
                    // difference near c1): ~1e-5 relative, measured below 3e-6.
                    EXPECT_LE(std::abs(got - expect),
                              test::half_ulp(expect) + 2e-5 * std::abs(expect))
                        << "in " << v << ": got " << got << ", fp64 " << expect;
                    max_steps =
                        std::max(max_steps, std::abs(got - expect) / test::half_ulp(expect));
                    top = std::max(top, got);
                }
        // The source peak and everything above it land on the display's peak.
        const double peak = std::min(pk.display, pk.source) / pk.white;
        EXPECT_NEAR(top, peak, test::half_ulp(peak) + 2e-5 * peak);
        std::printf("[ bt2390   ] display %g, source %g, white %g cd/m²: max %.3g fp16 steps\n",
                    pk.display, pk.source, pk.white, max_steps);
    }
}

// The HDR output tail, fused (one kernel) and not: tonemap bt2390 → gamma pq, against the
// composition of the two closed forms, to one 10-bit code.
TEST_F(HdrEncodings, FusedHdrTailMatchesTheClosedForms) {
    std::vector<Vec3> px;
    for (int q = -12 * 4; q <= 9 * 4; ++q) {
        const double v = std::exp2(q / 4.0);
        px.push_back({v, v * 0.4, v * 0.05});
    }
    const Image in = from_pixels(px);
    const std::string json = R"({"version": "1.0", "passes": [
        {"id": "t", "type": "tonemap", "inputs": {"color": "scene.motion"},
         "params": {"operator": "bt2390"}},
        {"id": "g", "type": "gamma", "inputs": {"color": "t.color"}, "params": {"curve": "pq"}}],
        "outputs": {"final": "g.color"}})";
    for (bool fusion : {true, false}) {
        const Image out = run_raw(*ctx, *shaders, json, in, fusion);
        const ref::Encoding pq{"pq", true, 2.2, 203, 1000};
        double max_codes = 0;
        for (uint32_t x = 0; x < in.width; ++x) {
            Vec3 t{};
            for (int c = 0; c < 3; ++c)
                t[c] = ref::bt2390_nits(in.at(x, 0)[c] * 203, 10000, 1000) / 203;
            const Vec3 expect = ref::display_encode(t, pq);
            for (int c = 0; c < 3; ++c) {
                max_codes = std::max(max_codes, std::abs(out.at(x, 0)[c] - expect[c]) * 1023);
                // Unfused, the tone map's output is stored in fp16 first: one fp16 step of
                // light (2^-10 relative) moves PQ by at most ~0.1 code.
                EXPECT_NEAR(out.at(x, 0)[c], expect[c], fusion ? kSignalTol : 0.2 * kCode10)
                    << "pixel " << x;
            }
        }
        std::printf("[ hdr tail ] bt2390 → pq %s: max %.3g 10-bit codes\n",
                    fusion ? "fused" : "unfused", max_codes);
    }
}

} // namespace
} // namespace ag
