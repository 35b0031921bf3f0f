#include "engine/vk/context.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/vk/check.h"
#include "engine/vk/device_pick.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#ifdef AFTERGLOW_KEEP_VULKAN_LIBRARIES
#include <dlfcn.h>
#endif

namespace ag::vk {

const char* result_name(VkResult r) {
    switch (r) {
    case VK_SUCCESS:
        return "VK_SUCCESS";
    case VK_NOT_READY:
        return "VK_NOT_READY";
    case VK_TIMEOUT:
        return "VK_TIMEOUT";
    case VK_ERROR_OUT_OF_HOST_MEMORY:
        return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
        return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED:
        return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST:
        return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_LAYER_NOT_PRESENT:
        return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT:
        return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT:
        return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER:
        return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_FORMAT_NOT_SUPPORTED:
        return "VK_ERROR_FORMAT_NOT_SUPPORTED";
    default:
        return "VkResult error";
    }
}

// "1048576", "512K", "512M", "2G" (binary units) -> bytes; anything else is a config error.
static uint64_t parse_byte_count(const char* name, const std::string& text) {
    size_t used = 0;
    unsigned long long n = 0;
    try {
        n = std::stoull(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    const std::string unit = used ? text.substr(used) : "";
    const int shift = unit.empty()  ? 0
                      : unit == "K" ? 10
                      : unit == "M" ? 20
                      : unit == "G" ? 30
                                    : -1;
    if (!used || text[0] == '-' || shift < 0 || n == 0 || n > (~0ull >> shift))
        fail_config(std::string(name) + ": '" + config::echo(text) +
                    "' is not a byte count (a positive whole number, optionally with K, M or G: "
                    "512M, 2G)");
    return uint64_t(n) << shift;
}

ContextOptions ContextOptions::from_environment() {
    ContextOptions o;
    if (const char* v = std::getenv("AFTERGLOW_VALIDATION"))
        o.validation = std::strcmp(v, "0") != 0;
    if (const char* d = std::getenv("AFTERGLOW_DEVICE")) o.device = d;
    if (const char* b = std::getenv("AFTERGLOW_MEMORY_BUDGET"); b && *b)
        o.memory_budget = parse_byte_count("AFTERGLOW_MEMORY_BUDGET", b);
    return o;
}

static VKAPI_ATTR VkBool32 VKAPI_CALL messenger_callback(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    static_cast<Context*>(user)->on_message(severity, type, data->pMessage);
    return VK_FALSE;
}

void Context::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                         VkDebugUtilsMessageTypeFlagsEXT type, const char* message) {
    // The loader's GENERAL chatter is not a finding; VALIDATION at WARNING+ is.
    if (!(type & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT)) return;
    if (severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) return;
    std::lock_guard lock(messages_mutex_);
    messages_.emplace_back(message);
    std::fprintf(stderr, "[validation] %s\n", message);
}

size_t Context::validation_error_count() const {
    std::lock_guard lock(messages_mutex_);
    return messages_.size();
}
std::vector<std::string> Context::validation_messages() const {
    std::lock_guard lock(messages_mutex_);
    return messages_;
}
void Context::clear_validation_messages() {
    std::lock_guard lock(messages_mutex_);
    messages_.clear();
}

Context::Context(const ContextOptions& options)
    : validation_(options.validation), memory_budget_(options.memory_budget) {
    create_instance();
    pick_device(options.device);
    create_device();
    create_command_pool();
}

Context::Context(const HostDevice& host) : owns_(false) {
    if (!host.instance || !host.physical_device || !host.device)
        fail_runtime("host device: instance, physical device and device must all be given");
    instance_ = host.instance;
    physical_ = host.physical_device;
    load_properties();
    check_host(host);
    device_ = host.device;
    queue_family_ = host.queue_family;
    vkGetDeviceQueue(device_, queue_family_, host.queue_index, &queue_);
    debug_utils_ = host.debug_utils;
    allocator_ = host.allocator;
    pipeline_cache_ = host.pipeline_cache;
    memory_budget_ = host.memory_budget;
    load_debug_utils();
    create_command_pool();
}

Context::~Context() {
    if (!owns_) {
        // Every submit_and_wait has waited for its own fence: nothing of ours is in flight
        // but what the host submitted, which the host waits for before destroying us.
        if (device_) vkDestroyCommandPool(device_, command_pool_, allocator_);
        return;
    }
    if (device_) {
        vkDeviceWaitIdle(device_);
        vkDestroyCommandPool(device_, command_pool_, allocator_);
        vkDestroyDevice(device_, nullptr);
    }
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
}

static bool has_extension(const std::vector<VkExtensionProperties>& list, const char* name) {
    for (auto& e : list)
        if (std::strcmp(e.extensionName, name) == 0) return true;
    return false;
}

#ifdef AFTERGLOW_KEEP_VULKAN_LIBRARIES
// The sanitizer build (make test-sanitize): the loader unloads the driver and the layers when
// the instance goes, and what they still hold (LLVM's and the layer's caches) is then
// reported at exit from an "<unknown module>" no suppression can name. Opened here first
// with RTLD_NODELETE, they stay mapped, so tests/support/lsan.supp names them and a leak of
// afterglow's own is still found.
static void keep_vulkan_libraries() {
    for (const char* lib : {"libvulkan_lvp.so", "libVkLayer_khronos_validation.so"})
        dlopen(lib, RTLD_NOW | RTLD_NODELETE); // absent: nothing to keep
}
#endif

void Context::create_instance() {
#ifdef AFTERGLOW_KEEP_VULKAN_LIBRARIES
    keep_vulkan_libraries();
#endif
    uint32_t version = 0;
    if (vkEnumerateInstanceVersion(&version) != VK_SUCCESS || version < VK_API_VERSION_1_3)
        fail_runtime("no Vulkan 1.3 loader found (install libvulkan1 and a driver, e.g. "
                     "mesa-vulkan-drivers for lavapipe)");

    uint32_t count = 0;
    vkEnumerateInstanceExtensionProperties(nullptr, &count, nullptr);
    std::vector<VkExtensionProperties> available(count);
    vkEnumerateInstanceExtensionProperties(nullptr, &count, available.data());

    std::vector<const char*> extensions, layers;
    debug_utils_ = has_extension(available, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (debug_utils_) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (has_extension(available, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME))
        extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);

    VkValidationFeatureEnableEXT enables[] = {
        VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;

    if (validation_) {
        const char* layer = "VK_LAYER_KHRONOS_validation";
        vkEnumerateInstanceLayerProperties(&count, nullptr);
        std::vector<VkLayerProperties> layer_props(count);
        vkEnumerateInstanceLayerProperties(&count, layer_props.data());
        bool found = false;
        for (auto& l : layer_props)
            found |= std::strcmp(l.layerName, layer) == 0;
        if (!found)
            fail_runtime("validation requested but VK_LAYER_KHRONOS_validation is not "
                         "installed (Debian: vulkan-validationlayers)");
        if (!debug_utils_) fail_runtime("validation requested but VK_EXT_debug_utils is missing");
        layers.push_back(layer);
        vkEnumerateInstanceExtensionProperties(layer, &count, nullptr);
        std::vector<VkExtensionProperties> layer_ext(count);
        vkEnumerateInstanceExtensionProperties(layer, &count, layer_ext.data());
        if (has_extension(layer_ext, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME))
            extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    }

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "afterglow";
    app.pEngineName = "afterglow";
    app.apiVersion = VK_API_VERSION_1_3;

    VkDebugUtilsMessengerCreateInfoEXT messenger_info{
        VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                     VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = messenger_callback;
    messenger_info.pUserData = this;

    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    info.enabledLayerCount = uint32_t(layers.size());
    info.ppEnabledLayerNames = layers.data();
    if (has_extension(available, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME))
        info.flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
    if (validation_) {
        // Messages during vkCreateInstance itself go through this chained messenger.
        features.pNext = &messenger_info;
        info.pNext = &features;
    }
    VkResult r = vkCreateInstance(&info, nullptr, &instance_);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
        fail_runtime("no Vulkan driver found (install mesa-vulkan-drivers for lavapipe)");
    check(r, "vkCreateInstance");

    load_debug_utils();
    if (validation_) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
        check(create(instance_, &messenger_info, nullptr, &messenger_),
              "vkCreateDebugUtilsMessengerEXT");
    }
}

// The rules (an index, a UUID, `slurm`, a name): engine/vk/device_pick.h.
void Context::pick_device(const std::string& wanted) {
    uint32_t count = 0;
    vkEnumeratePhysicalDevices(instance_, &count, nullptr);
    std::vector<VkPhysicalDevice> devices(count);
    vkEnumeratePhysicalDevices(instance_, &count, devices.data());
    std::vector<DeviceInfo> infos(count);
    std::vector<VkPhysicalDeviceProperties> props(count);
    for (uint32_t i = 0; i < count; ++i) {
        vkGetPhysicalDeviceProperties(devices[i], &props[i]);
        infos[i] = {props[i].deviceName, int(props[i].deviceType), {}};
        if (props[i].apiVersion < VK_API_VERSION_1_1) continue; // no ID properties
        VkPhysicalDeviceIDProperties id{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ID_PROPERTIES};
        VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &id};
        vkGetPhysicalDeviceProperties2(devices[i], &p2);
        std::copy(std::begin(id.deviceUUID), std::end(id.deviceUUID), infos[i].uuid.begin());
    }
    const size_t chosen = vk::pick_device(
        device_request(wanted, [](const char* n) { return std::getenv(n); }), infos);
    if (props[chosen].apiVersion < VK_API_VERSION_1_3)
        fail_runtime(std::string("device ") + props[chosen].deviceName +
                     " does not support Vulkan 1.3");
    physical_ = devices[chosen];
    load_properties();
}

void Context::load_debug_utils() {
    if (!debug_utils_) return;
    set_name_fn_ = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
        vkGetInstanceProcAddr(instance_, "vkSetDebugUtilsObjectNameEXT"));
    begin_label_fn_ = reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(
        vkGetInstanceProcAddr(instance_, "vkCmdBeginDebugUtilsLabelEXT"));
    end_label_fn_ = reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(
        vkGetInstanceProcAddr(instance_, "vkCmdEndDebugUtilsLabelEXT"));
}

void Context::load_properties() {
    vkGetPhysicalDeviceProperties(physical_, &properties_);
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_properties_);

    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &driver;
    vkGetPhysicalDeviceProperties2(physical_, &p2);
    driver_info_ = std::string(driver.driverName) + " " + driver.driverInfo;
}

std::string Context::device_description() const {
    return std::string(properties_.deviceName) + " [" + driver_info_ + "]";
}

void Context::create_device() {
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &count, families.data());
    bool found = false;
    // Prefer a universal queue: the G-buffer pass rasterises in the same graph.
    for (uint32_t i = 0; i < count && !found; ++i)
        if ((families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) &&
            (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) {
            queue_family_ = i;
            found = true;
        }
    for (uint32_t i = 0; i < count && !found; ++i)
        if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
            queue_family_ = i;
            found = true;
        }
    if (!found) fail_runtime(std::string(properties_.deviceName) + " has no compute queue");

    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 supported{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    supported.pNext = &f13;
    vkGetPhysicalDeviceFeatures2(physical_, &supported);
    if (!f13.synchronization2)
        fail_runtime(std::string(properties_.deviceName) + " lacks synchronization2");

    VkPhysicalDeviceVulkan13Features want13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    want13.synchronization2 = VK_TRUE;
    want13.dynamicRendering = f13.dynamicRendering;
    VkPhysicalDeviceFeatures2 want{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    want.pNext = &want13;
    want.features.shaderStorageImageExtendedFormats =
        supported.features.shaderStorageImageExtendedFormats;

    float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = queue_family_;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;

    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    info.pNext = &want;
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queue_info;
    check(vkCreateDevice(physical_, &info, nullptr, &device_), "vkCreateDevice");
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
}

void Context::create_command_pool() {
    VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool.queueFamilyIndex = queue_family_;
    check(vkCreateCommandPool(device_, &pool, allocator_, &command_pool_), "vkCreateCommandPool");
    set_name(uint64_t(command_pool_), VK_OBJECT_TYPE_COMMAND_POOL, "afterglow command pool");
}

uint32_t Context::find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags flags) const {
    for (uint32_t i = 0; i < memory_properties_.memoryTypeCount; ++i)
        if ((type_bits & (1u << i)) &&
            (memory_properties_.memoryTypes[i].propertyFlags & flags) == flags)
            return i;
    fail_runtime("no suitable Vulkan memory type");
}

void Context::submit_and_wait(const std::function<void(VkCommandBuffer)>& record) {
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = command_pool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    check(vkAllocateCommandBuffers(device_, &alloc, &cmd), "vkAllocateCommandBuffers");
    set_name(uint64_t(cmd), VK_OBJECT_TYPE_COMMAND_BUFFER, "afterglow submit_and_wait");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VkFence fence = VK_NULL_HANDLE;
    try {
        check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
        record(cmd);
        check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
        VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        check(vkCreateFence(device_, &fence_info, allocator_, &fence), "vkCreateFence");
        set_name(uint64_t(fence), VK_OBJECT_TYPE_FENCE, "afterglow submit_and_wait");
        VkCommandBufferSubmitInfo cmd_info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
        cmd_info.commandBuffer = cmd;
        VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
        submit.commandBufferInfoCount = 1;
        submit.pCommandBufferInfos = &cmd_info;
        check(vkQueueSubmit2(queue_, 1, &submit, fence), "vkQueueSubmit2");
        check(vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    } catch (...) {
        vkQueueWaitIdle(queue_);
        if (fence) vkDestroyFence(device_, fence, allocator_);
        vkFreeCommandBuffers(device_, command_pool_, 1, &cmd);
        throw;
    }
    vkDestroyFence(device_, fence, allocator_);
    vkFreeCommandBuffers(device_, command_pool_, 1, &cmd);
}

void Context::set_name(uint64_t handle, VkObjectType type, const std::string& name) const {
    if (!set_name_fn_) return;
    VkDebugUtilsObjectNameInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    info.objectType = type;
    info.objectHandle = handle;
    info.pObjectName = name.c_str();
    set_name_fn_(device_, &info);
    std::lock_guard lock(names_mutex_);
    names_[handle] = {type, name};
}

std::map<uint64_t, std::pair<VkObjectType, std::string>> Context::object_names() const {
    std::lock_guard lock(names_mutex_);
    return names_;
}

void Context::begin_label(VkCommandBuffer cmd, const std::string& name) const {
    if (!begin_label_fn_) return;
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = name.c_str();
    begin_label_fn_(cmd, &label);
}

void Context::end_label(VkCommandBuffer cmd) const {
    if (end_label_fn_) end_label_fn_(cmd);
}

} // namespace ag::vk
