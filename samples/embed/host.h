#pragma once
// What a host application already has, in a few lines each: its own images, buffers and
// barriers on its own device. Nothing here is afterglow's; the sample and the embedding
// tests play the host with it.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vulkan/vulkan.h>

namespace host {

inline void check(VkResult r, const char* what) {
    if (r != VK_SUCCESS)
        throw std::runtime_error(std::string(what) + " failed: " + std::to_string(r));
}

inline uint32_t memory_type(VkPhysicalDevice pd, uint32_t bits, VkMemoryPropertyFlags want) {
    VkPhysicalDeviceMemoryProperties mp;
    vkGetPhysicalDeviceMemoryProperties(pd, &mp);
    for (uint32_t i = 0; i < mp.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want) return i;
    throw std::runtime_error("no memory type");
}

inline VkDeviceMemory allocate(VkPhysicalDevice pd, VkDevice d, const VkMemoryRequirements& req,
                               VkMemoryPropertyFlags want) {
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = memory_type(pd, req.memoryTypeBits, want);
    VkDeviceMemory memory;
    check(vkAllocateMemory(d, &alloc, nullptr, &memory), "vkAllocateMemory");
    return memory;
}

struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkFormat format = VK_FORMAT_UNDEFINED;
    uint32_t width = 0, height = 0;
    VkImageUsageFlags usage = 0;
};

inline Image make_image(VkPhysicalDevice pd, VkDevice d, VkFormat format, uint32_t w, uint32_t h,
                        VkImageUsageFlags usage) {
    Image img;
    img.format = format;
    img.width = w;
    img.height = h;
    img.usage = usage;
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {w, h, 1};
    info.mipLevels = info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    check(vkCreateImage(d, &info, nullptr, &img.image), "vkCreateImage");
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(d, img.image, &req);
    img.memory = allocate(pd, d, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    check(vkBindImageMemory(d, img.image, img.memory, 0), "vkBindImageMemory");
    VkImageViewCreateInfo v{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    v.image = img.image;
    v.viewType = VK_IMAGE_VIEW_TYPE_2D;
    v.format = format;
    v.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    check(vkCreateImageView(d, &v, nullptr, &img.view), "vkCreateImageView");
    return img;
}

inline void destroy(VkDevice d, Image& img) {
    vkDestroyImageView(d, img.view, nullptr);
    vkDestroyImage(d, img.image, nullptr);
    vkFreeMemory(d, img.memory, nullptr);
    img = {};
}

// The host's own readback buffer (host-visible, mapped).
struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;
    VkDeviceSize bytes = 0;
};

inline Buffer make_host_buffer(VkPhysicalDevice pd, VkDevice d, VkDeviceSize bytes,
                               VkBufferUsageFlags usage) {
    Buffer b;
    b.bytes = bytes;
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = bytes;
    info.usage = usage;
    check(vkCreateBuffer(d, &info, nullptr, &b.buffer), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(d, b.buffer, &req);
    b.memory = allocate(pd, d, req,
                        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    check(vkBindBufferMemory(d, b.buffer, b.memory, 0), "vkBindBufferMemory");
    check(vkMapMemory(d, b.memory, 0, bytes, 0, &b.mapped), "vkMapMemory");
    return b;
}

inline void destroy(VkDevice d, Buffer& b) {
    vkDestroyBuffer(d, b.buffer, nullptr);
    vkFreeMemory(d, b.memory, nullptr);
    b = {};
}

inline void barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                    VkPipelineStageFlags2 src_stage, VkAccessFlags2 src_access,
                    VkPipelineStageFlags2 dst_stage, VkAccessFlags2 dst_access) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = src_stage;
    b.srcAccessMask = src_access;
    b.dstStageMask = dst_stage;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
}

inline void copy_to_buffer(VkCommandBuffer cmd, const Image& img, VkImageLayout layout,
                           const Buffer& b) {
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {img.width, img.height, 1};
    vkCmdCopyImageToBuffer(cmd, img.image, layout, b.buffer, 1, &copy);
}

inline void copy_from_buffer(VkCommandBuffer cmd, const Buffer& b, const Image& img,
                             VkImageLayout layout) {
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {img.width, img.height, 1};
    vkCmdCopyBufferToImage(cmd, b.buffer, img.image, layout, 1, &copy);
}

} // namespace host
