// Camera-imperfection nodes and sharpening through the real graph (sanitise → node) against
// the fp64 references and closed forms in tests/support/camera_reference.h: vignette (closed
// forms), chromatic_aberration (ring offsets, fixed centre, uniform in → uniform out),
// film_grain (determinism, the hash replicated on the CPU, statistics), sharpen (CAS).
#include "engine/pipeline.h"
#include "support/camera_reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <random>

namespace ag {
namespace {

using camref::Rgb;
using camtest::half_ulp;
using camtest::one_pass;

// Random colours in [0, hi): a multiplier test that a constant input could pass by accident
// (a factor applied to the wrong pixel) fails here.
Image random_image(uint32_t w, uint32_t h, double hi, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, hi);
    Image img(w, h, 4, 1.0f);
    for (size_t i = 0; i < img.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c)
            img.data[i * 4 + c] = float(u(rng));
    return img;
}

Image flat(uint32_t w, uint32_t h, Rgb c) {
    Image img(w, h, 4, 1.0f);
    for (size_t i = 0; i < img.pixel_count(); ++i)
        for (int k = 0; k < 3; ++k)
            img.data[i * 4 + k] = float(c[k]);
    return img;
}

// ---- vignette ---------------------------------------------------------------------------

class Vignette : public test::VulkanTest {};

TEST_F(Vignette, ArtisticMatchesItsClosedForm) {
    struct Case {
        std::string params;
        camref::ArtisticVignette v;
    };
    camref::ArtisticVignette tinted;
    tinted.intensity = 0.6;
    tinted.smoothness = 0.5;
    tinted.rounded = true;
    tinted.color = {0.3, 0.1, 0.05};
    camref::ArtisticVignette square;
    square.roundness = 0.0;
    square.intensity = 0.7;
    square.smoothness = 1.0;
    camref::ArtisticVignette shifted;
    shifted.center_x = 0.3;
    shifted.center_y = 0.65;
    shifted.roundness = 0.4;
    const std::vector<Case> cases = {
        {"{}", {}},
        {R"({"intensity": 0.6, "smoothness": 0.5, "rounded": true, "color_r": 0.3,
             "color_g": 0.1, "color_b": 0.05})",
         tinted},
        {R"({"roundness": 0, "intensity": 0.7, "smoothness": 1})", square},
        {R"({"center_x": 0.3, "center_y": 0.65, "roundness": 0.4})", shifted},
    };
    const Image in = random_image(160, 90, 2.0, 1);
    for (const Case& k : cases) {
        SCOPED_TRACE(k.params);
        const camtest::Run r = camtest::run(*ctx, *shaders, one_pass("vignette", k.params), in);
        double max_err = 0, max_ratio = 0, min_factor = 1;
        for (uint32_t y = 0; y < in.height; ++y)
            for (uint32_t x = 0; x < in.width; ++x) {
                const Rgb f = camref::vignette_artistic(x, y, in.width, in.height, k.v);
                for (int c = 0; c < 3; ++c) {
                    const double src = r.stored.at(x, y)[c], want = src * f[c];
                    const double got = r.out.at(x, y)[c];
                    // One fp16 ulp of the output (round-toward-zero allowed) plus fp32 pow():
                    // a few ulps of the factor, 1e-6 relative of the input, are plenty.
                    const double tol = half_ulp(want) + 1e-6 * src;
                    max_err = std::max(max_err, std::abs(got - want));
                    max_ratio = std::max(max_ratio, std::abs(got - want) / tol);
                    min_factor = std::min(min_factor, f[c]);
                    ASSERT_LE(std::abs(got - want), tol)
                        << "x=" << x << " y=" << y << " c=" << c << " factor " << f[c];
                }
                EXPECT_EQ(r.out.at(x, y)[3], 1.0f);
            }
        // The case is not trivial: the vignette does darken the frame somewhere.
        EXPECT_LT(min_factor, 0.9);
        std::printf("[ vignette ] artistic %-60.60s max |err| %.3g (%.2f of tolerance), min "
                    "factor %.3f\n",
                    k.params.c_str(), max_err, max_ratio, min_factor);
    }
}

TEST_F(Vignette, PhysicalIsTheCos4LawOfTheFieldAngle) {
    for (double fov : {30.0, 60.0, 100.0}) {
        for (auto [w, h] : {std::pair<uint32_t, uint32_t>{160, 90}, {64, 64}}) {
            SCOPED_TRACE("fov " + std::to_string(fov) + " size " + std::to_string(w));
            const Image in = random_image(w, h, 2.0, 2);
            const camtest::Run r =
                camtest::run(*ctx, *shaders,
                             one_pass("vignette", R"({"mode": "physical", "fov_y_deg": )" +
                                                      std::to_string(fov) + "}"),
                             in);
            double max_err = 0;
            for (uint32_t y = 0; y < h; ++y)
                for (uint32_t x = 0; x < w; ++x) {
                    const double f = camref::vignette_physical(x, y, w, h, fov);
                    // The same law from the field angle itself: the ray through the pixel
                    // on the image plane at distance 1 makes angle theta with the axis.
                    const double ty = std::tan(fov * camref::kPi / 360.0), tx = ty * w / h;
                    const double px = (2.0 * (x + 0.5) / w - 1.0) * tx;
                    const double py = (2.0 * (y + 0.5) / h - 1.0) * ty;
                    const double theta = std::atan(std::hypot(px, py));
                    ASSERT_NEAR(f, std::pow(std::cos(theta), 4), 1e-12);
                    for (int c = 0; c < 3; ++c) {
                        const double src = r.stored.at(x, y)[c], want = src * f;
                        const double got = r.out.at(x, y)[c];
                        // fp16 output ulp plus fp32 evaluation of a rational (a few 1e-7).
                        const double tol = half_ulp(want) + 1e-6 * src;
                        max_err = std::max(max_err, std::abs(got - want));
                        ASSERT_LE(std::abs(got - want), tol) << "x=" << x << " y=" << y;
                    }
                }
            // A corner: the falloff is the law's, not a no-op (e.g. at 100 deg on 16:9 the
            // corner ray is at ~68.5 deg, cos^4 ~ 0.018).
            const double corner = camref::vignette_physical(0, 0, w, h, fov);
            EXPECT_LT(corner, 0.95);
            std::printf("[ vignette ] physical fov %5.1f %3ux%-3u max |err| %.3g, corner factor "
                        "%.4f\n",
                        fov, w, h, max_err, corner);
        }
    }
}

// ---- chromatic aberration ---------------------------------------------------------------

class ChromaticAberration : public test::VulkanTest {};

// `params` (a JSON object) with "sampling" added.
std::string with_sampling(std::string params, const std::string& sampling) {
    params.pop_back();
    return params + R"(, "sampling": ")" + sampling + R"("})";
}
const char* const kSamplings[] = {"texel", "bilinear"};

// Intensity-weighted mean radius of channel c over the annulus [r0 - half, r0 + half].
double ring_centroid(const Image& img, int c, double cx, double cy, double r0, double half) {
    double sum = 0, wsum = 0;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            const double r = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
            if (std::abs(r - r0) > half) continue;
            const double v = img.at(x, y)[c];
            sum += v * r;
            wsum += v;
        }
    return sum / wsum;
}

TEST_F(ChromaticAberration, RingOffsetsMatchTheClosedForm) {
    // Thin rings (Gaussian profile, sigma 1 px) around the centre of a 255x255 frame (odd: the
    // centre is a pixel centre). Channel c is read at radius r (1 + k_c s), so a ring at R0
    // appears at R0 / (1 + k_c s): red moves in, blue out. The measured position is the
    // intensity-weighted mean radius of the channel over a +-8 px annulus; the estimator's own
    // bias (~sigma^2 / R0, the circumference weighting) is < 0.04 px at R0 >= 25.
    const uint32_t n = 255;
    const double c0 = n / 2.0, strength = 0.04;
    const std::vector<double> radii = {25, 50, 75, 100};
    const Image in = camref::rings(n, n, c0, c0, radii, 1.0);
    struct Mode {
        std::string params;
        int taps;
        bool bilinear;
    };
    std::vector<Mode> modes;
    for (const bool bilinear : {false, true}) {
        const std::string sampling = bilinear ? "bilinear" : "texel";
        modes.push_back({with_sampling(R"({"strength": 0.04})", sampling), 0, bilinear});
        modes.push_back(
            {with_sampling(R"({"strength": 0.04, "mode": "spectral", "taps": 7})", sampling), 7,
             bilinear});
    }
    for (const Mode& m : modes) {
        SCOPED_TRACE(m.params);
        const camtest::Run r =
            camtest::run(*ctx, *shaders, one_pass("chromatic_aberration", m.params), in);
        double worst = 0, worst_px = 0;
        for (double r0 : radii) {
            for (int c = 0; c < 3; ++c) {
                // Where the closed form puts channel c's ring. Spectral: the sum of the taps'
                // rings, tap i at R0 / (1 + t_i s), each carrying weight w_ic times its mass in
                // the annulus (radius times width, both scaled by 1 / (1 + t_i s)).
                double want;
                if (m.taps == 0) {
                    const double k = c == 0 ? 1.0 : c == 1 ? 0.0 : -1.0;
                    want = r0 / (1.0 + k * strength);
                } else {
                    const auto w = camref::spectral_weights(m.taps);
                    double num = 0, den = 0;
                    for (int i = 0; i < m.taps; ++i) {
                        const double sc = 1.0 + camref::spectral_t(i, m.taps) * strength;
                        const double mass = w[size_t(i)][c] * (r0 / sc) / sc;
                        num += mass * r0 / sc;
                        den += mass;
                    }
                    want = num / den;
                }
                const double got = ring_centroid(r.out, c, c0, c0, r0, 8.0);
                const double offset_want = want - r0, offset_got = got - r0;
                worst = std::max(worst, std::abs(offset_got - offset_want));
                worst_px = std::max(worst_px, std::abs(offset_want));
                EXPECT_NEAR(offset_got, offset_want, 0.5)
                    << "ring " << r0 << " channel " << c << ": centroid " << got;
            }
        }
        // The offsets are real (up to ~4 px at R0 = 100): a node that did nothing would fail.
        EXPECT_GT(worst_px, 3.0);
        // Pixel by pixel against the fp64 bilinear reference. The sampler path: lavapipe
        // filters with 8-bit subtexel weights (up to 2^-9 of the 0..1 texel step per axis)
        // and stores fp16 (1 ulp of <= 1.0: 2^-10), so 2^-8 + 2^-10 bounds it. The texel path
        // weighs in fp32: one fp16 ulp of the value, plus the fp32 rounding of the sample
        // position (|pos| <= 256 px: ~2 * 2^-24 * 256 = 3e-5 px) times a texel step <= 1.
        const Image want = camref::chromatic_aberration(r.stored, strength, 0.5, 0.5, m.taps);
        double max_err = 0, max_ratio = 0;
        for (size_t i = 0; i < want.pixel_count(); ++i)
            for (int c = 0; c < 3; ++c) {
                const double w = want.data[i * 4 + c];
                const double err = std::abs(r.out.data[i * 4 + c] - w);
                const double tol = m.bilinear ? std::exp2(-8) + std::exp2(-10) : half_ulp(w) + 3e-5;
                max_err = std::max(max_err, err);
                max_ratio = std::max(max_ratio, err / tol);
            }
        EXPECT_LE(max_ratio, 1.0) << "max |err| " << max_err;
        std::printf("[ CA       ] %-70s offset error max %.3f px (offsets up to %.2f px); "
                    "max |err| vs fp64 bilinear %.2g (%.2f of tolerance)\n",
                    m.params.c_str(), worst, worst_px, max_err, max_ratio);
    }
}

TEST_F(ChromaticAberration, TheCentreIsAFixedPoint) {
    // 254x191 with the centre at (0.25, 0.5): (63.5, 95.5) px, the centre of pixel (63, 95),
    // exactly representable. A bright dot there on a random background: any drift of the
    // centre's sampling position would pull in the background.
    Image in = random_image(254, 191, 0.2, 3);
    float* dot = in.at(63, 95);
    dot[0] = 1.0f, dot[1] = 0.5f, dot[2] = 0.75f;
    for (const std::string sampling : kSamplings)
        for (const std::string mode : {"radial", "spectral"})
            for (double s : {0.01, 0.05, -0.1, 0.2}) {
                const std::string params = R"({"center_x": 0.25, "center_y": 0.5, "mode": ")" +
                                           mode + R"(", "sampling": ")" + sampling +
                                           R"(", "strength": )" + std::to_string(s) + "}";
                SCOPED_TRACE(params);
                const camtest::Run r =
                    camtest::run(*ctx, *shaders, one_pass("chromatic_aberration", params), in);
                for (int c = 0; c < 4; ++c)
                    EXPECT_EQ(r.out.at(63, 95)[c], r.stored.at(63, 95)[c]) << "channel " << c;
                // ... while the pixels beside it did change (the effect is on).
                double moved = 0;
                for (uint32_t x : {10u, 240u})
                    for (int c = 0; c < 3; ++c)
                        moved += std::abs(r.out.at(x, 95)[c] - r.stored.at(x, 95)[c]);
                EXPECT_GT(moved, 0.0);
            }
}

TEST_F(ChromaticAberration, AUniformImageStaysUniformAndWhiteStaysWhite) {
    const Rgb grey{0.42, 0.42, 0.42}, tint{0.9, 0.3, 0.05};
    for (const std::string sampling : kSamplings)
        for (const Rgb& col : {grey, tint})
            for (const std::string base :
                 {R"({"strength": 0.1})", R"({"strength": -0.15, "mode": "spectral", "taps": 5})",
                  R"({"strength": 0.2, "mode": "spectral", "taps": 32})"}) {
                const std::string params = with_sampling(base, sampling);
                SCOPED_TRACE(params);
                const Image in = flat(97, 61, col);
                const camtest::Run r =
                    camtest::run(*ctx, *shaders, one_pass("chromatic_aberration", params), in);
                double max_err = 0;
                for (size_t i = 0; i < in.pixel_count(); ++i)
                    for (int c = 0; c < 3; ++c) {
                        const double v = r.stored.data[i * 4 + c];
                        max_err = std::max(max_err, std::abs(r.out.data[i * 4 + c] - v));
                        // Weights summing to 1 per channel, in fp32: one fp16 ulp at most.
                        ASSERT_NEAR(r.out.data[i * 4 + c], v, half_ulp(v)) << "pixel " << i;
                    }
            }
}

TEST_F(ChromaticAberration, ThreeSpectralTapsAreThePerChannelMode) {
    const Image in = camref::rings(128, 96, 64, 48, {20, 40}, 1.5);
    for (const std::string sampling : kSamplings) {
        const camtest::Run a = camtest::run(
            *ctx, *shaders,
            one_pass("chromatic_aberration", with_sampling(R"({"strength": 0.05})", sampling)), in);
        const camtest::Run b = camtest::run(
            *ctx, *shaders,
            one_pass(
                "chromatic_aberration",
                with_sampling(R"({"strength": 0.05, "mode": "spectral", "taps": 3})", sampling)),
            in);
        for (size_t i = 0; i < in.pixel_count() * 4; ++i)
            ASSERT_NEAR(a.out.data[i], b.out.data[i], half_ulp(a.out.data[i]))
                << sampling << " value " << i;
    }
}

// ---- film grain -------------------------------------------------------------------------

class FilmGrain : public test::VulkanTest {
  protected:
    Image grain(const Image& in, const std::string& params) {
        return camtest::run(*ctx, *shaders, one_pass("film_grain", params), in).out;
    }
};

std::string grain_params(double intensity, double size, double response, uint32_t frame,
                         uint32_t seed) {
    return "{\"intensity\": " + std::to_string(intensity) +
           ", \"grain_size_px\": " + std::to_string(size) +
           ", \"response\": " + std::to_string(response) + ", \"frame\": " + std::to_string(frame) +
           ", \"seed\": " + std::to_string(seed) + "}";
}

TEST_F(FilmGrain, IsDeterministicPerSeedAndFrame) {
    const Image in = random_image(128, 96, 1.0, 4);
    const std::string p0 = grain_params(0.2, 1.5, 0.5, 3, 11);
    const Image a = grain(in, p0), b = grain(in, p0);
    EXPECT_EQ(a.data, b.data) << "two runs of the same seed and frame differ";
    auto changed = [&](const Image& x, const Image& y) {
        size_t n = 0;
        for (size_t i = 0; i < x.pixel_count(); ++i)
            n += x.data[i * 4] != y.data[i * 4];
        return double(n) / double(x.pixel_count());
    };
    // Another frame or another seed: a new pattern nearly everywhere (a pixel keeps its value
    // only where the fp16 output happens to round the same).
    const double frame_diff = changed(a, grain(in, grain_params(0.2, 1.5, 0.5, 4, 11)));
    const double seed_diff = changed(a, grain(in, grain_params(0.2, 1.5, 0.5, 3, 12)));
    EXPECT_GT(frame_diff, 0.95);
    EXPECT_GT(seed_diff, 0.95);
    std::printf("[ grain    ] pixels changed: next frame %.4f, next seed %.4f\n", frame_diff,
                seed_diff);
}

TEST_F(FilmGrain, IsTheHashedNoiseTheCpuComputes) {
    // The integer hash is exact on every device; only the float blend and the fp16 store round.
    // So the CPU's fp64 replica predicts every pixel: one fp16 ulp plus fp32 evaluation (the
    // noise's weights and sqrt, ~1e-6 relative of c).
    const Image in = random_image(160, 90, 1.5, 5);
    for (double size : {1.0, 2.5, 7.0}) {
        camref::Grain g;
        g.intensity = 0.25;
        g.grain_size_px = size;
        g.response = 0.7;
        g.frame = 123456;
        g.seed = 2024;
        const camtest::Run r = camtest::run(
            *ctx, *shaders,
            one_pass("film_grain", grain_params(g.intensity, size, g.response, g.frame, g.seed)),
            in);
        const Image want = camref::film_grain(r.stored, g);
        double max_err = 0;
        for (size_t i = 0; i < in.pixel_count(); ++i)
            for (int c = 0; c < 3; ++c) {
                const double w = want.data[i * 4 + c], got = r.out.data[i * 4 + c];
                const double tol = half_ulp(w) + 2e-6 * r.stored.data[i * 4 + c];
                max_err = std::max(max_err, std::abs(got - w));
                ASSERT_LE(std::abs(got - w), tol) << "size " << size << " pixel " << i;
            }
        std::printf("[ grain    ] size %.1f px: max |err| vs the CPU replica %.3g\n", size,
                    max_err);
    }
}

struct Moments {
    double mean = 0, var = 0;
};
Moments moments(const Image& img, uint32_t y0, uint32_t y1, int c) {
    Moments m;
    const double n = double(img.width) * (y1 - y0);
    for (uint32_t y = y0; y < y1; ++y)
        for (uint32_t x = 0; x < img.width; ++x)
            m.mean += img.at(x, y)[c];
    m.mean /= n;
    for (uint32_t y = y0; y < y1; ++y)
        for (uint32_t x = 0; x < img.width; ++x)
            m.var += (img.at(x, y)[c] - m.mean) * (img.at(x, y)[c] - m.mean);
    m.var /= n - 1;
    return m;
}

TEST_F(FilmGrain, PreservesTheMean) {
    // Flat grey c, four frames of 256^2 pixels (N = 4 * 65536): the sample mean of
    // out = c (1 + a r n) has standard error sigma / sqrt(N_eff) with sigma = c a r. For grain
    // size g the lattice has ~N / g^2 independent values, so N_eff ~ N / g^2 (conservative).
    // Allowed: 4 standard errors (a false alarm once in ~16000 runs, and the seeds are fixed
    // anyway) plus one fp16 ulp of c for the store's rounding, which is biased under
    // round-toward-zero. That detects a bias of ~0.15 % of c at g = 1.
    const uint32_t n = 256, frames = 4;
    for (double c : {0.05, 0.4, 0.9})
        for (double size : {1.0, 3.0}) {
            const double a = 0.2, response = 0.5;
            double mean = 0;
            for (uint32_t f = 0; f < frames; ++f)
                mean += moments(grain(flat(n, n, {c, c, c}), grain_params(a, size, response, f, 1)),
                                0, n, 1)
                            .mean /
                        frames;
            const double r = camref::grain_response(c, response), sigma = c * a * r;
            const double tol = 4.0 * sigma * size / std::sqrt(double(n) * n * frames) + half_ulp(c);
            EXPECT_NEAR(mean, c, tol) << "c=" << c << " size " << size;
            std::printf("[ grain    ] c %.2f size %.0f px: mean %.6f (error %+.2g, allowed %.2g)\n",
                        c, size, mean, mean - c, tol);
        }
}

TEST_F(FilmGrain, VarianceFollowsTheLuminanceResponse) {
    // Seven flat bands of 256x32 (N = 8192 each), grain size 1 px (independent pixels). The
    // relative standard deviation must be a * (1 - response sqrt(min(L, 1))). The sample
    // standard deviation's relative standard error is sqrt((kappa - 1) / N) / 2 with kurtosis
    // kappa = 3 - 1.2 / 4 = 2.7 for the Irwin-Hall(4) noise: 0.72 %; 4 of them: 2.9 %. fp16
    // quantisation adds variance ulp^2 / 12, < 1e-4 of sigma^2 here.
    const std::vector<double> levels = {0.02, 0.1, 0.25, 0.5, 0.75, 1.0, 2.0};
    const uint32_t w = 256, band = 32;
    for (double response : {0.8, 0.0}) {
        Image in(w, band * uint32_t(levels.size()), 4, 1.0f);
        for (uint32_t y = 0; y < in.height; ++y)
            for (uint32_t x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c)
                    in.at(x, y)[c] = float(levels[y / band]);
        const double a = 0.2;
        const Image out = grain(in, grain_params(a, 1.0, response, 0, 5));
        for (size_t k = 0; k < levels.size(); ++k) {
            const double c = levels[k];
            const Moments m = moments(out, uint32_t(k) * band, uint32_t(k + 1) * band, 0);
            const double got = std::sqrt(m.var) / c;
            const double want = a * camref::grain_response(c, response);
            EXPECT_NEAR(got / want, 1.0, 0.029) << "L=" << c << " response " << response;
            std::printf(
                "[ grain    ] response %.1f L %.2f: sigma/c %.4f, expected %.4f (%+.2f %%)\n",
                response, c, got, want, 100.0 * (got / want - 1.0));
        }
    }
}

double correlation(const Image& a, const Image& b, double c, int dx = 0) {
    double sab = 0, saa = 0, sbb = 0;
    for (uint32_t y = 0; y < a.height; ++y)
        for (uint32_t x = 0; x + uint32_t(dx) < a.width; ++x) {
            const double u = a.at(x, y)[1] - c, v = b.at(x + uint32_t(dx), y)[1] - c;
            sab += u * v;
            saa += u * u;
            sbb += v * v;
        }
    return sab / std::sqrt(saa * sbb);
}

TEST_F(FilmGrain, FramesAreDecorrelatedAndGrainSizeCorrelatesNeighbours) {
    // For independent noise the sample correlation of N pairs has standard error 1 / sqrt(N):
    // 256^2 pixels, |rho| <= 4 / 256.
    const uint32_t n = 256;
    const double c = 0.3;
    const Image in = flat(n, n, {c, c, c});
    const Image f0 = grain(in, grain_params(0.2, 1.0, 0.0, 0, 3));
    const Image f1 = grain(in, grain_params(0.2, 1.0, 0.0, 1, 3));
    const double frames = correlation(f0, f1, c), lag1 = correlation(f0, f0, c, 1);
    EXPECT_LT(std::abs(frames), 4.0 / n);
    EXPECT_LT(std::abs(lag1), 4.0 / n);
    // Larger grain: neighbours share lattice values. For g = 4 the smoothstep blend makes
    // adjacent pixels' noise strongly correlated, frames still independent.
    const Image g0 = grain(in, grain_params(0.2, 4.0, 0.0, 0, 3));
    const Image g1 = grain(in, grain_params(0.2, 4.0, 0.0, 1, 3));
    const double big_lag1 = correlation(g0, g0, c, 1), big_frames = correlation(g0, g1, c);
    EXPECT_GT(big_lag1, 0.5);
    EXPECT_LT(std::abs(big_frames), 4.0 * 4.0 / n);
    std::printf("[ grain    ] correlation frame 0/1 %+.4f, lag-1 px %+.4f (allowed %.4f); size 4 "
                "px: lag-1 %.3f, frames %+.4f\n",
                frames, lag1, 4.0 / n, big_lag1, big_frames);
}

TEST_F(FilmGrain, ASequenceGetsNewGrainEveryFrameFromTheShotFrame) {
    // One pipeline runs shot frames 1001, 1002 and 1001 again, as the CLI's sequence runner
    // does (FrameInputs::shot_frame). Consecutive frames: the correlation of the grain
    // residuals is within 4 standard errors (1 / sqrt(N), N = 256^2) of 0; the same frame
    // rendered again, after another: bit-identical (the grain depends on the shot frame,
    // not on how many frames the pipeline ran, so a shard agrees with one run). Each frame
    // is the CPU replica's for noise frame shot + the frame parameter (7), within the
    // replica test's tolerance.
    const uint32_t n = 256;
    const Image in = flat(n, n, {0.3, 0.3, 0.3});
    const std::string params = grain_params(0.2, 1.0, 0.0, 7, 3);
    const std::string json = one_pass("film_grain", params);
    const Image stored = camtest::run(*ctx, *shaders, json, in).stored; // what the node reads
    const double c = stored.at(0, 0)[1];
    config::SceneInfo scene;
    scene.width = n;
    scene.height = n;
    Pipeline p(*ctx, *shaders, config::parse(json, "grain.json"), scene);
    auto render = [&](uint32_t shot) {
        FrameInputs f;
        f.color = in;
        f.shot_frame = shot;
        p.run(f);
        return p.output("final");
    };
    const Image a = render(1001), b = render(1002), again = render(1001);
    EXPECT_EQ(a.data, again.data) << "frame 1001 rendered twice differs";
    const double rho = correlation(a, b, c);
    EXPECT_LT(std::abs(rho), 4.0 / n) << "frames 1001 and 1002 share their grain";
    for (auto [shot, got] : {std::pair{1001u, &a}, std::pair{1002u, &b}}) {
        camref::Grain g;
        g.intensity = 0.2;
        g.grain_size_px = 1.0;
        g.response = 0.0;
        g.frame = shot + 7;
        g.seed = 3;
        const Image want = camref::film_grain(stored, g);
        for (size_t i = 0; i < in.pixel_count(); ++i)
            for (int ch = 0; ch < 3; ++ch) {
                const double w = want.data[i * 4 + ch], v = got->data[i * 4 + ch];
                ASSERT_LE(std::abs(v - w), half_ulp(w) + 2e-6 * c)
                    << "shot frame " << shot << " pixel " << i;
            }
    }
    std::printf("[ grain    ] sequence: correlation frame 1001/1002 %+.4f (allowed %.4f), "
                "1001 re-rendered identical\n",
                rho, 4.0 / n);
}

TEST_F(FilmGrain, BlackStaysBlackAndTheTopOfHalfStaysFinite) {
    Image in = flat(64, 64, {0, 0, 0});
    for (uint32_t x = 0; x < 64; ++x)
        for (int c = 0; c < 3; ++c)
            in.at(x, 10)[c] = 65504.0f;
    const Image out = grain(in, grain_params(0.28, 1.0, 0.0, 0, 0));
    for (uint32_t y = 0; y < 64; ++y)
        for (uint32_t x = 0; x < 64; ++x)
            for (int c = 0; c < 4; ++c) {
                const float v = out.at(x, y)[c];
                ASSERT_TRUE(std::isfinite(v)) << x << "," << y;
                if (c < 3 && y != 10) {
                    ASSERT_EQ(v, 0.0f) << x << "," << y;
                }
                if (c < 3 && y == 10) {
                    ASSERT_LE(v, 65504.0f);
                }
            }
}

// ---- sharpen ----------------------------------------------------------------------------

class Sharpen : public test::VulkanTest {};

// Smooth random structure in [0, 1] (a 4x4-box-blurred noise), a few HDR pixels (> 1: CAS's
// amplitude is 0 there) and a black corner (mx = 0), sharpened in both input modes at three
// sharpness values and compared with the fp64 reference (camref::cas, edge-clamped 3x3).
void expect_cas_matches_fp64(vk::Context& ctx, vk::ShaderCompiler& shaders, uint32_t width,
                             uint32_t height) {
    Image in = random_image(width, height, 1.0, 6);
    Image smooth = in;
    for (uint32_t y = 0; y < in.height; ++y)
        for (uint32_t x = 0; x < in.width; ++x)
            for (int c = 0; c < 3; ++c) {
                double s = 0;
                for (int j = 0; j < 4; ++j)
                    for (int i = 0; i < 4; ++i)
                        s +=
                            in.at(std::min(x + i, in.width - 1), std::min(y + j, in.height - 1))[c];
                smooth.at(x, y)[c] = float(s / 16);
            }
    for (uint32_t x = 40; x < 44; ++x)
        smooth.at(x, 30)[0] = 3.0f;
    for (uint32_t y = 0; y < 6; ++y)
        for (uint32_t x = 0; x < 6; ++x)
            for (int c = 0; c < 3; ++c)
                smooth.at(x, y)[c] = 0.0f;
    for (const bool perceptual : {true, false})
        for (double sharpness : {0.0, 0.5, 1.0}) {
            const std::string params = "{\"sharpness\": " + std::to_string(sharpness) +
                                       (perceptual ? "}" : R"(, "input": "encoded"})");
            const camtest::Run r = camtest::run(ctx, shaders, one_pass("sharpen", params), smooth);
            const Image want = camref::cas(r.stored, sharpness, perceptual);
            double max_err = 0, max_change = 0;
            for (size_t i = 0; i < want.pixel_count(); ++i)
                for (int c = 0; c < 3; ++c) {
                    const double w = want.data[i * 4 + c], got = r.out.data[i * 4 + c];
                    ASSERT_TRUE(std::isfinite(got));
                    // fp16 ulp plus fp32 evaluation: the kernel divides by 1 + 4w >= 0.2, so a
                    // few fp32 ulps of the inputs (<= 3) become ~1e-6; sqrt and the square back
                    // double that at most.
                    const double tol = half_ulp(w) + 2e-6;
                    max_err = std::max(max_err, std::abs(got - w));
                    max_change = std::max(max_change, std::abs(w - r.stored.data[i * 4 + c]));
                    ASSERT_LE(std::abs(got - w), tol) << params << " at " << i;
                }
            EXPECT_GT(max_change, 0.02); // the kernel does something here
            std::printf("[ sharpen  ] %ux%u %-8s sharpness %.1f: max |err| vs fp64 %.3g, largest "
                        "change %.3f\n",
                        width, height, perceptual ? "linear" : "encoded", sharpness, max_err,
                        max_change);
        }
}

TEST_F(Sharpen, MatchesTheFp64ContrastAdaptiveKernel) {
    expect_cas_matches_fp64(*ctx, *shaders, 96, 64);
}

TEST_F(Sharpen, AnOddSizeMatchesTheFp64KernelUpToEveryEdge) {
    // The kernel sharpens 4x2 pixels per invocation: 67x45 leaves partial blocks along the
    // right edge (3 of 4 columns inside) and the bottom (1 of 2 rows), whose outside pixels
    // must be skipped and whose edge-clamped taps must still be the image's.
    expect_cas_matches_fp64(*ctx, *shaders, 67, 45);
}

TEST_F(Sharpen, ABlurredStepGetsSteeper) {
    // A vertical mid-tone step from 0.05 to 0.45 blurred by a Gaussian of sigma 1.5 px (erf
    // profile), sharpened in either input mode; slopes measured on the output as stored.
    const uint32_t w = 64, h = 16;
    const double v0 = 0.05, v1 = 0.45;
    Image in(w, h, 4, 1.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const double t = 0.5 * (1.0 + std::erf((x + 0.5 - 32.0) / (1.5 * std::sqrt(2.0))));
            for (int c = 0; c < 3; ++c)
                in.at(x, y)[c] = float(v0 + (v1 - v0) * t);
        }
    auto max_slope = [](const Image& img) {
        double s = 0;
        for (uint32_t x = 0; x + 1 < img.width; ++x)
            s = std::max(s, double(img.at(x + 1, 8)[1] - img.at(x, 8)[1]));
        return s;
    };
    const double before = max_slope(in);
    for (const std::string input : {"linear", "encoded"}) {
        double previous = before;
        for (double sharpness : {0.0, 1.0}) {
            const std::string params =
                R"({"input": ")" + input + R"(", "sharpness": )" + std::to_string(sharpness) + "}";
            const Image out = camtest::run(*ctx, *shaders, one_pass("sharpen", params), in).out;
            const double after = max_slope(out);
            double lo = 1, hi = 0;
            for (uint32_t x = 0; x < w; ++x) {
                lo = std::min(lo, double(out.at(x, 8)[1]));
                hi = std::max(hi, double(out.at(x, 8)[1]));
            }
            // CAS is gentle by design (its lobes shrink as the neighbourhood nears 0 or 1).
            // Measured on lavapipe: x1.048 / x1.130 (linear, sharpness 0 / 1) and x1.046 /
            // x1.108 (encoded). Asserted: x1.02 at sharpness 0, x1.06 at 1 (about half the
            // effect), and more sharpness steeper; a kernel that did nothing (x1.0) or blurred
            // (< 1) fails.
            EXPECT_GT(after, (sharpness == 0.0 ? 1.02 : 1.06) * before) << params;
            EXPECT_GT(after, previous) << params;
            previous = after;
            // The adaptive amplitude limits the ringing: measured undershoot at most 0.0035
            // below 0.05 and overshoot 0.007 above 0.45; allowed 0.015 (4 % of the step).
            EXPECT_GE(lo, v0 - 0.015) << params;
            EXPECT_LE(hi, v1 + 0.015) << params;
            std::printf("[ sharpen  ] blurred step, %-7s sharpness %.1f: max slope %.4f -> %.4f "
                        "per px (x%.3f), range [%.4f, %.4f] from [%.2f, %.2f]\n",
                        input.c_str(), sharpness, before, after, after / before, lo, hi, v0, v1);
        }
    }
}

TEST_F(Sharpen, FlatStaysFlatAndBlackStaysBlack) {
    for (double v : {0.0, 0.37, 1.0}) {
        const Image in = flat(33, 17, {v, v * 0.5, v * 0.25});
        const camtest::Run r =
            camtest::run(*ctx, *shaders, one_pass("sharpen", R"({"sharpness": 1})"), in);
        for (size_t i = 0; i < in.pixel_count(); ++i)
            for (int c = 0; c < 3; ++c) {
                const float got = r.out.data[i * 4 + c], want = r.stored.data[i * 4 + c];
                ASSERT_TRUE(std::isfinite(got));
                if (v == 0.0) {
                    ASSERT_EQ(got, 0.0f);
                }
                // c (1 + 4w) / (1 + 4w) in fp32: within an fp16 ulp.
                ASSERT_NEAR(got, want, half_ulp(want)) << "pixel " << i;
            }
    }
}

} // namespace
} // namespace ag
