#pragma once
// fp64 reference of the fog node (passes/fog.cpp, shaders/include/pw_fog.glsl), written from
// the textbook form of the integral rather than the shader's: for the density
// sigma(y) = s0 e^(-k (y - y0)) along the ray y(t) = eye_y + t d_y, the optical depth over
// [t0, t1] is
//     tau = s0 e^(-k (eye_y + t0 d_y - y0)) (1 - e^(-a L)) / a,   a = k d_y, L = t1 - t0,
// with std::expm1 for 1 - e^(-aL) and tau = s0 e^(...) L when a = 0 (the homogeneous or
// horizontal limit). The colour is L = T c + (1 - T) J, J = ambient + sun * HG(d . s).
// World +Y is up; `sun_dir` points towards the sun. Shared by tests/unit/test_fog.cpp,
// tests/support/fog_truth.cpp and samples/bench/rows_fog.cpp.
#include "engine/io/image.h"
#include "engine/scene/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace ag::fogref {

using V3 = std::array<double, 3>;
constexpr double kPi = 3.14159265358979323846;

struct Medium {
    double density_per_m = 0.02, falloff_per_m = 0.2, fog_height_m = 0.0;
    double start_m = 0.0, sky_m = 1000.0, max_opacity = 1.0;
    V3 ambient = {0.30, 0.34, 0.40}; // in-scattered radiance
    V3 sun = {3.0, 2.88, 2.7};       // illuminance, colour x intensity
    V3 sun_dir = {0, 1, 0};          // unit, towards the sun
    double g = 0.6;
};

inline double dot(const V3& a, const V3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline V3 normalized(const V3& a) {
    const double l = std::sqrt(dot(a, a));
    return {a[0] / l, a[1] / l, a[2] / l};
}

// The node's sun convention: azimuth about +Y from -Z towards +X, elevation above the horizon.
inline V3 sun_direction(double azimuth_deg, double elevation_deg) {
    const double az = azimuth_deg * kPi / 180.0, el = elevation_deg * kPi / 180.0;
    return {std::cos(el) * std::sin(az), std::sin(el), -std::cos(el) * std::cos(az)};
}

inline double density_at(const Medium& m, double y) {
    return m.density_per_m * std::exp(-m.falloff_per_m * (y - m.fog_height_m));
}

// Optical depth from the eye at height eye_y along unit direction d (its y: dy) to t1.
inline double optical_depth(const Medium& m, double eye_y, double dy, double t1) {
    if (m.density_per_m == 0.0) return 0.0;
    const double t0 = std::min(m.start_m, t1);
    const double len = t1 - t0;
    const double a = m.falloff_per_m * dy;
    const double s0 = density_at(m, eye_y + t0 * dy);
    if (a == 0.0) return s0 * len;
    return s0 * -std::expm1(-a * len) / a;
}

inline double henyey_greenstein(double g, double cos_theta) {
    const double q = 1.0 + g * g - 2.0 * g * cos_theta;
    return (1.0 - g * g) / (4.0 * kPi * q * std::sqrt(q));
}

// The in-scattered radiance J towards the eye along d (unshadowed sun).
inline V3 inscatter(const Medium& m, const V3& d) {
    const double p = henyey_greenstein(m.g, dot(d, m.sun_dir));
    return {m.ambient[0] + m.sun[0] * p, m.ambient[1] + m.sun[1] * p, m.ambient[2] + m.sun[2] * p};
}

// One pixel: colour c (already sanitised) seen through the fog over distance t1.
inline V3 apply(const Medium& m, const V3& c, const V3& eye, const V3& d, double t1) {
    const double tau = optical_depth(m, eye[1], d[1], t1);
    const double opacity = std::min(-std::expm1(-tau), m.max_opacity);
    const V3 j = inscatter(m, d);
    V3 out;
    for (int i = 0; i < 3; ++i)
        out[i] = c[i] * (1.0 - opacity) + j[i] * opacity;
    return out;
}

// The camera as the node sees it: eye, world axes, tan of the half field of view; pixel
// (x + 0.5, y + 0.5), row 0 at the top, looking down -Z.
struct View {
    V3 eye, right, up, back;
    double tan_x = 0, tan_y = 0;
    uint32_t width = 0, height = 0;
    View(const scene::Camera& c, uint32_t w, uint32_t h) : width(w), height(h) {
        const auto& m = c.world_from_camera;
        right = normalized({m[0], m[1], m[2]});
        up = normalized({m[4], m[5], m[6]});
        back = normalized({m[8], m[9], m[10]});
        eye = {m[12], m[13], m[14]};
        tan_y = std::tan(0.5 * double(c.yfov));
        tan_x = tan_y * (c.aspect > 0 ? double(c.aspect) : double(w) / double(h));
    }
    // The camera-space ray through the pixel centre with z = -1, and its unit world direction.
    V3 camera_ray(uint32_t x, uint32_t y) const {
        return {(2.0 * (x + 0.5) / width - 1.0) * tan_x, (1.0 - 2.0 * (y + 0.5) / height) * tan_y,
                -1.0};
    }
    V3 world_dir(const V3& v) const {
        V3 d;
        for (int i = 0; i < 3; ++i)
            d[i] = right[i] * v[0] + up[i] * v[1] + back[i] * v[2];
        return normalized(d);
    }
};

inline bool is_sky(double depth) {
    return !(depth > 0.0) || depth >= 1e9;
}

// The node's output for a whole frame: colour (NaN -> 0, clamped to the half range, as the
// body sanitises) and planar depth, RGBA out with the input's alpha.
inline Image apply_image(const Medium& m, const Image& color, const Image& depth,
                         const scene::Camera& cam) {
    const View v(cam, color.width, color.height);
    Image out(color.width, color.height, 4);
    for (uint32_t y = 0; y < color.height; ++y)
        for (uint32_t x = 0; x < color.width; ++x) {
            const V3 r = v.camera_ray(x, y);
            const double z = depth.at(x, y)[0];
            const double t1 = is_sky(z) ? m.sky_m : z * std::sqrt(dot(r, r));
            V3 c;
            for (int i = 0; i < 3; ++i) {
                const double ci = color.at(x, y)[i];
                c[i] = std::isnan(ci) ? 0.0 : std::clamp(ci, -65504.0, 65504.0);
            }
            const V3 o = apply(m, c, v.eye, v.world_dir(r), t1);
            for (int i = 0; i < 3; ++i)
                out.at(x, y)[i] = float(std::min(o[i], 65504.0));
            out.at(x, y)[3] = color.channels > 3 ? color.at(x, y)[3] : 1.0f;
        }
    return out;
}

} // namespace ag::fogref
