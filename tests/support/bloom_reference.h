#pragma once
// fp64 CPU references for bloom and glow: the oracles the GPU output is measured against.
// Written from the definitions, in a different form from the shaders: the Gaussian PSF by
// the method of images (mirror borders) instead of a reflected gather; the pyramid as
// Jimenez' literal 13 bilinear taps and 9 tent taps on explicitly resampled arrays, each
// level carried up on its own (no running mean), instead of composed texel weights.
// This pyramid is the same algorithm as the shaders' in another form, so it shares their
// definition of the filters; support/bloom_psf.h is the independent check of that
// definition (the PSF from the published tap weights, by the noble identities).
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace ag::ref::bloom {

// One colour channel.
struct Plane {
    int w = 0, h = 0;
    std::vector<double> v;
    Plane() = default;
    Plane(int width, int height, double fill = 0.0)
        : w(width), h(height), v(size_t(width) * size_t(height), fill) {}
    double& at(int x, int y) { return v[size_t(y) * size_t(w) + size_t(x)]; }
    double at(int x, int y) const { return v[size_t(y) * size_t(w) + size_t(x)]; }
    double sum() const {
        double s = 0;
        for (double x : v)
            s += x;
        return s;
    }
    double max() const { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }
};

// The soft-knee threshold: 0 below t-k, x-t above t+k, (x-t+k)^2/(4k) between.
inline double soft_threshold(double x, double t, double k) {
    if (k <= 0) return std::max(x - t, 0.0);
    if (x <= t - k) return 0.0;
    if (x >= t + k) return x - t;
    return (x - t + k) * (x - t + k) / (4.0 * k);
}

// Half-sample symmetric mirror of index i into [0, n).
inline int mirror(long i, int n) {
    const long period = 2L * n;
    long r = i % period;
    if (r < 0) r += period;
    return int(r < n ? r : period - 1 - r);
}

// 1D response at x in [0, n) to a unit impulse at p, for the sampled Gaussian of sigma
// normalised over its support (|k| <= radius; radius < 0: all integers), with mirrors at
// both borders: the sum of the kernel over every mirror image of p (p + 2nj, -1 - p + 2nj).
inline std::vector<double> gaussian_images_1d(int n, int p, double sigma, int radius) {
    std::vector<double> out(size_t(n), 0.0);
    if (sigma <= 0) {
        out[size_t(p)] = 1.0;
        return out;
    }
    const int support = radius >= 0 ? radius : int(std::ceil(14.0 * sigma)); // e^-98: nil
    double z = 0;
    for (int k = -support; k <= support; ++k)
        z += std::exp(-double(k) * k / (2 * sigma * sigma));
    const long span = 2L * n, reach = support + n;
    for (int x = 0; x < n; ++x)
        for (long j = -(reach / span) - 1; j <= reach / span + 1; ++j)
            for (long image : {p + span * j, -1 - p + span * j}) {
                const long k = x - image;
                if (std::labs(k) <= support)
                    out[size_t(x)] += std::exp(-double(k) * double(k) / (2 * sigma * sigma)) / z;
            }
    return out;
}

inline Plane gaussian_psf(int w, int h, int px, int py, double sigma, int radius = -1) {
    const std::vector<double> gx = gaussian_images_1d(w, px, sigma, radius);
    const std::vector<double> gy = gaussian_images_1d(h, py, sigma, radius);
    Plane out(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            out.at(x, y) = gx[size_t(x)] * gy[size_t(y)];
    return out;
}

// ---- the pyramid (Jimenez 2014) -----------------------------------------------------------

// Level geometry. Per axis the frame is stretched onto a domain of top * 2^n texels so that
// every level is exactly half the one above (a side of 1 stays 1): n = min(levels,
// ceil(log2 side)); top = round(side / 2^n); a side that ends at one texel takes 2^n, or
// 2^(n-1) (one halving fewer) when that is the smaller change of scale.
struct PyramidGeometry {
    std::vector<std::pair<int, int>> size; // [0] is the frame
    int domain_w = 1, domain_h = 1;
};

inline int halvings(int n) {
    int k = 0;
    while ((1L << k) < n)
        ++k;
    return k;
}

inline std::pair<int, int> pyramid_axis(int side, int levels) { // (halvings, domain)
    const int full = halvings(side), n = std::min(levels, full);
    if (n == 0) return {0, side};
    if (n == full) {
        const double up = double(1 << n) / side, down = side / double(1 << (n - 1));
        return up <= down ? std::pair{n, 1 << n} : std::pair{n - 1, 1 << (n - 1)};
    }
    return {n, std::max(1, int(std::lround(double(side) / (1 << n)))) << n};
}

inline PyramidGeometry pyramid_geometry(int w, int h, int levels) {
    PyramidGeometry g;
    const auto [nx, dw] = pyramid_axis(w, levels);
    const auto [ny, dh] = pyramid_axis(h, levels);
    g.domain_w = dw;
    g.domain_h = dh;
    g.size.push_back({w, h});
    for (int k = 1; k <= levels; ++k)
        g.size.push_back({dw >> std::min(k, nx), dh >> std::min(k, ny)});
    return g;
}

// Box resampling between a side of n pixels and a domain of m texels over the same extent:
// [j][x] = the length of domain texel j inside pixel x, in domain units.
inline std::vector<std::vector<double>> box_overlap(int n, int m) {
    std::vector<std::vector<double>> o(size_t(m), std::vector<double>(size_t(n), 0.0));
    const double s = double(m) / n;
    for (int j = 0; j < m; ++j)
        for (int x = 0; x < n; ++x)
            o[size_t(j)][size_t(x)] =
                std::max(0.0, std::min(j + 1.0, (x + 1) * s) - std::max(double(j), x * s));
    return o;
}

// Applies per-axis matrices: out(i, j) = sum_x,y mx[i][x] * my[j][y] * in(x, y).
inline Plane apply_axes(const Plane& in, const std::vector<std::vector<double>>& mx,
                        const std::vector<std::vector<double>>& my) {
    Plane rows(int(mx.size()), in.h);
    for (int y = 0; y < in.h; ++y)
        for (int i = 0; i < rows.w; ++i)
            for (int x = 0; x < in.w; ++x)
                rows.at(i, y) += mx[size_t(i)][size_t(x)] * in.at(x, y);
    Plane out(rows.w, int(my.size()));
    for (int j = 0; j < out.h; ++j)
        for (int y = 0; y < in.h; ++y)
            for (int i = 0; i < out.w; ++i)
                out.at(i, j) += my[size_t(j)][size_t(y)] * rows.at(i, y);
    return out;
}

// Frame -> domain: each texel the mean of the frame over it (a flat field stays flat).
inline Plane stretch(const Plane& frame, int dw, int dh) {
    return apply_axes(frame, box_overlap(frame.w, dw), box_overlap(frame.h, dh));
}

// Domain -> frame: each pixel the mean of the domain over it.
inline Plane unstretch(const Plane& domain, int w, int h) {
    auto transpose_mean = [](const std::vector<std::vector<double>>& o, int n, int m) {
        std::vector<std::vector<double>> t(size_t(n), std::vector<double>(size_t(m), 0.0));
        const double s = double(m) / n; // domain texels per pixel
        for (int j = 0; j < m; ++j)
            for (int x = 0; x < n; ++x)
                t[size_t(x)][size_t(j)] = o[size_t(j)][size_t(x)] / s;
        return t;
    };
    return apply_axes(domain, transpose_mean(box_overlap(w, domain.w), w, domain.w),
                      transpose_mean(box_overlap(h, domain.h), h, domain.h));
}

// One 13-tap downsample of a plane with even sides (or 1), borders mirrored.
inline Plane downsample13(const Plane& src, bool karis) {
    auto texel = [&](int x, int y) { return src.at(mirror(x, src.w), mirror(y, src.h)); };
    // A bilinear tap at the texel corner (u, v): the mean of the 2x2 texels around it.
    auto tap = [&](int u, int v) {
        return 0.25 * (texel(u - 1, v - 1) + texel(u, v - 1) + texel(u - 1, v) + texel(u, v));
    };
    Plane dst((src.w + 1) / 2, (src.h + 1) / 2);
    for (int dy = 0; dy < dst.h; ++dy)
        for (int dx = 0; dx < dst.w; ++dx) {
            const int cx = 2 * dx + 1, cy = 2 * dy + 1;
            // Five groups of four taps: the inner box, then one box per corner.
            double group[5];
            const double alpha[5] = {0.5, 0.125, 0.125, 0.125, 0.125};
            group[0] = 0.25 * (tap(cx - 1, cy - 1) + tap(cx + 1, cy - 1) + tap(cx - 1, cy + 1) +
                               tap(cx + 1, cy + 1));
            int g = 1;
            for (int sy : {-1, 1})
                for (int sx : {-1, 1})
                    group[g++] = 0.25 * (tap(cx, cy) + tap(cx + 2 * sx, cy) + tap(cx, cy + 2 * sy) +
                                         tap(cx + 2 * sx, cy + 2 * sy));
            double num = 0, den = 0;
            for (int i = 0; i < 5; ++i) {
                // Grey input: the Rec. 709 luminance of (v, v, v) is v.
                const double wgt = karis ? alpha[i] / (1.0 + group[i]) : alpha[i];
                num += wgt * group[i];
                den += wgt;
            }
            dst.at(dx, dy) = num / den;
        }
    return dst;
}

// The tent upsample of `low` onto pw x ph (twice low's size, or 1 on a side of 1): nine
// bilinear taps one low texel apart, weights [1 2 1] x [1 2 1] / 16, low mirrored.
inline Plane upsample_tent(const Plane& low, int pw, int ph) {
    auto texel = [&](int x, int y) { return low.at(mirror(x, low.w), mirror(y, low.h)); };
    auto bilinear = [&](double u, double v) {
        const double fx = u - 0.5, fy = v - 0.5;
        const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
        const double ax = fx - x0, ay = fy - y0;
        return (1 - ax) * (1 - ay) * texel(x0, y0) + ax * (1 - ay) * texel(x0 + 1, y0) +
               (1 - ax) * ay * texel(x0, y0 + 1) + ax * ay * texel(x0 + 1, y0 + 1);
    };
    const double t[3] = {0.25, 0.5, 0.25};
    Plane out(pw, ph);
    for (int y = 0; y < ph; ++y)
        for (int x = 0; x < pw; ++x) {
            const double u = (x + 0.5) * 0.5, v = (y + 0.5) * 0.5;
            double s = 0;
            for (int j = -1; j <= 1; ++j)
                for (int i = -1; i <= 1; ++i)
                    s += t[i + 1] * t[j + 1] * bilinear(u + i, v + j);
            out.at(x, y) = s;
        }
    return out;
}

// The pyramid's light at full resolution: sum_k weights[k-1] * up^k(down^k(thresholded)),
// through the stretch and back. `weights` has one entry per level used (the node clamps the
// level count to the image first).
inline Plane pyramid_light(const Plane& thresholded, const std::vector<double>& weights,
                           bool karis) {
    const int levels = int(weights.size());
    const PyramidGeometry g = pyramid_geometry(thresholded.w, thresholded.h, levels);
    std::vector<Plane> down = {stretch(thresholded, g.domain_w, g.domain_h)};
    for (int k = 1; k <= levels; ++k)
        down.push_back(downsample13(down.back(), karis && k == 1));
    Plane light(thresholded.w, thresholded.h);
    for (int k = 1; k <= levels; ++k) {
        if (weights[size_t(k - 1)] == 0) continue;
        Plane p = down[size_t(k)];
        for (int j = k - 1; j >= 0; --j)
            p = upsample_tent(p, down[size_t(j)].w, down[size_t(j)].h);
        p = unstretch(p, thresholded.w, thresholded.h);
        for (size_t i = 0; i < p.v.size(); ++i)
            light.v[i] += weights[size_t(k - 1)] * p.v[i];
    }
    return light;
}

// Variance (px^2, per axis) of the pyramid's level-k PSF: each downsample adds 1.75 of its
// source texels^2 (4-box 1.25 + [1 2 1]/4 tent 0.5), each upsample 0.6875 of its low texels^2
// (tent 0.5 + bilinear at 1/4, 3/4: 0.1875); in full-resolution pixels the sum over the
// k levels is 4.5 (4^k - 1) / 3.
inline double pyramid_level_variance(int k) {
    return 1.5 * (std::pow(4.0, k) - 1.0);
}

// The target PSF the pyramid approximates: the weighted mixture of mirror-bordered Gaussians
// with the levels' variances, in domain texels, so divided by the stretch^2 per axis.
inline Plane pyramid_target_psf(int w, int h, int px, int py, const std::vector<double>& weights) {
    const PyramidGeometry g = pyramid_geometry(w, h, int(weights.size()));
    const double sx = double(g.domain_w) / w, sy = double(g.domain_h) / h;
    Plane out(w, h);
    for (size_t k = 1; k <= weights.size(); ++k) {
        if (weights[k - 1] == 0) continue;
        const double sigma = std::sqrt(pyramid_level_variance(int(k)));
        const std::vector<double> gx = gaussian_images_1d(w, px, sigma / sx, -1);
        const std::vector<double> gy = gaussian_images_1d(h, py, sigma / sy, -1);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                out.at(x, y) += weights[k - 1] * gx[size_t(x)] * gy[size_t(y)];
    }
    return out;
}

// Blend of the node's output: 0 additive, 1 screen (on the part of the base below 1).
inline double blend(double base, double light, int mode) {
    return mode == 0 ? base + light : base + light * std::max(1.0 - base, 0.0);
}

} // namespace ag::ref::bloom
