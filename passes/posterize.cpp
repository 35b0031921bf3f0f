// posterize: each channel rounded to a few levels (the Posterize node of Nuke and Blender's
// compositor), a display-referred look: after the tone map, before the gamma. Its body is
// shaders/include/pw_posterize.glsl; the kernel is generated from it, and it fuses.
//
// This node is also the template a new per-pixel node copies (docs/architecture.md, "Adding
// a node"): this file, its body, its test and its fp64 reference are all it takes.
#include "engine/nodes/node.h"

namespace ag::nodes {

NodeType posterize_node() {
    NodeType t;
    t.name = "posterize";
    t.doc = "Posterization: each channel clamped to [0, 1] and rounded to `levels` evenly spaced "
            "values, in linear light or in sRGB-encoded values (even steps on a display).";
    t.inputs = {{"color", "display-referred linear colour (after the tone map)"}};
    t.outputs = {{"color", "the posterized colour, alpha unchanged"}};
    t.params = {
        integer("levels", 8, {2, 256}, "", "values per channel, 0 and 1 included"),
        choice("space", "encoded", numbered("SPACE", {"linear", "encoded"}),
               "linear: steps evenly spaced in linear light; encoded: evenly spaced in "
               "sRGB-encoded values, decoded again"),
    };
    t.build = [](BuildContext& ctx) {
        const float steps = float(ctx.params.integer("levels") - 1);
        ctx.outputs["color"] =
            ctx.pointwise("", ctx.input("color"), ctx.defines_of({"space"}),
                          graph::push_bytes(steps), graph::Format::RGBA16F, "posterize");
    };
    return t;
}

} // namespace ag::nodes
