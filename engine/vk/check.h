#pragma once
// VK_CHECK turns a failed Vulkan call into an ag::Error of kind Runtime (exit code 4),
// naming the call and the result.
#include "engine/base/error.h"
#include <string>
#include <vulkan/vulkan.h>

namespace ag::vk {

const char* result_name(VkResult r);

inline void check(VkResult r, const char* what) {
    if (r != VK_SUCCESS) fail_runtime(std::string(what) + " failed: " + result_name(r));
}

} // namespace ag::vk

#define VK_CHECK(call) ::ag::vk::check((call), #call)
