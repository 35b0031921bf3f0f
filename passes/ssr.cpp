// ssr: screen-space reflections. One mirror ray per pixel from the depth and normal buffers,
// traced in screen space against the depth buffer, either by the lecture's march (equal
// view-space steps) or by the perspective-correct DDA of McGuire & Mara 2014 ("Efficient GPU
// Screen-Space Ray Tracing", JCGT 3(4)). See shaders/ssr.comp.
#include "engine/error.h"
#include "passes/node.h"
#include "passes/view.h"

#include <algorithm>
#include <cmath>

namespace ag::nodes {

namespace {

// std430 push block of shaders/ssr.comp.
struct Push {
    float tan_half[2], size[2];
    float stride_px;
    int32_t max_steps;
    float thickness_m, max_distance_m, near_m, edge_fade;
    float roughness, fade_start, cutoff, intensity;
    int32_t refine_steps;
};
static_assert(sizeof(Push) <= 128);

} // namespace

NodeType ssr_node() {
    NodeType t;
    t.name = "ssr";
    t.doc =
        "Screen-space reflections: a mirror ray per pixel, reflected about the normal and traced "
        "against the depth buffer; the colour where it meets the depth buffer is the reflected "
        "radiance. linear: the lecture's march in equal view-space steps; dda: McGuire & Mara "
        "2014, a perspective-correct DDA in screen space. Hits fade near the image border, "
        "near max_distance_m and with roughness. The colour output is an artistic composite: "
        "input + intensity x confidence x reflection (no Fresnel, no metallic tint).";
    t.inputs = {
        {"color", "linear HDR colour (also the source of the reflected radiance)"},
        {"depth", "planar view depth in metres"},
        {"normal", "view-space unit normal (xyz)"},
        {"material", "roughness in .r (optional: without it, the roughness parameter)", false}};
    t.outputs = {{"color", "input + intensity x reflection.a x reflection.rgb"},
                 {"reflection", "rgb: radiance from the input colour at the hit (0: none); "
                                "a: confidence, the hit mask times the fades"}};
    t.params = {
        choice("method", "dda", {{"linear", "MARCHER=0"}, {"dda", "MARCHER=1"}},
               "linear: the lecture's march, equal view-space steps of stride_px pixels' footprint "
               "at the origin; dda: McGuire & Mara 2014, stride_px pixels along the ray's screen "
               "line with perspective-correct depth"),
        integer("max_steps", 64, {1, 4096}, "", "steps per ray before it gives up"),
        number("stride_px", 0.0, {0, 256}, "px",
               "pixels per step (a hit is then refined by bisection to one pixel); 0: the image "
               "height / max_steps, rounded, at least 1, so the steps can cross the image at any "
               "resolution (4 px at 270 rows and 64 steps)"),
        number("thickness_m", 0.25, {0, 1e6}, "m",
               "how far behind the depth buffer's surface a ray still counts as hitting it"),
        number("max_distance_m", 30.0, {1e-3, 1e6}, "m",
               "longest reflected ray, view space; hits fade over its last fifth"),
        number("edge_fade", 0.1, {0, 1}, "",
               "hits fade out within this fraction of the half image from its border (0: no fade)"),
        number("roughness", 0.0, {0, 1}, "",
               "the surfaces' roughness when there is no material input"),
        number("roughness_fade_start", 0.2, {0, 1}, "",
               "roughness from which reflections fade (linearly)"),
        number("roughness_cutoff", 0.5, {0, 1}, "",
               "roughness from which there is no reflection (no ray is traced); above "
               "roughness_fade_start"),
        number("intensity", 1.0, {0, 1e3}, "",
               "weight of the reflection added to the colour output"),
    };
    t.build = [](BuildContext& ctx) {
        const ViewProjection v = view_projection(ctx, "ssr");
        const Params& pr = ctx.params;
        Push push{};
        std::copy(v.tan_half, v.tan_half + 2, push.tan_half);
        std::copy(v.size, v.size + 2, push.size);
        push.max_steps = pr.integer("max_steps");
        const double stride = pr.number("stride_px");
        if (stride > 0 && stride < 1)
            fail_config("pass '" + ctx.id + "' (ssr): stride_px " + std::to_string(stride) +
                        " is below one pixel; use 0 (automatic) or at least 1");
        push.stride_px =
            stride > 0 ? float(stride)
                       : float(std::max(1.0, std::round(double(ctx.height) / push.max_steps)));
        push.thickness_m = float(pr.number("thickness_m"));
        push.max_distance_m = float(pr.number("max_distance_m"));
        push.near_m = std::max(ctx.camera->znear, 1e-4f);
        push.edge_fade = float(pr.number("edge_fade"));
        push.roughness = float(pr.number("roughness"));
        push.fade_start = float(pr.number("roughness_fade_start"));
        push.cutoff = float(pr.number("roughness_cutoff"));
        push.intensity = float(pr.number("intensity"));
        if (!(push.fade_start < push.cutoff))
            fail_config("pass '" + ctx.id + "' (ssr): roughness_fade_start (" +
                        std::to_string(push.fade_start) + ") must be below roughness_cutoff (" +
                        std::to_string(push.cutoff) + ")");
        // Bisection down to about a pixel: log2(stride) halvings.
        push.refine_steps = int32_t(std::ceil(std::log2(double(push.stride_px))));

        const graph::ResourceId color = ctx.input("color");
        const graph::ResourceId out = ctx.image_like("color", color);
        const graph::ResourceId refl = ctx.image_like("reflection", color);
        graph::Pass p;
        p.shader = "ssr.comp";
        p.defines = ctx.defines_of({"method"});
        p.uses = {{color, graph::Usage::StorageRead},
                  {ctx.input("depth"), graph::Usage::StorageRead},
                  {ctx.input("normal"), graph::Usage::StorageRead},
                  {out, graph::Usage::StorageWrite},
                  {refl, graph::Usage::StorageWrite}};
        if (auto m = ctx.inputs.find("material"); m != ctx.inputs.end()) {
            p.uses.push_back({m->second, graph::Usage::StorageRead});
            p.defines.push_back("HAS_MATERIAL=1");
        } else {
            p.defines.push_back("HAS_MATERIAL=0");
        }
        p.push_constants = graph::push_bytes(push);
        p.dispatch.cover = out;
        ctx.add_pass(std::move(p));
        ctx.outputs["color"] = out;
        ctx.outputs["reflection"] = refl;
    };
    return t;
}

} // namespace ag::nodes
