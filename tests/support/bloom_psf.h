#pragma once
// The bloom pyramid's point-spread function in fp64, derived from the definitions of its two
// filters (Jimenez 2014, "Next Generation Post Processing in Call of Duty: Advanced
// Warfare"), not from the shaders' loops nor from bloom_reference.h's step-by-step pyramid:
//   - the downsample: 13 bilinear taps around the destination texel's centre (a corner of
//     the source grid), each a point sample of the bilinear interpolant: centre 0.125,
//     diagonals (+-1, +-1) 0.125, axis taps (+-2, 0), (0, +-2) 0.0625, corners (+-2, +-2)
//     0.03125 (the paper's five 4-tap boxes weighted 1/2 and 4 x 1/8, expanded);
//   - the upsample: a 3x3 tent [1 2 1] x [1 2 1] / 16 of bilinear taps one low texel apart,
//     around the high texel's centre.
// Each filter is first turned into its kernel on the texel grid by evaluating the bilinear
// hat at the tap positions; a chain of k downsamples is then one convolution with
//     E_k = E_(k-1) * (K upsampled by 2^(k-1))            (the noble identity)
// followed by sampling every 2^k pixels, and likewise the k upsamples with F_k; the
// level-k PSF of an impulse at p is  sum_q F_k(x - 2^k q) E_k(p - 2^k q).
// On an unbounded grid: valid where the PSF does not reach the frame's borders (the caller
// picks a frame and an impulse far enough inside), a frame of 2^n texels (no stretch), and
// no Karis average. Weights of the 13 taps are parameters, so a test can show how far a
// changed kernel moves the PSF.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace ag::ref::bloom_psf {

// The bilinear interpolant's weight of texel t (centre t + 0.5) at position u.
inline double hat(double u, int t) {
    return std::max(0.0, 1.0 - std::abs(u - (t + 0.5)));
}

// A kernel on integer offsets [lo, lo + n) per axis, row-major.
struct Kernel2 {
    int lo = 0, n = 0;
    std::vector<double> v;
    Kernel2(int lo_, int n_) : lo(lo_), n(n_), v(size_t(n_) * size_t(n_), 0.0) {}
    double at(int x, int y) const {
        x -= lo, y -= lo;
        return x < 0 || y < 0 || x >= n || y >= n ? 0.0 : v[size_t(y) * size_t(n) + size_t(x)];
    }
    double& ref(int x, int y) { return v[size_t(y - lo) * size_t(n) + size_t(x - lo)]; }
};

struct DownTaps {
    double centre = 0.125, diagonal = 0.125, axis = 0.0625, corner = 0.03125;
};

// The 13-tap downsample as a kernel on source texels: destination texel d reads source
// texel 2d + m with weight K(m), m in [-2, 3] per axis. Tap (i, j) sits at source position
// (2d + 1 + i, 2d + 1 + j).
inline Kernel2 down_kernel(const DownTaps& w) {
    Kernel2 k(-2, 6);
    for (int j = -2; j <= 2; ++j)
        for (int i = -2; i <= 2; ++i) {
            const int ai = std::abs(i), aj = std::abs(j);
            double tap = 0;
            if (ai == 0 && aj == 0)
                tap = w.centre;
            else if (ai == 1 && aj == 1)
                tap = w.diagonal;
            else if ((ai == 2 && aj == 0) || (ai == 0 && aj == 2))
                tap = w.axis;
            else if (ai == 2 && aj == 2)
                tap = w.corner;
            if (tap == 0) continue;
            for (int my = -2; my <= 3; ++my)
                for (int mx = -2; mx <= 3; ++mx)
                    k.ref(mx, my) += tap * hat(1.0 + i, mx) * hat(1.0 + j, my);
        }
    return k;
}

// The tent upsample as a 1D kernel (it is separable): high texel 2q + r reads low texel q
// with weight f(r), r in [-3, 4]. High texel j's centre is at (j + 0.5) / 2 in low units.
inline std::vector<double> up_kernel_1d() {
    std::vector<double> f(8, 0.0);
    const double tent[3] = {0.25, 0.5, 0.25};
    for (int r = -3; r <= 4; ++r)
        for (int i = -1; i <= 1; ++i)
            f[size_t(r + 3)] += tent[i + 1] * hat((r + 0.5) / 2.0 + i, 0);
    return f;
}

// E_k: level-k texel q reads frame pixel 2^k q + m with weight E_k(m). The first level
// (which thresholds and may stretch) has its own taps; `deep` are the later levels'.
inline Kernel2 down_chain(const DownTaps& first, const DownTaps& deep, int k) {
    const Kernel2 K = down_kernel(deep);
    Kernel2 e = down_kernel(first);
    for (int level = 2; level <= k; ++level) {
        const int step = 1 << (level - 1);
        Kernel2 next(e.lo - 2 * step, e.n + 5 * step);
        for (int my = next.lo; my < next.lo + next.n; ++my)
            for (int mx = next.lo; mx < next.lo + next.n; ++mx) {
                double s = 0;
                for (int jy = -2; jy <= 3; ++jy)
                    for (int jx = -2; jx <= 3; ++jx)
                        s += K.at(jx, jy) * e.at(mx - step * jx, my - step * jy);
                next.ref(mx, my) = s;
            }
        e = std::move(next);
    }
    return e;
}

// F_k (1D): frame pixel 2^k q + r takes level-k texel q with weight F_k(r); offsets from lo.
struct Kernel1 {
    int lo = 0;
    std::vector<double> v;
    double at(int r) const {
        r -= lo;
        return r < 0 || r >= int(v.size()) ? 0.0 : v[size_t(r)];
    }
};

inline Kernel1 up_chain(int k) {
    const std::vector<double> f = up_kernel_1d();
    Kernel1 e{-3, f};
    for (int level = 2; level <= k; ++level) {
        const int step = 1 << (level - 1);
        Kernel1 next{e.lo - 3 * step, std::vector<double>(e.v.size() + 7 * size_t(step), 0.0)};
        for (size_t i = 0; i < next.v.size(); ++i) {
            const int n = next.lo + int(i);
            for (int r = -3; r <= 4; ++r)
                next.v[i] += f[size_t(r + 3)] * e.at(n - step * r);
        }
        e = std::move(next);
    }
    return e;
}

// The level-k PSF of a unit impulse at pixel (px, py) on a w x h frame, row-major.
inline std::vector<double> level_psf(const DownTaps& first, const DownTaps& deep, int k, int w,
                                     int h, int px, int py) {
    const Kernel2 e = down_chain(first, deep, k);
    const Kernel1 f = up_chain(k);
    const int s = 1 << k;
    std::vector<double> out(size_t(w) * size_t(h), 0.0);
    // Texels q whose down kernel covers p: p - s q in [e.lo, e.lo + e.n).
    auto q_range = [&](int p, int& q0, int& q1) {
        q0 = int(std::ceil(double(p - e.lo - e.n + 1) / s));
        q1 = int(std::floor(double(p - e.lo) / s));
    };
    int qx0, qx1, qy0, qy1;
    q_range(px, qx0, qx1);
    q_range(py, qy0, qy1);
    for (int qy = qy0; qy <= qy1; ++qy)
        for (int qx = qx0; qx <= qx1; ++qx) {
            const double d = e.at(px - s * qx, py - s * qy);
            if (d == 0) continue;
            for (int y = 0; y < h; ++y) {
                const double fy = f.at(y - s * qy);
                if (fy == 0) continue;
                for (int x = 0; x < w; ++x)
                    out[size_t(y) * size_t(w) + size_t(x)] += d * fy * f.at(x - s * qx);
            }
        }
    return out;
}

// Reach of the level-k PSF from its impulse, in pixels (both kernels' extents): the frame
// must hold the impulse this far from every border for level_psf to be the pyramid's.
// (E_k spans [-2, 3] (2^k - 1), F_k [-3, 4] (2^k - 1): the PSF [-6, 6] (2^k - 1).)
inline int reach(int k) {
    return 6 * ((1 << k) - 1);
}

} // namespace ag::ref::bloom_psf
