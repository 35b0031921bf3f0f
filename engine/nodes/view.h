#pragma once
// The camera as the screen-space nodes (ssao, ssr, depth_of_field, normal reconstruction)
// see it: a pinhole looking down -Z, +Y up, planar view depth in metres. The same maths is
// in shaders/include/view.glsl; the ray tracer's CameraModel (tests/support) is its oracle.
#include "engine/nodes/node.h"

#include <string>
#include <vector>

namespace ag::nodes {

struct ViewProjection {
    float tan_half[2] = {0, 0}; // tan(half the field of view): x, y
    float size[2] = {0, 0};     // the image, pixels
};

// ViewProjection's push-constant member table (AG_PUSH_MEMBER), for the passes that push it
// as their whole block (`vec2 tan_half; vec2 size;`).
std::vector<graph::PushMember> view_projection_push_members();

// The frame's camera at the frame's size. A frame without a camera (an EXR given no
// --camera) is a config error naming the pass `id` of type `type`.
ViewProjection view_projection(const BuildContext& ctx, const std::string& type);

// Adds the pass "<ctx.id>.normals_from_depth": view-space normals (RGBA16F, xyz; 0 for the
// sky) reconstructed from a planar depth image, for inputs that have no normals.
graph::ResourceId normals_from_depth(BuildContext& ctx, graph::ResourceId depth);

// Adds the pass "<ctx.id>.motion_from_depth": screen-space motion (RGBA32F, the scene.motion
// convention of docs/scene-input.md) of still surfaces seen by a moving camera, from planar
// depth and the frame constants' camera of this and the previous frame. With `surfaces` (the
// G-buffer's motion, which knows moving objects but writes nothing where nothing was drawn)
// its surface pixels are kept and only the sky's are derived.
graph::ResourceId motion_from_depth(BuildContext& ctx, graph::ResourceId depth,
                                    graph::ResourceId surfaces = graph::kNoResource);

} // namespace ag::nodes
