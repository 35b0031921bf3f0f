// ssao against the ray-traced ground truth (render_ao: cosine-weighted, rays limited to
// radius_m), its hard cases (sky at 1e10 / Inf / NaN / 0, odd and tiny sizes, missing
// normals, a frame without depth), and its bilateral filter on a synthetic depth step.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/io/png.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "engine/scene/test_frame.h"
#include "passes/ssao.h"
#include "support/graph_run.h"
#include "support/raytracer.h"
#include "support/screen_space.h"
#include "support/ssao_scenes.h"
#include "support/test_scenes.h"
#include "support/vulkan_test.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

using namespace ag;

namespace {

// The node, then its two outputs. `params` is a JSON object's body.
std::string graph_json(const std::string& params, bool optional = false, bool wire_normal = true) {
    return std::string(R"({"version": "1.0", "passes": [{"id": "ao", "type": "ssao", )") +
           (optional ? R"("optional": true, )" : "") +
           R"("inputs": {"color": "scene.color", "depth": "scene.depth")" +
           (wire_normal ? R"(, "normal": "scene.normal")" : "") + R"(}, "params": {)" + params +
           R"(}}], "outputs": {"color": "ao.color", "ao": "ao.ao"}})";
}

struct Truth {
    rt::PrimaryImages primary;
    Image ao;
    scene::Camera camera;
};

// The ray tracer's primary images and AO at radius 1 m. 256 rays per pixel: the truth's
// own noise is sqrt(p (1 - p) / 256) <= 0.031 per pixel, so RMSE thresholds of 0.06 and up
// measure the method, not the truth.
Truth truth(const scene::Scene& s, uint32_t w, uint32_t h) {
    const rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    Truth t{rt::render_primary(tracer, s.camera, o), {}, s.camera};
    t.ao = rt::render_ao(tracer, s.camera, o, {1.0, 256});
    return t;
}

class Ssao : public test::VulkanTest {
  protected:
    struct Out {
        Image color, ao;
        std::vector<std::string> notes;
    };
    Out run(const std::string& params, const test::PrimaryInput& in, bool wire_normal = true) {
        Pipeline p(*ctx, *shaders, config::parse(graph_json(params, false, wire_normal), "t"),
                   in.info);
        p.run(in.frame);
        return {p.output("color"), p.output("ao"), p.notes()};
    }
    // A synthetic frame: colour 0.5 grey, the given depth and normals, a 60 deg camera.
    test::PrimaryInput synthetic(const Image& depth, const Image& normal) {
        test::PrimaryInput in;
        in.info.width = depth.width;
        in.info.height = depth.height;
        in.info.slots = {"color", "depth", "normal"};
        scene::Camera cam;
        cam.yfov = 1.0472f;
        in.info.camera = cam;
        in.frame.color = Image(depth.width, depth.height, 4, 0.5f);
        in.frame.depth = depth;
        in.frame.normal = normal;
        return in;
    }
};

// Both methods at their defaults (3 slices x 6 steps; 16 points).
const char* kMethods[] = {R"("method": "horizon")", R"("method": "hemisphere")"};

// Every method x resolution x filter combination, as params (plus `extra`, ", ..." or "").
std::vector<std::string> every_variant(const std::string& extra = "") {
    std::vector<std::string> out;
    for (const char* method : kMethods)
        for (const char* res : {"full", "half"})
            for (const char* filter : {"true", "false"})
                out.push_back(std::string(method) + R"(, "resolution": ")" + res +
                              R"(", "filter": )" + filter + extra);
    return out;
}

} // namespace

// Both estimators against render_ao on two scenes, with and without the filter (128x72,
// radius 1 m). Measured (demo / corner): horizon 4x8 filtered 0.078 / 0.045, raw 0.084 /
// 0.052, defaults (3x6, half, filtered) 0.085 / 0.059 (before the samples were taken on
// their pixel's tangent plane, issue 15: 0.084 / 0.046, 0.094 / 0.053, 0.088 / 0.057 (a
// same-run rerun: 0.0571)); after the radius crossing (shaders/ssao.comp crossing_cos): horizon
// 4x8 filtered 0.079 / 0.041, raw 0.087 / 0.048, defaults 0.083 / 0.053; hemisphere 16 filtered
// 0.131 / 0.091, raw 0.133 / 0.096; no AO at all (AO = 1) 0.186 / 0.195. The regression guards
// below sit ~25 % above the worst of those (they catch a change, they claim no accuracy);
// the accuracy claims are against the truth's own figures: under 0.65 / 0.85 x the "no AO"
// rmse and under the best constant's by the margins further below; the horizon estimator
// must also beat the hemisphere one (the reason it is the default), and the filter must not
// make either worse.
// Regression guards (rmse, AO units): horizon, measured up to 0.094 before issue 15's fix and
// 0.085 now (demo, defaults; 0.085 on the rendered G-buffer); hemisphere, measured 0.133.
constexpr double kRegressionGuardHorizon = 0.12, kRegressionGuardHemisphere = 0.17;
// How far under the best constant answer's rmse each estimator must stay.
// Measured worst ratios (rmse / best constant's, demo | corner): horizon 0.58 | 0.35,
// hemisphere 0.81 | 0.59; a constant answer scores 1.0 and fails both by 10 % or more.
constexpr double kBeatConstantHorizon = 0.7, kBeatConstantHemisphere = 0.9;
// How far under the constant answer's blotch / edge error the estimates must stay on the
// occluded-sphere scene (measured 0.24 / 0.46 for the defaults).
constexpr double kBeatWrongBlotch = 0.5, kBeatWrongEdge = 0.7;

TEST_F(Ssao, EstimatorsMatchRayTracedAoOnTwoScenes) {
    const scene::Scene demo = scene::demo_scene(), corner = test::corner_scene();
    for (const scene::Scene* s : {&demo, &corner}) {
        const Truth t = truth(*s, 128, 72);
        const test::PrimaryInput in = test::primary_input(t.primary, t.camera);
        const Image open(128, 72, 1, 1.0f);
        const test::AoError none = test::ao_error(open, t.ao, t.primary.depth);
        const test::AoError flat = test::best_constant_error(t.ao, t.primary.depth);
        std::printf("[ssao] %s: no AO: rmse %.4f max %.4f; best constant: rmse %.4f\n",
                    s->name.c_str(), none.rmse, none.max, flat.rmse);
        auto measure = [&](const std::string& params) {
            const Out o = run(params, in);
            const test::AoError e = test::ao_error(o.ao, t.ao, t.primary.depth);
            std::printf("[ssao] %s {%s}: rmse %.4f max %.4f bias %+.4f\n", s->name.c_str(),
                        params.c_str(), e.rmse, e.max, e.mean_signed);
            return e.rmse;
        };
        const std::string horizon =
            R"("method": "horizon", "samples": 4, "steps": 8, "resolution": "full")";
        const std::string hemi = R"("method": "hemisphere", "samples": 16, "resolution": "full")";
        const std::string raw = R"(, "filter": false)";
        const double h_f = measure(horizon), h_r = measure(horizon + raw), h_d = measure("");
        const double s_f = measure(hemi), s_r = measure(hemi + raw);
        // Regression guards (measured + ~25 %), and the accuracy claim proper: each estimator
        // beats the best constant answer (a constant 0.913 passed the old hemisphere gate on
        // the corner scene) by the margin below.
        for (double e : {h_f, h_r, h_d}) {
            EXPECT_LT(e, kRegressionGuardHorizon) << s->name << " (regression guard)";
            EXPECT_LT(e, 0.65 * none.rmse) << s->name;
            EXPECT_LT(e, kBeatConstantHorizon * flat.rmse) << s->name << " vs a constant";
        }
        for (double e : {s_f, s_r}) {
            EXPECT_LT(e, kRegressionGuardHemisphere) << s->name << " (regression guard)";
            EXPECT_LT(e, 0.85 * none.rmse) << s->name;
            EXPECT_LT(e, kBeatConstantHemisphere * flat.rmse) << s->name << " vs a constant";
        }
        EXPECT_LT(h_f, s_f) << s->name;
        EXPECT_LE(h_f, h_r) << s->name;
        EXPECT_LE(s_f, s_r) << s->name;
    }
}

// The G-buffer the engine renders itself (raster depth and normals, sky cleared to 1e10):
// the node runs on it, the sky stays exactly open, and the AO is close to the ray-traced
// truth of the same camera (raster and ray-traced primary hits differ at silhouettes only,
// tests/unit/test_scene_truth.cpp).
TEST_F(Ssao, RunsOnTheRenderedGBufferOfTheDemoScene) {
    const scene::Scene s = scene::demo_scene();
    const uint32_t w = 128, h = 72;
    config::SceneInfo info;
    info.width = w;
    info.height = h;
    info.scene = &s;
    info.camera = s.camera;
    std::string g = graph_json("");
    g.insert(g.rfind('}') - 1, R"(, "depth": "scene.depth")");
    Pipeline p(*ctx, *shaders, config::parse(g, "t"), info);
    p.run({});
    const Image ao = p.output("ao"), depth = p.output("depth");
    size_t sky = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const float a = ao.at(x, y)[0];
            ASSERT_TRUE(a >= 0.0f && a <= 1.0f) << x << "," << y;
            if (depth.at(x, y)[0] >= 1e9f) {
                ++sky;
                ASSERT_EQ(a, 1.0f) << "sky at " << x << "," << y;
            }
        }
    ASSERT_GT(sky, 0u);
    const Truth t = truth(s, w, h);
    const test::AoError e = test::ao_error(ao, t.ao, t.primary.depth);
    std::printf("[ssao] demo G-buffer, defaults: rmse %.4f max %.4f bias %+.4f\n", e.rmse, e.max,
                e.mean_signed);
    EXPECT_LT(e.rmse, kRegressionGuardHorizon) << "regression guard";
}

// Sky in each of its spellings (1e10, Inf, NaN, 0, -1) in columns across a plane facing the
// camera: the sky is exactly open (AO 1, colour untouched) and does not occlude the plane
// beside it, which is open too (up to fp16: 2^-10). The radius (5 m) is wide enough that
// a sky pixel taken for a surface (at 0 or -1 m, NaN) would pass the range checks.
TEST_F(Ssao, SkyIsOpenAndOccludesNothing) {
    const uint32_t w = 60, h = 24;
    Image depth(w, h, 1, 3.0f), normal(w, h, 3, 0.0f);
    const float sky_values[] = {1e10f, std::numeric_limits<float>::infinity(),
                                std::numeric_limits<float>::quiet_NaN(), 0.0f, -1.0f};
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            normal.at(x, y)[2] = 1.0f;
            if (x % 12 >= 9) {
                depth.at(x, y)[0] = sky_values[x / 12];
                normal.at(x, y)[2] = 0.0f;
            }
        }
    const test::PrimaryInput in = synthetic(depth, normal);
    for (const std::string& params : every_variant(R"(, "radius_m": 5)")) {
        SCOPED_TRACE(params);
        const Out o = run(params, in);
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const float a = o.ao.at(x, y)[0];
                if (x % 12 >= 9) {
                    ASSERT_EQ(a, 1.0f) << x << "," << y;
                    ASSERT_EQ(o.color.at(x, y)[0], 0.5f) << x << "," << y;
                } else {
                    ASSERT_GE(a, 1.0f - 1.0f / 1024) << x << "," << y;
                }
            }
    }
}

// NaN depth inside geometry that does occlude (a box-like step): no NaN reaches the AO or
// the colour, whatever the method, resolution or filter.
TEST_F(Ssao, NanDepthPixelsDoNotProduceNan) {
    const uint32_t w = 40, h = 30;
    Image depth(w, h, 1, 4.0f), normal(w, h, 3, 0.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            normal.at(x, y)[2] = 1.0f;
            if (x > 20) depth.at(x, y)[0] = 3.5f; // a step 0.5 m nearer: occludes its foot
            if ((x * 7 + y * 3) % 11 == 0) depth.at(x, y)[0] = std::nanf("");
        }
    Image bad_normal = normal;
    bad_normal.at(5, 5)[0] = std::nanf("");
    const test::PrimaryInput in = synthetic(depth, bad_normal);
    for (const std::string& params : every_variant()) {
        SCOPED_TRACE(params);
        const Out o = run(params, in);
        float lowest = 1.0f;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const float a = o.ao.at(x, y)[0];
                ASSERT_TRUE(a >= 0.0f && a <= 1.0f) << x << "," << y << ": " << a;
                for (int c = 0; c < 4; ++c)
                    ASSERT_TRUE(std::isfinite(o.color.at(x, y)[c])) << x << "," << y;
                lowest = std::min(lowest, a);
            }
        // The step does occlude its foot: the check above is not on an all-open image.
        EXPECT_LT(lowest, 0.95f);
    }
}

// 1x1, 3x7, 7x3 and 17x5 frames (half resolution rounds up; filters clamp at borders):
// every combination runs without validation messages and gives AO in [0, 1].
TEST_F(Ssao, TinyAndOddSizesRunAndStayFinite) {
    for (auto [w, h] : {std::pair{1u, 1u}, {3u, 7u}, {7u, 3u}, {17u, 5u}}) {
        Image depth(w, h, 1), normal(w, h, 3, 0.0f);
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                depth.at(x, y)[0] = 1.0f + 0.37f * float((x * 5 + y * 3) % 4);
                normal.at(x, y)[2] = 1.0f;
            }
        const test::PrimaryInput in = synthetic(depth, normal);
        for (const std::string& params : every_variant()) {
            SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + " " + params);
            const Out o = run(params, in);
            ASSERT_EQ(o.ao.width, w);
            ASSERT_EQ(o.ao.height, h);
            for (size_t i = 0; i < o.ao.pixel_count(); ++i) {
                const float a = o.ao.data[i * size_t(o.ao.channels)];
                ASSERT_TRUE(a >= 0.0f && a <= 1.0f) << i << ": " << a;
                ASSERT_TRUE(std::isfinite(o.color.data[i * size_t(o.color.channels)]));
            }
        }
    }
}

// Without a normal input: the builder reconstructs scene.normal from depth (and says so),
// or, with the slot left unwired, the node does; the AO stays close to the truth. The
// reconstruction is exact on planes and differs at silhouettes and on coarse tessellation,
// so the threshold is the with-normals one plus 0.02.
TEST_F(Ssao, MissingNormalsAreReconstructedAndStillWork) {
    const scene::Scene s = test::corner_scene();
    const Truth t = truth(s, 96, 64);
    const test::PrimaryInput in = test::primary_input(t.primary, t.camera, false);
    const Out built = run("", in);
    bool noted = false;
    for (const std::string& n : built.notes)
        noted |= n.find("scene.normal reconstructed") != std::string::npos;
    EXPECT_TRUE(noted);
    const Out own = run("", in, false);
    for (const Out* o : {&built, &own}) {
        const test::AoError e = test::ao_error(o->ao, t.ao, t.primary.depth);
        std::printf("[ssao] corner, normals from depth (%s): rmse %.4f max %.4f\n",
                    o == &built ? "builder" : "node", e.rmse, e.max);
        EXPECT_LT(e.rmse, kRegressionGuardHorizon) << "regression guard";
    }
}

// The plain test frame has no depth: an optional ssao is bypassed, the plan says so, and
// its colour flows on unchanged; a required one is a config error naming pass and input.
TEST_F(Ssao, OptionalSsaoWithoutDepthIsBypassed) {
    const uint32_t w = 32, h = 16;
    config::SceneInfo info;
    info.width = w;
    info.height = h;
    const Image frame = make_test_frame(w, h);
    const std::string g =
        R"({"version": "1.0", "passes": [{"id": "ao", "type": "ssao", "optional": true,
            "inputs": {"color": "scene.color", "depth": "scene.depth", "normal": "scene.normal"}}],
            "outputs": {"color": "ao.color"}})";
    Pipeline p(*ctx, *shaders, config::parse(g, "t"), info);
    ASSERT_EQ(p.notes().size(), 1u);
    EXPECT_NE(p.notes()[0].find("pass 'ao' bypassed"), std::string::npos) << p.notes()[0];
    EXPECT_NE(p.notes()[0].find("depth"), std::string::npos) << p.notes()[0];
    p.run({frame});
    const Image out = p.output("color");
    // The same frame through a graph with no pass at all: the bypass changes nothing.
    Pipeline plain(*ctx, *shaders,
                   config::parse(R"({"version": "1.0", "passes": [],
                                     "outputs": {"color": "scene.color"}})",
                                 "t"),
                   info);
    plain.run({frame});
    EXPECT_EQ(out.data, plain.output("color").data);
    std::string required = g;
    required.erase(required.find(R"("optional": true,)"), 17);
    try {
        Pipeline q(*ctx, *shaders, config::parse(required, "t"), info);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("'ao'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("depth"), std::string::npos) << e.what();
    }
}

// Depth without a camera (an EXR given no --camera): a clear config error, not a crash.
TEST_F(Ssao, DepthWithoutACameraIsAClearError) {
    config::SceneInfo info;
    info.width = 8;
    info.height = 8;
    info.slots = {"color", "depth", "normal"};
    try {
        Pipeline p(*ctx, *shaders, config::parse(graph_json(""), "t"), info);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_NE(std::string(e.what()).find("camera"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("ssao"), std::string::npos) << e.what();
    }
}

// The bilateral filter alone, on a synthetic depth step (2 m | 4 m, both facing the camera):
// AO 1 on the far side, a 0.2 / 0.6 checker (mean 0.4) on the near side. No halo: every
// far-side pixel stays 1 (up to fp16, 2^-10) right up to the edge (width 0 px), every
// near-side pixel stays within the checker's range (no brightening from across the edge),
// and the checker is smoothed (proof the filter filters: raw deviation 0.2).
TEST_F(Ssao, BilateralFilterDoesNotBlurAcrossADepthStep) {
    const uint32_t w = 48, h = 24, edge = 24;
    Image ao(w, h, 1), depth(w, h, 1), normal(w, h, 3, 0.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const bool near_side = x < edge;
            depth.at(x, y)[0] = near_side ? 2.0f : 4.0f;
            normal.at(x, y)[2] = 1.0f;
            ao.at(x, y)[0] = near_side ? ((x + y) % 2 ? 0.6f : 0.2f) : 1.0f;
        }
    graph::Graph g;
    nodes::BuildContext b{g, "f", {}, nodes::Params(), "", {}};
    b.width = w;
    b.height = h;
    auto import = [&](const std::string& name, graph::Format f) {
        graph::ImageDesc d;
        d.format = f;
        d.size = graph::SizeSpec::absolute(w, h);
        return g.import_image(name, d);
    };
    const auto ao_id = import("ao", graph::Format::R16F);
    const auto depth_id = import("depth", graph::Format::R32F);
    const auto normal_id = import("normal", graph::Format::RGBA16F);
    nodes::ViewProjection v;
    v.tan_half[1] = std::tan(0.5f);
    v.tan_half[0] = v.tan_half[1] * float(w) / float(h);
    v.size[0] = float(w);
    v.size[1] = float(h);
    nodes::SsaoFilter f; // radius 3 texels, depth_sigma 0.02, normal_sigma 0.25
    const auto guide = nodes::ssao_guide(b, v, depth_id, normal_id);
    const auto out = nodes::ssao_bilateral(b, v, ao_id, guide, 1, f);
    g.mark_output(out);
    graph::Executor ex(*ctx, *shaders, graph::compile(g));
    ex.upload("ao", ao);
    ex.upload("depth", depth);
    ex.upload("normal", normal);
    ex.run();
    const Image r = ex.download(g.resource(out).name);
    double dev = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const float a = r.at(x, y)[0];
            if (x >= edge) {
                ASSERT_GE(a, 1.0f - 1.0f / 1024) << "halo at " << x << "," << y;
            } else {
                ASSERT_GE(a, 0.2f - 1e-3f) << x << "," << y; // fp16 rounding
                ASSERT_LE(a, 0.6f + 1e-3f) << "brightened across the edge at " << x << "," << y;
                if (x >= 4 && x + 4 <= edge && y >= 4 && y + 4 <= h)
                    dev = std::max(dev, std::abs(double(a) - 0.4)), ++n;
            }
        }
    ASSERT_GT(n, 0u);
    EXPECT_LT(dev, 0.05) << "the checker was not smoothed";
}

// fp64 reference of the joint bilateral upsample (Kopf et al. 2007) as DESIGN.md's ssao
// defines it: for frame pixel q, the four AO texels around q / 2, bilinear weights times
// exp(-(plane / (depth_sigma d))^2 - ((1 - N.Nt) / normal_sigma)^2); sky and NaN texels
// skipped; no weight left: the texel nearest in depth. Written per pixel, independently of
// the shader's 2x2 blocks.
Image upsample_reference(const Image& ao, const Image& depth, const Image& normal,
                         const nodes::ViewProjection& v, const nodes::SsaoFilter& f) {
    using V3 = std::array<double, 3>;
    const int w = int(depth.width), h = int(depth.height);
    auto sky = [](double d) { return !(d > 0.0) || d >= 1e9; };
    auto pos = [&](int x, int y) {
        const double d = depth.at(uint32_t(x), uint32_t(y))[0];
        const double nx = (x + 0.5) / w * 2.0 - 1.0, ny = (y + 0.5) / h * 2.0 - 1.0;
        return V3{nx * v.tan_half[0] * d, -ny * v.tan_half[1] * d, -d};
    };
    auto dot = [](const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    auto nrm = [&](int x, int y) { // ag_ssao_normal
        const float* n = normal.at(uint32_t(x), uint32_t(y));
        const V3 p = pos(x, y);
        V3 r{n[0], n[1], n[2]};
        const double l = dot(r, r);
        if (!(l > 1e-6)) {
            const double lp = std::sqrt(dot(p, p));
            return V3{-p[0] / lp, -p[1] / lp, -p[2] / lp};
        }
        for (double& c : r)
            c /= std::sqrt(l);
        if (dot(r, p) > 0.0)
            for (double& c : r)
                c = -c;
        return r;
    };
    Image out(depth.width, depth.height, 1, 1.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double d = depth.at(uint32_t(x), uint32_t(y))[0];
            if (sky(d)) continue;
            const V3 P = pos(x, y), N = nrm(x, y);
            double sum = 0, wsum = 0, best = 1, best_dist = 1e30;
            for (int k = 0; k < 4; ++k) {
                const int ox = k & 1, oy = k >> 1;
                const int tx = std::min(x / 2 + ox, int(ao.width) - 1);
                const int ty = std::min(y / 2 + oy, int(ao.height) - 1);
                const int gx = std::min(2 * tx, w - 1), gy = std::min(2 * ty, h - 1);
                const double dt = depth.at(uint32_t(gx), uint32_t(gy))[0];
                const double a = ao.at(uint32_t(tx), uint32_t(ty))[0];
                if (sky(dt) || std::isnan(a)) continue;
                const V3 Pt = pos(gx, gy), Nt = nrm(gx, gy);
                const V3 dp{Pt[0] - P[0], Pt[1] - P[1], Pt[2] - P[2]};
                const double plane = dot(N, dp) / (f.depth_sigma * d);
                const double bend = (1.0 - dot(N, Nt)) / f.normal_sigma;
                const double fx = 0.5 * (x & 1), fy = 0.5 * (y & 1);
                const double bw = (ox ? fx : 1 - fx) * (oy ? fy : 1 - fy);
                const double wt = bw * std::exp(-plane * plane - bend * bend);
                sum += wt * a;
                wsum += wt;
                if (std::abs(dt - d) < best_dist) best_dist = std::abs(dt - d), best = a;
            }
            out.at(uint32_t(x), uint32_t(y))[0] =
                float(std::clamp(wsum > 1e-4 ? sum / wsum : best, 0.0, 1.0));
        }
    return out;
}

// The half-resolution upsample (one invocation per AO texel writing 2x2 pixels) against
// the fp64 reference above, on an odd size (37 x 23: the last texel column and row have
// one frame pixel, the clamps at the border matter), a slanted plane, a depth step, sky
// (1e10 and Inf), a zero normal and a NaN AO texel. Inputs are exact in fp16; the output is
// R16F, so the allowance is fp16's half ulp below 1 (2^-11) plus fp32 arithmetic: 1e-3.
TEST_F(Ssao, BlockedUpsampleMatchesAnFp64JointBilateralUpsample) {
    const uint32_t w = 37, h = 23, aw = (w + 1) / 2, ah = (h + 1) / 2;
    Image depth(w, h, 1), normal(w, h, 4, 0.0f), color(w, h, 4, 0.5f), ao(aw, ah, 1);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            depth.at(x, y)[0] = x < 20 ? 2.0f + 0.0625f * float(x) + 0.03125f * float(y) : 5.0f;
            if (x >= 30 && y < 6) depth.at(x, y)[0] = 1e10f;
            float* n = normal.at(x, y);
            n[0] = x < 20 ? -0.25f : float(int(y % 3) - 1) * 0.125f;
            n[1] = 0.125f * float(int(x % 5) - 2) / 2.0f;
            n[2] = 1.0f;
        }
    depth.at(5, 20)[0] = std::numeric_limits<float>::infinity();
    normal.at(8, 8)[0] = normal.at(8, 8)[1] = normal.at(8, 8)[2] = 0.0f; // faces the camera
    for (uint32_t y = 0; y < ah; ++y)
        for (uint32_t x = 0; x < aw; ++x)
            ao.at(x, y)[0] = float((x * 7 + y * 13) % 17) / 16.0f;
    ao.at(3, 3)[0] = std::numeric_limits<float>::quiet_NaN();
    graph::Graph g;
    nodes::BuildContext b{g, "u", {}, nodes::Params(), "", {}};
    b.width = w;
    b.height = h;
    auto import = [&](const std::string& name, graph::Format f, uint32_t iw, uint32_t ih) {
        graph::ImageDesc d;
        d.format = f;
        d.size = graph::SizeSpec::absolute(iw, ih);
        return g.import_image(name, d);
    };
    const auto ao_id = import("ao", graph::Format::R16F, aw, ah);
    const auto depth_id = import("depth", graph::Format::R32F, w, h);
    const auto normal_id = import("normal", graph::Format::RGBA16F, w, h);
    const auto color_id = import("color", graph::Format::RGBA16F, w, h);
    nodes::ViewProjection v;
    v.tan_half[1] = std::tan(0.5f);
    v.tan_half[0] = v.tan_half[1] * float(w) / float(h);
    v.size[0] = float(w);
    v.size[1] = float(h);
    const nodes::SsaoFilter f; // depth_sigma 0.02, normal_sigma 0.25
    graph::ResourceId color_out = graph::kNoResource;
    const auto guide = nodes::ssao_guide(b, v, depth_id, normal_id);
    const auto out = nodes::ssao_upsample(b, v, ao_id, guide, f, color_id, &color_out);
    g.mark_output(out);
    g.mark_output(color_out);
    g.mark_output(guide);
    graph::Executor ex(*ctx, *shaders, graph::compile(g));
    ex.upload("ao", ao);
    ex.upload("depth", depth);
    ex.upload("normal", normal);
    ex.upload("color", color);
    ex.run();
    const Image r = ex.download(g.resource(out).name);
    const Image c = ex.download(g.resource(color_out).name);
    // The reference reads the guide as stored (fp16 depth and normals, the sky +Inf): Vulkan
    // lets the conversion round either way, and lavapipe rounds toward zero.
    const Image gd = ex.download(g.resource(guide).name);
    Image gdepth(w, h, 1), gnormal(w, h, 4, 0.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            gdepth.at(x, y)[0] = gd.at(x, y)[3];
            std::copy(gd.at(x, y), gd.at(x, y) + 3, gnormal.at(x, y));
        }
    const Image ref = upsample_reference(ao, gdepth, gnormal, v, f);
    double worst = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const float a = r.at(x, y)[0], e = ref.at(x, y)[0];
            ASSERT_NEAR(a, e, 1e-3) << x << "," << y;
            ASSERT_NEAR(c.at(x, y)[0], 0.5f * e, 1e-3) << "colour x AO at " << x << "," << y;
            worst = std::max(worst, std::abs(double(a) - e));
        }
    std::printf("upsample vs fp64: max |error| %.2e\n", worst);
}

// The guide made without wired normals (normals_from_depth's GUIDE=1 path, written
// straight into the RGBA16F guide) against the ray tracer's facet normals (vertex normals
// cleared: what depth can give), on an odd size (161 x 121) with a floor, a leaning wall, a
// tessellated sphere and a box. Thresholds as the plain path's own test
// (SceneTruth.NormalsReconstructedFromDepth...): within a facet fp32 depth gives its plane
// to ~0.01 degree, so the median is < 0.2; a neighbour on the next facet (3.75 degrees) or
// across a box crease makes the tail, so the 95th percentile is < 3.75. The depth channel
// is the input's within one fp16 ulp (the sky +Inf), and the normals agree with the plain path's
// (RGBA16F).
TEST_F(Ssao, GuideNormalsFromDepthMatchTheRayTracedFacets) {
    const test::Builder sb = test::facet_scene();
    const scene::Camera cam = test::facet_scene_camera();
    const uint32_t w = 161, h = 121;
    const rt::Tracer tracer(sb.s);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    const rt::PrimaryImages truth = rt::render_primary(tracer, cam, o);

    graph::Graph g;
    nodes::BuildContext b{g, "g", {}, nodes::Params(), "", {}};
    b.width = w;
    b.height = h;
    b.camera = &cam;
    graph::ImageDesc dd;
    dd.format = graph::Format::R32F;
    dd.size = graph::SizeSpec::absolute(w, h);
    const auto depth_id = g.import_image("depth", dd);
    const nodes::ViewProjection v = nodes::view_projection(b, "ssao");
    const auto guide = nodes::ssao_guide(b, v, depth_id, graph::kNoResource);
    nodes::BuildContext b2{g, "p", {}, nodes::Params(), "", {}};
    b2.width = w;
    b2.height = h;
    b2.camera = &cam;
    const auto per_pixel = nodes::normals_from_depth(b2, depth_id); // the plain path
    g.mark_output(guide);
    g.mark_output(per_pixel);
    graph::Executor ex(*ctx, *shaders, graph::compile(g));
    ex.upload("depth", truth.depth);
    ex.run();
    const Image r = ex.download(g.resource(guide).name);
    const Image pp = ex.download(g.resource(per_pixel).name);
    auto angle = [](const float* a, const float* t) {
        const double la =
            std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
        const double lt =
            std::sqrt(double(t[0]) * t[0] + double(t[1]) * t[1] + double(t[2]) * t[2]);
        const double c =
            (double(a[0]) * t[0] + double(a[1]) * t[1] + double(a[2]) * t[2]) / (la * lt);
        return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / 3.14159265358979;
    };
    // The same function of the same depths as the plain path: every pixel with a
    // reconstructed normal agrees within that path's fp16 rounding (0.1 degree).
    double worst_pp = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const float* n = pp.at(x, y);
            if (n[0] == 0 && n[1] == 0 && n[2] == 0) continue;
            worst_pp = std::max(worst_pp, angle(r.at(x, y), n));
        }
    EXPECT_LT(worst_pp, 0.1) << "the guide's normals differ from the plain path's";

    auto sky = [](float d) { return !(d > 0.0f) || d >= 1e9f; };
    std::vector<double> errors;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const float d = truth.depth.at(x, y)[0];
            // fp16 (either rounding: one ulp), the sky +Inf.
            if (!sky(d))
                ASSERT_NEAR(r.at(x, y)[3], d, test::half_ulp(d)) << "depth at " << x << "," << y;
            else
                ASSERT_EQ(r.at(x, y)[3], std::numeric_limits<float>::infinity()) << x << "," << y;
            // Interior: the 3x3 around is surface within 5% of the depth (no silhouette).
            bool interior = !sky(d) && x > 0 && y > 0 && x + 1 < w && y + 1 < h;
            for (int dy = -1; dy <= 1 && interior; ++dy)
                for (int dx = -1; dx <= 1 && interior; ++dx) {
                    const float dn = truth.depth.at(x + dx, y + dy)[0];
                    interior = !sky(dn) && std::abs(dn - d) < 0.05f * d;
                }
            if (!interior) continue;
            errors.push_back(angle(r.at(x, y), truth.normal.at(x, y)));
        }
    ASSERT_GT(errors.size(), size_t(w * h / 3));
    std::sort(errors.begin(), errors.end());
    const double median = errors[errors.size() / 2], p95 = errors[errors.size() * 95 / 100];
    std::printf("guide normals: %zu interior px, median %.3f deg, 95th %.3f deg; vs per pixel "
                "worst %.3f deg\n",
                errors.size(), median, p95, worst_pp);
    EXPECT_LT(median, 0.2);
    EXPECT_LT(p95, 3.75);
}

// The whole node on a depth step (near plane 2 m left of x = 25, far plane 3 m right of it:
// an odd column, so half-resolution texels straddle the edge). The near plane is open (its
// horizon over the step points away from the camera); the far plane right of the edge is
// occluded by the step. No halo, in every method / resolution / filter combination: every
// near-side pixel stays open (within fp16's 2^-10) right up to the edge (width 0 px), while
// the far-side column next to the edge is dark (mean < 0.9), so a leak would show.
TEST_F(Ssao, NoHaloAcrossADepthStepAfterFilteringAndUpsampling) {
    const uint32_t w = 50, h = 20, edge = 25;
    Image depth(w, h, 1), normal(w, h, 3, 0.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            depth.at(x, y)[0] = x < edge ? 2.0f : 3.0f;
            normal.at(x, y)[2] = 1.0f;
        }
    const test::PrimaryInput in = synthetic(depth, normal);
    for (const std::string& params : every_variant(R"(, "radius_m": 1.5)")) {
        SCOPED_TRACE(params);
        const Out o = run(params, in);
        double far_mean = 0;
        for (uint32_t y = 0; y < h; ++y) {
            for (uint32_t x = 0; x < edge; ++x)
                ASSERT_GE(o.ao.at(x, y)[0], 1.0f - 1.0f / 1024) << "halo at " << x << "," << y;
            far_mean += o.ao.at(edge, y)[0] / double(h);
        }
        EXPECT_LT(far_mean, 0.9) << "the step does not occlude the far side";
    }
}

// The hard case of a lone convex object (issue 15): nothing can occlude any point of a lone
// sphere, so AO must be 1 within 0.05 everywhere on it, silhouette included, in every
// method / resolution / filter combination. The ray-traced truth says the same (>= 0.95:
// its facets), which the test checks first so the scene cannot drift into one with
// occlusion. Before the fix the horizon method gave 0.917 at the silhouette (issue 15).
TEST_F(Ssao, LoneConvexObjectIsOpenEverywhere) {
    const scene::Scene s = test::lone_sphere_scene();
    const uint32_t w = 96, h = 64;
    const Truth t = truth(s, w, h);
    const test::PrimaryInput in = test::primary_input(t.primary, t.camera);
    size_t surface = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x)
            if (t.primary.depth.at(x, y)[0] < 1e9f) {
                ++surface;
                ASSERT_GE(t.ao.at(x, y)[0], 0.95f) << "truth at " << x << "," << y;
            }
    ASSERT_GT(surface, 1000u);
    for (const std::string& params : every_variant()) {
        SCOPED_TRACE(params);
        const Out o = run(params, in);
        float lowest = 1.0f;
        uint32_t lx = 0, ly = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x)
                if (o.ao.at(x, y)[0] < lowest) lowest = o.ao.at(x, y)[0], lx = x, ly = y;
        std::printf("[ssao] lone sphere {%s}: lowest AO %.4f at %u,%u\n", params.c_str(), lowest,
                    lx, ly);
        EXPECT_GE(lowest, 0.95f) << "at " << lx << "," << ly;
    }
}

// Blotches and silhouette steps (issue 15) on a sphere partly behind a nearer box, beside a
// second box, on a floor, against the ray tracer (support/ssao_scenes.h ao_structure: the
// error blurred by sigma 2 px, and the error on the pixels beside a depth discontinuity).
// Wrong answers set the scale: the best constant (no structure at all: fails the blotch
// and edge gates by construction, ratio 1) and an estimate made blocky at half resolution
// (2x2 blocks of its top-left pixel: the stepped silhouette). Measured (128x72): constant
// blotch 0.164, edge 0.213; the truth itself made blocky: edge 0.082 (blotch 0.013).
// Horizon 4x8 at full resolution: blotch 0.036, edge 0.090, its own output made blocky
// 0.107 (ratio 0.84). The defaults (half resolution): blotch 0.040, edge 0.099, made
// blocky 0.102 (ratio 0.97): their silhouette IS stepped (the joint bilateral upsample
// keeps the half-resolution texel's value across the silhouette), so the blocky gate is
// asserted for full resolution only and the defaults' ratio is printed (issue 15, open).
constexpr double kBeatBlockyEdge = 0.92;

TEST_F(Ssao, NoBlotchesOrSteppedSilhouettesAgainstTheRayTracer) {
    const scene::Scene s = test::occluded_sphere_scene();
    const uint32_t w = 128, h = 72;
    const Truth t = truth(s, w, h);
    const test::PrimaryInput in = test::primary_input(t.primary, t.camera);
    const test::AoError flat = test::best_constant_error(t.ao, t.primary.depth);
    double mean = 0;
    size_t n = 0;
    for (size_t i = 0; i < t.ao.pixel_count(); ++i)
        if (t.primary.depth.data[i] < 1e9f) mean += t.ao.data[i], ++n;
    const Image constant(w, h, 1, float(mean / double(n)));
    const test::AoStructure c = test::ao_structure(constant, t.ao, t.primary.depth);
    const test::AoStructure b = test::ao_structure(test::blocky(t.ao), t.ao, t.primary.depth);
    std::printf("[ssao] occluded sphere: constant blotch %.4f edge %.4f; blocky truth blotch "
                "%.4f edge %.4f (%zu edge pixels); best constant rmse %.4f\n",
                c.blotch, c.edge, b.blotch, b.edge, b.edge_pixels, flat.rmse);
    ASSERT_GT(b.edge_pixels, 200u);
    // The measure sees steps: the truth made blocky is far from the truth at the edges.
    EXPECT_GT(b.edge, 0.05);
    const std::pair<std::string, bool> variants[] = {
        {"", false},
        {R"("method": "horizon", "samples": 4, "steps": 8, "resolution": "full")", true}};
    for (const auto& [params, full_resolution] : variants) {
        SCOPED_TRACE(params);
        const Out o = run(params, in);
        const test::AoStructure m = test::ao_structure(o.ao, t.ao, t.primary.depth);
        const test::AoError e = test::ao_error(o.ao, t.ao, t.primary.depth);
        const test::AoStructure mb = test::ao_structure(test::blocky(o.ao), t.ao, t.primary.depth);
        std::printf("[ssao] occluded sphere {%s}: blotch %.4f edge %.4f rmse %.4f; its own "
                    "output made blocky: edge %.4f\n",
                    params.c_str(), m.blotch, m.edge, e.rmse, mb.edge);
        // AG_SSAO_DUMP=dir: truth | estimate | |error| x 4, side by side, x3.
        if (const char* dump = std::getenv("AG_SSAO_DUMP")) {
            const uint32_t k = 3;
            Image sheet(3 * w * k, h * k, 3);
            for (uint32_t y = 0; y < sheet.height; ++y)
                for (uint32_t x = 0; x < sheet.width; ++x) {
                    const uint32_t sx = (x / k) % w, sy = y / k, tile = x / (w * k);
                    const float a = t.ao.at(sx, sy)[0], g = o.ao.at(sx, sy)[0];
                    const float v = tile == 0   ? a
                                    : tile == 1 ? g
                                                : std::min(1.0f, 4 * std::fabs(g - a));
                    for (int ch = 0; ch < 3; ++ch)
                        sheet.at(x, y)[ch] = v;
                }
            write_png(std::string(dump) + "/occluded_sphere" +
                          (full_resolution ? "_full" : "_defaults") + ".png",
                      sheet);
        }
        EXPECT_LT(m.blotch, kBeatWrongBlotch * c.blotch) << "vs a constant";
        EXPECT_LT(m.edge, kBeatWrongEdge * c.edge) << "vs a constant";
        if (full_resolution) {
            EXPECT_LT(m.edge, kBeatBlockyEdge * mb.edge) << "vs itself, blocky";
        }
    }
}

// Issue 25: a lone sphere against the sky at a realistic size (480x270), half resolution,
// framed so its silhouette runs diagonally across the pixel grid at every angle (5 pixels
// at AO 0.000-0.047 on a path tracer's frame). Truth: AO = 1 (a convex object occludes
// none of its points; the ray tracer gives >= 0.95, its facets,
// LoneConvexObjectIsOpenEverywhere). Metrics: the lowest AO over the sphere's pixels
// (bound 0.95, the truth's own floor), and at the silhouette pixels (a sky 4-neighbour)
// the largest drop below the full-resolution estimate of the same settings (bound 0.05:
// what the upsample may add); sky pixels exactly 1. Framings: centred, sub-pixel shifts
// at odd sizes, and the sphere cut by the image border. The dot found here (245x139: AO
// 0.0006 at one rim pixel, at full resolution too) was the estimator's: an interpolated
// normal just past edge-on was negated into the sphere (shaders/include/ssao.glsl).
// Measured now: lowest 0.985-0.998, drop <= 0.015.
TEST_F(Ssao, LoneSphereSilhouetteHasNoDarkDotsAtHalfResolution) {
    struct Framing {
        const char* name;
        uint32_t w, h;
        float x, y, z; // the sphere's centre (r 1 m) in view space
    };
    const Framing framings[] = {{"centred", 480, 270, 0.0f, 0.0f, -4.0f},
                                {"481x271, shifted", 481, 271, 0.613f, -0.217f, -5.3f},
                                {"at the border", 480, 270, -2.9f, 0.731f, -4.5f},
                                {"245x139, near", 245, 139, 0.0371f, 0.0113f, -2.6f}};
    for (const Framing& f : framings) {
        SCOPED_TRACE(f.name);
        test::Builder b;
        b.sphere({f.x, f.y, f.z}, 1.0f, 96, 48, b.material({0.7f, 0.7f, 0.7f}));
        b.s.ambient = {0.3f, 0.3f, 0.35f};
        b.s.camera = test::look_at({0, 0, 0}, {0, 0, -1}, 0.8);
        const rt::Tracer tracer(b.s);
        rt::RenderOptions o;
        o.width = f.w;
        o.height = f.h;
        const rt::PrimaryImages prim = rt::render_primary(tracer, b.s.camera, o);
        const test::PrimaryInput in = test::primary_input(prim, b.s.camera);
        for (const char* filter : {"true", "false"}) {
            SCOPED_TRACE(filter);
            const std::string common = std::string(R"("filter": )") + filter;
            const Image half = run(common, in).ao;
            const Image full = run(common + R"(, "resolution": "full")", in).ao;
            float lowest = 1.0f, worst_drop = 0.0f;
            uint32_t lx = 0, ly = 0, sil = 0;
            for (uint32_t y = 0; y < f.h; ++y)
                for (uint32_t x = 0; x < f.w; ++x) {
                    const float a = half.at(x, y)[0];
                    if (!(prim.depth.at(x, y)[0] < 1e9f)) {
                        ASSERT_EQ(a, 1.0f) << "sky at " << x << "," << y;
                        continue;
                    }
                    if (a < lowest) lowest = a, lx = x, ly = y;
                    bool edge = false;
                    for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                        const int nx = int(x) + dx, ny = int(y) + dy;
                        if (nx >= 0 && ny >= 0 && nx < int(f.w) && ny < int(f.h))
                            edge |= !(prim.depth.at(uint32_t(nx), uint32_t(ny))[0] < 1e9f);
                    }
                    if (!edge) continue;
                    ++sil;
                    worst_drop = std::max(worst_drop, full.at(x, y)[0] - a);
                }
            std::printf("[ssao] lone sphere %s filter %s: lowest AO %.4f at %u,%u; %u silhouette "
                        "pixels, worst drop below full resolution %.4f\n",
                        f.name, filter, lowest, lx, ly, sil, worst_drop);
            EXPECT_GT(sil, 100u);
            EXPECT_GE(lowest, 0.95f) << "at " << lx << "," << ly;
            EXPECT_LE(worst_drop, 0.05f);
        }
    }
}

// The defaults against the ray-traced AO (render_ao: cosine-weighted rays capped at the
// radius, 1 m, 256 rays: its noise, <= 0.031 per pixel, averages out of both measures) on
// the demo scene and two of support/ssao_scenes.h at 240x135: the Pearson correlation and
// the mean absolute error over the pixels that hit geometry (issue 25's measures; its goal,
// correlation >= 0.95 and MAE <= 0.025, is open for a single frame; test_ssao_temporal.cpp
// has the temporal path's). Measured (defaults | 12 steps): demo 0.897 / 0.0328 | 0.892 /
// 0.0333, corner 0.962 / 0.0219 | 0.971 / 0.0160, occluded sphere 0.959 / 0.0300 | 0.956 /
// 0.0255. The error was mostly a bias towards open (+0.016 to +0.023 before the horizon took
// the point where the surface leaves the radius, shaders/ssao.comp crossing_cos: corner
// 0.956 / 0.027, demo 0.897 / 0.034); now +0.012 to +0.017, and -0.003 to +0.008 with 12
// steps: sparse steps still miss occluders between them. A dense 8 x 32 estimate at full
// resolution without the filter measures demo 0.915 / 0.030, corner 0.974 / 0.013, occluded
// sphere 0.944 / 0.029 (bias -0.014: the heightfield's thickness): what is left is the
// screen-space model's. Tried without gain: bias_m 0, 6 slices, a per-slice step jitter.
constexpr double kRegressionGuardCorrelation[] = {0.88, 0.94, 0.94};
// MAE guards ~10 % above the measures (0.0328, 0.0219, 0.0300); without the radius crossing
// the corner measured 0.0274, over its guard.
constexpr double kRegressionGuardMae[] = {0.036, 0.024, 0.033};

TEST_F(Ssao, DefaultsCorrelateWithRayTracedAo) {
    const scene::Scene scenes[] = {scene::demo_scene(), test::corner_scene(),
                                   test::occluded_sphere_scene()};
    for (int k = 0; k < 3; ++k) {
        const scene::Scene& s = scenes[k];
        SCOPED_TRACE(s.name);
        const Truth t = truth(s, 240, 135);
        const test::PrimaryInput in = test::primary_input(t.primary, t.camera);
        test::AoAgreement a[2];
        const char* params[] = {"", R"("steps": 12)"};
        for (int m = 0; m < 2; ++m) {
            const Image ao = run(params[m], in).ao;
            a[m] = test::ao_agreement(ao, t.ao, t.primary.depth);
            std::printf("[ssao] %s {%s}: correlation %.4f, MAE %.4f, bias %+.4f\n", s.name.c_str(),
                        params[m], a[m].correlation, a[m].mae, a[m].bias);
        }
        EXPECT_GT(a[0].correlation, kRegressionGuardCorrelation[k]) << "regression guard";
        EXPECT_LT(a[0].mae, kRegressionGuardMae[k]) << "regression guard";
        // The bias towards open is the steps' (the claim above): more of them, less bias.
        EXPECT_LT(std::fabs(a[1].bias), std::fabs(a[0].bias));
    }
}

// A flat floor from 1.5 m out to the horizon (the camera 1.6 m above it, looking level), at
// 960x540: an open plane, so the truth is AO 1 at every pixel. The guide holds the depth in
// fp16 (passes/ssao.h: 11 significant bits, up to 2 cm at 40 m, where bias_m is 1 cm): a
// horizon sample rounded up would occlude an open floor. It does not, because each sample
// is read on its own pixel's tangent plane, and the rounding moves that plane's point along
// its ray, which meets a far floor at a grazing angle: off the plane by 0.05 % of the
// camera's height, under a millimetre. Measured (fp16 guide | the former fp32): lowest
// 0.9985 | 0.9990, mean 0.99938 | 0.99940 (the defaults); 0.9976 | 0.9990, 0.99976 |
// 0.99991 (the temporal path, `on`); with the depth truncated to 7 significant bits the
// lowest is 0.46. Bound: every floor pixel >= 0.99 and the mean >= 0.999.
TEST_F(Ssao, AFarOpenFloorStaysOpenWithTheHalfFloatGuide) {
    const uint32_t w = 960, h = 540;
    const double tan_half = std::tan(1.0472 / 2.0), height = 1.6;
    Image depth(w, h, 1, 1e10f), normal(w, h, 4, 0.0f);
    size_t floor = 0;
    for (uint32_t y = 0; y < h; ++y) {
        const double down = ((y + 0.5) / h * 2.0 - 1.0) * tan_half; // the ray's -y slope
        if (down <= 0.0) continue;
        for (uint32_t x = 0; x < w; ++x) {
            depth.at(x, y)[0] = float(height / down);
            normal.at(x, y)[1] = 1.0f;
            ++floor;
        }
    }
    const test::PrimaryInput in = synthetic(depth, normal);
    for (const char* params : {"", R"("temporal": "on")"}) {
        SCOPED_TRACE(params);
        const Out o = run(params, in);
        double lowest = 1.0, sum = 0.0;
        uint32_t lx = 0, ly = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                if (!(depth.at(x, y)[0] < 1e9f)) continue;
                const double a = o.ao.at(x, y)[0];
                sum += a;
                if (a < lowest) lowest = a, lx = x, ly = y;
            }
        std::printf("[ssao] far floor {%s}: lowest AO %.4f at %u,%u (depth %.1f m), mean %.5f\n",
                    params, lowest, lx, ly, double(depth.at(lx, ly)[0]), sum / double(floor));
        EXPECT_GE(lowest, 0.99) << "at " << lx << "," << ly;
        EXPECT_GE(sum / double(floor), 0.999);
    }
}
