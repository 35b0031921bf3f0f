// tonemap: HDR linear → display-referred linear [0, 1].
#include "engine/graph/lut_bake.h"
#include "engine/nodes/node.h"

#include <algorithm>
#include <cmath>

namespace ag::nodes {

namespace {

// The parameter block of shaders/include/pw_tonemap.glsl.
struct TonemapParams {
    float white;
    float white_nits;
    float src_pq;
    float max_lum;
};

// SMPTE ST 2084 of a luminance in cd/m² (the constants of shaders/include/hdr_transfer.glsl).
double pq_of_nits(double nits) {
    const double m1 = 2610.0 / 16384, m2 = 2523.0 / 4096 * 128, c1 = 3424.0 / 4096,
                 c2 = 2413.0 / 4096 * 32, c3 = 2392.0 / 4096 * 32;
    const double p = std::pow(nits / 10000.0, m1);
    return std::pow((c1 + c2 * p) / (1 + c3 * p), m2);
}

} // namespace

NodeType tonemap_node() {
    NodeType t;
    t.name = "tonemap";
    t.doc = "Tone mapping operators, evaluated in fp32.";
    t.inputs = {{"color", "linear HDR colour"}};
    t.outputs = {{"color", "display-referred linear colour in [0, 1] (bt2390: in [0, peak_nits / "
                           "reference_white_nits])"}};
    t.params = {
        choice("operator", "aces",
               // Each name beside the value of OPERATOR that selects it in pw_tonemap.glsl.
               {{"clamp", "OPERATOR=0"},
                {"reinhard", "OPERATOR=1"},
                {"reinhard_extended", "OPERATOR=2"},
                {"aces", "OPERATOR=3"},
                {"hable", "OPERATOR=4"},
                {"pbr_neutral", "OPERATOR=5"},
                {"agx", "OPERATOR=6"},
                {"bt2390", "OPERATOR=7"}},
               "aces: Hill's ACES RRT+ODT fit; reinhard: x/(1+x); reinhard_extended: with a white "
               "point; hable: Uncharted 2 filmic; pbr_neutral: Khronos PBR Neutral; agx: Troy "
               "Sobotka's "
               "AgX (Blender 4 base look), decoded to linear; clamp: min(x, 1); bt2390: for HDR "
               "displays, the ITU-R BT.2390 EETF per channel from source_peak_nits to peak_nits"),
        number("white", 4.0, {1e-3, 1e4}, "", "reinhard_extended: the input that maps to 1"),
        number("peak_nits", 1000, {100, 10000}, "", "bt2390: the display's peak (cd/m²)"),
        number("source_peak_nits", 10000, {100, 10000}, "",
               "bt2390: the brightest light the curve keeps (brighter clips to it) and maps to "
               "peak_nits"),
        number("reference_white_nits", 203, {1, 10000}, "",
               "bt2390: the luminance (cd/m²) of 1.0 in and out (ITU-R BT.2408: 203)"),
    };
    t.build = [](BuildContext& ctx) {
        // BT.2390 normalises both peaks in the PQ domain once, here.
        const double src_pq = pq_of_nits(ctx.params.number("source_peak_nits"));
        const double max_lum = std::min(1.0, pq_of_nits(ctx.params.number("peak_nits")) / src_pq);
        const TonemapParams push{float(ctx.params.number("white")),
                                 float(ctx.params.number("reference_white_nits")), float(src_pq),
                                 float(max_lum)};
        std::vector<std::string> defines = ctx.defines_of({"operator"});
        // A pure curve into [0, 1], so a fused colour chain may bake it into its LUT
        // (engine/graph/lut_bake.h); bt2390's output runs above 1, which 8-bit codes do not
        // measure.
        if (ctx.params.text("operator") != "bt2390") defines.push_back(graph::kBakeLinear);
        ctx.outputs["color"] =
            ctx.pointwise("tonemap.comp", ctx.input("color"), defines, graph::push_bytes(push),
                          graph::Format::RGBA16F, "tonemap");
    };
    return t;
}

} // namespace ag::nodes
