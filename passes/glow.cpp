// glow: emissive glow in the manner of Godot's Environment glow - a weighted sum of blur
// levels (level k at 1/2^k resolution, weights level1..level7 like Godot's glow_levels),
// added or screened onto the image. It runs on the bloom pyramid (passes/bloom.cpp):
// level k's image is up^k(down^k(threshold(input))), and the accumulation weights are the
// level weights.
#include "engine/nodes/node.h"

#include <cmath>
#include <string>

namespace ag::nodes {

graph::ResourceId bloom_build_pyramid(BuildContext& ctx, std::vector<double> weights,
                                      double intensity, int blend);
std::vector<ParamSpec> bloom_common_params(double threshold_default, double intensity_default);

namespace {
constexpr int kGlowLevels = 7;
// Godot 4's defaults: levels 3 and 5 on.
constexpr double kDefaultWeights[kGlowLevels] = {0, 0, 1, 0, 1, 0, 0};
} // namespace

NodeType glow_node() {
    NodeType t;
    t.name = "glow";
    t.doc = "Emissive glow (Godot-style): a weighted sum of pyramid blur levels, additive or "
            "screen blend.";
    t.inputs = {{"color", "linear HDR colour"}};
    t.outputs = {{"color", "the input with the glow blended on"}};
    for (int k = 1; k <= kGlowLevels; ++k)
        t.params.push_back(
            number("level" + std::to_string(k), kDefaultWeights[k - 1], {0, 100}, "",
                   "weight of blur level " + std::to_string(k) + " (1/" + std::to_string(1 << k) +
                       " resolution, sigma ~ " +
                       std::to_string(int(std::sqrt(1.5 * ((1 << 2 * k) - 1)) + 0.5)) + " px)"));
    t.params.push_back(flag("normalized", false,
                            "divide the level weights by their sum (Godot's glow_normalized)"));
    t.params.push_back(
        choice("blend", "additive", {{"additive", ""}, {"screen", ""}},
               "additive: input + glow; screen: input + glow * (1 - input) below 1 "
               "(classic screen for display-range values), HDR values above 1 unchanged"));
    for (ParamSpec& p : bloom_common_params(1.0, 0.8))
        t.params.push_back(std::move(p));
    t.build = [](BuildContext& ctx) {
        std::vector<double> w(kGlowLevels);
        double sum = 0;
        for (int k = 1; k <= kGlowLevels; ++k)
            sum += w[size_t(k - 1)] = ctx.params.number("level" + std::to_string(k));
        if (ctx.params.boolean("normalized") && sum > 0)
            for (double& v : w)
                v /= sum;
        const int blend = ctx.params.text("blend") == "screen" ? 1 : 0;
        ctx.outputs["color"] =
            bloom_build_pyramid(ctx, std::move(w), ctx.params.number("intensity"), blend);
    };
    return t;
}

} // namespace ag::nodes
