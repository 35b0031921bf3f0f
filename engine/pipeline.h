#pragma once
// The embedding API: a graph config compiled for one scene, ready to run frames.
//
//   ag::vk::Context ctx;                       // device, validation from the environment
//   ag::vk::ShaderCompiler shaders;
//   ag::Pipeline p(ctx, shaders, ag::config::load_file("default.json"), {1920, 1080});
//   p.run({.color = frame});
//   ag::Image out = p.output("final");
#include "engine/config/builder.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"

#include <memory>
#include <optional>

namespace ag {

struct FrameInputs {
    Image color;                 // linear HDR, 3 or 4 channels
    std::optional<Image> depth;  // 1 channel, view-space metres
    std::optional<Image> normal; // 3 or 4 channels
    float dt_s = 1.0f / 60.0f;   // time since the previous frame (temporal nodes)
};

class Pipeline {
  public:
    Pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders, config::GraphConfig config,
             const config::SceneInfo& scene, const graph::CompileOptions& options = {});

    void run(const FrameInputs& frame);
    Image output(const std::string& name) const;
    const std::vector<std::pair<std::string, graph::ResourceId>>& outputs() const {
        return built_.outputs;
    }

    // Replaces the graph with a new config; on any error keeps the old graph running and
    // returns the message (empty on success).
    std::string reload(const std::string& path);

    const graph::Plan& plan() const { return executor_->plan(); }
    const std::vector<std::string>& notes() const { return built_.notes; }
    const std::vector<graph::PassTiming>& timings() const { return executor_->timings(); }
    double gpu_frame_ms() const { return executor_->gpu_frame_ms(); }
    const config::GraphConfig& config() const { return config_; }

  private:
    static void upload_constants(graph::Executor& executor, const config::BuiltGraph& built);
    vk::Context& ctx_;
    vk::ShaderCompiler& shaders_;
    config::GraphConfig config_;
    config::SceneInfo scene_;
    graph::CompileOptions options_;
    config::BuiltGraph built_;
    std::unique_ptr<graph::Executor> executor_;
    uint32_t frames_ = 0; // frames run by this executor (a reload starts history afresh)
};

// Plan only (no device): what `afterglow plan` prints.
graph::Plan plan_for(const config::GraphConfig& config, const config::SceneInfo& scene,
                     const graph::CompileOptions& options = {},
                     std::vector<std::string>* notes = nullptr);

} // namespace ag
