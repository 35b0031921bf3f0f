#include "engine/scene/test_frame.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace ag {

namespace {

using Rgb = std::array<float, 3>;

Rgb mix(const Rgb& a, const Rgb& b, float t) {
    return {a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t};
}

// Rectangles in fractions of the frame: x0, y0, x1, y1 (y down), then a diffuse colour.
struct Patch {
    float x0, y0, x1, y1;
    Rgb color;
};
constexpr Patch kPatches[] = {
    {0.06f, 0.58f, 0.20f, 0.78f, {0.80f, 0.12f, 0.08f}}, // red
    {0.24f, 0.58f, 0.38f, 0.78f, {0.10f, 0.55f, 0.12f}}, // green
    {0.42f, 0.58f, 0.56f, 0.78f, {0.06f, 0.10f, 0.60f}}, // blue
    {0.60f, 0.58f, 0.74f, 0.78f, {0.75f, 0.65f, 0.10f}}, // yellow
    {0.78f, 0.58f, 0.94f, 0.78f, {0.02f, 0.02f, 0.02f}}, // near black
    {0.62f, 0.20f, 0.90f, 0.45f, {0.35f, 0.30f, 0.28f}}, // a wall against the sky
};

// Emitters: centre in fractions, radius as a fraction of the shorter side, radiance.
struct Emitter {
    float cx, cy, r;
    Rgb radiance;
};
constexpr Emitter kEmitters[] = {
    {0.18f, 0.14f, 0.030f, {50.0f, 46.0f, 38.0f}}, // a sun-like disc in the sky
    {0.70f, 0.30f, 0.012f, {20.0f, 9.0f, 3.0f}},   // an orange lamp on the wall
    {0.82f, 0.36f, 0.010f, {4.0f, 8.0f, 24.0f}},   // a blue lamp
    {0.49f, 0.68f, 0.008f, {10.0f, 10.0f, 10.0f}}, // a highlight on the blue patch
    {0.30f, 0.50f, 0.010f, {5.0f, 18.0f, 6.0f}},   // a green signal at the horizon
};

} // namespace

Image make_test_frame(uint32_t width, uint32_t height) {
    Image img(width, height, 4, 1.0f);
    if (width == 0 || height == 0) return img;
    const float w = float(width), h = float(height);
    const float short_side = std::min(w, h);

    const Rgb zenith{0.08f, 0.20f, 0.65f}, horizon{0.55f, 0.70f, 0.95f};
    const Rgb ground_near{0.06f, 0.05f, 0.04f}, ground_far{0.18f, 0.16f, 0.13f};
    for (uint32_t y = 0; y < height; ++y) {
        const float v = (float(y) + 0.5f) / h;
        for (uint32_t x = 0; x < width; ++x) {
            const float u = (float(x) + 0.5f) / w;
            Rgb c = v < 0.5f ? mix(zenith, horizon, v / 0.5f)
                             : mix(ground_far, ground_near, (v - 0.5f) / 0.5f);
            for (const Patch& p : kPatches)
                if (u >= p.x0 && u < p.x1 && v >= p.y0 && v < p.y1) c = p.color;
            // Grey ramp, linear 0..1 left to right, in a strip near the bottom.
            if (v >= 0.84f && v < 0.94f) c = {u, u, u};
            for (const Emitter& e : kEmitters) {
                const float dx = float(x) + 0.5f - e.cx * w, dy = float(y) + 0.5f - e.cy * h;
                // Never under 0.75 px, so an emitter covers at least the pixel nearest its
                // centre (at most 0.71 px away) even in tiny frames.
                const float r = std::max(0.75f, e.r * short_side);
                if (dx * dx + dy * dy <= r * r) c = e.radiance;
            }
            float* px = img.at(x, y);
            px[0] = c[0];
            px[1] = c[1];
            px[2] = c[2];
            px[3] = 1.0f;
        }
    }
    return img;
}

} // namespace ag
