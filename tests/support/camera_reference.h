#pragma once
// fp64 CPU references for the camera-imperfection and anti-aliasing nodes (vignette,
// chromatic_aberration, film_grain, fxaa's ground truth, sharpen), written from the
// published formulas and independently of the shaders, plus the test patterns and the small
// graph runner their tests share. Shared by tests/unit/test_camera_effects.cpp,
// tests/unit/test_fxaa.cpp and samples/bench/bench.cpp.
#include "engine/config/builder.h"
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/io/half.h"
#include "engine/io/image.h"
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"
#include "engine/nodes/node.h"
#include "support/graph_run.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ag::camref {

using Rgb = std::array<double, 3>;
constexpr double kPi = 3.14159265358979323846;

inline double luminance(const Rgb& c) {
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}
inline double saturate(double v) {
    return std::clamp(v, 0.0, 1.0);
}

// Pixel (x, y) centre in uv, [0, 1] across the image (y down).
inline double u_of(uint32_t x, uint32_t w) {
    return (x + 0.5) / w;
}

// ---- vignette ---------------------------------------------------------------------------

struct ArtisticVignette {
    double intensity = 0.45, smoothness = 0.2, roundness = 1.0;
    bool rounded = false;
    double center_x = 0.5, center_y = 0.5;
    Rgb color{0, 0, 0};
};

// The per-channel multiplier of Unity's post-processing stack (v2) classic vignette, from
// its documented parameters: d = |uv - c| * 3 * intensity (x scaled by the aspect if
// rounded), d = min(d, 1)^(6 - 5 * roundness), f = (1 - d.d)_+^(5 * smoothness), and the
// colour blends from `color` (f = 0) to no change (f = 1).
inline Rgb vignette_artistic(uint32_t x, uint32_t y, uint32_t w, uint32_t h,
                             const ArtisticVignette& v) {
    double dx = std::abs(u_of(x, w) - v.center_x) * 3.0 * v.intensity;
    double dy = std::abs(u_of(y, h) - v.center_y) * 3.0 * v.intensity;
    if (v.rounded) dx *= double(w) / h;
    const double p = 6.0 - 5.0 * v.roundness;
    dx = std::pow(std::min(dx, 1.0), p);
    dy = std::pow(std::min(dy, 1.0), p);
    const double f = std::pow(std::max(1.0 - dx * dx - dy * dy, 0.0), 5.0 * v.smoothness);
    return {v.color[0] + (1.0 - v.color[0]) * f, v.color[1] + (1.0 - v.color[1]) * f,
            v.color[2] + (1.0 - v.color[2]) * f};
}

// Natural vignetting of a rectilinear lens, cos^4 of the field angle:
// cos^4 theta = 1 / (1 + (x tan(fov_x / 2))^2 + (y tan(fov_y / 2))^2)^2 with x, y in [-1, 1]
// across the image, tan(fov_x / 2) = aspect * tan(fov_y / 2).
inline double vignette_physical(uint32_t x, uint32_t y, uint32_t w, uint32_t h, double fov_y_deg) {
    const double ty = std::tan(fov_y_deg * kPi / 360.0), tx = ty * double(w) / h;
    const double nx = 2.0 * u_of(x, w) - 1.0, ny = 2.0 * u_of(y, h) - 1.0;
    const double q = 1.0 + nx * nx * tx * tx + ny * ny * ty * ty;
    return 1.0 / (q * q);
}

// ---- chromatic aberration ---------------------------------------------------------------

// Bilinear filtering with clamp-to-edge at a position in pixels (pixel centres at k + 0.5),
// what a linear sampler computes, in fp64.
inline double bilinear(const Image& img, double px, double py, int c) {
    const double sx = px - 0.5, sy = py - 0.5;
    const double x0 = std::floor(sx), y0 = std::floor(sy);
    const double fx = sx - x0, fy = sy - y0;
    auto at = [&](double xi, double yi) {
        const uint32_t xc = uint32_t(std::clamp(xi, 0.0, double(img.width - 1)));
        const uint32_t yc = uint32_t(std::clamp(yi, 0.0, double(img.height - 1)));
        return double(img.at(xc, yc)[c]);
    };
    return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
           fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

// The spectral line's tap weights: tap i of n sits at t = -1 + 2i/(n-1) on the radial line
// (t = +1 is red's end, as red's k = +1 in the per-channel mode), s = (t + 1) / 2, and its
// colour is three unit hats centred on blue (s = 0), green (1/2) and red (1): a partition of
// unity, normalised per channel over the taps so that each channel's weights sum to 1.
inline std::vector<Rgb> spectral_weights(int n) {
    std::vector<Rgb> w(static_cast<size_t>(n));
    Rgb sum{0, 0, 0};
    for (int i = 0; i < n; ++i) {
        const double s = double(i) / (n - 1);
        w[size_t(i)] = {std::max(0.0, 1.0 - 2.0 * std::abs(s - 1.0)),
                        std::max(0.0, 1.0 - 2.0 * std::abs(s - 0.5)),
                        std::max(0.0, 1.0 - 2.0 * std::abs(s))};
        for (int c = 0; c < 3; ++c)
            sum[c] += w[size_t(i)][c];
    }
    for (Rgb& v : w)
        for (int c = 0; c < 3; ++c)
            v[c] /= sum[c];
    return w;
}
inline double spectral_t(int i, int n) {
    return -1.0 + 2.0 * i / (n - 1);
}

// The lecture's chromatic aberration: channel c is read at a slightly different distance from
// the centre, uv_c = centre + (uv - centre)(1 + k_c * strength), k = (+1, 0, -1) for R, G, B;
// `taps` > 0 gives the spectral line instead. Alpha comes from the centre tap.
inline Image chromatic_aberration(const Image& in, double strength, double cx, double cy,
                                  int taps = 0) {
    Image out(in.width, in.height, 4, 1.0f);
    const double ox = cx * in.width, oy = cy * in.height;
    const std::vector<Rgb> w = taps ? spectral_weights(taps) : std::vector<Rgb>{};
    for (uint32_t y = 0; y < in.height; ++y)
        for (uint32_t x = 0; x < in.width; ++x) {
            const double dx = x + 0.5 - ox, dy = y + 0.5 - oy;
            auto sample = [&](double scale, int c) {
                return bilinear(in, ox + dx * scale, oy + dy * scale, c);
            };
            float* o = out.at(x, y);
            if (taps == 0) {
                o[0] = float(sample(1.0 + strength, 0));
                o[1] = in.at(x, y)[1];
                o[2] = float(sample(1.0 - strength, 2));
            } else {
                Rgb acc{0, 0, 0};
                for (int i = 0; i < taps; ++i)
                    for (int c = 0; c < 3; ++c)
                        acc[c] += w[size_t(i)][c] * sample(1.0 + spectral_t(i, taps) * strength, c);
                for (int c = 0; c < 3; ++c)
                    o[c] = float(acc[c]);
            }
            o[3] = in.channels > 3 ? in.at(x, y)[3] : 1.0f;
        }
    return out;
}

// Thin white rings around (cx, cy) in pixels: a Gaussian radial profile of width sigma_px at
// each radius, evaluated at pixel centres.
inline Image rings(uint32_t w, uint32_t h, double cx, double cy, const std::vector<double>& radii,
                   double sigma_px) {
    Image img(w, h, 4, 1.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const double r = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
            double v = 0;
            for (double r0 : radii)
                v += std::exp(-(r - r0) * (r - r0) / (2 * sigma_px * sigma_px));
            for (int c = 0; c < 3; ++c)
                img.at(x, y)[c] = float(v);
        }
    return img;
}

// ---- film grain -------------------------------------------------------------------------

// The PCG hash of Jarzynski & Olano, "Hash Functions for GPU Rendering" (JCGT 2020): one
// step of a PCG LCG followed by its RXS-M-XS output permutation. Unsigned 32-bit arithmetic
// wraps identically on every device.
inline uint32_t pcg_hash(uint32_t v) {
    const uint32_t state = v * 747796405u + 2891336453u;
    const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Zero-mean, unit-variance noise at lattice point (i, j): nested hashes of seed, frame, j
// and i; the two 32-bit hashes give four 16-bit uniforms whose sum (Irwin-Hall, n = 4) is
// shifted and scaled: mean 2 and variance 4/12 before, so (sum - 2) * sqrt(3).
inline double grain_lattice(int32_t i, int32_t j, uint32_t frame, uint32_t seed) {
    const uint32_t base = pcg_hash(frame + pcg_hash(seed));
    const uint32_t h1 = pcg_hash(uint32_t(i) + pcg_hash(uint32_t(j) + base));
    const uint32_t h2 = pcg_hash(h1);
    const double sum = ((h1 & 0xffffu) + 0.5) / 65536.0 + ((h1 >> 16) + 0.5) / 65536.0 +
                       ((h2 & 0xffffu) + 0.5) / 65536.0 + ((h2 >> 16) + 0.5) / 65536.0;
    return (sum - 2.0) * std::sqrt(3.0);
}

// Grain at pixel (x, y) for a grain size of g pixels: lattice values g pixels apart, blended
// with smoothstep weights and divided by the weights' 2-norm, so that every pixel's noise
// has exactly unit variance and zero mean whatever its place between lattice points.
inline double grain_noise(uint32_t x, uint32_t y, double g, uint32_t frame, uint32_t seed) {
    const double sx = (x + 0.5) / g - 0.5, sy = (y + 0.5) / g - 0.5;
    const double ix = std::floor(sx), iy = std::floor(sy);
    double fx = sx - ix, fy = sy - iy;
    fx = fx * fx * (3 - 2 * fx);
    fy = fy * fy * (3 - 2 * fy);
    const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    double n = 0, w2 = 0;
    for (int k = 0; k < 4; ++k) {
        n += w[k] * grain_lattice(int32_t(ix) + (k & 1), int32_t(iy) + (k >> 1), frame, seed);
        w2 += w[k] * w[k];
    }
    return n / std::sqrt(w2);
}

struct Grain {
    double intensity = 0.1, grain_size_px = 1.5, response = 0.8;
    uint32_t frame = 0, seed = 0;
};

// The luminance response (the idea of Unity's post-processing stack v2): grain scales by
// 1 - response * sqrt(min(L, 1)), so highlights get less of it, as on film.
inline double grain_response(double luminance, double response) {
    return 1.0 - response * std::sqrt(std::clamp(luminance, 0.0, 1.0));
}

// Multiplicative zero-mean grain: out = c (1 + intensity * response(L) * n). Mean-preserving
// since E[n] = 0; |n| <= 2 sqrt(3) and intensity <= 0.28 keep every factor positive.
inline Image film_grain(const Image& in, const Grain& g) {
    Image out(in.width, in.height, 4, 1.0f);
    for (uint32_t y = 0; y < in.height; ++y)
        for (uint32_t x = 0; x < in.width; ++x) {
            const float* i = in.at(x, y);
            const Rgb c{i[0], i[1], i[2]};
            const double k = 1.0 + g.intensity * grain_response(luminance(c), g.response) *
                                       grain_noise(x, y, g.grain_size_px, g.frame, g.seed);
            for (int ch = 0; ch < 3; ++ch)
                out.at(x, y)[ch] = float(std::min(c[ch] * k, 65504.0));
            out.at(x, y)[3] = in.channels > 3 ? i[3] : 1.0f;
        }
    return out;
}

// ---- sharpen: contrast-adaptive sharpening ----------------------------------------------

// The idea of AMD FidelityFX CAS (Lottes, 2019), per channel: soft minimum and maximum of the
// 3x3 neighbourhood (cross plus box, each in [0, 2]), an amplitude sqrt(min(mn, 2 - mx) / mx)
// that shrinks where the neighbourhood nears 0 or 1, and a cross-shaped kernel with negative
// lobes w = -amp / lerp(8, 5, sharpness) normalised by 1 + 4w. Clamp-to-edge at the borders.
// perceptual: the node's default for linear input, the kernel on sqrt(c), squared back.
inline Image cas(const Image& in, double sharpness, bool perceptual = true) {
    Image out(in.width, in.height, 4, 1.0f);
    const double peak = -1.0 / (8.0 + (5.0 - 8.0) * sharpness);
    auto at = [&](int x, int y, int c) {
        x = std::clamp(x, 0, int(in.width) - 1);
        y = std::clamp(y, 0, int(in.height) - 1);
        const double v = std::max(0.0, double(in.at(uint32_t(x), uint32_t(y))[c]));
        return perceptual ? std::sqrt(v) : v;
    };
    for (int y = 0; y < int(in.height); ++y)
        for (int x = 0; x < int(in.width); ++x) {
            for (int c = 0; c < 3; ++c) {
                const double e = at(x, y, c), b = at(x, y - 1, c), d = at(x - 1, y, c),
                             f = at(x + 1, y, c), hh = at(x, y + 1, c);
                const double a = at(x - 1, y - 1, c), cc = at(x + 1, y - 1, c),
                             g = at(x - 1, y + 1, c), i = at(x + 1, y + 1, c);
                const double mn_cross = std::min({b, d, e, f, hh});
                const double mx_cross = std::max({b, d, e, f, hh});
                const double mn = mn_cross + std::min({mn_cross, a, cc, g, i});
                const double mx = mx_cross + std::max({mx_cross, a, cc, g, i});
                const double amp = mx > 0 ? std::sqrt(saturate(std::min(mn, 2.0 - mx) / mx)) : 0;
                const double wgt = amp * peak;
                const double v = std::max((wgt * (b + d + f + hh) + e) / (1.0 + 4.0 * wgt), 0.0);
                out.at(uint32_t(x), uint32_t(y))[c] = float(perceptual ? v * v : v);
            }
            out.at(uint32_t(x), uint32_t(y))[3] =
                in.channels > 3 ? in.at(uint32_t(x), uint32_t(y))[3] : 1.0f;
        }
    return out;
}

// ---- the anti-aliasing ground truth -----------------------------------------------------

// A scene given as a colour at each point of the image plane (pixel units, y down).
using Scene2D = std::function<Rgb(double x, double y)>;

// The scene rendered with `ss` x `ss` stratified samples per pixel (ss = 1: one sample at
// the pixel centre, the aliased render; ss = 4: the 16x supersampled reference), averaged in
// linear light.
inline Image render(const Scene2D& scene, uint32_t w, uint32_t h, int ss) {
    Image img(w, h, 4, 1.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            Rgb acc{0, 0, 0};
            for (int j = 0; j < ss; ++j)
                for (int i = 0; i < ss; ++i) {
                    const Rgb c = scene(x + (i + 0.5) / ss, y + (j + 0.5) / ss);
                    for (int k = 0; k < 3; ++k)
                        acc[k] += c[k];
                }
            for (int k = 0; k < 3; ++k)
                img.at(x, y)[k] = float(acc[k] / (ss * ss));
        }
    return img;
}

// A hard edge through (cx, cy) at angle_deg from the x axis: `inside` on the side its normal
// points to, `outside` elsewhere.
inline Scene2D slanted_edge(double cx, double cy, double angle_deg, Rgb inside, Rgb outside) {
    const double a = angle_deg * kPi / 180.0, nx = -std::sin(a), ny = std::cos(a);
    return [=](double x, double y) { return (x - cx) * nx + (y - cy) * ny > 0 ? inside : outside; };
}

// A Siemens star: `spokes` dark/bright sector pairs around (cx, cy), every edge angle at once.
inline Scene2D siemens_star(double cx, double cy, int spokes, Rgb bright, Rgb dark) {
    return [=](double x, double y) {
        const double a = std::atan2(y - cy, x - cx) + kPi;
        return int(std::floor(a / (kPi / spokes))) % 2 ? bright : dark;
    };
}

inline double rmse(const Image& a, const Image& b) {
    double se = 0;
    for (size_t p = 0; p < a.pixel_count(); ++p)
        for (int c = 0; c < 3; ++c) {
            const double d = double(a.data[p * a.channels + c]) - b.data[p * b.channels + c];
            se += d * d;
        }
    return std::sqrt(se / double(a.pixel_count() * 3));
}

} // namespace ag::camref

namespace ag::camtest {

using test::half_ulp;

inline std::string one_pass(const std::string& type, const std::string& params) {
    return R"({"version": "1.0", "passes": [{"id": "n", "type": ")" + type +
           R"(", "inputs": {"color": "scene.color"}, "params": )" + params +
           R"(}], "outputs": {"final": "n.color"}})";
}

// Runs a graph config through the real builder, compiler and executor. Returns the output
// and, in `stored`, the sanitiser's RGBA16F copy of the input: what the node actually read.
struct Run {
    Image out, stored;
};
// shot_frame: the frame constants' absolute frame number (what Pipeline::run uploads from
// FrameInputs::shot_frame), for the nodes that read them.
inline Run run(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& json,
               const Image& input, uint32_t shot_frame = 0) {
    const std::string sanitized = "scene.color.sanitized";
    const test::GraphRun g = test::run_graph(ctx, shaders, json, input, {sanitized}, shot_frame);
    return {g.output(""), g.image(sanitized)};
}

} // namespace ag::camtest
