// vignette: darkening towards the frame's edge, artistic or physical (cos^4).
#include "passes/node.h"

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
    auto number = [](std::string name, double def, std::string doc, std::string unit, double lo,
                     double hi) {
        return ParamSpec{
            std::move(name), ParamType::Number, def, std::move(doc), std::move(unit), lo, hi, {}};
    };
    t.params = {
        {"mode",
         ParamType::Enum,
         "artistic",
         "artistic: the shape parameters below; physical: cos^4 of the field angle of a "
         "rectilinear lens with vertical field of view fov_y_deg (shape parameters ignored)",
         "",
         0,
         0,
         {"artistic", "physical"}},
        number("intensity", 0.45, "artistic: how far in the darkening reaches (0 = none)", "", 0,
               1),
        number("smoothness", 0.2, "artistic: softness of the falloff", "", 0.01, 1),
        number("roundness", 1.0, "artistic: 1 = elliptic (or circular if rounded), 0 = squarish",
               "", 0, 1),
        {"rounded",
         ParamType::Boolean,
         false,
         "artistic: circular in pixels instead of following the frame's aspect",
         "",
         0,
         1,
         {}},
        number("center_x", 0.5, "centre, fraction of the width from the left", "", 0, 1),
        number("center_y", 0.5, "centre, fraction of the height from the top", "", 0, 1),
        number("color_r", 0.0, "artistic: colour where the vignette is complete, red", "", 0, 1),
        number("color_g", 0.0, "artistic: colour where the vignette is complete, green", "", 0, 1),
        number("color_b", 0.0, "artistic: colour where the vignette is complete, blue", "", 0, 1),
        number("fov_y_deg", 60.0, "physical: vertical field of view (horizontal from the aspect)",
               "deg", 1, 179),
    };
    t.build = [](BuildContext& ctx) {
        const Params& p = ctx.params;
        const bool physical = p.text("mode") == "physical";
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
        ctx.outputs["color"] = ctx.pointwise(
            "vignette.comp", ctx.input("color"), {std::string("MODE=") + (physical ? "1" : "0")},
            graph::push_bytes(push), graph::Format::RGBA16F, "vignette");
    };
    return t;
}

} // namespace ag::nodes
