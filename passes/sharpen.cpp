// sharpen: contrast-adaptive sharpening (after the idea of AMD FidelityFX CAS).
#include "engine/nodes/node.h"

#include <string>

namespace ag::nodes {

namespace {
// Pixels per invocation. Measured on lavapipe at 1080p: 4x2 ~0.92x the time of 2x2 (3 loads
// a pixel instead of 4); the one-pixel kernel ~2x.
constexpr int kBlockX = 4, kBlockY = 2;
} // namespace

NodeType sharpen_node() {
    NodeType t;
    t.name = "sharpen";
    t.doc = "Contrast-adaptive sharpening (after AMD FidelityFX CAS, 2019): a cross kernel whose "
            "negative lobes shrink where the 3x3 neighbourhood nears black or white. Expects "
            "display-referred colour in [0, 1]; values above 1 are left unsharpened.";
    t.inputs = {{"color", "display-referred colour in [0, 1] (after tonemap)"}};
    t.outputs = {{"color", "sharpened colour"}};
    t.params = {
        choice(
            "input", "linear", {{"linear", "PERCEPTUAL=1"}, {"encoded", "PERCEPTUAL=0"}},
            "linear: display-referred linear (after tonemap), sharpened as sqrt(c) (gamma 2) and "
            "squared back; encoded: display-encoded (after gamma), sharpened as is"),
        number("sharpness", 0.5, {0, 1}, "",
               "0: lobes of -1/8 at full amplitude; 1: -1/5 (strongest)"),
    };
    t.build = [](BuildContext& ctx) {
        const double sharpness = ctx.params.number("sharpness");
        const float peak = float(-1.0 / (8.0 + (5.0 - 8.0) * sharpness));
        const graph::ResourceId src = ctx.input("color");
        const graph::ResourceId out = ctx.image_like("color", src);
        std::vector<std::string> defines = ctx.defines_of({"input"});
        // A kBlockX x kBlockY block of pixels per invocation (sharpen.comp): the 3x3 gathers
        // of neighbouring pixels share most taps, and lavapipe is bound by the loads.
        defines.push_back("BX=" + std::to_string(kBlockX));
        defines.push_back("BY=" + std::to_string(kBlockY));
        ctx.compute("", {.shader = "sharpen.comp",
                         .defines = std::move(defines),
                         .uses = {{"src", src, graph::Usage::StorageRead},
                                  {"dst", out, graph::Usage::StorageWrite}},
                         .push = graph::push_bytes(peak),
                         .push_members = {{"peak", 0, vk::Scalar::Float, 1}},
                         .cover = out,
                         .tile_x = 8 * kBlockX,
                         .tile_y = 8 * kBlockY});
        ctx.outputs["color"] = out;
    };
    return t;
}

} // namespace ag::nodes
