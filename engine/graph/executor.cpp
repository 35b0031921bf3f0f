// The executor's two entry points, each a sequence of the named steps of executor_impl.h.
#include "engine/graph/executor.h"

#include "engine/base/error.h"
#include "engine/graph/device_fit.h"
#include "engine/graph/executor_impl.h"
#include "engine/graph/verifier.h"
#include "engine/vk/barrier.h"

#include <algorithm>
#include <chrono>

namespace ag::graph {

namespace {

void check_plan(const Plan& plan, const ExecutorOptions& options) {
    if (options.verify) {
        const auto problems = verify(plan);
        if (!problems.empty()) {
            std::string all;
            for (auto& p : problems)
                all += "\n  " + p;
            fail_runtime("hazard verifier rejected the plan:" + all);
        }
    }
    const Graph& g = plan.graph;
    for (auto [prev, next] : g.histories()) {
        const Extent a = plan.resources[prev].extent, b = plan.resources[next].extent;
        if (g.resource(prev).kind == ResourceKind::Image &&
            (a.width != b.width || a.height != b.height))
            fail_config("render graph: history '" + g.resource(prev).name + "' is " +
                        std::to_string(a.width) + "x" + std::to_string(a.height) + " but '" +
                        g.resource(next).name + "' is " + std::to_string(b.width) + "x" +
                        std::to_string(b.height));
    }
}

} // namespace

Executor::Executor(vk::Context& ctx, vk::ShaderCompiler& shaders, Plan plan,
                   const ExecutorOptions& options)
    : ctx_(ctx), plan_(std::move(plan)), impl_(std::make_unique<Impl>()) {
    check_plan(plan_, options);
    check_fits_device(plan_, device_limits(ctx)); // before anything is created
    Impl& m = *impl_;
    m.device = ctx.device();
    m.allocator = ctx.allocator();
    m.namer = &ctx;
    m.slots = std::max(1u, options.frames_in_flight);
    m.slot_views.resize(m.slots);
    m.slot_frame.assign(m.slots, ~uint64_t(0));
    using clock = std::chrono::steady_clock;
    auto ms_since = [](clock::time_point t) {
        return std::chrono::duration<double, std::milli>(clock::now() - t).count();
    };
    // Allocation.
    const auto t_alloc = clock::now();
    m.allocate_physicals(ctx, plan_);
    m.allocate_staging(ctx, plan_);
    // The parameters of long fused chains are the plan's own constants (fusion.h).
    for (const FusedGroup& f : plan_.fused)
        if (f.params != kNoResource)
            upload_buffer(plan_.graph.resource(f.params).name, f.param_bytes.data(),
                          f.param_bytes.size());
    m.create_samplers();
    m.setup.allocate_ms = ms_since(t_alloc);
    // Pipelines (in parallel), then the descriptor writes, one set per step.
    m.create_step_pipelines(ctx, shaders, plan_, options.pipeline_threads);
    const auto t_sets = clock::now();
    m.create_descriptor_pool(plan_);
    for (size_t i = 0; i < plan_.steps.size(); ++i) {
        m.write_step_descriptors(plan_, i);
        m.bind_step_targets(plan_, i);
    }
    m.create_timestamp_queries(ctx, plan_);
    m.setup.descriptors_ms = ms_since(t_sets);
}

const SetupTimes& Executor::setup_times() const {
    return impl_->setup;
}

Executor::~Executor() = default;

void Executor::run() {
    Impl& m = *impl_;
    if (m.sealed) fail_runtime("run: this executor records into the host's command buffers");
    if (!plan_.host.empty()) fail_runtime("run: the plan has host images; use record()");
    Impl::FrameSource source;
    source.uploads = &m.staging_in;
    ctx_.submit_and_wait([&](VkCommandBuffer cmd) { m.record_frame(ctx_, plan_, cmd, source); });
    ++m.frames;
    read_timings();
}

void Executor::seal_for_recording() {
    Impl& m = *impl_;
    if (m.sealed) return;
    for (auto& [r, staging] : m.staging_in)
        m.resident_in[r] =
            detail::make_buffer(ctx_, staging.bytes,
                                VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                false, plan_.graph.resource(r).name + " (resident upload)");
    // Once, at setup: the host's writes to coherent staging are visible to this submission.
    ctx_.submit_and_wait([&](VkCommandBuffer cmd) {
        for (auto& [r, staging] : m.staging_in) {
            VkBufferCopy copy{0, 0, staging.bytes};
            vkCmdCopyBuffer(cmd, staging.buffer, m.resident_in[r].buffer, 1, &copy);
        }
        // Every later frame's upload copies read these.
        vk::memory_barrier(cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                           VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    });
    auto free_all = [&](std::map<ResourceId, Impl::Buffer>& buffers) {
        for (auto& [r, b] : buffers) {
            vkDestroyBuffer(m.device, b.buffer, m.allocator);
            vkFreeMemory(m.device, b.mem.memory, m.allocator);
        }
        buffers.clear();
    };
    free_all(m.staging_in);
    free_all(m.staging_out);
    m.sealed = true;
}

void Executor::record(VkCommandBuffer cmd, uint64_t frame, const RecordInputs& inputs) {
    Impl& m = *impl_;
    const Graph& g = plan_.graph;
    if (!m.sealed) fail_runtime("record: call seal_for_recording() first");
    const uint32_t slot = uint32_t(frame % m.slots);
    for (const HostBoundary& h : plan_.host) {
        if (!plan_.resources[h.resource].used) continue;
        const std::string& name = g.resource(h.resource).name;
        auto it = inputs.images.find(name);
        if (it == inputs.images.end() || !it->second.image || !it->second.view)
            fail_runtime("record: no host image given for '" + name + "'");
        const uint32_t phys = plan_.resources[h.resource].physical;
        m.bound[phys] = it->second.image;
        if (it->second.after && it->second.after->layout == VK_IMAGE_LAYOUT_UNDEFINED)
            fail_runtime("record: host image '" + name +
                         "': its `after` layout is UNDEFINED (a state an image can be left in "
                         "has a layout)");
        // The slot's sets are not in use: the host has seen frame - frames_in_flight finish.
        VkImageView& written = m.slot_views[slot][phys];
        if (written != it->second.view) {
            m.write_host_descriptors(plan_, slot, phys, it->second.view);
            written = it->second.view;
        }
    }
    std::map<ResourceId, const std::vector<uint8_t>*> inline_buffers;
    for (auto& [name, bytes] : inputs.buffers) {
        const ResourceId r = g.find_resource(name);
        auto it = m.resident_in.find(r);
        if (r == kNoResource || g.resource(r).kind != ResourceKind::Buffer)
            fail_runtime("record: '" + name + "' is not an imported buffer of the graph");
        if (it == m.resident_in.end()) continue; // culled
        if (bytes.empty() || bytes.size() % 4 || bytes.size() > 65536 ||
            bytes.size() > it->second.bytes)
            fail_runtime("record: " + std::to_string(bytes.size()) + " bytes for '" + name +
                         "' (a multiple of 4, at most 65536 and the buffer's size)");
        inline_buffers[r] = &bytes;
    }
    Impl::FrameSource source;
    source.slot = slot;
    source.host_images = &inputs.images;
    source.uploads = &m.resident_in;
    source.inline_buffers = &inline_buffers;
    source.readback = false;
    source.after_previous_frame = true;
    m.record_frame(ctx_, plan_, cmd, source);
    m.slot_frame[slot] = frame;
    ++m.frames;
}

uint64_t Executor::host_visible_bytes() const {
    uint64_t total = 0;
    for (auto* staging : {&impl_->staging_in, &impl_->staging_out})
        for (auto& [r, b] : *staging)
            total += b.bytes;
    return total;
}

} // namespace ag::graph
