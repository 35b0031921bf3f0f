// Rows of the HDR outputs (issue 28): the gamma node's PQ, HLG, scRGB and BT.2020 encodings
// and the bt2390 tone map, against their fp64 closed forms (tests/support/
// hdr_display_reference.h). Their input is an fp16-exact HDR ramp (2^-12 .. 2^7 across,
// four hues down), so the sanitised copy the pass reads is the input itself and each
// measure recomputes it from the pixel's position.
#include "engine/io/half.h"
#include "rows.h"
#include "support/hdr_display_reference.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace ag::bench {

namespace {

ref::Vec3 ramp_pixel(uint32_t x, uint32_t y, uint32_t w, uint32_t h) {
    static const ref::Vec3 hues[4] = {{1, 1, 1}, {1, 0.4, 0.1}, {0.1, 1, 0.3}, {0.2, 0.1, 1}};
    const double v = std::exp2(-12.0 + 19.0 * (x + 0.5) / w);
    const ref::Vec3& hue = hues[std::min<uint32_t>(3, 4 * y / h)];
    ref::Vec3 c{};
    for (int i = 0; i < 3; ++i)
        c[i] = half_to_float(float_to_half(float(v * hue[i])));
    return c;
}

Image ramp(uint32_t w, uint32_t h) {
    Image img(w, h, 4, 1.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const ref::Vec3 c = ramp_pixel(x, y, w, h);
            for (int i = 0; i < 3; ++i)
                img.at(x, y)[i] = float(c[i]);
        }
    return img;
}

// The spacing of fp16 values around v (subnormals: 2^-24), as test::half_ulp.
double fp16_step(double v) {
    const double a = std::abs(v);
    return a < std::exp2(-14) ? std::exp2(-24) : std::exp2(std::floor(std::log2(a)) - 10);
}

// RMSE and max of out against f(input), in 10-bit codes (steps of 1/1023) for signals, in
// fp16 steps of the expected value for linear outputs.
Row row(const std::string& node, const std::string& setting, const std::string& params,
        std::function<ref::Vec3(const ref::Vec3&)> f, bool signal) {
    Row r;
    r.node = node;
    r.setting = setting;
    r.pass_json = R"({"id":"fx","type":")" + node +
                  R"(","inputs":{"color":"scene.color"},"params":)" + params + "}";
    r.input = ramp;
    r.group = node + " (HDR)";
    r.measure = [f, signal](const Image& out) {
        double sum = 0, worst = 0;
        for (uint32_t y = 0; y < out.height; ++y)
            for (uint32_t x = 0; x < out.width; ++x) {
                const ref::Vec3 e = f(ramp_pixel(x, y, out.width, out.height));
                for (int c = 0; c < 3; ++c) {
                    const double d = std::abs(out.at(x, y)[c] - e[c]);
                    const double err = signal ? d * 1023 : d / fp16_step(e[c]);
                    sum += err * err;
                    worst = std::max(worst, err);
                }
            }
        Measure m;
        m.rmse = std::sqrt(sum / (3.0 * out.pixel_count()));
        m.max = worst;
        m.unit = signal ? "10-bit codes" : "fp16 steps";
        return std::vector<Measure>{m};
    };
    return r;
}

} // namespace

void hdr_output_rows(std::vector<Row>& r, const Settings&) {
    auto enc = [](ref::Encoding e) {
        return [e](const ref::Vec3& c) { return ref::display_encode(c, e); };
    };
    r.push_back(row("gamma", "srgb, BT.2020 primaries", R"({"primaries":"bt2020"})",
                    enc({"srgb", true}), true));
    r.push_back(row("gamma", "pq (BT.2020, 203 / 1000 cd/m²)", R"({"curve":"pq"})",
                    enc({"pq", true}), true));
    r.push_back(row("gamma", "hlg (BT.2020, 1000 cd/m² display)", R"({"curve":"hlg"})",
                    enc({"hlg", true}), true));
    r.push_back(row("gamma", "scrgb", R"({"curve":"scrgb"})", enc({"scrgb", false}), false));
    r.push_back(row(
        "tonemap", "bt2390 (10000 → 1000 cd/m², white 203)", R"({"operator":"bt2390"})",
        [](const ref::Vec3& c) {
            ref::Vec3 o{};
            for (int i = 0; i < 3; ++i)
                o[i] = ref::bt2390_nits(c[i] * 203, 10000, 1000) / 203;
            return o;
        },
        false));
}

} // namespace ag::bench
