// trail: the lecture's trailing / ghosting - each frame blends the new image into the
// history, x += a (t - x), so moving bright things leave a fading trail. The history is
// RGBA32F (an fp16 history stops converging once a * (t - x) falls below half an ulp of x:
// with a = 0.05 that is 1% away from the target). Frame-rate independent: `alpha` is the
// blend per 1/60 s, and a frame of dt seconds blends a = 1 - (1 - alpha)^(60 dt), so two
// frames of dt/2 land where one frame of dt does. The first frame (no history) is the
// input itself.
#include "engine/nodes/node.h"

namespace ag::nodes {

NodeType trail_node() {
    NodeType t;
    t.name = "trail";
    t.doc = "Trailing / ghosting: a temporal feedback blend of each frame into an fp32 history, "
            "x += a (t - x), frame-rate independent.";
    t.inputs = {{"color", "linear HDR colour"}};
    t.outputs = {{"color", "the history after this frame's blend"}};
    t.params = {
        number("alpha", 0.25, {1e-4, 1}, "",
               "the share of the new frame blended in per 1/60 s (1 = no trail); a frame of dt s "
               "blends 1 - (1 - alpha)^(60 dt)"),
    };
    t.build = [](BuildContext& ctx) {
        const graph::ResourceId src = ctx.input("color");
        auto [prev, next] = ctx.history_image("history", graph::Format::RGBA32F);
        const graph::ResourceId out = ctx.image_like("color", src);
        // 4x1 pixels per invocation (trail.comp): measured on lavapipe at 1080p ~0.75x the
        // time of one pixel (the per-invocation work and the blend factor's pow amortised).
        ctx.compute("", {.shader = "trail.comp",
                         .defines = {"BX=4"},
                         .uses = {{"src", src, graph::Usage::StorageRead},
                                  {"prev", prev, graph::Usage::StorageRead},
                                  {"next", next, graph::Usage::StorageWrite},
                                  {"dst", out, graph::Usage::StorageWrite},
                                  {kFrameVariable, ctx.frame_constants(), graph::Usage::Uniform}},
                         .push = graph::push_bytes(float(ctx.params.number("alpha"))),
                         .push_members = {{"alpha", 0, vk::Scalar::Float, 1}},
                         .cover = out,
                         .tile_x = 8 * 4});
        ctx.outputs["color"] = out;
    };
    return t;
}

} // namespace ag::nodes
