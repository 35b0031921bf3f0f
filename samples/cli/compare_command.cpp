// afterglow compare A B: the perceptual metrics (engine/metrics) of two images, with
// thresholds for a user's CI and an error heatmap. DESIGN.md "The CLI" names it.
#include "engine/config/cli_values.h"
#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/io/exr.h"
#include "engine/io/png.h"
#include "engine/metrics/compare.h"
#include "engine/metrics/flip.h"
#include "samples/cli/commands.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

namespace ag::cli {

const char* const kCompareUsage = R"(usage:
  afterglow compare A B [--threshold metric=value ...] [--heatmap out.png]
                  [--heatmap-metric flip|de2000] [--ppd N]

Compares a test image B with a reference A (PNG or EXR, the same size) and prints one
"metric value" line each: rmse, max, de2000_mean/_p95/_p99/_max (CIEDE2000),
flip_mean/_p95/_p99/_max (FLIP) and ssim.
  --threshold m=v       exit 1 when metric m is worse than v: above v, or for ssim below v
                        (repeatable)
  --heatmap out.png     the per-pixel error map through the magma colour map (black = 0,
                        white = 1), written whole or not at all
  --heatmap-metric M    flip (default: FLIP as is) or de2000 (CIEDE2000 / 10, white from 10)
  --ppd N               FLIP's pixels per degree (default 67.0: the paper's 0.7 m from a
                        0.7 m wide 3840-pixel monitor)

Sizes must match exactly (else exit 2, naming both). A PNG holds display-encoded sRGB; an
EXR linear light (its colour channels found as by `run --input`). Both PNG: rmse and max
over the PNG values (0-1) and LDR-FLIP; either EXR: the PNG is decoded, rmse and max are
in linear light and FLIP is HDR-FLIP (exposures from A). CIEDE2000 and SSIM (on luma)
always see display-encoded sRGB: EXR values clamped to [0,1] and encoded. Alpha is ignored;
percentiles are nearest-rank. At most 2^24 pixels (16.8 million, e.g. 4096x4096).
Exit codes: 0 within every threshold, 1 over one, 2 bad arguments or sizes that differ,
3 an image that cannot be read (or holds NaN or infinity).
)";

namespace {

// FLIP's working set is about 120 bytes a pixel on top of the two images.
constexpr size_t kMaxPixels = size_t(1) << 24;

struct Input {
    Image image;
    metrics::Encoding encoding = metrics::Encoding::Display;
    std::string kind;
};

Input read_input(const std::string& path) {
    const std::string ext = config::lower_extension(path);
    Input in;
    if (ext == ".png") {
        in.image = read_png(path);
        in.kind = "PNG, display-encoded";
    } else if (ext == ".exr") {
        in.image = map_exr_channels(read_exr(path, {}), path).color;
        in.encoding = metrics::Encoding::Linear;
        in.kind = "EXR, linear";
        const Image& im = in.image;
        for (size_t i = 0; i < im.data.size(); ++i)
            if (!std::isfinite(im.data[i]))
                fail_input(config::echo(path) + ": pixel (" +
                           std::to_string(i / im.channels % im.width) + ", " +
                           std::to_string(i / im.channels / im.width) +
                           ") holds NaN or infinity; compare needs finite values");
    } else {
        fail_config("compare: " + config::echo(path) + ": expected a .png or .exr file");
    }
    if (in.image.pixel_count() > kMaxPixels)
        fail_input(config::echo(path) + ": " + std::to_string(in.image.width) + "x" +
                   std::to_string(in.image.height) + " is over compare's limit of 2^24 pixels");
    return in;
}

struct Metric {
    const char* name;
    double value;
    bool higher_is_better;
};

std::vector<Metric> metric_list(const metrics::Comparison& c) {
    return {{"rmse", c.rmse, false},
            {"max", c.max_abs, false},
            {"de2000_mean", c.de2000.mean, false},
            {"de2000_p95", c.de2000.p95, false},
            {"de2000_p99", c.de2000.p99, false},
            {"de2000_max", c.de2000.max, false},
            {"flip_mean", c.flip.mean, false},
            {"flip_p95", c.flip.p95, false},
            {"flip_p99", c.flip.p99, false},
            {"flip_max", c.flip.max, false},
            {"ssim", c.ssim, true}};
}

// A finite decimal number, the whole text.
bool parse_number(const std::string& s, double& v) {
    const char* end = s.data() + s.size();
    auto [p, ec] = std::from_chars(s.data(), end, v);
    return ec == std::errc() && p == end && std::isfinite(v);
}

struct Threshold {
    std::string metric;
    double value;
};

std::vector<Threshold> parse_thresholds(const std::vector<std::string>& given) {
    const std::vector<Metric> names = metric_list({});
    std::vector<Threshold> out;
    for (const std::string& g : given) {
        const size_t eq = g.find('=');
        Threshold t{g.substr(0, std::min(eq, g.size())), 0.0};
        const bool known = std::any_of(names.begin(), names.end(),
                                       [&](const Metric& m) { return t.metric == m.name; });
        if (eq == std::string::npos || !known || !parse_number(g.substr(eq + 1), t.value)) {
            std::string list;
            for (const Metric& m : names)
                list += std::string(list.empty() ? "" : ", ") + m.name;
            fail_config("--threshold " + config::echo(g) +
                        ": expected metric=number with metric one of " + list);
        }
        out.push_back(t);
    }
    return out;
}

// A piecewise-linear magma (the perceptually uniform colour map of van der Walt & Smith,
// matplotlib; the FLIP paper shows its maps in it), nine stops.
std::array<float, 3> magma(double t) {
    static const float stops[9][3] = {{0, 0, 4},      {28, 16, 68},    {79, 18, 123},
                                      {129, 37, 129}, {181, 54, 122},  {229, 80, 100},
                                      {251, 135, 97}, {254, 194, 135}, {252, 253, 191}};
    const double x = std::clamp(std::isfinite(t) ? t : 1.0, 0.0, 1.0) * 8.0;
    const int i = std::min(int(x), 7);
    const double f = x - i;
    std::array<float, 3> c{};
    for (int k = 0; k < 3; ++k)
        c[k] = float((stops[i][k] * (1.0 - f) + stops[i + 1][k] * f) / 255.0);
    return c;
}

void write_heatmap(const std::string& path, const std::vector<float>& map, double scale, uint32_t w,
                   uint32_t h) {
    Image img(w, h, 3);
    for (size_t i = 0; i < map.size(); ++i) {
        const std::array<float, 3> c = magma(map[i] * scale);
        std::copy(c.begin(), c.end(), &img.data[i * 3]);
    }
    write_png(path, img);
}

std::string size_text(const Image& im) {
    return std::to_string(im.width) + "x" + std::to_string(im.height);
}

} // namespace

int cmd_compare(const Args& a) {
    if (a.positional.size() != 2)
        fail_config("compare: expected two images, A (the reference) and B, got " +
                    std::to_string(a.positional.size()) + "\n" + kCompareUsage);
    // Arguments first, so a typo costs no image reads.
    const std::vector<Threshold> thresholds = parse_thresholds(a.all("--threshold"));
    double ppd = metrics::default_ppd();
    if (a.has("--ppd") && (!parse_number(a.get("--ppd"), ppd) || ppd < 1.0 || ppd > 1000.0))
        fail_config("--ppd " + config::echo(a.get("--ppd")) + ": expected a number in 1..1000");
    const std::string heat_metric = a.get("--heatmap-metric", "flip");
    if (heat_metric != "flip" && heat_metric != "de2000")
        fail_config("--heatmap-metric " + config::echo(heat_metric) + ": expected flip or de2000");
    if (a.has("--heatmap-metric") && !a.has("--heatmap"))
        fail_config("--heatmap-metric needs --heatmap out.png");
    if (a.has("--heatmap") && config::lower_extension(a.get("--heatmap")) != ".png")
        fail_config("--heatmap " + config::echo(a.get("--heatmap")) + ": expected a .png file");

    const std::string& pa = a.positional[0];
    const std::string& pb = a.positional[1];
    const Input A = read_input(pa), B = read_input(pb);
    if (A.image.width != B.image.width || A.image.height != B.image.height)
        fail_config("compare: the sizes differ: " + config::echo(pa) + " is " + size_text(A.image) +
                    ", " + config::echo(pb) + " is " + size_text(B.image) +
                    " (compare needs the same size; resample one first)");

    const metrics::Comparison c = metrics::compare(A.image, A.encoding, B.image, B.encoding, ppd);
    std::printf("reference   %s (%s, %s)\n", config::echo(pa).c_str(), size_text(A.image).c_str(),
                A.kind.c_str());
    std::printf("test        %s (%s, %s)\n", config::echo(pb).c_str(), size_text(B.image).c_str(),
                B.kind.c_str());
    std::printf("mode        %s\n", c.linear ? "linear: rmse/max in linear light, HDR-FLIP"
                                             : "display: rmse/max on the PNG values, LDR-FLIP");
    std::printf("ppd         %.2f\n", c.ppd);
    for (const Metric& m : metric_list(c))
        if (std::isnan(m.value))
            std::printf("%-11s n/a (needs 11x11 or more)\n", m.name);
        else
            std::printf("%-11s %.6g\n", m.name, m.value);

    if (a.has("--heatmap")) {
        const bool de = heat_metric == "de2000";
        write_heatmap(a.get("--heatmap"), de ? c.de2000_map : c.flip_map, de ? 0.1 : 1.0,
                      A.image.width, A.image.height);
    }

    int exceeded = 0;
    for (const Threshold& t : thresholds)
        for (const Metric& m : metric_list(c)) {
            if (t.metric != m.name) continue;
            if (std::isnan(m.value))
                fail_config("--threshold " + t.metric + ": ssim needs images of 11x11 or more");
            const bool over = m.higher_is_better ? m.value < t.value : m.value > t.value;
            if (over) {
                std::fprintf(stderr, "afterglow compare: %s %.6g is %s the threshold %.6g\n",
                             m.name, m.value, m.higher_is_better ? "below" : "above", t.value);
                ++exceeded;
            }
        }
    return exceeded ? 1 : 0;
}

} // namespace ag::cli
