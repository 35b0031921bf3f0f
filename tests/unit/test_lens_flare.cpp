// lens_flare: ghosts of a point light peak where the geometry says (fp64 positions on the
// line through the centre), their brightness follows the light's, and a light exactly at
// the centre (where the ghost and halo directions vanish) gives a finite ring.
#include "support/hdr_reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <gtest/gtest.h>

namespace ag {
namespace {

std::string flare_graph(const std::string& params) {
    return R"({"version": "1.0", "passes": [{"id": "lf", "type": "lens_flare",
        "inputs": {"color": "scene.color"}, "params": )" +
           params + R"(}], "outputs": {"final": "lf.color", "flare": "lf.flare"}})";
}

// A black frame with a 4x4 block of `value` at full-res pixel (4i, 4j): exactly low-res
// texel (i, j) at 1/4 resolution.
Image point_light(uint32_t w, uint32_t h, uint32_t i, uint32_t j, float value) {
    Image img(w, h, 4, 0.0f);
    for (uint32_t y = 4 * j; y < 4 * j + 4; ++y)
        for (uint32_t x = 4 * i; x < 4 * i + 4; ++x)
            for (int c = 0; c < 3; ++c)
                img.at(x, y)[c] = value;
    for (size_t p = 0; p < img.pixel_count(); ++p)
        img.data[p * 4 + 3] = 1.0f;
    return img;
}

bool local_max(const Image& f, int x, int y) {
    const float v = f.at(uint32_t(x), uint32_t(y))[1];
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int u = x + dx, w = y + dy;
            if (u < 0 || w < 0 || u >= int(f.width) || w >= int(f.height)) continue;
            if (f.at(uint32_t(u), uint32_t(w))[1] > v) return false;
        }
    return v > 0;
}

class LensFlare : public test::VulkanTest {};

TEST_F(LensFlare, GhostsOfAPointLightPeakAtTheAnalyticPositions) {
    const uint32_t W = 256, H = 160, lw = 64, lh = 40; // 1/4 resolution: 64x40
    const uint32_t li = 12, lj = 10;
    const Image in = point_light(W, H, li, lj, 1000.0f);
    const std::string params = R"({"ghosts": 6, "ghost_spacing": 0.35, "halo_intensity": 0,
        "chromatic_offset_px": 0, "intensity": 1})";
    const test::GraphRun run = test::run_graph(*ctx, *shaders, flare_graph(params), in);
    const Image flare = run.output("flare");
    ASSERT_EQ(flare.width, lw);
    ASSERT_EQ(flare.height, lh);

    // fp64: the light's uv (the centre of its low-res texel) and ghost k at c + (c - L) s_k;
    // s = 1, 0.65, 0.3, (-0.05 left out), -0.4, -0.75.
    const double lu = (li + 0.5) / lw, lv = (lj + 0.5) / lh;
    const std::vector<double> scales = ref::ghost_scales(6, 0.35);
    ASSERT_EQ(scales.size(), 5u);
    float global_max = 0;
    for (float v : flare.data)
        global_max = std::max(global_max, v);
    double worst = 0;
    for (double s : scales) {
        const auto [gu, gv] = ref::ghost_position(lu, lv, s);
        const double ex = gu * lw - 0.5, ey = gv * lh - 0.5; // texel coordinates
        // The brightest texel within 2 texels of the analytic position must be a local
        // maximum of the flare (a real peak, not the slope of something else).
        int bx = -1, by = -1;
        float best = -1;
        for (int y = int(std::lround(ey)) - 2; y <= int(std::lround(ey)) + 2; ++y)
            for (int x = int(std::lround(ex)) - 2; x <= int(std::lround(ex)) + 2; ++x) {
                if (x < 0 || y < 0 || x >= int(lw) || y >= int(lh)) continue;
                if (flare.at(uint32_t(x), uint32_t(y))[1] > best) {
                    best = flare.at(uint32_t(x), uint32_t(y))[1];
                    bx = x;
                    by = y;
                }
            }
        ASSERT_GE(bx, 0);
        EXPECT_TRUE(local_max(flare, bx, by)) << "s=" << s << " at " << bx << "," << by;
        EXPECT_GT(best, 1e-3f * global_max) << "s=" << s;
        // Sub-texel peak: the centroid of the 3x3 around it.
        double sx = 0, sy = 0, sw = 0;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int x = bx + dx, y = by + dy;
                if (x < 0 || y < 0 || x >= int(lw) || y >= int(lh)) continue;
                const double v = flare.at(uint32_t(x), uint32_t(y))[1];
                sx += v * x;
                sy += v * y;
                sw += v;
            }
        const double err = std::hypot(sx / sw - ex, sy / sw - ey);
        worst = std::max(worst, err);
        EXPECT_LE(std::abs(bx - ex), 2.0) << "s=" << s;
        EXPECT_LE(std::abs(by - ey), 2.0) << "s=" << s;
        std::printf("[ flare    ] ghost s=%+.2f: analytic (%.2f, %.2f), peak (%d, %d), centroid "
                    "(%.2f, %.2f) texels; full res (%.1f, %.1f) vs (%.1f, %.1f) px\n",
                    s, ex, ey, bx, by, sx / sw, sy / sw, (ex + 0.5) * 4, (ey + 0.5) * 4,
                    (sx / sw + 0.5) * 4, (sy / sw + 0.5) * 4);
    }
    std::printf("[ flare    ] worst centroid distance %.3f low-res texels (%.2f px)\n", worst,
                worst * 4);

    // Nothing else: every local maximum above 1 % of the brightest lies at a ghost.
    for (int y = 0; y < int(lh); ++y)
        for (int x = 0; x < int(lw); ++x) {
            if (!local_max(flare, x, y) ||
                flare.at(uint32_t(x), uint32_t(y))[1] < 0.01f * global_max)
                continue;
            bool near = false;
            for (double s : scales) {
                const auto [gu, gv] = ref::ghost_position(lu, lv, s);
                near |= std::abs(x - (gu * lw - 0.5)) <= 2 && std::abs(y - (gv * lh - 0.5)) <= 2;
            }
            EXPECT_TRUE(near) << "stray peak at " << x << "," << y;
        }

    // The composite adds the flare: the mirror ghost (s = 1) shows in the full frame.
    const Image out = run.output();
    const auto [mu, mv] = ref::ghost_position(lu, lv, 1.0);
    EXPECT_GT(out.at(uint32_t(mu * W), uint32_t(mv * H))[1], 0.0f);
    EXPECT_EQ(out.at(3, 150)[1], 0.0f); // far from every ghost: still black
}

TEST_F(LensFlare, GhostBrightnessFollowsTheLightAboveTheThreshold) {
    // Translucency relative to the source: the flare is linear in (luminance - threshold).
    const std::string params = R"({"ghosts": 3, "halo_intensity": 0, "chromatic_offset_px": 0,
        "threshold": 2, "intensity": 1})";
    const Image a =
        test::run_graph(*ctx, *shaders, flare_graph(params), point_light(128, 128, 8, 10, 102.0f))
            .output("flare");
    const Image b =
        test::run_graph(*ctx, *shaders, flare_graph(params), point_light(128, 128, 8, 10, 202.0f))
            .output("flare");
    const Image none =
        test::run_graph(*ctx, *shaders, flare_graph(params), point_light(128, 128, 8, 10, 1.9f))
            .output("flare");
    double max_ratio_err = 0;
    for (size_t i = 0; i < a.data.size(); i += 4) {
        EXPECT_EQ(none.data[i + 1], 0.0f); // under the threshold: no flare
        if (a.data[i + 1] < 1e-2f) continue;
        // (202 - 2) / (102 - 2) = 2, to fp16 rounding of both (2 ulps = 2^-9 relative).
        const double ratio = b.data[i + 1] / a.data[i + 1];
        max_ratio_err = std::max(max_ratio_err, std::abs(ratio - 2.0));
        EXPECT_NEAR(ratio, 2.0, 2.0 * std::exp2(-9)) << i / 4;
    }
    std::printf("[ flare    ] brightness ratio 2: max error %.3g\n", max_ratio_err);
}

TEST_F(LensFlare, LightExactlyAtTheCentreGivesAFiniteRing) {
    // 260x260 → 65x65 at 1/4 res: low-res texel 32 has its centre exactly at uv 0.5, and the
    // light sits there, so every ghost and the halo have direction 0 at that texel.
    const Image in = point_light(260, 260, 32, 32, 1000.0f);
    const double h = 0.35, width = 0.1; // the default radius; a width that fits the frame
    const test::GraphRun run =
        test::run_graph(*ctx, *shaders, flare_graph(R"({"intensity": 1, "halo_width": 0.1})"), in);
    const Image flare = run.output("flare"), out = run.output();
    for (float v : flare.data)
        ASSERT_TRUE(std::isfinite(v));
    for (float v : out.data)
        ASSERT_TRUE(std::isfinite(v));
    // All ghosts land on the centre texel.
    EXPECT_GT(flare.at(32, 32)[1], 1.0f);
    // The halo is a whole ring of radius h (in image heights: 0.35 * 65 texels): lit in
    // every direction, and dark a few texels inside and outside it.
    const double r = h * 65;
    for (int k = 0; k < 16; ++k) {
        const double a = k * M_PI / 8;
        auto at = [&](double rad) {
            const long x = std::lround(32 + rad * std::cos(a)),
                       y = std::lround(32 + rad * std::sin(a));
            EXPECT_TRUE(x >= 0 && y >= 0 && x < 65 && y < 65);
            return flare.at(uint32_t(std::clamp(x, 0L, 64L)), uint32_t(std::clamp(y, 0L, 64L)))[1];
        };
        float ring = 0;
        for (double dr = -1; dr <= 1; dr += 0.5)
            ring = std::max(ring, at(r + dr));
        EXPECT_GT(ring, 0.1f) << "direction " << k;
        EXPECT_LT(at(r + 4), 0.02f * ring) << "direction " << k;
        EXPECT_LT(at(r - 4), 0.02f * ring) << "direction " << k;
        EXPECT_EQ(at(r + width * 65 + 2), 0.0f) << "direction " << k;
    }

    // A halo wider than its radius covers the centre itself, where the ring's direction is
    // 0/0: the texel must still read the light (1 - 0.05 / 0.1 = 0.5, squared: 0.25 of it),
    // not drop it or turn NaN.
    const std::string wide = R"("intensity": 0.01, "halo_radius": 0.05, "halo_width": 0.1)";
    const float with = test::run_graph(*ctx, *shaders, flare_graph("{" + wide + "}"), in)
                           .output("flare")
                           .at(32, 32)[1];
    const float without =
        test::run_graph(*ctx, *shaders, flare_graph("{" + wide + R"(, "halo_intensity": 0})"), in)
            .output("flare")
            .at(32, 32)[1];
    ASSERT_TRUE(std::isfinite(with));
    // 0.5 (halo_intensity) * 0.25 * 998 (1000 above the threshold of 2) * 0.01; the two
    // fp16 sums (~50) are each within one ulp (2^-5).
    EXPECT_NEAR(with - without, 0.5 * 0.25 * 998 * 0.01, 2 * std::exp2(-5));
}

TEST_F(LensFlare, TinyAndOddSizesGiveFiniteOutput) {
    // 1/4 resolution of 1x1, 3x7, 4096x1 is 1x1, 1x2, 1024x1: the mip chain shrinks to what
    // the size allows and the bright light still makes finite (and some) flare.
    for (auto [w, h] :
         {std::pair{1u, 1u}, std::pair{3u, 7u}, std::pair{4096u, 1u}, std::pair{9u, 5u}}) {
        Image in(w, h, 4, 500.0f);
        const Image out =
            test::run_graph(*ctx, *shaders, flare_graph(R"({"intensity": 1})"), in).output();
        ASSERT_EQ(out.width, w);
        for (float v : out.data)
            ASSERT_TRUE(std::isfinite(v)) << w << "x" << h;
        EXPECT_GT(out.at(0, 0)[1], 500.0f) << w << "x" << h;
    }
}

} // namespace
} // namespace ag
