// fxaa: FXAA 3.11-style post-process anti-aliasing on perceptual luma.
#include "engine/nodes/node.h"

namespace ag::nodes {

namespace {
struct FxaaPush {
    float edge_threshold, edge_threshold_min, subpixel;
};
std::vector<graph::PushMember> fxaa_push_members() {
    return {AG_PUSH_MEMBER(FxaaPush, edge_threshold), AG_PUSH_MEMBER(FxaaPush, edge_threshold_min),
            AG_PUSH_MEMBER(FxaaPush, subpixel)};
}
} // namespace

NodeType fxaa_node() {
    NodeType t;
    t.name = "fxaa";
    t.doc = "FXAA (after Lottes' FXAA 3.11 quality path): edge search on perceptual luma, one "
            "bilinear colour read per pixel. Expects display-referred colour in [0, 1] (after "
            "tonemap: `input` linear, the default; after gamma: `input` encoded).";
    t.inputs = {{"color", "display-referred colour in [0, 1], linear or display encoded"}};
    t.outputs = {{"color", "anti-aliased colour"}};
    t.params = {
        choice(
            "input", "linear", {{"linear", ""}, {"encoded", "ENCODED=1"}},
            "linear: display-referred linear (after tonemap), luma = sqrt(Y), colours blended in "
            "linear light; encoded: display-encoded (after gamma), luma = Y of the encoded values"),
        choice("sampling", "texel", {{"texel", ""}, {"bilinear", ""}},
               "texel: every between-texel read as the mean or mix of two texel loads (exact; "
               "about 2x "
               "faster on lavapipe); bilinear: hardware-filtered taps, as FXAA 3.11 (fewer fetches "
               "on GPUs); the same result up to the sampler's weight precision"),
        number("edge_threshold", 0.166, {0.01, 1}, "",
               "smallest local luma contrast, relative to the local maximum, treated as an edge "
               "(0.333 too little, 0.166 default, 0.125 high quality, 0.063 overkill)"),
        number("edge_threshold_min", 0.0625, {0, 1}, "",
               "smallest absolute luma contrast treated as an edge: keeps dark areas noise-free"),
        number("subpixel", 0.75, {0, 1}, "", "subpixel aliasing removal: 0 off, 1 softest"),
        flag("luma_tile", false,
             "load each 8x8 group's luma and a one-pixel apron into shared memory once, so the "
             "3x3 every pixel tests first costs no image loads; off: up to nine loads per pixel. "
             "The same image either way; off by default: on lavapipe the group's barrier and "
             "shared loads cost more than the image loads they save (docs/performance.md, fxaa)"),
    };
    t.build = [](BuildContext& ctx) {
        const Params& p = ctx.params;
        const graph::ResourceId src = ctx.input("color");
        const graph::ResourceId luma = ctx.image_like("luma", src, graph::Format::R16F);
        ctx.compute("luma", {.shader = "fxaa_luma.comp",
                             .defines = ctx.defines_of({"input"}),
                             .uses = {{"src", src, graph::Usage::StorageRead},
                                      {"dst", luma, graph::Usage::StorageWrite}},
                             .cover = luma});

        const graph::ResourceId out = ctx.image_like("color", src);
        const bool bilinear = p.text("sampling") == "bilinear";
        const graph::Usage read = bilinear ? graph::Usage::Sampled : graph::Usage::StorageRead;
        ctx.compute("",
                    {.shader = "fxaa.comp",
                     .defines = {std::string("BILINEAR=") + (bilinear ? "1" : "0"),
                                 std::string("LUMA_TILE=") + (p.boolean("luma_tile") ? "1" : "0")},
                     .uses = {{"color", src, read, 0, 1, graph::Filter::Linear},
                              {"luma", luma, read, 0, 1, graph::Filter::Linear},
                              {"dst", out, graph::Usage::StorageWrite}},
                     .push = graph::push_bytes(FxaaPush{float(p.number("edge_threshold")),
                                                        float(p.number("edge_threshold_min")),
                                                        float(p.number("subpixel"))}),
                     .push_members = fxaa_push_members(),
                     .cover = out});
        ctx.outputs["color"] = out;
    };
    return t;
}

} // namespace ag::nodes
