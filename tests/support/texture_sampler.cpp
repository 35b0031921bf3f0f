#include "support/texture_sampler.h"

#include <algorithm>
#include <cmath>

namespace ag::rt {

TextureSampler::TextureSampler(const scene::Texture& t) : sampler_(t.sampler) {
    levels_.emplace_back(t.rgba.begin(), t.rgba.end());
    sizes_.push_back({long(t.width), long(t.height)});
    while ((sizes_.back()[0] > 1 || sizes_.back()[1] > 1) && levels_.size() < 16) {
        const long w = sizes_.back()[0], h = sizes_.back()[1];
        const long nw = std::max(1L, w / 2), nh = std::max(1L, h / 2);
        std::vector<double> next(size_t(nw * nh * 4), 0.0);
        const std::vector<double>& src = levels_.back();
        for (long y = 0; y < nh; ++y)
            for (long x = 0; x < nw; ++x)
                for (long dy = 0; dy < 2; ++dy)
                    for (long dx = 0; dx < 2; ++dx) {
                        const long sx = std::min(2 * x + dx, w - 1),
                                   sy = std::min(2 * y + dy, h - 1);
                        for (int c = 0; c < 4; ++c)
                            next[size_t((y * nw + x) * 4 + c)] +=
                                0.25 * src[size_t((sy * w + sx) * 4 + c)];
                    }
        levels_.push_back(std::move(next));
        sizes_.push_back({nw, nh});
    }
}

std::array<double, 4> TextureSampler::texel(size_t l, long x, long y) const {
    auto wrap = [](long i, long n, scene::Sampler::Wrap mode) {
        switch (mode) {
        case scene::Sampler::Wrap::ClampToEdge:
            return std::clamp(i, 0L, n - 1);
        case scene::Sampler::Wrap::MirroredRepeat: {
            const long m = ((i % (2 * n)) + 2 * n) % (2 * n);
            return m < n ? m : 2 * n - 1 - m;
        }
        default:
            return ((i % n) + n) % n;
        }
    };
    const long w = sizes_[l][0], h = sizes_[l][1];
    const size_t at = size_t((wrap(y, h, sampler_.wrap_t) * w + wrap(x, w, sampler_.wrap_s)) * 4);
    const std::vector<double>& v = levels_[l];
    return {v[at], v[at + 1], v[at + 2], v[at + 3]};
}

std::array<double, 4> TextureSampler::level(size_t l, const double uv[2], bool linear) const {
    const double x = uv[0] * double(sizes_[l][0]), y = uv[1] * double(sizes_[l][1]);
    if (!linear) return texel(l, long(std::floor(x)), long(std::floor(y)));
    const double xs = x - 0.5, ys = y - 0.5;
    const long x0 = long(std::floor(xs)), y0 = long(std::floor(ys));
    const double fx = xs - std::floor(xs), fy = ys - std::floor(ys);
    const auto a = texel(l, x0, y0), b = texel(l, x0 + 1, y0), c = texel(l, x0, y0 + 1),
               d = texel(l, x0 + 1, y0 + 1);
    std::array<double, 4> out{};
    for (int k = 0; k < 4; ++k)
        out[size_t(k)] = (1 - fy) * ((1 - fx) * a[size_t(k)] + fx * b[size_t(k)]) +
                         fy * ((1 - fx) * c[size_t(k)] + fx * d[size_t(k)]);
    return out;
}

std::array<double, 4> TextureSampler::sample(const double uv[2], const double dx[2],
                                             const double dy[2]) const {
    const double w = double(sizes_[0][0]), h = double(sizes_[0][1]);
    const double rho = std::max(std::hypot(dx[0] * w, dx[1] * h), std::hypot(dy[0] * w, dy[1] * h));
    const double lambda = std::log2(rho);
    if (!(lambda > 0)) return level(0, uv, sampler_.mag_linear);
    if (!sampler_.mipmaps) return level(0, uv, sampler_.min_linear);
    const double last = double(levels_.size() - 1);
    if (!sampler_.mip_linear)
        return level(size_t(std::min(std::ceil(lambda + 0.5) - 1, last)), uv, sampler_.min_linear);
    const double lo = std::min(std::floor(lambda), last), hi = std::min(lo + 1, last);
    const double f = lambda >= last ? 0.0 : lambda - std::floor(lambda);
    const auto a = level(size_t(lo), uv, sampler_.min_linear);
    const auto b = level(size_t(hi), uv, sampler_.min_linear);
    std::array<double, 4> out{};
    for (size_t k = 0; k < 4; ++k)
        out[k] = (1 - f) * a[k] + f * b[k];
    return out;
}

} // namespace ag::rt
