#include "engine/metrics/ssim.h"

#include "engine/metrics/plane.h"

#include <cmath>
#include <limits>

namespace ag::metrics {

namespace {

Plane luma(const Image& img) {
    Plane p(img.width, img.height);
    for (size_t i = 0; i < p.v.size(); ++i) {
        const Vec3 c = display_rgb(img, i);
        p.v[i] = float(0.298936 * c[0] + 0.587043 * c[1] + 0.114021 * c[2]);
    }
    return p;
}

Plane product(const Plane& a, const Plane& b) {
    Plane p(a.width, a.height);
    for (size_t i = 0; i < p.v.size(); ++i)
        p.v[i] = a.v[i] * b.v[i];
    return p;
}

} // namespace

SsimResult ssim(const Image& a, const Image& b) {
    require_same_size(a, b);
    SsimResult r;
    if (a.width < kSsimWindow || a.height < kSsimWindow) {
        r.mean = std::numeric_limits<double>::quiet_NaN();
        return r;
    }
    // The 2-D Gaussian is separable: g(x, y) = g(x) g(y), each factor normalised to 1.
    std::vector<double> g(kSsimWindow);
    double sum = 0.0;
    for (uint32_t i = 0; i < kSsimWindow; ++i) {
        const double d = double(i) - double(kSsimWindow / 2);
        sum += g[i] = std::exp(-d * d / (2.0 * 1.5 * 1.5));
    }
    for (double& v : g)
        v /= sum;

    const Plane x = luma(a), y = luma(b);
    const Plane mx = convolve_separable(x, g, g), my = convolve_separable(y, g, g);
    const Plane sxx = convolve_separable(product(x, x), g, g);
    const Plane syy = convolve_separable(product(y, y), g, g);
    const Plane sxy = convolve_separable(product(x, y), g, g);

    const double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03; // (K1 L)^2, (K2 L)^2 with L = 1
    const uint32_t rad = kSsimWindow / 2;
    r.width = a.width - 2 * rad;
    r.height = a.height - 2 * rad;
    r.map.resize(size_t(r.width) * r.height);
    double total = 0.0;
    for (uint32_t j = 0; j < r.height; ++j)
        for (uint32_t i = 0; i < r.width; ++i) {
            const uint32_t px = i + rad, py = j + rad;
            const double m1 = mx.at(px, py), m2 = my.at(px, py);
            const double v1 = sxx.at(px, py) - m1 * m1, v2 = syy.at(px, py) - m2 * m2;
            const double cov = sxy.at(px, py) - m1 * m2;
            const double s = ((2.0 * m1 * m2 + C1) * (2.0 * cov + C2)) /
                             ((m1 * m1 + m2 * m2 + C1) * (v1 + v2 + C2));
            r.map[size_t(j) * r.width + i] = float(s);
            total += s;
        }
    r.mean = total / double(r.map.size());
    return r;
}

} // namespace ag::metrics
