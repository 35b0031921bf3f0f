#pragma once
// The scenes and error measures the ssao tests and bench rows share: a box in the corner of
// two walls and a floor (creases, a contact edge, open floor), and the AO error against the
// ray tracer's render_ao over the pixels that hit geometry.
#include "engine/io/image.h"
#include "support/raytracer.h"
#include "support/test_scenes.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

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

// A lone sphere (r 1 m, 4 m in front of the camera, nothing else): convex, so nothing can
// occlude any of its points and the true AO is 1 everywhere (the tracer gives >= 0.98: the
// UV sphere's flat facets). The silhouette, where the surface is seen edge-on, is the hard
// part for a screen-space estimator.
inline scene::Scene lone_sphere_scene() {
    Builder b;
    b.sphere({0, 0, -4}, 1.0f, 64, 32, b.material({0.7f, 0.7f, 0.7f}));
    b.s.ambient = {0.3f, 0.3f, 0.35f};
    b.s.name = "lone sphere";
    b.s.camera = look_at({0, 0, 0}, {0, 0, -4}, 0.8);
    return b.s;
}

// A sphere on a floor partly hidden behind two nearer boxes (one well in front, beyond the
// AO radius; one touching it): silhouettes against the sky, against far geometry and in
// contact, where a half-resolution estimate steps and a noisy one shows blotches.
inline scene::Scene occluded_sphere_scene() {
    Builder b;
    const int grey = b.material({0.7f, 0.7f, 0.7f});
    const int red = b.material({0.7f, 0.2f, 0.15f});
    b.quad({-4, 0, 2}, {4, 0, 2}, {4, 0, -8}, {-4, 0, -8}, grey); // floor, facing +y
    b.sphere({0.0f, 0.7f, -3.5f}, 0.7f, 64, 32, red);
    b.box({-1.5f, 0, -2.1f}, {-0.5f, 0.9f, -1.6f}, grey); // 1.4 m in front of the sphere
    b.box({0.55f, 0, -3.4f}, {1.4f, 0.5f, -2.6f}, grey);  // beside it, in contact range
    b.s.ambient = {0.3f, 0.3f, 0.35f};
    b.s.name = "occluded sphere";
    b.s.camera = look_at({0.3, 1.6, 0.8}, {-0.2, 0.3, -3.0}, 0.75);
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

// Pearson correlation, mean absolute error and mean signed error (bias) of an AO estimate
// against the truth over the pixels that hit geometry and, with `mask` given, where the mask
// is `want` (issue 25's measures of SSAO against path-traced AO).
struct AoAgreement {
    double correlation = 0, mae = 0, bias = 0;
    size_t pixels = 0;
};
inline AoAgreement ao_agreement(const Image& got, const Image& truth, const Image& depth,
                                const Image* mask = nullptr, float want = 1.0f) {
    double n = 0, sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, abs_sum = 0, sum = 0;
    for (size_t i = 0; i < truth.pixel_count(); ++i) {
        if (!(depth.data[i] < 1e9f) || (mask && mask->data[i] != want)) continue;
        const double a = got.data[i], b = truth.data[i];
        n += 1, sa += a, sb += b, saa += a * a, sbb += b * b, sab += a * b;
        abs_sum += std::abs(a - b), sum += a - b;
    }
    if (n == 0) return {};
    const double cov = sab / n - sa / n * (sb / n);
    const double va = saa / n - (sa / n) * (sa / n), vb = sbb / n - (sb / n) * (sb / n);
    return {cov / std::sqrt(va * vb), abs_sum / n, sum / n, size_t(n)};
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

// The two structured errors the plain rmse hides (issue 15), over the surface pixels:
//   blotch: the rmse of the error after a Gaussian blur of sigma 2 px (restricted to surface
//     pixels, weights renormalised): per-pixel noise, the estimator's and the truth's own
//     (sqrt(p (1-p) / 256) <= 0.031 per pixel, ~0.004 after the blur), averages away, while
//     dark patches a few pixels wide stay whole;
//   edge: the rmse of the error on the pixels next to a depth discontinuity (a 4-neighbour
//     whose depth differs by more than 10 %, or the sky): where a half-resolution estimate
//     takes a texel from across the silhouette and steps.
struct AoStructure {
    double blotch = 0, edge = 0;
    size_t edge_pixels = 0;
};

inline AoStructure ao_structure(const Image& got, const Image& truth, const Image& depth) {
    const int w = int(truth.width), h = int(truth.height);
    auto surface = [&](int x, int y) { return depth.at(uint32_t(x), uint32_t(y))[0] < 1e9f; };
    std::vector<double> err(size_t(w) * size_t(h), 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (surface(x, y))
                err[size_t(y) * size_t(w) + size_t(x)] =
                    double(got.at(uint32_t(x), uint32_t(y))[0]) -
                    double(truth.at(uint32_t(x), uint32_t(y))[0]);
    const double sigma = 2.0;
    const int r = 6;
    AoStructure s;
    double se_blotch = 0, se_edge = 0;
    size_t n = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!surface(x, y)) continue;
            double sum = 0, wsum = 0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    const int sx = x + dx, sy = y + dy;
                    if (sx < 0 || sy < 0 || sx >= w || sy >= h || !surface(sx, sy)) continue;
                    const double g = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
                    sum += g * err[size_t(sy) * size_t(w) + size_t(sx)];
                    wsum += g;
                }
            const double b = sum / wsum;
            se_blotch += b * b;
            ++n;
            const double d = depth.at(uint32_t(x), uint32_t(y))[0];
            bool edge = false;
            for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                const int sx = x + dx, sy = y + dy;
                if (sx < 0 || sy < 0 || sx >= w || sy >= h) continue;
                const double ds = depth.at(uint32_t(sx), uint32_t(sy))[0];
                edge |= !(std::abs(ds - d) <= 0.1 * d);
            }
            if (edge) {
                const double e = err[size_t(y) * size_t(w) + size_t(x)];
                se_edge += e * e;
                ++s.edge_pixels;
            }
        }
    s.blotch = n ? std::sqrt(se_blotch / double(n)) : 0.0;
    s.edge = s.edge_pixels ? std::sqrt(se_edge / double(s.edge_pixels)) : 0.0;
    return s;
}

// The truth made blocky as a half-resolution estimate without an edge-aware upsample would
// make it: each 2x2 block takes its top-left pixel's value (the sky's 1 where that one is
// sky). What the edge measure must catch.
inline Image blocky(const Image& truth) {
    Image out = truth;
    for (uint32_t y = 0; y < truth.height; ++y)
        for (uint32_t x = 0; x < truth.width; ++x)
            out.at(x, y)[0] = truth.at(x & ~1u, y & ~1u)[0];
    return out;
}

} // namespace ag::test
