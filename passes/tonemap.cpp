// tonemap: HDR linear → display-referred linear [0, 1].
#include "engine/nodes/node.h"

namespace ag::nodes {

NodeType tonemap_node() {
    NodeType t;
    t.name = "tonemap";
    t.doc = "Tone mapping operators, evaluated in fp32.";
    t.inputs = {{"color", "linear HDR colour"}};
    t.outputs = {{"color", "display-referred linear colour in [0, 1]"}};
    t.params = {
        choice("operator", "aces",
               // Each name beside the value of OPERATOR that selects it in pw_tonemap.glsl.
               {{"clamp", "OPERATOR=0"},
                {"reinhard", "OPERATOR=1"},
                {"reinhard_extended", "OPERATOR=2"},
                {"aces", "OPERATOR=3"},
                {"hable", "OPERATOR=4"},
                {"pbr_neutral", "OPERATOR=5"},
                {"agx", "OPERATOR=6"}},
               "aces: Hill's ACES RRT+ODT fit; reinhard: x/(1+x); reinhard_extended: with a white "
               "point; hable: Uncharted 2 filmic; pbr_neutral: Khronos PBR Neutral; agx: Troy "
               "Sobotka's "
               "AgX (Blender 4 base look), decoded to linear; clamp: min(x, 1)"),
        number("white", 4.0, {1e-3, 1e4}, "", "reinhard_extended: the input that maps to 1"),
    };
    t.build = [](BuildContext& ctx) {
        const float white = float(ctx.params.number("white"));
        ctx.outputs["color"] =
            ctx.pointwise("tonemap.comp", ctx.input("color"), ctx.defines_of({"operator"}),
                          graph::push_bytes(white), graph::Format::RGBA16F, "tonemap");
    };
    return t;
}

} // namespace ag::nodes
