// light_shafts: the gather's closed form where every tap sees the sky (the sun's phase
// times its illuminance and the weight), nothing where no tap does, the fade as the sun
// leaves the frame and its absence behind the camera, NaN/Inf colour and tiny/odd sizes at
// every resolution, fusion with what follows, and the colonnade against the ray-marched
// truth with shadow rays (tests/support/fog_truth.h), where the shafts are the image.
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_math.h"
#include "support/fog_reference.h"
#include "support/fog_truth.h"
#include "support/graph_run.h"
#include "support/screen_space.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <limits>
#include <string>

using namespace ag;

namespace {

std::string shafts_json(const std::string& params, const std::string& before = "",
                        const std::string& after = "") {
    std::string s = R"({"version": "1.0", "passes": [)";
    std::string in = "scene.color";
    if (!before.empty()) {
        s += R"({"id": "fog", "type": "fog", "inputs": {"color": "scene.color", "depth": )"
             R"("scene.depth"}, "params": {)" +
             before + "}}, ";
        in = "fog.color";
    }
    s += R"({"id": "ls", "type": "light_shafts", "inputs": {"color": ")" + in +
         R"(", "depth": "scene.depth"}, "params": {)" + params + "}}";
    if (!after.empty())
        s += R"(, {"id": "after", "type": ")" + after + R"(", "inputs": {"color": "ls.color"}})";
    return s + R"(], "outputs": {"final": ")" + (after.empty() ? "ls" : "after") + R"(.color"}})";
}

// A level camera 1.6 m up looking down -Z; colour 0.25 grey (exact in fp16); depth `d`.
test::PrimaryInput level_frame(uint32_t w, uint32_t h, float d) {
    scene::Camera cam;
    cam.yfov = 1.0f;
    cam.world_from_camera = scene::look_at({0.0f, 1.6f, 0.0f}, {0.0f, 1.6f, -10.0f});
    return fogtruth::frame_input(Image(w, h, 4, 0.25f), Image(w, h, 1, d), cam);
}

double added_light(const Image& out, const Image& in) {
    double s = 0;
    for (size_t i = 0; i < out.data.size(); ++i)
        if (i % 4 != 3) s += double(out.data[i]) - double(in.data[i]);
    return s;
}

class LightShafts : public test::VulkanTest {
  protected:
    Image run(const std::string& json, const test::PrimaryInput& in, bool fusion = true) {
        Pipeline p(*ctx, *shaders, config::parse(json, "t"), in.info, {.fusion = fusion});
        p.run(in.frame);
        return p.output("final");
    }
};

} // namespace

// All sky, the sun inside the frame (elevation 10 deg ahead): every tap sees the sky, so
// the share is 1 and each pixel gains E weight HG(g, v . s) exactly (at full resolution;
// fp32 then the fp16 store: 1e-4 relative plus one half ulp).
TEST_F(LightShafts, AllSkyIsThePhaseTimesTheSun) {
    const test::PrimaryInput in = level_frame(33, 17, 1e10f);
    const Image got = run(shafts_json(R"("resolution": "full", "sun_azimuth_deg": 0, )"
                                      R"("sun_elevation_deg": 10, "weight": 0.5, "g": 0.7)"),
                          in);
    const fogref::View v(*in.info.camera, 33, 17);
    const fogref::V3 s = fogref::sun_direction(0.0, 10.0);
    const double e[3] = {3.0 * 0.5, 3.0 * 0.5 * 0.96, 3.0 * 0.5 * 0.9};
    for (uint32_t y = 0; y < 17; ++y)
        for (uint32_t x = 0; x < 33; ++x) {
            const double p =
                fogref::henyey_greenstein(0.7, fogref::dot(v.world_dir(v.camera_ray(x, y)), s));
            for (int c = 0; c < 3; ++c) {
                const double want = 0.25 + e[c] * p;
                EXPECT_NEAR(got.at(x, y)[c], want, 1e-4 * want + test::half_ulp(want))
                    << x << "," << y << " channel " << c;
            }
        }
}

// No sky anywhere: nothing is added (every tap occluded), at every resolution.
TEST_F(LightShafts, NoSkyAddsNothing) {
    const test::PrimaryInput in = level_frame(31, 19, 7.0f);
    for (const char* r : {"full", "half", "quarter"}) {
        const Image got = run(
            shafts_json(
                std::string(R"("sun_azimuth_deg": 0, "sun_elevation_deg": 5, "resolution": ")") +
                r + "\""),
            in);
        EXPECT_EQ(got.data, in.frame.color.data) << r;
    }
}

// The sun leaving the frame sideways (the frame's half-width is 47.5 deg here): full at 0
// and 40 deg, less at 55, still less at 62 (half a frame outside fades it to 0 at ~64),
// none at 75; behind the camera (azimuth 180) and straight overhead (90 deg off the axis)
// none either, so no projection through the camera plane ever shows.
TEST_F(LightShafts, FadesAsTheSunLeavesTheFrameAndVanishesBehind) {
    const test::PrimaryInput in = level_frame(32, 16, 1e10f);
    auto light = [&](double az, double el) {
        return added_light(
            run(shafts_json(R"("resolution": "full", "g": 0, "sun_azimuth_deg": )" +
                            std::to_string(az) + R"(, "sun_elevation_deg": )" + std::to_string(el)),
                in),
            in.frame.color);
    };
    const double a0 = light(0, 0), a40 = light(40, 0), a55 = light(55, 0), a62 = light(62, 0);
    EXPECT_GT(a0, 0.0);
    EXPECT_NEAR(a40, a0, 1e-3 * a0); // g = 0: the phase is 1/(4 pi) everywhere
    EXPECT_LT(a55, 0.9 * a0);
    EXPECT_GT(a55, 0.0);
    EXPECT_LT(a62, 0.5 * a55);
    EXPECT_EQ(light(75, 0), 0.0);
    EXPECT_EQ(light(180, 10), 0.0);
    EXPECT_EQ(light(0, 90), 0.0);
}

// NaN, Inf and 65504 in the colour, NaN/Inf/0/negative depths (the sky), 1x1 and odd sizes
// at every resolution: every output finite, never below the sanitised input.
TEST_F(LightShafts, HostileValuesAndTinySizes) {
    const float inf = std::numeric_limits<float>::infinity();
    for (auto [w, h] : {std::pair{1u, 1u}, {1u, 5u}, {7u, 3u}, {37u, 23u}})
        for (const char* r : {"full", "half", "quarter"}) {
            test::PrimaryInput in = level_frame(w, h, 1e10f);
            const float depths[5] = {std::numeric_limits<float>::quiet_NaN(), inf, 0.0f, -3.0f,
                                     4.0f};
            for (uint32_t i = 0; i < w * h; ++i) {
                in.frame.depth->data[i] = depths[i % 5];
                in.frame.color.data[4 * i + i % 3] = i % 4 == 0
                                                         ? std::numeric_limits<float>::quiet_NaN()
                                                     : i % 4 == 1 ? inf
                                                                  : 65504.0f;
            }
            const Image got =
                run(shafts_json(
                        std::string(
                            R"("sun_azimuth_deg": 0, "sun_elevation_deg": 5, "resolution": ")") +
                        r + "\""),
                    in);
            for (size_t i = 0; i < got.data.size(); ++i) {
                ASSERT_TRUE(std::isfinite(got.data[i])) << w << "x" << h << " " << r << " " << i;
                const float c = in.frame.color.data[i];
                if (i % 4 != 3) {
                    EXPECT_GE(got.data[i], std::isnan(c) ? 0.0f : std::min(c, 65504.0f));
                }
            }
        }
}

// The composite fuses with the pointwise node after it and computes what the two passes do.
TEST_F(LightShafts, CompositeFusesWithWhatFollows) {
    test::PrimaryInput in = level_frame(32, 24, 1e10f);
    for (uint32_t y = 12; y < 24; ++y)
        for (uint32_t x = 0; x < 32; ++x)
            in.frame.depth->at(x, y)[0] = 3.0f + 0.1f * float(x);
    const std::string json =
        shafts_json(R"("sun_azimuth_deg": 0, "sun_elevation_deg": 5)", "", "vignette");
    Pipeline fused(*ctx, *shaders, config::parse(json, "t"), in.info, {.fusion = true});
    ASSERT_EQ(fused.plan().fused.size(), 1u);
    fused.run(in.frame);
    const Image a = fused.output("final");
    const Image b = run(json, in, /*fusion=*/false);
    for (size_t i = 0; i < a.data.size(); ++i)
        EXPECT_LE(std::abs(a.data[i] - b.data[i]), 2.0 * test::half_ulp(b.data[i])) << i;
}

// The colonnade (tests/support/fog_truth.h): a homogeneous haze, the low sun behind the
// pillars. The truth marches it with shadow rays; the node graph is fog's ambient part
// (sun_intensity 0) plus the shafts, against fog with its unshadowed sun term and fog
// without any sun. Measured rms (64x40, defaults: quarter resolution): shafts 0.204 (0.193
// at half), unshadowed 0.320, no sun 0.342; the largest error is in the gaps, where the sky behind
// the pillars is lit over its whole 1000 m and the gather (which skips the pixel itself, as
// Mitchell's does) sees only part of it. Claimed: the shafts beat both by a margin (under 0.75 of
// either), and a guard (0.23) catches a change.
TEST_F(LightShafts, ColonnadeAgainstTheRayMarchedTruth) {
    const test::Builder b = fogtruth::colonnade();
    const rt::Tracer tracer(b.s);
    rt::RenderOptions o;
    o.width = 64;
    o.height = 40;
    fogref::Medium m;
    m.density_per_m = 0.04;
    m.falloff_per_m = 0.0;
    m.ambient = {0.0, 0.0, 0.0};
    m.sun_dir = fogref::sun_direction(0.0, fogtruth::kColonnadeSunElevationDeg);
    const fogtruth::Images t = fogtruth::render(tracer, b.s.camera, o, m, {256, true});
    const test::PrimaryInput in = fogtruth::frame_input(t.primary, t.depth, b.s.camera);
    const std::string fog = R"("density_profile": "homogeneous", "density_per_m": 0.04, )"
                            R"("color_r": 0, "color_g": 0, "color_b": 0, "sun_azimuth_deg": 0, )"
                            R"("sun_elevation_deg": 8)";
    const std::string sun = R"("sun_azimuth_deg": 0, "sun_elevation_deg": 8)";
    const Image shafts = run(shafts_json(sun, fog + R"(, "sun_intensity": 0)"), in);
    const Image unshadowed = run(shafts_json(sun + R"(, "weight": 0)", fog), in);
    const Image no_sun =
        run(shafts_json(sun + R"(, "weight": 0)", fog + R"(, "sun_intensity": 0)"), in);
    auto rms = [&](const Image& a) {
        double s = 0;
        for (size_t i = 0; i < a.data.size(); ++i)
            if (i % 4 != 3) s += std::pow(double(a.data[i]) - double(t.color.data[i]), 2);
        return std::sqrt(s / (3.0 * a.pixel_count()));
    };
    std::printf("colonnade rms vs truth: shafts %.4f, unshadowed fog sun %.4f, no sun %.4f\n",
                rms(shafts), rms(unshadowed), rms(no_sun));
    EXPECT_LT(rms(shafts), 0.75 * rms(no_sun));
    EXPECT_LT(rms(shafts), 0.75 * rms(unshadowed));
    EXPECT_LT(rms(shafts), 0.23);
}

// The depth-guided upsample: a near post (depth 2 m, 5 px wide, at odd columns so half
// resolution straddles its edges) against the sky, the sun just beside it. At half
// resolution the guided upsample must stay nearer the full-resolution shafts than a plain
// bilinear one (depth_sigma 10: every tap's weight ~1), measured on the pixels within 2 px
// of the post's edges. Measured rms 0.199 guided, 0.218 plain: most of the difference from
// full resolution is the half-resolution mask's (the shadow of the post itself is sharper
// than a gather texel), which no upsample recovers; the bound 0.95 keeps the gain honest.
TEST_F(LightShafts, TheUpsampleFollowsDepthEdges) {
    test::PrimaryInput in = level_frame(48, 32, 1e10f);
    for (uint32_t y = 0; y < 32; ++y)
        for (uint32_t x = 21; x < 26; ++x)
            in.frame.depth->at(x, y)[0] = 2.0f;
    const std::string sun = R"("sun_azimuth_deg": 8, "sun_elevation_deg": 4, "g": 0.8)";
    const Image full = run(shafts_json(sun + R"(, "resolution": "full")"), in);
    auto edge_rms = [&](const Image& a) {
        double s = 0;
        int n = 0;
        for (uint32_t y = 0; y < 32; ++y)
            for (uint32_t x : {19u, 20u, 21u, 22u, 24u, 25u, 26u, 27u}) {
                for (int c = 0; c < 3; ++c)
                    s += std::pow(double(a.at(x, y)[c]) - double(full.at(x, y)[c]), 2);
                n += 3;
            }
        return std::sqrt(s / n);
    };
    const double guided = edge_rms(run(shafts_json(sun + R"(, "resolution": "half")"), in));
    const double plain =
        edge_rms(run(shafts_json(sun + R"(, "resolution": "half", "depth_sigma": 10)"), in));
    std::printf("upsample at the post's edges, rms vs full resolution: guided %.4f, plain %.4f\n",
                guided, plain);
    EXPECT_LT(guided, 0.95 * plain);
}
