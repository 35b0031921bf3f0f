#pragma once
// What fog and light_shafts share: the sun's parameters and their convention (world +Y up;
// the direction towards the sun from an azimuth about +Y, measured from -Z towards +X, and
// an elevation above the horizon, in degrees), and the check that the depth matches the
// colour.
#include "engine/nodes/node.h"

#include <array>

namespace ag::nodes {

std::array<double, 3> fog_sun_direction(double azimuth_deg, double elevation_deg);

// sun_intensity, sun_color_r/g/b, sun_azimuth_deg, sun_elevation_deg, g (the demo scene's
// sun by default); `what` says what the intensity scales, for the docs.
std::vector<ParamSpec> sun_params(const std::string& what);

struct Sun {
    float rgb[4]; // illuminance x colour x `scale`; [3] the Henyey-Greenstein g
    float dir[3]; // unit, towards the sun, world space
};
Sun sun_of(const Params& p, double scale = 1.0);

// A config error naming the pass unless `depth` has the extent of `color`.
void require_depth_like_color(const BuildContext& ctx, graph::ResourceId color,
                              graph::ResourceId depth);

} // namespace ag::nodes
