// chromatic_aberration: per-channel radial offsets (the lecture), or an N-tap spectral line.
#include "engine/nodes/node.h"

namespace ag::nodes {

namespace {
struct CaPush {
    float center[2];
    float strength;
};
} // namespace

NodeType chromatic_aberration_node() {
    NodeType t;
    t.name = "chromatic_aberration";
    t.doc = "Chromatic aberration: red, green and blue read at slightly different distances "
            "from the centre (the lecture), or a spectral line of taps; the centre stays put.";
    t.inputs = {{"color", "linear colour"}};
    t.outputs = {{"color", "colour with lateral chromatic aberration"}};
    t.params = {
        choice(
            "mode", "radial", {{"radial", ""}, {"spectral", ""}},
            "radial: one bilinear tap per channel, at (1 + k strength) times the distance from the "
            "centre, k = +1 red, 0 green, -1 blue; spectral: `taps` taps along the radial line, "
            "blended by a blue-green-red ramp whose weights sum to 1 per channel"),
        number(
            "strength", 0.006, {-0.2, 0.2}, "",
            "relative change of the sampling distance from the centre (a fraction of the image: at "
            "the edge, half the image from the centre, red and blue move by strength/2 of it)"),
        integer("taps", 7, {3, 32}, "", "spectral: number of taps"),
        number("center_x", 0.5, {0, 1}, "", "fixed point, fraction of the width"),
        number("center_y", 0.5, {0, 1}, "", "fixed point, fraction of the height"),
        choice(
            "sampling", "texel", {{"texel", ""}, {"bilinear", ""}},
            "texel: bilinear filtering by hand from four texel loads (exact fp32 weights; faster "
            "on "
            "lavapipe up to ~10 taps); bilinear: a linear sampler per tap (fewer fetches: faster "
            "for many spectral taps, and on GPUs)"),
    };
    t.build = [](BuildContext& ctx) {
        const Params& p = ctx.params;
        const graph::ResourceId src = ctx.input("color");
        const graph::ResourceId out = ctx.image_like("color", src);
        const CaPush push{{float(p.number("center_x")), float(p.number("center_y"))},
                          float(p.number("strength"))};
        const bool bilinear = p.text("sampling") == "bilinear";
        std::vector<std::string> defines = {std::string("BILINEAR=") + (bilinear ? "1" : "0")};
        if (p.text("mode") == "spectral")
            defines.push_back("TAPS=" + std::to_string(p.integer("taps")));
        ctx.compute("", {.shader = "chromatic_aberration.comp",
                         .defines = std::move(defines),
                         .uses = {{graph::kPointwiseIn, src,
                                   bilinear ? graph::Usage::Sampled : graph::Usage::StorageRead, 0,
                                   1, graph::Filter::Linear},
                                  {graph::kPointwiseOut, out, graph::Usage::StorageWrite}},
                         .push = graph::push_bytes(push),
                         .cover = out,
                         // a gather: it may begin a fused chain
                         .pointwise = "head_chromatic_aberration"});
        ctx.outputs["color"] = out;
    };
    return t;
}

} // namespace ag::nodes
