// Rows of the HDR nodes: the copy baseline, exposure, tonemap, gamma.
#include "rows.h"
#include "support/hdr_reference.h"
#include "support/reference.h"

#include <algorithm>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

namespace ag::bench {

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
    r.push_back({"gamma", "srgb", R"({"id":"fx","type":"gamma","inputs":{"color":"scene.color"}})",
                 [](const double in[3], double out[3]) {
                     for (int i = 0; i < 3; ++i)
                         out[i] = ref::srgb_encode(in[i]);
                 },
                 true, true});
}

} // namespace ag::bench
