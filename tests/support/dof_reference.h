#pragma once
// Depth of field, for the tests and the benchmark: the lens the node resolves, and the
// split of an image into silhouettes and interiors the error is reported on.
//
// Silhouettes: pixels within (the larger CoC radius of the two sides + 1) px of a depth
// edge, an edge being two 4-neighbours one of which is sky and the other not, or whose
// planar depths differ by more than kEdgeJump of the nearer one. That is where a depth of
// field method must decide whose colour spreads over whom (occlusion, bleeding, partial
// coverage); everywhere else (interiors) a plain blur by the local CoC is the answer.
#include "engine/io/image.h"
#include "support/raytracer.h"
#include "support/test_scenes.h"

#include <algorithm>
#include <cmath>

namespace ag::dofref {

inline constexpr double kEdgeJump = 0.05; // relative depth jump that makes an edge

inline bool is_sky(float d) {
    return !(d > 0.0f) || d >= 1e9f;
}

// 1-channel masks (1 = in the set) from the ray tracer's depth and the lens.
struct Split {
    Image silhouettes, interiors;
};

inline Split split(const Image& depth, const rt::ThinLens& lens, const rt::CameraModel& cam) {
    const uint32_t w = depth.width, h = depth.height;
    Split s{Image(w, h, 1, 0.0f), Image(w, h, 1, 1.0f)};
    auto coc = [&](float d) {
        return rt::coc_diameter_px(lens, cam, is_sky(d) ? double(rt::kSkyDepth) : double(d));
    };
    auto mark = [&](int cx, int cy, double radius) {
        const int r = int(std::ceil(radius));
        for (int y = std::max(0, cy - r); y <= std::min(int(h) - 1, cy + r); ++y)
            for (int x = std::max(0, cx - r); x <= std::min(int(w) - 1, cx + r); ++x)
                if (double(x - cx) * (x - cx) + double(y - cy) * (y - cy) <= radius * radius) {
                    s.silhouettes.at(uint32_t(x), uint32_t(y))[0] = 1.0f;
                    s.interiors.at(uint32_t(x), uint32_t(y))[0] = 0.0f;
                }
    };
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x)
            for (int k = 0; k < 2; ++k) {
                const uint32_t nx = x + (k == 0), ny = y + (k == 1);
                if (nx >= w || ny >= h) continue;
                const float a = depth.at(x, y)[0], b = depth.at(nx, ny)[0];
                const bool sa = is_sky(a), sb = is_sky(b);
                if (sa && sb) continue;
                const bool edge = sa != sb || std::fabs(double(a) - b) > kEdgeJump * std::min(a, b);
                if (!edge) continue;
                const double radius = 0.5 * std::max(coc(a), coc(b)) + 1.0;
                mark(int(x), int(y), radius);
                mark(int(nx), int(ny), radius);
            }
    return s;
}

// A box on a floor in a corner (two walls), emissive surfaces only (no lights), so every
// colour is exact: a near box in front of a 3.2 m focus, a sphere at it, the walls behind.
inline scene::Scene corner_scene() {
    test::Builder b;
    const int floor = b.material({0, 0, 0}, {0.3f, 0.3f, 0.35f});
    const int wall_l = b.material({0, 0, 0}, {0.8f, 0.2f, 0.1f});
    const int wall_b = b.material({0, 0, 0}, {0.1f, 0.3f, 0.9f});
    const int box = b.material({0, 0, 0}, {2.0f, 1.8f, 0.5f});
    const int ball = b.material({0, 0, 0}, {0.2f, 1.5f, 0.3f});
    b.quad({-3, 0, 1}, {3, 0, 1}, {3, 0, -6}, {-3, 0, -6}, floor);
    b.quad({-3, 0, -6}, {3, 0, -6}, {3, 4, -6}, {-3, 4, -6}, wall_b);
    b.quad({-3, 0, 1}, {-3, 0, -6}, {-3, 4, -6}, {-3, 4, 1}, wall_l);
    b.box({-1.2f, 0, -1.6f}, {-0.4f, 0.8f, -0.8f}, box);
    b.sphere({0.8f, 0.6f, -3.0f}, 0.6f, 32, 16, ball);
    b.s.name = "dof_corner";
    b.s.camera = test::look_at({0.4, 1.4, 2.5}, {0.0, 0.6, -3.0}, 0.9);
    return b.s;
}

// The focal length the node derives when neither the pass nor the camera gives one:
// 36 mm / (2 tan(xfov / 2)) (the ray tracer needs it given).
inline double derived_focal_mm(const scene::Camera& cam, uint32_t w, uint32_t h) {
    return 18.0 / rt::CameraModel(cam, w, h).tan_half_x;
}

} // namespace ag::dofref
