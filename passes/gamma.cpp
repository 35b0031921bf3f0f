// gamma: display encoding (or decoding of sRGB-encoded inputs).
#include "passes/node.h"

namespace ag::nodes {

NodeType gamma_node() {
    NodeType t;
    t.name = "gamma";
    t.doc = "Gamma correction: exact piecewise sRGB (IEC 61966-2-1) or a pure power curve.";
    t.inputs = {{"color", "display-referred linear colour"}};
    t.outputs = {{"color", "display-encoded colour (fp32, so 8-bit quantisation happens once)"}};
    t.params = {
        {"curve",
         ParamType::Enum,
         "srgb",
         "srgb: the exact piecewise curve; power: x^(1/gamma)",
         "",
         0,
         0,
         {"srgb", "power"}},
        {"gamma", ParamType::Number, 2.2, "exponent of the power curve", "", 0.1, 10, {}},
        {"direction",
         ParamType::Enum,
         "encode",
         "encode: linear → display; decode: display-encoded input → linear",
         "",
         0,
         0,
         {"encode", "decode"}},
    };
    t.build = [](BuildContext& ctx) {
        std::vector<std::string> defines = {std::string("CURVE=") +
                                            (ctx.params.text("curve") == "srgb" ? "0" : "1")};
        const bool decode = ctx.params.text("direction") == "decode";
        if (decode) defines.push_back("DECODE");
        const float gamma = float(ctx.params.number("gamma"));
        ctx.outputs["color"] =
            ctx.pointwise("gamma.comp", ctx.input("color"), defines, graph::push_bytes(gamma),
                          decode ? graph::Format::RGBA16F : graph::Format::RGBA32F, "gamma");
    };
    return t;
}

} // namespace ag::nodes
