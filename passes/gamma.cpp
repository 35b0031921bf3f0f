// gamma: display encoding (or decoding of sRGB-encoded inputs).
#include "engine/nodes/node.h"

namespace ag::nodes {

NodeType gamma_node() {
    NodeType t;
    t.name = "gamma";
    t.doc = "Gamma correction: exact piecewise sRGB (IEC 61966-2-1) or a pure power curve.";
    t.inputs = {{"color", "display-referred linear colour"}};
    t.outputs = {{"color", "display-encoded colour (fp32, so 8-bit quantisation happens once)"}};
    t.params = {
        choice("curve", "srgb", {{"srgb", "CURVE=0"}, {"power", "CURVE=1"}},
               "srgb: the exact piecewise curve; power: x^(1/gamma)"),
        number("gamma", 2.2, {0.1, 10}, "", "exponent of the power curve"),
        choice("direction", "encode", {{"encode", ""}, {"decode", "DECODE"}},
               "encode: linear → display; decode: display-encoded input → linear"),
    };
    t.build = [](BuildContext& ctx) {
        const std::vector<std::string> defines = ctx.defines_of({"curve", "direction"});
        const bool decode = ctx.params.text("direction") == "decode";
        const float gamma = float(ctx.params.number("gamma"));
        ctx.outputs["color"] =
            ctx.pointwise("gamma.comp", ctx.input("color"), defines, graph::push_bytes(gamma),
                          decode ? graph::Format::RGBA16F : graph::Format::RGBA32F, "gamma");
    };
    return t;
}

} // namespace ag::nodes
