#pragma once
// fp64 references for the HDR nodes (exposure, tonemap, gamma, lens_flare), written from the
// published formulas and independently of the shaders, plus the small graph runner their
// tests share. The ACES fit and sRGB live in reference.h.
#include "engine/config/builder.h"
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/io/half.h"
#include "engine/io/image.h"
#include "support/graph_run.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace ag::ref {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<Vec3, 3>; // rows

inline Vec3 mul(const Mat3& m, const Vec3& v) {
    Vec3 r{};
    for (int i = 0; i < 3; ++i)
        r[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
    return r;
}
inline Mat3 mul(const Mat3& a, const Mat3& b) {
    Mat3 r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    return r;
}
inline Mat3 inverse(const Mat3& m) {
    const double a = m[0][0], b = m[0][1], c = m[0][2], d = m[1][0], e = m[1][1], f = m[1][2],
                 g = m[2][0], h = m[2][1], i = m[2][2];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    return {{{(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det},
             {(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det},
             {(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det}}};
}

// RGB → XYZ from the chromaticities of the primaries and the white point (SMPTE RP 177).
inline Mat3 rgb_to_xyz(const double prim[3][2], const double white[2]) {
    Mat3 p{};
    for (int j = 0; j < 3; ++j) {
        const double x = prim[j][0], y = prim[j][1];
        p[0][j] = x / y;
        p[1][j] = 1.0;
        p[2][j] = (1.0 - x - y) / y;
    }
    const Vec3 w{white[0] / white[1], 1.0, (1.0 - white[0] - white[1]) / white[1]};
    const Vec3 s = mul(inverse(p), w);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            p[i][j] *= s[j];
    return p;
}
// Linear Rec.709/sRGB → linear Rec.2020, both D65 (the matrix BT.2087 tabulates).
inline Mat3 srgb_to_rec2020() {
    const double d65[2] = {0.3127, 0.3290};
    const double p709[3][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}};
    const double p2020[3][2] = {{0.708, 0.292}, {0.170, 0.797}, {0.131, 0.046}};
    return mul(inverse(rgb_to_xyz(p2020, d65)), rgb_to_xyz(p709, d65));
}

// ---- tone mapping ---------------------------------------------------------------------

inline double reinhard(double x) {
    return x / (1.0 + x);
}
// Reinhard et al. 2002, eq. 4, per channel; the white point maps to exactly 1.
inline double reinhard_extended(double x, double white) {
    return std::min(1.0, x * (1.0 + x / (white * white)) / (1.0 + x));
}
// Hable's Uncharted 2 curve with its published constants, exposure bias 2, white 11.2.
inline double hable_partial(double x) {
    const double A = 0.15, B = 0.50, C = 0.10, D = 0.20, E = 0.02, F = 0.30;
    return (x * (A * x + C * B) + D * E) / (x * (A * x + B) + D * F) - E / F;
}
inline double hable(double x) {
    return std::min(1.0, hable_partial(2.0 * x) / hable_partial(11.2));
}
// Khronos PBR Neutral (the 2024 specification, per pixel, not per channel).
inline Vec3 pbr_neutral(Vec3 c) {
    const double start = 0.8 - 0.04, desat = 0.15;
    const double x = std::min({c[0], c[1], c[2]});
    const double offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    for (double& v : c)
        v -= offset;
    const double peak = std::max({c[0], c[1], c[2]});
    if (peak < start) return c;
    const double d = 1.0 - start;
    const double new_peak = 1.0 - d * d / (peak + d - start);
    const double g = 1.0 - 1.0 / (desat * (peak - new_peak) + 1.0);
    for (double& v : c)
        v = (v * new_peak / peak) * (1.0 - g) + new_peak * g;
    return c;
}
// AgX as in Blender 4 (Sobotka; EaryChow's AgXBaseRec2020): Rec.2020 working space,
// Blender's inset matrix, log2 over [log2(0.18) - 10, log2(0.18) + 6.5], the polynomial
// sigmoid fit, the outset = inverse of Blender's outset-inverse matrix (computed here in
// fp64 rather than copied), the 2.2 decode, back to sRGB, clamp.
inline Vec3 agx(const Vec3& c) {
    const Mat3 inset = {{{0.856627153315983, 0.0951212405381588, 0.0482516061458583},
                         {0.137318972929847, 0.761241990602591, 0.101439036467562},
                         {0.11189821299995, 0.0767994186031903, 0.811302368396859}}};
    const Mat3 outset_inv = {{{0.899796955911611, 0.0871996192028351, 0.013003424885555},
                              {0.11142098895748, 0.875575586156966, 0.0130034248855548},
                              {0.11142098895748, 0.0871996192028349, 0.801379391839686}}};
    const Mat3 to2020 = srgb_to_rec2020();
    const double lo = std::log2(0.18) - 10.0, hi = std::log2(0.18) + 6.5;
    Vec3 v = mul(inset, mul(to2020, c));
    for (double& x : v) {
        x = std::clamp((std::log2(std::max(x, 1e-10)) - lo) / (hi - lo), 0.0, 1.0);
        x = 15.5 * std::pow(x, 6) - 40.14 * std::pow(x, 5) + 31.96 * std::pow(x, 4) -
            6.868 * std::pow(x, 3) + 0.4298 * x * x + 0.1191 * x - 0.00232;
    }
    v = mul(inverse(outset_inv), v);
    for (double& x : v)
        x = std::pow(std::max(x, 0.0), 2.2);
    v = mul(inverse(to2020), v);
    for (double& x : v)
        x = std::clamp(x, 0.0, 1.0);
    return v;
}

// ---- gamma ------------------------------------------------------------------------------

inline double power_encode(double v, double gamma) {
    return std::pow(std::clamp(v, 0.0, 1.0), 1.0 / gamma);
}
inline double power_decode(double v, double gamma) {
    return std::pow(std::clamp(v, 0.0, 1.0), gamma);
}

// ---- exposure ---------------------------------------------------------------------------

inline double luminance(const float* rgb) {
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}
// The metering weight at pixel (x, y): 1 - centre_weight * r^2, r = 0 at the centre and 1
// at the corners.
inline double centre_weight(uint32_t x, uint32_t y, uint32_t w, uint32_t h, double amount) {
    const double u = (x + 0.5) / w - 0.5, v = (y + 0.5) / h - 0.5;
    const double r2 = (u * u + v * v) * 2.0;
    return 1.0 - amount * std::min(r2, 1.0);
}

struct Meter {
    double min_log2 = -10, max_log2 = 10;
    double low = 0.5, high = 0.95; // percentile window as fractions
    double centre = 0;             // centre weighting amount
    double key = 0.18, compensation_ev = 0, min_ev = -6, max_ev = 18;
    double delta = 1e-4; // auto_average
};

// log2 luminance of every pixel clamped into the histogram range, with its weight.
inline std::vector<std::pair<double, double>> log_samples(const Image& img, const Meter& m) {
    std::vector<std::pair<double, double>> s;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            const double l = luminance(img.at(x, y));
            const double e = l > 0 ? std::clamp(std::log2(l), m.min_log2, m.max_log2) : m.min_log2;
            s.emplace_back(e, centre_weight(x, y, img.width, img.height, m.centre));
        }
    return s;
}

// The mean log2 luminance over the [low, high] fraction of the weighted distribution,
// computed exactly from the sorted samples (no bins): the ground truth.
inline double percentile_mean_exact(std::vector<std::pair<double, double>> s, const Meter& m) {
    std::sort(s.begin(), s.end());
    double total = 0;
    for (auto& [v, w] : s)
        total += w;
    const double lo = total * m.low, hi = total * m.high;
    double cum = 0, sum = 0, wsum = 0;
    for (auto& [v, w] : s) {
        const double a = std::max(cum, lo), b = std::min(cum + w, hi);
        if (b > a) {
            sum += (b - a) * v;
            wsum += b - a;
        }
        cum += w;
    }
    return wsum > 0 ? sum / wsum : m.min_log2;
}

// The same with the GPU's 256-bin histogram (bin centres, whole-pixel fixed-point weights
// of 1/64): what the shader should compute up to fp32 rounding.
inline double percentile_mean_binned(const std::vector<std::pair<double, double>>& s,
                                     const Meter& m) {
    constexpr int kBins = 256;
    std::vector<double> bins(kBins, 0.0);
    const double width = (m.max_log2 - m.min_log2) / kBins;
    for (auto& [v, w] : s) {
        const int b = std::min(kBins - 1, int((v - m.min_log2) / width));
        bins[b] += std::floor(w * 64.0 + 0.5);
    }
    std::vector<std::pair<double, double>> centres;
    for (int b = 0; b < kBins; ++b)
        if (bins[b] > 0) centres.emplace_back(m.min_log2 + (b + 0.5) * width, bins[b]);
    return percentile_mean_exact(centres, m);
}

// Reinhard et al. 2002's log-average exp(mean(log(delta + L))), weighted, as log2.
inline double log_average_log2(const Image& img, const Meter& m) {
    double sum = 0, wsum = 0;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            const double w = centre_weight(x, y, img.width, img.height, m.centre);
            sum += w * std::log(m.delta + std::max(0.0, luminance(img.at(x, y))));
            wsum += w;
        }
    return sum / wsum / std::log(2.0);
}

// Metered mean log2 luminance → EV100 (reflected-light meter, K = 12.5: EV100 =
// log2(L * 100 / 12.5)), clamped, → the scale that maps the metered luminance to `key`.
inline double exposure_scale(double mean_log2, const Meter& m) {
    const double ev100 = std::clamp(mean_log2 + std::log2(100.0 / 12.5), m.min_ev, m.max_ev);
    return m.key * std::exp2(m.compensation_ev) / (std::exp2(ev100) * 12.5 / 100.0);
}

// ---- lens flare -------------------------------------------------------------------------

// Ghost scales s_k = 1 - k * spacing (k = 0..n-1), leaving out |s_k| < 0.1 (a ghost
// shrunk more than 10x at the very centre).
inline std::vector<double> ghost_scales(int n, double spacing) {
    std::vector<double> s;
    for (int k = 0; k < n; ++k) {
        const double v = 1.0 - k * spacing;
        if (std::abs(v) >= 0.1) s.push_back(v);
    }
    return s;
}
// Where ghost s of a light at uv lands: c + (c - uv) * s with c the centre (0.5, 0.5).
inline std::array<double, 2> ghost_position(double u, double v, double s) {
    return {0.5 + (0.5 - u) * s, 0.5 + (0.5 - v) * s};
}

} // namespace ag::ref
