// The perceptual metrics (engine/metrics) against published data and properties that
// could fail; their npm oracles run in tests/metrics (ctest -L metrics_node).
#include "engine/metrics/ciede2000.h"
#include "engine/metrics/colour.h"
#include "engine/metrics/compare.h"
#include "engine/metrics/flip.h"
#include "engine/metrics/ssim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace ag;
using namespace ag::metrics;

namespace {

// Sharma, Wu & Dalal 2005, Table 1: the 34 test pairs (L*, a*, b*) and their Delta E 2000
// to 4 decimals, typed from the paper.
struct SharmaPair {
    Vec3 lab1, lab2;
    double de;
};
const SharmaPair kSharma[34] = {
    {{50.0000, 2.6772, -79.7751}, {50.0000, 0.0000, -82.7485}, 2.0425},
    {{50.0000, 3.1571, -77.2803}, {50.0000, 0.0000, -82.7485}, 2.8615},
    {{50.0000, 2.8361, -74.0200}, {50.0000, 0.0000, -82.7485}, 3.4412},
    {{50.0000, -1.3802, -84.2814}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, -1.1848, -84.8006}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, -0.9009, -85.5211}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, 0.0000, 0.0000}, {50.0000, -1.0000, 2.0000}, 2.3669},
    {{50.0000, -1.0000, 2.0000}, {50.0000, 0.0000, 0.0000}, 2.3669},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0009}, 7.1792},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0010}, 7.1792},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0011}, 7.2195},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0012}, 7.2195},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0009, -2.4900}, 4.8045},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0010, -2.4900}, 4.8045},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0011, -2.4900}, 4.7461},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 0.0000, -2.5000}, 4.3065},
    {{50.0000, 2.5000, 0.0000}, {73.0000, 25.0000, -18.0000}, 27.1492},
    {{50.0000, 2.5000, 0.0000}, {61.0000, -5.0000, 29.0000}, 22.8977},
    {{50.0000, 2.5000, 0.0000}, {56.0000, -27.0000, -3.0000}, 31.9030},
    {{50.0000, 2.5000, 0.0000}, {58.0000, 24.0000, 15.0000}, 19.4535},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.1736, 0.5854}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.2972, 0.0000}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 1.8634, 0.5757}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.2592, 0.3350}, 1.0000},
    {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
    {{63.0109, -31.0961, -5.8663}, {62.8187, -29.7946, -4.0864}, 1.2630},
    {{61.2901, 3.7196, -5.3901}, {61.4292, 2.2480, -4.9620}, 1.8731},
    {{35.0831, -44.1164, 3.7933}, {35.0232, -40.0716, 1.5901}, 1.8645},
    {{22.7233, 20.0904, -46.6940}, {23.0331, 14.9730, -42.5619}, 2.0373},
    {{36.4612, 47.8580, 18.3852}, {36.2715, 50.5065, 21.2231}, 1.4146},
    {{90.8027, -2.0831, 1.4410}, {91.1528, -1.6435, 0.0447}, 1.4441},
    {{90.9257, -0.5406, -0.9208}, {88.6381, -0.8985, -0.7239}, 1.5381},
    {{6.7747, -0.2908, -2.4247}, {5.8714, -0.0985, -2.2286}, 0.6377},
    {{2.0776, 0.0795, -1.1350}, {0.9033, -0.0636, -0.5514}, 0.9082},
};

Image grey_noise(uint32_t w, uint32_t h, uint32_t seed, float amplitude, float base) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-amplitude, amplitude);
    Image img(w, h, 3);
    for (size_t i = 0; i < img.pixel_count(); ++i) {
        const float v = std::clamp(base + u(rng), 0.0f, 1.0f);
        for (int c = 0; c < 3; ++c)
            img.data[i * 3 + c] = v;
    }
    return img;
}

} // namespace

TEST(Ciede2000, SharmaTestPairsToFourDecimals) {
    for (int i = 0; i < 34; ++i) {
        const SharmaPair& p = kSharma[i];
        // The table rounds to 4 decimals: agreement within half a unit of the last place.
        EXPECT_NEAR(ciede2000(p.lab1, p.lab2), p.de, 0.5e-4) << "pair " << i + 1;
        // The formula is symmetric in its two colours (the paper's pairs 7 and 8).
        EXPECT_NEAR(ciede2000(p.lab2, p.lab1), p.de, 0.5e-4) << "pair " << i + 1 << " swapped";
    }
}

TEST(Ciede2000, SrgbWhiteAndBlackAreLabExtremes) {
    // The D65 white of sRGB is L* = 100, a* = b* = 0 exactly (the matrix is derived from
    // the white point); black is 0. A reversed or mistyped matrix breaks this.
    const Vec3 w = srgb_to_lab({1.0, 1.0, 1.0}), k = srgb_to_lab({0.0, 0.0, 0.0});
    EXPECT_NEAR(w[0], 100.0, 1e-9);
    EXPECT_NEAR(w[1], 0.0, 1e-9);
    EXPECT_NEAR(w[2], 0.0, 1e-9);
    EXPECT_NEAR(k[0], 0.0, 1e-12);
    // sRGB red in CIELAB (D65), as in IEC 61966-2-1's primaries: L* 53.24, a* 80.09, b* 67.20
    // (4 significant figures, the commonly tabulated values).
    const Vec3 r = srgb_to_lab({1.0, 0.0, 0.0});
    EXPECT_NEAR(r[0], 53.24, 0.01);
    EXPECT_NEAR(r[1], 80.09, 0.01);
    EXPECT_NEAR(r[2], 67.20, 0.01);
}

TEST(Ssim, IdenticalIsOneAndDifferenceLowersIt) {
    const Image a = grey_noise(64, 48, 1, 0.3f, 0.5f);
    const SsimResult same = ssim(a, a);
    EXPECT_NEAR(same.mean, 1.0, 1e-6);
    EXPECT_EQ(same.width, 54u);
    EXPECT_EQ(same.height, 38u);
    double last = 1.0;
    for (float amp : {0.02f, 0.05f, 0.1f, 0.2f}) {
        const Image b = grey_noise(64, 48, 2, amp, 0.0f);
        Image t = a;
        for (size_t i = 0; i < t.data.size(); ++i)
            t.data[i] = std::clamp(a.data[i] + b.data[i], 0.0f, 1.0f);
        const double s = ssim(a, t).mean;
        EXPECT_LT(s, last) << "noise amplitude " << amp;
        last = s;
    }
}

TEST(Ssim, ConstantImagesFollowTheLuminanceTerm) {
    // Two flat images: variances and covariance vanish, so SSIM is the luminance term
    // (2 mu1 mu2 + C1) / (mu1^2 + mu2^2 + C1), exactly, at every window.
    Image a(20, 20, 3, 0.25f), b(20, 20, 3, 0.5f);
    const double C1 = 1e-4;
    const double l1 = 0.25, l2 = 0.5; // grey: the luma weights sum to 1
    EXPECT_NEAR(ssim(a, b).mean, (2 * l1 * l2 + C1) / (l1 * l1 + l2 * l2 + C1), 1e-6);
}

TEST(Ssim, SmallerThanTheWindowIsNotANumber) {
    Image a(10, 30, 3, 0.5f);
    EXPECT_TRUE(std::isnan(ssim(a, a).mean));
    EXPECT_THROW(ssim(a, Image(11, 30, 3)), std::invalid_argument);
}

TEST(Distribution, NearestRankPercentiles) {
    std::vector<float> v;
    for (int i = 1; i <= 200; ++i)
        v.push_back(float(201 - i)); // 200 .. 1, unsorted order must not matter
    const Distribution d = distribution(v);
    EXPECT_DOUBLE_EQ(d.mean, 100.5);
    EXPECT_DOUBLE_EQ(d.p95, 190.0); // ceil(0.95 * 200) = 190th smallest
    EXPECT_DOUBLE_EQ(d.p99, 198.0);
    EXPECT_DOUBLE_EQ(d.max, 200.0);
}

TEST(Compare, RmseIsInTheEncodingOfTheInputs) {
    // Display-encoded inputs: RMSE over the stored values. One linear input: both in
    // linear light, so the same pair of PNG values gives the decoded difference.
    Image a(16, 16, 3, 0.5f), b(16, 16, 3, 0.6f);
    const Comparison d = compare(a, Encoding::Display, b, Encoding::Display, default_ppd());
    EXPECT_FALSE(d.linear);
    EXPECT_NEAR(d.rmse, 0.1, 1e-6);
    EXPECT_NEAR(d.max_abs, 0.1, 1e-6);
    Image al(16, 16, 3, float(srgb_to_linear(0.5)));
    const Comparison l = compare(al, Encoding::Linear, b, Encoding::Display, default_ppd());
    EXPECT_TRUE(l.linear);
    EXPECT_NEAR(l.rmse, srgb_to_linear(0.6) - srgb_to_linear(0.5), 1e-6);
    // The display-referred metrics see the same two colours either way.
    EXPECT_NEAR(l.de2000.mean, d.de2000.mean, 1e-3);
    EXPECT_GT(d.de2000.mean, 5.0); // 0.5 -> 0.6 grey is a large, visible step
}
