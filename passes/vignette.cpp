// vignette: darkening towards the frame's edge, artistic or physical (cos^4).
#include "engine/nodes/node.h"

#include <cmath>

namespace ag::nodes {

namespace {
struct VignettePush {
    float color[4];
    float center[2];
    float scale, smooth_exp, round_exp, rounded, tan_half_fov_y;
};
} // namespace

NodeType vignette_node() {
    NodeType t;
    t.name = "vignette";
    t.doc = "Vignetting: artistic (Unity post-processing v2 style: intensity, smoothness, "
            "roundness, centre, colour) or physical (cos^4 law from the vertical field of view).";
    t.inputs = {{"color", "linear colour (HDR or display-referred)"}};
    t.outputs = {{"color", "the input multiplied by the vignette"}};
    t.params = {
        choice("mode", "artistic", {{"artistic", "MODE=0"}, {"physical", "MODE=1"}},
               "artistic: the shape parameters below; physical: cos^4 of the field angle of a "
               "rectilinear lens with vertical field of view fov_y_deg (shape parameters ignored)"),
        number("intensity", 0.45, {0, 1}, "",
               "artistic: how far in the darkening reaches (0 = none)"),
        number("smoothness", 0.2, {0.01, 1}, "", "artistic: softness of the falloff"),
        number("roundness", 1.0, {0, 1}, "",
               "artistic: 1 = elliptic (or circular if rounded), 0 = squarish"),
        flag("rounded", false,
             "artistic: circular in pixels instead of following the frame's aspect"),
        number("center_x", 0.5, {0, 1}, "", "centre, fraction of the width from the left"),
        number("center_y", 0.5, {0, 1}, "", "centre, fraction of the height from the top"),
        number("color_r", 0.0, {0, 1}, "", "artistic: colour where the vignette is complete, red"),
        number("color_g", 0.0, {0, 1}, "",
               "artistic: colour where the vignette is complete, green"),
        number("color_b", 0.0, {0, 1}, "", "artistic: colour where the vignette is complete, blue"),
        number("fov_y_deg", 60.0, {1, 179}, "deg",
               "physical: vertical field of view (horizontal from the aspect)"),
    };
    t.build = [](BuildContext& ctx) {
        const Params& p = ctx.params;
        VignettePush push{};
        push.color[0] = float(p.number("color_r"));
        push.color[1] = float(p.number("color_g"));
        push.color[2] = float(p.number("color_b"));
        push.color[3] = 1.0f;
        push.center[0] = float(p.number("center_x"));
        push.center[1] = float(p.number("center_y"));
        push.scale = float(3.0 * p.number("intensity"));
        push.smooth_exp = float(5.0 * p.number("smoothness"));
        push.round_exp = float(6.0 - 5.0 * p.number("roundness"));
        push.rounded = p.boolean("rounded") ? 1.0f : 0.0f;
        push.tan_half_fov_y =
            float(std::tan(p.number("fov_y_deg") * 3.14159265358979323846 / 360.0));
        // The defaults (roundness 1, smoothness 0.2) make both exponents exactly 1: the
        // body then skips those pow()s (about a third of the node's cost on lavapipe).
        std::vector<std::string> defines = ctx.defines_of({"mode"});
        if (push.round_exp == 1.0f) defines.push_back("ROUND_EXP_ONE");
        if (push.smooth_exp == 1.0f) defines.push_back("SMOOTH_EXP_ONE");
        ctx.outputs["color"] =
            ctx.pointwise("vignette.comp", ctx.input("color"), std::move(defines),
                          graph::push_bytes(push), graph::Format::RGBA16F, "vignette");
    };
    return t;
}

} // namespace ag::nodes
