// Rows of the camera-imperfection nodes and FXAA/sharpen.
#include "rows.h"
#include "support/camera_reference.h"
#include "support/posterize_reference.h"

#include <algorithm>
#include <cstdio>

namespace ag::bench {

// vignette, posterize, chromatic_aberration, film_grain, sharpen against their fp64
// references; fxaa
// against the ground truth, a 16x supersampled Siemens star (its aliased 1x render is the
// input; the "off" row is that input's own error).
void camera_rows(std::vector<Row>& r, const Settings&) {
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
    // posterize against its fp64 definition; it clamps to [0, 1], so only the input's
    // display range is measured.
    for (const bool encoded : {true, false})
        for (const int levels : {8, 32}) {
            const std::string space = encoded ? "encoded" : "linear";
            add("posterize", std::to_string(levels) + " levels, " + space,
                R"({"levels":)" + std::to_string(levels) + R"(,"space":")" + space + "\"}",
                encoded && levels == 8, [=](const Image& in) {
                    Image out = in;
                    for (size_t i = 0; i < out.data.size(); ++i)
                        if (i % 4 != 3)
                            out.data[i] = float(ref::posterize(in.data[i], levels, encoded));
                    return out;
                });
        }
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
        r.back().display_referred = true;
    };
    fxaa_row("off (thresholds 1: the aliased input's error)",
             R"({"edge_threshold":1,"edge_threshold_min":1})", false);
    fxaa_row("defaults (0.166 / 0.0625, subpixel 0.75, texel)", "{}", true);
    fxaa_row("defaults, luma tile (shared memory)", R"({"luma_tile":true})", false);
    fxaa_row("defaults, bilinear taps", R"({"sampling":"bilinear"})", false);
    fxaa_row("high quality (0.125 / 0.0312)",
             R"({"edge_threshold":0.125,"edge_threshold_min":0.0312})", false);
    fxaa_row("no subpixel pass", R"({"subpixel":0})", false);
    // FXAA rows share one ground truth; the others are different looks, except that the
    // texel and bilinear variants of a CA setting compute the same thing.
    for (Row& row : r) {
        if (!row.group.empty() || row.node == "fxaa") continue;
        std::string g = row.setting;
        for (const std::string cut : {", texel", ", bilinear"})
            if (auto at = g.find(cut); at != std::string::npos) g.erase(at, cut.size());
        row.group = row.node + " " + g;
    }
}

} // namespace ag::bench
