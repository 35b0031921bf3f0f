#pragma once
// Motion blur, for the tests and the benchmark: an analytic frame of a bright square moving
// in front of a still textured background, and the truth a shutter would record, in fp64.
//
// At time tau (in frame intervals; the frame is tau = 0) the square of side `side` px has
// its centre at c0 + v tau. The frame is point-sampled at pixel centres: colour, planar
// depth and scene.motion (the square's pixels were at p - v a frame ago: motion -v; the
// background's is 0). The truth of a shutter open over tau in [-s/2, s/2] (centred on the
// frame) at a pixel centre p is the background plus the fraction of that interval the
// square covers p times (square - background): a box in time, solved per axis in closed
// form, no sampling.
#include "engine/io/image.h"
#include "engine/scene/camera_math.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace ag::mbref {

struct MovingSquare {
    uint32_t width = 128, height = 96;
    double cx = 52, cy = 44; // centre at tau = 0, pixels
    double side = 24;        // px
    double vx = 24, vy = 8;  // px per frame interval
    double colour[3] = {6.0, 3.0, 1.5};
    double depth_m = 2.0, background_depth_m = 10.0;

    // A still texture with detail at several scales: 8 px checks and two sines.
    void background(double x, double y, double out[3]) const {
        const bool check = (int(std::floor(x / 8)) + int(std::floor(y / 8))) % 2 == 0;
        out[0] = 0.25 + 0.15 * std::sin(x * 0.37);
        out[1] = 0.3 + 0.15 * std::sin(y * 0.23 + 1.0);
        out[2] = check ? 0.6 : 0.15;
    }
    bool covers(double x, double y, double tau) const {
        return std::abs(x - (cx + vx * tau)) < 0.5 * side &&
               std::abs(y - (cy + vy * tau)) < 0.5 * side;
    }
    // The part of [lo, hi] in which the square covers point (x, y).
    double covered_time(double x, double y, double lo, double hi) const {
        auto axis = [&](double p, double c, double v, double& a, double& b) {
            if (v == 0) {
                if (std::abs(p - c) >= 0.5 * side) b = a; // never
                return;
            }
            double t0 = (p - c - 0.5 * side) / v, t1 = (p - c + 0.5 * side) / v;
            if (t0 > t1) std::swap(t0, t1);
            a = std::max(a, t0);
            b = std::min(b, t1);
        };
        double a = lo, b = hi;
        axis(x, cx, vx, a, b);
        axis(y, cy, vy, a, b);
        return std::max(0.0, b - a);
    }
};

// The frame at tau = 0: colour (RGBA, alpha 1), depth (1 channel), motion (RGBA: xy, 0, 1).
struct Frame {
    Image color, depth, motion;
};

inline Frame frame(const MovingSquare& s) {
    Frame f{Image(s.width, s.height, 4, 1.0f), Image(s.width, s.height, 1, 0.0f),
            Image(s.width, s.height, 4, 0.0f)};
    for (uint32_t y = 0; y < s.height; ++y)
        for (uint32_t x = 0; x < s.width; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            const bool in = s.covers(px, py, 0.0);
            double c[3];
            s.background(px, py, c);
            for (int k = 0; k < 3; ++k)
                f.color.at(x, y)[k] = float(in ? s.colour[k] : c[k]);
            f.depth.at(x, y)[0] = float(in ? s.depth_m : s.background_depth_m);
            f.motion.at(x, y)[0] = float(in ? -s.vx : 0.0);
            f.motion.at(x, y)[1] = float(in ? -s.vy : 0.0);
            f.motion.at(x, y)[3] = 1.0f;
        }
    return f;
}

// What a shutter open for `shutter` frame intervals centred on tau = 0 records (RGBA).
inline Image truth(const MovingSquare& s, double shutter) {
    Image out(s.width, s.height, 4, 1.0f);
    for (uint32_t y = 0; y < s.height; ++y)
        for (uint32_t x = 0; x < s.width; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            double c[3];
            s.background(px, py, c);
            const double f = shutter > 0
                                 ? s.covered_time(px, py, -0.5 * shutter, 0.5 * shutter) / shutter
                                 : (s.covers(px, py, 0.0) ? 1.0 : 0.0);
            for (int k = 0; k < 3; ++k)
                out.at(x, y)[k] = float(c[k] + f * (s.colour[k] - c[k]));
        }
    return out;
}

// The moving camera of the tests and the benchmark: at time tau (frame intervals; the frame
// is tau = 0) the pose `base` (world from camera) moved 0.5 m to its right and turned 4
// degrees to its left per frame, both at constant speed.
inline scene::Mat4 moving_camera(const scene::Mat4& base, double tau) {
    const double yaw = 4.0 * tau * 3.14159265358979 / 180.0;
    scene::Mat4 m = scene::identity();
    m[0] = float(std::cos(yaw));
    m[2] = float(-std::sin(yaw));
    m[8] = float(std::sin(yaw));
    m[10] = float(std::cos(yaw));
    m[12] = float(0.5 * tau);
    return scene::mul(base, m);
}

// RMSE over RGB of two RGBA images.
inline double rmse_rgb(const Image& a, const Image& b) {
    double se = 0;
    for (size_t i = 0; i < a.pixel_count(); ++i)
        for (int k = 0; k < 3; ++k) {
            const double d =
                double(a.data[i * a.channels + k]) - double(b.data[i * b.channels + k]);
            se += d * d;
        }
    return std::sqrt(se / double(a.pixel_count() * 3));
}

} // namespace ag::mbref
