// ocio: a colour transform from an OpenColorIO config (github.com/AcademySoftwareFoundation/
// OpenColorIO): a colour-space conversion, or a display/view, with optional looks. One
// compute pass, of one of two kinds (passes/ocio_backend.h):
//   shader  OCIO's GPU shader description, its GLSL function compiled into the pass (the
//           executor compiles Pass::source like any shader) and its LUT textures packed
//           into one storage buffer that the rewritten look-ups read; the same arithmetic
//           as OCIO's GPU renderers, in fp32.
//   baked   OCIO's CPU processor evaluated on a lattice^3 grid behind a log2 shaper,
//           looked up tetrahedrally: for transforms the shader path cannot carry (dynamic
//           properties), or on request. Negatives read as black (its domain is [0, top]).
// Neither is fused with its neighbours (the kernel text is generated per config). The
// config and the transform are resolved when the graph is built; the errors name the pass,
// the parameter and the config file.
#include "engine/base/error.h"
#include "engine/nodes/node.h"
#include "passes/ocio_backend.h"

#include <cstring>
#include <filesystem>

namespace ag::nodes {

namespace {

// Mirrors the push block of shaders/ocio_baked.comp.
struct BakedPush {
    float min_ev, inv_range;
    int32_t lattice;
};

std::vector<uint8_t> float_bytes(const std::vector<float>& v) {
    std::vector<uint8_t> bytes(v.size() * sizeof(float));
    std::memcpy(bytes.data(), v.data(), bytes.size());
    return bytes;
}

OcioRequest request(const BuildContext& ctx) {
    const Params& p = ctx.params;
    const auto text = [&](const char* n) { return p.has(n) ? p.text(n) : std::string(); };
    OcioRequest r;
    r.pass = ctx.id;
    r.config_path = text("config");
    if (!r.config_path.empty() && std::filesystem::path(r.config_path).is_relative())
        r.config_path =
            (std::filesystem::path(ctx.config_dir) / r.config_path).lexically_normal().string();
    r.src = text("src");
    r.dst = text("dst");
    r.display = text("display");
    r.view = text("view");
    r.looks = text("look");
    r.baked = p.text("method") == "baked";
    r.lattice = p.integer("lattice");
    r.shaper_min_ev = p.number("shaper_min_ev");
    r.shaper_max_ev = p.number("shaper_max_ev");
    const std::string at = "pass '" + ctx.id + "': ";
    if (r.dst.empty() == r.display.empty())
        fail_config(at + "give either dst (a colour-space conversion) or display (and view), "
                         "not both and not neither");
    if (!r.view.empty() && r.display.empty()) fail_config(at + "view needs a display");
    if (!(r.shaper_min_ev < r.shaper_max_ev))
        fail_config(at + "shaper_min_ev (" + std::to_string(r.shaper_min_ev) +
                    ") must be below shaper_max_ev (" + std::to_string(r.shaper_max_ev) + ")");
    return r;
}

} // namespace

NodeType ocio_node() {
    NodeType t;
    t.name = "ocio";
    t.doc = "A colour transform from an OpenColorIO config: a colour-space conversion (src to "
            "dst) or a display/view, with optional looks, on the GPU through OCIO's own shader "
            "(its LUTs in a storage buffer), or through a baked 3D LUT where that does not apply";
    t.inputs = {{"color", "colour in the src colour space"}};
    t.outputs = {{"color", "colour in dst (or display-encoded for the display/view)"}};
    t.params = {
        path("config", "OpenColorIO config (.ocio), relative to the graph config; absent or "
                       "empty: the file $OCIO names"),
        text("src", nullptr, "the input's colour space (or role); absent: the scene_linear role"),
        text("dst", nullptr, "the output colour space (or role), for a colour-space conversion"),
        text("display", nullptr, "the display, for a display/view transform (instead of dst)"),
        text("view", nullptr, "the display's view; absent: the display's default view"),
        text("look", nullptr,
             "looks to apply, OCIO's syntax (\"a\", \"+a, -b\"); with dst they run from src to "
             "dst, with a display before the view"),
        choice("method", "auto", {{"auto", ""}, {"shader", ""}, {"baked", ""}},
               "auto: OCIO's GPU shader, or the baked LUT where the shader cannot be used "
               "(dynamic properties); shader: the shader or an error; baked: always the LUT"),
        integer("lattice", 33, {3, 129}, "", "the baked LUT's entries per axis"),
        number("shaper_min_ev", -10.0, {-30, 30}, "",
               "the baked LUT's shaper: its lowest log step is 0.18 * 2^min (below it linear "
               "to black)"),
        number("shaper_max_ev", 10.0, {-30, 30}, "",
               "the baked LUT's shaper: its top is 0.18 * 2^max (above it clamped)"),
    };
    t.build = [](BuildContext& ctx) {
        const OcioRequest req = request(ctx);
        OcioProgram prog = ocio_program(req);
        if (ctx.params.text("method") == "shader" && prog.shader.glsl.empty())
            fail_config("pass '" + ctx.id +
                        "', params.method: shader: OpenColorIO's GPU shader "
                        "for this transform cannot be used here (" +
                        prog.why_baked + "); use auto or baked");
        const graph::ResourceId src = ctx.input("color");
        const graph::ResourceId out = ctx.image_like("color", src);
        std::vector<graph::Use> uses = {{"ocio_src", src, graph::Usage::StorageRead},
                                        {"ocio_dst", out, graph::Usage::StorageWrite}};
        PassSpec pass{.cover = out};
        if (!prog.shader.glsl.empty()) {
            // A name for plans and messages: the text is the pass's own (PassSpec::source).
            pass.shader = "ocio_generated.comp";
            pass.source = std::move(prog.shader.glsl);
            if (!prog.shader.luts.empty())
                uses.push_back({"OcioLuts",
                                ctx.constant_buffer("luts", float_bytes(prog.shader.luts)),
                                graph::Usage::BufferRead});
        } else {
            const BakedPush push{float(req.shaper_min_ev),
                                 float(1.0 / (req.shaper_max_ev - req.shaper_min_ev)),
                                 int32_t(prog.baked.lattice)};
            pass.shader = "ocio_baked.comp";
            pass.push = graph::push_bytes(push);
            pass.push_members = {AG_PUSH_MEMBER(BakedPush, min_ev),
                                 AG_PUSH_MEMBER(BakedPush, inv_range),
                                 AG_PUSH_MEMBER(BakedPush, lattice)};
            uses.push_back({"Lut", ctx.constant_buffer("lut", float_bytes(prog.baked.rgb)),
                            graph::Usage::BufferRead});
        }
        pass.uses = std::move(uses);
        ctx.compute("", std::move(pass));
        ctx.outputs["color"] = out;
    };
    return t;
}

} // namespace ag::nodes
