#include "engine/metrics/plane.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace ag::metrics {

void require_same_size(const Image& a, const Image& b) {
    auto ok = [](const Image& i) {
        return (i.channels == 1 || i.channels == 3 || i.channels == 4) &&
               i.data.size() == i.pixel_count() * i.channels;
    };
    if (!ok(a) || !ok(b)) throw std::invalid_argument("metrics: an image needs 1, 3 or 4 channels");
    if (a.width != b.width || a.height != b.height)
        throw std::invalid_argument("metrics: sizes differ (" + std::to_string(a.width) + "x" +
                                    std::to_string(a.height) + " and " + std::to_string(b.width) +
                                    "x" + std::to_string(b.height) + ")");
}

Vec3 pixel_rgb(const Image& img, size_t i) {
    const float* p = &img.data[i * img.channels];
    if (img.channels == 1) return {p[0], p[0], p[0]};
    return {p[0], p[1], p[2]};
}

Vec3 display_rgb(const Image& img, size_t i) {
    Vec3 c = pixel_rgb(img, i);
    for (double& v : c)
        v = v > 0.0 ? std::min(v, 1.0) : 0.0; // also NaN -> 0
    return c;
}

int64_t mirror_index(int64_t i, int64_t n) {
    const int64_t period = 2 * n;
    i %= period;
    if (i < 0) i += period;
    return i < n ? i : period - 1 - i;
}

Plane convolve_separable(const Plane& in, const std::vector<double>& kx,
                         const std::vector<double>& ky) {
    const int64_t w = in.width, h = in.height;
    const int64_t rx = int64_t(kx.size()) / 2, ry = int64_t(ky.size()) / 2;
    Plane rows(in.width, in.height), out(in.width, in.height);
    std::vector<int64_t> ix(size_t(w + 2 * rx));
    for (int64_t x = -rx; x < w + rx; ++x)
        ix[size_t(x + rx)] = mirror_index(x, w);
    for (int64_t y = 0; y < h; ++y) {
        const float* src = &in.v[size_t(y * w)];
        float* dst = &rows.v[size_t(y * w)];
        for (int64_t x = 0; x < w; ++x) {
            double s = 0.0;
            for (int64_t k = 0; k < int64_t(kx.size()); ++k)
                s += kx[size_t(k)] * src[ix[size_t(x + k)]];
            dst[x] = float(s);
        }
    }
    std::vector<double> acc(static_cast<size_t>(w));
    for (int64_t y = 0; y < h; ++y) {
        std::fill(acc.begin(), acc.end(), 0.0);
        for (int64_t k = 0; k < int64_t(ky.size()); ++k) {
            const float* src = &rows.v[size_t(mirror_index(y + k - ry, h) * w)];
            const double c = ky[size_t(k)];
            for (int64_t x = 0; x < w; ++x)
                acc[size_t(x)] += c * src[x];
        }
        float* dst = &out.v[size_t(y * w)];
        for (int64_t x = 0; x < w; ++x)
            dst[x] = float(acc[size_t(x)]);
    }
    return out;
}

} // namespace ag::metrics
