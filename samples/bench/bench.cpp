// afterglow-bench: speed against error. For each node and each method/setting it runs a
// one-node graph on the current device at the benchmark size, takes the median of several
// runs of the node's GPU timestamps, and measures the output against an fp64 CPU
// reference of the same maths. Writes a CSV (and prints a table); scripts/plot_performance.py
// turns the CSV into docs/performance.md and a plot. A benchmark measures: nothing here
// asserts a time.
#include "engine/config/config.h"
#include "engine/error.h"
#include "engine/io/cube.h"
#include "engine/io/half.h"
#include "engine/pipeline.h"
#include "engine/scene/test_frame.h"
#include "support/camera_reference.h"
#include "support/grade_reference.h"
#include "support/reference.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <string>
#include <vector>

using namespace ag;

namespace {

using Reference = std::function<void(const double in[3], double out[3])>;

struct Row {
    std::string node, setting;
    std::string pass_json; // one pass with id "fx" reading scene.color
    Reference reference;   // per pixel, on the sanitised input
    bool display_encoded = false;
    bool is_default = false;
    // Optional, for effects that are not per-pixel maps (they depend on the position or the
    // neighbourhood): the whole expected image from the sanitised input; `reference` is
    // then unused.
    std::function<Image(const Image&)> image_reference = {};
    // Optional: the row's own input (width, height) instead of the test frame.
    std::function<Image(uint32_t, uint32_t)> input = {};
};

// vignette, chromatic_aberration, film_grain, sharpen against their fp64 references; fxaa
// against the ground truth, a 16x supersampled Siemens star (its aliased 1x render is the
// input; the "off" row is that input's own error).
void camera_rows(std::vector<Row>& r) {
    auto pass = [](const std::string& type, const std::string& params) {
        return R"({"id":"fx","type":")" + type + R"(","inputs":{"color":"scene.color"},"params":)" +
               params + "}";
    };
    auto add = [&](std::string node, std::string setting, std::string params, bool is_default,
                   std::function<Image(const Image&)> reference) {
        Row row{node, std::move(setting), pass(node, params), nullptr, false, is_default};
        row.image_reference = std::move(reference);
        r.push_back(std::move(row));
    };
    auto scaled = [](const Image& in, const std::function<camref::Rgb(uint32_t, uint32_t)>& f) {
        Image out = in;
        for (uint32_t y = 0; y < in.height; ++y)
            for (uint32_t x = 0; x < in.width; ++x) {
                const camref::Rgb k = f(x, y);
                for (int c = 0; c < 3; ++c)
                    out.at(x, y)[c] = float(std::min(in.at(x, y)[c] * k[c], 65504.0));
            }
        return out;
    };
    add("vignette", "artistic (defaults)", "{}", true, [=](const Image& in) {
        return scaled(in, [&](uint32_t x, uint32_t y) {
            return camref::vignette_artistic(x, y, in.width, in.height, {});
        });
    });
    add("vignette", "physical cos^4, fov_y 60 deg", R"({"mode":"physical"})", false,
        [=](const Image& in) {
            return scaled(in, [&](uint32_t x, uint32_t y) {
                const double f = camref::vignette_physical(x, y, in.width, in.height, 60.0);
                return camref::Rgb{f, f, f};
            });
        });
    for (const std::string sampling : {"texel", "bilinear"}) {
        const std::string s = R"("sampling":")" + sampling + R"(")";
        add("chromatic_aberration", "radial, strength 0.006, " + sampling, "{" + s + "}",
            sampling == "texel",
            [](const Image& in) { return camref::chromatic_aberration(in, 0.006, 0.5, 0.5); });
        for (int taps : {7, 15})
            add("chromatic_aberration",
                "spectral, strength 0.006, " + std::to_string(taps) + " taps, " + sampling,
                R"({"mode":"spectral","taps":)" + std::to_string(taps) + "," + s + "}", false,
                [taps](const Image& in) {
                    return camref::chromatic_aberration(in, 0.006, 0.5, 0.5, taps);
                });
    }
    for (double size : {1.0, 1.5, 4.0}) {
        camref::Grain g;
        g.intensity = 0.06;
        g.grain_size_px = size;
        char setting[64];
        std::snprintf(setting, sizeof setting, "intensity 0.06, grain %.1f px", size);
        add("film_grain", setting, R"({"grain_size_px":)" + std::to_string(size) + "}", size == 1.5,
            [g](const Image& in) { return camref::film_grain(in, g); });
    }
    for (double sharpness : {0.0, 0.5, 1.0})
        add("sharpen", "CAS, sharpness " + std::to_string(sharpness).substr(0, 3),
            R"({"sharpness":)" + std::to_string(sharpness) + "}", sharpness == 0.5,
            [sharpness](const Image& in) { return camref::cas(in, sharpness); });
    // FXAA: a 24-spoke Siemens star in display-referred linear colours (as after tonemap).
    auto star = [](uint32_t w, uint32_t h) {
        return camref::siemens_star(w / 2.0 + 0.3, h / 2.0 - 0.2, 24, {0.8, 0.75, 0.7},
                                    {0.06, 0.08, 0.1});
    };
    auto fxaa_row = [&](std::string setting, std::string params, bool is_default) {
        add("fxaa", std::move(setting), params, is_default, [star](const Image& in) {
            return camref::render(star(in.width, in.height), in.width, in.height, 4);
        });
        r.back().input = [star](uint32_t w, uint32_t h) {
            return camref::render(star(w, h), w, h, 1);
        };
    };
    fxaa_row("off (thresholds 1: the aliased input's error)",
             R"({"edge_threshold":1,"edge_threshold_min":1})", false);
    fxaa_row("defaults (0.166 / 0.0625, subpixel 0.75, texel)", "{}", true);
    fxaa_row("defaults, bilinear taps", R"({"sampling":"bilinear"})", false);
    fxaa_row("high quality (0.125 / 0.0312)",
             R"({"edge_threshold":0.125,"edge_threshold_min":0.0312})", false);
    fxaa_row("no subpixel pass", R"({"subpixel":0})", false);
}

// color_grade: LUTs sampled from the warm_contrast look (tests/support/grade_reference.h),
// applied to uniform random colours of [0, 1]^3 and measured against the look itself, in
// 8-bit codes; the CDL row against its fp64 closed form on the HDR test frame.
void grade_rows(std::vector<Row>& r) {
    namespace rg = ref::grade;
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "afterglow-bench";
    std::filesystem::create_directories(dir);
    auto unit_cube = [](uint32_t w, uint32_t h) {
        std::mt19937 rng(1);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        Image img(w, h, 4, 1.0f);
        for (size_t i = 0; i < img.pixel_count(); ++i)
            for (int c = 0; c < 3; ++c)
                // fp16 values, so the graph's RGBA16F copy is exact and the error is the LUT's.
                img.data[4 * i + c] = half_to_float(float_to_half(u(rng)));
        return img;
    };
    auto look = [](const double in[3], double out[3]) {
        const rg::Rgb y = rg::warm_contrast_look(
            {std::min(in[0], 1.0), std::min(in[1], 1.0), std::min(in[2], 1.0)});
        for (int c = 0; c < 3; ++c)
            out[c] = std::max(y[c], 0.0); // the node clamps its output at 0
    };
    for (uint32_t n : {17u, 33u, 65u}) {
        const std::string lut = (dir / ("warm_contrast_" + std::to_string(n) + ".cube")).string();
        write_cube(lut, rg::make_lut3d(n, rg::warm_contrast_look), 9);
        for (const char* interp : {"trilinear", "tetrahedral"})
            for (const char* storage : {"fp32", "fp16"}) {
                if (std::string(storage) == "fp16" && n != 33) continue;
                Row row{"color_grade",
                        std::string(interp) + " " + std::to_string(n) + "^3 " + storage,
                        R"({"id":"fx","type":"color_grade","inputs":{"color":"scene.color"},)"
                        R"("params":{"lut":")" +
                            lut + R"(","shaper":"none","interpolation":")" + interp +
                            R"(","lut_storage":")" + storage + R"("}})",
                        look,
                        true,
                        n == 33 && std::string(interp) == "tetrahedral" &&
                            std::string(storage) == "fp32"};
                row.input = unit_cube;
                r.push_back(std::move(row));
            }
    }
    rg::Cdl g;
    g.slope = {1.2, 1.0, 0.8};
    g.offset = {0.01, 0.0, -0.02};
    g.power = {1.1, 0.95, 1.3};
    g.saturation = 1.3;
    g.contrast = 1.2;
    r.push_back({"color_grade", "analytic CDL + saturation + contrast, no LUT",
                 R"({"id":"fx","type":"color_grade","inputs":{"color":"scene.color"},"params":{)"
                 R"("slope_r":1.2,"slope_b":0.8,"offset_r":0.01,"offset_b":-0.02,"power_r":1.1,)"
                 R"("power_g":0.95,"power_b":1.3,"saturation":1.3,"contrast":1.2}})",
                 [g](const double in[3], double out[3]) {
                     const rg::Rgb y = rg::analytic({in[0], in[1], in[2]}, g);
                     for (int c = 0; c < 3; ++c)
                         out[c] = std::min(y[c], 65504.0);
                 },
                 false, false});
    rg::Cdl sop = g;
    sop.power = {1, 1, 1};
    sop.contrast = 1;
    r.push_back({"color_grade", "analytic slope/offset + saturation (no pow), no LUT",
                 R"({"id":"fx","type":"color_grade","inputs":{"color":"scene.color"},"params":{)"
                 R"("slope_r":1.2,"slope_b":0.8,"offset_r":0.01,"offset_b":-0.02,)"
                 R"("saturation":1.3}})",
                 [sop](const double in[3], double out[3]) {
                     const rg::Rgb y = rg::analytic({in[0], in[1], in[2]}, sop);
                     for (int c = 0; c < 3; ++c)
                         out[c] = std::min(y[c], 65504.0);
                 },
                 false, false});
}

std::vector<Row> rows() {
    std::vector<Row> r;
    auto copy = [](const double in[3], double out[3]) {
        for (int i = 0; i < 3; ++i)
            out[i] = in[i];
    };
    r.push_back({"copy", "exposure 0 EV (baseline: one full-resolution pass)",
                 R"({"id":"fx","type":"exposure","inputs":{"color":"scene.color"}})", copy, false,
                 false});
    r.push_back(
        {"exposure", "fixed +1 EV",
         R"({"id":"fx","type":"exposure","inputs":{"color":"scene.color"},"params":{"compensation_ev":1}})",
         [](const double in[3], double out[3]) {
             for (int i = 0; i < 3; ++i)
                 out[i] = std::min(in[i] * 2.0, 65504.0);
         },
         false, true});
    r.push_back(
        {"tonemap", "aces",
         R"({"id":"fx","type":"tonemap","inputs":{"color":"scene.color"},"params":{"operator":"aces"}})",
         [](const double in[3], double out[3]) { ref::aces_fitted(in, out); }, false, true});
    r.push_back({"gamma", "srgb", R"({"id":"fx","type":"gamma","inputs":{"color":"scene.color"}})",
                 [](const double in[3], double out[3]) {
                     for (int i = 0; i < 3; ++i)
                         out[i] = ref::srgb_encode(in[i]);
                 },
                 true, true});
    camera_rows(r);
    grade_rows(r);
    return r;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Args {
    uint32_t width = 1920, height = 1080;
    int runs = 7;
    std::string csv = "build/bench.csv";
    std::string filter;
};

} // namespace

int main(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::cerr << s << " needs a value\n";
                std::exit(2);
            }
            return argv[++i];
        };
        if (s == "--size") {
            const std::string v = next();
            if (std::sscanf(v.c_str(), "%ux%u", &a.width, &a.height) != 2 || !a.width ||
                !a.height) {
                std::cerr << "--size: expected WxH\n";
                return 2;
            }
        } else if (s == "--runs") {
            a.runs = std::max(1, std::atoi(next().c_str()));
        } else if (s == "--csv") {
            a.csv = next();
        } else if (s == "--filter") {
            a.filter = next();
        } else {
            std::cerr << "usage: afterglow-bench [--size WxH] [--runs N] [--csv out.csv] [--filter "
                         "node]\n";
            return 2;
        }
    }
    try {
        vk::Context ctx;
        vk::ShaderCompiler shaders;
        const Image frame = make_test_frame(a.width, a.height);
        std::printf("device: %s\nsize: %ux%u, %d runs, median of the node's passes\n",
                    ctx.device_description().c_str(), a.width, a.height, a.runs);
        std::ofstream csv(a.csv);
        csv << "node,setting,default,device,width,height,node_ms_median,node_ms_min,node_ms_max,"
               "passes,frame_ms_median,rmse,max_error,error_unit\n";
        std::printf("%-12s %-44s %9s %9s %11s %11s\n", "node", "setting", "ms", "frame ms", "rmse",
                    "max");
        for (const Row& row : rows()) {
            if (!a.filter.empty() && row.node != a.filter) continue;
            const std::string text = R"({"version":"1.0","passes":[)" + row.pass_json +
                                     R"(],"outputs":{"out":"fx.color"}})";
            config::GraphConfig cfg = config::parse(text, "bench:" + row.node);
            config::SceneInfo scene;
            scene.width = a.width;
            scene.height = a.height;
            Pipeline p(ctx, shaders, cfg, scene);
            const Image input = row.input ? row.input(a.width, a.height) : frame;
            p.run({input, {}, {}}); // warm-up: first dispatches, caches
            std::vector<double> node_ms, frame_ms;
            size_t passes = 0;
            for (int r = 0; r < a.runs; ++r) {
                p.run({input, {}, {}});
                double sum = 0;
                passes = 0;
                for (const auto& t : p.timings())
                    if (t.name == "fx" || t.name.rfind("fx.", 0) == 0) sum += t.ms, ++passes;
                node_ms.push_back(sum);
                frame_ms.push_back(p.gpu_frame_ms());
            }
            const Image out = p.output("out");
            double se = 0, worst = 0;
            const double unit = row.display_encoded ? 255.0 : 1.0;
            Image expected;
            if (row.image_reference) {
                Image clean = input;
                for (float& v : clean.data)
                    v = float(ref::sanitize(v));
                expected = row.image_reference(clean);
            }
            for (size_t px = 0; px < input.pixel_count(); ++px) {
                double in[3], want[3];
                for (int c = 0; c < 3; ++c)
                    in[c] = ref::sanitize(input.data[px * 4 + c]);
                if (row.image_reference)
                    for (int c = 0; c < 3; ++c)
                        want[c] = expected.data[px * expected.channels + c];
                else
                    row.reference(in, want);
                for (int c = 0; c < 3; ++c) {
                    const double d = (double(out.data[px * out.channels + c]) - want[c]) * unit;
                    se += d * d;
                    worst = std::max(worst, std::abs(d));
                }
            }
            const double rmse = std::sqrt(se / double(input.pixel_count() * 3));
            const double med = median(node_ms);
            std::printf("%-12s %-44s %9.3f %9.3f %11.3g %11.3g %s\n", row.node.c_str(),
                        row.setting.c_str(), med, median(frame_ms), rmse, worst,
                        row.display_encoded ? "codes" : "linear");
            csv << row.node << ",\"" << row.setting << "\"," << (row.is_default ? "yes" : "no")
                << ",\"" << ctx.device_description() << "\"," << a.width << "," << a.height << ","
                << med << "," << *std::min_element(node_ms.begin(), node_ms.end()) << ","
                << *std::max_element(node_ms.begin(), node_ms.end()) << "," << passes << ","
                << median(frame_ms) << "," << rmse << "," << worst << ","
                << (row.display_encoded ? "8-bit codes" : "linear") << "\n";
        }
        std::printf("wrote %s\n", a.csv.c_str());
    } catch (const Error& e) {
        std::cerr << "afterglow-bench: error: " << e.what() << "\n";
        return e.exit_code();
    }
    return 0;
}
