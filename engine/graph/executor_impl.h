#pragma once
// Inside the executor: its Vulkan objects and the named steps that make and use them.
//   executor_alloc.cpp      allocation: physical images/buffers, staging, views, samplers, queries
//   executor_pipelines.cpp  pipelines, descriptor pool and the descriptor writes of each step
//   executor_record.cpp     recording one frame: uploads, steps, final barriers, history, readbacks
//   executor_transfer.cpp   the CPU side: staging conversion, readback and timings
// executor.cpp runs these in order.
#include "engine/graph/executor.h"

#include <functional>
#include <map>
#include <tuple>
#include <vector>

namespace ag::graph {

struct Executor::Impl {
    struct Memory {
        VkDeviceMemory memory = VK_NULL_HANDLE;
        void* mapped = nullptr;
    };
    struct PhysImage {
        VkImage image = VK_NULL_HANDLE;
        Memory mem;
    };
    struct Buffer {
        VkBuffer buffer = VK_NULL_HANDLE;
        Memory mem;
        VkDeviceSize bytes = 0;
    };
    struct StepObjects {
        VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
        VkPipelineLayout layout = VK_NULL_HANDLE;
        VkPipeline pipeline = VK_NULL_HANDLE;
        std::vector<VkDescriptorSet> sets; // one per frame slot; empty without bindings
        std::vector<uint32_t> binding_of;  // each use's binding number, from the SPIR-V
        uint32_t groups[3] = {1, 1, 1};
        VkShaderStageFlags stages = VK_SHADER_STAGE_COMPUTE_BIT;
        // The layouts and pipeline are an earlier step's of the same shape (not destroyed
        // with this step): see create_step_pipelines.
        bool shares_pipeline = false;
        // Raster passes only:
        std::vector<VkImageView> color_views;
        std::vector<VkClearColorValue> clears;
        VkImageView depth_view = VK_NULL_HANDLE;
        VkExtent2D extent{};
        VkBuffer vertices = VK_NULL_HANDLE, indices = VK_NULL_HANDLE;
    };

    VkDevice device = VK_NULL_HANDLE;
    const VkAllocationCallbacks* allocator = nullptr; // the host's (HostDevice), else none
    const vk::Context* namer = nullptr; // debug names where no Context is passed (views, sets)
    uint32_t slots = 1;                 // frame slots (ExecutorOptions::frames_in_flight)
    std::vector<PhysImage> images;      // by physical index (empty for buffers and host images)
    std::vector<Buffer> buffers;        // by physical index (empty for images)
    // The image each physical is this frame: its own, or the host's for Plan::host ones.
    std::vector<VkImage> bound;
    std::vector<int> host_of; // by physical index: index into Plan::host, or -1
    // Per frame slot, the host view each host physical's descriptors point at.
    std::vector<std::map<uint32_t, VkImageView>> slot_views;
    std::vector<uint64_t> slot_frame; // the frame last recorded into each slot
    std::map<ResourceId, Buffer> staging_in, staging_out;
    // After seal_for_recording: device-local copies of staging_in, the GPU path's uploads.
    std::map<ResourceId, Buffer> resident_in;
    bool sealed = false;
    std::map<std::tuple<uint32_t, uint32_t, uint32_t>, VkImageView> views;
    VkSampler linear = VK_NULL_HANDLE, nearest = VK_NULL_HANDLE;
    std::vector<StepObjects> steps;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    std::vector<VkQueryPool> queries; // one per frame slot
    bool timestamps = false;
    SetupTimes setup;
    uint64_t frames = 0; // frames run: history resources hold the last one's state after 1

    ~Impl();

    // ---- allocation (executor_alloc.cpp) ----
    void allocate_physicals(vk::Context& ctx, const Plan& plan);
    void allocate_staging(vk::Context& ctx, const Plan& plan);
    void create_samplers();
    void create_timestamp_queries(vk::Context& ctx, const Plan& plan);
    // One view per (physical image, mip range), made on first use.
    VkImageView view_of(const Plan& plan, ResourceId r, uint32_t base_mip, uint32_t mip_count);

    // ---- pipelines and descriptors (executor_pipelines.cpp) ----
    void create_descriptor_pool(const Plan& plan);
    // Every step's pipeline, on `threads` threads (0: ExecutorOptions' default); sizes
    // `steps` and fills setup's pipeline times.
    void create_step_pipelines(vk::Context& ctx, vk::ShaderCompiler& shaders, const Plan& plan,
                               unsigned threads);
    // Set layout, pipeline layout and pipeline of step i; adds its times to `t`.
    void create_step_pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders, const Plan& plan,
                              size_t i, SetupTimes& t);
    // The sets of step i, every slot; bindings of host images are written by record.
    void write_step_descriptors(const Plan& plan, size_t i);
    // Points slot's descriptors of host physical `phys` at `view`.
    void write_host_descriptors(const Plan& plan, uint32_t slot, uint32_t phys, VkImageView view);
    // The descriptor writes of step i for the uses `which` selects, in slots [first, end).
    void write_descriptors(const Plan& plan, size_t i, const std::function<bool(const Use&)>& which,
                           const std::function<VkImageView(const Use&)>& view, uint32_t first_slot,
                           uint32_t end_slot);
    // Attachments and vertex/index buffers of a raster step, workgroup counts of a compute one.
    void bind_step_targets(const Plan& plan, size_t i);

    // ---- recording (executor_record.cpp) ----
    // What a frame's recording draws on: the CPU path uploads from staging and reads back;
    // the GPU path uploads from resident copies (and inline buffers) and reads nothing back.
    struct FrameSource {
        uint32_t slot = 0;
        // The GPU path's host images, for their per-frame boundary states (HostImage).
        const std::map<std::string, HostImage>* host_images = nullptr;
        const std::map<ResourceId, Buffer>* uploads = nullptr;
        const std::map<ResourceId, const std::vector<uint8_t>*>* inline_buffers = nullptr;
        bool readback = true;
        bool after_previous_frame = false; // a barrier behind everything submitted before
    };
    void record_frame(const vk::Context& ctx, const Plan& plan, VkCommandBuffer cmd,
                      const FrameSource& source) const;
};

namespace detail {
// `name`: its debug name (the buffer and its memory).
Executor::Impl::Buffer make_buffer(vk::Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage,
                                   bool host, const std::string& name);
VkImageAspectFlags aspect_of(Format f);
uint64_t mip0_bytes(const Plan& plan, ResourceId r);
VkDescriptorType descriptor_type(Usage u);
} // namespace detail

} // namespace ag::graph
