// ssr: screen-space reflections against a closed form (a mirror floor under a wall) and the
// ray-traced mirror reflection (render_reflection) of the demo scene and a mirror-floor
// scene, plus the hard cases (sky, rays toward the camera / parallel to the screen /
// grazing / leaving it, backward normals, tiny sizes, missing normals, optional bypass).
#include "engine/base/error.h"
#include "engine/config/builder.h"
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "support/screen_space.h"
#include "support/ssr_reference.h"
#include "support/test_scenes.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

using namespace ag;

namespace {

std::string ssr_graph(const std::string& params, bool material = false, bool optional = false) {
    // A bypassed node has only its main output (its input), so the optional graph reads that.
    const char* outputs =
        optional ? R"("outputs": {"color": "fx.color"})"
                 : R"("outputs": {"color": "fx.color", "reflection": "fx.reflection"})";
    return std::string(R"({"version": "1.0", "passes": [{"id": "fx", "type": "ssr",)") +
           (optional ? R"("optional": true,)" : "") +
           R"("inputs": {"color": "scene.color", "depth": "scene.depth", "normal": "scene.normal")" +
           (material ? R"(, "material": "scene.material")" : "") + R"(}, "params": )" + params +
           "}], " + outputs + "}";
}

struct Out {
    Image color, reflection;
    std::vector<std::string> notes;
};

class Ssr : public test::VulkanTest {
  protected:
    Out run(const test::PrimaryInput& in, const std::string& params) {
        Pipeline p(*ctx, *shaders, config::parse(ssr_graph(params), "ssr-test"), in.info);
        p.run(in.frame);
        return {p.output("color"), p.output("reflection"), p.notes()};
    }
};

struct Truth {
    rt::PrimaryImages primary;
    Image reflection, visible;
};

Truth trace(const scene::Scene& s, uint32_t w, uint32_t h) {
    const rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    Truth t{rt::render_primary(tracer, s.camera, o), {}, {}};
    rt::ReflectionImages r = rt::render_reflection(tracer, s.camera, o, {});
    t.reflection = std::move(r.radiance);
    t.visible = test::visible_hits(t.primary, r.distance, s.camera);
    return t;
}

const char* kMethods[] = {
    R"({"resolution": "full", "method": "dda"})", R"({"resolution": "full", "method": "linear"})",
    R"({"resolution": "full", "method": "hiz"})", R"({"method": "hiz", "resolution": "half"})",
    R"({"method": "dda", "resolution": "half"})"};

} // namespace

// The closed form: camera 1 m above a mirror floor (y = 0), looking horizontally at a wall
// 6 m away. The reflection of floor point F is where the line from the mirrored eye
// (0, -1, 0) through F meets the wall, and that wall point is visible at a computable pixel.
// The input colour encodes each pixel's own coordinates, so the reflection's rgb says which
// pixel the ray hit.
TEST_F(Ssr, MirrorFloorUnderAWallHitsThePixelTheClosedFormGives) {
    test::Builder b;
    const int m = b.material({0.5f, 0.5f, 0.5f});
    const float wall_z = -6.0f;
    b.quad({-20, 0, 2}, {20, 0, 2}, {20, 0, wall_z}, {-20, 0, wall_z}, m);
    b.quad({-20, 0, wall_z}, {20, 0, wall_z}, {20, 12, wall_z}, {-20, 12, wall_z}, m);
    b.s.camera = test::look_at({0, 1, 0}, {0, 1, -1}, 0.8);
    const uint32_t w = 96, h = 64;
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    const rt::Tracer tracer(b.s);
    rt::PrimaryImages prim = rt::render_primary(tracer, b.s.camera, o);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            float* c = prim.color.at(x, y);
            c[0] = float(x) + 0.5f; // multiples of 0.5 below 1024 are exact in fp16
            c[1] = float(y) + 0.5f;
            c[2] = 1.0f;
        }
    const rt::CameraModel cam(b.s.camera, w, h);
    for (const char* params :
         {R"({"resolution": "full", "method": "dda", "stride_px": 1})",
          R"({"resolution": "full", "method": "dda", "stride_px": 4})",
          R"({"resolution": "full", "method": "linear", "stride_px": 1, "max_steps": 256})",
          R"({"resolution": "full", "method": "hiz"})"}) {
        SCOPED_TRACE(params);
        const Out out = run(test::primary_input(prim, b.s.camera), params);
        size_t checked = 0, close = 0, missed = 0;
        double worst = 0;
        for (uint32_t y = h / 2 + 1; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const float* pos = prim.position.at(x, y); // view = world - eye here
                if (pos[3] == 0 || std::abs(pos[1] + 1.0f) > 1e-3f) continue; // floor only
                // Mirrored eye (0, -2, 0) in view space; the wall is at view z = wall_z.
                const double s = wall_z / pos[2];
                const double wx = s * pos[0], wy = -2.0 + s * (pos[1] + 2.0);
                const rt::Vec3d d = {wx / -wall_z, wy / -wall_z, -1};
                const double qx = (d.x / cam.tan_half_x * 0.5 + 0.5) * w;
                const double qy = (-d.y / cam.tan_half_y * 0.5 + 0.5) * h;
                // Only wall points well inside the image (the march stops at its border)
                // and 2 px away from the floor.
                if (qx < 2 || qx > w - 2 || qy < 2 || qy > h - 2) continue;
                bool wall = true;
                for (int dy = -2; dy <= 2; ++dy)
                    wall = wall && std::abs(prim.position.at(uint32_t(qx), uint32_t(qy + dy))[2] -
                                            wall_z) < 1e-3f;
                if (!wall) continue;
                ++checked;
                const float* r = out.reflection.at(x, y);
                if (!(r[3] > 0)) {
                    ++missed;
                    continue;
                }
                const double e = std::hypot(r[0] - qx, r[1] - qy);
                worst = std::max(worst, e);
                // The hit pixel's centre is within 0.5 px of the exact point per axis; the
                // march resolves the crossing to one pixel along the ray: 1.5 px in all.
                close += e <= 1.5;
            }
        ASSERT_GT(checked, 500u);
        // Edge fade (default 0.1 of the half image): full confidence for hits more than
        // 0.1 x 32 rows + 1 px from the border (the hit point is within a pixel of the
        // hit pixel's centre), less for hits nearer to it. The wall is within 24 m: no
        // distance fade.
        size_t faded_near = 0, near = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const float* r = out.reflection.at(x, y);
                if (!(r[3] > 0)) continue;
                const double ex = std::min<double>(r[0], w - r[0]) / (0.5 * w);
                const double ey = std::min<double>(r[1], h - r[1]) / (0.5 * h);
                const double e = std::min(ex - 1.0 / (0.5 * w), ey - 1.0 / (0.5 * h));
                if (e >= 0.1) {
                    EXPECT_GE(r[3], 1.0f - 1e-3f) << x << "," << y;
                }
                if (std::min(ex + 1.0 / (0.5 * w), ey + 1.0 / (0.5 * h)) < 0.1) {
                    ++near;
                    faded_near += r[3] < 1.0f;
                }
            }
        EXPECT_GT(near, 20u);
        EXPECT_EQ(faded_near, near);
        EXPECT_EQ(missed, 0u);
        EXPECT_EQ(close, checked - missed) << "worst " << worst << " px";
    }
}

// Against the ray tracer: the share of the on-screen true hits found, the false hits and
// the radiance error where both hit, on the demo scene and the mirror-floor scene.
// Measured at these sizes (demo 128x72, mirror floor 128x96), resolution full, dda, 64 steps,
// automatic stride (1 and 2 px here), thickness 0.25 m (the defaults but resolution):
//   demo:         found 0.971 of 1442 on-screen hits, false 71 (3.3 % of 2149 true hits),
//                 rmse 0.272, 9.0 % of the both-hit pixels off by > 0.1 (checker edges
//                 at this size); the lamp's emission is 12, so one wrong lamp pixel alone
//                 adds ~0.19 to the RMSE: hence the loose RMSE bound and the tighter one
//                 on the share of pixels off
//   mirror floor: found 0.997 of 5415, false 37 (0.6 % of 6543), rmse 0.104, 2.1 % off
//   linear (same settings): found 0.745 / 0.752; rays toward the camera take view-space
//                 steps that leap across the screen
// and on an equal budget of 24 one-pixel steps the DDA finds 1.7-1.9x the on-screen hits
// of the linear march, whose equal view-space steps shrink on screen along receding rays
// (the point of McGuire & Mara's method). The accuracy claim is those measured figures
// against the ray tracer; the bounds below (guard_*) are regression guards: the measured
// figure with a margin of a few percent for later changes. A marcher that skips or
// misplaces hits fails them.
TEST_F(Ssr, AgreesWithTheRayTracedMirrorReflection) {
    struct Case {
        const char* name;
        scene::Scene scene;
        uint32_t w, h;
        double guard_min_found, guard_max_false, guard_max_rmse, guard_max_off;
        double guard_half_false, guard_half_off;
    };
    const Case cases[] = {
        {"demo", scene::demo_scene(), 128, 72, 0.94, 0.05, 0.35, 0.13, 0.08, 0.22},
        {"mirror_floor", test::mirror_floor_scene(), 128, 96, 0.97, 0.015, 0.15, 0.04, 0.02, 0.07},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const Truth t = trace(c.scene, c.w, c.h);
        auto score = [&](const char* params) {
            const Out out = run(test::primary_input(t.primary, c.scene.camera), params);
            const test::SsrScore s =
                test::score_reflection(out.reflection, t.reflection, &t.visible);
            std::printf("%s %s: truth hits %zu, hit rate %.3f, visible %zu, found %.3f, false "
                        "hits %zu, rmse %.4f, max %.3f, off by > 0.1 %.3f\n",
                        c.name, params, s.truth_hits, s.hit_rate(), s.visible, s.visible_hit_rate(),
                        s.false_hits, s.rmse, s.max, s.off_share());
            EXPECT_TRUE(s.finite);
            return s;
        };
        const test::SsrScore d = score(R"({"resolution": "full"})");
        ASSERT_GT(d.visible, 1000u);
        EXPECT_GE(d.visible_hit_rate(), c.guard_min_found);
        EXPECT_LE(double(d.false_hits), c.guard_max_false * double(d.truth_hits));
        EXPECT_LE(d.rmse, c.guard_max_rmse);
        EXPECT_LE(d.off_share(), c.guard_max_off);
        const test::SsrScore l = score(R"({"resolution": "full", "method": "linear"})");
        EXPECT_GE(l.visible_hit_rate(), 0.7);
        EXPECT_LE(l.rmse, c.guard_max_rmse);
        EXPECT_LE(l.off_share(), c.guard_max_off);
        const test::SsrScore d24 =
            score(R"({"resolution": "full", "method": "dda", "max_steps": 24, "stride_px": 1})");
        const test::SsrScore l24 =
            score(R"({"resolution": "full", "method": "linear", "max_steps": 24, "stride_px": 1})");
        // Measured: 0.753 against 0.391 (demo), 0.476 against 0.272 (mirror floor).
        EXPECT_GT(double(d24.found_visible), 1.5 * double(l24.found_visible));
        // hiz (the default marcher's pyramid walk) against the same bounds; the pyramid only
        // skips cells the ray passes wholly in front of, so it finds what the pixel-by-pixel
        // walk without levels finds (a descent that resumes mid-pixel may move a crossing:
        // measured 0.974 against 0.976 on the demo, 0.998 against 0.999 on the mirror floor).
        const test::SsrScore h = score(R"({"resolution": "full", "method": "hiz"})");
        EXPECT_GE(h.visible_hit_rate(), c.guard_min_found);
        EXPECT_LE(double(h.false_hits), c.guard_max_false * double(h.truth_hits));
        EXPECT_LE(h.rmse, c.guard_max_rmse);
        EXPECT_LE(h.off_share(), c.guard_max_off);
        const test::SsrScore h0 =
            score(R"({"resolution": "full", "method": "hiz", "hiz_levels": 0, "max_steps": 4096})");
        EXPECT_NEAR(h.visible_hit_rate(), h0.visible_hit_rate(), 0.01);
        // resolution half: one ray per 2x2 block; at these small sizes a block is a large
        // share of a reflected object, so at reflected silhouettes the upsample misses and
        // invents more hits than full resolution (measured, dda half: demo found 0.927,
        // 146 false = 6.8 %, 19 % off; mirror floor 0.983, 84 false = 1.3 %, 5.8 % off).
        for (const char* half : {"{}", R"({"method": "hiz", "resolution": "half"})",
                                 R"({"method": "dda", "resolution": "half"})"}) {
            const test::SsrScore hh = score(half);
            EXPECT_GE(hh.visible_hit_rate(), c.guard_min_found - 0.03);
            EXPECT_LE(double(hh.false_hits), c.guard_half_false * double(hh.truth_hits));
            EXPECT_LE(hh.rmse, c.guard_max_rmse + 0.05);
            EXPECT_LE(hh.off_share(), c.guard_half_off);
        }
    }
}

// A single plane can never see itself in a mirror: every hit would be false. Planes that
// send the rays toward the camera, parallel to the screen, grazing out of the top of the
// image and away into the distance; all output finite.
TEST_F(Ssr, ASinglePlaneReflectsNothing) {
    struct Case {
        const char* name;
        scene::Vec3 p0, p1, p2, p3;
        rt::Vec3d eye, target;
    };
    const Case cases[] = {
        // Facing the camera at 4 m: mirror rays come straight back (toward the camera).
        {"toward the camera",
         {-9, -9, -4},
         {9, -9, -4},
         {9, 9, -4},
         {-9, 9, -4},
         {0, 0, 0},
         {0, 0, -1}},
        // Tilted 45 degrees: at the centre the mirror ray is (0, 1, 0), parallel to the screen.
        {"parallel to the screen",
         {-9, 5, -9},
         {9, 5, -9},
         {9, -9, 5},
         {-9, -9, 5},
         {0, 0, 0},
         {0, 0, -1}},
        // A floor 5 cm below the eye: grazing rays leave through the top.
        {"grazing",
         {-50, 0, 50},
         {50, 0, 50},
         {50, 0, -50},
         {-50, 0, -50},
         {0, 0.05, 0},
         {0, 0.05, -1}},
        // A floor seen from above: rays go up and away, deeper into the scene.
        {"away", {-50, 0, 50}, {50, 0, 50}, {50, 0, -50}, {-50, 0, -50}, {0, 2, 0}, {0, 0, -5}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        test::Builder b;
        b.s.ambient = {0.5f, 0.5f, 0.5f};
        b.quad(c.p0, c.p1, c.p2, c.p3, b.material({0.6f, 0.6f, 0.6f}));
        b.s.camera = test::look_at(c.eye, c.target, 0.8);
        const Truth t = trace(b.s, 64, 48);
        for (const char* params : kMethods) {
            SCOPED_TRACE(params);
            const Out out = run(test::primary_input(t.primary, b.s.camera), params);
            const test::SsrScore s = test::score_reflection(out.reflection, t.reflection);
            EXPECT_TRUE(s.finite);
            EXPECT_EQ(s.truth_hits, 0u); // the oracle agrees: nothing to see
            EXPECT_EQ(s.false_hits, 0u);
            for (float v : out.color.data)
                ASSERT_TRUE(std::isfinite(v));
        }
    }
}

// Sky in every spelling (1e10, Inf, NaN, 0, negative) and normals facing away from the
// camera (backward) give no reflection, no NaN, and the colour passes through unchanged.
TEST_F(Ssr, SkyAndBackwardNormalsGiveNoHitsAndNoNan) {
    const uint32_t w = 24, h = 16;
    rt::PrimaryImages p;
    p.color = Image(w, h, 4, 0.0f);
    p.depth = Image(w, h, 1, 0.0f);
    p.normal = Image(w, h, 3, 0.0f);
    const float sky[] = {1e10f, std::numeric_limits<float>::infinity(),
                         std::numeric_limits<float>::quiet_NaN(), 0.0f, -3.0f};
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            float* c = p.color.at(x, y);
            c[0] = 0.1f * float(x);
            c[1] = 0.2f;
            c[2] = 0.05f * float(y);
            c[3] = 1.0f;
            const bool backward = y >= h / 2;
            // Lower half: real depth, but the normal faces away from the camera.
            p.depth.at(x, y)[0] = backward ? 3.0f : sky[x % 5];
            p.normal.at(x, y)[2] = backward ? -1.0f : 1.0f;
        }
    scene::Camera cam;
    cam.yfov = 0.8f;
    for (const char* params : kMethods) {
        const Out out = run(test::primary_input(p, cam), params);
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const float* r = out.reflection.at(x, y);
                for (int c = 0; c < 4; ++c)
                    ASSERT_EQ(r[c], 0.0f) << x << "," << y;
                for (int c = 0; c < 3; ++c) // fp16: 2^-10 relative
                    ASSERT_NEAR(out.color.at(x, y)[c], p.color.at(x, y)[c],
                                1e-3f * p.color.at(x, y)[c] + 1e-6f);
            }
    }
}

// 1x1 and odd sizes of the demo scene run and give finite output with confidence in [0, 1].
TEST_F(Ssr, TinyAndOddSizesRun) {
    const scene::Scene s = scene::demo_scene();
    const rt::Tracer tracer(s);
    for (auto [w, h] : {std::pair{1u, 1u}, {3u, 7u}, {7u, 3u}, {33u, 1u}}) {
        rt::RenderOptions o;
        o.width = w;
        o.height = h;
        const rt::PrimaryImages p = rt::render_primary(tracer, s.camera, o);
        for (const char* params : kMethods) {
            const Out out = run(test::primary_input(p, s.camera), params);
            ASSERT_EQ(out.reflection.width, w);
            ASSERT_EQ(out.reflection.height, h);
            for (size_t i = 0; i < out.reflection.pixel_count(); ++i) {
                for (int c = 0; c < 4; ++c) {
                    ASSERT_TRUE(std::isfinite(out.reflection.data[i * 4 + c]));
                    ASSERT_TRUE(std::isfinite(out.color.data[i * 4 + c]));
                }
                ASSERT_GE(out.reflection.data[i * 4 + 3], 0.0f);
                ASSERT_LE(out.reflection.data[i * 4 + 3], 1.0f);
            }
        }
    }
}

// Without normals the builder reconstructs them from depth (and says so); the reflections
// still agree with the ray tracer nearly as often.
TEST_F(Ssr, MissingNormalsAreReconstructedAndStillReflect) {
    const scene::Scene s = test::mirror_floor_scene();
    const Truth t = trace(s, 128, 96);
    const Out with = run(test::primary_input(t.primary, s.camera), "{}");
    const Out without = run(test::primary_input(t.primary, s.camera, false), "{}");
    bool noted = false;
    for (const std::string& n : without.notes)
        noted = noted || n.find("reconstructed") != std::string::npos;
    EXPECT_TRUE(noted);
    const test::SsrScore a = test::score_reflection(with.reflection, t.reflection, &t.visible);
    const test::SsrScore b = test::score_reflection(without.reflection, t.reflection, &t.visible);
    std::printf("on-screen hits found with normals %.3f (rmse %.4f), reconstructed %.3f "
                "(rmse %.4f)\n",
                a.visible_hit_rate(), a.rmse, b.visible_hit_rate(), b.rmse);
    EXPECT_TRUE(b.finite);
    // Measured (resolution half): 0.983 / 0.975 of the on-screen hits found, rmse 0.130 / 0.130.
    // The reconstruction differs only at silhouettes, so allow 3 % fewer hits and +0.02 rmse.
    EXPECT_GE(b.visible_hit_rate(), a.visible_hit_rate() - 0.03);
    EXPECT_LE(b.rmse, a.rmse + 0.02);
}

// An optional ssr in a graph whose scene has only colour is bypassed and the plan says so;
// without "optional" the same graph is an error naming the missing input.
TEST_F(Ssr, OptionalNodeWithoutDepthIsBypassed) {
    const uint32_t w = 16, h = 8;
    config::SceneInfo info;
    info.width = w;
    info.height = h;
    FrameInputs frame;
    frame.color = Image(w, h, 4, 0.25f);
    Pipeline p(*ctx, *shaders, config::parse(ssr_graph("{}", false, true), "ssr-test"), info);
    bool noted = false;
    for (const std::string& n : p.notes())
        noted = noted || (n.find("'fx' bypassed") != std::string::npos &&
                          n.find("depth") != std::string::npos);
    EXPECT_TRUE(noted) << (p.notes().empty() ? "no notes" : p.notes().front());
    p.run(frame);
    EXPECT_NEAR(p.output("color").at(3, 5)[0], 0.25f, 1e-3f);
    try {
        Pipeline q(*ctx, *shaders, config::parse(ssr_graph("{}"), "ssr-test"), info);
        ADD_FAILURE() << "a required ssr without depth must not build";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("depth"), std::string::npos) << e.what();
    }
}

// On the rendered G-buffer (with its material slot) it runs, the polished metal plate and
// the gold sphere reflect, and the rough stone and floor tiles (roughness >= 0.6, the
// cutoff) do not trace at all.
TEST_F(Ssr, RunsOnTheRenderedGBufferWithMaterials) {
    const scene::Scene s = scene::demo_scene();
    config::SceneInfo info;
    info.width = 160;
    info.height = 90;
    info.scene = &s;
    info.camera = s.camera;
    Pipeline p(*ctx, *shaders, config::parse(ssr_graph("{}", true), "ssr-test"), info);
    p.run({});
    const Image r = p.output("reflection");
    size_t hits = 0;
    for (size_t i = 0; i < r.pixel_count(); ++i) {
        for (int c = 0; c < 4; ++c)
            ASSERT_TRUE(std::isfinite(r.data[i * 4 + c]));
        hits += r.data[i * 4 + 3] > 0;
    }
    std::printf("G-buffer: %zu of %zu pixels reflect\n", hits, r.pixel_count());
    EXPECT_GT(hits, 20u);
}

// The composite: colour = input + intensity x confidence x reflection.
TEST_F(Ssr, ColourIsInputPlusIntensityTimesConfidenceTimesReflection) {
    const scene::Scene s = test::mirror_floor_scene();
    rt::RenderOptions o;
    o.width = 64;
    o.height = 48;
    const rt::Tracer tracer(s);
    const rt::PrimaryImages prim = rt::render_primary(tracer, s.camera, o);
    const Out out = run(test::primary_input(prim, s.camera), R"({"intensity": 0.5})");
    size_t hits = 0;
    for (uint32_t y = 0; y < o.height; ++y)
        for (uint32_t x = 0; x < o.width; ++x) {
            const float* r = out.reflection.at(x, y);
            hits += r[3] > 0;
            for (int c = 0; c < 3; ++c) {
                const float want = prim.color.at(x, y)[c] + 0.5f * r[3] * r[c];
                // Three fp16 roundings toward zero (input, reflection, output): 3 x 2^-10.
                EXPECT_NEAR(out.color.at(x, y)[c], want, 3e-3f * want + 1e-5f);
            }
        }
    EXPECT_GT(hits, 100u);
}

TEST_F(Ssr, BadParameterCombinationsHaveAClearMessage) {
    const scene::Scene s = test::mirror_floor_scene();
    config::SceneInfo info;
    info.width = 8;
    info.height = 8;
    info.slots = {"color", "depth", "normal"};
    info.camera = s.camera;
    try {
        Pipeline p(
            *ctx, *shaders,
            config::parse(ssr_graph(R"({"roughness_fade_start": 0.7, "roughness_cutoff": 0.5})"),
                          "ssr-test"),
            info);
        ADD_FAILURE() << "fade start above the cutoff must not build";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("roughness_fade_start"), std::string::npos)
            << e.what();
    }
    try {
        Pipeline p(*ctx, *shaders, config::parse(ssr_graph(R"({"stride_px": 0.5})"), "ssr-test"),
                   info);
        ADD_FAILURE() << "a stride below one pixel must not build";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("stride_px"), std::string::npos) << e.what();
    }
    // No camera: the screen-space maths cannot run.
    info.camera.reset();
    EXPECT_THROW(Pipeline(*ctx, *shaders, config::parse(ssr_graph("{}"), "ssr-test"), info), Error);
}

// The shipped graph-configs/ssr.json validates (the CLI's validate builds it for a scene
// with every slot), and on the demo scene's G-buffer its ssr pass runs, not bypassed.
TEST_F(Ssr, ShippedConfigValidatesAndRunsOnTheDemoScene) {
    const std::string path = std::string(AG_SOURCE_CONFIG_DIR) + "/ssr.json";
    EXPECT_EQ(
        std::system((std::string(AG_CLI_PATH) + " validate " + path + " > /dev/null").c_str()), 0);
    const scene::Scene s = scene::demo_scene();
    config::SceneInfo info;
    info.width = 64;
    info.height = 36;
    info.scene = &s;
    info.camera = s.camera;
    Pipeline p(*ctx, *shaders, config::load_file(path), info);
    for (const std::string& n : p.notes())
        EXPECT_EQ(n.find("bypassed"), std::string::npos) << n;
    p.run({});
    const Image out = p.output("final");
    for (float v : out.data)
        ASSERT_TRUE(std::isfinite(v));
}

// method hiz: mip 0 of the min-depth pyramid is, texel for texel, the nearest depth over its
// 2x2 pixels (fp64 min over the R32F depths, the sky as +inf), at an odd size whose last
// column and row cover one pixel; read back from the graph's own pyramid image. Exact: a min
// of fp32 values is one of them.
TEST_F(Ssr, HizPyramidIsTheMinimumDepthOfEachCell) {
    const scene::Scene s = scene::demo_scene();
    const rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = 67;
    o.height = 41;
    rt::PrimaryImages p = rt::render_primary(tracer, s.camera, o);
    p.depth.at(3, 3)[0] = std::numeric_limits<float>::quiet_NaN(); // sky spellings
    p.depth.at(5, 7)[0] = 1e10f;
    const test::PrimaryInput in = test::primary_input(p, s.camera);
    config::BuiltGraph built = config::build_graph(
        config::parse(ssr_graph(R"({"resolution": "full", "method": "hiz"})"), "t"), in.info);
    built.graph.mark_output(built.graph.find_resource("fx.hiz"));
    graph::Executor exec(*ctx, *shaders, graph::compile(built.graph));
    exec.upload(config::scene_resource("color"), p.color);
    exec.upload(config::scene_resource("depth"), p.depth);
    exec.upload(config::scene_resource("normal"), p.normal);
    exec.run();
    const Image hiz = exec.download("fx.hiz");
    ASSERT_EQ(hiz.width, 34u);
    ASSERT_EQ(hiz.height, 21u);
    ASSERT_EQ(hiz.channels, 1u);
    size_t sky_cells = 0;
    for (uint32_t y = 0; y < hiz.height; ++y)
        for (uint32_t x = 0; x < hiz.width; ++x) {
            double m = std::numeric_limits<double>::infinity();
            for (uint32_t yy = 2 * y; yy < std::min(2 * y + 2, o.height); ++yy)
                for (uint32_t xx = 2 * x; xx < std::min(2 * x + 2, o.width); ++xx) {
                    const double d = p.depth.at(xx, yy)[0];
                    m = std::min(m, (d > 0 && d < 1e9) ? d : m);
                }
            const double got = hiz.at(x, y)[0];
            if (std::isinf(m)) {
                ++sky_cells;
                ASSERT_GE(got, 1e29) << x << "," << y;
            } else {
                ASSERT_EQ(got, m) << x << "," << y;
            }
        }
    EXPECT_GT(sky_cells, 0u);
}
