#pragma once
// Records and runs a compiled plan: physical images and buffers, descriptor sets,
// pipelines, the plan's barriers (exactly those, no others inside the graph), per-pass
// GPU timestamps, and the upload/readback of imported and exported resources.
// Two ways to run it: run() (the CPU path: uploads from staging, the graph, readbacks,
// submitted and waited for) and record() (the GPU path: the graph recorded into the host's
// command buffer with the host's images bound at the boundary; docs/embedding.md).
#include "engine/graph/plan.h"
#include "engine/io/image.h"
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ag::graph {

struct PassTiming {
    std::string name;
    double ms = 0;
};

// Where the constructor's time went (wall ms), for the warm-start benchmark.
struct SetupTimes {
    double allocate_ms = 0;    // images, buffers, staging, samplers
    double pipelines_ms = 0;   // every step's SPIR-V, shader modules and pipeline, on `threads`
    double spirv_ms = 0;       // of which, summed over the threads: SPIR-V from the compiler
    double create_ms = 0;      // and vkCreate*Pipelines (on lavapipe its LLVM compile)
    double descriptors_ms = 0; // descriptor pool, sets and writes, attachments, queries
    unsigned threads = 1;
    unsigned pipelines = 0; // created: steps of one shape share one
};

struct ExecutorOptions {
    // Run the hazard verifier on the plan first (tests switch it off to prove that
    // validation catches what a broken plan does).
    bool verify = true;
    // Frames the host records before waiting for the oldest (record()): descriptor sets and
    // timestamp queries are kept once per frame slot. 1 for the CPU path.
    uint32_t frames_in_flight = 1;
    // Pipeline-creating threads; 0: one per core up to 4, one on a CPU device (measured).
    unsigned pipeline_threads = 0;
};

// One of the host's images, bound to a resource of Plan::host for one recorded frame.
struct HostImage {
    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE; // 2D, mip 0, layer 0, the resource's format
    // How the host created the image (Vulkan has no query for these): Pipeline::record
    // checks them against host_requirements() before it records anything. All three are
    // required: one left at its default (UNDEFINED, 0x0, 0) is an error naming it.
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent2D extent = {0, 0};
    VkImageUsageFlags usage = 0;
    // This frame's states at the boundary, where they differ from the ones the pipeline was
    // built with (HostBinding::before/after; e.g. an input the host wrote by a copy this
    // frame and by a shader the next): record() adds a barrier from `before` to the built
    // state ahead of the graph, and one from the built `after` to `after` behind it. The
    // plan the verifier checked stays as it is. `after` may not be UNDEFINED.
    std::optional<Access> before, after;
};

struct RecordInputs {
    std::map<std::string, HostImage> images; // every resource of Plan::host, by name
    // Small imported buffers (frame constants) written into the command buffer itself
    // (vkCmdUpdateBuffer, at most 65536 bytes each), by name.
    std::map<std::string, std::vector<uint8_t>> buffers;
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

    // The GPU path. seal_for_recording() copies what upload()/upload_buffer() left in
    // staging into device-local memory once (one submit and wait) and frees every
    // host-visible buffer; after it run() and download() are refused.
    void seal_for_recording();
    // Records the whole graph into the host's command buffer: no submit, no wait, no
    // host-visible memory. `frame` is the host's frame counter; frame slot
    // frame % frames_in_flight is reused, so the host must know frame - frames_in_flight
    // finished before calling this (its fence). The host submits cmd on Context::queue()'s
    // family.
    void record(VkCommandBuffer cmd, uint64_t frame, const RecordInputs& inputs);
    // Per-pass GPU timings of a recorded frame that the host knows has finished; empty
    // when the device has no timestamps or the slot has since been reused.
    std::vector<PassTiming> frame_timings(uint64_t frame) const;
    // Bytes of host-visible memory the executor holds (0 once sealed).
    uint64_t host_visible_bytes() const;
    Image download(const std::string& resource) const;
    std::vector<uint8_t> download_buffer(const std::string& resource) const;

    const Plan& plan() const { return plan_; }
    const std::vector<PassTiming>& timings() const { return timings_; }
    double gpu_frame_ms() const { return frame_ms_; }
    const SetupTimes& setup_times() const;

    struct Impl; // Vulkan objects and the executor's steps, in executor_impl.h

  private:
    void read_timings(); // of the frame just finished
    bool read_slot_timings(uint32_t slot, std::vector<PassTiming>& out, double* frame_ms) const;
    vk::Context& ctx_;
    Plan plan_;
    std::unique_ptr<Impl> impl_;
    std::vector<PassTiming> timings_;
    double frame_ms_ = 0;
};

} // namespace ag::graph
