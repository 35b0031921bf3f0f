#pragma once
// The fog node's sun convention, shared with light_shafts and the tests: the unit world
// direction towards the sun for an azimuth about +Y (from -Z towards +X) and an elevation
// above the horizon, in degrees.
#include "passes/node.h"

#include <array>

namespace ag::nodes {

std::array<double, 3> fog_sun_direction(double azimuth_deg, double elevation_deg);

} // namespace ag::nodes
