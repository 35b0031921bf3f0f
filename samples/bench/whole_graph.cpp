// The whole-graph section of the benchmark: whole frames of the shipped graphs, fused and
// unfused side by side in one run, each also in units of a copy pass measured in the same
// run at the same size; how time grows with the pixel count; the compile time of a
// generated 1,000-node graph; and a warm start (shader cache on disk filled) to the first
// frame. Writes its own CSV (scripts/plot_performance.py --graph turns it into the
// "Whole graph" section of docs/performance.md).
#include "whole_graph.h"

#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/scene/demo_scene.h"
#include "engine/scene/test_frame.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sys/resource.h>

namespace ag::bench {

namespace {

double median_of(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double now_ms() {
    using namespace std::chrono;
    return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

// The test frame with a depth and normals to go with it (the screen-space nodes need them): a
// ground plane receding from 1.5 m at the bottom to 40 m at the horizon, a sky at 1 km, and a box
// at 3 m in front of the ramp, so there are depth edges for DoF and SSAO to find.
FrameInputs frame_with_depth(uint32_t w, uint32_t h) {
    FrameInputs f;
    f.color = make_test_frame(w, h);
    Image depth(w, h, 1, 0.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const double v = (double(y) + 0.5) / h; // 0 top
            double d = v < 0.45 ? 1000.0 : 1.5 / std::max(1e-3, (v - 0.45) / 0.55);
            d = std::min(d, 1000.0);
            const double u = (double(x) + 0.5) / w;
            if (u > 0.3 && u < 0.5 && v > 0.5 && v < 0.8) d = 3.0;
            depth.at(x, y)[0] = float(d);
        }
    f.depth = depth;
    // View-space normals to match (the camera looks down -z): the ground faces up, the box
    // and the sky face the camera.
    Image normal(w, h, 4, 1.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const bool ground = depth.at(x, y)[0] < 999.0f && depth.at(x, y)[0] != 3.0f;
            normal.at(x, y)[0] = 0.0f;
            normal.at(x, y)[1] = ground ? 1.0f : 0.0f;
            normal.at(x, y)[2] = ground ? 0.0f : 1.0f;
        }
    f.normal = normal;
    return f;
}

config::SceneInfo scene_for(uint32_t w, uint32_t h, bool depth) {
    config::SceneInfo s;
    s.width = w;
    s.height = h;
    if (depth) s.slots.insert({"depth", "normal"});
    // A 50 mm f/2.8 lens focused on the box, for depth of field.
    scene::Camera cam;
    cam.focal_length_mm = 50.0f;
    cam.sensor_width_mm = 36.0f;
    cam.f_stop = 2.8f;
    cam.focus_distance_m = 3.0f;
    s.camera = cam;
    return s;
}

// The pointwise tail of the issue: exposure → tonemap → color_grade → vignette →
// film_grain → gamma, on the test frame.
const char* kTail = R"({"version": "1.0", "passes": [
  {"id": "ex", "type": "exposure", "inputs": {"color": "scene.color"}, "params": {"mode": "fixed"}},
  {"id": "tm", "type": "tonemap", "inputs": {"color": "ex.color"}},
  {"id": "cg", "type": "color_grade", "inputs": {"color": "tm.color"}, "params": {"saturation": 1.1}},
  {"id": "vg", "type": "vignette", "inputs": {"color": "cg.color"}},
  {"id": "fg", "type": "film_grain", "inputs": {"color": "vg.color"}},
  {"id": "gm", "type": "gamma", "inputs": {"color": "fg.color"}}],
  "outputs": {"final": "gm.color"}})";

// The copy unit: one pass that loads, scales by 1 and stores an RGBA16F image.
const char* kCopy = R"({"version": "1.0", "passes": [
  {"id": "copy", "type": "exposure", "inputs": {"color": "scene.color"},
   "params": {"mode": "fixed", "compensation_ev": 0}}],
  "outputs": {"final": "copy.color"}})";

struct Case {
    std::string graph, label; // graph: a label; label: "fused" / "unfused"
    config::GraphConfig config;
    bool fusion = true, depth = false;
    const scene::Scene* scene = nullptr; // drawn by the G-buffer pass instead of the test frame
};

// Every G-buffer slot of the scene as an output: the raster pass alone, all four attachments.
const char* kGBuffer = R"({"version": "1.0", "passes": [], "outputs": {"color": "scene.color",
  "depth": "scene.depth", "normal": "scene.normal", "material": "scene.material"}})";

struct Result {
    double first_ms = 0, steady_ms = 0, steady_min = 0, copy_ms = 0;
    size_t passes = 0, fused_groups = 0;
    uint64_t memory = 0;
    std::vector<std::pair<std::string, double>> pass_ms; // median per pass (steady)
};

// Runs the cases round-robin (a drifting CPU device affects them alike): the first
// frame's GPU time, then the median of `runs` steady frames.
std::vector<Result> run_cases(vk::Context& ctx, vk::ShaderCompiler& shaders,
                              const std::vector<Case>& cases, uint32_t w, uint32_t h, int runs) {
    const FrameInputs with_depth = frame_with_depth(w, h);
    FrameInputs colour_only;
    colour_only.color = with_depth.color;
    std::vector<std::unique_ptr<Pipeline>> ps;
    std::vector<Result> out(cases.size());
    std::vector<std::vector<double>> frames(cases.size());
    std::vector<std::map<std::string, std::vector<double>>> per_pass(cases.size());
    auto input = [&](const Case& c) -> const FrameInputs& {
        static const FrameInputs none;
        return c.scene ? none : c.depth ? with_depth : colour_only;
    };
    for (size_t i = 0; i < cases.size(); ++i) {
        config::SceneInfo info = scene_for(w, h, cases[i].depth);
        if (cases[i].scene) {
            info.scene = cases[i].scene;
            info.camera = cases[i].scene->camera;
        }
        ps.push_back(std::make_unique<Pipeline>(ctx, shaders, cases[i].config, info,
                                                graph::CompileOptions{.fusion = cases[i].fusion}));
        ps.back()->run(input(cases[i]));
        out[i].first_ms = ps.back()->gpu_frame_ms();
        out[i].passes = ps.back()->plan().steps.size();
        out[i].fused_groups = ps.back()->plan().fused.size();
        out[i].memory = ps.back()->plan().transient_bytes();
    }
    for (int r = 0; r < runs; ++r)
        for (size_t i = 0; i < cases.size(); ++i) {
            ps[i]->run(input(cases[i]));
            frames[i].push_back(ps[i]->gpu_frame_ms());
            for (const auto& t : ps[i]->timings())
                per_pass[i][t.name].push_back(t.ms);
        }
    for (size_t i = 0; i < cases.size(); ++i) {
        out[i].steady_ms = median_of(frames[i]);
        out[i].steady_min = *std::min_element(frames[i].begin(), frames[i].end());
        for (const auto& t : ps[i]->timings())
            out[i].pass_ms.emplace_back(t.name, median_of(per_pass[i][t.name]));
    }
    return out;
}

// A generated graph of `n` nodes: pointwise and gather nodes in a random order, with
// occasional branches to the frame and extra outputs, so every phase has work.
std::string generated_graph(int n) {
    const char* types[] = {"tonemap", "vignette", "film_grain",           "color_grade",
                           "fxaa",    "sharpen",  "chromatic_aberration", "exposure"};
    std::string passes, outputs;
    uint32_t seed = 12345;
    auto rnd = [&]() { return seed = seed * 1664525u + 1013904223u, seed >> 8; };
    std::string prev = "scene.color";
    for (int i = 0; i < n; ++i) {
        const std::string id = "n" + std::to_string(i);
        const std::string from = (rnd() % 50 == 0) ? "scene.color" : prev;
        passes += std::string(i ? ",\n" : "") + R"({"id": ")" + id + R"(", "type": ")" +
                  types[rnd() % 8] + R"(", "inputs": {"color": ")" + from + R"("}})";
        if (rnd() % 100 == 0) outputs += "\"o" + std::to_string(i) + "\": \"" + id + ".color\", ";
        prev = id + ".color";
    }
    outputs += "\"final\": \"" + prev + "\"";
    return R"({"version": "1.0", "passes": [)" + passes + "], \"outputs\": {" + outputs + "}}";
}

// A chain of n gamma nodes, the shape issue 29 found super-linear.
std::string gamma_chain(int n) {
    std::string passes, prev = "scene.color";
    for (int i = 0; i < n; ++i) {
        const std::string id = "g" + std::to_string(i);
        passes += std::string(i ? ",\n" : "") + R"({"id": ")" + id +
                  R"(", "type": "gamma", "inputs": {"color": ")" + prev + R"("}})";
        prev = id + ".color";
    }
    return R"({"version": "1.0", "passes": [)" + passes + "], \"outputs\": {\"final\": \"" + prev +
           "\"}}";
}

// A new pipeline of `g` at w x h and its first frame, run and read back: the wall time of
// it all, of the setup alone (shaders through `compiler`, pipelines, memory), and the
// frame's GPU time.
struct FirstFrame {
    double total_ms, setup_ms, gpu_ms;
};
FirstFrame first_frame(vk::Context& ctx, vk::ShaderCompiler& compiler, const config::GraphConfig& g,
                       uint32_t w, uint32_t h, const FrameInputs& in) {
    const double t0 = now_ms();
    Pipeline p(ctx, compiler, g, scene_for(w, h, true));
    const double t1 = now_ms();
    p.run(in);
    const Image out = p.output("final");
    return {now_ms() - t0, t1 - t0, p.gpu_frame_ms()};
}

} // namespace

// CPU seconds of this process so far, every thread (lavapipe's too): on a shared machine
// the wall time of a row also holds other processes' turns.
double cpu_ms() {
    rusage ru{};
    ::getrusage(RUSAGE_SELF, &ru);
    return (double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
            double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e3);
}

void long_chains(vk::Context& ctx, std::ostream* csv) {
    const std::string device = ctx.device_description();
    const uint32_t w = 64, h = 64;
    std::printf("\nchains of N gamma nodes at %ux%u, cold (no shader cache), one run each "
                "(device: %s)\n",
                w, h, device.c_str());
    std::printf("%7s %10s %10s %13s %10s %10s %8s %7s %7s\n", "nodes", "build ms", "compile ms",
                "pipeline ms", "frame ms", "total ms", "CPU ms", "steps", "fused");
    const FrameInputs in = frame_with_depth(w, h);
    for (int n : {100, 400, 2000, 10000}) {
        const double c0 = cpu_ms();
        const double t0 = now_ms();
        const config::GraphConfig cfg = config::parse(gamma_chain(n), "bench:chain");
        const config::SceneInfo scene = scene_for(w, h, true);
        const config::BuiltGraph built = config::build_graph(cfg, scene);
        const double t1 = now_ms();
        const graph::Plan plan = graph::compile(built.graph);
        const double t2 = now_ms();
        // What `afterglow run` does: build, compile, shaders, pipelines, one frame read back.
        vk::ShaderCompiler cold("", "", {.embedded = false}); // glslang, as the row says
        Pipeline p(ctx, cold, cfg, scene);
        const double t3 = now_ms();
        p.run(in);
        const Image out = p.output("final");
        const double t4 = now_ms();
        const double total = (t1 - t0) + (t4 - t2);
        const double cpu = cpu_ms() - c0; // includes the plan compiled twice
        std::printf("%7d %10.1f %10.1f %13.1f %10.1f %10.1f %8.1f %7zu %7zu\n", n, t1 - t0, t2 - t1,
                    t3 - t2, t4 - t3, total, cpu, plan.steps.size(), plan.fused.size());
        if (csv)
            *csv << "long_chain,gamma-" << n << ",total,\"" << device << "\"," << w << "," << h
                 << ",,,,,,," << plan.steps.size() << "," << plan.fused.size() << ",," << total
                 << ",ms\n";
    }
}

void whole_graph_section(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& csv_path,
                         const std::string& config_dir, int runs, bool quick) {
    std::ofstream csv(csv_path);
    csv << "section,graph,mode,device,width,height,first_ms,steady_ms,steady_min_ms,copy_ms,"
           "steady_copies,first_copies,passes,fused_groups,memory_bytes,value,unit\n";
    const std::string device = ctx.device_description();
    const config::GraphConfig def = config::load_file(config_dir + "/default.json");
    const config::GraphConfig lecture = config::load_file(config_dir + "/lecture.json");
    const config::GraphConfig tail = config::parse(kTail, "bench:tail");
    const config::GraphConfig copy = config::parse(kCopy, "bench:copy");
    runs = std::max(runs, 7);
    std::printf("\nwhole graph (device: %s, %d steady runs, median)\n", device.c_str(), runs);
    std::printf("%-10s %-8s %-8s %10s %10s %9s %9s %7s %12s\n", "graph", "mode", "size", "first ms",
                "steady ms", "copies", "1st cop.", "passes", "memory MiB");

    auto row = [&](const std::string& section, const Case& c, const Result& r, uint32_t w,
                   uint32_t h) {
        const double steady_c = r.steady_ms / r.copy_ms, first_c = r.first_ms / r.copy_ms;
        std::printf("%-10s %-8s %4ux%-4u %10.1f %10.1f %9.2f %9.2f %7zu %12.1f\n", c.graph.c_str(),
                    c.label.c_str(), w, h, r.first_ms, r.steady_ms, steady_c, first_c, r.passes,
                    double(r.memory) / (1 << 20));
        std::fflush(stdout);
        csv << section << "," << c.graph << "," << c.label << ",\"" << device << "\"," << w << ","
            << h << "," << r.first_ms << "," << r.steady_ms << "," << r.steady_min << ","
            << r.copy_ms << "," << steady_c << "," << first_c << "," << r.passes << ","
            << r.fused_groups << "," << r.memory << ",,\n";
    };

    const std::vector<std::pair<uint32_t, uint32_t>> sizes =
        quick ? std::vector<std::pair<uint32_t, uint32_t>>{{960, 540}}
              : std::vector<std::pair<uint32_t, uint32_t>>{{960, 540}, {1920, 1080}};
    for (auto [w, h] : sizes) {
        std::vector<Case> cases = {
            {"copy", "unfused", copy, false, false},   {"tail", "unfused", tail, false, false},
            {"tail", "fused", tail, true, false},      {"default", "unfused", def, false, true},
            {"default", "fused", def, true, true},     {"lecture", "unfused", lecture, false, true},
            {"lecture", "fused", lecture, true, true},
        };
        std::vector<Result> res = run_cases(ctx, shaders, cases, w, h, runs);
        // The copy unit is the copy pass's own timestamp (the frame adds the sanitize pass).
        double copy_ms = 0;
        for (const auto& [name, ms] : res[0].pass_ms)
            if (name == "copy") copy_ms = ms;
        for (size_t i = 0; i < cases.size(); ++i) {
            res[i].copy_ms = copy_ms;
            row("frame", cases[i], res[i], w, h);
        }
        // The lecture graph's passes, for the cost outliers.
        for (size_t i = 5; i < 7; ++i)
            for (const auto& [name, ms] : res[i].pass_ms)
                csv << "pass,lecture," << cases[i].label << ",\"" << device << "\"," << w << ","
                    << h << ",,,," << copy_ms << "," << ms / copy_ms << ",,,,," << ms << ",\""
                    << name << "\"\n";
    }

    // Growth: the lecture graph, fused, at growing sizes: ms per megapixel should stay flat.
    const std::vector<std::pair<uint32_t, uint32_t>> growth =
        quick ? std::vector<std::pair<uint32_t, uint32_t>>{{256, 256}, {512, 512}}
              : std::vector<std::pair<uint32_t, uint32_t>>{
                    {256, 256}, {512, 512}, {1920, 1080}, {3840, 2160}};
    for (auto [w, h] : growth) {
        const std::vector<Case> cases = {{"copy", "unfused", copy, false, false},
                                         {"lecture", "fused", lecture, true, true}};
        std::vector<Result> res = run_cases(ctx, shaders, cases, w, h, w >= 3840 ? 3 : runs);
        double copy_ms = 0;
        for (const auto& [name, ms] : res[0].pass_ms)
            if (name == "copy") copy_ms = ms;
        res[1].copy_ms = copy_ms;
        row("growth", cases[1], res[1], w, h);
        const double mpix = double(w) * h / 1e6;
        csv << "growth_per_mpix,lecture,fused,\"" << device << "\"," << w << "," << h << ",,,,"
            << copy_ms << ",,,,,," << res[1].steady_ms / mpix << ",ms per megapixel\n";
    }

    // Compile time of a generated 1,000-node graph: building the render graph from the
    // config, and compiling it (the compiler's phases), median of `runs`.
    {
        const config::GraphConfig big = config::parse(generated_graph(1000), "bench:1000");
        const config::SceneInfo scene = scene_for(1920, 1080, false);
        std::vector<double> build_ms, compile_ms;
        size_t steps = 0, groups = 0;
        for (int r = 0; r < runs; ++r) {
            const double t0 = now_ms();
            const config::BuiltGraph built = config::build_graph(big, scene);
            const double t1 = now_ms();
            const graph::Plan plan = graph::compile(built.graph);
            const double t2 = now_ms();
            build_ms.push_back(t1 - t0);
            compile_ms.push_back(t2 - t1);
            steps = plan.steps.size();
            groups = plan.fused.size();
        }
        std::printf("1,000-node graph: build %.2f ms, compile %.2f ms (%zu steps, %zu fused)\n",
                    median_of(build_ms), median_of(compile_ms), steps, groups);
        csv << "compile,generated-1000,build,\"" << device << "\",1920,1080,,,,,,," << steps << ","
            << groups << ",," << median_of(build_ms) << ",ms\n";
        csv << "compile,generated-1000,compile,\"" << device << "\",1920,1080,,,,,,," << steps
            << "," << groups << ",," << median_of(compile_ms) << ",ms\n";
    }

    long_chains(ctx, &csv);
    warm_start(ctx, shaders, def, quick ? 960 : 1920, quick ? 540 : 1080, &csv);
}

// The first frame from an empty shader cache, as a host's first run (or `afterglow run`'s
// with no cache) meets it: the SPIR-V built into the library against glslang at run time,
// the disk cache off for both; in ms and in copy passes of the same run.
void cold_start(vk::Context& ctx, vk::ShaderCompiler& shaders, const config::GraphConfig& def,
                uint32_t w, uint32_t h, std::ostream* csv) {
    const std::string device = ctx.device_description();
    const config::GraphConfig copy = config::parse(kCopy, "bench:copy");
    double copy_ms = 0;
    for (const auto& [name, ms] :
         run_cases(ctx, shaders, {{"copy", "unfused", copy, false, false}}, w, h, 7)[0].pass_ms)
        if (name == "copy") copy_ms = ms;
    const FrameInputs in = frame_with_depth(w, h);
    const config::SceneInfo info = scene_for(w, h, true);
    std::printf("cold start to the first frame (default graph, %ux%u, no disk cache; device %s; "
                "copy pass %.3f ms):\n",
                w, h, device.c_str(), copy_ms);
    // Alternated, so a drifting CPU device affects both alike.
    std::vector<double> total[2], pipes[2], spirv[2];
    for (int r = 0; r < 3; ++r)
        for (const bool embedded : {false, true}) {
            const double t0 = now_ms();
            vk::ShaderCompiler cold("", "", {.embedded = embedded, .runtime = true});
            Pipeline p(ctx, cold, def, info);
            p.run(in);
            (void)p.output("final");
            total[embedded].push_back(now_ms() - t0);
            // The pipeline-creation part alone, from another cold compiler.
            vk::ShaderCompiler again("", "", {.embedded = embedded, .runtime = true});
            const graph::Executor ex(ctx, again,
                                     graph::compile(config::build_graph(def, info).graph));
            pipes[embedded].push_back(ex.setup_times().pipelines_ms);
            spirv[embedded].push_back(ex.setup_times().spirv_ms);
        }
    for (const bool embedded : {false, true}) {
        const double ms = median_of(total[embedded]);
        std::printf("  %-20s %8.1f ms (%.0f copies); pipelines %.1f ms, of which SPIR-V %.1f ms "
                    "(summed over threads)\n",
                    embedded ? "embedded SPIR-V" : "glslang at run time", ms, ms / copy_ms,
                    median_of(pipes[embedded]), median_of(spirv[embedded]));
        if (csv)
            *csv << "cold_start," << (embedded ? "embedded" : "glslang") << ",fused,\"" << device
                 << "\"," << w << "," << h << ",,,," << copy_ms << ",," << ms / copy_ms << ",,,,"
                 << ms << ",ms\n";
    }
}

void warm_start(vk::Context& ctx, vk::ShaderCompiler& shaders, const config::GraphConfig& def,
                uint32_t w, uint32_t h, std::ostream* csv) {
    cold_start(ctx, shaders, def, w, h, csv);
    const std::string device = ctx.device_description();
    // The disk cache filled first (a no-op after the whole-graph runs above).
    { const Pipeline fill(ctx, shaders, def, scene_for(w, h, true)); }
    // Warm start: a new shader compiler (its memory cache empty, the disk cache filled), the
    // default graph's pipeline at w x h, and its first frame read back.
    {
        const FrameInputs in = frame_with_depth(w, h);
        std::vector<double> ms, setup_ms, gpu_ms;
        for (int r = 0; r < 3; ++r) {
            vk::ShaderCompiler fresh;
            const FirstFrame f = first_frame(ctx, fresh, def, w, h, in);
            ms.push_back(f.total_ms);
            // Where it goes: building (shaders from the disk cache, pipelines, memory), and
            // the first frame's own GPU time.
            setup_ms.push_back(f.setup_ms);
            gpu_ms.push_back(f.gpu_ms);
        }
        std::printf("warm start to the first frame (default graph, %ux%u): %.1f ms (setup %.1f ms, "
                    "first frame's GPU time %.1f ms)\n",
                    w, h, median_of(ms), median_of(setup_ms), median_of(gpu_ms));
        // The setup split: the executor alone (after building and compiling the graph), its
        // pipelines made on one thread and on the default pool, back to back, fresh compilers.
        const config::SceneInfo info = scene_for(w, h, true);
        for (unsigned threads : {1u, 0u}) {
            std::vector<double> build, alloc, pipes, spirv, create, sets;
            unsigned used = 1;
            size_t steps = 0;
            for (int r = 0; r < 3; ++r) {
                const double t0 = now_ms();
                vk::ShaderCompiler fresh;
                const config::BuiltGraph built = config::build_graph(def, info);
                graph::Plan plan = graph::compile(built.graph);
                build.push_back(now_ms() - t0);
                steps = plan.steps.size();
                graph::Executor ex(ctx, fresh, std::move(plan), {.pipeline_threads = threads});
                const graph::SetupTimes& st = ex.setup_times();
                alloc.push_back(st.allocate_ms);
                pipes.push_back(st.pipelines_ms);
                spirv.push_back(st.spirv_ms);
                create.push_back(st.create_ms);
                sets.push_back(st.descriptors_ms);
                used = st.threads;
            }
            std::printf("  setup split, %u pipeline thread(s), %zu steps: build+compile %.1f ms, "
                        "memory %.1f ms, pipelines %.1f ms (summed over threads: SPIR-V %.1f ms, "
                        "vkCreate*Pipelines %.1f ms), descriptors %.1f ms\n",
                        used, steps, median_of(build), median_of(alloc), median_of(pipes),
                        median_of(spirv), median_of(create), median_of(sets));
        }
        if (csv)
            *csv << "warm_start,default,fused,\"" << device << "\"," << w << "," << h
                 << ",,,,,,,,,," << median_of(ms) << ",ms\n";
        if (csv)
            *csv << "warm_start_setup,default,fused,\"" << device << "\"," << w << "," << h
                 << ",,,,,,,,,," << median_of(setup_ms) << ",ms\n";
        if (csv)
            *csv << "warm_start_gpu,default,fused,\"" << device << "\"," << w << "," << h
                 << ",,,,,,,,,," << median_of(gpu_ms) << ",ms\n";
    }
}

void lecture_budget(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& config_dir,
                    uint32_t w, uint32_t h, int runs) {
    const std::string device = ctx.device_description();
    const config::GraphConfig temporal = config::load_file(config_dir + "/lecture.json");
    // Single-frame: what a still `afterglow run` pays every frame (ssao's and ssr's full
    // paths, no history). Tiled: the shipped graph with the depth of field's composite tile
    // skip and fxaa's luma tile on (both off by default), in the same run.
    config::GraphConfig single = temporal, tiled = temporal;
    config::apply_override(single, "ao.temporal=off");
    config::apply_override(single, "ssr.temporal=off");
    config::apply_override(tiled, "dof.tile_skip=true");
    config::apply_override(tiled, "aa.luma_tile=true");
    const config::GraphConfig copy = config::parse(kCopy, "bench:copy");
    const std::vector<Case> cases = {{"copy", "unfused", copy, false, false},
                                     {"lecture", "single-frame", single, true, true},
                                     {"lecture", "temporal", temporal, true, true},
                                     {"lecture", "temporal, tiled", tiled, true, true}};
    std::vector<Result> res = run_cases(ctx, shaders, cases, w, h, runs);
    double copy_ms = 0;
    for (const auto& [name, ms] : res[0].pass_ms)
        if (name == "copy") copy_ms = ms;
    std::printf("lecture.json at %ux%u (device: %s, %d steady runs round-robin, median), copy "
                "pass %.2f ms\n",
                w, h, device.c_str(), runs, copy_ms);
    std::printf("| mode | steady ms (min) | steady copies | first frame ms | first copies | "
                "passes |\n|---|---|---|---|---|---|\n");
    for (size_t i = 1; i < cases.size(); ++i)
        std::printf("| %s | %.1f (%.1f) | %.2f | %.1f | %.2f | %zu |\n", cases[i].label.c_str(),
                    res[i].steady_ms, res[i].steady_min, res[i].steady_ms / copy_ms,
                    res[i].first_ms, res[i].first_ms / copy_ms, res[i].passes);
    // Every pass of any mode in copies, costliest first (a pass a mode lacks: 0).
    std::map<std::string, std::vector<double>> by_pass;
    for (size_t i = 1; i < cases.size(); ++i)
        for (const auto& [name, ms] : res[i].pass_ms) {
            std::vector<double>& v = by_pass[name];
            v.resize(cases.size() - 1);
            v[i - 1] = ms / copy_ms;
        }
    std::vector<std::pair<std::string, std::vector<double>>> top(by_pass.begin(), by_pass.end());
    std::stable_sort(top.begin(), top.end(), [](const auto& a, const auto& b) {
        return *std::max_element(a.second.begin(), a.second.end()) >
               *std::max_element(b.second.begin(), b.second.end());
    });
    std::printf("\n| pass |");
    for (size_t i = 1; i < cases.size(); ++i)
        std::printf(" %s copies |", cases[i].label.c_str());
    std::printf("\n|---|---|---|---|\n");
    for (const auto& [name, v] : top) {
        std::printf("| %s |", name.c_str());
        for (double c : v)
            std::printf(" %.2f |", c);
        std::printf("\n");
    }

    // The first frame on its own: a new pipeline of the shipped (temporal) graph, cold (no
    // shader cache: every shader compiled) and warm (the disk cache filled by the runs
    // above), its first frame run and read back.
    const FrameInputs in = frame_with_depth(w, h);
    std::printf("\n| shader cache | runs | to the first image ms | setup ms | first frame GPU ms "
                "| first frame copies |\n|---|---|---|---|---|---|\n");
    for (bool warm : {false, true}) {
        std::vector<double> total, setup, gpu;
        for (int r = 0; r < (warm ? 3 : 1); ++r) {
            std::unique_ptr<vk::ShaderCompiler> sc =
                warm ? std::make_unique<vk::ShaderCompiler>()
                     : std::make_unique<vk::ShaderCompiler>("", "");
            const FirstFrame f = first_frame(ctx, *sc, temporal, w, h, in);
            total.push_back(f.total_ms);
            setup.push_back(f.setup_ms);
            gpu.push_back(f.gpu_ms);
        }
        std::printf("| %s | %zu | %.0f | %.0f | %.0f | %.2f |\n",
                    warm ? "warm (disk)" : "cold (none)", total.size(), median_of(total),
                    median_of(setup), median_of(gpu), median_of(gpu) / copy_ms);
    }
}

void profile_graph(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& graph_path,
                   uint32_t w, uint32_t h, int runs, bool on_demo) {
    const config::GraphConfig copy = config::parse(kCopy, "bench:copy");
    const config::GraphConfig g = config::load_file(graph_path);
    const config::GraphConfig gbuffer = config::parse(kGBuffer, "bench:gbuffer");
    const scene::Scene demo = scene::demo_scene();
    const std::vector<Case> cases = {
        {"copy", "unfused", copy, false, false},
        {graph_path, "fused", g, true, true, on_demo ? &demo : nullptr},
        {"gbuffer", "fused", gbuffer, true, false, &demo}};
    std::vector<Result> res = run_cases(ctx, shaders, cases, w, h, runs);
    double copy_ms = 0;
    for (const auto& [name, ms] : res[0].pass_ms)
        if (name == "copy") copy_ms = ms;
    std::printf("profile of %s at %ux%u (device: %s, %d runs, median), copy pass %.2f ms\n",
                graph_path.c_str(), w, h, ctx.device_description().c_str(), runs, copy_ms);
    std::printf("frame: %.1f ms = %.2f copies\n", res[1].steady_ms, res[1].steady_ms / copy_ms);
    std::vector<std::pair<std::string, double>> by_cost = res[1].pass_ms;
    std::stable_sort(by_cost.begin(), by_cost.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    for (const auto& [name, ms] : by_cost)
        std::printf("  %-32s %9.2f ms %7.2f copies\n", name.c_str(), ms, ms / copy_ms);
    // The demo scene's raster pass (issue 13): steady, and in its first frame (fresh memory).
    for (const auto& [name, ms] : res[2].pass_ms)
        if (name == "scene")
            std::printf("G-buffer of the demo scene (every slot): %.2f ms = %.2f copies steady; "
                        "first frame %.2f ms = %.2f copies\n",
                        ms, ms / copy_ms, res[2].first_ms, res[2].first_ms / copy_ms);
}

FrameInputs bench_frame_with_depth(uint32_t w, uint32_t h) {
    return frame_with_depth(w, h);
}
config::SceneInfo bench_scene_for(uint32_t w, uint32_t h, bool depth) {
    return scene_for(w, h, depth);
}

} // namespace ag::bench
