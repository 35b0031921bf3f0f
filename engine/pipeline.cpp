#include "engine/pipeline.h"

#include "engine/error.h"
#include "engine/graph/verifier.h"

#include <cmath>
#include <string>

namespace ag {

graph::Plan plan_for(const config::GraphConfig& config, const config::SceneInfo& scene,
                     const graph::CompileOptions& options, std::vector<std::string>* notes) {
    config::BuiltGraph built = config::build_graph(config, scene);
    if (notes) *notes = built.notes;
    return graph::compile(built.graph, options);
}

Pipeline::Pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders, config::GraphConfig config,
                   const config::SceneInfo& scene, const graph::CompileOptions& options)
    : ctx_(ctx), shaders_(shaders), config_(std::move(config)), scene_(scene), options_(options) {
    built_ = config::build_graph(config_, scene_);
    executor_ =
        std::make_unique<graph::Executor>(ctx_, shaders_, graph::compile(built_.graph, options_));
    upload_constants(*executor_, built_);
}

// Node-supplied data stays in the executor's staging memory and is copied every frame.
void Pipeline::upload_constants(graph::Executor& executor, const config::BuiltGraph& built) {
    for (const nodes::ConstantData& c : built.constants) {
        if (c.bytes.empty())
            executor.upload(c.resource, c.image);
        else
            executor.upload_buffer(c.resource, c.bytes.data(), c.bytes.size());
    }
}

void Pipeline::run(const FrameInputs& frame) {
    auto upload = [&](const std::string& slot, const Image& img) {
        // Only imported slots take pixels: a rendered scene makes its own.
        const graph::ResourceId r = built_.graph.find_resource(config::scene_resource(slot));
        if (r == graph::kNoResource || !built_.graph.resource(r).imported) return;
        if (img.width != scene_.width || img.height != scene_.height)
            fail_input("scene " + slot + " is " + std::to_string(img.width) + "x" +
                       std::to_string(img.height) + ", the pipeline was built for " +
                       std::to_string(scene_.width) + "x" + std::to_string(scene_.height));
        executor_->upload(config::scene_resource(slot), img);
    };
    upload("color", frame.color);
    if (frame.depth) upload("depth", *frame.depth);
    if (frame.normal) upload("normal", *frame.normal);
    const graph::ResourceId fc = built_.graph.find_resource(nodes::kFrameConstants);
    if (fc != graph::kNoResource) {
        if (!(frame.dt_s >= 0.0f) || !std::isfinite(frame.dt_s))
            fail_input("frame time dt_s must be finite and >= 0, got " +
                       std::to_string(frame.dt_s));
        const nodes::FrameConstants c{frame.dt_s, frames_, frames_ > 0 ? 1u : 0u, 0u};
        executor_->upload_buffer(nodes::kFrameConstants, &c, sizeof c);
    }
    executor_->run();
    ++frames_;
}

Image Pipeline::output(const std::string& name) const {
    for (auto& [n, id] : built_.outputs)
        if (n == name) return executor_->download(built_.graph.resource(id).name);
    fail_config("the graph has no output '" + name + "'");
}

std::string Pipeline::reload(const std::string& path) {
    try {
        config::GraphConfig next = config::load_file(path);
        config::BuiltGraph built = config::build_graph(next, scene_);
        auto executor = std::make_unique<graph::Executor>(ctx_, shaders_,
                                                          graph::compile(built.graph, options_));
        upload_constants(*executor, built);
        config_ = std::move(next);
        built_ = std::move(built);
        executor_ = std::move(executor);
        frames_ = 0;
        return "";
    } catch (const Error& e) {
        return e.what();
    }
}

} // namespace ag
