// Rows of the HDR nodes: the copy baseline, exposure, tonemap, gamma.
#include "rows.h"
#include "support/hdr_reference.h"
#include "support/reference.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

namespace ag::bench {

namespace {

// lens_flare against the analytic ghost positions of a point light (the ground truth of
// DESIGN.md): a 4x4 block of 1000 at full-resolution pixel (4i, 4j), exactly one texel of
// the node's 1/4-resolution flare; each ghost's peak is found within 2 texels of where
// ref::ghost_position puts it and refined to the centroid of its 3x3; the error is that
// centroid's distance from the analytic position, in full-resolution pixels (RMSE and max
// over the ghosts). Halo and chromatic offset off, so each ghost is one clean peak.
void lens_flare_rows(std::vector<Row>& r) {
    for (int ghosts : {3, 5, 8}) {
        const double spacing = 0.4;
        Row row;
        row.node = "lens_flare";
        row.setting = std::to_string(ghosts) + " ghosts, spacing 0.4 (halo and CA off)";
        row.pass_json = R"({"id":"fx","type":"lens_flare","inputs":{"color":"scene.color"},)"
                        R"("params":{"ghosts":)" +
                        std::to_string(ghosts) +
                        R"(,"ghost_spacing":0.4,"halo_intensity":0,"chromatic_offset_px":0,)"
                        R"("intensity":1}})";
        row.output = "fx.flare";
        row.is_default = ghosts == 5;
        row.group = "lens_flare " + std::to_string(ghosts) + " ghosts"; // different flares
        const uint32_t li = 96, lj = 50; // a light up and left of the centre
        row.input = [=](uint32_t w, uint32_t h) {
            Image img(w, h, 4, 0.0f);
            for (uint32_t y = 4 * lj; y < std::min(h, 4 * lj + 4); ++y)
                for (uint32_t x = 4 * li; x < std::min(w, 4 * li + 4); ++x)
                    for (int c = 0; c < 3; ++c)
                        img.at(x, y)[c] = 1000.0f;
            for (size_t p = 0; p < img.pixel_count(); ++p)
                img.data[p * 4 + 3] = 1.0f;
            return img;
        };
        row.measure = [=](const Image& flare) {
            const int lw = int(flare.width), lh = int(flare.height);
            const double lu = (li + 0.5) / lw, lv = (lj + 0.5) / lh;
            double se = 0, worst = 0;
            int n = 0;
            for (double sc : ref::ghost_scales(ghosts, spacing)) {
                const auto [gu, gv] = ref::ghost_position(lu, lv, sc);
                const double ex = gu * lw - 0.5, ey = gv * lh - 0.5;
                int bx = -1, by = -1;
                float best = -1;
                for (int y = int(std::lround(ey)) - 2; y <= int(std::lround(ey)) + 2; ++y)
                    for (int x = int(std::lround(ex)) - 2; x <= int(std::lround(ex)) + 2; ++x)
                        if (x >= 0 && y >= 0 && x < lw && y < lh &&
                            flare.at(uint32_t(x), uint32_t(y))[1] > best)
                            best = flare.at(uint32_t(x), uint32_t(y))[1], bx = x, by = y;
                if (bx < 0) continue; // off the frame
                double sx = 0, sy = 0, sw = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int x = bx + dx, y = by + dy;
                        if (x < 0 || y < 0 || x >= lw || y >= lh) continue;
                        const double v = flare.at(uint32_t(x), uint32_t(y))[1];
                        sx += v * x, sy += v * y, sw += v;
                    }
                const double d = sw > 0 ? 4.0 * std::hypot(sx / sw - ex, sy / sw - ey) : 8.0;
                se += d * d;
                worst = std::max(worst, d);
                ++n;
            }
            return std::vector<Measure>{{"", n ? std::sqrt(se / n) : 0.0, worst, "px"}};
        };
        r.push_back(std::move(row));
    }
}

} // namespace

void hdr_rows(std::vector<Row>& r, const Settings&) {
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
    // Automatic exposure against the fp64 metering of the same frame: the histogram mode
    // against the exact (unbinned) percentile mean, so its 256 bins are part of its error.
    auto metered = [](bool histogram) {
        return [histogram](const Image& in) {
            const ref::Meter m;
            const double mean = histogram ? ref::percentile_mean_exact(ref::log_samples(in, m), m)
                                          : ref::log_average_log2(in, m);
            const double scale = ref::exposure_scale(mean, m);
            Image out = in;
            for (size_t i = 0; i < out.pixel_count(); ++i)
                for (int c = 0; c < 3; ++c)
                    out.data[i * out.channels + c] =
                        float(std::min(double(in.data[i * in.channels + c]) * scale, 65504.0));
            return out;
        };
    };
    for (const bool histogram : {true, false}) {
        Row row{"exposure",
                histogram ? "auto_histogram (defaults: 50-95 %, 256 bins)" : "auto_average",
                std::string(R"({"id":"fx","type":"exposure","inputs":{"color":"scene.color"},)") +
                    R"("params":{"mode":")" + (histogram ? "auto_histogram" : "auto_average") +
                    R"("}})",
                nullptr,
                false,
                false};
        row.image_reference = metered(histogram);
        r.push_back(std::move(row));
    }
    // Every tone-mapping operator on the test frame (0 .. 50 linear) against its closed form.
    using V = ref::Vec3;
    auto per_channel = [](double (*f)(double)) {
        return [f](const V& c) { return V{f(c[0]), f(c[1]), f(c[2])}; };
    };
    const std::vector<std::tuple<std::string, std::string, std::function<V(const V&)>>> ops = {
        {"clamp", "",
         [](const V& c) {
             return V{std::min(c[0], 1.0), std::min(c[1], 1.0), std::min(c[2], 1.0)};
         }},
        {"reinhard", "", per_channel(ref::reinhard)},
        {"reinhard_extended", R"(,"white":4)",
         [](const V& c) {
             return V{ref::reinhard_extended(c[0], 4), ref::reinhard_extended(c[1], 4),
                      ref::reinhard_extended(c[2], 4)};
         }},
        {"aces", "",
         [](const V& c) {
             V o;
             ref::aces_fitted(c.data(), o.data());
             return o;
         }},
        {"hable", "", per_channel(ref::hable)},
        {"pbr_neutral", "", ref::pbr_neutral},
        {"agx", "", ref::agx},
    };
    for (const auto& [op, extra, f] : ops)
        r.push_back(
            {"tonemap", op,
             R"({"id":"fx","type":"tonemap","inputs":{"color":"scene.color"},"params":{"operator":")" +
                 op + "\"" + extra + "}}",
             [f = f](const double in[3], double out[3]) {
                 const V y = f({in[0], in[1], in[2]});
                 for (int c = 0; c < 3; ++c)
                     out[c] = y[c];
             },
             false, op == "aces"});
    for (Row& row : r)
        if (row.node == "tonemap") row.display_referred = true; // a tone map's output is shown
    r.push_back({"gamma", "srgb", R"({"id":"fx","type":"gamma","inputs":{"color":"scene.color"}})",
                 [](const double in[3], double out[3]) {
                     for (int i = 0; i < 3; ++i)
                         out[i] = ref::srgb_encode(in[i]);
                 },
                 true, true});
    lens_flare_rows(r);
}

} // namespace ag::bench
