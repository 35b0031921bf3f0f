#include "engine/nodes/view.h"

#include "engine/base/error.h"
#include "engine/scene/camera_math.h"

#include <cmath>

namespace ag::nodes {

ViewProjection view_projection(const BuildContext& ctx, const std::string& type) {
    if (!ctx.camera)
        fail_config("pass '" + ctx.id + "' (" + type +
                    ") needs the camera of the frame: render a scene, or give --camera cam.json "
                    "with the EXR input");
    const scene::Camera& cam = *ctx.camera;
    ViewProjection v;
    v.tan_half[1] = std::tan(0.5f * cam.yfov);
    v.tan_half[0] = v.tan_half[1] * scene::aspect_for(cam, ctx.width, ctx.height);
    v.size[0] = float(ctx.width);
    v.size[1] = float(ctx.height);
    return v;
}

std::vector<graph::PushMember> view_projection_push_members() {
    return {AG_PUSH_MEMBER(ViewProjection, tan_half), AG_PUSH_MEMBER(ViewProjection, size)};
}

graph::ResourceId normals_from_depth(BuildContext& ctx, graph::ResourceId depth) {
    const ViewProjection v = view_projection(ctx, "normal reconstruction");
    const graph::ResourceId out = ctx.image_like("normal.reconstructed", depth);
    ctx.compute("normals_from_depth",
                {.shader = "normals_from_depth.comp",
                 .defines = {"UNJITTER=1"}, // a jittered depth's positions (engine/nodes/jitter.h)
                 .uses = {{"depth_img", depth, graph::Usage::StorageRead},
                          {"normal_img", out, graph::Usage::StorageWrite},
                          {kFrameVariable, ctx.frame_constants(), graph::Usage::BufferRead}},
                 .push = graph::push_bytes(v),
                 .push_members = view_projection_push_members(),
                 .cover = out});
    return out;
}

graph::ResourceId motion_from_depth(BuildContext& ctx, graph::ResourceId depth,
                                    graph::ResourceId surfaces) {
    const ViewProjection v = view_projection(ctx, "motion from depth");
    const graph::ResourceId out =
        ctx.image_like("motion.from_depth", depth, graph::Format::RGBA32F);
    PassSpec spec{.shader = "motion_from_depth.comp",
                  .uses = {{"depth_img", depth, graph::Usage::StorageRead},
                           {"motion_img", out, graph::Usage::StorageWrite},
                           {kFrameVariable, ctx.frame_constants(), graph::Usage::Uniform}},
                  .push = graph::push_bytes(v),
                  .push_members = view_projection_push_members(),
                  .cover = out};
    if (surfaces != graph::kNoResource) {
        spec.uses.push_back({"surface_img", surfaces, graph::Usage::StorageRead});
        spec.defines.push_back("SURFACE_MOTION");
    }
    ctx.compute("motion_from_depth", std::move(spec));
    return out;
}

} // namespace ag::nodes
