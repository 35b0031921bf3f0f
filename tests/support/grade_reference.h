#pragma once
// fp64 references for color_grade: the ASC CDL (v1.2) and the node's saturation and
// contrast, the shapers, trilinear and tetrahedral interpolation of a .cube table, and the
// smooth "warm contrast" look the shipped LUT and the tests' LUTs are generated from.
// Written from the formulas (ASC CDL 1.2; Kasson et al. 1995 for the tetrahedra), not from
// the shaders.
#include "engine/io/cube.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

namespace ag::ref::grade {

using Rgb = std::array<double, 3>;

struct Cdl {
    Rgb slope{1, 1, 1}, offset{0, 0, 0}, power{1, 1, 1};
    double saturation = 1, contrast = 1, pivot = 0.18;
};

inline double luma709(const Rgb& c) {
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

// slope/offset/power (clamped at 0 before the power), saturation (clamped at 0), then
// contrast pivot (x / pivot)^contrast: the node's documented order.
inline Rgb analytic(Rgb x, const Cdl& g) {
    for (int c = 0; c < 3; ++c)
        x[c] = std::pow(std::max(x[c] * g.slope[c] + g.offset[c], 0.0), g.power[c]);
    const double l = luma709(x);
    for (int c = 0; c < 3; ++c)
        x[c] = std::max(l + g.saturation * (x[c] - l), 0.0);
    for (int c = 0; c < 3; ++c)
        x[c] = g.pivot * std::pow(x[c] / g.pivot, g.contrast);
    return x;
}

// sRGB (IEC 61966-2-1), continued above 1 by the same formula, 0 below 0.
inline double srgb_encode_ext(double v) {
    v = std::max(v, 0.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}
inline double srgb_decode_ext(double v) {
    v = std::max(v, 0.0);
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// log2 shaper: stops around 0.18 from min_ev to max_ev onto [0, 1] (unclamped here).
inline double log2_shaper(double x, double min_ev, double max_ev) {
    return (std::log2(std::max(x, 1e-30) / 0.18) - min_ev) / (max_ev - min_ev);
}
inline double log2_unshaper(double u, double min_ev, double max_ev) {
    return 0.18 * std::exp2(min_ev + u * (max_ev - min_ev));
}

// A smooth look on [0, 1]^3 with cross-channel terms, so interpolation error shows: warm
// white balance (1.08, 1, 0.88), the S-curve x - 0.35 sin(2 pi x) / (2 pi) per channel
// (monotonic: slope >= 0.65; fixed points 0, 1/2, 1), then a saturation that falls with
// luma, 1.3 - 0.4 l around l = Rec. 709 luma (rich shadows, gentler highlights): the
// product l (x - l) makes the look non-separable, as real looks are.
inline Rgb warm_contrast_look(const Rgb& in) {
    const double pi = 3.14159265358979323846;
    const Rgb warm{1.08, 1.0, 0.88};
    Rgb x;
    for (int c = 0; c < 3; ++c) {
        const double v = in[c] * warm[c];
        x[c] = v - 0.35 * std::sin(2 * pi * v) / (2 * pi);
    }
    const double l = luma709(x);
    for (int c = 0; c < 3; ++c)
        x[c] = l + (1.3 - 0.4 * l) * (x[c] - l);
    return x;
}

// A 3D LUT sampling f at the lattice points of [dmin, dmax] (red fastest).
inline CubeLut make_lut3d(uint32_t n, const std::function<Rgb(const Rgb&)>& f,
                          const Rgb& dmin = {0, 0, 0}, const Rgb& dmax = {1, 1, 1}) {
    CubeLut lut;
    lut.size = n;
    for (int c = 0; c < 3; ++c)
        lut.domain_min[c] = float(dmin[c]), lut.domain_max[c] = float(dmax[c]);
    lut.data.resize(lut.entries() * 3);
    for (uint32_t b = 0; b < n; ++b)
        for (uint32_t g = 0; g < n; ++g)
            for (uint32_t r = 0; r < n; ++r) {
                const uint32_t idx[3] = {r, g, b};
                Rgb p;
                for (int c = 0; c < 3; ++c)
                    p[c] = dmin[c] + (dmax[c] - dmin[c]) * idx[c] / double(n - 1);
                const Rgb v = f(p);
                float* e = &lut.data[3 * (r + size_t(n) * (g + size_t(n) * b))];
                for (int c = 0; c < 3; ++c)
                    e[c] = float(v[c]);
            }
    return lut;
}

// The lattice coordinate of x: domain-normalised, clamped to [0, 1], times (n - 1); the
// lower index stops at n - 2 so that t = 1 is the last cell's far end.
inline void cell(const CubeLut& lut, const Rgb& x, int i0[3], double f[3]) {
    const int n = int(lut.size);
    for (int c = 0; c < 3; ++c) {
        double t = (x[c] - lut.domain_min[c]) / (double(lut.domain_max[c]) - lut.domain_min[c]);
        t = std::clamp(t, 0.0, 1.0) * (n - 1);
        i0[c] = std::min(int(std::floor(t)), n - 2);
        f[c] = t - i0[c];
    }
}

inline Rgb entry(const CubeLut& lut, int r, int g, int b) {
    const float* e = lut.at(uint32_t(r), uint32_t(g), uint32_t(b));
    return {e[0], e[1], e[2]};
}

// Trilinear as the tensor-product weights (1 - f or f per axis) over the eight corners.
inline Rgb trilinear(const CubeLut& lut, const Rgb& x) {
    int i[3];
    double f[3];
    cell(lut, x, i, f);
    Rgb out{0, 0, 0};
    for (int k = 0; k < 8; ++k) {
        const int d[3] = {k & 1, (k >> 1) & 1, (k >> 2) & 1};
        double w = 1;
        for (int c = 0; c < 3; ++c)
            w *= d[c] ? f[c] : 1 - f[c];
        const Rgb e = entry(lut, i[0] + d[0], i[1] + d[1], i[2] + d[2]);
        for (int c = 0; c < 3; ++c)
            out[c] += w * e[c];
    }
    return out;
}

// Tetrahedral: walk from corner 000 to 111 along the axes in falling order of the
// fractions; the weights are the successive differences of the sorted fractions.
inline Rgb tetrahedral(const CubeLut& lut, const Rgb& x) {
    int i[3];
    double f[3];
    cell(lut, x, i, f);
    int axis[3] = {0, 1, 2};
    // Ties keep r before g before b, the shader's first case for greys (any order gives
    // the same value when fractions tie: the differing corner gets weight 0).
    std::stable_sort(axis, axis + 3, [&](int a, int b) { return f[a] > f[b]; });
    int p[3] = {i[0], i[1], i[2]};
    Rgb out = entry(lut, p[0], p[1], p[2]);
    const double w0 = 1 - f[axis[0]];
    for (int c = 0; c < 3; ++c)
        out[c] *= w0;
    for (int s = 0; s < 3; ++s) {
        ++p[axis[s]];
        const double w = f[axis[s]] - (s < 2 ? f[axis[s + 1]] : 0.0);
        const Rgb e = entry(lut, p[0], p[1], p[2]);
        for (int c = 0; c < 3; ++c)
            out[c] += w * e[c];
    }
    return out;
}

// 1D: each channel linear between its two entries.
inline Rgb lut1d(const CubeLut& lut, const Rgb& x) {
    const int n = int(lut.size);
    Rgb out;
    for (int c = 0; c < 3; ++c) {
        double t = (x[c] - lut.domain_min[c]) / (double(lut.domain_max[c]) - lut.domain_min[c]);
        t = std::clamp(t, 0.0, 1.0) * (n - 1);
        const int i0 = std::min(int(std::floor(t)), n - 2);
        const double f = t - i0;
        out[c] = (1 - f) * lut.data[3 * i0 + c] + f * lut.data[3 * (i0 + 1) + c];
    }
    return out;
}

} // namespace ag::ref::grade
