// motion_blur: per-pixel motion blur by the reconstruction filter of McGuire, Hennessy,
// Bukowski & Osman 2012, "A Reconstruction Filter for Plausible Motion Blur" (I3D 2012).
// Three passes: the longest blur vector per tile of max_radius_px pixels (TileMax), the
// longest of each tile's 3x3 neighbourhood (NeighborMax), and a depth-aware gather along
// that vector with the paper's soft depth compare and cone/cylinder weights.
//
// The blur vector: scene.motion points from this frame's pixel to where its surface was a
// frame ago (docs/scene-input.md), so the surface moves by -motion a frame. The shutter is
// open for `shutter` frame intervals centred on the frame's time (Blender's default shutter
// position, and the paper's symmetric filter), so the surface sweeps pixel +- (shutter / 2)
// * motion: the half blur V = -(shutter / 2) * motion, cut to max_radius_px. Centred, not
// trailing, so the blurred image stays registered on the frame's sharp colour and depth
// (the blur's centroid is where the surface is in this frame), at the cost of extrapolating
// the motion half a shutter forward at constant velocity. NaN or Inf motion is no blur;
// longer than max_radius_px keeps its direction (shaders/include/motion_blur.glsl). The
// slot's .w (no previous position) is not read: the convention puts motion 0 there.
#include "engine/nodes/node.h"

#include <cstdint>
#include <string>

namespace ag::nodes {

namespace {

using graph::ResourceId;

// std430 push block of shaders/motion_blur_tiles.comp and motion_blur_gather.comp.
struct Push {
    float half_shutter, max_radius, soft_depth;
    int32_t tile;
};

std::vector<graph::PushMember> push_members() {
    return {AG_PUSH_MEMBER(Push, half_shutter), AG_PUSH_MEMBER(Push, max_radius),
            AG_PUSH_MEMBER(Push, soft_depth), AG_PUSH_MEMBER(Push, tile)};
}

void build(BuildContext& ctx) {
    const ResourceId color = ctx.input("color"), motion = ctx.input("motion"),
                     depth = ctx.input("depth");
    Push push{};
    push.half_shutter = float(0.5 * ctx.params.number("shutter"));
    push.max_radius = float(ctx.params.integer("max_radius_px"));
    push.soft_depth = float(ctx.params.number("soft_depth_m"));
    // Tiles as wide as the longest half blur: a pixel's blur then reaches at most the
    // neighbouring tiles.
    push.tile = ctx.params.integer("max_radius_px");
    const ResourceId tiles =
        ctx.image_like("tiles", motion, graph::Format::RG16F, 1, uint32_t(push.tile));
    ctx.compute("tiles", {.shader = "motion_blur_tiles.comp",
                          .uses = {{"motion_img", motion, graph::Usage::StorageRead},
                                   {"tile_img", tiles, graph::Usage::StorageWrite}},
                          .push = graph::push_bytes(push),
                          .push_members = push_members(),
                          .cover = tiles});
    const ResourceId neighbors = ctx.image_like("neighbors", tiles, graph::Format::RG16F);
    ctx.compute("neighbors", {.shader = "motion_blur_neighbors.comp",
                              .uses = {{"tile_img", tiles, graph::Usage::StorageRead},
                                       {"neighbor_img", neighbors, graph::Usage::StorageWrite}},
                              .cover = neighbors});
    const ResourceId out = ctx.image_like("color", color);
    ctx.compute("", {.shader = "motion_blur_gather.comp",
                     .defines = {"SAMPLES=" + std::to_string(ctx.params.integer("samples"))},
                     .uses = {{"color_img", color, graph::Usage::StorageRead},
                              {"motion_img", motion, graph::Usage::StorageRead},
                              {"depth_img", depth, graph::Usage::StorageRead},
                              {"neighbor_img", neighbors, graph::Usage::StorageRead},
                              {"out_img", out, graph::Usage::StorageWrite}},
                     .push = graph::push_bytes(push),
                     .push_members = push_members(),
                     .cover = out});
    ctx.outputs["color"] = out;
}

} // namespace

NodeType motion_blur_node() {
    NodeType t;
    t.name = "motion_blur";
    t.doc = "Per-pixel motion blur (McGuire et al. 2012, A Reconstruction Filter for Plausible "
            "Motion Blur): tile max and neighbour max of the blur vector, then a depth-aware "
            "gather along the dominant one. The blur is -(shutter / 2) x scene.motion each way "
            "(a shutter centred on the frame), at most max_radius_px; NaN or Inf motion is no "
            "blur.";
    t.inputs = {{"color", "linear HDR colour"},
                {"motion", "screen-space motion in pixels (scene.motion: pixel + motion = where "
                           "the surface was in the previous frame)"},
                {"depth", "planar view depth in metres (sky: >= 1e9, Inf, NaN or <= 0)"}};
    t.outputs = {{"color", "the colour as a shutter open over part of the frame interval sees it"}};
    t.params = {
        number("shutter", 0.5, {0, 1}, "",
               "the time the shutter is open, a fraction of the frame interval, centred on the "
               "frame (0.5: a 180-degree shutter; 0: no blur)"),
        integer("max_radius_px", 32, {1, 128}, "px",
                "the longest half blur, pixels (longer motion keeps its direction); also the "
                "tile size, so it bounds how far the gather reads"),
        integer("samples", 15, {2, 64}, "",
                "gather samples per pixel along the dominant blur (the cost of a blurred pixel)"),
        number("soft_depth_m", 0.1, {1e-4, 1e6}, "m",
               "the soft depth compare's extent: surfaces this far apart in depth blend from "
               "'in front' to 'behind'"),
    };
    t.build = build;
    return t;
}

} // namespace ag::nodes
