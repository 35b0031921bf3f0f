#include "engine/metrics/compare.h"

#include "engine/metrics/ciede2000.h"
#include "engine/metrics/colour.h"
#include "engine/metrics/flip.h"
#include "engine/metrics/plane.h"
#include "engine/metrics/ssim.h"

#include <algorithm>
#include <cmath>

namespace ag::metrics {

namespace {

// The image as linear RGB (3 channels): decoded from sRGB if display-encoded.
Image to_linear(const Image& img, Encoding e) {
    Image out(img.width, img.height, 3);
    for (size_t i = 0; i < img.pixel_count(); ++i) {
        Vec3 c = e == Encoding::Display ? display_rgb(img, i) : pixel_rgb(img, i);
        for (int k = 0; k < 3; ++k)
            out.data[i * 3 + k] = float(e == Encoding::Display ? srgb_to_linear(c[k]) : c[k]);
    }
    return out;
}

// The image as display-encoded sRGB (3 channels): linear values clamped and encoded.
Image to_display(const Image& img, Encoding e) {
    Image out(img.width, img.height, 3);
    for (size_t i = 0; i < img.pixel_count(); ++i) {
        const Vec3 c = display_rgb(img, i);
        for (int k = 0; k < 3; ++k)
            out.data[i * 3 + k] = float(e == Encoding::Linear ? linear_to_srgb(c[k]) : c[k]);
    }
    return out;
}

// Over every RGB value of two 3-channel images of one size.
void rmse_and_max(const Image& a, const Image& b, Comparison& c) {
    double sq = 0.0;
    for (size_t i = 0; i < a.data.size(); ++i) {
        const double d = double(a.data[i]) - b.data[i];
        sq += d * d;
        c.max_abs = std::max(c.max_abs, std::abs(d));
    }
    c.rmse = a.data.empty() ? 0.0 : std::sqrt(sq / double(a.data.size()));
}

size_t rank_index(size_t n, double p) {
    const size_t r = size_t(std::ceil(p / 100.0 * double(n)));
    return std::min(n, std::max<size_t>(r, 1)) - 1;
}

} // namespace

Distribution distribution(std::vector<float> v) {
    Distribution d;
    if (v.empty()) return d;
    double sum = 0.0;
    for (float x : v)
        sum += x;
    d.mean = sum / double(v.size());
    std::sort(v.begin(), v.end());
    d.p95 = v[rank_index(v.size(), 95.0)];
    d.p99 = v[rank_index(v.size(), 99.0)];
    d.max = v.back();
    return d;
}

Comparison compare(const Image& reference, Encoding re, const Image& test, Encoding te,
                   double ppd) {
    require_same_size(reference, test);
    Comparison c;
    c.ppd = ppd;
    c.linear = re == Encoding::Linear || te == Encoding::Linear;
    const Image ref_d = to_display(reference, re), test_d = to_display(test, te);
    if (c.linear) {
        const Image ref_l = to_linear(reference, re), test_l = to_linear(test, te);
        c.flip_map = flip_hdr(ref_l, test_l, ppd);
        rmse_and_max(ref_l, test_l, c);
    } else {
        c.flip_map = flip_ldr(ref_d, test_d, ppd);
        rmse_and_max(ref_d, test_d, c);
    }
    c.de2000_map = ciede2000_map(ref_d, test_d);
    c.flip = distribution(c.flip_map);
    c.de2000 = distribution(c.de2000_map);
    c.ssim = ssim(ref_d, test_d).mean;
    return c;
}

Perceptual perceptual(const Image& reference_display, const Image& test_display) {
    Perceptual p;
    p.flip_mean = distribution(flip_ldr(reference_display, test_display, default_ppd())).mean;
    p.de2000_p99 = distribution(ciede2000_map(reference_display, test_display)).p99;
    return p;
}

} // namespace ag::metrics
