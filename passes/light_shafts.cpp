// light_shafts: crepuscular rays by the screen-space radial gather of Mitchell (GPU Gems 3
// ch. 13) towards the sun's projected position, occluded by depth (the sky is what lets
// light through), at a reduced resolution, then a depth-guided upsample added to the
// colour (fusable with what follows). See shaders/light_shafts*.comp. The sun's convention
// is fog's (passes/fog.h): world +Y up, azimuth from -Z towards +X.
#include "engine/base/error.h"
#include "engine/nodes/view.h"
#include "passes/fog.h"

#include <algorithm>

namespace ag::nodes {

namespace {
struct GatherPush {
    float sun[4];     // rgb illuminance x weight, w = g
    float sun_dir[4]; // xyz towards the sun, w = density
    float tan_half[2];
    float decay;
    int32_t samples;
};
std::vector<graph::PushMember> gather_push_members() {
    return {AG_PUSH_MEMBER(GatherPush, sun), AG_PUSH_MEMBER(GatherPush, sun_dir),
            AG_PUSH_MEMBER(GatherPush, tan_half), AG_PUSH_MEMBER(GatherPush, decay),
            AG_PUSH_MEMBER(GatherPush, samples)};
}
struct CompositePush {
    float scale, inv_depth_sigma;
};
} // namespace

NodeType light_shafts_node() {
    NodeType t;
    t.name = "light_shafts";
    t.doc = "Light shafts (crepuscular rays): Mitchell's screen-space radial gather (GPU Gems "
            "3 ch. 13) of the sky's visibility along the line towards the sun's projected "
            "position, occluded by depth, at reduced resolution with a depth-guided upsample; "
            "fades out as the sun leaves the frame or goes behind the camera.";
    t.inputs = {{"color", "linear scene colour (HDR, before exposure)"},
                {"depth", "planar view depth in metres (the sky: 1e10, Inf, NaN or <= 0)"}};
    t.outputs = {{"color", "the colour plus the shafts"}};
    t.params = {
        choice("resolution", "quarter", {{"full", ""}, {"half", ""}, {"quarter", ""}},
               "the mask's and the gather's resolution (the upsample is depth-guided; on the "
               "colonnade quarter is as near the truth as half, docs/performance.md)"),
        integer("samples", 48, {1, 256}, "", "mask taps along each line towards the sun"),
        number("density", 0.9, {0, 1}, "",
               "how much of the way to the sun's projected position the taps cover"),
        number("decay", 0.5, {0.01, 1}, "",
               "the weight of the tap nearest the sun relative to the first (1: all equal)"),
        number("weight", 0.6, {0, 100}, "",
               "scale of the shafts: roughly the medium's opacity to the sun's light (0.6 fits "
               "the colonnade's haze best, docs/performance.md)"),
        number("depth_sigma", 0.1, {0.001, 10}, "",
               "upsample: the relative depth difference at which a gather texel's weight falls "
               "to 1/e"),
    };
    for (ParamSpec& q : sun_params("the shafts' source (with weight)"))
        t.params.push_back(std::move(q));
    t.build = [](BuildContext& ctx) {
        const Params& p = ctx.params;
        const ViewProjection v = view_projection(ctx, "light_shafts");
        const graph::ResourceId src = ctx.input("color");
        const graph::ResourceId depth = ctx.input("depth");
        require_depth_like_color(ctx, src, depth);
        const std::string res = p.text("resolution");
        const int scale = res == "full" ? 1 : res == "half" ? 2 : 4;
        const graph::Use depth_read{"depth", depth, graph::Usage::Sampled,
                                    0,       1,     graph::Filter::Nearest};

        const graph::ResourceId mask =
            ctx.image_like("mask", depth, graph::Format::RGBA16F, 1, uint32_t(scale));
        ctx.compute("mask", {.shader = "light_shafts_mask.comp",
                             .uses = {depth_read, {"mask", mask, graph::Usage::StorageWrite}},
                             .push = graph::push_bytes(int32_t(scale)),
                             .push_members = {{"scale", 0, vk::Scalar::Int, 1}},
                             .cover = mask});

        GatherPush g{};
        const Sun sun = sun_of(p, p.number("weight"));
        std::copy(sun.rgb, sun.rgb + 4, g.sun);
        std::copy(sun.dir, sun.dir + 3, g.sun_dir);
        g.sun_dir[3] = float(p.number("density"));
        g.tan_half[0] = v.tan_half[0];
        g.tan_half[1] = v.tan_half[1];
        g.decay = float(p.number("decay"));
        g.samples = p.integer("samples");
        const graph::ResourceId shafts = ctx.image_like("shafts", mask);
        ctx.compute("gather",
                    {.shader = "light_shafts.comp",
                     .uses = {{"mask", mask, graph::Usage::Sampled},
                              {kFrameVariable, ctx.frame_constants(), graph::Usage::Uniform},
                              {"shafts", shafts, graph::Usage::StorageWrite}},
                     .push = graph::push_bytes(g),
                     .push_members = gather_push_members(),
                     .cover = shafts});

        const CompositePush c{float(scale), float(1.0 / p.number("depth_sigma"))};
        const graph::ResourceId out = ctx.image_like("color", src, graph::Format::RGBA16F);
        // By name: the fusable body's reads (pw_light_shafts.glsl) and pw_main's colour.
        ctx.compute(
            "composite",
            {.shader = "light_shafts_composite.comp",
             .uses = {{graph::kPointwiseIn, src, graph::Usage::StorageRead},
                      {graph::kPointwiseOut, out, graph::Usage::StorageWrite},
                      {"depth", depth, graph::Usage::Sampled, 0, 1, graph::Filter::Nearest},
                      {"shafts", shafts, graph::Usage::Sampled, 0, 1, graph::Filter::Nearest}},
             .push = graph::push_bytes(c),
             .cover = out,
             .pointwise = "light_shafts"});
        ctx.outputs["color"] = out;
    };
    return t;
}

} // namespace ag::nodes
