// Tone mapping operators and the gamma node against their fp64 closed forms
// (tests/support/hdr_reference.h, reference.h), through the real graph: sanitise → node.
#include "support/hdr_reference.h"
#include "support/reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <functional>
#include <gtest/gtest.h>

namespace ag {
namespace {

using ref::Vec3;

std::string one_pass(const std::string& type, const std::string& params) {
    return R"({"version": "1.0", "passes": [{"id": "n", "type": ")" + type +
           R"(", "inputs": {"color": "scene.color"}, "params": )" + params +
           R"(}], "outputs": {"final": "n.color"}})";
}

// The ramp: 0, then 2^-16 .. 2^16 in 1/8-stop steps (ending at 65504 = the fp16 maximum,
// since 2^16 itself is not representable), plus 1e4, as grey and in three hues, so the
// per-pixel operators (pbr_neutral, agx's matrices) see unequal channels.
Image tonemap_ramp(std::vector<double>& values) {
    values = {0.0, 1e4, 65504.0};
    for (int i = -16 * 8; i < 16 * 8; ++i)
        values.push_back(std::exp2(i / 8.0));
    const Vec3 hues[4] = {{1, 1, 1}, {1, 0.5, 0.1}, {0.05, 1, 0.3}, {0.2, 0.1, 1}};
    Image img(uint32_t(values.size()), 4, 4, 1.0f);
    for (uint32_t y = 0; y < 4; ++y)
        for (uint32_t x = 0; x < img.width; ++x)
            for (int c = 0; c < 3; ++c)
                img.at(x, y)[c] = float(values[x] * hues[y][c]);
    return img;
}

struct Operator {
    std::string name;
    std::string params;
    std::function<Vec3(const Vec3&)> ref;
    // Absolute allowance on top of the 2^-11 relative rounding of the RGBA16F output, for
    // fp32 evaluation: cancellation in the rational fits near 0, log2/pow in agx.
    double abs_tol;
};

std::vector<Operator> operators() {
    auto per_channel = [](double (*f)(double)) {
        return [f](const Vec3& c) { return Vec3{f(c[0]), f(c[1]), f(c[2])}; };
    };
    return {
        {"clamp", R"({"operator": "clamp"})",
         [](const Vec3& c) {
             return Vec3{std::min(c[0], 1.0), std::min(c[1], 1.0), std::min(c[2], 1.0)};
         },
         0},
        {"reinhard", R"({"operator": "reinhard"})", per_channel(ref::reinhard), 1e-7},
        {"reinhard_extended", R"({"operator": "reinhard_extended", "white": 6})",
         [](const Vec3& c) {
             return Vec3{ref::reinhard_extended(c[0], 6), ref::reinhard_extended(c[1], 6),
                         ref::reinhard_extended(c[2], 6)};
         },
         1e-7},
        {"aces", R"({"operator": "aces"})",
         [](const Vec3& c) {
             Vec3 o;
             ref::aces_fitted(c.data(), o.data());
             return o;
         },
         // -0.000090537 + ... cancels near 0: ~1e-3 / 0.238 * 2^-24 per term, ~1e-6 seen.
         4e-6},
        {"hable", R"({"operator": "hable"})", per_channel(ref::hable),
         // (x(Ax+CB)+DE)/(x(Ax+B)+DF) - E/F cancels to 0 at x = 0: ~2^-24 * 0.067 / 0.16.
         2e-6},
        {"pbr_neutral", R"({"operator": "pbr_neutral"})", ref::pbr_neutral, 1e-6},
        // log2 (1 ulp of 16.5 stops) through a polynomial whose terms reach 40: a few 1e-6.
        {"agx", R"({"operator": "agx"})", ref::agx, 2e-5},
    };
}

class Tonemap : public test::VulkanTest {};

TEST_F(Tonemap, EveryOperatorMatchesItsClosedFormFrom0To65504) {
    std::vector<double> values;
    const Image in = tonemap_ramp(values);
    for (const Operator& op : operators()) {
        SCOPED_TRACE(op.name);
        const test::GraphRun run = test::run_graph(*ctx, *shaders, one_pass("tonemap", op.params),
                                                   in, {"scene.color.sanitized"});
        const Image out = run.output();
        // The reference sees exactly what the pass read: the sanitiser's RGBA16F copy.
        const Image stored = run.image("scene.color.sanitized");
        ASSERT_EQ(out.width, in.width);
        double max_abs = 0, max_excess = 0;
        for (uint32_t y = 0; y < in.height; ++y)
            for (uint32_t x = 0; x < in.width; ++x) {
                const float* i = stored.at(x, y);
                const Vec3 expect = op.ref({i[0], i[1], i[2]});
                for (int c = 0; c < 3; ++c) {
                    const double got = out.at(x, y)[c];
                    ASSERT_TRUE(std::isfinite(got)) << "x=" << x << " y=" << y;
                    ASSERT_GE(got, 0.0);
                    ASSERT_LE(got, 1.0);
                    // The RGBA16F output costs up to one fp16 ulp (2^-10 relative: Vulkan
                    // allows round-toward-zero and lavapipe uses it; 2^-24 in the subnormal
                    // range), fp32 evaluation ~1e-6 relative, plus the operator's allowance.
                    const double tol =
                        test::half_ulp(expect[c]) + 1e-6 * std::abs(expect[c]) + op.abs_tol;
                    const double err = std::abs(got - expect[c]);
                    max_abs = std::max(max_abs, err);
                    max_excess = std::max(max_excess, err / tol);
                    EXPECT_LE(err, tol) << "in=" << i[c] << " c=" << c << " row " << y << ": got "
                                        << got << ", fp64 " << expect[c];
                }
            }
        // The top of the ramp reaches the fp16 maximum and 1e4 unchanged by the sanitiser.
        EXPECT_EQ(stored.at(2, 0)[0], 65504.0f);
        EXPECT_NEAR(stored.at(1, 0)[0], 1e4, 8.0);
        std::printf("[ tonemap  ] %-18s max |err| %.3g, max err/tolerance %.3f\n", op.name.c_str(),
                    max_abs, max_excess);
    }
}

TEST_F(Tonemap, AgxAtGreyAndThePrimaries) {
    // The reference derives sRGB↔Rec.2020 from the BT.709/BT.2020 chromaticities and the
    // outset by inverting Blender's outset-inverse, so wrong shader literals show here, at
    // grey and at saturated primaries. Sensitivity (tried): one matrix entry off by 1e-3
    // fails; three.js's 4-digit roundings of the same matrices (< 5e-5) stay inside.
    Image in(4, 1, 4, 1.0f);
    const float cols[4][3] = {{0.18f, 0.18f, 0.18f}, {4, 0, 0}, {0, 4, 0}, {0, 0, 4}};
    for (uint32_t x = 0; x < 4; ++x)
        for (int c = 0; c < 3; ++c)
            in.at(x, 0)[c] = cols[x][c];
    const test::GraphRun run =
        test::run_graph(*ctx, *shaders, one_pass("tonemap", R"({"operator": "agx"})"), in,
                        {"scene.color.sanitized"});
    const Image out = run.output(), stored = run.image("scene.color.sanitized");
    for (uint32_t x = 0; x < 4; ++x) {
        const float* s = stored.at(x, 0);
        const Vec3 e = ref::agx({s[0], s[1], s[2]});
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(out.at(x, 0)[c], e[c], test::half_ulp(e[c]) + 2e-5)
                << "pixel " << x << " channel " << c;
    }
    // Middle grey stays grey (the matrices preserve white) and lands near AgX's documented
    // pivot: 0.18 → sigmoid ≈ 0.18^(1/2.4) (EaryChow's y_pivot), decoded by 2.2 → ≈ 0.21.
    EXPECT_NEAR(out.at(0, 0)[0], out.at(0, 0)[1], 1e-3);
    EXPECT_NEAR(out.at(0, 0)[1], out.at(0, 0)[2], 1e-3);
    EXPECT_NEAR(out.at(0, 0)[1], std::pow(std::pow(0.18, 1 / 2.4), 2.2), 0.02);
}

// ---- gamma --------------------------------------------------------------------------------

class Gamma : public test::VulkanTest {};

Image codes_image(const std::function<double(int)>& f) {
    Image img(256, 1, 4, 1.0f);
    for (int code = 0; code < 256; ++code)
        for (int c = 0; c < 3; ++c)
            img.at(code, 0)[c] = float(f(code));
    return img;
}

TEST_F(Gamma, SrgbEncodeOfEveryDecodedCodeGivesTheCodeBack) {
    const Image in = codes_image([](int code) { return ref::srgb_decode(code / 255.0); });
    const test::GraphRun run = test::run_graph(
        *ctx, *shaders, one_pass("gamma", R"({"curve": "srgb"})"), in, {"scene.color.sanitized"});
    const Image out = run.output(), stored = run.image("scene.color.sanitized");
    double max_err = 0, max_codes = 0;
    for (int code = 0; code < 256; ++code) {
        const double got = out.at(code, 0)[1];
        // Encoding is fp32 in, fp32 out: against fp64 of the same stored input it agrees to
        // pow()'s fp32 accuracy; 1e-5 leaves ~80 ulps at 1.
        const double expect = ref::srgb_encode(stored.at(code, 0)[1]);
        max_err = std::max(max_err, std::abs(got - expect));
        max_codes = std::max(max_codes, std::abs(got * 255.0 - code));
        EXPECT_NEAR(got, expect, 1e-5) << "code " << code;
        // The fp16 input costs at most one ulp (2^-10 relative), about 0.1 code after
        // encoding: every code must round back to itself.
        EXPECT_EQ(std::lround(got * 255.0), code) << "code " << code;
    }
    std::printf("[ gamma    ] srgb encode: max |GPU - fp64| %.3g; decode(code/255) → fp16 → "
                "encode: max %.3g codes off\n",
                max_err, max_codes);
}

TEST_F(Gamma, SrgbDecodeAndRoundTripOverEvery8BitCode) {
    const Image in = codes_image([](int code) { return code / 255.0; });
    const test::GraphRun run = test::run_graph(
        *ctx, *shaders, one_pass("gamma", R"({"curve": "srgb", "direction": "decode"})"), in,
        {"scene.color.sanitized"});
    const Image dec = run.output(), stored = run.image("scene.color.sanitized");
    double max_ulps = 0, max_abs_exact = 0;
    for (int code = 0; code < 256; ++code) {
        const double got = dec.at(code, 0)[0];
        // Decoding writes the linear pipeline's RGBA16F: up to one fp16 ulp from the output
        // rounding (plus fp32 pow, ~1e-7 relative). So 1e-4 absolute cannot hold near 1
        // (an fp16 ulp under 1.0 is 4.9e-4): the check is in ulps of the result.
        const double expect = ref::srgb_decode(stored.at(code, 0)[0]);
        const double ulps = std::abs(got - expect) / test::half_ulp(expect);
        max_ulps = std::max(max_ulps, ulps);
        max_abs_exact = std::max(max_abs_exact, std::abs(got - ref::srgb_decode(code / 255.0)));
        EXPECT_LE(ulps, 1.0 + 1e-3) << "code " << code << ": " << got << " vs " << expect;
    }
    std::printf("[ gamma    ] srgb decode: max %.3g fp16 ulps from fp64 of the stored input; "
                "max |err| vs decode(code/255) %.3g (input and output in fp16)\n",
                max_ulps, max_abs_exact);

    // decode → encode in one graph: every code comes back.
    const std::string both = R"({"version": "1.0", "passes": [
        {"id": "lin", "type": "gamma", "inputs": {"color": "scene.color"},
         "params": {"direction": "decode"}},
        {"id": "enc", "type": "gamma", "inputs": {"color": "lin.color"}}],
        "outputs": {"final": "enc.color"}})";
    const Image rt = test::run_graph(*ctx, *shaders, both, in).output();
    double max_codes = 0;
    for (int code = 0; code < 256; ++code) {
        max_codes = std::max(max_codes, std::abs(rt.at(code, 0)[2] * 255.0 - code));
        EXPECT_EQ(std::lround(rt.at(code, 0)[2] * 255.0), code);
    }
    std::printf("[ gamma    ] srgb decode→encode on the GPU: max error %.3g codes\n", max_codes);
}

TEST_F(Gamma, PowerCurveBothWays) {
    const Image in = codes_image([](int code) { return code / 255.0; });
    double max_enc = 0, max_dec_ulps = 0;
    for (double g : {1.8, 2.2, 2.6}) {
        const std::string gs = std::to_string(g);
        const test::GraphRun enc_run = test::run_graph(
            *ctx, *shaders, one_pass("gamma", R"({"curve": "power", "gamma": )" + gs + "}"), in,
            {"scene.color.sanitized"});
        const Image enc = enc_run.output(), stored = enc_run.image("scene.color.sanitized");
        const Image dec =
            test::run_graph(*ctx, *shaders,
                            one_pass("gamma", R"({"curve": "power", "direction": "decode", )"
                                              R"("gamma": )" +
                                                  gs + "}"),
                            in)
                .output();
        for (int code = 0; code < 256; ++code) {
            const double x = stored.at(code, 0)[0];
            // fp32 output: pow() accuracy; 1e-5 is ~80 ulps at 1.
            const double e = ref::power_encode(x, g);
            max_enc = std::max(max_enc, std::abs(enc.at(code, 0)[0] - e));
            EXPECT_NEAR(enc.at(code, 0)[0], e, 1e-5) << code;
            // fp16 output: one ulp, as for sRGB.
            const double d = ref::power_decode(x, g);
            const double ulps = std::abs(dec.at(code, 0)[0] - d) / test::half_ulp(d);
            max_dec_ulps = std::max(max_dec_ulps, ulps);
            EXPECT_LE(ulps, 1.0 + 1e-3) << code;
        }
    }
    std::printf("[ gamma    ] power 1.8/2.2/2.6: encode max |err| %.3g, decode max %.3g ulps\n",
                max_enc, max_dec_ulps);
}

} // namespace
} // namespace ag
