// Recording one frame into a command buffer: uploads from staging, every step behind exactly
// the plan's barriers, the final barriers, the history copies and the readbacks to staging.
#include "engine/graph/executor_impl.h"

namespace ag::graph {

namespace {

using Impl = Executor::Impl;
using detail::aspect_of;

// One draw with dynamic rendering: attachments cleared on load, stored at the end.
void record_draw(VkCommandBuffer cmd, const Impl::StepObjects& so, uint32_t index_count) {
    std::vector<VkRenderingAttachmentInfo> colors;
    for (size_t i = 0; i < so.color_views.size(); ++i) {
        VkRenderingAttachmentInfo a{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
        a.imageView = so.color_views[i];
        a.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
        a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        a.clearValue.color = so.clears[i];
        colors.push_back(a);
    }
    VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depth.imageView = so.depth_view;
    depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    depth.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo info{VK_STRUCTURE_TYPE_RENDERING_INFO};
    info.renderArea = {{0, 0}, so.extent};
    info.layerCount = 1;
    info.colorAttachmentCount = uint32_t(colors.size());
    info.pColorAttachments = colors.data();
    if (so.depth_view) info.pDepthAttachment = &depth;
    vkCmdBeginRendering(cmd, &info);
    VkViewport viewport{0, 0, float(so.extent.width), float(so.extent.height), 0, 1};
    VkRect2D scissor{{0, 0}, so.extent};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &so.vertices, &offset);
    vkCmdBindIndexBuffer(cmd, so.indices, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, index_count, 1, 0, 0, 0);
    vkCmdEndRendering(cmd);
}

// The plan's barriers as Vulkan ones, gathered and recorded as one vkCmdPipelineBarrier2.
class BarrierBatch {
  public:
    // chain: the GPU path. A barrier with no first scope (a first use that discards) then
    // waits in its own stages instead, which chains it onto the frame-start barrier: with
    // frames in flight, the previous frame's accesses to that memory come first.
    BarrierBatch(const Impl& m, const Plan& plan, bool chain = false)
        : m_(m), plan_(plan), chain_(chain) {}

    void add(Barrier b) {
        if (chain_ && b.src_stage == VK_PIPELINE_STAGE_2_NONE) b.src_stage = b.dst_stage;
        const Graph& g = plan_.graph;
        const uint32_t phys = plan_.resources[b.resource].physical;
        if (g.resource(b.resource).kind == ResourceKind::Image) {
            VkImageMemoryBarrier2 ib{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
            ib.srcStageMask = b.src_stage;
            ib.srcAccessMask = b.src_access;
            ib.dstStageMask = b.dst_stage;
            ib.dstAccessMask = b.dst_access;
            ib.oldLayout = b.old_layout;
            ib.newLayout = b.new_layout;
            ib.srcQueueFamilyIndex = ib.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            ib.image = m_.bound[phys];
            ib.subresourceRange = {aspect_of(g.resource(b.resource).image.format), b.base_mip,
                                   b.mip_count, 0, 1};
            images_.push_back(ib);
        } else {
            VkBufferMemoryBarrier2 bb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
            bb.srcStageMask = b.src_stage;
            bb.srcAccessMask = b.src_access;
            bb.dstStageMask = b.dst_stage;
            bb.dstAccessMask = b.dst_access;
            bb.srcQueueFamilyIndex = bb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            bb.buffer = m_.buffers[phys].buffer;
            bb.size = VK_WHOLE_SIZE;
            buffers_.push_back(bb);
        }
    }
    void add(const std::vector<Barrier>& bs) {
        for (const Barrier& b : bs)
            add(b);
    }

    // Records what was added (nothing when empty) and starts a new batch.
    void emit(VkCommandBuffer cmd, const VkMemoryBarrier2* global = nullptr) {
        if (!images_.empty() || !buffers_.empty() || global) {
            VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
            dep.imageMemoryBarrierCount = uint32_t(images_.size());
            dep.pImageMemoryBarriers = images_.data();
            dep.bufferMemoryBarrierCount = uint32_t(buffers_.size());
            dep.pBufferMemoryBarriers = buffers_.data();
            dep.memoryBarrierCount = global ? 1 : 0;
            dep.pMemoryBarriers = global;
            vkCmdPipelineBarrier2(cmd, &dep);
        }
        images_.clear();
        buffers_.clear();
    }

  private:
    const Impl& m_;
    const Plan& plan_;
    bool chain_ = false;
    std::vector<VkImageMemoryBarrier2> images_;
    std::vector<VkBufferMemoryBarrier2> buffers_;
};

// Uploads: the plan starts imported resources in import_access(). A history resource is
// uploaded (zeros) before the first frame only; after that it holds the previous frame's
// state, left by the copy at the end of that frame in the same state an upload leaves.
// Small buffers of the GPU path are written inline instead (vkCmdUpdateBuffer: also a
// transfer write, so the plan's state after it is the same).
void record_uploads(const Impl& m, const Plan& plan, VkCommandBuffer cmd,
                    const Impl::FrameSource& source) {
    const Graph& g = plan.graph;
    auto uploaded = [&](ResourceId r) { return !g.resource(r).history || m.frames == 0; };
    BarrierBatch batch(m, plan, source.after_previous_frame);
    for (auto& [r, staging] : *source.uploads) {
        if (g.resource(r).kind != ResourceKind::Image || !uploaded(r)) continue;
        Barrier b;
        b.resource = r;
        b.mip_count = g.resource(r).image.mips;
        b.src_stage = VK_PIPELINE_STAGE_2_NONE;
        b.dst_stage = import_access().stage;
        b.dst_access = import_access().access;
        b.new_layout = import_access().layout;
        batch.add(b);
    }
    batch.emit(cmd);
    for (auto& [r, staging] : *source.uploads) {
        if (!uploaded(r)) continue;
        const uint32_t phys = plan.resources[r].physical;
        const std::vector<uint8_t>* inline_data = nullptr;
        if (source.inline_buffers)
            if (auto it = source.inline_buffers->find(r); it != source.inline_buffers->end())
                inline_data = it->second;
        if (inline_data) {
            vkCmdUpdateBuffer(cmd, m.buffers[phys].buffer, 0, inline_data->size(),
                              inline_data->data());
        } else if (g.resource(r).kind == ResourceKind::Image) {
            VkBufferImageCopy copy{};
            copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            copy.imageExtent = {plan.resources[r].extent.width, plan.resources[r].extent.height, 1};
            vkCmdCopyBufferToImage(cmd, staging.buffer, m.bound[phys],
                                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
        } else {
            VkBufferCopy copy{0, 0, staging.bytes};
            vkCmdCopyBuffer(cmd, staging.buffer, m.buffers[phys].buffer, 1, &copy);
        }
    }
}

// A compute dispatch or a raster draw, with the step's pipeline, set and push constants.
void record_pass(VkCommandBuffer cmd, const Pass& pass, const Impl::StepObjects& so,
                 uint32_t slot) {
    const RasterWork* raster = pass.raster();
    const VkPipelineBindPoint point =
        raster ? VK_PIPELINE_BIND_POINT_GRAPHICS : VK_PIPELINE_BIND_POINT_COMPUTE;
    vkCmdBindPipeline(cmd, point, so.pipeline);
    if (!so.sets.empty())
        vkCmdBindDescriptorSets(cmd, point, so.layout, 0, 1, &so.sets[slot], 0, nullptr);
    if (const std::vector<uint8_t>& push = pass.push_constants(); !push.empty())
        vkCmdPushConstants(cmd, so.layout, so.stages, 0, uint32_t(push.size()), push.data());
    if (raster)
        record_draw(cmd, so, raster->index_count);
    else
        vkCmdDispatch(cmd, so.groups[0], so.groups[1], so.groups[2]);
}

// The host phase's copy into a host image of another format: texel bytes unchanged
// (engine/graph/host_targets.h); the plan's barriers left source and destination in the
// transfer layouts.
void record_copy(const Impl& m, const Plan& plan, VkCommandBuffer cmd, const Pass& pass) {
    const ResourceId src = pass.uses[0].resource, dst = pass.uses[1].resource;
    VkImageCopy copy{};
    copy.srcSubresource = copy.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.extent = {plan.resources[dst].extent.width, plan.resources[dst].extent.height, 1};
    vkCmdCopyImage(cmd, m.bound[plan.resources[src].physical], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                   m.bound[plan.resources[dst].physical], VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                   &copy);
}

bool same(const Access& a, const Access& b) {
    return a.stage == b.stage && a.access == b.access && a.layout == b.layout;
}

// A host image's per-frame boundary states (HostImage::before/after) against those the plan
// was built with: barriers from this frame's `before` to the built one, or from the built
// `after` to this frame's. A graph that discards the image at its first use (built before
// UNDEFINED) needs no layout from the host, only its accesses done: `global` then carries
// them, to everything after.
void boundary_adapters(const Plan& plan, const Impl::FrameSource& source, bool before,
                       BarrierBatch& batch, VkMemoryBarrier2& global, bool& use_global) {
    if (!source.host_images) return;
    const Graph& g = plan.graph;
    for (const HostBoundary& h : plan.host) {
        if (!plan.resources[h.resource].used) continue;
        auto it = source.host_images->find(g.resource(h.resource).name);
        if (it == source.host_images->end()) continue;
        const std::optional<Access>& given = before ? it->second.before : it->second.after;
        const Access& built = before ? h.before : h.after;
        if (!given || same(*given, built)) continue;
        const Access& from = before ? *given : built;
        const Access& to = before ? built : *given;
        if (before && built.layout == VK_IMAGE_LAYOUT_UNDEFINED) {
            global.srcStageMask |= from.stage;
            global.srcAccessMask |= from.access;
            use_global = true;
            continue;
        }
        Barrier b;
        b.resource = h.resource;
        b.src_stage = from.stage;
        b.src_access = from.access;
        b.old_layout = from.layout;
        b.dst_stage = to.stage ? to.stage : VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        b.dst_access = to.access;
        b.new_layout = to.layout;
        batch.add(b);
    }
}

void emit_boundary_adapters(const Impl& m, const Plan& plan, VkCommandBuffer cmd,
                            const Impl::FrameSource& source, bool before) {
    BarrierBatch batch(m, plan);
    VkMemoryBarrier2 global{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    global.dstStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    global.dstAccessMask = VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT;
    bool use_global = false;
    boundary_adapters(plan, source, before, batch, global, use_global);
    batch.emit(cmd, use_global ? &global : nullptr);
}

// The graph: exactly the plan's barriers, then the final ones (with a host's per-frame
// boundary states, the adapters of boundary_adapters before and after them).
void record_steps(const Impl& m, const vk::Context& ctx, const Plan& plan, VkCommandBuffer cmd,
                  const Impl::FrameSource& source) {
    const Graph& g = plan.graph;
    const uint32_t slot = source.slot;
    emit_boundary_adapters(m, plan, cmd, source, true);
    BarrierBatch batch(m, plan, source.after_previous_frame);
    for (size_t i = 0; i < plan.steps.size(); ++i) {
        const Step& step = plan.steps[i];
        const Pass& pass = g.passes()[step.pass];
        const Impl::StepObjects& so = m.steps[i];
        ctx.begin_label(cmd, pass.name);
        if (m.timestamps)
            vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, m.queries[slot],
                                 uint32_t(2 * i));
        batch.add(step.barriers);
        batch.emit(cmd);
        if (pass.kind() == PassKind::Copy)
            record_copy(m, plan, cmd, pass);
        else
            record_pass(cmd, pass, so, slot);
        if (m.timestamps)
            vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_BOTTOM_OF_PIPE_BIT, m.queries[slot],
                                 uint32_t(2 * i + 1));
        ctx.end_label(cmd);
    }
    batch.add(plan.final_barriers);
    batch.emit(cmd);
    emit_boundary_adapters(m, plan, cmd, source, false);
}

// History: next -> prev. The final barriers left both in export_access (transfer source);
// prev becomes a transfer destination after every command of the frame (a buffer read by a
// shader needs no final barrier, so its reads are ordered here), and after the copy it is as
// an upload leaves it.
void record_history(const Impl& m, const Plan& plan, VkCommandBuffer cmd) {
    const Graph& g = plan.graph;
    BarrierBatch batch(m, plan);
    for (auto [prev, next] : g.histories()) {
        Barrier b;
        b.resource = prev;
        b.src_stage = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        b.dst_stage = import_access().stage;
        b.dst_access = import_access().access;
        b.old_layout = export_access().layout;
        b.new_layout = import_access().layout;
        batch.add(b);
    }
    batch.emit(cmd);
    for (auto [prev, next] : g.histories()) {
        const uint32_t from = plan.resources[next].physical, to = plan.resources[prev].physical;
        if (g.resource(prev).kind == ResourceKind::Image) {
            VkImageCopy copy{};
            copy.srcSubresource = copy.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            copy.extent = {plan.resources[prev].extent.width, plan.resources[prev].extent.height,
                           1};
            vkCmdCopyImage(cmd, m.bound[from], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, m.bound[to],
                           VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
        } else {
            VkBufferCopy copy{0, 0, g.resource(prev).buffer_bytes};
            vkCmdCopyBuffer(cmd, m.buffers[from].buffer, m.buffers[to].buffer, 1, &copy);
        }
    }
}

// Readbacks: the plan leaves exported resources in export_access(); the host reads staging
// after the frame's fence.
void record_readbacks(const Impl& m, const Plan& plan, VkCommandBuffer cmd) {
    const Graph& g = plan.graph;
    for (auto& [r, staging] : m.staging_out) {
        const uint32_t phys = plan.resources[r].physical;
        if (g.resource(r).kind == ResourceKind::Image) {
            VkBufferImageCopy copy{};
            copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            copy.imageExtent = {plan.resources[r].extent.width, plan.resources[r].extent.height, 1};
            vkCmdCopyImageToBuffer(cmd, m.bound[phys], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                   staging.buffer, 1, &copy);
        } else {
            VkBufferCopy copy{0, 0, staging.bytes};
            vkCmdCopyBuffer(cmd, m.buffers[phys].buffer, staging.buffer, 1, &copy);
        }
    }
    VkMemoryBarrier2 host{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    host.srcStageMask = VK_PIPELINE_STAGE_2_TRANSFER_BIT;
    host.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    host.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
    host.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
    BarrierBatch(m, plan).emit(cmd, &host);
}

// The plan assumes a frame starts after every access of the previous one (the CPU path
// waits for it). Frames in flight on one queue get that from one global barrier: the
// previous frame's writes (and reads: the first scope is execution) before any of this one.
void record_after_previous_frame(const Impl& m, const Plan& plan, VkCommandBuffer cmd) {
    VkMemoryBarrier2 all{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    all.srcStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    all.srcAccessMask = VK_ACCESS_2_MEMORY_WRITE_BIT;
    all.dstStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    all.dstAccessMask = VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT;
    BarrierBatch(m, plan).emit(cmd, &all);
}

} // namespace

void Executor::Impl::record_frame(const vk::Context& ctx, const Plan& plan, VkCommandBuffer cmd,
                                  const FrameSource& source) const {
    if (timestamps)
        vkCmdResetQueryPool(cmd, queries[source.slot], 0, uint32_t(plan.steps.size() * 2));
    if (source.after_previous_frame) record_after_previous_frame(*this, plan, cmd);
    record_uploads(*this, plan, cmd, source);
    record_steps(*this, ctx, plan, cmd, source);
    record_history(*this, plan, cmd);
    if (source.readback) record_readbacks(*this, plan, cmd);
}

} // namespace ag::graph
