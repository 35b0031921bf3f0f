// Rows of bloom and glow: every method against the exact convolution of the thresholded
// frame with the PSF it stands for (DESIGN.md): the untruncated Gaussian of radius_px for
// gaussian and naive_2d; for the pyramid and glow, the weighted mixture of Gaussians with
// the levels' variances (tests/support/bloom_reference.h) - the smooth, shift-invariant
// blur the pyramid approximates. Computed in fp64 on the sanitised test frame.
#include "engine/nodes/node.h"
#include "rows.h"
#include "support/bloom_reference.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace ag::bench {

namespace {

namespace rb = ref::bloom;

// One axis of a mirror-bordered Gaussian blur, by scattering each non-zero source texel
// (the thresholded frame is mostly zero, which makes 1080p affordable in fp64). The kernel
// runs to 6 sigma (the rest weighs < 2e-9) and is normalised over that support.
void blur_axis(std::vector<double>& v, int w, int h, double sigma, bool vertical) {
    if (sigma <= 0) return;
    const int support = int(std::ceil(6.0 * sigma));
    std::vector<double> k(size_t(support) + 1);
    double z = 0;
    for (int i = 0; i <= support; ++i)
        z += (i ? 2 : 1) * (k[size_t(i)] = std::exp(-double(i) * i / (2 * sigma * sigma)));
    for (double& x : k)
        x /= z;
    std::vector<double> out(v.size(), 0.0);
    const int n = vertical ? h : w, lines = vertical ? w : h;
    for (int line = 0; line < lines; ++line)
        for (int p = 0; p < n; ++p) {
            const size_t src = vertical ? size_t(p) * w + line : size_t(line) * w + p;
            const double a = v[src];
            if (a == 0) continue;
            for (int d = -support; d <= support; ++d) {
                const int q = rb::mirror(long(p) + d, n);
                const size_t dst = vertical ? size_t(q) * w + line : size_t(line) * w + q;
                out[dst] += a * k[size_t(std::abs(d))];
            }
        }
    v.swap(out);
}

nlohmann::json defaults(const std::string& type) {
    nlohmann::json j = nlohmann::json::object();
    for (const nodes::ParamSpec& p : nodes::builtin_nodes().find(type)->params)
        if (!p.default_value.is_null()) j[p.name] = p.default_value;
    return j;
}

// input + intensity * sum_k weights[k] * G(sigma_x[k], sigma_y[k]) * threshold(input).
Image bloom_reference(const Image& in, double threshold, double knee, double intensity,
                      const std::vector<double>& weights, const std::vector<double>& sigma_x,
                      const std::vector<double>& sigma_y) {
    const int w = int(in.width), h = int(in.height);
    Image out = in;
    for (int c = 0; c < 3; ++c) {
        std::vector<double> t(size_t(w) * h);
        for (size_t i = 0; i < t.size(); ++i)
            t[i] = rb::soft_threshold(in.data[i * in.channels + c], threshold, knee);
        std::vector<double> light(t.size(), 0.0);
        for (size_t k = 0; k < weights.size(); ++k) {
            if (weights[k] == 0) continue;
            std::vector<double> b = t;
            blur_axis(b, w, h, sigma_x[k], false);
            blur_axis(b, w, h, sigma_y[k], true);
            for (size_t i = 0; i < b.size(); ++i)
                light[i] += weights[k] * b[i];
        }
        for (size_t i = 0; i < t.size(); ++i)
            out.data[i * in.channels + c] = float(
                std::min(double(in.data[i * in.channels + c]) + intensity * light[i], 65504.0));
    }
    return out;
}

// The pyramid's target: equal level weights (bloom) or the given ones (glow), each level's
// Gaussian in the stretched domain.
Image pyramid_reference(const Image& in, const nlohmann::json& p, std::vector<double> weights) {
    const rb::PyramidGeometry g =
        rb::pyramid_geometry(int(in.width), int(in.height), int(weights.size()));
    const double sx = double(g.domain_w) / in.width, sy = double(g.domain_h) / in.height;
    std::vector<double> gx, gy;
    for (size_t k = 1; k <= weights.size(); ++k) {
        const double s = std::sqrt(rb::pyramid_level_variance(int(k)));
        gx.push_back(s / sx);
        gy.push_back(s / sy);
    }
    return bloom_reference(in, p["threshold"], p["knee"], p["intensity"], weights, gx, gy);
}

} // namespace

void bloom_rows(std::vector<Row>& r, const Settings& s) {
    auto pass = [](const std::string& type, const nlohmann::json& params) {
        return R"({"id":"fx","type":")" + type + R"(","inputs":{"color":"scene.color"},"params":)" +
               params.dump() + "}";
    };
    std::string group;
    auto add = [&](const std::string& node, std::string setting, const nlohmann::json& params,
                   bool is_default, std::function<Image(const Image&)> reference) {
        Row row{node, std::move(setting), pass(node, params), nullptr, false, is_default};
        row.image_reference = std::move(reference);
        row.group = group;
        r.push_back(std::move(row));
    };
    const nlohmann::json bloom = defaults("bloom");
    for (double sigma : {4.0, 8.0, 16.0}) {
        nlohmann::json p = bloom;
        p["method"] = "gaussian";
        p["radius_px"] = sigma;
        auto ref = [p, sigma](const Image& in) {
            return bloom_reference(in, p["threshold"], p["knee"], p["intensity"], {1.0}, {sigma},
                                   {sigma});
        };
        const std::string sg = std::to_string(int(sigma));
        group = "bloom: Gaussian sigma " + sg + " px";
        add("bloom", "gaussian separable, sigma " + sg + " px", p, false, ref);
        p["kernel"] = "linear";
        add("bloom", "gaussian separable bilinear pairs, sigma " + sg + " px", p, false, ref);
        if (sigma == 4) {
            // (2r+1)^2 = 1089 taps a pixel: ~40 s a frame at 1080p on lavapipe, so two runs.
            p["kernel"] = "load";
            p["method"] = "naive_2d";
            add("bloom", "naive 2D gather, sigma " + sg + " px", p, false, ref);
            r.back().max_runs = 2;
        }
    }
    // The pyramid's levels as the node clamps them at this size.
    const int top = std::max(rb::halvings(int(s.width)), rb::halvings(int(s.height)));
    for (int levels : {4, 6, 8}) {
        nlohmann::json p = bloom;
        p["levels"] = levels;
        const int used = std::max(1, std::min(levels, top));
        const std::vector<double> w(size_t(used), 1.0 / used);
        group = "bloom: pyramid PSF of " + std::to_string(used) + " levels";
        for (bool karis : {true, false}) {
            p["karis"] = karis;
            add("bloom",
                "pyramid, " + std::to_string(levels) + " levels" +
                    (karis ? ", Karis" : ", no Karis"),
                p, karis && levels == bloom["levels"].get<int>(),
                [p, w](const Image& in) { return pyramid_reference(in, p, w); });
            if (karis)
                r.back().note = "the Karis average (Karis 2014) weights the first downsample by "
                                "1/(1+luma) to keep single bright pixels from flickering as they "
                                "move; it departs from the linear PSF on purpose, which is its "
                                "error here (UE4 and Unity ship it on)";
        }
    }
    const nlohmann::json glow = defaults("glow");
    std::vector<double> gw;
    for (int k = 1; k <= 7; ++k)
        gw.push_back(glow["level" + std::to_string(k)].get<double>());
    group = "glow";
    add("glow", "defaults (levels 3 and 5, additive)", glow, true,
        [glow, gw](const Image& in) { return pyramid_reference(in, glow, gw); });
}

} // namespace ag::bench
