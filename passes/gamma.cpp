// gamma: the output stage's display encoding, SDR (sRGB, power) or HDR (PQ, HLG, scRGB),
// with the BT.709 → BT.2020 primaries conversion; or the decoding of such inputs.
#include "engine/base/error.h"
#include "engine/graph/lut_bake.h"
#include "engine/nodes/node.h"

#include <cmath>

namespace ag::nodes {

namespace {

// The parameter block of shaders/include/pw_gamma.glsl.
struct GammaParams {
    float gamma;
    float white_nits;
    float peak_nits;
    float hlg_gamma;
};

} // namespace

NodeType gamma_node() {
    NodeType t;
    t.name = "gamma";
    t.doc = "Display encoding: exact piecewise sRGB (IEC 61966-2-1), a pure power curve, PQ "
            "(SMPTE ST 2084), HLG (ITU-R BT.2100) or scRGB, in BT.709 or BT.2020 primaries.";
    t.inputs = {{"color", "display-referred linear colour (BT.709 primaries)"}};
    t.outputs = {{"color", "display-encoded colour (fp32, so 8/10-bit quantisation happens "
                           "once; scRGB: fp16)"}};
    t.params = {
        choice("curve", "srgb",
               {{"srgb", "CURVE=0"},
                {"power", "CURVE=1"},
                {"pq", "CURVE=2"},
                {"hlg", "CURVE=3"},
                {"scrgb", "CURVE=4"}},
               "srgb: the exact piecewise curve; power: x^(1/gamma); pq: SMPTE ST 2084 of "
               "x * reference_white_nits; hlg: BT.2100 HLG of the scene light the inverse OOTF "
               "of a peak_nits display gives; scrgb: linear, 1.0 = 80 cd/m², extended range"),
        number("gamma", 2.2, {0.1, 10}, "", "exponent of the power curve"),
        choice("direction", "encode", {{"encode", ""}, {"decode", "DECODE"}},
               "encode: linear → display; decode: display-encoded input → linear"),
        choice("primaries", "auto", {{"auto", ""}, {"bt709", ""}, {"bt2020", "PRIMARIES_2020"}},
               "the encoded image's primaries: bt2020 converts linear BT.709 with the ITU-R "
               "BT.2087 matrix first (out-of-gamut light of a decode comes back negative); auto: "
               "bt2020 for pq and hlg, bt709 otherwise"),
        number("reference_white_nits", 203, {1, 10000}, "",
               "pq, hlg, scrgb: the luminance (cd/m²) of linear 1.0, diffuse white (ITU-R "
               "BT.2408: 203)"),
        number("peak_nits", 1000, {80, 10000}, "",
               "pq: the display's peak (brighter light clips); hlg: the display's nominal "
               "peak L_W, which sets the OOTF's system gamma 1.2 + 0.42 log10(L_W / 1000)"),
    };
    t.build = [](BuildContext& ctx) {
        std::vector<std::string> defines = ctx.defines_of({"curve", "direction", "primaries"});
        const std::string curve = ctx.params.text("curve");
        const std::string primaries = ctx.params.text("primaries");
        if (primaries == "auto" && (curve == "pq" || curve == "hlg"))
            defines.push_back("PRIMARIES_2020");
        if (curve == "scrgb" && primaries == "bt2020")
            fail_config("pass '" + ctx.id +
                        "': scrgb is linear BT.709 by definition; use primaries bt709 (or "
                        "auto), or pq/hlg for BT.2020");
        const bool decode = ctx.params.text("direction") == "decode";
        const float peak = float(ctx.params.number("peak_nits"));
        const GammaParams push{float(ctx.params.number("gamma")),
                               float(ctx.params.number("reference_white_nits")), peak,
                               float(1.2 + 0.42 * std::log10(peak / 1000.0))};
        const bool half = decode || curve == "scrgb"; // scRGB's container is fp16
        // An encode into [0, 1] is a pure curve a fused colour chain may bake
        // (engine/graph/lut_bake.h); a decode or scRGB gives linear HDR.
        if (!half) defines.push_back(graph::kBakeEncoded);
        ctx.outputs["color"] =
            ctx.pointwise("gamma.comp", ctx.input("color"), defines, graph::push_bytes(push),
                          half ? graph::Format::RGBA16F : graph::Format::RGBA32F, "gamma");
    };
    return t;
}

} // namespace ag::nodes
