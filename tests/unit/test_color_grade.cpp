// color_grade against fp64 (tests/support/grade_reference.h), through the real pipeline:
// sanitise → color_grade, LUTs written as .cube files and read by the node at build time.
// Plus the colour-cube workflow (`afterglow lut embed | extract`) through the real CLI.
//
// Inputs are chosen exactly representable in fp16 (the graph stores them in RGBA16F after
// sanitising), so every reference starts from the value the shader reads. Tolerances:
//  - the RGBA16F output rounds to nearest or toward zero (Vulkan allows either; lavapipe
//    does the latter): up to one fp16 ulp of the value;
//  - fp32 arithmetic in the interpolation: a dozen operations on values <= 1.5, each off by
//    at most 2^-24 relative: under 2e-6 absolute.
#include "engine/config/builder.h"
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/io/cube.h"
#include "engine/io/half.h"
#include "engine/io/png.h"
#include "engine/pipeline.h"
#include "engine/scene/test_frame.h"
#include "support/grade_reference.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"
#include "support/vulkan_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace ag {
namespace {

using ref::grade::Rgb;
namespace rg = ref::grade;

#define EXPECT_HAS(haystack, needle)                                                               \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos)                               \
        << "expected to find: " << (needle) << "\nin: " << (haystack)

double q16(double v) {
    return half_to_float(float_to_half(float(v)));
}
// One ulp of the fp16 value nearest v (normal or subnormal).
double ulp16(double v) {
    const double a = std::abs(v);
    if (a < std::exp2(-14)) return std::exp2(-24);
    return std::exp2(std::floor(std::log2(a)) - 10);
}
constexpr double kArith = 2e-6; // fp32 interpolation arithmetic, see the header comment

// The node clamps its output at 0 (no negative light leaves it); the look's saturation
// overshoots below 0 near the primaries.
Rgb pos(Rgb v) {
    for (double& x : v)
        x = std::max(x, 0.0);
    return v;
}

fs::path temp_dir(const std::string& what) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path d =
        fs::temp_directory_path() /
        ("afterglow-test-grade-" + std::to_string(::getpid()) + "-" + what + "-" + info->name());
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string one_pass(const std::string& params) {
    return R"({"version": "1.0", "passes": [{"id": "g", "type": "color_grade", "inputs": )"
           R"({"color": "scene.color"}, "params": )" +
           params + R"(}], "outputs": {"final": "g.color"}})";
}

// Pixels as an image, one per entry, rounded to fp16 first.
Image image_of(std::vector<Rgb>& px, uint32_t width = 64) {
    const uint32_t h = uint32_t((px.size() + width - 1) / width);
    while (px.size() < size_t(width) * h)
        px.push_back(px.back());
    Image img(width, h, 4, 1.0f);
    for (size_t i = 0; i < px.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            px[i][c] = q16(px[i][c]);
            img.data[4 * i + c] = float(px[i][c]);
        }
    return img;
}

// Random points of [0, 1]^3 on the 1/2048 grid (exact in fp16), then the grey axis.
std::vector<Rgb> unit_cube_points(size_t n, uint32_t seed = 1) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> k(0, 2048);
    std::vector<Rgb> px;
    for (size_t i = 0; i < n; ++i)
        px.push_back({k(rng) / 2048.0, k(rng) / 2048.0, k(rng) / 2048.0});
    for (int i = 0; i <= 2048; i += 4)
        px.push_back({i / 2048.0, i / 2048.0, i / 2048.0});
    return px;
}

class ColorGrade : public test::VulkanTest {
  protected:
    void SetUp() override {
        VulkanTest::SetUp();
        dir_ = temp_dir("gpu");
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
        VulkanTest::TearDown();
    }
    // Writes the LUT and returns what the node will read back from the file.
    CubeLut save(const std::string& name, const CubeLut& lut) {
        write_cube(path(name), lut, 9);
        return read_cube(path(name));
    }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    Image run(const std::string& params, const Image& input) {
        // The config lives in the temp dir, so "lut" paths are relative to it.
        const config::GraphConfig cfg = config::parse(one_pass(params), path("graph.json"));
        config::SceneInfo scene;
        scene.width = input.width;
        scene.height = input.height;
        Pipeline p(*ctx, *shaders, cfg, scene);
        FrameInputs f;
        f.color = input;
        p.run(f);
        return p.output("final");
    }
    fs::path dir_;
};

// Second derivatives of f on [0, 1]^3 (central differences on a 32^3 grid, +10% for what
// lies between the grid points), per output channel, for the interpolation error bounds:
//  - trilinear = I_r I_g I_b, so f - If telescopes into three 1D errors: h^2/8 times
//    the sum over axes of max |d^2 f / dx_j^2|;
//  - tetrahedral is linear interpolation on a simplex whose smallest enclosing ball has
//    radius R = h sqrt(3) / 2 (half the cell diagonal): |f - Lf| <= R^2 / 2 max |D^2_u f|
//    (Waldron, SIAM J. Numer. Anal. 35(3), 1998) = 3 h^2 / 8 times the largest directional
//    second derivative, bounded here by the Hessian's Frobenius norm.
struct Curvature {
    double axis_sum = 0, hessian = 0; // the worse channel of each
};
Curvature curvature(const std::function<Rgb(const Rgb&)>& f) {
    const double e = 1e-3;
    double axis_max[3][3] = {};
    Curvature k;
    for (int i = 0; i < 32; ++i)
        for (int j = 0; j < 32; ++j)
            for (int l = 0; l < 32; ++l) {
                const Rgb x{e + (1 - 2 * e) * i / 31.0, e + (1 - 2 * e) * j / 31.0,
                            e + (1 - 2 * e) * l / 31.0};
                auto at = [&](int a, double da, int b, double db) {
                    Rgb y = x;
                    y[a] += da;
                    y[b] += db;
                    return f(y);
                };
                const Rgb f0 = f(x);
                double h[3][3][3]; // channel, axis, axis
                for (int a = 0; a < 3; ++a)
                    for (int b = a; b < 3; ++b) {
                        Rgb d;
                        if (a == b) {
                            const Rgb p = at(a, e, a, 0), m = at(a, -e, a, 0);
                            for (int c = 0; c < 3; ++c)
                                d[c] = (p[c] - 2 * f0[c] + m[c]) / (e * e);
                        } else {
                            const Rgb pp = at(a, e, b, e), pm = at(a, e, b, -e),
                                      mp = at(a, -e, b, e), mm = at(a, -e, b, -e);
                            for (int c = 0; c < 3; ++c)
                                d[c] = (pp[c] - pm[c] - mp[c] + mm[c]) / (4 * e * e);
                        }
                        for (int c = 0; c < 3; ++c)
                            h[c][a][b] = h[c][b][a] = d[c];
                    }
                for (int c = 0; c < 3; ++c) {
                    double frob = 0;
                    for (int a = 0; a < 3; ++a) {
                        axis_max[c][a] = std::max(axis_max[c][a], std::abs(h[c][a][a]));
                        for (int b = 0; b < 3; ++b)
                            frob += h[c][a][b] * h[c][a][b];
                    }
                    k.hessian = std::max(k.hessian, std::sqrt(frob));
                }
            }
    for (int c = 0; c < 3; ++c)
        k.axis_sum = std::max(k.axis_sum, axis_max[c][0] + axis_max[c][1] + axis_max[c][2]);
    k.axis_sum *= 1.1;
    k.hessian *= 1.1;
    return k;
}

struct Errors {
    double max = 0, sum = 0;
    size_t n = 0;
    void add(double e) {
        max = std::max(max, e);
        sum += e;
        ++n;
    }
    double mean() const { return n ? sum / double(n) : 0; }
};

// ---- identity and exact greys --------------------------------------------------------------

TEST_F(ColorGrade, IdentityLutIsExact) {
    std::vector<Rgb> px = unit_cube_points(4096);
    const Image in = image_of(px);
    for (uint32_t n : {17u, 33u, 65u}) {
        save("id.cube", identity_cube(n));
        for (const char* interp : {"trilinear", "tetrahedral"}) {
            const Image out = run(R"({"lut": "id.cube", "shaper": "none", "interpolation": ")" +
                                      std::string(interp) + "\"}",
                                  in);
            size_t wrong = 0;
            for (size_t i = 0; i < px.size(); ++i)
                for (int c = 0; c < 3; ++c)
                    wrong += out.data[4 * i + c] != float(px[i][c]);
            // Dyadic lattice (i / 2^k) and fp16 inputs: every step is exact in fp32.
            EXPECT_EQ(wrong, 0u) << n << " " << interp;
        }
    }
}

TEST_F(ColorGrade, TetrahedralKeepsGreysNeutral) {
    // A grade that maps greys to greys (S-curve, then a saturation that grows with chroma,
    // like a vibrance control, around Rec. 709 luma): the diagonal entries are exact greys.
    // Tetrahedral reads only those for a grey input; trilinear mixes in off-diagonal
    // entries. (With a saturation linear in chroma, trilinear's symmetric weights would
    // cancel the off-grey parts exactly; this one does not cancel.)
    auto neutral = [](const Rgb& x) {
        Rgb y = x;
        const double pi = 3.14159265358979323846;
        for (double& v : y)
            v = v - 0.35 * std::sin(2 * pi * v) / (2 * pi);
        const double l = rg::luma709(y);
        double chroma2 = 0;
        for (double v : y)
            chroma2 += (v - l) * (v - l);
        for (double& v : y)
            v = l + (1.2 + 4 * chroma2) * (v - l);
        return y;
    };
    std::vector<Rgb> px;
    for (int i = 0; i <= 2048; ++i)
        px.push_back({i / 2048.0, i / 2048.0, i / 2048.0});
    const Image in = image_of(px);
    const CubeLut lut = save("n.cube", rg::make_lut3d(17, neutral));
    const Image tet = run(R"({"lut": "n.cube", "shaper": "none"})", in);
    const Image tri =
        run(R"({"lut": "n.cube", "shaper": "none", "interpolation": "trilinear"})", in);
    size_t off_grey = 0;
    double tri_spread = 0, tet_err = 0;
    for (size_t i = 0; i < px.size(); ++i) {
        const float* t = &tet.data[4 * i];
        off_grey += t[0] != t[1] || t[1] != t[2];
        const float* l = &tri.data[4 * i];
        tri_spread =
            std::max({tri_spread, double(std::abs(l[0] - l[1])), double(std::abs(l[1] - l[2]))});
        const Rgb want = pos(rg::tetrahedral(lut, px[i]));
        tet_err = std::max(tet_err, std::abs(t[0] - want[0]) - ulp16(want[0]));
    }
    std::printf("grey axis, 17^3 neutral LUT: tetrahedral off-grey pixels %zu, trilinear "
                "max |r-g|,|g-b| %.3f codes\n",
                off_grey, tri_spread * 255);
    EXPECT_EQ(off_grey, 0u);
    EXPECT_LE(tet_err, kArith);
    // The property is tetrahedral's, not the LUT's: trilinear does leave the grey axis.
    EXPECT_GT(tri_spread * 255, 0.01);
}

// ---- LUT application against the analytic grade it was made from ---------------------------

TEST_F(ColorGrade, LutMatchesTheAnalyticGradeItWasMadeFrom) {
    std::vector<Rgb> px = unit_cube_points(8192, 3);
    const size_t grey_from = 8192;
    const Image in = image_of(px);
    std::printf("\nwarm_contrast look through a LUT, 8-bit codes (x255) of the LUT's output;\n"
                "inputs: 8192 random points of [0,1]^3 + 513 greys; 'method' = fp64 "
                "interpolation vs the look,\n'gpu' = the node's output vs the look, "
                "'greys' = gpu on the grey axis\n");
    std::printf("%-4s %-12s %10s %10s %10s %10s %10s %10s %9s\n", "N", "interp", "method max",
                "method mean", "gpu max", "gpu mean", "greys max", "greys mean", "bound");
    double method_max[2][3] = {};
    int ni = 0;
    const Curvature k = curvature(rg::warm_contrast_look);
    std::printf("curvature: trilinear sum of axis maxima %.3f, Hessian norm %.3f\n", k.axis_sum,
                k.hessian);
    for (uint32_t n : {17u, 33u, 65u}) {
        const CubeLut lut = save("look.cube", rg::make_lut3d(n, rg::warm_contrast_look));
        const double h = 1.0 / (n - 1);
        for (int tet = 0; tet < 2; ++tet) {
            const Image out =
                run(std::string(R"({"lut": "look.cube", "shaper": "none", )") +
                        R"("interpolation": ")" + (tet ? "tetrahedral" : "trilinear") + "\"}",
                    in);
            Errors method, gpu, greys;
            double impl = 0; // the shader against the fp64 interpolation of the same table
            for (size_t i = 0; i < px.size(); ++i) {
                const Rgb want = pos(rg::warm_contrast_look(px[i]));
                const Rgb interp =
                    pos(tet ? rg::tetrahedral(lut, px[i]) : rg::trilinear(lut, px[i]));
                for (int c = 0; c < 3; ++c) {
                    const double got = out.data[4 * i + c];
                    method.add(std::abs(interp[c] - want[c]) * 255);
                    (i >= grey_from ? greys : gpu).add(std::abs(got - want[c]) * 255);
                    impl = std::max(impl, std::abs(got - interp[c]) - ulp16(interp[c]));
                }
            }
            std::printf("%-4u %-12s %10.4f %10.4f %10.4f %10.4f %10.4f %10.4f %9.3f\n", n,
                        tet ? "tetrahedral" : "trilinear", method.max, method.mean(), gpu.max,
                        gpu.mean(), greys.max, greys.mean(),
                        (tet ? 3 * k.hessian : k.axis_sum) * h * h / 8 * 255);
            EXPECT_LE(impl, kArith) << n << (tet ? " tetrahedral" : " trilinear");
            // The a priori bounds (see curvature()); clamping at 0 cannot add error.
            const double bound = (tet ? 3 * k.hessian : k.axis_sum) * h * h / 8 * 255;
            EXPECT_LE(method.max, bound) << n;
            EXPECT_LE(gpu.max, bound + (ulp16(1.3) + kArith) * 255) << n;
            method_max[tet][ni] = method.max;
        }
        ++ni;
    }
    // Second order: halving h divides the error by ~4; demand at least 3.
    for (int tet = 0; tet < 2; ++tet)
        for (int i = 1; i < 3; ++i)
            EXPECT_LT(method_max[tet][i], method_max[tet][i - 1] / 3) << tet << " " << i;
}

TEST_F(ColorGrade, DomainAnd1DLuts) {
    // A 3D LUT over a shifted domain; inputs beyond it clamp to its faces.
    const Rgb dmin{-0.25, 0.0, 0.125}, dmax{1.5, 2.0, 1.125};
    const CubeLut lut3 = save("dom.cube", rg::make_lut3d(9, rg::warm_contrast_look, dmin, dmax));
    std::vector<Rgb> px;
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> k(0, 2600);
    for (int i = 0; i < 2048; ++i)
        px.push_back({k(rng) / 1024.0, k(rng) / 1024.0, k(rng) / 2048.0});
    const Image in = image_of(px);
    for (const char* interp : {"trilinear", "tetrahedral"}) {
        const Image out = run(R"({"lut": "dom.cube", "shaper": "none", "interpolation": ")" +
                                  std::string(interp) + "\"}",
                              in);
        double worst = 0;
        for (size_t i = 0; i < px.size(); ++i) {
            const Rgb want = pos(std::string(interp) == "trilinear" ? rg::trilinear(lut3, px[i])
                                                                    : rg::tetrahedral(lut3, px[i]));
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(out.data[4 * i + c] - want[c]) - ulp16(want[c]));
        }
        EXPECT_LE(worst, kArith) << interp;
    }

    // A 1D LUT with a different curve per channel (so a channel mix-up shows), domain [0, 2].
    CubeLut lut1;
    lut1.is_3d = false;
    lut1.size = 1000;
    lut1.domain_max = {2, 2, 2};
    const double gam[3] = {1 / 2.2, 1 / 1.8, 1 / 2.6};
    for (uint32_t i = 0; i < lut1.size; ++i)
        for (int c = 0; c < 3; ++c)
            lut1.data.push_back(float(std::pow(2.0 * i / (lut1.size - 1), gam[c])));
    lut1 = save("one.cube", lut1);
    const Image out = run(R"({"lut": "one.cube", "shaper": "none"})", in);
    double worst = 0, vs_curve = 0;
    for (size_t i = 0; i < px.size(); ++i) {
        const Rgb want = rg::lut1d(lut1, px[i]);
        for (int c = 0; c < 3; ++c) {
            worst = std::max(worst, std::abs(out.data[4 * i + c] - want[c]) - ulp16(want[c]));
            if (px[i][c] > 0.05 && px[i][c] <= 2)
                vs_curve = std::max(vs_curve, std::abs(want[c] - std::pow(px[i][c], gam[c])));
        }
    }
    EXPECT_LE(worst, kArith);
    EXPECT_LT(vs_curve, 1e-3); // the table itself is a fine sampling of the curves
}

TEST_F(ColorGrade, ShapersSrgbAndLog2) {
    // srgb: the LUT takes and gives sRGB-encoded values; the node encodes, looks up, decodes.
    std::vector<Rgb> px = unit_cube_points(4096, 9);
    const Image in = image_of(px);
    const CubeLut look = save("look.cube", rg::make_lut3d(33, rg::warm_contrast_look));
    const Image out = run(R"({"lut": "look.cube", "shaper": "srgb"})", in);
    double worst = 0;
    for (size_t i = 0; i < px.size(); ++i) {
        Rgb e;
        for (int c = 0; c < 3; ++c)
            e[c] = rg::srgb_encode_ext(px[i][c]);
        const Rgb y = rg::tetrahedral(look, e);
        for (int c = 0; c < 3; ++c) {
            const double want = rg::srgb_decode_ext(y[c]);
            // fp32 pow in encode and decode (a few ulp each), magnified by the curves' slopes
            // (decode: <= 2.5 above 0.04; encode: 12.92): 2e-5 absolute covers it.
            worst = std::max(worst, std::abs(out.data[4 * i + c] - want) - ulp16(want));
        }
    }
    std::printf("srgb shaper, 33^3 tetrahedral: worst excess over 1 fp16 ulp %.2e\n", worst);
    EXPECT_LE(worst, 2e-5);

    // log2: an HDR curve (Reinhard per channel, x / (1 + x), times a tint) sampled at the
    // shaper's lattice: entry u = f(0.18 2^(min + u (max - min))).
    const double lo = -8, hi = 8;
    const Rgb tint{1.0, 0.95, 0.85};
    auto hdr_curve = [&](const Rgb& x) {
        Rgb y;
        for (int c = 0; c < 3; ++c)
            y[c] = tint[c] * x[c] / (1 + x[c]);
        return y;
    };
    auto from_shaped = [&](const Rgb& u) {
        Rgb x;
        for (int c = 0; c < 3; ++c)
            x[c] = rg::log2_unshaper(u[c], lo, hi);
        return hdr_curve(x);
    };
    const uint32_t n = 33;
    save("hdr.cube", rg::make_lut3d(n, from_shaped));
    std::vector<Rgb> hdr;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> ev(lo, hi);
    for (int i = 0; i < 4096; ++i)
        hdr.push_back(
            {0.18 * std::exp2(ev(rng)), 0.18 * std::exp2(ev(rng)), 0.18 * std::exp2(ev(rng))});
    hdr.push_back({0.0, 0.18 * std::exp2(12), 0.18}); // below and above the shaper's range
    const size_t edge = hdr.size() - 1;
    const Image hin = image_of(hdr);
    // A priori bound: f(u) is separable, so trilinear's error is h^2/8 max|f''(u)| (in u);
    // tetrahedral's three times that (see the LUT test). f'' measured by differences.
    double m2 = 0;
    for (double u = 0; u <= 1; u += 1e-3)
        for (int c = 0; c < 3; ++c) {
            const double d = 1e-4;
            auto f = [&](double v) { return from_shaped({v, v, v})[c]; };
            m2 = std::max(m2, std::abs(f(u + d) - 2 * f(u) + f(u - d)) / (d * d));
        }
    const double h = 1.0 / (n - 1);
    std::printf("log2 shaper [-8, +8] EV, 33^3, Reinhard x tint, codes of the linear output:\n");
    for (const char* interp : {"trilinear", "tetrahedral"}) {
        const bool tet = std::string(interp) == "tetrahedral";
        const Image hout = run(R"({"lut": "hdr.cube", "shaper": "log2", "interpolation": ")" +
                                   std::string(interp) + "\"}",
                               hin);
        Errors e;
        for (size_t i = 0; i < edge; ++i) {
            const Rgb want = hdr_curve(hdr[i]);
            for (int c = 0; c < 3; ++c)
                e.add(std::abs(hout.data[4 * i + c] - want[c]) * 255);
        }
        const double bound = (tet ? 3 : 1) * h * h / 8 * m2 * 255 + (ulp16(1) + 1e-5) * 255;
        std::printf("  %-12s max %.4f mean %.4f (bound %.3f)\n", interp, e.max, e.mean(), bound);
        EXPECT_LE(e.max, bound) << interp;
        // Outside the range: the first and the last entry.
        const Rgb first = hdr_curve({0.18 * std::exp2(lo), 0, 0});
        const Rgb last = hdr_curve({0, 0.18 * std::exp2(hi), 0});
        EXPECT_NEAR(hout.data[4 * edge + 0], first[0], ulp16(first[0]) + 1e-6);
        EXPECT_NEAR(hout.data[4 * edge + 1], last[1], ulp16(last[1]) + 1e-6);
    }
}

TEST_F(ColorGrade, Fp16StorageIsTheRoundedTable) {
    std::vector<Rgb> px = unit_cube_points(4096, 13);
    const Image in = image_of(px);
    CubeLut lut = save("look.cube", rg::make_lut3d(33, rg::warm_contrast_look));
    CubeLut rounded = lut;
    for (float& v : rounded.data)
        v = float(q16(v));
    for (const char* interp : {"trilinear", "tetrahedral"}) {
        const std::string common = R"({"lut": "look.cube", "shaper": "none", "interpolation": ")" +
                                   std::string(interp) + "\", ";
        const Image h = run(common + R"("lut_storage": "fp16"})", in);
        const Image f = run(common + R"("lut_storage": "fp32"})", in);
        const bool tet = std::string(interp) == "tetrahedral";
        double worst = 0, diff = 0;
        for (size_t i = 0; i < px.size(); ++i) {
            const Rgb want =
                pos(tet ? rg::tetrahedral(rounded, px[i]) : rg::trilinear(rounded, px[i]));
            for (int c = 0; c < 3; ++c) {
                worst = std::max(worst, std::abs(h.data[4 * i + c] - want[c]) - ulp16(want[c]));
                diff = std::max(diff, double(std::abs(h.data[4 * i + c] - f.data[4 * i + c])));
            }
        }
        EXPECT_LE(worst, kArith) << interp;
        // Entries rounded by half an fp16 ulp (<= 2^-11 of 1.3), outputs by one ulp each.
        EXPECT_LE(diff, std::exp2(-11) * 1.3 + 2 * ulp16(1.3)) << interp;
        EXPECT_GT(diff, 0.0) << interp << ": the fp16 table should differ somewhere";
    }
    // And a 1D table, whose channels unpack separately.
    CubeLut one;
    one.is_3d = false;
    one.size = 256;
    for (uint32_t i = 0; i < one.size; ++i)
        for (int c = 0; c < 3; ++c)
            one.data.push_back(float(std::pow(i / 255.0, 0.4 + 0.2 * c)));
    one = save("one.cube", one);
    for (float& v : one.data)
        v = float(q16(v));
    const Image h = run(R"({"lut": "one.cube", "shaper": "none", "lut_storage": "fp16"})", in);
    double worst = 0;
    for (size_t i = 0; i < px.size(); ++i) {
        const Rgb want = rg::lut1d(one, px[i]);
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(h.data[4 * i + c] - want[c]) - ulp16(want[c]));
    }
    EXPECT_LE(worst, kArith);
}

// ---- the analytic grade against fp64 -------------------------------------------------------

TEST_F(ColorGrade, AnalyticGradeMatchesFp64) {
    // An HDR ramp (0, then 2^-12 .. 2^8 in quarter stops) in four hues.
    std::vector<Rgb> px;
    const Rgb hues[4] = {{1, 1, 1}, {1, 0.5, 0.1}, {0.05, 1, 0.3}, {0.2, 0.1, 1}};
    for (const Rgb& hue : hues) {
        px.push_back({0, 0, 0});
        for (int i = -48; i <= 32; ++i)
            px.push_back({std::exp2(i / 4.0) * hue[0], std::exp2(i / 4.0) * hue[1],
                          std::exp2(i / 4.0) * hue[2]});
    }
    const Image in = image_of(px);
    rg::Cdl g;
    g.slope = {1.2, 1.0, 0.8};
    g.offset = {0.01, 0.0, -0.02};
    g.power = {1.1, 0.95, 1.3};
    g.saturation = 1.3;
    g.contrast = 1.2;
    g.pivot = 0.18;
    const std::string params = R"({"slope_r": 1.2, "slope_g": 1.0, "slope_b": 0.8, )"
                               R"("offset_r": 0.01, "offset_g": 0.0, "offset_b": -0.02, )"
                               R"("power_r": 1.1, "power_g": 0.95, "power_b": 1.3, )"
                               R"("saturation": 1.3, "contrast": 1.2)";
    const Image out = run(params + "}", in);
    double worst_ulps = 0;
    for (size_t i = 0; i < px.size(); ++i) {
        const Rgb want = rg::analytic(px[i], g);
        for (int c = 0; c < 3; ++c) {
            // Output rounding (1 ulp) plus fp32 pow, two of them chained (CDL power, contrast):
            // relative error a few 2^-23 times |log2| of the argument (<= 14 here), < 1e-5.
            const double tol = ulp16(want[c]) + 1e-5 * want[c] + 1e-7;
            EXPECT_NEAR(out.data[4 * i + c], want[c], tol) << i << " " << c;
            worst_ulps = std::max(worst_ulps, std::abs(out.data[4 * i + c] - want[c]) /
                                                  std::max(ulp16(want[c]), 1e-30));
        }
    }
    std::printf("analytic CDL + saturation + contrast vs fp64 on 2^-12..2^8: worst %.2f fp16 ulp\n",
                worst_ulps);

    // Without power and contrast the shader skips both pows (HAS_POWER/HAS_CONTRAST = 0).
    rg::Cdl lin = g;
    lin.power = {1, 1, 1};
    lin.contrast = 1;
    const Image out2 = run(R"({"slope_r": 1.2, "slope_g": 1.0, "slope_b": 0.8, "offset_r": 0.01, )"
                           R"("offset_b": -0.02, "saturation": 1.3})",
                           in);
    for (size_t i = 0; i < px.size(); ++i) {
        const Rgb want = rg::analytic(px[i], lin);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(out2.data[4 * i + c], want[c], ulp16(want[c]) + 1e-6 * want[c] + 1e-7)
                << i << " " << c;
    }

    // The analytic grade comes before the LUT: grade, then the table.
    const CubeLut lut = save("look.cube", rg::make_lut3d(17, rg::warm_contrast_look));
    std::vector<Rgb> unit = unit_cube_points(2048, 17);
    const Image uin = image_of(unit);
    const Image both = run(params + R"(, "lut": "look.cube", "shaper": "none"})", uin);
    double worst = 0;
    for (size_t i = 0; i < unit.size(); ++i) {
        const Rgb want = pos(rg::tetrahedral(lut, rg::analytic(unit[i], g)));
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(both.data[4 * i + c] - want[c]) - ulp16(want[c]));
    }
    // The grade's fp32 error (<= 1e-5 relative of values <= ~2) moves the lookup point,
    // and the table's slope (<= ~1.7) carries it to the output.
    EXPECT_LE(worst, 4e-5);
}

TEST_F(ColorGrade, ShippedConfigRuns) {
    const config::GraphConfig cfg =
        config::load_file(std::string(AG_SOURCE_CONFIG_DIR) + "/color_grade.json");
    config::SceneInfo scene;
    scene.width = 64;
    scene.height = 36;
    Pipeline p(*ctx, *shaders, cfg, scene);
    FrameInputs f;
    f.color = make_test_frame(64, 36);
    p.run(f);
    const Image out = p.output(p.outputs().front().first);
    double sum = 0;
    for (size_t i = 0; i < out.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c) {
            const float v = out.data[4 * i + c];
            ASSERT_TRUE(std::isfinite(v) && v >= 0 && v <= 1) << i << " " << v;
            sum += v;
        }
    EXPECT_GT(sum, 0);
}

// ---- build-time errors (no device) ---------------------------------------------------------

class ColorGradeBuild : public test::ScratchDir {
  protected:
    // Builds a one-node graph whose config file sits in the temp dir.
    void build(const std::string& params) const {
        const config::GraphConfig cfg = config::parse(one_pass(params), file("g.json"));
        config::SceneInfo scene;
        scene.width = 8;
        scene.height = 8;
        config::build_graph(cfg, scene);
    }
    std::string error(const std::string& params, ErrorKind kind) const {
        try {
            build(params);
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), kind) << e.what();
            return e.what();
        }
        ADD_FAILURE() << "no error for " << params;
        return {};
    }
};

TEST_F(ColorGradeBuild, LutPathsAreRelativeToTheConfig) {
    fs::create_directories(dir_ / "looks");
    write_cube(file("looks/a.cube"), identity_cube(2));
    EXPECT_NO_THROW(build(R"({"lut": "looks/a.cube"})"));
    // Absolute paths and ../ are refused unless allowed (config.cpp check_path).
    EXPECT_THROW(build(R"({"lut": ")" + file("looks/a.cube") + "\"}"), Error);
    EXPECT_THROW(build(R"({"lut": "looks/../../a.cube"})"), Error);
    ::setenv("AFTERGLOW_ALLOW_OUTSIDE_PATHS", "1", 1);
    EXPECT_NO_THROW(build(R"({"lut": ")" + file("looks/a.cube") + "\"}"));
    ::unsetenv("AFTERGLOW_ALLOW_OUTSIDE_PATHS");
    // The table becomes node-supplied data for an imported buffer.
    const config::GraphConfig cfg =
        config::parse(one_pass(R"({"lut": "looks/a.cube"})"), file("g.json"));
    config::SceneInfo scene;
    scene.width = scene.height = 4;
    const config::BuiltGraph built = config::build_graph(cfg, scene);
    ASSERT_EQ(built.constants.size(), 1u);
    EXPECT_EQ(built.constants[0].resource, "g.lut");
    EXPECT_EQ(built.constants[0].bytes.size(), 8u * 12u);
    EXPECT_NO_THROW(build("{}")); // no LUT: the analytic grade alone
}

TEST_F(ColorGradeBuild, BadLutsAreInputErrorsNamingFileAndLine) {
    EXPECT_HAS(error(R"({"lut": "absent.cube"})", ErrorKind::InputData),
               "pass 'g', lut: " + file("absent.cube") + ": no such .cube file");
    std::ofstream(file("bad.cube")) << "LUT_3D_SIZE 2\n0 0 0\n0 nan 0\n";
    EXPECT_HAS(error(R"({"lut": "bad.cube"})", ErrorKind::InputData),
               file("bad.cube") + ":3: green value: 'nan' is not a finite number");
    EXPECT_HAS(error(R"({"lut": "."})", ErrorKind::InputData), "not a regular file");
    write_cube(file("a.cube"), identity_cube(2));
    EXPECT_HAS(error(R"({"lut": "a.cube", "shaper": "log2", "shaper_min_ev": 2, )"
                     R"("shaper_max_ev": 2})",
                     ErrorKind::Config),
               "pass 'g': shaper_min_ev (2.000000) must be below shaper_max_ev (2.000000)");
    EXPECT_HAS(error(R"({"lut": 3})", ErrorKind::Config), "expected a string");
    EXPECT_HAS(error(R"({"interpolation": "cubic"})", ErrorKind::Config), "cubic");
}

// The shipped look is the warm_contrast look sampled at 7^3 points, 4 decimals. Regenerate:
// AFTERGLOW_WRITE_LUTS=1 afterglow_tests --gtest_filter=ColorGradeBuild.ShippedLutIsTheLook
TEST_F(ColorGradeBuild, ShippedLutIsTheLook) {
    const std::string shipped = std::string(AG_SOURCE_CONFIG_DIR) + "/luts/warm_contrast.cube";
    CubeLut want = rg::make_lut3d(7, rg::warm_contrast_look);
    want.title = "warm contrast (afterglow test look, sRGB-encoded in and out)";
    if (std::getenv("AFTERGLOW_WRITE_LUTS")) write_cube(shipped, want, 4);
    const CubeLut got = read_cube(shipped);
    ASSERT_EQ(got.size, 7u);
    ASSERT_EQ(got.data.size(), want.data.size());
    for (size_t i = 0; i < want.data.size(); ++i)
        EXPECT_NEAR(got.data[i], want.data[i], 0.5e-4 + 1e-7) << i;
    EXPECT_LE(fs::file_size(shipped), 8u * 1024);
}

// ---- the colour-cube workflow through the CLI ----------------------------------------------

using Result = test::CommandResult;
using test::run_cli;

class LutWorkflow : public ColorGradeBuild {};

TEST_F(LutWorkflow, UngradedRoundTripIsTheIdentity) {
    for (uint32_t n : {16u, 32u}) {
        const std::string strip = file("strip.png"), cube = file("grade.cube");
        Result r = run_cli({"lut", "embed", "--size", "1100x60", "--output", strip, "--lut-size",
                            std::to_string(n)});
        ASSERT_EQ(r.status, 0) << r.out;
        r = run_cli({"lut", "extract", "--input", strip, "--output", cube});
        ASSERT_EQ(r.status, 0) << r.out;
        const CubeLut lut = read_cube(cube);
        ASSERT_EQ(lut.size, n);
        ASSERT_TRUE(lut.is_3d);
        double worst = 0;
        for (uint32_t b = 0; b < n; ++b)
            for (uint32_t g = 0; g < n; ++g)
                for (uint32_t red = 0; red < n; ++red) {
                    const uint32_t idx[3] = {red, g, b};
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(worst,
                                         std::abs(lut.at(red, g, b)[c] - idx[c] / double(n - 1)));
                }
        std::printf("lut embed/extract %u^3, ungraded: max |LUT - identity| = %.3f/255\n", n,
                    worst * 255);
        // 8-bit codes: i / (n - 1) is off by at most half a code (0 for n = 16: 255 / 15 = 17
        // exactly), then 6 decimals in the .cube (5e-7).
        EXPECT_LE(worst, (n == 16 ? 0.0 : 0.5 / 255) + 1e-6) << n;
    }
}

TEST_F(LutWorkflow, GradedStripBecomesTheGrade) {
    // A screenshot: the built-in frame, display-encoded.
    const Image frame = make_test_frame(320, 180);
    Image shot(320, 180, 4, 1.0f);
    for (size_t i = 0; i < frame.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c)
            shot.data[4 * i + c] =
                float(ref::grade::srgb_encode_ext(std::min(1.0, double(frame.data[4 * i + c]))));
    write_png(file("shot.png"), shot);
    const Result r1 =
        run_cli({"lut", "embed", "--input", file("shot.png"), "--output", file("strip.png")});
    ASSERT_EQ(r1.status, 0) << r1.out;
    // The embed leaves the rest of the picture alone.
    const Image before = read_png(file("shot.png"));
    const Image strip = read_png(file("strip.png"));
    size_t changed = 0;
    for (uint32_t y = 0; y < strip.height; ++y)
        for (uint32_t x = 0; x < strip.width; ++x)
            if (x >= 256 || y >= 17)
                for (int c = 0; c < 4; ++c)
                    changed += strip.at(x, y)[c] != before.at(x, y)[c];
    EXPECT_EQ(changed, 0u);

    // "A photo editor": the look applied to every pixel, saved as 8-bit PNG again.
    Image graded = strip;
    for (size_t i = 0; i < graded.pixel_count(); ++i) {
        const Rgb y = rg::warm_contrast_look(
            {graded.data[4 * i], graded.data[4 * i + 1], graded.data[4 * i + 2]});
        for (int c = 0; c < 3; ++c)
            graded.data[4 * i + c] = float(y[c]);
    }
    write_png(file("graded.png"), graded);
    const Result r2 =
        run_cli({"lut", "extract", "--input", file("graded.png"), "--output", file("look.cube")});
    ASSERT_EQ(r2.status, 0) << r2.out;
    const CubeLut lut = read_cube(file("look.cube"));
    ASSERT_EQ(lut.size, 16u);
    double worst = 0;
    for (uint32_t b = 0; b < 16; ++b)
        for (uint32_t g = 0; g < 16; ++g)
            for (uint32_t red = 0; red < 16; ++red) {
                const Rgb want = rg::warm_contrast_look({red / 15.0, g / 15.0, b / 15.0});
                for (int c = 0; c < 3; ++c)
                    worst = std::max(
                        worst, std::abs(lut.at(red, g, b)[c] - std::clamp(want[c], 0.0, 1.0)));
            }
    // The PNG holds the look clipped to [0, 1] and quantised to 8 bits.
    EXPECT_LE(worst, 0.5 / 255 + 1e-6);

    // The extracted LUT drives color_grade through `afterglow run`.
    std::ofstream(file("grade.json"))
        << R"({"version": "1.0", "passes": [)"
           R"({"id": "tm", "type": "tonemap", "inputs": {"color": "scene.color"}},)"
           R"({"id": "g", "type": "color_grade", "inputs": {"color": "tm.color"}, )"
           R"("params": {"lut": "look.cube"}},)"
           R"({"id": "out", "type": "gamma", "inputs": {"color": "g.color"}}], )"
           R"("outputs": {"final": "out.color"}})";
    const Result r3 = run_cli({"run", "--graph", file("grade.json"), "--test-frame", "--size",
                               "32x18", "--output", file("out.png")});
    EXPECT_EQ(r3.status, 0) << r3.out;
    EXPECT_TRUE(fs::exists(file("out.png")));
}

TEST_F(LutWorkflow, BadInputIsExit3AndBadArgumentsExit2) {
    Image grey(400, 100, 4, 0.5f);
    write_png(file("grey.png"), grey);
    Result r = run_cli({"lut", "extract", "--input", file("grey.png"), "--output", file("x.cube")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, file("grey.png") + ": no colour-cube strip in the top-left corner");
    EXPECT_FALSE(fs::exists(file("x.cube")));

    write_png(file("tiny.png"), Image(10, 10, 4, 0.5f));
    r = run_cli({"lut", "extract", "--input", file("tiny.png"), "--output", file("x.cube")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "is 10x10: too small to hold a colour-cube strip");

    r = run_cli({"lut", "embed", "--input", file("tiny.png"), "--output", file("y.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "is 10x10: a 16-entry colour cube strip needs at least 256x17 pixels");
    EXPECT_FALSE(fs::exists(file("y.png")));

    // A 32^3 strip cropped to 600 pixels: the marker survives, the strip does not.
    r = run_cli(
        {"lut", "embed", "--size", "1024x40", "--lut-size", "32", "--output", file("s32.png")});
    ASSERT_EQ(r.status, 0) << r.out;
    const Image full = read_png(file("s32.png"));
    Image cropped(600, 40, 4);
    for (uint32_t y = 0; y < 40; ++y)
        for (uint32_t x = 0; x < 600; ++x)
            for (int c = 0; c < 4; ++c)
                cropped.at(x, y)[c] = full.at(x, y)[c];
    write_png(file("cropped.png"), cropped);
    r = run_cli({"lut", "extract", "--input", file("cropped.png"), "--output", file("x.cube")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "its marker announces a 32-entry strip, which needs 1024x33 pixels");

    // A marker whose alternating tail is broken is no strip either.
    Image broken = full;
    for (int c = 0; c < 3; ++c)
        broken.at(500, 0)[c] = 1.0f - broken.at(500, 0)[c];
    write_png(file("broken.png"), broken);
    r = run_cli({"lut", "extract", "--input", file("broken.png"), "--output", file("x.cube")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "marker pixel 500 of row 0 is wrong");

    r = run_cli({"lut", "extract", "--input", file("absent.png"), "--output", file("x.cube")});
    EXPECT_EQ(r.status, 3) << r.out;

    r = run_cli({"lut", "embed", "--size", "300x40", "--lut-size", "5", "--output", file("z.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "--lut-size 5: expected an integer 8..64");
    r = run_cli({"lut", "embed", "--size", "300x40"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "--output is required");
    r = run_cli({"lut", "embed", "--size", "300x40", "--input", file("grey.png"), "--output",
                 file("z.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    r = run_cli({"lut", "extract", "--input", file("s32.png"), "--output", file("x.txt")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "expected a .cube file");
    r = run_cli({"lut", "shrink"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "unknown subcommand 'shrink'");
}

} // namespace
} // namespace ag
