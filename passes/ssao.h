#pragma once
// ssao's bilateral filter as a building block, so the tests can run it on a synthetic AO
// image and depth step directly (passes/ssao.cpp uses it inside the node).
#include "engine/nodes/node.h"
#include "engine/nodes/view.h"

namespace ag::nodes {

struct SsaoFilter {
    int radius_px = 3;          // taps each side, in AO texels
    double depth_sigma = 0.02;  // tangent-plane distance, as a fraction of the depth
    double normal_sigma = 0.25; // in 1 - cos(angle between the normals)
};

// The guide every ssao pass reads instead of depth and normals (one imageLoad per tap where
// there were two, and the normal's normalisation done once per pixel): "<id>.guide",
// RGBA16F, xyz the camera-facing unit normal (ag_ssao_normal), w the planar depth in fp16
// (11 significant bits; the sky, and depths beyond 65504 m, as +Inf: ag_ssao_guide_depth).
// Without `normal` the pass reconstructs the normals from depth ("<id>.normals_from_depth",
// written straight into the guide).
graph::ResourceId ssao_guide(BuildContext& ctx, const ViewProjection& view, graph::ResourceId depth,
                             graph::ResourceId normal);

// Two passes "<id>.filter_h" and "<id>.filter_v" over `ao` (R16F, one texel per `scale`
// x `scale` frame pixels, guides read at the texel's top-left frame pixel; `guide` from
// ssao_guide). With `color` given (and scale 1) the second pass also writes colour x AO
// into *color_out.
graph::ResourceId ssao_bilateral(BuildContext& ctx, const ViewProjection& view,
                                 graph::ResourceId ao, graph::ResourceId guide, int scale,
                                 const SsaoFilter& filter,
                                 graph::ResourceId color = graph::kNoResource,
                                 graph::ResourceId* color_out = nullptr);

// At half resolution: "<id>.upsample", the joint bilateral upsample of `ao` (one texel per
// 2x2 frame pixels) to the guide's size, with the filter's depth and normal sigmas; writes
// the AO (returned) and colour x AO (*color_out).
graph::ResourceId ssao_upsample(BuildContext& ctx, const ViewProjection& view, graph::ResourceId ao,
                                graph::ResourceId guide, const SsaoFilter& filter,
                                graph::ResourceId color, graph::ResourceId* color_out);

} // namespace ag::nodes
