#pragma once
// The ssr node's measures against the ray-traced mirror reflection (render_reflection), and
// a second test scene beside the demo scene, shared by tests/unit/test_ssr.cpp and the
// benchmark (samples/bench/rows_ssr.cpp).
//
// The ray tracer's shading is view-independent, so the radiance its reflected ray brings
// back equals the primary colour of the point it hits: with the tracer's own primary images
// as the node's inputs, every error measured here is the marcher's (a wrong or missed hit,
// or the hit pixel's centre standing for the exact hit point).
#include "engine/io/image.h"
#include "support/test_scenes.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace ag::test {

struct SsrScore {
    size_t truth_hits = 0; // pixels whose mirror ray hits geometry (truth a > 0.5)
    size_t found = 0;      // of those, the ones where the SSR reports a hit (a > 0)
    size_t false_hits = 0; // SSR hits where the truth has none
    double hit_rate() const { return truth_hits ? double(found) / double(truth_hits) : 1.0; }
    size_t visible = 0, found_visible = 0; // the same for the visible true hits (if given)
    double visible_hit_rate() const {
        return visible ? double(found_visible) / double(visible) : 1.0;
    }
    // Linear-light rgb error over the pixels where both hit, and how many of those are off
    // by more than 0.1 in some channel (the wrong surface, or across a texture edge).
    double rmse = 0, max = 0;
    size_t off = 0;
    double off_share() const { return found ? double(off) / double(found) : 0.0; }
    bool finite = true; // every channel of the SSR output is finite
};

// 1 where the mirror ray's true hit point is itself visible in the image (it projects inside
// the frame onto a pixel whose primary depth is within 2 % of the hit's depth): the hits a
// screen-space method can find at all. From the primary position/normal images and the
// reflection distance (all view space; the tracer's world distances are rigid-invariant).
inline Image visible_hits(const rt::PrimaryImages& p, const Image& distance,
                          const scene::Camera& camera) {
    const rt::CameraModel cam(camera, p.depth.width, p.depth.height);
    Image mask(p.depth.width, p.depth.height, 1, 0.0f);
    for (uint32_t y = 0; y < mask.height; ++y)
        for (uint32_t x = 0; x < mask.width; ++x) {
            const float* pos = p.position.at(x, y);
            const float* n = p.normal.at(x, y);
            const double dist = distance.at(x, y)[0];
            if (pos[3] == 0 || !(dist < 1e9)) continue;
            const double len = std::sqrt(double(pos[0]) * pos[0] + double(pos[1]) * pos[1] +
                                         double(pos[2]) * pos[2]);
            const double v[3] = {pos[0] / len, pos[1] / len, pos[2] / len};
            const double vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
            double h[3];
            for (int c = 0; c < 3; ++c)
                h[c] = pos[c] + (v[c] - 2 * vn * n[c]) * dist;
            if (!(h[2] < -1e-6)) continue;
            const double qx = (h[0] / -h[2] / cam.tan_half_x * 0.5 + 0.5) * mask.width;
            const double qy = (-h[1] / -h[2] / cam.tan_half_y * 0.5 + 0.5) * mask.height;
            if (!(qx >= 0 && qy >= 0 && qx < mask.width && qy < mask.height)) continue;
            const double d = p.depth.at(uint32_t(qx), uint32_t(qy))[0];
            mask.at(x, y)[0] = std::abs(d + h[2]) <= 0.02 * d ? 1.0f : 0.0f;
        }
    return mask;
}

// `reflection`: the node's reflection slot (rgb radiance, a confidence); `truth`: the
// radiance image of render_reflection (rgb, a = hit mask).
inline SsrScore score_reflection(const Image& reflection, const Image& truth,
                                 const Image* visible = nullptr) {
    SsrScore s;
    double se = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < truth.height; ++y)
        for (uint32_t x = 0; x < truth.width; ++x) {
            const float* g = reflection.at(x, y);
            const float* t = truth.at(x, y);
            for (uint32_t c = 0; c < reflection.channels; ++c)
                s.finite = s.finite && std::isfinite(g[c]);
            const bool ssr_hit = g[3] > 0.0f, true_hit = t[3] > 0.5f;
            if (!true_hit) {
                s.false_hits += ssr_hit;
                continue;
            }
            ++s.truth_hits;
            const bool vis = visible && visible->at(x, y)[0] > 0.5f;
            s.visible += vis;
            s.found_visible += vis && ssr_hit;
            if (!ssr_hit) continue;
            ++s.found;
            double worst = 0;
            for (int c = 0; c < 3; ++c) {
                const double d = double(g[c]) - double(t[c]);
                se += d * d;
                worst = std::max(worst, std::abs(d));
                ++n;
            }
            s.max = std::max(s.max, worst);
            s.off += worst > 0.1;
        }
    s.rmse = n ? std::sqrt(se / double(n)) : 0.0;
    return s;
}

// A mirror-floor test scene: a floor, a back wall and a side wall (a corner), three boxes
// of distinct colours standing on the floor and one floating above it, lit by a uniform
// ambient and a sun, seen from 1.6 m up looking slightly down. Every surface reflects (the
// SSR input gives no material), so the boxes show in the floor and the walls in the boxes.
inline scene::Scene mirror_floor_scene() {
    Builder b;
    b.s.name = "mirror_floor";
    b.s.ambient = {0.35f, 0.35f, 0.35f};
    const int floor = b.material({0.5f, 0.5f, 0.55f});
    const int wall = b.material({0.8f, 0.75f, 0.6f});
    const int side = b.material({0.3f, 0.5f, 0.8f});
    const int red = b.material({0.9f, 0.15f, 0.1f});
    const int green = b.material({0.15f, 0.8f, 0.2f});
    const int lamp = b.material({1, 1, 1}, {3.0f, 2.5f, 1.5f});
    b.quad({-4, 0, 2}, {4, 0, 2}, {4, 0, -8}, {-4, 0, -8}, floor);
    b.quad({-4, 0, -8}, {4, 0, -8}, {4, 4, -8}, {-4, 4, -8}, wall);
    b.quad({-4, 0, 2}, {-4, 0, -8}, {-4, 4, -8}, {-4, 4, 2}, side);
    b.box({-1.6f, 0, -4.5f}, {-0.6f, 1.2f, -3.5f}, red);
    b.box({0.4f, 0, -6.0f}, {1.6f, 0.8f, -5.0f}, green);
    b.box({1.8f, 0, -3.2f}, {2.4f, 2.0f, -2.6f}, wall);
    b.box({-0.3f, 1.4f, -6.5f}, {0.3f, 2.0f, -5.9f}, lamp);
    scene::Light sun;
    sun.direction = {-0.4f, -0.8f, -0.45f};
    sun.intensity = 2.0f;
    b.s.lights.push_back(sun);
    b.s.camera = look_at({0.6, 1.6, 2.5}, {0.0, 0.4, -4.0}, 0.9);
    return b.s;
}

} // namespace ag::test
