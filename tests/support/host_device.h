#pragma once
// The test fixture's own device described the way a host describes it (vk::HostDevice), with
// the features afterglow needs in a chain it owns. Not copyable: `host.enabled_features`
// points into it.
#include "engine/vk/context.h"

namespace ag::test {

struct FixtureHost {
    explicit FixtureHost(const vk::Context& ctx) {
        f13.synchronization2 = VK_TRUE;
        f13.dynamicRendering = VK_TRUE;
        f2.pNext = &f13;
        VkPhysicalDeviceFeatures supported;
        vkGetPhysicalDeviceFeatures(ctx.physical_device(), &supported);
        f2.features.shaderStorageImageExtendedFormats = supported.shaderStorageImageExtendedFormats;
        host = {ctx.instance(),
                ctx.physical_device(),
                ctx.device(),
                ctx.queue_family(),
                0,
                VK_API_VERSION_1_3,
                &f2,
                true};
    }
    FixtureHost(const FixtureHost&) = delete;
    FixtureHost& operator=(const FixtureHost&) = delete;

    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    vk::HostDevice host;
};

} // namespace ag::test
