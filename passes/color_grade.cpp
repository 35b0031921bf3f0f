// color_grade: an analytic grade (ASC CDL slope/offset/power and saturation, then contrast
// around a pivot) followed by an optional 1D or 3D LUT from an Adobe/Resolve .cube file.
// One pointwise pass (shaders/color_grade.comp).
//
// The analytic grade runs first, then the LUT, as in Unity's post-processing (its grading
// is baked into an internal LUT that the user's LUT follows). The .cube file is parsed when
// the graph is built; its table travels to the GPU as a storage buffer in the file's own
// order (red fastest), supplied through BuildContext::constant_buffer and uploaded by the
// pipeline, and the shader interpolates it itself: texelFetch-style exact addressing, no
// 3D images (the graph has 2D images only), no filtered taps (dear on lavapipe).
#include "engine/base/error.h"
#include "engine/graph/lut_bake.h"
#include "engine/io/cube.h"
#include "engine/io/half.h"
#include "engine/nodes/node.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <filesystem>

namespace ag::nodes {

namespace {

// Mirrors AG_PW_PARAMS of shaders/include/pw_color_grade.glsl (the LUT fields with a LUT).
struct GradePush {
    float slope[3], saturation;
    float offset[3], contrast;
    float power[3], pivot;
    float domain_min[3], shaper_min_ev;
    float domain_inv[3], shaper_inv_range;
    int32_t size[4];
};
static_assert(sizeof(GradePush) == 96);

// Vulkan guarantees storage-buffer ranges of 2^27 bytes (lavapipe offers exactly that):
// fp32 RGB fits it up to 223³; "auto" stores bigger tables as fp16 (8 bytes an entry, so
// 256³ is exactly 2^27), which rounds entries by up to 2^-11 relative.
constexpr size_t kMaxBufferRange = size_t(1) << 27;

bool near(double a, double b) {
    return std::abs(a - b) < 1e-12;
}

// The .cube file's table as the pass's "Lut" buffer, with the defines and push fields that
// address it.
void add_lut(BuildContext& ctx, GradePush& push, PassSpec& pass) {
    const Params& p = ctx.params;
    const std::string shaper = p.text("shaper");
    const double min_ev = p.number("shaper_min_ev"), max_ev = p.number("shaper_max_ev");
    if (shaper == "log2" && !(min_ev < max_ev))
        fail_config("pass '" + ctx.id + "': shaper_min_ev (" + std::to_string(min_ev) +
                    ") must be below shaper_max_ev (" + std::to_string(max_ev) + ")");
    std::filesystem::path path = p.text("lut");
    if (path.is_relative()) path = std::filesystem::path(ctx.config_dir) / path;
    CubeLut lut;
    try {
        lut = read_cube(path.lexically_normal().string());
    } catch (const Error& e) {
        fail_input("pass '" + ctx.id + "', lut: " + e.what());
    }
    const size_t n = lut.entries() * 3;
    const std::string storage = p.text("lut_storage");
    const bool half =
        storage == "fp16" || (storage == "auto" && n * sizeof(float) > kMaxBufferRange);
    if (!half && n * sizeof(float) > kMaxBufferRange)
        fail_config("pass '" + ctx.id + "': lut_storage fp32: the " + std::to_string(lut.size) +
                    "^3 table needs " + std::to_string(n * sizeof(float) >> 20) +
                    " MiB, over the 128 MiB storage-buffer range every Vulkan device "
                    "offers; use auto or fp16");
    std::vector<uint8_t> bytes(half ? lut.entries() * 8 : n * 4);
    for (size_t i = 0; i < lut.entries(); ++i) {
        // The intermediates are fp16: entries beyond its range mean nothing more,
        // and so the interpolation's differences stay finite.
        float e[4] = {0, 0, 0, 0};
        for (int c = 0; c < 3; ++c)
            e[c] = std::clamp(lut.data[3 * i + c], -65504.0f, 65504.0f);
        if (half) {
            const uint32_t w[2] = {uint32_t(float_to_half(e[0])) | uint32_t(float_to_half(e[1]))
                                                                       << 16,
                                   uint32_t(float_to_half(e[2]))};
            std::memcpy(&bytes[8 * i], w, 8);
        } else {
            std::memcpy(&bytes[12 * i], e, 12);
        }
    }
    pass.defines.push_back(std::string("LUT_DIM=") + (lut.is_3d ? "3" : "1"));
    for (std::string& d : ctx.defines_of({"interpolation", "shaper"}))
        pass.defines.push_back(std::move(d));
    pass.defines.push_back(std::string("LUT_HALF=") + (half ? "1" : "0"));
    for (int c = 0; c < 3; ++c) {
        push.domain_min[c] = lut.domain_min[c];
        push.domain_inv[c] = float(1.0 / (double(lut.domain_max[c]) - lut.domain_min[c]));
    }
    push.shaper_min_ev = float(min_ev);
    push.shaper_inv_range = float(1.0 / (max_ev - min_ev));
    push.size[0] = int32_t(lut.size);
    const graph::ResourceId table = ctx.constant_buffer("lut", std::move(bytes));
    pass.uses.push_back({"Lut", table, graph::Usage::BufferRead}); // its block's name
}

void build_color_grade(BuildContext& ctx) {
    const Params& p = ctx.params;
    GradePush push{};
    const char* ch[3] = {"_r", "_g", "_b"};
    bool identity = true, power = false;
    for (int c = 0; c < 3; ++c) {
        push.slope[c] = float(p.number(std::string("slope") + ch[c]));
        push.offset[c] = float(p.number(std::string("offset") + ch[c]));
        push.power[c] = float(p.number(std::string("power") + ch[c]));
        power = power || !near(push.power[c], 1);
        identity = identity && near(push.slope[c], 1) && near(push.offset[c], 0);
    }
    push.saturation = float(p.number("saturation"));
    push.contrast = float(p.number("contrast"));
    push.pivot = float(p.number("contrast_pivot"));
    const bool contrast = !near(push.contrast, 1);
    identity = identity && !power && !contrast && near(push.saturation, 1);

    std::vector<std::string> defines = {std::string("HAS_GRADE=") + (identity ? "0" : "1"),
                                        std::string("HAS_POWER=") + (power ? "1" : "0"),
                                        std::string("HAS_CONTRAST=") + (contrast ? "1" : "0")};
    const graph::ResourceId src = ctx.input("color");
    const graph::ResourceId out = ctx.image_like("color", src);
    PassSpec pass{.shader = "color_grade.comp",
                  .defines = std::move(defines),
                  .uses = {{graph::kPointwiseIn, src, graph::Usage::StorageRead},
                           {graph::kPointwiseOut, out, graph::Usage::StorageWrite}},
                  .cover = out};

    if (p.has("lut")) add_lut(ctx, push, pass);
    pass.push = graph::push_bytes(push);
    if (!p.has("lut")) {
        // Without a LUT the body reads the CDL vectors only (shaders/include/pw_
        // color_grade.glsl), which leaves room for its neighbours' push constants.
        pass.push.resize(offsetof(GradePush, domain_min));
        pass.pointwise = "color_grade";
        // Pure per pixel, so bakeable; its output may be HDR (a grade before the tone
        // curve), so a baked run never ends on it (engine/graph/lut_bake.h).
        pass.defines.push_back(graph::kBakeInner);
    }
    ctx.compute("", std::move(pass));
    ctx.outputs["color"] = out;
}

} // namespace

NodeType color_grade_node() {
    NodeType t;
    t.name = "color_grade";
    t.doc = "Colour grading: ASC CDL slope/offset/power and saturation, then contrast around a "
            "pivot, computed analytically in linear light; then an optional 1D/3D LUT from an "
            "Adobe/Resolve .cube file (trilinear or tetrahedral), indexed through a shaper. "
            "`afterglow lut embed` / `lut extract` make such a LUT from any photo editor.";
    t.inputs = {{"color", "linear colour (display-referred after tone mapping, or HDR with the "
                          "log2 shaper)"}};
    t.outputs = {{"color", "graded linear colour"}};
    t.params = {
        path("lut",
             ".cube file (LUT_3D_SIZE 2..256 or LUT_1D_SIZE), relative to the config file; absent: "
             "no LUT"),
        choice(
            "interpolation", "tetrahedral",
            {{"trilinear", "INTERP=0"}, {"tetrahedral", "INTERP=1"}},
            "3D LUTs: tetrahedral (4 entries, exact greys) or trilinear (8 entries); 1D LUTs are "
            "always linear"),
        choice(
            "shaper", "srgb", numbered("SHAPER", {"none", "srgb", "log2"}),
            "the LUT's input space: srgb: the LUT maps sRGB-encoded values to sRGB-encoded values "
            "(most looks, and the colour-cube workflow; right before the gamma node); none: the "
            "LUT takes the linear value itself; log2: HDR input, stops around 0.18 from "
            "shaper_min_ev to shaper_max_ev onto [0, 1], LUT output linear"),
        choice(
            "lut_storage", "auto", {{"auto", ""}, {"fp32", ""}, {"fp16", ""}},
            "the table on the GPU: fp32, or fp16 (half the memory and bandwidth, entries rounded "
            "by "
            "up to 2^-11 relative); auto: fp32 unless the table exceeds the 128 MiB storage-buffer "
            "range every Vulkan device offers (sizes above 223)"),
        number("shaper_min_ev", -8.0, {-30, 30}, "",
               "log2 shaper: stops below 0.18 that map to 0 (0.18 * 2^min)"),
        number("shaper_max_ev", 8.0, {-30, 30}, "",
               "log2 shaper: stops above 0.18 that map to 1 (0.18 * 2^max)"),
        number("slope_r", 1.0, {0, 100}, "", "ASC CDL slope (gain), red"),
        number("slope_g", 1.0, {0, 100}, "", "ASC CDL slope (gain), green"),
        number("slope_b", 1.0, {0, 100}, "", "ASC CDL slope (gain), blue"),
        number("offset_r", 0.0, {-10, 10}, "", "ASC CDL offset (lift), red"),
        number("offset_g", 0.0, {-10, 10}, "", "ASC CDL offset (lift), green"),
        number("offset_b", 0.0, {-10, 10}, "", "ASC CDL offset (lift), blue"),
        number("power_r", 1.0, {0.01, 100}, "", "ASC CDL power (1/gamma), red"),
        number("power_g", 1.0, {0.01, 100}, "", "ASC CDL power (1/gamma), green"),
        number("power_b", 1.0, {0.01, 100}, "", "ASC CDL power (1/gamma), blue"),
        number("saturation", 1.0, {0, 100}, "",
               "ASC CDL saturation around Rec. 709 luma (0 = grey)"),
        number("contrast", 1.0, {0.01, 100}, "",
               "power around contrast_pivot (a scale of log2 contrast)"),
        number("contrast_pivot", 0.18, {1e-6, 1e4}, "", "the value contrast leaves unchanged"),
    };
    t.build = build_color_grade;
    return t;
}

} // namespace ag::nodes
