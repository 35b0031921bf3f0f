#pragma once
// The ground truth of fog and light shafts: the ray tracer's scene seen through the same
// medium as the fog node (tests/support/fog_reference.h: exponential-height density,
// ambient in-scattering, a Henyey-Greenstein sun), integrated by ray marching along each
// primary ray with a shadow ray to the sun at every step, which is what a screen-space
// node cannot know. As in the node, single scattering with albedo 1 and the sun's light not
// attenuated on its way in (the medium is the node's; only the shadows are new).
//
// The march: `steps` equal segments from the start distance to the hit (or sky_m), the
// density and visibility taken at each segment's midpoint, each segment's transmittance
// exact for that density: with every shadow ray open the sum telescopes to (1 - T) J, so
// the march's only error is the midpoint rule's on the optical depth, which the tests
// measure against the closed form (FogTruth.MarchMatchesTheClosedFormWithoutShadows).
#include "support/fog_reference.h"
#include "support/raytracer.h"

namespace ag::fogtruth {

struct Settings {
    uint32_t steps = 512;
    bool shadows = true; // false: every shadow ray counts as open (the closed form's case)
    // Only the sun term is shadowed; the ambient in-scattering is the sky's, unoccluded.
};

struct Images {
    Image color;   // rgb: radiance reaching the eye through the medium; a: 1
    Image primary; // rgb: the surface (or sky) radiance without the medium (the node's input)
    Image depth;   // planar depth, rt::kSkyDepth for the sky
};

Images render(const rt::Tracer& tracer, const scene::Camera& camera,
              const rt::RenderOptions& options, const fogref::Medium& medium,
              const Settings& settings);

} // namespace ag::fogtruth

#include "support/screen_space.h"
#include "support/test_scenes.h"

namespace ag::fogtruth {

// The scene made for light shafts: a dark colonnade (seven pillars under a lintel, 8 m in
// front of the camera) with a low sun behind it, at azimuth 0 (towards -Z) and elevation
// kColonnadeSunElevationDeg, inside the view: the light reaches the eye only through the
// gaps, so the shafts are the whole image. No ambient light; the floor is lit by the sun.
inline constexpr double kColonnadeSunElevationDeg = 8.0;

// A frame of colour and planar depth seen by `camera`, as a pipeline's input (the fog and
// light_shafts tests' frames: synthetic ones, and the truth's own primary images).
inline test::PrimaryInput frame_input(Image color, Image depth, const scene::Camera& camera) {
    test::PrimaryInput in;
    in.info.width = color.width;
    in.info.height = color.height;
    in.info.slots = {"color", "depth"};
    in.info.camera = camera;
    in.frame.color = std::move(color);
    in.frame.depth = std::move(depth);
    return in;
}
inline test::Builder colonnade() {
    test::Builder b;
    const int stone = b.material({0.5f, 0.45f, 0.4f});
    b.quad({-30, 0, 30}, {30, 0, 30}, {30, 0, -60}, {-30, 0, -60}, stone); // floor
    for (int i = -3; i <= 3; ++i)
        b.box({i * 1.6f - 0.4f, 0.0f, -8.6f}, {i * 1.6f + 0.4f, 4.0f, -7.8f}, stone);
    b.box({-6.0f, 4.0f, -8.8f}, {6.0f, 4.8f, -7.6f}, stone);    // lintel
    b.box({-30.0f, 4.8f, -9.0f}, {30.0f, 30.0f, -7.4f}, stone); // the wall above it
    b.box({-30.0f, 0.0f, -9.0f}, {-5.6f, 4.8f, -7.4f}, stone);  // and beside it
    b.box({5.6f, 0.0f, -9.0f}, {30.0f, 4.8f, -7.4f}, stone);
    scene::Light sun;
    sun.type = scene::Light::Type::Directional;
    sun.intensity = 3.0f;
    const fogref::V3 s = fogref::sun_direction(0.0, kColonnadeSunElevationDeg);
    sun.direction = {float(-s[0]), float(-s[1]), float(-s[2])};
    b.s.lights = {sun};
    b.s.camera = test::look_at({0.0, 1.6, 4.0}, {0.0, 1.9, -8.0}, 0.9);
    return b;
}

} // namespace ag::fogtruth
