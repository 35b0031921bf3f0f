#pragma once
// Whether a compiled plan fits the device, decided before the executor creates anything:
// an image over the device's dimension or resource-size limits, or memory beyond what its
// heap holds, is one message naming the image and the bytes, instead of a bare
// "vkBindImageMemory failed" after gigabytes were asked for (--size 16384x16384 on
// lavapipe: a 4 GiB image from a 2 GiB heap).
#include "engine/graph/plan.h"

#include <cstdint>
#include <map>
#include <string>

namespace ag::vk {
class Context;
}

namespace ag::graph {

struct DeviceLimits {
    std::string device_name;
    uint32_t max_image_dimension = 0; // VkPhysicalDeviceLimits::maxImageDimension2D
    uint64_t max_allocation = 0;      // maxMemoryAllocationSize (maintenance3)
    uint64_t device_local_heap = 0;   // the largest device-local heap
    uint64_t memory_budget = 0;       // what the host (or AFTERGLOW_MEMORY_BUDGET) allows; 0: none
    std::map<Format, uint64_t> max_resource_size; // per format, optimal tiling, our usages
};

// The limits, by queries only (no object is created).
DeviceLimits device_limits(const vk::Context& ctx);

// Throws ag::Error (Runtime) "<device>: image '<name>' (<W>x<H> <format>, <bytes> bytes)
// is over ..." for the first physical image or buffer that cannot exist on the device, and
// when all of them together exceed the device-local heap or the memory budget (the message
// then names the largest ones, which is where a smaller size or a culled output helps).
void check_fits_device(const Plan& plan, const DeviceLimits& limits);

} // namespace ag::graph
