// The colour-LUT bake's rows (afterglow-bench --lut-bake): default.json and lecture.json
// at --size on the whole-graph frame with depth, exact (the default), measured (--lut-bake: a bake
// only where its probe error is within a code) and forced (every candidate baked, whatever
// its error), round-robin beside the copy pass (a drifting CPU device affects them alike):
// the steady frame in copies, the bake kernels' own time, the fused kernels that hold a
// candidate (the same kernels, exact, in the exact plan), each candidate's probe error, and
// the final image's difference from the exact one in 8-bit codes.
#include "engine/config/config.h"
#include "engine/graph/lut_probe.h"
#include "whole_graph.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>

namespace ag::bench {

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

enum class Mode { Exact, Shipped, Forced };
const char* mode_name(Mode m) {
    return m == Mode::Exact ? "exact" : m == Mode::Shipped ? "--lut-bake" : "forced";
}

struct Case {
    std::string graph;
    config::GraphConfig config;
    Mode mode = Mode::Exact;
    std::unique_ptr<Pipeline> pipeline;
    std::vector<double> frames;
    std::map<std::string, std::vector<double>> passes;
};

} // namespace

void lut_bake_section(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& config_dir,
                      uint32_t w, uint32_t h, int runs) {
    const char* copy = R"({"version": "1.0", "passes": [
      {"id": "copy", "type": "exposure", "inputs": {"color": "scene.color"},
       "params": {"mode": "fixed", "compensation_ev": 0}}], "outputs": {"final": "copy.color"}})";
    const config::GraphConfig def = config::load_file(config_dir + "/default.json");
    const config::GraphConfig lecture = config::load_file(config_dir + "/lecture.json");
    std::vector<Case> cases;
    cases.push_back({"copy", config::parse(copy, "bench:copy"), Mode::Exact});
    for (const auto& [name, cfg] : {std::pair{"default", def}, std::pair{"lecture", lecture}})
        for (Mode m : {Mode::Exact, Mode::Shipped, Mode::Forced})
            cases.push_back({name, cfg, m});
    // Every candidate's probe error, by its members' names (the forced plans record none).
    const auto measure = graph::lut_bake_measure(ctx, shaders);
    std::map<std::string, std::pair<double, double>> probe_error;
    auto forced = [&](const std::vector<graph::Pass>& run, uint32_t size) {
        std::string names;
        for (const graph::Pass& p : run)
            names += (names.empty() ? "" : "+") + p.name;
        probe_error[names] = measure(run, size);
        return std::pair<double, double>{0, 0};
    };
    const FrameInputs in = bench_frame_with_depth(w, h);
    for (Case& c : cases) {
        graph::CompileOptions options{.lut_bake = c.mode != Mode::Exact};
        if (c.mode == Mode::Forced) options.lut_bake_measure = forced;
        c.pipeline = std::make_unique<Pipeline>(ctx, shaders, c.config, bench_scene_for(w, h, true),
                                                options);
        c.pipeline->run(in);
    }
    runs = std::max(runs, 3);
    for (int r = 0; r < runs; ++r)
        for (Case& c : cases) {
            c.pipeline->run(in);
            c.frames.push_back(c.pipeline->gpu_frame_ms());
            for (const graph::PassTiming& t : c.pipeline->timings())
                c.passes[t.name].push_back(t.ms);
        }
    const double copy_ms = median(cases[0].passes["copy"]);
    std::printf("\ncolour-LUT bake at %ux%u (device: %s), %d runs round-robin, median; copy pass "
                "%.3f ms\n",
                w, h, ctx.device_description().c_str(), runs, copy_ms);
    std::printf("%-8s %-10s %8s %10s %10s  %s\n", "graph", "mode", "copies", "bake cop.",
                "chain cop.", "bakes | final image vs exact (8-bit codes)");
    for (size_t i = 1; i < cases.size(); i += 3) {
        // The kernels that hold a candidate, named as the forced plan names them.
        const graph::Plan& all = cases[i + 2].pipeline->plan();
        std::set<std::string> chains;
        for (const graph::FusedGroup& f : all.fused)
            if (!f.bakes.empty()) chains.insert(all.graph.passes()[f.pass].name);
        const Image exact = cases[i].pipeline->output("final");
        for (size_t j = i; j < i + 3; ++j) {
            const Case& c = cases[j];
            const graph::Plan& plan = c.pipeline->plan();
            double bake_ms = 0, chain_ms = 0;
            std::set<std::string> bakes;
            for (const graph::FusedGroup& f : plan.fused)
                for (const graph::LutBake& b : f.bakes)
                    bakes.insert(plan.graph.passes()[b.pass].name);
            for (const auto& [name, ms] : c.passes) {
                if (bakes.count(name)) bake_ms += median(ms);
                if (chains.count(name)) chain_ms += median(ms);
            }
            std::string what;
            for (const graph::FusedGroup& f : plan.fused)
                for (const graph::LutBake& b : f.bakes) {
                    std::string names;
                    for (size_t k = b.first; k < b.first + b.count; ++k)
                        names +=
                            (names.empty() ? "" : "+") + plan.graph.passes()[f.members[k]].name;
                    const auto [max, mean] = probe_error[names];
                    char s[200];
                    std::snprintf(s, sizeof s, "%s (probe max %.2f mean %.3f); ", names.c_str(),
                                  c.mode == Mode::Forced ? max : b.max_code_error,
                                  c.mode == Mode::Forced ? mean : b.mean_code_error);
                    what += s;
                }
            const Image out = c.pipeline->output("final");
            double max = 0, sum = 0;
            for (size_t k = 0; k < out.data.size(); ++k) {
                if (k % 4 == 3) continue;
                const double e = 255 * std::abs(double(out.data[k]) - exact.data[k]);
                max = std::max(max, e), sum += e;
            }
            std::printf("%-8s %-10s %8.2f %10.3f %10.3f  %s| max %.2f mean %.4f\n", c.graph.c_str(),
                        mode_name(c.mode), median(c.frames) / copy_ms, bake_ms / copy_ms,
                        chain_ms / copy_ms, what.empty() ? "no bake " : what.c_str(), max,
                        sum / double(out.data.size() * 3 / 4));
        }
    }
}

} // namespace ag::bench
