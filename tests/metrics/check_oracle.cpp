// Recomputes what tests/metrics/oracle.mjs asked npm's colorjs.io and ssim.js, with
// engine/metrics, and fails on any disagreement beyond the stated tolerances. Usage:
// afterglow_metrics_oracle oracle.json (run_oracle.sh makes the file).
#include "engine/metrics/ciede2000.h"
#include "engine/metrics/colour.h"
#include "engine/metrics/ssim.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

using namespace ag;
using namespace ag::metrics;

namespace {

// Delta E and sRGB -> Lab: both sides compute in double from the same inputs (colorjs.io
// with its typed 16-digit matrix, colour.cpp with one derived from the chromaticities);
// 1e-9 leaves room for a different order of operations only (about 2e-13 seen). SSIM:
// afterglow filters in float (the window sums of x^2 and xy keep about 7 digits), ssim.js
// in double: 1e-5 (about 7e-7 seen).
constexpr double kLabDeTol = 1e-9, kSrgbTol = 1e-9, kSsimTol = 1e-5;

int failures = 0;
double worst_lab = 0, worst_srgb = 0, worst_ssim = 0;

void check(bool ok, const std::string& what) {
    if (!ok && ++failures <= 20) std::cerr << "oracle mismatch: " << what << "\n";
}

Vec3 vec(const nlohmann::json& j) {
    return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: afterglow_metrics_oracle oracle.json\n";
        return 2;
    }
    std::ifstream in(argv[1]);
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        std::cerr << argv[1] << ": " << e.what() << "\n";
        return 3;
    }
    size_t n_lab = 0, n_srgb = 0, n_img = 0;
    for (const auto& c : doc.at("lab")) {
        const double mine = ciede2000(vec(c["lab1"]), vec(c["lab2"]));
        const double d = std::abs(mine - c["de"].get<double>());
        worst_lab = std::max(worst_lab, d);
        check(d <= kLabDeTol, "Delta E 2000 " + c.dump() + " gives " + std::to_string(mine));
        ++n_lab;
    }
    for (const auto& c : doc.at("srgb")) {
        Vec3 lab[2];
        for (int k = 0; k < 2; ++k) {
            const auto& rgb = c[k ? "rgb2" : "rgb1"];
            lab[k] = srgb_to_lab({rgb[0].get<double>() / 255, rgb[1].get<double>() / 255,
                                  rgb[2].get<double>() / 255});
            const Vec3 theirs = vec(c[k ? "lab2" : "lab1"]);
            for (int i = 0; i < 3; ++i) {
                const double d = std::abs(lab[k][i] - theirs[i]);
                worst_srgb = std::max(worst_srgb, d);
                check(d <= kSrgbTol, "sRGB -> Lab " + c.dump());
            }
        }
        const double d = std::abs(ciede2000(lab[0], lab[1]) - c["de"].get<double>());
        worst_srgb = std::max(worst_srgb, d);
        check(d <= kSrgbTol, "sRGB Delta E 2000 " + c.dump());
        ++n_srgb;
    }
    for (const auto& c : doc.at("images")) {
        const uint32_t w = c["width"], h = c["height"];
        Image a(w, h, 3), b(w, h, 3);
        for (size_t i = 0; i < size_t(w) * h; ++i)
            for (int k = 0; k < 3; ++k) {
                a.data[i * 3 + k] = c["a"][i].get<float>() / 255.0f;
                b.data[i * 3 + k] = c["b"][i].get<float>() / 255.0f;
            }
        const double mine = ssim(a, b).mean, theirs = c["mssim"].get<double>();
        const double d = std::abs(mine - theirs);
        worst_ssim = std::max(worst_ssim, d);
        check(d <= kSsimTol, "SSIM " + std::to_string(w) + "x" + std::to_string(h) + " " +
                                 c["kind"].get<std::string>() + ": " + std::to_string(mine) +
                                 " against ssim.js " + std::to_string(theirs));
        ++n_img;
    }
    std::printf("checked %zu Lab pairs (worst %.2e), %zu sRGB pairs (worst %.2e), %zu SSIM "
                "image pairs (worst %.2e) against colorjs.io and ssim.js: %d mismatches\n",
                n_lab, worst_lab, n_srgb, worst_srgb, n_img, worst_ssim, failures);
    // An empty document would pass every loop: demand the cases the generator makes.
    if (n_lab < 2000 || n_srgb < 500 || n_img < 12) {
        std::cerr << "oracle file holds too few cases\n";
        return 1;
    }
    return failures == 0 ? 0 : 1;
}
