// afterglow-bench: speed against error. For each node and each method/setting it runs a
// one-node graph on the current device at the benchmark size, takes the median of several
// runs of the node's GPU timestamps, and measures the output against an fp64 CPU
// reference of the same maths. Writes a CSV (and prints a table); scripts/plot_performance.py
// turns the CSV into docs/performance.md and a plot. A benchmark measures: nothing here
// asserts a time.
#include "engine/config/config.h"
#include "engine/error.h"
#include "engine/pipeline.h"
#include "engine/scene/test_frame.h"
#include "support/reference.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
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
};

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
            p.run({frame, {}, {}}); // warm-up: first dispatches, caches
            std::vector<double> node_ms, frame_ms;
            size_t passes = 0;
            for (int r = 0; r < a.runs; ++r) {
                p.run({frame, {}, {}});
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
            for (size_t px = 0; px < frame.pixel_count(); ++px) {
                double in[3], want[3];
                for (int c = 0; c < 3; ++c)
                    in[c] = ref::sanitize(frame.data[px * 4 + c]);
                row.reference(in, want);
                for (int c = 0; c < 3; ++c) {
                    const double d = (double(out.data[px * out.channels + c]) - want[c]) * unit;
                    se += d * d;
                    worst = std::max(worst, std::abs(d));
                }
            }
            const double rmse = std::sqrt(se / double(frame.pixel_count() * 3));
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
