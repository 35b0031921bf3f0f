#pragma once
// The scenes and error measures the ssao tests and bench rows share: a box in the corner of
// two walls and a floor (creases, a contact edge, open floor), and the AO error against the
// ray tracer's render_ao over the pixels that hit geometry.
#include "engine/io/image.h"
#include "support/raytracer.h"
#include "support/test_scenes.h"

#include <algorithm>
#include <cmath>

namespace ag::test {

// Floor y = 0, walls at z = -3 and x = -2, a 1 m box 0.3 m from both walls, a 0.4 m sphere
// resting on the floor beside it; seen from 2.5 m out and 1.6 m up.
inline scene::Scene corner_scene() {
    Builder b;
    const int grey = b.material({0.7f, 0.7f, 0.7f});
    const int red = b.material({0.7f, 0.2f, 0.15f});
    b.quad({-2, 0, 3}, {4, 0, 3}, {4, 0, -3}, {-2, 0, -3}, grey);   // floor, facing +y
    b.quad({-2, 0, -3}, {4, 0, -3}, {4, 4, -3}, {-2, 4, -3}, grey); // back wall, +z
    b.quad({-2, 0, 3}, {-2, 0, -3}, {-2, 4, -3}, {-2, 4, 3}, grey); // left wall, +x
    b.box({-1.7f, 0, -2.7f}, {-0.7f, 1, -1.7f}, red);
    b.sphere({0.2f, 0.4f, -1.2f}, 0.4f, 48, 24, red);
    scene::Light sun;
    sun.direction = {-0.3f, -1, -0.5f};
    sun.intensity = 2.0f;
    b.s.lights.push_back(sun);
    b.s.ambient = {0.3f, 0.3f, 0.35f};
    b.s.name = "corner";
    b.s.camera = look_at({2.0, 1.6, 2.5}, {-0.8, 0.4, -1.8});
    return b.s;
}

struct AoError {
    double rmse = 0, max = 0, mean_signed = 0;
    size_t pixels = 0;
};

// Over the pixels whose primary ray hits geometry (depth below the sky), AO in channel 0.
inline AoError ao_error(const Image& got, const Image& truth, const Image& depth) {
    AoError e;
    double se = 0, sum = 0;
    for (uint32_t y = 0; y < truth.height; ++y)
        for (uint32_t x = 0; x < truth.width; ++x) {
            if (!(depth.at(x, y)[0] < 1e9f)) continue;
            const double d = double(got.at(x, y)[0]) - double(truth.at(x, y)[0]);
            se += d * d;
            sum += d;
            e.max = std::max(e.max, std::abs(d));
            ++e.pixels;
        }
    if (e.pixels) {
        e.rmse = std::sqrt(se / double(e.pixels));
        e.mean_signed = sum / double(e.pixels);
    }
    return e;
}

// The best any constant answer can do on this truth: AO = the mean of the truth over the
// surface pixels, whose rmse is the truth's standard deviation. An estimator that cannot
// beat it by a clear margin has not found the occlusion, whatever its absolute error.
inline AoError best_constant_error(const Image& truth, const Image& depth) {
    double sum = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < truth.height; ++y)
        for (uint32_t x = 0; x < truth.width; ++x)
            if (depth.at(x, y)[0] < 1e9f) {
                sum += truth.at(x, y)[0];
                ++n;
            }
    const Image constant(truth.width, truth.height, 1, n ? float(sum / double(n)) : 1.0f);
    return ao_error(constant, truth, depth);
}

} // namespace ag::test
