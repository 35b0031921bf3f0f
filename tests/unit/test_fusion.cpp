// Fusion of pointwise chains (engine/graph/fusion.cpp): which chains fuse, what leaves the
// plan, and that a fused plan computes what the unfused one does, for every pair of
// pointwise node types and for random chains of up to eight.
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/fusion.h"
#include "engine/graph/verifier.h"
#include "engine/pipeline.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <gtest/gtest.h>
#include <random>

namespace ag {
namespace {

// Each pointwise node type, with parameters away from the identity so that every body
// does something (the colour grade's contrast and power, the grain's noise, ...).
struct Kind {
    std::string type, params;
};
const std::vector<Kind>& kinds() {
    static const std::vector<Kind> k = {
        {"exposure", R"({"mode": "fixed", "compensation_ev": 0.5})"},
        {"exposure",
         R"({"mode": "auto_average"})"}, // multi-pass: its apply step is the pointwise tail
        {"tonemap", R"({"operator": "aces"})"},
        {"vignette", R"({"intensity": 0.6})"},
        {"film_grain", R"({"intensity": 0.2, "grain_size_px": 2})"},
        {"color_grade", R"({"slope_r": 1.1, "power_g": 0.9, "saturation": 1.2, "contrast": 1.3})"},
        {"gamma", R"({"curve": "srgb"})"},
        // A gather: it may only head a chain.
        {"chromatic_aberration", R"({"strength": 0.01})"},
        // Multi-pass, ending in a pointwise composite that samples the flare image.
        {"lens_flare", R"({"threshold": 0.5, "intensity": 0.5})"},
    };
    return k;
}

// Chains from scene.color, each ending in its own output; returns the JSON config.
std::string chains_config(const std::vector<std::vector<size_t>>& chains) {
    std::string passes, outputs;
    for (size_t c = 0; c < chains.size(); ++c) {
        std::string prev = "scene.color";
        for (size_t i = 0; i < chains[c].size(); ++i) {
            const Kind& k = kinds()[chains[c][i]];
            const std::string id = "c" + std::to_string(c) + "_" + std::to_string(i);
            passes += std::string(passes.empty() ? "" : ",\n") + R"({"id": ")" + id +
                      R"(", "type": ")" + k.type + R"(", "inputs": {"color": ")" + prev +
                      R"("}, "params": )" + k.params + "}";
            prev = id + ".color";
        }
        outputs += std::string(outputs.empty() ? "" : ", ") + "\"o" + std::to_string(c) + "\": \"" +
                   prev + "\"";
    }
    return R"({"version": "1.0", "passes": [)" + passes + "], \"outputs\": {" + outputs + "}}";
}

// HDR test input: a luminance ramp over 2^-10 .. 2^7 in four hues, plus black.
Image hdr_input(uint32_t w, uint32_t h) {
    Image img(w, h, 4, 1.0f);
    const float hues[4][3] = {{1, 1, 1}, {1, 0.5f, 0.1f}, {0.05f, 1, 0.3f}, {0.2f, 0.1f, 1}};
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const float v = x == 0 ? 0.0f : std::exp2(-10.0f + 17.0f * float(x) / float(w - 1));
            for (int c = 0; c < 3; ++c)
                img.at(x, y)[c] = v * hues[(y / 4) % 4][c];
        }
    return img;
}

config::SceneInfo scene_of(const Image& img) {
    config::SceneInfo s;
    s.width = img.width;
    s.height = img.height;
    return s;
}

class Fusion : public test::VulkanTest {
  protected:
    // Runs the chains fused and unfused and compares every output. The unfused plan
    // rounds each intermediate to RGBA16F (half an ulp, 2^-11 relative to each channel);
    // the fused kernel keeps fp32 between stages. The bodies mix channels (saturation
    // around luma, ACES's matrices), so a channel's rounding reaches the others: the error
    // is bounded relative to the pixel's largest channel m, not the channel itself (a small
    // blue under saturation 1.2 is a difference of two larger terms). A later stage scales
    // an error by at most its derivative, under 2 for these bodies (contrast 1.3, sRGB's
    // 1/2.4 power), and the final store may land one ulp (2^-10) apart: the allowance is
    // (2 * stages * 2^-11 + 2^-10) m + 2^-14 (fp16's smallest normal, for values near 0).
    // shot_frame: the frames' FrameInputs::shot_frame (film grain's noise frame).
    void expect_fused_equal(const std::vector<std::vector<size_t>>& chains, size_t min_groups,
                            uint32_t shot_frame = 0) {
        const config::GraphConfig cfg = config::parse(chains_config(chains), "chains.json");
        const Image in = hdr_input(64, 48);
        // Fusion's exactness, so without the LUT bake (a bounded approximation of its own,
        // tests/unit/test_lut_bake.cpp).
        Pipeline fused(*ctx, *shaders, cfg, scene_of(in), {.fusion = true, .lut_bake = false});
        Pipeline plain(*ctx, *shaders, cfg, scene_of(in), {.fusion = false});
        EXPECT_GE(fused.plan().fused.size(), min_groups);
        // No chain continues into a gather.
        for (const graph::FusedGroup& f : fused.plan().fused)
            for (size_t i = 1; i < f.members.size(); ++i)
                EXPECT_NE(fused.plan().graph.passes()[f.members[i]].compute()->pointwise.rfind(
                              "head_", 0),
                          0u);
        EXPECT_TRUE(plain.plan().fused.empty());
        EXPECT_LT(fused.plan().steps.size(), plain.plan().steps.size());
        EXPECT_TRUE(graph::verify(fused.plan()).empty());
        // Fusion never adds image memory; long chains add their parameter buffers.
        uint64_t param_bytes = 0;
        for (const graph::FusedGroup& f : fused.plan().fused)
            param_bytes += f.param_bytes.size();
        EXPECT_LE(fused.plan().transient_bytes(), plain.plan().transient_bytes() + param_bytes);
        FrameInputs frame{in, {}, {}};
        frame.shot_frame = shot_frame;
        fused.run(frame);
        plain.run(frame);
        double worst = 0; // of error / allowance
        for (size_t c = 0; c < chains.size(); ++c) {
            const std::string o = "o" + std::to_string(c);
            const Image a = fused.output(o), b = plain.output(o);
            ASSERT_EQ(a.width, b.width);
            const double stages = double(chains[c].size());
            for (uint32_t y = 0; y < a.height; ++y)
                for (uint32_t x = 0; x < a.width; ++x)
                    for (int ch = 0; ch < 3; ++ch) {
                        const double u = a.at(x, y)[ch], v = b.at(x, y)[ch];
                        double m = 0;
                        for (int k = 0; k < 3; ++k)
                            m = std::max(m, double(std::abs(b.at(x, y)[k])));
                        const double tol =
                            (2 * stages * std::exp2(-11) + std::exp2(-10)) * m + std::exp2(-14);
                        worst = std::max(worst, std::abs(u - v) / tol);
                        if (std::abs(u - v) > tol) {
                            ADD_FAILURE() << "chain " << c << " (" << chains_config({chains[c]})
                                          << ") pixel " << x << "," << y << " channel " << ch
                                          << ": fused " << u << ", unfused " << v;
                            return;
                        }
                    }
        }
        std::printf("worst fused-vs-unfused error: %.3f of the allowance\n", worst);
    }
};

TEST_F(Fusion, EveryPairOfPointwiseTypesMatchesTheUnfusedPlan) {
    std::vector<std::vector<size_t>> pairs;
    for (size_t a = 0; a < kinds().size(); ++a)
        for (size_t b = 0; b < kinds().size(); ++b)
            pairs.push_back({a, b});
    // Every pair is one kernel, except where the second is the gather (it reads its
    // neighbours, so it cannot follow in a chain), automatic exposure or the lens flare
    // (their metering and threshold passes read the first one's output too).
    expect_fused_equal(pairs, pairs.size() - 3 * kinds().size());
}

TEST_F(Fusion, RandomChainsOfUpToEightMatchTheUnfusedPlan) {
    std::mt19937 rng(13);
    std::vector<std::vector<size_t>> chains;
    for (int c = 0; c < 12; ++c) {
        std::vector<size_t> chain(3 + rng() % 6);
        for (size_t& k : chain)
            k = rng() % kinds().size();
        chains.push_back(chain);
    }
    expect_fused_equal(chains, chains.size() / 2);
}

// The lecture's whole pointwise tail: its parameters (exposure, ACES, the CDL grade, the
// vignette, the grain, sRGB) exceed the 128 push-constant bytes, so they travel in a
// uniform buffer (lavapipe loads a storage buffer's members per lane) and the six stages
// are still one kernel, computing the unfused plan.
TEST_F(Fusion, ATailBeyondThePushConstantBudgetIsStillOneKernel) {
    const std::vector<std::vector<size_t>> tail = {{0, 2, 5, 3, 4, 6}};
    expect_fused_equal(tail, 1);
    const config::GraphConfig cfg = config::parse(chains_config(tail), "chains.json");
    Pipeline fused(*ctx, *shaders, cfg, scene_of(hdr_input(64, 48)), {.fusion = true});
    const graph::Plan& p = fused.plan();
    ASSERT_EQ(p.fused.size(), 1u);
    EXPECT_EQ(p.fused[0].members.size(), 6u);
    ASSERT_NE(p.fused[0].params, graph::kNoResource);
    EXPECT_GT(p.fused[0].param_bytes.size(), graph::kMaxFusedPushBytes);
    const graph::Pass& k = p.graph.passes()[p.fused[0].pass];
    EXPECT_TRUE(k.push_constants().empty());
    EXPECT_EQ(k.uses.back().resource, p.fused[0].params);
    EXPECT_EQ(k.uses.back().usage, graph::Usage::Uniform);
    EXPECT_NE(k.compute()->source.find("uniform AgFusedParams"), std::string::npos)
        << k.compute()->source;
}

// Film grain reads the shot frame from the frame constants (its third use): fused, each
// grain stage gets the buffer at its own binding and computes the unfused plan's grain,
// also with two grains in one kernel; and the fused kernel's grain moves with the frame.
TEST_F(Fusion, FilmGrainFusedGetsTheShotFrame) {
    const size_t tonemap = 2, grain = 4, gamma = 6;
    ASSERT_EQ(kinds()[grain].type, "film_grain");
    const std::vector<std::vector<size_t>> chains = {{grain, gamma}, {tonemap, grain, grain}};
    expect_fused_equal(chains, 2, 1001);
    const config::GraphConfig cfg = config::parse(chains_config(chains), "chains.json");
    const Image in = hdr_input(64, 48);
    Pipeline fused(*ctx, *shaders, cfg, scene_of(in), {.fusion = true});
    ASSERT_EQ(fused.plan().fused.size(), 2u);
    auto render = [&](uint32_t shot) {
        FrameInputs f{in, {}, {}};
        f.shot_frame = shot;
        fused.run(f);
        return fused.output("o1"); // tonemapped: no clipping hides the grain
    };
    const Image a = render(1001), b = render(1002);
    size_t changed = 0, lit = 0;
    for (size_t i = 0; i < a.pixel_count(); ++i) {
        if (in.data[i * 4] == 0.0f) continue; // black stays black under grain
        ++lit;
        changed += a.data[i * 4 + 1] != b.data[i * 4 + 1];
    }
    EXPECT_GT(double(changed), 0.5 * double(lit)) << "the fused grain ignores the shot frame";
}

// Plans only (no device).
graph::Plan plan_of(const std::string& json, bool fusion = true) {
    config::SceneInfo scene;
    scene.width = 64;
    scene.height = 32;
    return plan_for(config::parse(json, "g.json"), scene, {.fusion = fusion});
}

const std::string kTail = R"({"version": "1.0", "passes": [
  {"id": "ex", "type": "exposure", "inputs": {"color": "scene.color"}, "params": {"mode": "fixed"}},
  {"id": "tm", "type": "tonemap", "inputs": {"color": "ex.color"}},
  {"id": "vg", "type": "vignette", "inputs": {"color": "tm.color"}},
  {"id": "gm", "type": "gamma", "inputs": {"color": "vg.color"}}],
  "outputs": {"final": "gm.color"OUT}})";

std::string tail_with(const std::string& extra_output) {
    std::string s = kTail;
    s.replace(s.find("OUT"), 3, extra_output);
    return s;
}

std::vector<std::string> member_names(const graph::Plan& p, const graph::FusedGroup& f) {
    std::vector<std::string> names;
    for (graph::PassId m : f.members)
        names.push_back(p.graph.passes()[m].name);
    return names;
}

TEST(FusionPlan, APointwiseTailBecomesOneStepAndItsIntermediatesGetNoMemory) {
    const graph::Plan fused = plan_of(tail_with("")), plain = plan_of(tail_with(""), false);
    ASSERT_EQ(fused.fused.size(), 1u);
    EXPECT_EQ(member_names(fused, fused.fused[0]),
              (std::vector<std::string>{"ex", "tm", "vg", "gm"}));
    EXPECT_EQ(fused.steps.size(), plain.steps.size() - 3);
    for (graph::ResourceId r : fused.fused[0].intermediates)
        EXPECT_FALSE(fused.resources[r].used) << fused.graph.resource(r).name;
    EXPECT_EQ(fused.fused[0].intermediates.size(), 3u);
    EXPECT_LT(fused.transient_bytes(), plain.transient_bytes());
    EXPECT_TRUE(graph::verify(fused).empty());
    const std::string text = dump_text(fused);
    EXPECT_NE(text.find("fused: ex+tm+vg+gm = ex tm vg gm"), std::string::npos) << text;
    EXPECT_NE(text.find("tm.color: "), std::string::npos);
    EXPECT_NE(text.find("fused away"), std::string::npos);
    const auto j = nlohmann::json::parse(dump_json(fused));
    EXPECT_EQ(j["fused"][0]["members"].size(), 4u);
    EXPECT_NE(dump_dot(fused).find("fused:\\nex\\ntm\\nvg\\ngm"), std::string::npos)
        << dump_dot(fused);
}

TEST(FusionPlan, AnIntermediateThatIsAlsoAnOutputIsNotFusedAcross) {
    const graph::Plan p = plan_of(tail_with(R"(, "mid": "tm.color")"));
    ASSERT_EQ(p.fused.size(), 2u);
    EXPECT_EQ(member_names(p, p.fused[0]), (std::vector<std::string>{"ex", "tm"}));
    EXPECT_EQ(member_names(p, p.fused[1]), (std::vector<std::string>{"vg", "gm"}));
    EXPECT_TRUE(p.resources[p.graph.find_resource("tm.color")].used);
    EXPECT_TRUE(graph::verify(p).empty());
}

TEST(FusionPlan, AnIntermediateWithASecondReaderIsNotFusedAcross) {
    // fxaa reads vg.color besides gamma: vg.color must exist, so the chain ends at vg.
    const std::string json = R"({"version": "1.0", "passes": [
  {"id": "tm", "type": "tonemap", "inputs": {"color": "scene.color"}},
  {"id": "vg", "type": "vignette", "inputs": {"color": "tm.color"}},
  {"id": "gm", "type": "gamma", "inputs": {"color": "vg.color"}},
  {"id": "aa", "type": "fxaa", "inputs": {"color": "vg.color"}}],
  "outputs": {"final": "gm.color", "aa": "aa.color"}})";
    const graph::Plan p = plan_of(json);
    ASSERT_EQ(p.fused.size(), 1u);
    EXPECT_EQ(member_names(p, p.fused[0]), (std::vector<std::string>{"tm", "vg"}));
    EXPECT_TRUE(graph::verify(p).empty());
}

TEST(FusionPlan, NoFusionLeavesThePlanAsItWas) {
    const graph::Plan p = plan_of(tail_with(""), false);
    EXPECT_TRUE(p.fused.empty());
    EXPECT_FALSE(p.fusion);
    EXPECT_EQ(dump_text(p).find("fused"), std::string::npos);
}

TEST(FusionPlan, TheGeneratedKernelCallsEveryMemberInOrder) {
    const graph::Plan p = plan_of(tail_with(""));
    const std::string& src = p.graph.passes()[p.fused[0].pass].compute()->source;
    size_t at = 0;
    for (const char* call : {"ag_stage0(c", "ag_stage1(c", "ag_stage2(c", "ag_stage3(c"}) {
        const size_t next = src.find(call, at);
        ASSERT_NE(next, std::string::npos) << call << "\n" << src;
        at = next;
    }
    EXPECT_NE(src.find("#include \"pw_vignette.glsl\""), std::string::npos);
}

} // namespace
} // namespace ag
