#include "engine/graph/lut_probe.h"

#include "engine/base/error.h"
#include "engine/graph/executor.h"
#include "engine/graph/lut_bake.h"

#include <limits>
#include <map>
#include <mutex>

namespace ag::graph {

namespace {

// The run's output over the probe, exact (one fused kernel) or baked (bake + look-up).
std::vector<float> probe_output(vk::Context& ctx, vk::ShaderCompiler& shaders,
                                const std::vector<Pass>& run, const LutProbe& probe, bool bake) {
    Graph g;
    const ResourceId in = g.import_image(
        "probe.in", {Format::RGBA32F, SizeSpec::absolute(probe.width, probe.height)});
    ResourceId src = in;
    for (size_t k = 0; k < run.size(); ++k) {
        Pass p = run[k];
        p.name = "probe." + std::to_string(k);
        const ResourceId out = g.create_image(p.name, {Format::RGBA32F, SizeSpec::like(in)});
        p.uses[0].resource = src;
        p.uses[1].resource = out;
        p.compute()->dispatch.cover = out;
        g.add_pass(std::move(p));
        src = out;
    }
    g.mark_output(src);
    CompileOptions options;
    options.lut_bake = bake;
    // Here the candidate bakes unconditionally: it is what is being measured.
    options.lut_bake_measure = [](const std::vector<Pass>&, uint32_t) {
        return std::pair<double, double>{0, 0};
    };
    Plan plan = compile(g, options);
    const size_t bakes = plan.fused.size() == 1 ? plan.fused[0].bakes.size() : 0;
    if (plan.fused.size() != 1 || bakes != (bake ? 1u : 0u))
        fail_runtime("lut bake probe: the run of " + std::to_string(run.size()) +
                     " stages did not compile to one fused kernel with " +
                     (bake ? "one bake" : "no bake"));
    Executor executor(ctx, shaders, std::move(plan));
    Image image(probe.width, probe.height, 4);
    image.data = probe.rgba;
    executor.upload("probe.in", image);
    executor.run();
    return executor.download(g.resource(src).name).data;
}

} // namespace

std::function<std::pair<double, double>(const std::vector<Pass>&, uint32_t)>
lut_bake_measure(vk::Context& ctx, vk::ShaderCompiler& shaders) {
    return [&ctx, &shaders](const std::vector<Pass>& run, uint32_t size) {
        static std::mutex mutex;
        static std::map<std::string, std::pair<double, double>> measured;
        std::string key = ctx.device_description() + "|" + std::to_string(size);
        for (const Pass& p : run) {
            key += "|" + p.compute()->pointwise;
            for (const std::string& d : p.defines())
                key += " " + d;
            for (uint8_t b : p.push_constants())
                key += "," + std::to_string(b);
        }
        const std::lock_guard<std::mutex> lock(mutex);
        if (auto it = measured.find(key); it != measured.end()) return it->second;
        const LutProbe probe = lut_probe();
        try {
            const std::vector<float> exact = probe_output(ctx, shaders, run, probe, false);
            const std::vector<float> baked = probe_output(ctx, shaders, run, probe, true);
            const bool linear = bake_kind(run.back()) == BakeKind::Linear;
            return measured[key] = lut_code_error(exact, baked, linear);
        } catch (const Error&) {
            // A probe the device cannot run (SPIR-V built in only, a host's memory budget)
            // measures nothing, so the chain stays exact; the graph's own errors follow.
            const double inf = std::numeric_limits<double>::infinity();
            return measured[key] = {inf, inf};
        }
    };
}

} // namespace ag::graph
