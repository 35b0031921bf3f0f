// Allocation: the physical images and buffers of the plan, staging for the CPU path,
// image views, samplers and the timestamp query pool.
#include "engine/base/error.h"
#include "engine/graph/executor_impl.h"
#include "engine/graph/host_targets.h"
#include "engine/vk/check.h"

#include <cstring>

namespace ag::graph {

using vk::check;

Executor::Impl::~Impl() {
    if (!device) return;
    for (auto& s : steps) {
        if (s.shares_pipeline) continue;
        vkDestroyPipeline(device, s.pipeline, allocator);
        vkDestroyPipelineLayout(device, s.layout, allocator);
        vkDestroyDescriptorSetLayout(device, s.set_layout, allocator);
    }
    vkDestroyDescriptorPool(device, pool, allocator);
    for (VkQueryPool q : queries)
        vkDestroyQueryPool(device, q, allocator);
    for (auto& [k, v] : views)
        vkDestroyImageView(device, v, allocator);
    vkDestroySampler(device, linear, allocator);
    vkDestroySampler(device, nearest, allocator);
    for (auto& i : images) {
        vkDestroyImage(device, i.image, allocator);
        vkFreeMemory(device, i.mem.memory, allocator);
    }
    auto free_buffer = [&](Buffer& b) {
        vkDestroyBuffer(device, b.buffer, allocator);
        vkFreeMemory(device, b.mem.memory, allocator);
    };
    for (auto& b : buffers)
        free_buffer(b);
    for (auto& [k, b] : staging_in)
        free_buffer(b);
    for (auto& [k, b] : staging_out)
        free_buffer(b);
    for (auto& [k, b] : resident_in)
        free_buffer(b);
}

namespace detail {

Executor::Impl::Buffer make_buffer(vk::Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage,
                                   bool host, const std::string& name) {
    Executor::Impl::Buffer b;
    b.bytes = bytes;
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = bytes;
    info.usage = usage;
    check(vkCreateBuffer(ctx.device(), &info, ctx.allocator(), &b.buffer), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(ctx.device(), b.buffer, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex =
        ctx.find_memory_type(req.memoryTypeBits, host ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                            VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                                      : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    check(vkAllocateMemory(ctx.device(), &alloc, ctx.allocator(), &b.mem.memory),
          "vkAllocateMemory");
    check(vkBindBufferMemory(ctx.device(), b.buffer, b.mem.memory, 0), "vkBindBufferMemory");
    ctx.set_name(uint64_t(b.buffer), VK_OBJECT_TYPE_BUFFER, name);
    ctx.set_name(uint64_t(b.mem.memory), VK_OBJECT_TYPE_DEVICE_MEMORY, name);
    if (host)
        check(vkMapMemory(ctx.device(), b.mem.memory, 0, bytes, 0, &b.mem.mapped), "vkMapMemory");
    return b;
}

VkImageAspectFlags aspect_of(Format f) {
    return format_is_depth(f) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}

uint64_t mip0_bytes(const Plan& plan, ResourceId r) {
    const Resource& res = plan.graph.resource(r);
    if (res.kind == ResourceKind::Buffer) return res.buffer_bytes;
    const Extent e = plan.resources[r].extent;
    return uint64_t(e.width) * e.height * format_bytes(res.image.format);
}

} // namespace detail

using detail::aspect_of;
using detail::make_buffer;
using detail::mip0_bytes;

namespace {

// The host image's format must allow what the plan does with it on this device (the
// compiler's host phase chose a copy where no shader can write the format at all).
void check_host_format(vk::Context& ctx, const Plan& plan, const HostBoundary& h) {
    const Resource& res = plan.graph.resource(h.resource);
    const VkFormat format =
        h.format != VK_FORMAT_UNDEFINED ? h.format : vk_format(res.image.format);
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), format, &fp);
    for (const Step& step : plan.steps)
        for (const Use& u : plan.graph.passes()[step.pass].uses) {
            if (u.resource != h.resource) continue;
            const bool copy = u.usage == Usage::CopyDest || u.usage == Usage::CopySource;
            const VkFormatFeatureFlags need =
                u.usage == Usage::CopyDest     ? VK_FORMAT_FEATURE_TRANSFER_DST_BIT
                : u.usage == Usage::CopySource ? VK_FORMAT_FEATURE_TRANSFER_SRC_BIT
                : u.usage == Usage::Sampled    ? VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT
                                               : VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
            if (!(fp.optimalTilingFeatures & need))
                fail_runtime(ctx.device_name() + " cannot use " + vk_format_name(format) +
                             " as a " + (copy ? "copy" : usage_name(u.usage)) +
                             " image, which host image '" + res.name + "' needs" +
                             (copy ? "" : "; bind another format (docs/embedding.md)"));
        }
}

// The resources a physical image or buffer holds, "a+b": its debug name.
std::string physical_name(const Plan& plan, uint32_t phys) {
    std::string names;
    for (ResourceId r : plan.physicals[phys].residents)
        names += (names.empty() ? "" : "+") + plan.graph.resource(r).name;
    return names;
}

} // namespace

void Executor::Impl::allocate_physicals(vk::Context& ctx, const Plan& plan) {
    Impl& m = *this;
    const Plan& plan_ = plan;
    const Graph& g = plan.graph;

    // Physical resources.
    m.images.resize(plan_.physicals.size());
    m.buffers.resize(plan_.physicals.size());
    m.bound.assign(plan_.physicals.size(), VK_NULL_HANDLE);
    m.host_of.assign(plan_.physicals.size(), -1);
    // Imported and exported resources never share memory, so a host image is a physical of
    // its own: the host's image takes its place.
    for (size_t h = 0; h < plan.host.size(); ++h) {
        const ResourceId r = plan.host[h].resource;
        if (!plan.resources[r].used) continue;
        if (g.resource(r).image.mips != 1 || g.resource(r).history)
            fail_config("render graph: '" + g.resource(r).name +
                        "' cannot be a host image (it has mips or is a history resource)");
        m.host_of[plan.resources[r].physical] = int(h);
        check_host_format(ctx, plan, plan.host[h]);
    }
    for (size_t i = 0; i < plan_.physicals.size(); ++i) {
        const Physical& p = plan_.physicals[i];
        if (m.host_of[i] >= 0) continue;
        const std::string names = physical_name(plan, uint32_t(i));
        if (p.kind == ResourceKind::Buffer) {
            m.buffers[i] = make_buffer(
                ctx, p.bytes,
                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT |
                    VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                    VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                false, names);
            continue;
        }
        const VkFormat format = vk_format(p.format);
        const bool depth = format_is_depth(p.format);
        VkFormatProperties fp;
        vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), format, &fp);
        const VkFormatFeatureFlags need = depth ? VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT
                                                : VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
        if (!(fp.optimalTilingFeatures & need))
            fail_runtime(ctx.device_name() + " cannot use " + format_name(p.format) + " as " +
                         (depth ? "a depth attachment" : "a storage image") + " (needed by " +
                         names + ")");
        const bool attachment =
            !depth && (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT);
        VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
        info.imageType = VK_IMAGE_TYPE_2D;
        info.format = format;
        info.extent = {p.extent.width, p.extent.height, 1};
        info.mipLevels = p.mips;
        info.arrayLayers = 1;
        info.samples = VK_SAMPLE_COUNT_1_BIT;
        info.tiling = VK_IMAGE_TILING_OPTIMAL;
        info.usage =
            VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
            VK_IMAGE_USAGE_TRANSFER_DST_BIT |
            (depth ? VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT : VK_IMAGE_USAGE_STORAGE_BIT) |
            (attachment ? VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT : 0);
        info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        check(vkCreateImage(m.device, &info, m.allocator, &m.images[i].image), "vkCreateImage");
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(m.device, m.images[i].image, &req);
        VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        alloc.allocationSize = req.size;
        alloc.memoryTypeIndex =
            ctx.find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        check(vkAllocateMemory(m.device, &alloc, m.allocator, &m.images[i].mem.memory),
              "vkAllocateMemory");
        check(vkBindImageMemory(m.device, m.images[i].image, m.images[i].mem.memory, 0),
              "vkBindImageMemory");
        ctx.set_name(uint64_t(m.images[i].image), VK_OBJECT_TYPE_IMAGE, names);
        ctx.set_name(uint64_t(m.images[i].mem.memory), VK_OBJECT_TYPE_DEVICE_MEMORY, names);
        m.bound[i] = m.images[i].image;
    }
}

// Staging for uploads and readbacks.
void Executor::Impl::allocate_staging(vk::Context& ctx, const Plan& plan) {
    const Plan& plan_ = plan;
    const Graph& g = plan.graph;
    Impl& m = *this;
    for (ResourceId r = 0; r < g.resources().size(); ++r) {
        const Resource& res = g.resource(r);
        if (!plan_.resources[r].used || plan.host_boundary(r)) continue;
        if (res.imported)
            m.staging_in[r] =
                make_buffer(ctx, mip0_bytes(plan_, r), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true,
                            res.name + " (upload staging)");
        if (res.exported && !res.history)
            m.staging_out[r] =
                make_buffer(ctx, mip0_bytes(plan_, r), VK_BUFFER_USAGE_TRANSFER_DST_BIT, true,
                            res.name + " (readback staging)");
        if (res.imported) std::memset(m.staging_in[r].mem.mapped, 0, mip0_bytes(plan_, r));
    }
}

void Executor::Impl::create_samplers() {
    Impl& m = *this;
    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = sampler.minFilter = VK_FILTER_LINEAR;
    sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW =
        VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    sampler.maxLod = VK_LOD_CLAMP_NONE;
    check(vkCreateSampler(m.device, &sampler, m.allocator, &m.linear), "vkCreateSampler");
    sampler.magFilter = sampler.minFilter = VK_FILTER_NEAREST;
    check(vkCreateSampler(m.device, &sampler, m.allocator, &m.nearest), "vkCreateSampler");
    namer->set_name(uint64_t(m.linear), VK_OBJECT_TYPE_SAMPLER, "afterglow linear clamp");
    namer->set_name(uint64_t(m.nearest), VK_OBJECT_TYPE_SAMPLER, "afterglow nearest clamp");
}

VkImageView Executor::Impl::view_of(const Plan& plan, ResourceId r, uint32_t base, uint32_t count) {
    const uint32_t phys = plan.resources[r].physical;
    if (host_of[phys] >= 0)
        fail_config("render graph: host image '" + plan.graph.resource(r).name +
                    "' is used as an attachment or by mip; only as a whole storage or "
                    "sampled image");
    auto key = std::make_tuple(phys, base, count);
    if (auto it = views.find(key); it != views.end()) return it->second;
    VkImageViewCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    info.image = images[phys].image;
    info.viewType = VK_IMAGE_VIEW_TYPE_2D;
    info.format = vk_format(plan.physicals[phys].format);
    info.subresourceRange = {aspect_of(plan.physicals[phys].format), base, count, 0, 1};
    VkImageView v;
    check(vkCreateImageView(device, &info, allocator, &v), "vkCreateImageView");
    namer->set_name(uint64_t(v), VK_OBJECT_TYPE_IMAGE_VIEW,
                    physical_name(plan, phys) + " mips " + std::to_string(base) + "+" +
                        std::to_string(count));
    return views[key] = v;
}

void Executor::Impl::create_timestamp_queries(vk::Context& ctx, const Plan& plan) {
    Impl& m = *this;
    const Plan& plan_ = plan;

    m.timestamps = ctx.properties().limits.timestampComputeAndGraphics && !plan_.steps.empty();
    if (m.timestamps) {
        VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        q.queryType = VK_QUERY_TYPE_TIMESTAMP;
        q.queryCount = uint32_t(plan_.steps.size() * 2);
        m.queries.assign(m.slots, VK_NULL_HANDLE);
        for (VkQueryPool& slot_pool : m.queries) {
            check(vkCreateQueryPool(m.device, &q, m.allocator, &slot_pool), "vkCreateQueryPool");
            ctx.set_name(uint64_t(slot_pool), VK_OBJECT_TYPE_QUERY_POOL, "afterglow timestamps");
        }
    }
}

} // namespace ag::graph
