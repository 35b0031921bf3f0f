// fog against its fp64 closed form (tests/support/fog_reference.h) on every pixel, the
// numerical hard cases (density 0 and huge, falloff 0, horizontal rays, the camera in and
// above the layer, the sun at the horizon and behind, NaN/Inf/65504 colour, sky depths,
// 1x1 and odd sizes), its fusion with what follows, and the ray-marched truth with shadow
// rays (tests/support/fog_truth.h) on the demo scene.
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/graph/verifier.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/demo_scene.h"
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

std::string graph_json(const std::string& params, const std::string& after = "") {
    std::string s = R"({"version": "1.0", "passes": [{"id": "fog", "type": "fog", )"
                    R"("inputs": {"color": "scene.color", "depth": "scene.depth"}, "params": {)" +
                    params + "}}";
    if (!after.empty())
        s += R"(, {"id": "after", "type": ")" + after + R"(", "inputs": {"color": "fog.color"}})";
    return s + R"(], "outputs": {"final": ")" + (after.empty() ? "fog" : "after") + R"(.color"}})";
}

// A synthetic frame: depths from 0.5 m to ~400 m in a ramp, a column of each sky encoding
// (1e10, Inf, NaN, 0, -1), colours exactly representable in fp16 (so the sanitiser's copy is
// the input) with NaN, Inf and 65504 in the first row.
test::PrimaryInput frame(uint32_t w, uint32_t h, const scene::Vec3& eye, const scene::Vec3& at) {
    scene::Camera cam;
    cam.yfov = 1.0f;
    cam.world_from_camera = scene::look_at(eye, at);
    test::PrimaryInput in = fogtruth::frame_input(Image(w, h, 4, 1.0f), Image(w, h, 1), cam);
    const float inf = std::numeric_limits<float>::infinity();
    const float sky[5] = {1e10f, inf, std::numeric_limits<float>::quiet_NaN(), 0.0f, -1.0f};
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            float* c = in.frame.color.at(x, y);
            c[0] = float((x * 7 + y * 3) % 16) / 8.0f;
            c[1] = float((x + y * 5) % 16) / 16.0f;
            c[2] = float((x * 3 + y) % 8) * 4.0f;
            float& d = in.frame.depth->at(x, y)[0];
            d = std::exp2(-1.0f + 9.6f * float(x + y * w) / float(w * h));
            if (x % 9 == 4) d = sky[(y / 2) % 5];
        }
    if (h > 1 && w > 3) {
        in.frame.color.at(0, 0)[0] = std::numeric_limits<float>::quiet_NaN();
        in.frame.color.at(1, 0)[1] = inf;
        in.frame.color.at(2, 0)[2] = 65504.0f;
        in.frame.color.at(3, 0)[0] = -inf;
    }
    return in;
}

// The reference's medium for the node's parameters (the defaults unless overridden).
fogref::Medium medium_of(const nlohmann::json& p) {
    auto num = [&](const char* k, double def) { return p.contains(k) ? p[k].get<double>() : def; };
    fogref::Medium m;
    m.density_per_m = num("density_per_m", 0.02);
    m.falloff_per_m = p.value("density_profile", "height") == "homogeneous"
                          ? 0.0
                          : num("height_falloff_per_m", 0.2);
    m.fog_height_m = num("fog_height_m", 0.0);
    m.start_m = num("start_distance_m", 0.0);
    m.sky_m = num("sky_distance_m", 1000.0);
    m.max_opacity = num("max_opacity", 1.0);
    m.ambient = {num("color_r", 0.30), num("color_g", 0.34), num("color_b", 0.40)};
    const double e = num("sun_intensity", 3.0);
    m.sun = {e * num("sun_color_r", 1.0), e * num("sun_color_g", 0.96),
             e * num("sun_color_b", 0.9)};
    m.sun_dir =
        fogref::sun_direction(num("sun_azimuth_deg", 132.0), num("sun_elevation_deg", 53.0));
    m.g = num("g", 0.6);
    return m;
}

// The sanitiser's view of the input: NaN -> 0, clamped to [0, 65504].
Image sanitized(const Image& c) {
    Image o = c;
    for (float& v : o.data)
        v = std::isnan(v) ? 0.0f : std::clamp(v, 0.0f, 65504.0f);
    return o;
}

class Fog : public test::VulkanTest {
  protected:
    Image run(const std::string& params, const test::PrimaryInput& in,
              const std::string& after = "", bool fusion = true) {
        Pipeline p(*ctx, *shaders, config::parse(graph_json(params, after), "t"), in.info,
                   {.fusion = fusion});
        p.run(in.frame);
        return p.output("final");
    }
    // Every pixel of the node against the fp64 closed form. The shader is fp32 (its closed
    // form rounds to ~1e-6 relative, exp and the phase's sqrt a few ulps) and stores RGBA16F
    // (one ulp of either rounding mode, test::half_ulp): 1e-4 relative plus one half ulp.
    // Returns the largest error in ulps of the reference.
    double expect_matches(const std::string& params, const test::PrimaryInput& in) {
        const Image got = run(params, in);
        const fogref::Medium m = medium_of(nlohmann::json::parse("{" + params + "}"));
        const Image want =
            fogref::apply_image(m, sanitized(in.frame.color), *in.frame.depth, *in.info.camera);
        double worst = 0;
        size_t bad = 0;
        for (uint32_t y = 0; y < got.height; ++y)
            for (uint32_t x = 0; x < got.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    const double g = got.at(x, y)[c], w = want.at(x, y)[c];
                    const double tol = 1e-4 * std::abs(w) + test::half_ulp(w);
                    EXPECT_TRUE(std::isfinite(g)) << params << " at " << x << "," << y;
                    worst = std::max(worst, std::abs(g - w) / test::half_ulp(w));
                    if (!(std::abs(g - w) <= tol) && bad++ < 5)
                        ADD_FAILURE() << params << ": pixel " << x << "," << y << " channel " << c
                                      << " got " << g << " want " << w;
                }
        return worst;
    }
};

} // namespace

// The closed form itself (CPU): the reference's optical depth against a 20000-interval
// Simpson rule of the density along the ray (error ~ (k L)^4 / n^4, far under 1e-9 here),
// for rays up, down, horizontal and nearly so, and the homogeneous limit.
TEST(FogReference, OpticalDepthIsTheIntegralOfTheDensity) {
    fogref::Medium m;
    m.density_per_m = 0.05;
    for (double k : {0.0, 1e-3, 0.2, 2.0})
        for (double dy : {0.0, 1e-9, 1e-4, 0.3, -0.3, -0.9})
            for (double t0 : {0.0, 3.0}) {
                m.falloff_per_m = k;
                m.start_m = t0;
                const double eye_y = 1.5, t1 = 20.0;
                const int n = 20000;
                const double h = (t1 - t0) / n;
                double sum = 0;
                for (int i = 0; i <= n; ++i) {
                    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
                    sum += w * fogref::density_at(m, eye_y + (t0 + i * h) * dy);
                }
                const double simpson = sum * h / 3.0;
                EXPECT_NEAR(fogref::optical_depth(m, eye_y, dy, t1), simpson, 1e-9 * simpson)
                    << "k " << k << " dy " << dy << " t0 " << t0;
            }
    // Density 0 is no fog, whatever the exponent.
    m.density_per_m = 0.0;
    EXPECT_EQ(fogref::optical_depth(m, -1e4, -1.0, 1e6), 0.0);
}

// The defaults, the homogeneous profile and each parameter away from its default, on an
// odd size with every sky encoding: every pixel against the closed form.
TEST_F(Fog, MatchesTheClosedFormOnEveryPixel) {
    const test::PrimaryInput in = frame(37, 23, {0.0f, 1.7f, 0.0f}, {4.0f, 0.2f, -10.0f});
    for (const char* p :
         {"", R"("density_profile": "homogeneous")", R"("density_per_m": 0.2, "g": -0.5)",
          R"("fog_height_m": 3, "height_falloff_per_m": 1.5, "start_distance_m": 6)",
          R"("max_opacity": 0.4, "sky_distance_m": 50, "color_r": 2, "sun_intensity": 30)",
          R"("sun_azimuth_deg": -70, "sun_elevation_deg": 10, "g": 0.95)"})
        expect_matches(p, in);
}

// Falloff 0 is the homogeneous profile (the height formula's limit, not a special case in
// the shader): identical pixels.
TEST_F(Fog, FalloffZeroIsTheHomogeneousLimit) {
    const test::PrimaryInput in = frame(32, 16, {0.0f, 1.7f, 0.0f}, {4.0f, 0.2f, -10.0f});
    const Image a = run(R"("height_falloff_per_m": 0, "density_per_m": 0.05)", in);
    const Image b = run(R"("density_profile": "homogeneous", "density_per_m": 0.05)", in);
    EXPECT_EQ(a.data, b.data);
    expect_matches(R"("height_falloff_per_m": 0, "density_per_m": 0.05)", in);
}

// Density 0 passes the (sanitised) input through exactly; a huge density (100/m, 1e10 m
// sky) is the in-scattered radiance everywhere except where the depth is near 0, and never
// Inf or NaN, also with the maximum opacity below 1.
TEST_F(Fog, DensityZeroAndHuge) {
    const test::PrimaryInput in = frame(37, 23, {0.0f, 1.7f, 0.0f}, {4.0f, 0.2f, -10.0f});
    const Image none = run(R"("density_per_m": 0)", in);
    const Image want = sanitized(in.frame.color);
    for (size_t i = 0; i < none.data.size(); ++i)
        EXPECT_EQ(none.data[i], test::as_half(want.data[i])) << i;
    expect_matches(R"("density_per_m": 0)", in);
    expect_matches(R"("density_per_m": 100, "sky_distance_m": 1000000)", in);
    expect_matches(R"("density_per_m": 100, "height_falloff_per_m": 10, "fog_height_m": 50)", in);
    expect_matches(R"("density_per_m": 100, "max_opacity": 0.75)", in);
}

// Rays parallel to the ground: a level camera on an odd height (its middle row is exactly
// horizontal, the rows beside it nearly), a weak falloff over 10 km, where k L |d.y| is
// 1e-6 .. 1e-2 and 1 - exp(-x) in fp32 would lose most of its digits (the cancellation the
// series avoids: with the plain form this test fails by tens of percent).
TEST_F(Fog, HorizontalRaysHaveNoCancellation) {
    const test::PrimaryInput in = frame(9, 33, {0.0f, 2.0f, 0.0f}, {0.0f, 2.0f, -10.0f});
    for (const char* p :
         {R"("height_falloff_per_m": 0.00001, "density_per_m": 0.0001, "sky_distance_m": 10000)",
          R"("height_falloff_per_m": 0.001, "density_per_m": 0.01, "sky_distance_m": 100)",
          R"("height_falloff_per_m": 10, "density_per_m": 0.5, "fog_height_m": 2)"})
        expect_matches(p, in);
}

// The camera inside the layer (at the fog's height, looking along it) and far above it
// (100 m up, falloff 0.5: the density at the eye is e^-50 of the layer's), looking down.
TEST_F(Fog, CameraInsideAndAboveTheLayer) {
    expect_matches(R"("height_falloff_per_m": 0.5, "density_per_m": 0.3, "fog_height_m": 1)",
                   frame(31, 17, {0.0f, 1.0f, 0.0f}, {0.0f, 1.0f, -10.0f}));
    expect_matches(R"("height_falloff_per_m": 0.5, "density_per_m": 0.3)",
                   frame(31, 17, {0.0f, 100.0f, 0.0f}, {20.0f, 0.0f, -100.0f}));
}

// The sun at the horizon, behind the camera and straight down (below the ground): only the
// phase changes; every pixel finite and on the closed form.
TEST_F(Fog, SunAtTheHorizonBehindAndBelow) {
    const test::PrimaryInput in = frame(21, 13, {0.0f, 1.7f, 0.0f}, {0.0f, 1.7f, -10.0f});
    for (const char* p : {R"("sun_elevation_deg": 0, "sun_azimuth_deg": 0, "g": 0.9)",
                          R"("sun_elevation_deg": 5, "sun_azimuth_deg": 180, "g": 0.9)",
                          R"("sun_elevation_deg": -90, "g": -0.9)"})
        expect_matches(p, in);
}

// 1x1 and 1xN frames.
TEST_F(Fog, TinyFrames) {
    expect_matches("", frame(1, 1, {0.0f, 1.7f, 0.0f}, {0.0f, 1.0f, -10.0f}));
    expect_matches("", frame(1, 7, {0.0f, 1.7f, 0.0f}, {0.0f, 1.0f, -10.0f}));
    expect_matches("", frame(7, 1, {0.0f, 1.7f, 0.0f}, {0.0f, 1.0f, -10.0f}));
}

// The body fuses with the pointwise node after it, and the fused kernel computes what the
// two passes do (the unfused one rounds the fog to fp16 in between: one ulp, times the
// vignette's factor <= 1, plus the store's ulp).
TEST_F(Fog, FusesWithWhatFollows) {
    const test::PrimaryInput in = frame(32, 24, {0.0f, 1.7f, 0.0f}, {4.0f, 0.2f, -10.0f});
    Pipeline fused(*ctx, *shaders, config::parse(graph_json("", "vignette"), "t"), in.info,
                   {.fusion = true});
    ASSERT_EQ(fused.plan().fused.size(), 1u);
    EXPECT_EQ(fused.plan().fused[0].members.size(), 2u);
    fused.run(in.frame);
    const Image a = fused.output("final");
    const Image b = run("", in, "vignette", /*fusion=*/false);
    for (size_t i = 0; i < a.data.size(); ++i)
        EXPECT_LE(std::abs(a.data[i] - b.data[i]), 2.0 * test::half_ulp(b.data[i])) << i;
}

// Without a camera, or with the depth missing, it is a config error naming the pass.
TEST_F(Fog, NeedsTheCameraAndTheDepth) {
    test::PrimaryInput in = frame(8, 8, {0.0f, 1.7f, 0.0f}, {0.0f, 1.0f, -10.0f});
    in.info.camera.reset();
    try {
        run("", in);
        ADD_FAILURE() << "no error without a camera";
    } catch (const ag::Error& e) {
        EXPECT_EQ(e.exit_code(), 2);
        EXPECT_NE(std::string(e.what()).find("'fog'"), std::string::npos) << e.what();
    }
    in = frame(8, 8, {0.0f, 1.7f, 0.0f}, {0.0f, 1.0f, -10.0f});
    in.info.slots = {"color"};
    in.frame.depth.reset();
    try {
        run("", in);
        ADD_FAILURE() << "no error without a depth";
    } catch (const ag::Error& e) {
        EXPECT_EQ(e.exit_code(), 2);
        EXPECT_NE(std::string(e.what()).find("depth"), std::string::npos) << e.what();
    }
}

namespace {

// The demo scene's truth at 48x32 (2 threads), the defaults' medium.
fogref::Medium demo_medium() {
    fogref::Medium m;
    m.sun_dir = fogref::sun_direction(132.0, 53.0);
    return m;
}

double rms(const Image& a, const Image& b) {
    double s = 0;
    for (uint32_t y = 0; y < a.height; ++y)
        for (uint32_t x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const double d = double(a.at(x, y)[c]) - double(b.at(x, y)[c]);
                s += d * d;
            }
    return std::sqrt(s / (3.0 * a.width * a.height));
}

} // namespace

// The march's own error: with every shadow ray open it must be the closed form, up to the
// midpoint rule on the optical depth. Measured on the demo scene (48x32, the defaults'
// medium, sky rays 1000 m): the largest relative error of any channel 4.9e-4 at 512 steps
// (2.0e-3 at 256: the rule's 1/n^2), 0.37 at 16; the bound 1e-3 at 512 sits between, so
// the 16-step march fails it and the figures below are the method's, not the march's.
TEST(FogTruth, MarchMatchesTheClosedFormWithoutShadows) {
    const scene::Scene s = scene::demo_scene();
    const rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = 48;
    o.height = 32;
    const fogref::Medium m = demo_medium();
    auto worst = [&](uint32_t steps) {
        const fogtruth::Images t = fogtruth::render(tracer, s.camera, o, m, {steps, false});
        const Image want = fogref::apply_image(m, t.primary, t.depth, s.camera);
        double w = 0;
        for (size_t i = 0; i < want.data.size(); ++i)
            if (i % 4 != 3)
                w = std::max(w, std::abs(double(t.color.data[i]) - want.data[i]) /
                                    std::max(1e-3, double(want.data[i])));
        return w;
    };
    const double fine = worst(512), coarse = worst(16);
    std::printf("fog truth march, worst relative error: 512 steps %.3g, 16 steps %.3g\n", fine,
                coarse);
    EXPECT_LT(fine, 1e-3);
    EXPECT_GT(coarse, 1e-3);
}

// The node on the truth's own primary image against the truth with shadow rays (demo scene,
// 48x32). Everything but the sun is unshadowed in both, so without the sun the node is the
// truth up to fp16 and the march. With the sun the node's one error is the missing shadows,
// and on this scene (sun 53 deg up, thin ground fog) they hardly show: measured rms 0.0004
// with and without the sun, against 0.12 / 0.14 for no fog at all. The bound 2e-3 (5x the
// measure, a tenth of a percent of the image's range) catches a change; the colonnade
// (test_light_shafts.cpp) is where the shadows are the image.
TEST_F(Fog, AgainstTheRayMarchedTruthOnTheDemoScene) {
    const scene::Scene s = scene::demo_scene();
    const rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = 48;
    o.height = 32;
    fogref::Medium m = demo_medium();
    for (const bool sun : {false, true}) {
        if (!sun)
            m.sun = {0, 0, 0};
        else
            m.sun = {3.0, 2.88, 2.7};
        const fogtruth::Images t = fogtruth::render(tracer, s.camera, o, m, {512, true});
        const test::PrimaryInput in = fogtruth::frame_input(t.primary, t.depth, s.camera);
        const Image got = run(sun ? "" : R"("sun_intensity": 0)", in);
        const double err = rms(got, t.color), none = rms(t.primary, t.color);
        std::printf("fog vs truth (sun %d): rms %.4f, no fog %.4f\n", int(sun), err, none);
        EXPECT_LT(err, 2e-3);
        EXPECT_GT(none, 0.1); // the fog is there to be missed
    }
}

// The shipped graphs with fog and light shafts on the rendered demo scene (the G-buffer's
// depth and its per-frame pose): they build, the hazard verifier accepts their plans (the
// frame constants are read by the G-buffer, fog, the shafts, exposure, grain and trail in
// turn), and every output pixel is finite; fog.json changes the image where lecture.json
// bypasses nothing.
TEST_F(Fog, ShippedGraphsRunOnTheRenderedDemoScene) {
    const std::string dir = AG_SOURCE_CONFIG_DIR;
    const scene::Scene s = scene::demo_scene();
    config::SceneInfo info;
    info.width = 96;
    info.height = 54;
    info.scene = &s;
    info.camera = s.camera;
    info.slots = {};
    for (const char* file : {"fog.json", "lecture.json"}) {
        SCOPED_TRACE(file);
        config::GraphConfig with = config::load_file(dir + "/" + file);
        config::GraphConfig without = with;
        config::apply_override(without, "fog.density_per_m=0");
        Pipeline a(*ctx, *shaders, with, info), b(*ctx, *shaders, without, info);
        EXPECT_TRUE(graph::verify(a.plan()).empty());
        a.run({});
        b.run({});
        const Image x = a.output("final"), y = b.output("final");
        double diff = 0;
        for (size_t i = 0; i < x.data.size(); ++i) {
            ASSERT_TRUE(std::isfinite(x.data[i])) << i;
            diff += std::abs(x.data[i] - y.data[i]);
        }
        EXPECT_GT(diff / double(x.data.size()), 1e-3);
    }
}

// The pose comes from the frame constants every frame, not from the build: a frame whose
// FrameInputs::camera_pose moves the camera 20 m up and turns it matches the closed form
// for the moved camera, without a rebuild; so does that pose scaled by 2 (a glTF camera node
// may carry a uniform scale, which the pinhole ignores).
TEST_F(Fog, FollowsThePerFramePose) {
    test::PrimaryInput in = frame(29, 19, {0.0f, 1.7f, 0.0f}, {4.0f, 0.2f, -10.0f});
    const std::string params = R"("height_falloff_per_m": 0.3, "density_per_m": 0.1)";
    Pipeline p(*ctx, *shaders, config::parse(graph_json(params), "t"), in.info);
    p.run(in.frame);
    const Image before = p.output("final");
    const scene::Mat4 pose = scene::look_at({3.0f, 20.0f, 5.0f}, {-6.0f, 0.0f, -30.0f});
    for (const float scale : {1.0f, 2.0f}) {
        in.frame.camera_pose = pose;
        for (int i = 0; i < 12; ++i)
            (*in.frame.camera_pose)[size_t(i)] *= scale;
        p.run(in.frame);
        const Image got = p.output("final");
        scene::Camera moved = *in.info.camera;
        moved.world_from_camera = pose;
        const Image want = fogref::apply_image(medium_of(nlohmann::json::parse("{" + params + "}")),
                                               sanitized(in.frame.color), *in.frame.depth, moved);
        EXPECT_NE(before.data, got.data);
        for (uint32_t y = 0; y < got.height; ++y)
            for (uint32_t x = 0; x < got.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    const double w = want.at(x, y)[c];
                    EXPECT_NEAR(got.at(x, y)[c], w, 1e-4 * std::abs(w) + test::half_ulp(w))
                        << "scale " << scale << " at " << x << "," << y;
                }
    }
}
