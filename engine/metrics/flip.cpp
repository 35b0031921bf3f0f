#include "engine/metrics/flip.h"

#include "engine/metrics/colour.h"
#include "engine/metrics/plane.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

namespace ag::metrics {

namespace {

constexpr double kPi = std::numbers::pi;

// The paper's constants (section 4 and 5).
constexpr double kQc = 0.7;                // exponent on the HyAB distance
constexpr double kPc = 0.4, kPt = 0.95;    // redistribution: 40 % of cmax -> 95 % of output
constexpr double kQf = 0.5;                // exponent on the feature difference
constexpr double kFeatureWidthDeg = 0.082; // peak-to-trough of the edge detector

// Spatial CSFs as sums of two Gaussians, S(x) = sum a_k sqrt(pi/b_k) exp(-pi^2 x^2 / b_k),
// x in degrees: achromatic (Y), red-green (Cx), blue-yellow (Cz).
struct Csf {
    double a1, b1, a2, b2;
};
constexpr Csf kCsf[3] = {
    {1.0, 0.0047, 0.0, 1e-5}, {1.0, 0.0053, 0.0, 1e-5}, {34.1, 0.04, 13.5, 0.025}};
constexpr double kCsfMaxB = 0.04; // sets the filter radius for all three

using Linear = std::function<Vec3(size_t)>; // pixel index -> linear RGB in [0,1]

// The CSF filter of one channel as terms weight * (g (x) g), each g a 1-D Gaussian
// normalised to 1, the weights summing to 1 (the 2-D kernel is normalised to 1).
struct SeparableSum {
    std::vector<double> weights;
    std::vector<std::vector<double>> taps;
};

SeparableSum csf_filter(const Csf& c, double ppd) {
    const int r = int(std::ceil(3.0 * std::sqrt(kCsfMaxB / (2.0 * kPi * kPi)) * ppd));
    SeparableSum f;
    double total = 0.0;
    for (auto [a, b] : {std::pair{c.a1, c.b1}, std::pair{c.a2, c.b2}}) {
        if (a == 0.0) continue;
        std::vector<double> g(size_t(2 * r + 1));
        double sum = 0.0;
        for (int i = -r; i <= r; ++i) {
            const double x = i / ppd;
            sum += g[size_t(i + r)] = std::exp(-kPi * kPi * x * x / b);
        }
        for (double& v : g)
            v /= sum;
        // This term's share of the 2-D kernel's sum: a sqrt(pi/b) (sum g)^2.
        f.weights.push_back(a * std::sqrt(kPi / b) * sum * sum);
        f.taps.push_back(std::move(g));
        total += f.weights.back();
    }
    for (double& w : f.weights)
        w /= total;
    return f;
}

// The feature detectors' 1-D factors: the 2-D kernels are d(x) g(y) (x direction) and
// g(x) d(y) (y direction), normalised so that the positive weights sum to 1 and the
// negative to -1; g is normalised to 1, so that normalisation falls on d alone.
struct FeatureFilters {
    std::vector<double> gauss, edge, point;
};

FeatureFilters feature_filters(double ppd) {
    const double sd = 0.5 * kFeatureWidthDeg * ppd; // in pixels
    const int r = int(std::ceil(3.0 * sd));
    FeatureFilters f;
    for (int i = -r; i <= r; ++i) {
        const double g = std::exp(-double(i) * i / (2.0 * sd * sd));
        f.gauss.push_back(g);
        f.edge.push_back(-i * g);
        f.point.push_back((double(i) * i / (sd * sd) - 1.0) * g);
    }
    auto normalise = [](std::vector<double>& k) {
        double pos = 0.0, neg = 0.0;
        for (double v : k)
            (v > 0.0 ? pos : neg) += v;
        for (double& v : k)
            v = v > 0.0 ? v / pos : (neg < 0.0 ? v / -neg : v);
    };
    double gs = 0.0;
    for (double v : f.gauss)
        gs += v;
    for (double& v : f.gauss)
        v /= gs;
    normalise(f.edge);
    normalise(f.point);
    return f;
}

// CIELAB with the Hunt adjustment: chroma scales with lightness (a*, b* times L*/100).
Vec3 hunt_lab(const Vec3& linear_rgb) {
    Vec3 lab = linear_rgb_to_lab(linear_rgb);
    lab[1] *= 0.01 * lab[0];
    lab[2] *= 0.01 * lab[0];
    return lab;
}

// HyAB (Abasi et al. 2020): city-block in lightness, Euclidean in chroma.
double hyab(const Vec3& a, const Vec3& b) {
    return std::abs(a[0] - b[0]) + std::hypot(a[1] - b[1], a[2] - b[2]);
}

// What FLIP needs of one image: filtered YCxCz and the normalised luminance's features.
struct Prepared {
    Plane filtered[3];
    Plane edge, point; // magnitudes of the detector responses
};

Prepared prepare(uint32_t w, uint32_t h, const Linear& rgb, double ppd) {
    Plane ycxcz[3] = {Plane(w, h), Plane(w, h), Plane(w, h)};
    Plane lum(w, h);
    for (size_t i = 0; i < size_t(w) * h; ++i) {
        const Vec3 c = xyz_to_ycxcz(linear_rgb_to_xyz(rgb(i)));
        for (int k = 0; k < 3; ++k)
            ycxcz[k].v[i] = float(c[k]);
        lum.v[i] = float((c[0] + 16.0) / 116.0); // Y / Y_white, in [0,1]
    }
    Prepared p;
    for (int k = 0; k < 3; ++k) {
        const SeparableSum f = csf_filter(kCsf[k], ppd);
        p.filtered[k] = Plane(w, h);
        for (size_t t = 0; t < f.taps.size(); ++t) {
            const Plane part = convolve_separable(ycxcz[k], f.taps[t], f.taps[t]);
            for (size_t i = 0; i < part.v.size(); ++i)
                p.filtered[k].v[i] += float(f.weights[t] * part.v[i]);
        }
    }
    const FeatureFilters ff = feature_filters(ppd);
    auto magnitude = [&](const std::vector<double>& d) {
        const Plane fx = convolve_separable(lum, d, ff.gauss);
        const Plane fy = convolve_separable(lum, ff.gauss, d);
        Plane m(w, h);
        for (size_t i = 0; i < m.v.size(); ++i)
            m.v[i] = std::hypot(fx.v[i], fy.v[i]);
        return m;
    };
    p.edge = magnitude(ff.edge);
    p.point = magnitude(ff.point);
    return p;
}

std::vector<float> flip_core(uint32_t w, uint32_t h, const Linear& ref, const Linear& test,
                             double ppd) {
    const Prepared r = prepare(w, h, ref, ppd), t = prepare(w, h, test, ppd);
    // The largest colour distance, between green and blue, sets the scale.
    const double cmax = std::pow(hyab(hunt_lab({0.0, 1.0, 0.0}), hunt_lab({0.0, 0.0, 1.0})), kQc);
    auto filtered_lab = [](const Prepared& p, size_t i) {
        Vec3 rgb = xyz_to_linear_rgb(
            ycxcz_to_xyz({p.filtered[0].v[i], p.filtered[1].v[i], p.filtered[2].v[i]}));
        for (double& v : rgb)
            v = std::clamp(v, 0.0, 1.0);
        return hunt_lab(rgb);
    };
    std::vector<float> out(size_t(w) * h);
    for (size_t i = 0; i < out.size(); ++i) {
        const double e = std::pow(hyab(filtered_lab(r, i), filtered_lab(t, i)), kQc);
        const double dc = e < kPc * cmax
                              ? kPt / (kPc * cmax) * e
                              : kPt + (e - kPc * cmax) / (cmax - kPc * cmax) * (1.0 - kPt);
        const double df = std::pow(
            std::max(std::abs(r.edge.v[i] - t.edge.v[i]), std::abs(r.point.v[i] - t.point.v[i])) /
                std::numbers::sqrt2,
            kQf);
        out[i] = float(std::pow(std::min(dc, 1.0), 1.0 - df));
    }
    return out;
}

// The paper's tone mapper: Narkowicz's fit of ACES on 0.6 x the input,
// t(x) = (k0 x^2 + k1 x) / (k3 x^2 + k4 x + k5).
constexpr double kTm[6] = {0.6 * 0.6 * 2.51, 0.6 * 0.03, 0.0, 0.6 * 0.6 * 2.43, 0.6 * 0.59, 0.14};

double tone_map(double x) {
    return std::clamp((kTm[0] * x * x + kTm[1] * x) / (kTm[3] * x * x + kTm[4] * x + kTm[5]), 0.0,
                      1.0);
}

// The input that tone-maps to t: the positive root of (k0 - t k3) x^2 + (k1 - t k4) x - t k5.
double tone_map_inverse(double t) {
    const double a = kTm[0] - t * kTm[3], b = kTm[1] - t * kTm[4], c = -t * kTm[5];
    return (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
}

double luminance(const Vec3& rgb) {
    return linear_rgb_to_xyz(rgb)[1];
}

Vec3 non_negative(const Image& img, size_t i) {
    Vec3 c = pixel_rgb(img, i);
    for (double& v : c)
        v = v > 0.0 ? v : 0.0; // also NaN -> 0
    return c;
}

} // namespace

double pixels_per_degree(double distance_m, double width_m, double width_px) {
    return distance_m * (width_px / width_m) * kPi / 180.0;
}

double default_ppd() {
    return pixels_per_degree(0.7, 0.7, 3840.0);
}

std::vector<float> flip_linear(const Image& reference, const Image& test, double ppd) {
    require_same_size(reference, test);
    return flip_core(
        reference.width, reference.height, [&](size_t i) { return display_rgb(reference, i); },
        [&](size_t i) { return display_rgb(test, i); }, ppd);
}

std::vector<float> flip_ldr(const Image& reference, const Image& test, double ppd) {
    require_same_size(reference, test);
    auto decode = [](const Image& img) {
        return [&img](size_t i) {
            Vec3 c = display_rgb(img, i);
            for (double& v : c)
                v = srgb_to_linear(v);
            return c;
        };
    };
    return flip_core(reference.width, reference.height, decode(reference), decode(test), ppd);
}

HdrExposures hdr_exposures(const Image& reference) {
    std::vector<float> y(reference.pixel_count());
    for (size_t i = 0; i < y.size(); ++i)
        y[i] = float(luminance(non_negative(reference, i)));
    HdrExposures e;
    if (y.empty()) return e;
    std::nth_element(y.begin(), y.begin() + y.size() / 2, y.end());
    const double median = y[y.size() / 2];
    const double ymax = std::max(double(*std::max_element(y.begin(), y.end())), 1e-6);
    // Our guard, not the paper's: a black median would ask for infinitely many exposures,
    // so the range is held to 16 stops below the maximum.
    const double ymedian = std::max(median, ymax * std::exp2(-16.0));
    const double x85 = tone_map_inverse(0.85);
    e.start = std::log2(x85 / ymax);
    e.stop = std::log2(x85 / ymedian);
    e.count = std::max(2, int(std::ceil(e.stop - e.start)));
    return e;
}

std::vector<float> flip_hdr(const Image& reference, const Image& test, double ppd) {
    require_same_size(reference, test);
    const HdrExposures e = hdr_exposures(reference);
    std::vector<float> out(reference.pixel_count(), 0.0f);
    for (int k = 0; k < e.count; ++k) {
        const double scale = std::exp2(e.start + k * (e.stop - e.start) / (e.count - 1));
        auto exposed = [scale](const Image& img) {
            return [&img, scale](size_t i) {
                Vec3 c = non_negative(img, i);
                for (double& v : c)
                    v = tone_map(scale * v);
                return c;
            };
        };
        const std::vector<float> m =
            flip_core(reference.width, reference.height, exposed(reference), exposed(test), ppd);
        for (size_t i = 0; i < out.size(); ++i)
            out[i] = std::max(out[i], m[i]);
    }
    return out;
}

} // namespace ag::metrics
