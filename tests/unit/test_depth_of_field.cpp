// depth_of_field: the CoC against the ray tracer's thin-lens model, both methods against
// its thin-lens render (silhouettes and interiors apart), and the hard cases: the sky,
// focus at the pixel's depth, tiny and odd sizes, no bleeding of a sharp foreground with
// the gather method, a flat field, and the optional node on a frame without depth.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/io/png.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "support/dof_reference.h"
#include "support/raytracer.h"
#include "support/screen_space.h"
#include "support/test_scenes.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <utility>
#include <vector>

using namespace ag;

namespace {

std::string graph_json(const std::string& params, bool optional = false) {
    return R"({"version": "1.0", "passes": [{"id": "fx", "type": "depth_of_field",)" +
           std::string(optional ? R"("optional": true,)" : "") +
           R"("inputs": {"color": "scene.color", "depth": "scene.depth"}, "params": )" + params +
           R"(}], "outputs": {"color": "fx.color", "in": "scene.color")" +
           std::string(optional ? "" : R"(, "coc": "fx.coc")") + "}}";
}

using dofref::corner_scene;
using dofref::derived_focal_mm;

struct Lens {
    double focal_mm, f_stop, focus_m;
    std::string params(const std::string& method, double max_coc = 64) const {
        return R"({"method": ")" + method + R"(", "focal_length_mm": )" + std::to_string(focal_mm) +
               R"(, "f_stop": )" + std::to_string(f_stop) + R"(, "focus_distance_m": )" +
               std::to_string(focus_m) + R"(, "max_coc_px": )" + std::to_string(max_coc) + "}";
    }
    rt::ThinLensSettings settings(uint32_t samples) const {
        rt::ThinLensSettings s;
        s.samples = samples;
        s.focal_length_mm = focal_mm;
        s.f_stop = f_stop;
        s.focus_distance_m = focus_m;
        return s;
    }
};

// fp16 rounds toward zero on lavapipe: 2^-10 relative per store; the gather's colour
// passes through three stores (half, fields, output) plus the bilinear weights.
constexpr float kHalfStore = 1.0f / 1024.0f;

class DepthOfField : public test::VulkanTest {
  protected:
    struct Out {
        Image color, coc, input;
        std::vector<std::string> notes;
    };
    Out run(const std::string& params, const config::SceneInfo& info, const FrameInputs& in,
            bool optional = false) {
        Pipeline p(*ctx, *shaders, config::parse(graph_json(params, optional), "dof-test"), info);
        p.run(in);
        Out o{p.output("color"), {}, p.output("in"), p.notes()};
        bool has_coc = false;
        for (auto& [name, id] : p.outputs())
            has_coc |= name == "coc";
        if (has_coc) o.coc = p.output("coc");
        return o;
    }
    // A synthetic frame: colour and depth given, a camera of yfov 0.8.
    static config::SceneInfo frame_info(uint32_t w, uint32_t h) {
        config::SceneInfo info;
        info.width = w;
        info.height = h;
        info.slots = {"color", "depth"};
        scene::Camera cam;
        cam.yfov = 0.8f;
        info.camera = cam;
        return info;
    }
};

Image random_color(uint32_t w, uint32_t h, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 4.0f);
    Image c(w, h, 4, 1.0f);
    for (size_t i = 0; i < c.pixel_count(); ++i)
        for (int k = 0; k < 3; ++k)
            c.data[i * 4 + k] = u(rng);
    return c;
}

} // namespace

// The debug output is the ray tracer's coc_diameter_px exactly (up to fp32), signed, for
// every pixel of a ray-traced depth image, the sky included (its limit at infinite depth).
// (Seen to fail, with the lens test below, when the pass took pixels per tangent from the
// image width instead of its height.)
TEST_F(DepthOfField, CocMatchesTheThinLensModel) {
    const scene::Scene s = corner_scene();
    const uint32_t w = 96, h = 64;
    rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    const rt::PrimaryImages prim = rt::render_primary(tracer, s.camera, o);
    const Lens lens{50.0, 0.5, 3.2};
    const test::PrimaryInput in = test::primary_input(prim, s.camera, false);
    const Out out = run(lens.params("gather", 256), in.info, in.frame);
    const rt::ThinLens tl = rt::resolve_lens(s.camera, lens.settings(1));
    const rt::CameraModel cam(s.camera, w, h);
    size_t near = 0, far = 0, sky = 0;
    double worst = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const double z = prim.depth.at(x, y)[0];
            const double want =
                std::copysign(rt::coc_diameter_px(tl, cam, z), z < lens.focus_m ? -1.0 : 1.0);
            const double got = out.coc.at(x, y)[0];
            // fp32: the push constants and 1/z are rounded (~1e-7 relative each), and
            // 1/focus - 1/z cancels near the focus: 1e-5 of the sky's CoC bounds both.
            const double tol = 1e-5 * rt::coc_diameter_px(tl, cam, rt::kSkyDepth);
            worst = std::max(worst, std::fabs(got - want));
            ASSERT_NEAR(got, want, tol) << "pixel " << x << "," << y << " depth " << z;
            (z >= rt::kSkyDepth ? sky : z < lens.focus_m ? near : far)++;
        }
    // The scene puts pixels on every side of the focus.
    EXPECT_GT(near, 100u);
    EXPECT_GT(far, 100u);
    EXPECT_GT(sky, 10u);
    // The cap: |CoC| = min(|CoC|, max_coc_px).
    const Out capped = run(lens.params("gather", 3), in.info, in.frame);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x)
            ASSERT_NEAR(capped.coc.at(x, y)[0], std::clamp(out.coc.at(x, y)[0], -3.0f, 3.0f),
                        1e-6f);
}

// Lens values: the pass's params override the camera's; absent from both, the focal length
// comes from a 36 mm sensor and the field of view, and a missing f-stop is a clear error.
TEST_F(DepthOfField, LensValuesComeFromTheParamsThenTheCamera) {
    const uint32_t w = 32, h = 18;
    config::SceneInfo info = frame_info(w, h);
    info.camera->f_stop = 2.0f;
    info.camera->focus_distance_m = 4.0f;
    FrameInputs in;
    in.color = Image(w, h, 4, 1.0f);
    in.depth = Image(w, h, 1, 1e10f);
    const rt::CameraModel cam(*info.camera, w, h);
    auto sky_coc = [&](double focal, double f_stop, double focus) {
        return rt::coc_diameter_px({focal, f_stop, focus}, cam, rt::kSkyDepth);
    };
    // All from the camera; focal length from the default sensor.
    const double focal = derived_focal_mm(*info.camera, w, h);
    EXPECT_NEAR(run(R"({"max_coc_px": 256})", info, in).coc.at(0, 0)[0], sky_coc(focal, 2.0, 4.0),
                1e-5 * sky_coc(focal, 2.0, 4.0));
    // A sensor width on the camera changes the derived focal length; a focal length on
    // the camera wins over it; the pass's params win over the camera.
    info.camera->sensor_width_mm = 24.0f;
    EXPECT_NEAR(run(R"({"max_coc_px": 256})", info, in).coc.at(0, 0)[0],
                sky_coc(focal * 24 / 36, 2.0, 4.0), 1e-5 * sky_coc(focal, 2.0, 4.0));
    info.camera->focal_length_mm = 85.0f;
    EXPECT_NEAR(run(R"({"max_coc_px": 256})", info, in).coc.at(0, 0)[0], sky_coc(85, 2.0, 4.0),
                1e-5 * sky_coc(85, 2.0, 4.0));
    EXPECT_NEAR(run(R"({"max_coc_px": 256, "f_stop": 8, "focus_distance_m": 2,
                        "focal_length_mm": 50})",
                    info, in)
                    .coc.at(0, 0)[0],
                sky_coc(50, 8.0, 2.0), 1e-5 * sky_coc(50, 8.0, 2.0));
    info.camera->f_stop.reset();
    try {
        run("{}", info, in);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_EQ(std::string(e.what()), "pass 'fx' (depth_of_field): f_stop is set neither in "
                                         "the pass's params nor on the scene camera");
    }
    // No camera at all: the frame's camera is needed, said so.
    info.camera.reset();
    EXPECT_THROW(run(R"({"f_stop": 2, "focus_distance_m": 3})", info, in), Error);
}

// The sky (1e10, +Inf, NaN, 0, negative depth) is the far field: the largest CoC (capped),
// and the output stays finite; a far-blurred frame still averages its colours.
TEST_F(DepthOfField, SkyIsTheFarFieldAndStaysFinite) {
    const uint32_t w = 40, h = 30;
    const float kinds[] = {1e10f, std::numeric_limits<float>::infinity(),
                           std::numeric_limits<float>::quiet_NaN(), 0.0f, -3.0f};
    FrameInputs in;
    in.color = random_color(w, h, 7);
    in.depth = Image(w, h, 1);
    for (uint32_t i = 0; i < w * h; ++i)
        in.depth->data[i] = kinds[i % 5];
    for (const char* method : {"blend", "gather"}) {
        SCOPED_TRACE(method);
        const Out out = run(std::string(R"({"method": ")") + method +
                                R"(", "f_stop": 0.1, "focal_length_mm": 50, "focus_distance_m": 2,
                                 "max_coc_px": 6})",
                            frame_info(w, h), in);
        double mean_in = 0, mean_out = 0;
        for (uint32_t i = 0; i < w * h; ++i) {
            ASSERT_EQ(out.coc.data[i], 6.0f) << "pixel " << i; // the cap: far, positive
            for (int c = 0; c < 3; ++c) {
                ASSERT_TRUE(std::isfinite(out.color.data[i * 4 + c])) << "pixel " << i;
                mean_in += in.color.data[i * 4 + c];
                mean_out += out.color.data[i * 4 + c];
            }
        }
        // Blurred, not black or dropped: the mean moves by borders and rounding only
        // (uniform noise in [0, 4] has mean 2; 3 % allows the clamped borders).
        EXPECT_NEAR(mean_out / mean_in, 1.0, 0.03);
    }
}

// Focus exactly at the pixels' depth: CoC 0 everywhere, the input comes back (within one
// fp16 store), at 1x1, odd and ordinary sizes.
TEST_F(DepthOfField, FocusAtThePixelDepthGivesTheInputBack) {
    for (auto [w, h] : {std::pair{1u, 1u}, {3u, 7u}, {37u, 23u}, {64u, 64u}})
        for (const char* method : {"blend", "gather"}) {
            SCOPED_TRACE(std::string(method) + " " + std::to_string(w) + "x" + std::to_string(h));
            FrameInputs in;
            in.color = random_color(w, h, w * 31 + h);
            in.depth = Image(w, h, 1, 3.25f);
            const Out out = run(std::string(R"({"method": ")") + method +
                                    R"(", "f_stop": 1.4, "focal_length_mm": 50,
                                     "focus_distance_m": 3.25})",
                                frame_info(w, h), in);
            ASSERT_EQ(out.color.width, w);
            ASSERT_EQ(out.color.height, h);
            for (size_t i = 0; i < in.color.pixel_count(); ++i) {
                ASSERT_EQ(out.coc.data[i], 0.0f);
                for (int c = 0; c < 3; ++c) {
                    const float a = in.color.data[i * 4 + c], b = out.color.data[i * 4 + c];
                    ASSERT_NEAR(b, a, a * kHalfStore + 1e-6f) << "pixel " << i;
                }
            }
        }
}

// max_coc_px 0 turns the blur off whatever the depths: the input comes back.
TEST_F(DepthOfField, ZeroMaxCocIsTheIdentity) {
    const uint32_t w = 29, h = 17;
    FrameInputs in;
    in.color = random_color(w, h, 11);
    in.depth = Image(w, h, 1);
    for (uint32_t i = 0; i < w * h; ++i)
        in.depth->data[i] = i % 7 == 0 ? 1e10f : 0.5f + 0.37f * float(i % 23);
    for (const char* method : {"blend", "gather"}) {
        SCOPED_TRACE(method);
        const Out out = run(std::string(R"({"method": ")") + method +
                                R"(", "f_stop": 0.2, "focal_length_mm": 50,
                                 "focus_distance_m": 2, "max_coc_px": 0})",
                            frame_info(w, h), in);
        for (size_t i = 0; i < in.color.pixel_count(); ++i) {
            ASSERT_EQ(out.coc.data[i], 0.0f);
            for (int c = 0; c < 3; ++c) {
                const float a = in.color.data[i * 4 + c], b = out.color.data[i * 4 + c];
                ASSERT_NEAR(b, a, a * kHalfStore + 1e-6f) << "pixel " << i;
            }
        }
    }
}

// A flat colour stays flat whatever the depths: every field is normalised, and the near
// field's colour and coverage are built from the same weights.
TEST_F(DepthOfField, FlatColourStaysFlat) {
    for (auto [w, h] : {std::pair{1u, 1u}, {5u, 3u}, {61u, 47u}})
        for (const char* method : {"blend", "gather"}) {
            SCOPED_TRACE(std::string(method) + " " + std::to_string(w) + "x" + std::to_string(h));
            std::mt19937 rng(w + h);
            std::uniform_real_distribution<float> u(0.3f, 12.0f);
            FrameInputs in;
            in.color = Image(w, h, 4, 1.0f);
            for (size_t i = 0; i < in.color.pixel_count(); ++i) {
                in.color.data[i * 4 + 0] = 0.7f;
                in.color.data[i * 4 + 1] = 2.5f;
                in.color.data[i * 4 + 2] = 0.05f;
            }
            in.depth = Image(w, h, 1);
            for (float& d : in.depth->data)
                d = u(rng) > 11.0f ? 1e10f : u(rng);
            const Out out = run(std::string(R"({"method": ")") + method +
                                    R"(", "f_stop": 0.7, "focal_length_mm": 50,
                                     "focus_distance_m": 2, "max_coc_px": 16})",
                                frame_info(w, h), in);
            for (size_t i = 0; i < in.color.pixel_count(); ++i)
                for (int c = 0; c < 3; ++c) {
                    const float a = in.color.data[i * 4 + c], b = out.color.data[i * 4 + c];
                    // Three fp16 stores of the colour, each up to 2^-10 low; sums of weights
                    // near 1 in fp32 add far less.
                    ASSERT_NEAR(b, a, 4 * kHalfStore * a) << "pixel " << i << " channel " << c;
                }
        }
}

namespace {

struct Error2 {
    double rmse = 0, max = 0;
};

// RMSE and max over rgb of the pixels where mask > 0.5 (all without a mask).
Error2 error_of(const Image& got, const Image& want, const Image* mask = nullptr) {
    double se = 0, worst = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < want.height; ++y)
        for (uint32_t x = 0; x < want.width; ++x) {
            if (mask && !(mask->at(x, y)[0] > 0.5f)) continue;
            for (int c = 0; c < 3; ++c) {
                const double d = double(got.at(x, y)[c]) - double(want.at(x, y)[c]);
                se += d * d;
                worst = std::max(worst, std::fabs(d));
                ++n;
            }
        }
    return {n ? std::sqrt(se / double(n)) : 0.0, worst};
}

struct Truth {
    rt::PrimaryImages prim;
    Image thin_lens;
    dofref::Split split;
};

Truth ray_trace(const scene::Scene& s, uint32_t w, uint32_t h, const Lens& lens, uint32_t samples) {
    rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    Truth t;
    t.prim = rt::render_primary(tracer, s.camera, o);
    t.thin_lens = rt::render_thin_lens(tracer, s.camera, o, lens.settings(samples));
    t.split = dofref::split(t.prim.depth, rt::resolve_lens(s.camera, lens.settings(1)),
                            rt::CameraModel(s.camera, w, h));
    return t;
}

} // namespace

// Both methods against the ray-traced thin-lens render of the same camera and lens, with the
// ray tracer's own primary colour and depth as the input, so the error is the method's.
// Each must beat the pinhole input's own error (the "no depth of field" answer) on
// interiors and silhouettes alike, and the gather must beat the blend on silhouettes.
// Measured at 160x90 / 128x96 (RMSE, linear): demo blend 0.074 / 0.011, gather 0.070 /
// 0.010, pinhole 0.079 / 0.013; corner blend 0.076 / 0.020, gather 0.054 / 0.017,
// pinhole 0.109 / 0.026 (silhouettes / interiors). (Gather before issue 25's layer rule in
// the far field's upsample: demo 0.069, corner 0.058.)
// Bounds "measured + 10 %": they catch a change in the figures, they claim no accuracy.
constexpr double kRegressionGuard = 1.1;

TEST_F(DepthOfField, BothMethodsApproachTheThinLensRender) {
    struct Case {
        const char* name;
        scene::Scene s;
        uint32_t w, h;
        Lens lens;
        double bound[2][2]; // measured RMSE: blend, gather x silhouettes, interiors
    };
    const scene::Scene demo = scene::demo_scene();
    const uint32_t dw = 160, dh = 90;
    // The demo camera's own focus and f/2.8 give CoCs under a pixel at this size; a wide
    // aperture (focal / 0.35) makes sky CoC ~ 4.5 px and the near ball ~ 12 px.
    const Lens demo_lens{derived_focal_mm(demo.camera, dw, dh), 0.35,
                         double(*demo.camera.focus_distance_m)};
    const Case cases[] = {{"demo", demo, dw, dh, demo_lens, {{0.0736, 0.0109}, {0.0695, 0.0100}}},
                          {"corner",
                           corner_scene(),
                           128,
                           96,
                           Lens{50.0, 0.25, 3.2},
                           {{0.0755, 0.0202}, {0.0544, 0.0171}}}};
    for (const Case& c : cases) {
        // 144 lens samples: the thin-lens render's own noise (a 12x12 stratified disc) is
        // ~1 % of a contrast, well below the errors compared here.
        const Truth t = ray_trace(c.s, c.w, c.h, c.lens, 144);
        const test::PrimaryInput in = test::primary_input(t.prim, c.s.camera, false);
        const Error2 pin_s = error_of(t.prim.color, t.thin_lens, &t.split.silhouettes);
        if (std::getenv("AG_DOF_NOISE")) {
            rt::Tracer tracer(c.s);
            rt::RenderOptions o;
            o.width = c.w;
            o.height = c.h;
            o.seed = 99;
            const Image other = rt::render_thin_lens(tracer, c.s.camera, o, c.lens.settings(144));
            std::printf("[dof] %s truth noise: silhouettes %.4f interiors %.4f\n", c.name,
                        error_of(other, t.thin_lens, &t.split.silhouettes).rmse / std::sqrt(2.0),
                        error_of(other, t.thin_lens, &t.split.interiors).rmse / std::sqrt(2.0));
        }
        const Error2 pin_i = error_of(t.prim.color, t.thin_lens, &t.split.interiors);
        Error2 sil[2], inr[2];
        Image shown[2];
        const char* methods[] = {"blend", "gather"};
        for (int m = 0; m < 2; ++m) {
            const Out out = run(c.lens.params(methods[m], 24), in.info, in.frame);
            sil[m] = error_of(out.color, t.thin_lens, &t.split.silhouettes);
            shown[m] = out.color;
            inr[m] = error_of(out.color, t.thin_lens, &t.split.interiors);
            std::printf("[dof] %s %s: silhouettes rmse %.4f max %.3f, interiors rmse %.4f max "
                        "%.3f (pinhole: %.4f / %.4f)\n",
                        c.name, methods[m], sil[m].rmse, sil[m].max, inr[m].rmse, inr[m].max,
                        pin_s.rmse, pin_i.rmse);
        }
        // AG_DOF_DUMP=dir: a 2x2 sheet (pinhole | thin lens / blend | gather), gamma 2.2, x3.
        if (const char* dump = std::getenv("AG_DOF_DUMP")) {
            const Image* tiles[4] = {&t.prim.color, &t.thin_lens, &shown[0], &shown[1]};
            const uint32_t k = 3;
            Image sheet(2 * c.w * k, 2 * c.h * k, 3);
            for (uint32_t y = 0; y < sheet.height; ++y)
                for (uint32_t x = 0; x < sheet.width; ++x) {
                    const Image& src = *tiles[(y / (c.h * k)) * 2 + x / (c.w * k)];
                    const float* v = src.at((x / k) % c.w, (y / k) % c.h);
                    for (int ch = 0; ch < 3; ++ch)
                        sheet.at(x, y)[ch] = std::pow(std::clamp(v[ch], 0.0f, 1.0f), 1 / 2.2f);
                }
            write_png(std::string(dump) + "/" + c.name + ".png", sheet);
            // Error maps: |gather - truth| x 4 (grey), interiors only in red.
            Image err(c.w * k, c.h * 2 * k, 3);
            for (uint32_t y = 0; y < err.height; ++y)
                for (uint32_t x = 0; x < err.width; ++x) {
                    const uint32_t sx = x / k, sy = (y / k) % c.h;
                    const Image& got = shown[y / (c.h * k)];
                    double e = 0;
                    for (int ch = 0; ch < 3; ++ch)
                        e = std::max(
                            e, std::fabs(double(got.at(sx, sy)[ch]) - t.thin_lens.at(sx, sy)[ch]));
                    const bool inside = t.split.interiors.at(sx, sy)[0] > 0.5f;
                    err.at(x, y)[0] = float(std::min(1.0, 4 * e));
                    err.at(x, y)[1] = err.at(x, y)[2] = inside ? 0.0f : float(std::min(1.0, 4 * e));
                }
            write_png(std::string(dump) + "/" + c.name + "_error.png", err);
        }
        SCOPED_TRACE(c.name);
        for (int m = 0; m < 2; ++m) {
            // Blurring by the CoC must beat leaving the pinhole image alone, on both sets
            // (the truth's own noise, from a second seed, is 0.003 / 0.001 RMSE).
            EXPECT_LT(sil[m].rmse, 0.95 * pin_s.rmse) << methods[m];
            EXPECT_LT(inr[m].rmse, 0.95 * pin_i.rmse) << methods[m];
            // Regression guards, not accuracy claims: the figures measured when the
            // thresholds were set (blend / gather, silhouettes / interiors), plus 10 %. The
            // accuracy claim is the pinhole comparison above (truth: the thin-lens render).
            EXPECT_LT(sil[m].rmse, kRegressionGuard * c.bound[m][0])
                << methods[m] << " (regression guard)";
            EXPECT_LT(inr[m].rmse, kRegressionGuard * c.bound[m][1])
                << methods[m] << " (regression guard)";
        }
        // The point of the gather: better at silhouettes, and no worse inside.
        EXPECT_LT(sil[1].rmse, sil[0].rmse);
        EXPECT_LE(inr[1].rmse, inr[0].rmse);
    }
}

// A sharp (in-focus) bright square in front of a dark, strongly blurred background: the
// thin lens keeps the background next to the edge dark (every lens ray through a focus-plane
// point beside the square misses it). The gather must too; the blend method bleeds the
// square into it, which shows the measurement can fail.
TEST_F(DepthOfField, GatherDoesNotBleedSharpForegroundIntoTheBackground) {
    test::Builder b;
    const int dark = b.material({0, 0, 0}, {0.1f, 0.12f, 0.15f});
    const int bright = b.material({0, 0, 0}, {4.0f, 3.5f, 3.0f});
    b.quad({-30, -30, -20}, {30, -30, -20}, {30, 30, -20}, {-30, 30, -20}, dark);
    b.quad({-3, -1, -3}, {0, -1, -3}, {0, 1, -3}, {-3, 1, -3}, bright);
    b.s.camera = test::look_at({0, 0, 0}, {0, 0, -1}, 0.8);
    const uint32_t w = 96, h = 64;
    const Lens lens{50.0, 0.1, 3.0}; // background CoC ~ 10.7 px, the square's 0
    const Truth t = ray_trace(b.s, w, h, lens, 64);
    const test::PrimaryInput in = test::primary_input(t.prim, b.s.camera, false);
    // The band of background pixels right of the square's edge, as wide as the
    // background's CoC radius, on the rows the square spans.
    const rt::CameraModel cam(b.s.camera, w, h);
    const double r_bg =
        0.5 * rt::coc_diameter_px(rt::resolve_lens(b.s.camera, lens.settings(1)), cam, 20.0);
    Image band(w, h, 1, 0.0f);
    size_t n = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 1; x < w; ++x)
            if (t.prim.depth.at(x, y)[0] > 10 && t.prim.depth.at(x - 1, y)[0] < 10)
                for (uint32_t k = x; k < std::min<uint32_t>(w, x + uint32_t(r_bg)); ++k)
                    band.at(k, y)[0] = 1.0f, ++n;
    ASSERT_GT(n, 100u);
    // The truth there is the background's own colour: no lens ray meets the square.
    EXPECT_LT(error_of(t.thin_lens, t.prim.color, &band).max, 1e-6);
    const Error2 gather =
        error_of(run(lens.params("gather"), in.info, in.frame).color, t.thin_lens, &band);
    const Error2 blend =
        error_of(run(lens.params("blend"), in.info, in.frame).color, t.thin_lens, &band);
    std::printf("[dof] bleed band (%zu px, %.1f px wide): gather max %.4f, blend max %.4f\n", n,
                r_bg, gather.max, blend.max);
    // Gather: the background's colour up to fp16 (2^-10 of 0.15 per store, three stores).
    EXPECT_LT(gather.max, 0.002);
    // Blend: blurred copies of the whole frame spread the square (4.0) over the band, by
    // 0.79 when this was written: 150x the gather's bound. (Removing both of the gather's
    // guards, the depth order and the radius clamp, gives 1.54 and fails the check above.)
    EXPECT_GT(blend.max, 0.3);
}

// An optional depth_of_field on a frame without depth is bypassed, the plan says so, and
// the colour flows through unchanged.
TEST_F(DepthOfField, OptionalNodeWithoutDepthIsBypassed) {
    const uint32_t w = 24, h = 16;
    config::SceneInfo info = frame_info(w, h);
    info.slots = {"color"};
    FrameInputs in;
    in.color = random_color(w, h, 3);
    const Out out = run(R"({"f_stop": 2, "focus_distance_m": 3})", info, in, true);
    ASSERT_EQ(out.notes.size(), 1u);
    EXPECT_EQ(out.notes[0], "pass 'fx' bypassed: input 'depth' (scene.depth): the scene "
                            "provides no depth");
    EXPECT_EQ(out.color.data, out.input.data);
    // Not optional: an error naming the pass and the input.
    EXPECT_THROW(run(R"({"f_stop": 2, "focus_distance_m": 3})", info, in, false), Error);
}

// On the rendered G-buffer of the demo scene (its own lens: f/2.8 at the white sphere, the
// default focal length): the CoC follows the rasterised depth, which agrees with the ray
// tracer's, and the output is finite and blurred where the CoC is large.
TEST_F(DepthOfField, RunsOnTheRenderedGBuffer) {
    const scene::Scene s = scene::demo_scene();
    const uint32_t w = 160, h = 90;
    config::SceneInfo info;
    info.width = w;
    info.height = h;
    info.scene = &s;
    info.camera = s.camera;
    for (const char* method : {"blend", "gather"}) {
        SCOPED_TRACE(method);
        const Out out =
            run(std::string(R"({"method": ")") + method + R"(", "f_stop": 0.35})", info, {});
        rt::Tracer tracer(s);
        rt::RenderOptions o;
        o.width = w;
        o.height = h;
        const rt::PrimaryImages prim = rt::render_primary(tracer, s.camera, o);
        rt::ThinLensSettings ls;
        ls.focal_length_mm = derived_focal_mm(s.camera, w, h);
        ls.f_stop = 0.35;
        const rt::ThinLens lens = rt::resolve_lens(s.camera, ls);
        const rt::CameraModel cam(s.camera, w, h);
        size_t agree = 0;
        double changed = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const double want = rt::coc_diameter_px(lens, cam, prim.depth.at(x, y)[0]);
                agree += std::fabs(std::fabs(out.coc.at(x, y)[0]) - want) < 0.05 + 0.01 * want;
                for (int c = 0; c < 3; ++c) {
                    ASSERT_TRUE(std::isfinite(out.color.at(x, y)[c]));
                    changed += std::fabs(out.color.at(x, y)[c] - out.input.at(x, y)[c]);
                }
            }
        // Rasterised and ray-traced depth differ only on silhouette pixels (coverage at
        // the pixel centre): 95 % agree.
        EXPECT_GT(double(agree), 0.95 * w * h);
        EXPECT_GT(changed / (3.0 * w * h), 0.001);
    }
}

namespace {

// The hard case of issue 15: an in-focus HDR highlight (a small emissive sphere at 40x
// white, exactly at the focus distance) in front of a far, strongly blurred background.
// The thin lens keeps it sharp: no lens ray through a point beside it meets it, so the
// background around it is the background's own blur. Measured in two places against the
// ray-traced truth: the energy in a window a few pixels around the highlight (gained or
// lost, relative to the highlight's own energy), and the halo: the largest excess over the
// truth on background pixels outside that window, as far as the background's CoC radius.
TEST_F(DepthOfField, InFocusHighlightStaysSharpWithoutAHalo) {
    test::Builder b;
    // Vertical stripes 1.5 m wide (~4 px at 30 m), so the background's blur differs from
    // its pinhole image and an error near the highlight shows.
    const int dim = b.material({0, 0, 0}, {0.1f, 0.12f, 0.15f});
    const int lit = b.material({0, 0, 0}, {0.4f, 0.45f, 0.5f});
    const int hot = b.material({0, 0, 0}, {40.0f, 40.0f, 40.0f});
    for (int i = -27; i < 27; ++i) {
        const float x0 = 1.5f * float(i), x1 = x0 + 1.5f;
        b.quad({x0, -40, -30}, {x1, -40, -30}, {x1, 40, -30}, {x0, 40, -30}, i % 2 ? dim : lit);
    }
    b.sphere({0.1f, 0.05f, -3.0f}, 0.06f, 24, 12, hot);
    b.s.camera = test::look_at({0, 0, 0}, {0, 0, -1}, 0.8);
    const uint32_t w = 128, h = 96;
    const Lens lens{50.0, 0.1, 3.0};
    const Truth t = ray_trace(b.s, w, h, lens, 64);
    const test::PrimaryInput in = test::primary_input(t.prim, b.s.camera, false);
    // The highlight's pixels, the window (within 3 px of them) and the halo ring beyond.
    const int near_px = 3;
    Image window(w, h, 1, 0.0f), ring(w, h, 1, 0.0f);
    const rt::CameraModel cam(b.s.camera, w, h);
    const double r_bg =
        0.5 * rt::coc_diameter_px(rt::resolve_lens(b.s.camera, lens.settings(1)), cam, 30.0);
    std::vector<std::pair<double, double>> hot_px;
    for (uint32_t v = 0; v < h; ++v)
        for (uint32_t u = 0; u < w; ++u)
            if (t.prim.depth.at(u, v)[0] < 10) hot_px.emplace_back(u, v);
    ASSERT_GT(hot_px.size(), 4u);
    double hot_energy = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            double dmin = 1e9;
            for (auto [u, v] : hot_px)
                dmin = std::min(dmin, std::hypot(u - x, v - y));
            if (dmin <= near_px)
                window.at(x, y)[0] = 1.0f;
            else if (dmin <= r_bg)
                ring.at(x, y)[0] = 1.0f;
            if (dmin == 0) hot_energy += t.prim.color.at(x, y)[0];
        }
    ASSERT_GT(hot_energy, 40.0 * 4);
    auto energy = [&](const Image& img, const Image& mask) {
        double e = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x)
                if (mask.at(x, y)[0] > 0.5f)
                    for (int c = 0; c < 3; ++c)
                        e += img.at(x, y)[c];
        return e / 3.0;
    };
    auto halo = [&](const Image& img) {
        double worst = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x)
                if (ring.at(x, y)[0] > 0.5f)
                    worst = std::max(worst, double(img.at(x, y)[0]) - t.thin_lens.at(x, y)[0]);
        return worst;
    };
    const double truth_window = energy(t.thin_lens, window);
    const double pin_gain = (energy(t.prim.color, window) - truth_window) / hot_energy;
    const Image out = run(lens.params("gather"), in.info, in.frame).color;
    const double gain = (energy(out, window) - truth_window) / hot_energy;
    std::printf("[dof] highlight: window energy %+.2f %% (pinhole %+.2f %%), halo %.4f "
                "(pinhole %.4f), background %.2f, CoC radius %.1f px\n",
                100 * gain, 100 * pin_gain, halo(out), halo(t.prim.color), 0.25, r_bg);
    // The issue's bounds: at most 1 % of the highlight's energy gained or lost near it and
    // no worse than the pinhole image there; the halo well under the pinhole's (whose
    // sharp stripes differ from the blurred truth). Measured: gain +0.01 % (pinhole
    // +0.54 %), halo 0.036 (pinhole 0.183; the truth's 64 lens samples on 0.3-contrast
    // stripes are noisy at that level). 0.05 is a regression guard over the 0.036.
    EXPECT_LE(std::fabs(gain), 0.01);
    EXPECT_LE(std::fabs(gain), std::fabs(pin_gain) + 0.002);
    EXPECT_LT(halo(out), 0.3 * halo(t.prim.color));
    EXPECT_LT(halo(out), 0.05) << "regression guard";
}

} // namespace

// "Beats the pinhole image" at a size where blur radii are realistic (issue 15): the bench's
// demo camera (its focal length derived at 960x540, f/0.5, focused on the white sphere) at
// 480x270, so the CoCs are half the bench's in pixels (sky ~3 px, the near ball ~8 px) and
// max_coc_px 12 is the bench's 24. Truth: the thin-lens render with 64 lens samples (an 8x8
// stratified disc: its noise ~0.005 RMSE, under a tenth of the margins here).
// The claim holds for the gather (the default) on silhouettes and interiors, and for the
// blend on interiors. It does NOT hold for the blend on silhouettes: the blend of blurred
// buffers by the CoC spreads the sharp in-focus foreground into the blurred background and
// cuts the blurred foreground's spill onto it (lecture methods 4/5 have no near/far
// fields); measured below and in docs/performance.md (0.143 vs the pinhole's 0.0976 at
// 960x540). Asserted as measured, so a change either way shows.
TEST_F(DepthOfField, BeatsThePinholeAtARealisticSize) {
    const scene::Scene demo = scene::demo_scene();
    const uint32_t w = 480, h = 270;
    const Lens lens{derived_focal_mm(demo.camera, 960, 540), 0.5,
                    double(*demo.camera.focus_distance_m)};
    const Truth t = ray_trace(demo, w, h, lens, 64);
    const test::PrimaryInput in = test::primary_input(t.prim, demo.camera, false);
    const Error2 pin_s = error_of(t.prim.color, t.thin_lens, &t.split.silhouettes);
    const Error2 pin_i = error_of(t.prim.color, t.thin_lens, &t.split.interiors);
    const char* methods[] = {"blend", "gather"};
    Error2 sil[2], inr[2];
    for (int m = 0; m < 2; ++m) {
        const Out out = run(lens.params(methods[m], 12), in.info, in.frame);
        sil[m] = error_of(out.color, t.thin_lens, &t.split.silhouettes);
        inr[m] = error_of(out.color, t.thin_lens, &t.split.interiors);
        std::printf("[dof] demo 480x270 %s: silhouettes rmse %.4f, interiors rmse %.4f "
                    "(pinhole: %.4f / %.4f)\n",
                    methods[m], sil[m].rmse, inr[m].rmse, pin_s.rmse, pin_i.rmse);
    }
    EXPECT_LT(sil[1].rmse, 0.95 * pin_s.rmse) << "gather, silhouettes";
    EXPECT_LT(inr[1].rmse, 0.95 * pin_i.rmse) << "gather, interiors";
    EXPECT_LT(inr[0].rmse, 0.95 * pin_i.rmse) << "blend, interiors";
    EXPECT_GT(sil[0].rmse, pin_s.rmse) << "blend, silhouettes: the known failure now passes; "
                                          "turn this into the claim";
}

namespace {

// Issue 25's hard case: a 40x-white emissive sphere 0.3 m *behind* the focus plane (its
// CoC under a pixel) in front of a striped background 3 m further back, 35 mm at f/0.35
// focused at 4.6 m, the field of view of a 36 mm sensor. The thin lens keeps the sphere
// sharp: a lens ray through a focus-plane point beside the sphere diverges from it by at
// most its CoC radius (0.3 px) at the sphere's depth. `shift_px` moves the sphere on the
// image (sub-pixel, or to the border) at the case's size.
struct BehindFocusCase {
    const char* name;
    uint32_t w, h;
    double shift_x_px, shift_y_px;
};

constexpr double kFocusM = 4.6, kSphereDepthM = 4.9, kSphereRadiusM = 0.11;

scene::Scene behind_focus_scene(const BehindFocusCase& c, double* centre_px) {
    test::Builder b;
    const int dim = b.material({0, 0, 0}, {0.25f, 0.3f, 0.35f});
    const int lit = b.material({0, 0, 0}, {0.9f, 0.85f, 0.7f});
    const int hot = b.material({0, 0, 0}, {40.0f, 40.0f, 40.0f});
    // Vertical stripes 0.15 m wide (~9 px at 480x270), so the background's 4 px blur
    // differs from its pinhole image everywhere, not only at the sphere.
    const float zb = -float(kSphereDepthM + 3.0);
    for (int i = -40; i < 40; ++i) {
        const float x0 = 0.15f * float(i), x1 = x0 + 0.15f;
        b.quad({x0, -6, zb}, {x1, -6, zb}, {x1, 6, zb}, {x0, 6, zb}, i % 2 ? dim : lit);
    }
    // yfov of a 35 mm lens on a 36 mm-wide sensor at this aspect.
    const double tan_half_y = 18.0 / 35.0 * double(c.h) / double(c.w);
    const double ppt = 0.5 * double(c.h) / tan_half_y;
    const double sx = c.shift_x_px * kSphereDepthM / ppt, sy = -c.shift_y_px * kSphereDepthM / ppt;
    b.sphere({float(sx), float(sy), -float(kSphereDepthM)}, float(kSphereRadiusM), 48, 24, hot);
    b.s.camera = test::look_at({0, 0, 0}, {0, 0, -1}, 2.0 * std::atan(tan_half_y));
    centre_px[0] = 0.5 * c.w + c.shift_x_px;
    centre_px[1] = 0.5 * c.h + c.shift_y_px;
    return b.s;
}

// Mean over rgb of the pixels whose centres lie within [r0, r1) of `centre`.
double ring_mean(const Image& img, const double* centre, double r0, double r1) {
    double sum = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            const double d = std::hypot(x + 0.5 - centre[0], y + 0.5 - centre[1]);
            if (d < r0 || d >= r1) continue;
            for (int k = 0; k < 3; ++k)
                sum += img.at(x, y)[k];
            n += 3;
        }
    return n ? sum / double(n) : 0.0;
}

// Sum over rgb / 3 in the square of side `side` around `centre` (clipped to the image).
double window_energy(const Image& img, const double* centre, double side) {
    double e = 0;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x)
            if (std::fabs(x + 0.5 - centre[0]) < 0.5 * side &&
                std::fabs(y + 0.5 - centre[1]) < 0.5 * side)
                for (int k = 0; k < 3; ++k)
                    e += img.at(x, y)[k] / 3.0;
    return e;
}

} // namespace

// The gather must keep the sphere sharp: a background pixel may take a sample only where
// that sample's own disc reaches it (scatter as gather, Jimenez 2014); before, the half-
// resolution field of the 2x2 blocks the sphere touched was spread over the background by
// the upsample (issue 25: profile at 13 px 2.35 against the truth's 0.69, +4 % energy in a
// 40-px window, whole frame 1.04x the pinhole's error).
TEST_F(DepthOfField, HighlightBehindTheFocusStaysSharp) {
    const Lens lens{35.0, 0.35, kFocusM};
    const BehindFocusCase cases[] = {{"480x270", 480, 270, 0.0, 0.0},
                                     {"481x271 shifted 0.37 px", 481, 271, 20.37, -10.71},
                                     {"480x270 at the border", 480, 270, -236.0, 40.5},
                                     {"241x137 shifted 0.5 px", 241, 137, 0.5, 0.5}};
    for (const BehindFocusCase& c : cases) {
        SCOPED_TRACE(c.name);
        double centre[2];
        const scene::Scene s = behind_focus_scene(c, centre);
        const Truth t = ray_trace(s, c.w, c.h, lens, 64);
        const test::PrimaryInput in = test::primary_input(t.prim, s.camera, false);
        const Image out = run(lens.params("gather", 24), in.info, in.frame).color;
        const double r_px = kSphereRadiusM / kSphereDepthM * 0.5 * c.h / (18.0 / 35.0 * c.h / c.w);
        // The profile 2.5 px outside the rim (13 px at 480x270), and the energy in a window
        // of 4 sphere radii (40 px at 480x270).
        const double ring = r_px + 2.5, side = 4.0 * r_px;
        const double prof_t = ring_mean(t.thin_lens, centre, ring - 0.5, ring + 0.5);
        const double prof_o = ring_mean(out, centre, ring - 0.5, ring + 0.5);
        const double prof_p = ring_mean(t.prim.color, centre, ring - 0.5, ring + 0.5);
        const double e_t = window_energy(t.thin_lens, centre, side);
        const double gain = window_energy(out, centre, side) / e_t - 1.0;
        const double pin_gain = window_energy(t.prim.color, centre, side) / e_t - 1.0;
        const double err = error_of(out, t.thin_lens).rmse;
        const double pin = error_of(t.prim.color, t.thin_lens).rmse;
        Image away(c.w, c.h, 1, 1.0f);
        for (uint32_t y = 0; y < c.h; ++y)
            for (uint32_t x = 0; x < c.w; ++x)
                if (std::hypot(x + 0.5 - centre[0], y + 0.5 - centre[1]) < 0.5 * side)
                    away.at(x, y)[0] = 0.0f;
        const double err_away = error_of(out, t.thin_lens, &away).rmse;
        const double pin_away = error_of(t.prim.color, t.thin_lens, &away).rmse;
        std::printf("[dof] behind focus %s: profile at %.1f px %.3f (truth %.3f, pinhole %.3f), "
                    "window energy %+.2f %% (pinhole %+.2f %%), frame rmse %.4f = %.2fx the "
                    "pinhole's %.4f; away from the sphere %.4f = %.2fx\n",
                    c.name, ring, prof_o, prof_t, prof_p, 100 * gain, 100 * pin_gain, err,
                    err / pin, pin, err_away, err_away / pin_away);
        // No halo: the profile within the truth's by what the pinhole input is off there
        // plus 5 % (the background's own blur error, 0.037 RMSE away from the sphere, is
        // ~5 % of its level), and the energy in the window within 1 % of the truth's beyond
        // what the input already misses (its one sample per pixel on the rim of a 40x
        // sphere: -2.6 % centred). Before the fix: 2.29 against 0.63 at the border, +5.7 %
        // and +7.3 % energy.
        EXPECT_LE(std::fabs(prof_o - prof_t), std::fabs(prof_p - prof_t) + 0.05 * prof_t);
        EXPECT_LE(std::fabs(gain), std::fabs(pin_gain) + 0.01);
        // Better than no depth of field on the whole frame, and clearly away from the sphere
        // (measured 0.87-0.91x and 0.38x at 480x270, 0.73x and 0.57x at 241x137; before the
        // fix up to 1.42x). Not the issue's 0.5x on the whole frame: the sphere's rim
        // dominates it, and there the truth's 0.3 px lens blur of a 40x edge cannot be
        // recovered from one pinhole sample per pixel.
        EXPECT_LT(err, pin);
        EXPECT_LT(err_away, 0.65 * pin_away);
        if (const char* dump = std::getenv("AG_DOF_DUMP")) {
            const Image* tiles[3] = {&t.prim.color, &t.thin_lens, &out};
            Image sheet(3 * c.w, c.h, 3);
            for (uint32_t y = 0; y < c.h; ++y)
                for (uint32_t x = 0; x < 3 * c.w; ++x)
                    for (int k = 0; k < 3; ++k)
                        sheet.at(x, y)[k] = std::pow(
                            std::clamp(tiles[x / c.w]->at(x % c.w, y)[k], 0.0f, 1.0f), 1 / 2.2f);
            write_png(std::string(dump) + "/behind_focus_" + std::to_string(c.w) + "_" +
                          std::to_string(int(c.shift_x_px)) + ".png",
                      sheet);
        }
    }
}

// tile_skip (the composite skips the near field's fetch where its dilated tiles hold none,
// and stores the input in tiles wholly in focus) is an optimisation only: every output value equals
// the full path's exactly, at an even and an odd size, on a frame of blocks that do not line up
// with the 12 px tiles: near (CoC -11 px, and -24 px: a disc as wide as a tile), in focus, nearly
// in focus (CoC 0.7 to 1.3 px: the in-focus test's edge) and far, plus dotted lines of widest-near
// pixels along the last row and column of in-focus tiles, whose discs reach pixels two tiles away;
// the top left corner is all nearly in focus (1.3 px), so its tiles are neither skipped nor near.
TEST_F(DepthOfField, TileSkipChangesNoPixel) {
    for (auto [w, h] : {std::pair{128u, 96u}, {101u, 75u}}) {
        SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
        std::mt19937 rng(w * h);
        // In focus a third of the time.
        const float depths[] = {0.5f, 1.2f, 3.0f, 3.0f,  3.0f,  3.05f,
                                2.8f, 3.3f, 3.6f, 25.0f, 1e10f, 3.0f};
        std::uniform_int_distribution<int> pick(0, 11);
        FrameInputs in;
        in.color = random_color(w, h, w + h);
        in.depth = Image(w, h, 1);
        const uint32_t bw = w / 16 + 1;
        std::vector<float> block(bw * (h / 16 + 1));
        for (float& d : block)
            d = depths[pick(rng)];
        size_t in_focus = 0, lone = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                float d = block[(y / 16) * bw + x / 16];
                if (x < 40 && y < 40) d = 3.6f; // nearly in focus, no near field within reach
                const bool focus = d > 2.99f && d < 3.06f;
                in_focus += focus;
                if (focus && ((x % 12 == 11 && y % 6 == 1) || (y % 12 == 11 && x % 6 == 1)))
                    d = 0.5f, ++lone;
                in.depth->at(x, y)[0] = d;
            }
        ASSERT_GT(in_focus, w * h / 5);
        ASSERT_GT(lone, 10u);
        // f/0.25 at 50 mm, focus 3 m, yfov 0.8: 0.5 m is -38 px (capped at -24), 1.2 m -11,
        // 2.8 m -0.5, 3.3 m +0.7, 3.6 m +1.3, 25 m +6.6, the sky +7.5.
        const std::string lens = R"("method": "gather", "focal_length_mm": 50, "f_stop": 0.25,
                                    "focus_distance_m": 3, "max_coc_px": 24)";
        const Out skip = run("{" + lens + R"(, "tile_skip": true})", frame_info(w, h), in);
        const Out full = run("{" + lens + R"(, "tile_skip": false})", frame_info(w, h), in);
        size_t blurred = 0;
        for (size_t i = 0; i < skip.color.data.size(); ++i) {
            ASSERT_EQ(skip.color.data[i], full.color.data[i]) << "value " << i;
            blurred += std::fabs(full.color.data[i] - skip.input.data[i]) > 0.01f;
        }
        EXPECT_GT(blurred, w * h); // the frame is blurred: the full path did work here
    }
}

// The near field reaches across tiles: a bright square well in front of the focus (CoC capped
// at -24 px: a 12 px radius, one tile) over a dark background in focus, its left and right
// edges on tile boundaries, so the pixels its blur spills onto outside it lie in tiles that
// hold no near pixel themselves. Within 4 px of the edges they must take on at least a tenth
// of the square (the thin lens spreads it over its 12 px CoC radius, about half of it at the
// edge; the gather gave 36 % 1 px out and 24 % 4 px out when written); a gather that looked
// at its own tile only leaves them dark. (Seen to fail with the classification's 3x3 reach
// cut to the tile itself.)
TEST_F(DepthOfField, NearFieldSpillsAcrossTileBoundaries) {
    const uint32_t w = 96, h = 64;
    FrameInputs in;
    in.color = Image(w, h, 4, 1.0f);
    in.depth = Image(w, h, 1);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const bool square = x >= 24 && x < 48 && y >= 16 && y < 48;
            for (int c = 0; c < 3; ++c)
                in.color.at(x, y)[c] = square ? 4.0f : 0.1f;
            in.depth->at(x, y)[0] = square ? 0.5f : 3.0f;
        }
    // 12 px tiles at max_coc 24: the square spans tiles 2 and 3 exactly.
    const Out out = run(R"({"method": "gather", "focal_length_mm": 50, "f_stop": 0.25,
                           "focus_distance_m": 3, "max_coc_px": 24})",
                        frame_info(w, h), in);
    std::printf("[dof] near spill outside the square's edges:");
    for (uint32_t x : {20u, 21u, 22u, 23u, 48u, 49u, 50u, 51u}) {
        const float v = out.color.at(x, 32)[0];
        std::printf(" x=%u %.3f", x, v);
        EXPECT_GT(v, 0.1f + 0.1f * (4.0f - 0.1f)) << "pixel " << x << ",32";
    }
    std::printf("\n");
}
