// FXAA against the ground truth of anti-aliasing: the same analytic scene supersampled 16x
// (4x4 stratified samples per pixel, averaged in linear light, fp64 on the CPU). The
// aliased input is that scene sampled once at each pixel centre. FXAA must bring the image
// closer to the supersampled one; its RMSE with and without is printed per edge angle.
#include "support/camera_reference.h"
#include "support/reference.h"
#include "support/vulkan_test.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

namespace ag {
namespace {

using camref::Rgb;
using camtest::one_pass;

class Fxaa : public test::VulkanTest {};

// Display-referred linear colours (what a tonemapped frame holds): a light and a dark grey
// with a slight tint, luma contrast well above the default thresholds.
const Rgb kBright{0.80, 0.75, 0.70}, kDark{0.06, 0.08, 0.10};

TEST_F(Fxaa, ReducesTheErrorAgainstA16xSupersampledSlantedEdge) {
    const uint32_t w = 128, h = 128;
    for (const std::string sampling : {"texel", "bilinear"}) {
        double sum_ratio = 0;
        int n = 0;
        for (double angle :
             {2.0, 5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 75.0, 85.0, 100.0, 135.0, 160.0}) {
            SCOPED_TRACE("angle " + std::to_string(angle));
            // Through a point off the pixel grid, so no edge runs exactly along pixel centres.
            const camref::Scene2D scene = camref::slanted_edge(64.3, 63.7, angle, kBright, kDark);
            const Image aliased = camref::render(scene, w, h, 1);
            const Image truth = camref::render(scene, w, h, 4);
            const camtest::Run r =
                camtest::run(*ctx, *shaders,
                             one_pass("fxaa", R"({"sampling": ")" + sampling + R"("})"), aliased);
            const double before = camref::rmse(r.stored, truth), after = camref::rmse(r.out, truth);
            // Measured on lavapipe: ratio 0.28-0.42 for edges within 25 deg of an axis, 0.54-0.60
            // at 30-60 deg, 0.76 at exactly 45 deg (135), where the staircase has one-pixel steps
            // and FXAA's edge walk ends at once. Asserted per angle: 0.85 (no angle may be left
            // nearly untreated), and on average 0.55 (measured 0.448).
            EXPECT_LT(after, 0.85 * before);
            sum_ratio += after / before;
            ++n;
            std::printf("[ fxaa     ] %-8s edge %5.1f deg: RMSE aliased %.5f, FXAA %.5f (x%.3f)\n",
                        sampling.c_str(), angle, before, after, after / before);
        }
        EXPECT_LT(sum_ratio / n, 0.55);
        std::printf("[ fxaa     ] %-8s mean ratio %.3f over %d angles\n", sampling.c_str(),
                    sum_ratio / n, n);
    }
}

TEST_F(Fxaa, ReducesTheErrorOnASiemensStar) {
    // Every edge angle at once, and spokes that narrow to below a pixel at the centre (where
    // no post-process can recover the truth: the ratio there is what it is, reported).
    const uint32_t w = 160, h = 160;
    const camref::Scene2D scene = camref::siemens_star(80.2, 79.6, 12, kBright, kDark);
    const Image aliased = camref::render(scene, w, h, 1);
    const Image truth = camref::render(scene, w, h, 4);
    for (const std::string& params : {std::string("{}"), std::string(R"({"subpixel": 0})")}) {
        const camtest::Run r = camtest::run(*ctx, *shaders, one_pass("fxaa", params), aliased);
        const double before = camref::rmse(r.stored, truth), after = camref::rmse(r.out, truth);
        EXPECT_LT(after, 0.8 * before) << params;
        std::printf("[ fxaa     ] Siemens star %s: RMSE aliased %.5f, FXAA %.5f (x%.3f)\n",
                    params.c_str(), before, after, after / before);
    }
}

TEST_F(Fxaa, EncodedInputAlsoReducesTheError) {
    // After a gamma node: luma straight from the encoded values and colours blended in the
    // encoded space; the truth is the supersampled linear average, then encoded.
    const uint32_t w = 128, h = 128;
    const camref::Scene2D scene = camref::slanted_edge(64.3, 63.7, 12.0, kBright, kDark);
    auto encode = [](Image img) {
        for (size_t i = 0; i < img.pixel_count(); ++i)
            for (int c = 0; c < 3; ++c)
                img.data[i * 4 + c] = float(ref::srgb_encode(img.data[i * 4 + c]));
        return img;
    };
    const Image aliased = encode(camref::render(scene, w, h, 1));
    const Image truth = encode(camref::render(scene, w, h, 4));
    const camtest::Run r =
        camtest::run(*ctx, *shaders, one_pass("fxaa", R"({"input": "encoded"})"), aliased);
    const double before = camref::rmse(r.stored, truth), after = camref::rmse(r.out, truth);
    EXPECT_LT(after, 0.7 * before);
    std::printf("[ fxaa     ] encoded input, 12 deg: RMSE (encoded) aliased %.5f, FXAA %.5f "
                "(x%.3f)\n",
                before, after, after / before);
}

TEST_F(Fxaa, TexelAndBilinearPathsAgree) {
    // Two implementations of the same reads: the texel path (one pass, luma from its colour
    // loads, the final mix from the cross it loaded) and the bilinear path (a separate R16F
    // luma pass, sampler-filtered taps). They differ only by the luma image's half-float
    // rounding and the sampler's 8-bit weights, which can flip a threshold or search decision
    // at a few pixels; anywhere else they must match closely.
    const uint32_t w = 160, h = 160;
    const camref::Scene2D scene = camref::siemens_star(80.2, 79.6, 12, kBright, kDark);
    const Image aliased = camref::render(scene, w, h, 1);
    const camtest::Run t =
        camtest::run(*ctx, *shaders, one_pass("fxaa", R"({"sampling": "texel"})"), aliased);
    const camtest::Run b =
        camtest::run(*ctx, *shaders, one_pass("fxaa", R"({"sampling": "bilinear"})"), aliased);
    size_t changed = 0, differ = 0;
    for (size_t i = 0; i < t.out.pixel_count(); ++i) {
        double d = 0;
        bool moved = false;
        for (int c = 0; c < 3; ++c) {
            d = std::max(d, double(std::abs(t.out.data[i * 4 + c] - b.out.data[i * 4 + c])));
            moved = moved || t.out.data[i * 4 + c] != t.stored.data[i * 4 + c];
        }
        changed += moved;
        // 0.01: above the sampler's weight precision (1/256 of a 0.74 step is 0.003).
        differ += d > 0.01;
    }
    std::printf("[ fxaa     ] texel vs bilinear: %zu of %zu pixels differ by > 0.01 (%zu changed "
                "by FXAA)\n",
                differ, t.out.pixel_count(), changed);
    EXPECT_GT(changed, t.out.pixel_count() / 20); // FXAA did work here
    EXPECT_LT(differ, changed / 50);
}

TEST_F(Fxaa, LumaTileChangesNoPixel) {
    // luma_tile (the 3x3 from a shared-memory tile the group loads once) reads the same
    // values as nine image loads: every output value equals the untiled pass's, on every
    // edge angle and at a size that leaves partial groups at the right and bottom (the
    // apron's clamp to the image's edge), for both sampling paths.
    const uint32_t w = 157, h = 133;
    const camref::Scene2D scene = camref::siemens_star(78.4, 66.1, 12, kBright, kDark);
    const Image aliased = camref::render(scene, w, h, 1);
    for (const char* sampling : {"texel", "bilinear"}) {
        const std::string s = std::string(R"({"sampling": ")") + sampling + "\"";
        const camtest::Run tile =
            camtest::run(*ctx, *shaders, one_pass("fxaa", s + R"(, "luma_tile": true})"), aliased);
        const camtest::Run none =
            camtest::run(*ctx, *shaders, one_pass("fxaa", s + R"(, "luma_tile": false})"), aliased);
        size_t changed = 0;
        for (size_t i = 0; i < tile.out.data.size(); ++i) {
            ASSERT_EQ(tile.out.data[i], none.out.data[i]) << sampling << " value " << i;
            changed += none.out.data[i] != none.stored.data[i];
        }
        EXPECT_GT(changed, tile.out.pixel_count() / 20) << sampling; // FXAA did work here
    }
}

TEST_F(Fxaa, LeavesFlatAndBlackImagesAloneWithoutNaN) {
    // edge_threshold_min 0 sends even an all-black neighbourhood past the early exit's
    // absolute test; the relative one (0 < 0 * threshold is false) and the range > 0 guard
    // must keep 0/0 out.
    for (const std::string& params :
         {std::string("{}"), std::string(R"({"edge_threshold_min": 0, "edge_threshold": 0.01})")})
        for (const Rgb& v : {Rgb{0, 0, 0}, Rgb{0.4, 0.3, 0.2}}) {
            Image in(37, 23, 4, 1.0f);
            for (size_t i = 0; i < in.pixel_count(); ++i)
                for (int c = 0; c < 3; ++c)
                    in.data[i * 4 + c] = float(v[c]);
            const camtest::Run r = camtest::run(*ctx, *shaders, one_pass("fxaa", params), in);
            for (size_t i = 0; i < in.pixel_count() * 4; ++i) {
                ASSERT_TRUE(std::isfinite(r.out.data[i])) << params << " value " << i;
                ASSERT_EQ(r.out.data[i], r.stored.data[i]) << params << " value " << i;
            }
        }
    // A lone bright pixel on black: the edge search runs with an all-black side.
    Image dot(31, 31, 4, 1.0f);
    for (size_t i = 0; i < dot.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c)
            dot.data[i * 4 + c] = 0.0f;
    dot.at(15, 15)[0] = dot.at(15, 15)[1] = dot.at(15, 15)[2] = 1.0f;
    const camtest::Run r =
        camtest::run(*ctx, *shaders,
                     one_pass("fxaa", R"({"edge_threshold_min": 0, "edge_threshold": 0.01})"), dot);
    for (float v : r.out.data)
        ASSERT_TRUE(std::isfinite(v));
}

} // namespace
} // namespace ag
