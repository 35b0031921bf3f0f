// exposure: scales linear HDR colour before bloom and tone mapping (the lecture's order:
// "exposure control happens before the calculation of HDR bloom").
#include "passes/node.h"

#include <cmath>

namespace ag::nodes {

NodeType exposure_node() {
    NodeType t;
    t.name = "exposure";
    t.doc = "Exposure control: a fixed camera exposure (EV100) plus compensation in stops.";
    t.inputs = {{"color", "linear HDR colour"}};
    t.outputs = {{"color", "exposed linear HDR colour"}};
    t.params = {
        {"mode", ParamType::Enum, "fixed", "how the exposure is chosen", "", 0, 0, {"fixed"}},
        {"compensation_ev",
         ParamType::Number,
         0.0,
         "stops added to the exposure; 0 = no change in fixed mode",
         "EV",
         -20,
         20,
         {}},
        {"ev100",
         ParamType::Number,
         nullptr,
         "camera exposure value at ISO 100; scale 1/(1.2*2^ev100) (Lagarde & de Rousiers "
         "2014); absent = scale 1",
         "EV",
         -10,
         30,
         {}},
    };
    t.build = [](BuildContext& ctx) {
        double scale = std::exp2(ctx.params.number("compensation_ev"));
        if (ctx.params.has("ev100")) scale /= 1.2 * std::exp2(ctx.params.number("ev100"));
        const float s = float(scale);
        ctx.outputs["color"] =
            ctx.pointwise("exposure_apply.comp", ctx.input("color"), {}, graph::push_bytes(s));
    };
    return t;
}

} // namespace ag::nodes
