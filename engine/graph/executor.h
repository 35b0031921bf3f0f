#pragma once
// Records and runs a compiled plan: physical images and buffers, descriptor sets,
// pipelines, the plan's barriers (exactly those, no others inside the graph), per-pass
// GPU timestamps, and the upload/readback of imported and exported resources.
#include "engine/graph/plan.h"
#include "engine/io/image.h"
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace ag::graph {

struct PassTiming {
    std::string name;
    double ms = 0;
};

struct ExecutorOptions {
    // Run the hazard verifier on the plan first (tests switch it off to prove that
    // validation catches what a broken plan does).
    bool verify = true;
};

class Executor {
  public:
    Executor(vk::Context& ctx, vk::ShaderCompiler& shaders, Plan plan,
             const ExecutorOptions& options = {});
    ~Executor();
    Executor(const Executor&) = delete;
    Executor& operator=(const Executor&) = delete;

    // Contents of an imported image (channels are widened or narrowed to the format's).
    void upload(const std::string& resource, const Image& image);
    void upload_buffer(const std::string& resource, const void* data, size_t bytes);
    // Records, submits and waits for: uploads, every step, readbacks.
    void run();
    Image download(const std::string& resource) const;
    std::vector<uint8_t> download_buffer(const std::string& resource) const;

    const Plan& plan() const { return plan_; }
    const std::vector<PassTiming>& timings() const { return timings_; }
    double gpu_frame_ms() const { return frame_ms_; }

    struct Impl; // Vulkan objects, defined in executor.cpp

  private:
    vk::Context& ctx_;
    Plan plan_;
    std::unique_ptr<Impl> impl_;
    std::vector<PassTiming> timings_;
    double frame_ms_ = 0;
};

} // namespace ag::graph
