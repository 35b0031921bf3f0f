// tonemap: HDR linear → display-referred linear [0, 1].
#include "passes/node.h"

namespace ag::nodes {

namespace {
// Order matches OPERATOR in shaders/tonemap.comp.
const std::vector<std::string> kOperators = {
    "clamp", "reinhard", "reinhard_extended", "aces", "hable", "pbr_neutral", "agx"};
} // namespace

NodeType tonemap_node() {
    NodeType t;
    t.name = "tonemap";
    t.doc = "Tone mapping operators, evaluated in fp32.";
    t.inputs = {{"color", "linear HDR colour"}};
    t.outputs = {{"color", "display-referred linear colour in [0, 1]"}};
    t.params = {
        {"operator", ParamType::Enum, "aces",
         "aces: Hill's ACES RRT+ODT fit; reinhard: x/(1+x); reinhard_extended: with a white "
         "point; hable: Uncharted 2 filmic; pbr_neutral: Khronos PBR Neutral; agx: Troy Sobotka's "
         "AgX (Blender 4 base look), decoded to linear; clamp: min(x, 1)",
         "", 0, 0, kOperators},
        {"white",
         ParamType::Number,
         4.0,
         "reinhard_extended: the input that maps to 1",
         "",
         1e-3,
         1e4,
         {}},
    };
    t.build = [](BuildContext& ctx) {
        const std::string op = ctx.params.text("operator");
        size_t index = 0;
        while (kOperators[index] != op)
            ++index;
        const float white = float(ctx.params.number("white"));
        ctx.outputs["color"] =
            ctx.pointwise("tonemap.comp", ctx.input("color"), {"OPERATOR=" + std::to_string(index)},
                          graph::push_bytes(white), graph::Format::RGBA16F, "tonemap");
    };
    return t;
}

} // namespace ag::nodes
