// Adopting a host's device: what afterglow needs of it, checked before anything is recorded,
// so that a missing feature is one clear error instead of a validation message later.
#include "engine/base/error.h"
#include "engine/vk/context.h"

#include <string>
#include <vector>

namespace ag::vk {

namespace {

std::string version_text(uint32_t v) {
    return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v));
}

struct Enabled {
    bool synchronization2 = false;
    bool dynamic_rendering = false;
    bool storage_image_extended_formats = false;
};

// The features named anywhere in the device's creation chain.
Enabled enabled_features(const void* chain) {
    Enabled e;
    for (auto* s = static_cast<const VkBaseInStructure*>(chain); s; s = s->pNext) {
        switch (s->sType) {
        case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2: {
            auto* f = reinterpret_cast<const VkPhysicalDeviceFeatures2*>(s);
            e.storage_image_extended_formats |= f->features.shaderStorageImageExtendedFormats;
            break;
        }
        case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES: {
            auto* f = reinterpret_cast<const VkPhysicalDeviceVulkan13Features*>(s);
            e.synchronization2 |= f->synchronization2 == VK_TRUE;
            e.dynamic_rendering |= f->dynamicRendering == VK_TRUE;
            break;
        }
        case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES:
            e.synchronization2 |=
                reinterpret_cast<const VkPhysicalDeviceSynchronization2Features*>(s)
                    ->synchronization2 == VK_TRUE;
            break;
        case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES:
            e.dynamic_rendering |=
                reinterpret_cast<const VkPhysicalDeviceDynamicRenderingFeatures*>(s)
                    ->dynamicRendering == VK_TRUE;
            break;
        default:
            break;
        }
    }
    return e;
}

} // namespace

void Context::check_host(const HostDevice& host) const {
    const std::string device = std::string("host device ") + properties_.deviceName;
    if (host.api_version < VK_API_VERSION_1_3)
        fail_runtime("host instance: created for Vulkan " + version_text(host.api_version) +
                     " (HostDevice::api_version); afterglow needs 1.3");
    if (properties_.apiVersion < VK_API_VERSION_1_3)
        fail_runtime(device + ": supports Vulkan " + version_text(properties_.apiVersion) +
                     "; afterglow needs 1.3");
    if (!host.enabled_features)
        fail_runtime(device + ": HostDevice::enabled_features is empty; pass the "
                              "VkDeviceCreateInfo::pNext chain the device was created with");
    const Enabled e = enabled_features(host.enabled_features);
    if (!e.synchronization2)
        fail_runtime(device + ": the feature synchronization2 (Vulkan 1.3) is not enabled");
    if (!e.dynamic_rendering)
        fail_runtime(device + ": the feature dynamicRendering (Vulkan 1.3) is not enabled");

    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &count, families.data());
    if (host.queue_family >= count)
        fail_runtime(device + ": queue family " + std::to_string(host.queue_family) +
                     " does not exist (" + std::to_string(count) + " families)");
    const VkQueueFamilyProperties& qf = families[host.queue_family];
    if (!(qf.queueFlags & VK_QUEUE_COMPUTE_BIT))
        fail_runtime(device + ": queue family " + std::to_string(host.queue_family) +
                     " has no compute");
    if (host.queue_index >= qf.queueCount)
        fail_runtime(device + ": queue family " + std::to_string(host.queue_family) + " has " +
                     std::to_string(qf.queueCount) + " queues, index " +
                     std::to_string(host.queue_index) + " does not exist");

    // The formats of every graph's intermediate images (graph.h Format): storage images.
    // A graph's other formats are checked where it allocates them (executor).
    const std::pair<VkFormat, const char*> formats[] = {{VK_FORMAT_R16G16B16A16_SFLOAT, "rgba16f"},
                                                        {VK_FORMAT_R32G32B32A32_SFLOAT, "rgba32f"},
                                                        {VK_FORMAT_R32_SFLOAT, "r32f"},
                                                        {VK_FORMAT_R8G8B8A8_UNORM, "rgba8"}};
    for (auto [format, name] : formats) {
        VkFormatProperties fp;
        vkGetPhysicalDeviceFormatProperties(physical_, format, &fp);
        if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT))
            fail_runtime(device + ": the format " + std::string(name) +
                         " cannot be a storage image");
    }
    if (!e.storage_image_extended_formats) {
        // R16F / RG16F storage images (bloom, SSAO) need this core feature.
        VkPhysicalDeviceFeatures supported;
        vkGetPhysicalDeviceFeatures(physical_, &supported);
        if (supported.shaderStorageImageExtendedFormats)
            fail_runtime(device + ": the feature shaderStorageImageExtendedFormats is not "
                                  "enabled (r16f and rg16f storage images)");
    }
}

} // namespace ag::vk
