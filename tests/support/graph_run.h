#pragma once
// The one way tests run a graph config: the real builder, compiler and executor on a CPU
// image, and what fp16 intermediates allow them to expect.
#include "engine/config/builder.h"
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/io/half.h"
#include "engine/io/image.h"
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"
#include "engine/nodes/node.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ag::test {

// Value of a float as stored in an RGBA16F intermediate, rounded to nearest. Vulkan lets an
// implementation round conversions to fp16 toward zero instead, and lavapipe does (measured:
// one ulp under round-to-nearest for about half the values), so tests that need the exact
// stored value export the stored image ("scene.color.sanitized") rather than use this.
inline double as_half(double v) {
    return half_to_float(float_to_half(float(v)));
}
// One ulp of the fp16 value v (normal or subnormal): the most a conversion to RGBA16F of
// either rounding mode moves it.
inline double half_ulp(double v) {
    const double a = std::abs(v);
    if (a < std::exp2(-14)) return std::exp2(-24);
    return std::exp2(std::floor(std::log2(a)) - 10);
}

struct GraphRun {
    std::unique_ptr<graph::Executor> exec;
    config::BuiltGraph built;
    // The graph output of that name (empty: the first one).
    Image output(const std::string& name = "final") const {
        for (auto& [n, id] : built.outputs)
            if (n == name || name.empty()) return exec->download(built.graph.resource(id).name);
        return {};
    }
    Image image(const std::string& resource) const { return exec->download(resource); }
    template <class T> std::vector<T> buffer(const std::string& resource) const {
        const std::vector<uint8_t> bytes = exec->download_buffer(resource);
        std::vector<T> out(bytes.size() / sizeof(T));
        std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
        return out;
    }
};

// Runs a graph config (JSON text) on `input`; `exports` names extra resources (the exposure
// buffer, the sanitiser's copy of the input) to read back. With `shot_frame`, the frame
// constants a temporal node reads are uploaded as Pipeline::run does (dt 1/60 s, first
// frame, that absolute frame number); without, they stay zero.
inline GraphRun run_graph(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& json,
                          const Image& input, const std::vector<std::string>& exports = {},
                          std::optional<uint32_t> shot_frame = std::nullopt) {
    GraphRun r;
    const config::GraphConfig cfg = config::parse(json, "test.json");
    config::SceneInfo scene;
    scene.width = input.width;
    scene.height = input.height;
    r.built = config::build_graph(cfg, scene);
    for (const std::string& e : exports)
        r.built.graph.mark_output(r.built.graph.find_resource(e));
    r.exec = std::make_unique<graph::Executor>(ctx, shaders, graph::compile(r.built.graph));
    r.exec->upload(config::scene_resource("color"), input);
    if (shot_frame && r.built.graph.find_resource(nodes::kFrameConstants) != graph::kNoResource) {
        const nodes::FrameConstants c{1.0f / 60.0f, 0, 0, *shot_frame};
        r.exec->upload_buffer(nodes::kFrameConstants, &c, sizeof c);
    }
    r.exec->run();
    return r;
}

} // namespace ag::test
