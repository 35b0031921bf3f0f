// FLIP (engine/metrics/flip.h) against properties the paper states or implies, and against
// an fp64 re-evaluation written here from the paper with the 2-D kernels summed directly
// (no separation, a typed sRGB matrix): FLIP has no independent implementation on npm.
#include "engine/metrics/flip.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

using namespace ag;
using namespace ag::metrics;

namespace {

using V3 = std::array<double, 3>;
constexpr double kPi = std::numbers::pi;

// ---- the fp64 re-evaluation -------------------------------------------------------
// sRGB <-> XYZ as tabulated (IEC 61966-2-1 to 7 decimals), white = the matrix's row sums.
constexpr double M[3][3] = {{0.4124564, 0.3575761, 0.1804375},
                            {0.2126729, 0.7151522, 0.0721750},
                            {0.0193339, 0.1191920, 0.9503041}};
constexpr double Mi[3][3] = {{3.2404542, -1.5371385, -0.4985314},
                             {-0.9692660, 1.8760108, 0.0415560},
                             {0.0556434, -0.2040259, 1.0572252}};
V3 mul(const double m[3][3], const V3& v) {
    return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
}
V3 white() {
    return mul(M, {1, 1, 1});
}
double decode(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
V3 ycxcz_of(const V3& srgb) {
    const V3 xyz = mul(M, {decode(srgb[0]), decode(srgb[1]), decode(srgb[2])}), w = white();
    return {116 * xyz[1] / w[1] - 16, 500 * (xyz[0] / w[0] - xyz[1] / w[1]),
            200 * (xyz[1] / w[1] - xyz[2] / w[2])};
}
V3 hunt_lab_of_ycxcz(const V3& y) {
    const V3 w = white();
    const double yr = (y[0] + 16) / 116;
    V3 rgb = mul(Mi, {(y[1] / 500 + yr) * w[0], yr * w[1], (yr - y[2] / 200) * w[2]});
    for (double& v : rgb)
        v = std::clamp(v, 0.0, 1.0);
    const V3 xyz = mul(M, rgb);
    auto f = [](double t) {
        return t > 216.0 / 24389 ? std::cbrt(t) : (24389.0 / 27 * t + 16) / 116;
    };
    const double fx = f(xyz[0] / w[0]), fy = f(xyz[1] / w[1]), fz = f(xyz[2] / w[2]);
    const double L = 116 * fy - 16;
    return {L, 0.01 * L * 500 * (fx - fy), 0.01 * L * 200 * (fy - fz)};
}
double hyab(const V3& a, const V3& b) {
    return std::abs(a[0] - b[0]) + std::hypot(a[1] - b[1], a[2] - b[2]);
}
V3 hunt_lab_of_linear(const V3& rgb) {
    const V3 xyz = mul(M, rgb), w = white();
    return hunt_lab_of_ycxcz({116 * xyz[1] / w[1] - 16, 500 * (xyz[0] / w[0] - xyz[1] / w[1]),
                              200 * (xyz[1] / w[1] - xyz[2] / w[2])});
}
int reflect(int i, int n) {
    while (i < 0 || i >= n)
        i = i < 0 ? -i - 1 : 2 * n - 1 - i;
    return i;
}

struct Img {
    int w, h;
    std::vector<V3> px; // display-encoded sRGB
};

// The colour-pipeline value (the redistributed HyAB^0.7) of two filtered colours.
double colour_term(const V3& a_ycxcz, const V3& b_ycxcz) {
    const double cmax =
        std::pow(hyab(hunt_lab_of_linear({0, 1, 0}), hunt_lab_of_linear({0, 0, 1})), 0.7);
    const double e = std::pow(hyab(hunt_lab_of_ycxcz(a_ycxcz), hunt_lab_of_ycxcz(b_ycxcz)), 0.7);
    return e < 0.4 * cmax ? 0.95 / (0.4 * cmax) * e
                          : 0.95 + (e - 0.4 * cmax) / (cmax - 0.4 * cmax) * 0.05;
}

double flip_at(const Img& ref, const Img& test, double ppd, int x, int y) {
    // CSF filters, the paper's S(r) = sum a sqrt(pi/b) exp(-pi^2 r^2 / b), r in degrees.
    const double ab[3][4] = {{1, 0.0047, 0, 1e-5}, {1, 0.0053, 0, 1e-5}, {34.1, 0.04, 13.5, 0.025}};
    const int rc = int(std::ceil(3 * std::sqrt(0.04 / (2 * kPi * kPi)) * ppd));
    auto filtered = [&](const Img& im) {
        V3 out{};
        for (int c = 0; c < 3; ++c) {
            double sum = 0, norm = 0;
            for (int j = -rc; j <= rc; ++j)
                for (int i = -rc; i <= rc; ++i) {
                    const double r2 = (i * i + j * j) / (ppd * ppd);
                    double k = 0;
                    for (int t = 0; t < 2; ++t)
                        k += ab[c][2 * t] * std::sqrt(kPi / ab[c][2 * t + 1]) *
                             std::exp(-kPi * kPi * r2 / ab[c][2 * t + 1]);
                    norm += k;
                    sum +=
                        k *
                        ycxcz_of(
                            im.px[size_t(reflect(y + j, im.h) * im.w + reflect(x + i, im.w))])[c];
                }
            out[c] = sum / norm;
        }
        return out;
    };
    // Feature kernels on (Y + 16) / 116, positive weights normalised to 1, negative to -1.
    const double sd = 0.5 * 0.082 * ppd;
    const int rf = int(std::ceil(3 * sd));
    auto response = [&](const Img& im, bool point, bool along_y) {
        double pos = 0, neg = 0;
        auto kernel = [&](int i, int j) {
            const int u = along_y ? j : i;
            const double g = std::exp(-(i * i + j * j) / (2 * sd * sd));
            return point ? (u * u / (sd * sd) - 1) * g : -u * g;
        };
        for (int j = -rf; j <= rf; ++j)
            for (int i = -rf; i <= rf; ++i)
                (kernel(i, j) > 0 ? pos : neg) += kernel(i, j);
        double s = 0;
        for (int j = -rf; j <= rf; ++j)
            for (int i = -rf; i <= rf; ++i) {
                const double k = kernel(i, j);
                const V3& p = im.px[size_t(reflect(y + j, im.h) * im.w + reflect(x + i, im.w))];
                s += (k > 0 ? k / pos : k / -neg) * (ycxcz_of(p)[0] + 16) / 116;
            }
        return s;
    };
    auto magnitude = [&](const Img& im, bool point) {
        return std::hypot(response(im, point, false), response(im, point, true));
    };
    const double dc = colour_term(filtered(ref), filtered(test));
    const double df = std::sqrt(std::max(std::abs(magnitude(ref, false) - magnitude(test, false)),
                                         std::abs(magnitude(ref, true) - magnitude(test, true))) /
                                std::numbers::sqrt2);
    return std::pow(dc, 1 - df);
}

Image to_image(const Img& im) {
    Image out(uint32_t(im.w), uint32_t(im.h), 3);
    for (size_t i = 0; i < im.px.size(); ++i)
        for (int c = 0; c < 3; ++c)
            out.data[i * 3 + c] = float(im.px[i][c]);
    return out;
}

// A small scene with edges, points, colour and noise.
Img scene(int w, int h, uint32_t seed, bool shifted) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    Img im{w, h, {}};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            V3 c = {0.2, 0.3, 0.5};
            if (x > w / 2 + (shifted ? 1 : 0)) c = {0.9, 0.6, 0.1};
            if ((x - 8) * (x - 8) + (y - 8) * (y - 8) < 20) c = {0.1, 0.8, 0.2};
            for (double& v : c)
                v = std::clamp(v + 0.05 * (u(rng) - 0.5), 0.0, 1.0);
            im.px.push_back(c);
        }
    return im;
}

Image flat(uint32_t w, uint32_t h, V3 c) {
    Image img(w, h, 3);
    for (size_t i = 0; i < img.pixel_count(); ++i)
        for (int k = 0; k < 3; ++k)
            img.data[i * 3 + k] = float(c[k]);
    return img;
}

double mean(const std::vector<float>& v) {
    double s = 0;
    for (float x : v)
        s += x;
    return s / double(v.size());
}

} // namespace

TEST(Flip, DefaultViewingConditionIs67PixelsPerDegree) {
    // The paper: a 0.7 m wide 3840-pixel monitor at 0.7 m, "about 67 PPD".
    EXPECT_NEAR(default_ppd(), 67.02, 0.005);
}

TEST(Flip, IdenticalImagesAreZero) {
    const Image a = to_image(scene(40, 30, 1, false));
    for (float v : flip_ldr(a, a, 67.0))
        ASSERT_EQ(v, 0.0f);
    Image hdr = a;
    for (float& v : hdr.data)
        v *= 30.0f;
    for (float v : flip_hdr(hdr, hdr, 67.0))
        ASSERT_EQ(v, 0.0f);
}

TEST(Flip, MatchesAnFp64ReEvaluationAtPixels) {
    // Inside, on the border and in a corner (mirroring), at two viewing distances. The
    // library filters in float with separated kernels and a derived sRGB matrix, this in
    // double with a matrix typed to 7 decimals: up to 3.9e-5 apart (seen), so 2e-4.
    const Img r = scene(36, 28, 3, false), t = scene(36, 28, 4, true);
    const Image ri = to_image(r), ti = to_image(t);
    for (double ppd : {67.02, 20.0}) {
        const std::vector<float> map = flip_ldr(ri, ti, ppd);
        for (auto [x, y] : {std::pair{18, 14}, std::pair{19, 3}, std::pair{0, 0}, std::pair{35, 27},
                            std::pair{8, 8}, std::pair{0, 20}})
            EXPECT_NEAR(map[size_t(y * 36 + x)], flip_at(r, t, ppd, x, y), 2e-4)
                << "pixel " << x << "," << y << " at " << ppd << " PPD";
    }
}

TEST(Flip, FlatColourDifferenceIsTheColourTermAlone) {
    // Flat images have no edges or points, so dE = dE_colour^1; the filters keep a flat
    // colour, so it is the redistributed HyAB of the two colours themselves.
    const V3 a = {0.5, 0.5, 0.5}, b = {0.55, 0.45, 0.5};
    const std::vector<float> map = flip_ldr(flat(24, 24, a), flat(24, 24, b), 67.0);
    const double expect = colour_term(ycxcz_of(a), ycxcz_of(b));
    EXPECT_GT(expect, 0.05);
    for (float v : map)
        ASSERT_NEAR(v, expect, 1e-4);
}

TEST(Flip, GreenAgainstBlueIsTheMaximum) {
    // The paper scales colour errors by the HyAB distance of green and blue: that pair is 1.
    const std::vector<float> map = flip_ldr(flat(16, 16, {0, 1, 0}), flat(16, 16, {0, 0, 1}), 67.0);
    EXPECT_NEAR(map[8 * 16 + 8], 1.0, 1e-5);
    const std::vector<float> bw = flip_ldr(flat(16, 16, {0, 0, 0}), flat(16, 16, {1, 1, 1}), 67.0);
    EXPECT_LT(bw[8 * 16 + 8], 1.0);
    EXPECT_GT(bw[8 * 16 + 8], 0.9);
}

TEST(Flip, GrowsWithTheDifference) {
    const Image ref = to_image(scene(32, 32, 5, false));
    double last = 0.0;
    for (float d : {0.01f, 0.03f, 0.1f, 0.3f}) {
        Image test = ref;
        for (uint32_t y = 10; y < 20; ++y)
            for (uint32_t x = 10; x < 20; ++x)
                test.at(x, y)[0] = std::min(1.0f, test.at(x, y)[0] + d);
        const double m = mean(flip_ldr(ref, test, 67.0));
        EXPECT_GT(m, last) << "difference " << d;
        last = m;
    }
}

TEST(Flip, ASinglePixelDotFadesWithMorePixelsPerDegree) {
    // The CSFs are fixed in degrees: seen from further away (more pixels per degree) a
    // one-pixel dot covers less of the eye's passband, so its error drops.
    Image black = flat(41, 41, {0, 0, 0}), dot = black;
    for (int c = 0; c < 3; ++c)
        dot.at(20, 20)[c] = 1.0f;
    double last = 2.0;
    for (double ppd : {10.0, 30.0, 67.0, 120.0}) {
        const double v = flip_ldr(black, dot, ppd)[20 * 41 + 20];
        EXPECT_LT(v, last) << ppd << " PPD";
        last = v;
    }
    // Far from the dot, beyond both filters' reach, nothing.
    EXPECT_EQ(flip_ldr(black, dot, 10.0)[0], 0.0f);
}

TEST(Flip, HdrExposureRangeFollowsTheReference) {
    // All pixels at luminance 1 but one at 16: start maps the max (16) to 0.85 after the
    // tone mapper, stop maps the median (1); t(x) = 0.85 at x = 2.11887 (solved by hand
    // from the paper's ACES coefficients), so start = log2(2.11887 / 16), stop =
    // log2(2.11887), four exposures.
    Image img = flat(9, 9, {1, 1, 1});
    for (int c = 0; c < 3; ++c)
        img.at(4, 4)[c] = 16.0f;
    const HdrExposures e = hdr_exposures(img);
    EXPECT_NEAR(e.start, std::log2(2.11887 / 16.0), 1e-4);
    EXPECT_NEAR(e.stop, std::log2(2.11887), 1e-4);
    EXPECT_EQ(e.count, 4);
}

TEST(Flip, HdrIsInvariantToScalingBothImagesByAPowerOfTwo) {
    // The exposures come from the reference, so doubling both images shifts every exposure
    // by one stop and the map is the same; with a fixed exposure it would change.
    Image r = to_image(scene(32, 24, 6, false)), t = to_image(scene(32, 24, 7, true));
    for (float& v : r.data)
        v = v * v * 8.0f;
    for (float& v : t.data)
        v = v * v * 8.0f;
    Image r4 = r, t4 = t;
    for (float& v : r4.data)
        v *= 4.0f;
    for (float& v : t4.data)
        v *= 4.0f;
    const std::vector<float> a = flip_hdr(r, t, 67.0), b = flip_hdr(r4, t4, 67.0);
    EXPECT_GT(mean(a), 0.01);
    for (size_t i = 0; i < a.size(); ++i)
        ASSERT_NEAR(a[i], b[i], 1e-5) << i;
}
