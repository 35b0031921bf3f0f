#pragma once
// fp64 references for the HDR display encodings of the gamma node and the bt2390 tone map,
// written from the standards (SMPTE ST 2084, ITU-R BT.2100, BT.2087 via the chromaticities,
// BT.2390 section 5.4, scRGB's 80 cd/m² white), independently of the shaders.
#include "support/hdr_reference.h"
#include "support/reference.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace ag::ref {

// ST 2084: luminance / 10000 cd/m² ↔ signal, with the exact rational constants.
inline double pq_encode(double y) {
    const double m1 = 2610.0 / 16384, m2 = 2523.0 / 4096 * 128, c1 = 3424.0 / 4096,
                 c2 = 2413.0 / 4096 * 32, c3 = 2392.0 / 4096 * 32;
    const double p = std::pow(std::clamp(y, 0.0, 1.0), m1);
    return std::pow((c1 + c2 * p) / (1 + c3 * p), m2);
}
inline double pq_decode(double e) {
    const double m1 = 2610.0 / 16384, m2 = 2523.0 / 4096 * 128, c1 = 3424.0 / 4096,
                 c2 = 2413.0 / 4096 * 32, c3 = 2392.0 / 4096 * 32;
    const double p = std::pow(std::clamp(e, 0.0, 1.0), 1 / m2);
    return std::pow(std::max(p - c1, 0.0) / (c2 - c3 * p), 1 / m1);
}

// BT.2100 Table 5, HLG: the OETF (a = 0.17883277, b = 1 - 4a, c = 0.5 - a ln 4a) and its
// inverse; the OOTF's system gamma for a display of nominal peak L_W.
inline double hlg_oetf(double e) {
    const double a = 0.17883277, b = 1 - 4 * a, c = 0.5 - a * std::log(4 * a);
    return e <= 1.0 / 12 ? std::sqrt(3 * e) : a * std::log(12 * e - b) + c;
}
inline double hlg_inverse_oetf(double s) {
    const double a = 0.17883277, b = 1 - 4 * a, c = 0.5 - a * std::log(4 * a);
    return s <= 0.5 ? s * s / 3 : (std::exp((s - c) / a) + b) / 12;
}
inline double hlg_system_gamma(double peak_nits) {
    return 1.2 + 0.42 * std::log10(peak_nits / 1000);
}

// The gamma node's encodings of linear BT.709 light (1.0 = white_nits for PQ, HLG, scRGB).
struct Encoding {
    std::string curve = "srgb"; // srgb, power, pq, hlg, scrgb
    bool bt2020 = false;
    double gamma = 2.2, white_nits = 203, peak_nits = 1000;
};

// The node's contract for what it is given: NaN is 0, beyond the fp16 range is ±65504.
inline Vec3 admitted(Vec3 c) {
    for (double& v : c)
        v = std::isnan(v) ? 0.0 : std::clamp(v, -65504.0, 65504.0);
    return c;
}

inline Vec3 display_encode(const Vec3& in, const Encoding& e) {
    Vec3 c = admitted(in);
    if (e.bt2020) c = mul(srgb_to_rec2020(), c);
    Vec3 out{};
    if (e.curve == "srgb" || e.curve == "power") {
        for (int i = 0; i < 3; ++i)
            out[i] = e.curve == "srgb" ? srgb_encode(std::clamp(c[i], 0.0, 1.0))
                                       : power_encode(c[i], e.gamma);
    } else if (e.curve == "pq") {
        for (int i = 0; i < 3; ++i)
            out[i] = pq_encode(std::clamp(c[i] * e.white_nits, 0.0, e.peak_nits) / 10000);
    } else if (e.curve == "hlg") {
        // BT.2100's OOTF F_D = L_W Y_S^(gamma-1) E inverted: Y_S = (Y_D / L_W)^(1/gamma),
        // E = F_D / L_W / Y_S^(gamma-1); scene light past 1 cannot be signalled (clipped).
        const double g = hlg_system_gamma(e.peak_nits);
        const Vec3 w = e.bt2020 ? Vec3{0.2627, 0.6780, 0.0593} : Vec3{0.2126, 0.7152, 0.0722};
        Vec3 fd{};
        for (int i = 0; i < 3; ++i)
            fd[i] = std::clamp(c[i] * e.white_nits, 0.0, e.peak_nits);
        const double yd = w[0] * fd[0] + w[1] * fd[1] + w[2] * fd[2];
        const double ys = std::pow(yd / e.peak_nits, 1 / g);
        for (int i = 0; i < 3; ++i)
            out[i] =
                yd > 0 ? hlg_oetf(std::min(1.0, fd[i] / e.peak_nits / std::pow(ys, g - 1))) : 0.0;
    } else { // scrgb
        for (int i = 0; i < 3; ++i)
            out[i] = std::clamp(c[i] * e.white_nits / 80, -65504.0, 65504.0);
    }
    return out;
}

inline Vec3 display_decode(const Vec3& in, const Encoding& e) {
    Vec3 s = admitted(in);
    Vec3 v{};
    if (e.curve == "srgb" || e.curve == "power") {
        for (int i = 0; i < 3; ++i)
            v[i] = e.curve == "srgb" ? srgb_decode(std::clamp(s[i], 0.0, 1.0))
                                     : power_decode(s[i], e.gamma);
    } else if (e.curve == "pq") {
        for (int i = 0; i < 3; ++i)
            v[i] = pq_decode(s[i]) * 10000 / e.white_nits;
    } else if (e.curve == "hlg") {
        const double g = hlg_system_gamma(e.peak_nits);
        const Vec3 w = e.bt2020 ? Vec3{0.2627, 0.6780, 0.0593} : Vec3{0.2126, 0.7152, 0.0722};
        Vec3 es{};
        for (int i = 0; i < 3; ++i)
            es[i] = hlg_inverse_oetf(std::clamp(s[i], 0.0, 1.0));
        const double ys = w[0] * es[0] + w[1] * es[1] + w[2] * es[2];
        for (int i = 0; i < 3; ++i)
            v[i] = ys > 0 ? e.peak_nits * std::pow(ys, g - 1) * es[i] / e.white_nits : 0.0;
    } else {
        for (int i = 0; i < 3; ++i)
            v[i] = s[i] * 80 / e.white_nits;
    }
    return e.bt2020 ? mul(inverse(srgb_to_rec2020()), v) : v;
}

// ITU-R BT.2390 EETF (section 5.4) with black at 0 (no black lift), per channel, in cd/m²:
// in the PQ domain normalised to the source peak, E2 = E1 below KS = 1.5 maxLum - 0.5, else
// the Hermite spline from (KS, KS) to (1, maxLum) with slope 1 at KS.
inline double bt2390_nits(double nits, double source_peak, double display_peak) {
    const double lw = pq_encode(source_peak / 10000);
    const double e1 = std::min(pq_encode(nits / 10000) / lw, 1.0);
    const double max_lum = std::min(1.0, pq_encode(display_peak / 10000) / lw);
    const double ks = 1.5 * max_lum - 0.5;
    double e2 = e1;
    if (e1 > ks) {
        const double t = (e1 - ks) / (1 - ks), t2 = t * t, t3 = t2 * t;
        e2 = (2 * t3 - 3 * t2 + 1) * ks + (t3 - 2 * t2 + t) * (1 - ks) +
             (-2 * t3 + 3 * t2) * max_lum;
    }
    return pq_decode(e2 * lw) * 10000;
}

} // namespace ag::ref
