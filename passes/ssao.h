#pragma once
// ssao's bilateral filter as a building block, so the tests can run it on a synthetic AO
// image and depth step directly (passes/ssao.cpp uses it inside the node).
#include "passes/node.h"
#include "passes/view.h"

namespace ag::nodes {

struct SsaoFilter {
    int radius_px = 3;          // taps each side, in AO texels
    double depth_sigma = 0.02;  // tangent-plane distance, as a fraction of the depth
    double normal_sigma = 0.25; // in 1 - cos(angle between the normals)
};

// Two passes "<id>.filter_h" and "<id>.filter_v" over `ao` (R16F, one texel per `scale`
// x `scale` frame pixels, guides read at the texel's top-left frame pixel). With `color`
// given (and scale 1) the second pass also writes colour x AO into *color_out.
graph::ResourceId ssao_bilateral(BuildContext& ctx, const ViewProjection& view,
                                 graph::ResourceId ao, graph::ResourceId depth,
                                 graph::ResourceId normal, int scale, const SsaoFilter& filter,
                                 graph::ResourceId color = graph::kNoResource,
                                 graph::ResourceId* color_out = nullptr);

} // namespace ag::nodes
