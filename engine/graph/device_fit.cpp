#include "engine/graph/device_fit.h"

#include "engine/base/error.h"
#include "engine/vk/context.h"

#include <algorithm>

namespace ag::graph {

DeviceLimits device_limits(const vk::Context& ctx) {
    DeviceLimits l;
    l.device_name = ctx.device_name();
    l.max_image_dimension = ctx.properties().limits.maxImageDimension2D;
    l.memory_budget = ctx.memory_budget();
    VkPhysicalDeviceMaintenance3Properties m3{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &m3;
    vkGetPhysicalDeviceProperties2(ctx.physical_device(), &p2);
    l.max_allocation = m3.maxMemoryAllocationSize;
    VkPhysicalDeviceMemoryProperties mp;
    vkGetPhysicalDeviceMemoryProperties(ctx.physical_device(), &mp);
    for (uint32_t i = 0; i < mp.memoryHeapCount; ++i)
        if (mp.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            l.device_local_heap = std::max(l.device_local_heap, mp.memoryHeaps[i].size);
    for (Format f : {Format::RGBA16F, Format::RGBA32F, Format::R32F, Format::R16F, Format::RG16F,
                     Format::RGBA8, Format::D32F, Format::RGB10A2}) {
        const bool depth = format_is_depth(f);
        VkImageFormatProperties ifp{};
        const VkImageUsageFlags usage =
            VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
            VK_IMAGE_USAGE_TRANSFER_DST_BIT |
            (depth ? VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT : VK_IMAGE_USAGE_STORAGE_BIT);
        if (vkGetPhysicalDeviceImageFormatProperties(ctx.physical_device(), vk_format(f),
                                                     VK_IMAGE_TYPE_2D, VK_IMAGE_TILING_OPTIMAL,
                                                     usage, 0, &ifp) == VK_SUCCESS)
            l.max_resource_size[f] = ifp.maxResourceSize;
    }
    return l;
}

namespace {

std::string mib(uint64_t bytes) {
    return std::to_string(bytes) + " bytes (" + std::to_string((bytes + (1u << 20) - 1) >> 20) +
           " MiB)";
}

// "image 'a+b' (WxH FORMAT, N bytes (M MiB))": a physical and the resources that share it.
std::string describe(const Graph& g, const Physical& p) {
    std::string names;
    for (ResourceId r : p.residents)
        names += (names.empty() ? "" : "+") + g.resource(r).name;
    const bool image = p.kind == ResourceKind::Image;
    return (image ? "image '" : "buffer '") + names + "' (" +
           (image ? std::to_string(p.extent.width) + "x" + std::to_string(p.extent.height) + " " +
                        format_name(p.format) + ", "
                  : std::string()) +
           mib(p.bytes) + ")";
}

// The three largest physicals, largest first.
std::string largest(const Graph& g, const std::vector<Physical>& physicals) {
    std::vector<const Physical*> by_size;
    for (const Physical& p : physicals)
        by_size.push_back(&p);
    std::sort(by_size.begin(), by_size.end(),
              [](const Physical* a, const Physical* b) { return a->bytes > b->bytes; });
    std::string out;
    for (size_t i = 0; i < std::min<size_t>(3, by_size.size()); ++i)
        out += (i ? ", " : "") + describe(g, *by_size[i]);
    return out;
}

} // namespace

void check_fits_device(const Plan& plan, const DeviceLimits& l) {
    const Graph& g = plan.graph;
    uint64_t total = 0;
    for (const Physical& p : plan.physicals) {
        total += p.bytes;
        const bool image = p.kind == ResourceKind::Image;
        const std::string what = l.device_name + ": " + describe(g, p);
        if (image && l.max_image_dimension &&
            std::max(p.extent.width, p.extent.height) > l.max_image_dimension)
            fail_runtime(what + " is larger than the " + std::to_string(l.max_image_dimension) +
                         " pixels per side the device allows; use a smaller --size");
        if (image) {
            const auto it = l.max_resource_size.find(p.format);
            if (it != l.max_resource_size.end() && it->second && p.bytes > it->second)
                fail_runtime(what + " is over the device's largest image of this format, " +
                             mib(it->second) + "; use a smaller --size");
        }
        if (l.max_allocation && p.bytes > l.max_allocation)
            fail_runtime(what + " is over the device's largest allocation, " +
                         mib(l.max_allocation) + "; use a smaller --size");
        if (l.device_local_heap && p.bytes > l.device_local_heap)
            fail_runtime(what + " is over the device's memory heap, " + mib(l.device_local_heap) +
                         "; use a smaller --size");
    }
    if (l.device_local_heap && total > l.device_local_heap)
        fail_runtime(l.device_name + ": the graph's images and buffers need " + mib(total) +
                     " together, over the device's memory heap of " + mib(l.device_local_heap) +
                     "; use a smaller --size");
    if (l.memory_budget && total > l.memory_budget)
        fail_runtime(l.device_name + ": the graph's images and buffers need " + mib(total) +
                     " together, over the memory budget of " + mib(l.memory_budget) +
                     " (HostDevice::memory_budget or AFTERGLOW_MEMORY_BUDGET); the largest: " +
                     largest(g, plan.physicals) + "; nothing was allocated");
}

} // namespace ag::graph
