// sharpen: contrast-adaptive sharpening (after the idea of AMD FidelityFX CAS).
#include "passes/node.h"

namespace ag::nodes {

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
        ctx.outputs["color"] = ctx.pointwise("sharpen.comp", ctx.input("color"),
                                             ctx.defines_of({"input"}), graph::push_bytes(peak));
    };
    return t;
}

} // namespace ag::nodes
