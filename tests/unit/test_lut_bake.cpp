// The colour-LUT bake (engine/graph/lut_bake.h): a baked tonemap -> grade -> gamma chain
// against its fp64 reference (blacks, 65504, NaN, Inf), which runs of a chain bake, the
// measure that turns an inaccurate bake down (ACES -> sRGB, the default graph's tail), the
// plan dump, and --lut-bake.
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/lut_bake.h"
#include "engine/pipeline.h"
#include "support/grade_reference.h"
#include "support/reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>

namespace ag {
namespace {

// A chain from scene.color through `passes` ({type, params}), ids n0, n1, ..., output "o".
std::string chain(const std::vector<std::pair<std::string, std::string>>& passes) {
    std::string body, prev = "scene.color";
    for (size_t i = 0; i < passes.size(); ++i) {
        const std::string id = "n" + std::to_string(i);
        body += std::string(body.empty() ? "" : ",\n") + R"({"id": ")" + id + R"(", "type": ")" +
                passes[i].first + R"(", "inputs": {"color": ")" + prev + R"("}, "params": )" +
                passes[i].second + "}";
        prev = id + ".color";
    }
    return R"({"version": "1.0", "passes": [)" + body + R"(], "outputs": {"o": ")" + prev + "\"}}";
}

// Per-channel curves that stay below 1, so the chain is smooth over the shaper's domain and
// bakes within a code. A clip bends the curve inside a lattice cell, measured as several
// codes (AnInaccurateBakeIsTurnedDown): ACES mixes channels and clips each at 0 (a
// saturated colour's clipped channel, which the sRGB toe's slope of 12.92 magnifies), and a
// grade whose contrast pushes values above 1 meets the encode's clip at 1 (3 codes).
const std::pair<std::string, std::string> kReinhard = {"tonemap", R"({"operator": "reinhard"})"};
const std::pair<std::string, std::string> kAces = {"tonemap", R"({"operator": "aces"})"};
const std::pair<std::string, std::string> kGrade = {
    "color_grade", R"({"slope_r": 0.9, "offset_b": 0.01, "power_g": 1.1})"};
const std::pair<std::string, std::string> kContrast = {"color_grade", R"({"contrast": 1.3})"};
const std::pair<std::string, std::string> kSrgb = {"gamma", R"({"curve": "srgb"})"};
const std::pair<std::string, std::string> kVignette = {"vignette", R"({"intensity": 0.6})"};

// 64 x 64: a log ramp 2^-14 .. 2^16 in eight hues, then rows of blacks, linear [0, 1]
// greys, the fp16 maximum, NaN, +-Inf and negatives in every channel position.
Image sweep() {
    Image img(64, 64, 4, 0.75f);
    const float hues[8][3] = {{1, 1, 1}, {1, 0.5f, 0.1f}, {0.05f, 1, 0.3f}, {0.2f, 0.1f, 1},
                              {1, 0, 0}, {0, 1, 0},       {0, 0, 1},        {0.9f, 0.8f, 0.02f}};
    for (uint32_t y = 0; y < 48; ++y)
        for (uint32_t x = 0; x < 64; ++x) {
            const float v = std::exp2(-14.0f + 30.0f * float(x + 64 * (y % 6)) / 383.0f);
            for (int c = 0; c < 3; ++c)
                img.at(x, y)[c] = v * hues[y / 6][c];
        }
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float hard[] = {0, 1e-7f, 65504, 65505, 1e9f, inf, -inf, nan, -1, -65504};
    for (uint32_t y = 48; y < 64; ++y)
        for (uint32_t x = 0; x < 64; ++x) {
            float* p = img.at(x, y);
            if (y < 52) { // greys and primaries, linear [0, 1]
                const float v = float(x + 64 * (y - 48)) / 255.0f;
                p[0] = v, p[1] = y == 49 ? 0 : v, p[2] = y == 50 ? 0 : v;
            } else {
                p[0] = hard[x % 10], p[1] = hard[(x / 10 + y) % 10], p[2] = hard[(x + y) % 10];
            }
        }
    return img;
}

// The sweep's size, colour only.
const config::SceneInfo kScene{.width = 64, .height = 64};

graph::Plan plan_of(const std::string& json, const graph::CompileOptions& options = {}) {
    return plan_for(config::parse(json, "g.json"), kScene, options);
}

// A measure that finds every candidate `error` codes off (max; mean a tenth of it).
std::function<std::pair<double, double>(const std::vector<graph::Pass>&, uint32_t)>
any_error(double error) {
    return [error](const std::vector<graph::Pass>&, uint32_t) {
        return std::pair<double, double>{error, error / 10};
    };
}

// The members' indices each bake covers, in order.
std::vector<std::pair<size_t, size_t>> runs(const graph::Plan& plan) {
    std::vector<std::pair<size_t, size_t>> r;
    for (const graph::FusedGroup& f : plan.fused)
        for (const graph::LutBake& b : f.bakes)
            r.push_back({b.first, b.count});
    return r;
}

class LutBake : public test::VulkanTest {
  protected:
    Image run(const std::string& json, bool bake, graph::Plan* plan = nullptr) {
        const Image in = sweep();
        Pipeline p(*ctx, *shaders, config::parse(json, "g.json"), kScene, {.lut_bake = bake});
        p.run(FrameInputs{in, {}, {}});
        if (plan) *plan = p.plan();
        return p.output("o");
    }
};

// The fp64 truth of tonemap (Reinhard) -> the grade above -> sRGB: NaN -> 0, +-Inf ->
// +-65504, negatives -> 0 first, as the tone curve does (tests/support/reference.h).
std::array<double, 3> reference(const float* in) {
    double y[3];
    for (int c = 0; c < 3; ++c)
        y[c] = ref::sanitize(in[c]) / (1 + ref::sanitize(in[c])); // Reinhard 2002, eq. 3
    ref::grade::Cdl g;
    g.slope = {0.9, 1, 1}, g.offset = {0, 0, 0.01}, g.power = {1, 1.1, 1};
    const ref::grade::Rgb graded = ref::grade::analytic({y[0], y[1], y[2]}, g);
    return {ref::srgb_encode(graded[0]), ref::srgb_encode(graded[1]), ref::srgb_encode(graded[2])};
}

// The baked chain is within one 8-bit code of the fp64 truth everywhere, the hard cases
// included (the exact fp32 chain is within 1e-5 of it, so the code is the bake's), and
// matches the unbaked chain's handling of NaN, Inf and 65504 to the same code.
TEST_F(LutBake, TonemapGradeGammaIsWithinOneCodeOfTheFp64Reference) {
    const std::string json = chain({kReinhard, kGrade, kSrgb});
    graph::Plan plan;
    const Image baked = run(json, true, &plan), exact = run(json, false);
    ASSERT_EQ(runs(plan), (std::vector<std::pair<size_t, size_t>>{{0, 3}}));
    const graph::LutBake& b = plan.fused[0].bakes[0];
    EXPECT_GT(b.mean_code_error, 0); // measured on this device
    EXPECT_LE(b.max_code_error, graph::kMaxBakeCodeError);
    const Image in = sweep();
    double worst = 0, worst_exact = 0, sum = 0;
    for (uint32_t y = 0; y < in.height; ++y)
        for (uint32_t x = 0; x < in.width; ++x) {
            const std::array<double, 3> r = reference(in.at(x, y));
            for (int c = 0; c < 3; ++c) {
                const double e = 255 * std::abs(baked.at(x, y)[c] - r[c]);
                ASSERT_TRUE(std::isfinite(baked.at(x, y)[c])) << x << "," << y;
                worst = std::max(worst, e), sum += e;
                worst_exact = std::max(worst_exact, 255 * std::abs(exact.at(x, y)[c] - r[c]));
                if (y >= 52) { // the hard cases: as the unbaked chain
                    EXPECT_LE(255 * std::abs(baked.at(x, y)[c] - exact.at(x, y)[c]), 1.0)
                        << "input " << in.at(x, y)[0] << "," << in.at(x, y)[1] << ","
                        << in.at(x, y)[2];
                }
            }
            EXPECT_EQ(baked.at(x, y)[3], in.at(x, y)[3]); // alpha passes through
        }
    std::printf("baked vs fp64: max %.3f mean %.4f codes (exact fp32 chain: max %.4f); "
                "measured at compile: max %.3f mean %.4f\n",
                worst, sum / (3.0 * in.pixel_count()), worst_exact, b.max_code_error,
                b.mean_code_error);
    EXPECT_LE(worst, 1.0);
    EXPECT_LE(worst_exact, 0.1); // fp32 pow and exp2 in the shaders: ~1e-4 relative
}

// A member that is not bakeable (vignette reads the position; exposure does not clear NaN
// first, so a NaN is not what the shaper makes of it) splits the chain: each pure run of
// two or more bakes on its own, the others keep their calls, and a run may not end on a
// member whose output is HDR (the grade), so tonemap -> grade before a vignette stays
// exact. (A grade -> sRGB run is measured off by 7 codes: its saturation of 1, l + (x - l),
// cancels in fp32 under a luma of 10^4, differently at each lattice point.) Pixels: within a code
// of the exact chain per baked run.
TEST_F(LutBake, ANonBakeableMemberInTheMiddleBakesOnlyThePureRuns) {
    const std::pair<std::string, std::string> fixed = {
        "exposure", R"({"mode": "fixed", "compensation_ev": -1})"};
    const std::string json = chain({fixed, kReinhard, kSrgb, kVignette, kReinhard, kSrgb});
    const graph::Plan unmeasured =
        plan_of(json, {.lut_bake = true, .lut_bake_measure = any_error(0)});
    ASSERT_EQ(unmeasured.fused.size(), 1u);
    EXPECT_EQ(runs(unmeasured), (std::vector<std::pair<size_t, size_t>>{{1, 2}, {4, 2}}));
    const std::string& src = unmeasured.graph.passes()[unmeasured.fused[0].pass].compute()->source;
    EXPECT_NE(src.find("c = ag_stage3(c, p, size, ag_pw_pc.s3);"), std::string::npos);
    EXPECT_NE(src.find("c = ag_stage0(c, p, size, ag_pw_pc.s0);"), std::string::npos);
    for (int k : {1, 2, 4, 5})
        EXPECT_EQ(src.find("c = ag_stage" + std::to_string(k) + "("), std::string::npos) << k;
    EXPECT_NE(src.find("ag_lut_apply0(c.rgb)"), std::string::npos);
    EXPECT_NE(src.find("ag_lut_apply1(c.rgb)"), std::string::npos);
    // Trimmed to a run of one: no bake.
    EXPECT_TRUE(runs(plan_of(chain({kAces, kGrade, kVignette}),
                             {.lut_bake = true, .lut_bake_measure = any_error(0)}))
                    .empty());

    graph::Plan plan;
    const Image baked = run(json, true, &plan), exact = run(json, false);
    EXPECT_EQ(runs(plan), runs(unmeasured));
    double worst = 0;
    for (size_t i = 0; i < baked.data.size(); ++i)
        if (i % 4 != 3) worst = std::max(worst, 255.0 * std::abs(baked.data[i] - exact.data[i]));
    std::printf("two baked runs around a vignette vs exact: max %.3f codes\n", worst);
    // The first run's code of error passes the vignette (a scale <= 1) and the second run
    // (sRGB decode-encode of a saturation: slopes near 1) into the second's own code.
    EXPECT_LE(worst, 2.0);
}

// A bake that the measure finds beyond a code is not taken: ACES -> sRGB (default.json's
// tail) and a contrast into sRGB's clip at 1, whose clips bend inside lattice cells (see
// kReinhard), and x^(1/10), which rises by half its range over the first lattice cell.
// Their pixels are then the exact chain's, bit for bit.
TEST_F(LutBake, AnInaccurateBakeIsTurnedDown) {
    for (const std::string& json :
         {chain({kAces, kSrgb}), chain({kReinhard, kContrast, kSrgb}),
          chain({kReinhard, {"gamma", R"({"curve": "power", "gamma": 10})"}})}) {
        ASSERT_EQ(runs(plan_of(json, {.lut_bake = true, .lut_bake_measure = any_error(0)})).size(),
                  1u); // a candidate
        graph::Plan plan;
        const Image a = run(json, true, &plan), b = run(json, false);
        ASSERT_EQ(plan.fused.size(), 1u);
        EXPECT_TRUE(plan.fused[0].bakes.empty()) << json;
        EXPECT_EQ(a.data, b.data);
    }
}

TEST(LutBakePlan, TheMeasureDecidesAndSeesTheRun) {
    const std::string json = chain({kAces, kGrade, kSrgb});
    std::vector<std::string> seen;
    auto measure = [&](double error) {
        return [&seen, error](const std::vector<graph::Pass>& run, uint32_t size) {
            seen.clear();
            for (const graph::Pass& p : run)
                seen.push_back(p.compute()->pointwise);
            EXPECT_EQ(size, graph::kLutSize);
            return std::pair<double, double>{error, error / 10};
        };
    };
    const graph::Plan taken = plan_of(json, {.lut_bake = true, .lut_bake_measure = measure(0.9)});
    EXPECT_EQ(seen, (std::vector<std::string>{"tonemap", "color_grade", "gamma"}));
    ASSERT_EQ(runs(taken).size(), 1u);
    EXPECT_DOUBLE_EQ(taken.fused[0].bakes[0].max_code_error, 0.9);
    EXPECT_TRUE(runs(plan_of(json, {.lut_bake = true, .lut_bake_measure = measure(1.1)})).empty());
    EXPECT_TRUE(
        runs(plan_of(json, {.lut_bake = true,
                            .lut_bake_measure = measure(std::numeric_limits<double>::quiet_NaN())}))
            .empty());
}

// The dump names the bake, its members, its LUT and error; --lut-bake off (lut_bake =
// false), --no-fusion and a plan without a measure (no device) leave none.
TEST(LutBakePlan, PlanDumpShowsTheBakeAndTheOptionTurnsItOff) {
    const std::string json = chain({kAces, kGrade, kSrgb});
    const graph::CompileOptions measured{.lut_bake = true, .lut_bake_measure = any_error(0.5)};
    const std::string text = graph::dump_text(plan_of(json, measured));
    EXPECT_NE(text.find("baked: n0+n1+n2.bake = n0 n1 n2; 65^3 LUT n0+n1+n2.lut, error max 0.50 "
                        "mean 0.05 codes"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("n0+n1+n2.lut: rgba16f 4225x65"), std::string::npos);
    EXPECT_NE(text.find("(lut_bake.comp)"), std::string::npos);
    EXPECT_NE(graph::dump_json(plan_of(json, measured)).find("\"bakes\""), std::string::npos);
    graph::CompileOptions off = measured;
    off.lut_bake = false;
    EXPECT_TRUE(runs(plan_of(json, off)).empty());
    EXPECT_EQ(graph::dump_text(plan_of(json, off)).find("baked:"), std::string::npos);
    graph::CompileOptions unfused = measured;
    unfused.fusion = false;
    EXPECT_TRUE(runs(plan_of(json, unfused)).empty());
    EXPECT_TRUE(runs(plan_of(json)).empty());
}

// The C++ shaper and its inverse (the probe's points) agree and span [0, 65504].
TEST(LutBakePlan, ShaperRoundTripsOverItsDomain) {
    EXPECT_EQ(graph::lut_shaper(0), 0);
    EXPECT_DOUBLE_EQ(graph::lut_shaper(65504), 1);
    EXPECT_DOUBLE_EQ(graph::lut_shaper(std::numeric_limits<double>::infinity()), 1);
    EXPECT_EQ(graph::lut_shaper(std::numeric_limits<double>::quiet_NaN()), 0);
    EXPECT_EQ(graph::lut_shaper(-3), 0);
    for (double u = 0; u <= 1; u += 1.0 / 64)
        EXPECT_NEAR(graph::lut_shaper(graph::lut_shaper_inverse(u)), u, 1e-12);
}

} // namespace
} // namespace ag
