#pragma once
// The Vulkan instance, one physical device, one compute queue: either created here
// (headless, no surface: the CLI and the tests) or the host application's own, adopted
// without taking ownership (embedding; docs/embedding.md).
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>
#include <vulkan/vulkan.h>

namespace ag::vk {

struct ContextOptions {
    // Validation layers with synchronisation validation. Default: on when the environment
    // sets AFTERGLOW_VALIDATION=1.
    bool validation = false;
    // An index, GPU-<uuid>, `slurm` (the scheduler's GPU binding) or part of the device's
    // name (engine/vk/device_pick.h); empty: the first discrete GPU, else the first CPU
    // device (lavapipe). from_environment() takes AFTERGLOW_DEVICE.
    std::string device;
    // Bytes of images and buffers one pipeline may allocate; 0: the device-local heap. Default:
    // AFTERGLOW_MEMORY_BUDGET from the environment (bytes, or with a K, M or G suffix).
    uint64_t memory_budget = 0;
    static ContextOptions from_environment();
};

// A host's Vulkan objects. afterglow records into the host's command buffers and allocates
// its own images, buffers and pipelines on the device, and never destroys what it adopts.
struct HostDevice {
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    uint32_t queue_family = 0; // the queue afterglow's command buffers are submitted to
    uint32_t queue_index = 0;
    // VkApplicationInfo::apiVersion the instance was created with (at least 1.3).
    uint32_t api_version = 0;
    // The VkDeviceCreateInfo::pNext chain the device was created with (a
    // VkPhysicalDeviceFeatures2 and/or VkPhysicalDeviceVulkan13Features, or the
    // synchronization2 / dynamic-rendering feature structs): Vulkan cannot be asked what a
    // device has enabled, so the host says. Only read during the constructor.
    const void* enabled_features = nullptr;
    // VK_EXT_debug_utils is enabled on the instance: pass names and labels are then set
    // (validation messages stay with the host's own messenger).
    bool debug_utils = false;
    // Host hooks for what afterglow creates on the host's device (optional; docs/embedding.md):
    // the allocation callbacks every vkCreate*/vkAllocate* and its destroy get; the cache
    // every compute and graphics pipeline is created through (the host saves it between
    // runs); and the bytes of images and buffers one pipeline may allocate (0: the
    // device-local heap), checked before anything is allocated.
    const VkAllocationCallbacks* allocator = nullptr;
    VkPipelineCache pipeline_cache = VK_NULL_HANDLE;
    uint64_t memory_budget = 0;
};

class Context {
  public:
    explicit Context(const ContextOptions& options = ContextOptions::from_environment());
    // Adopts the host's objects after checking what afterglow needs (Vulkan 1.3 instance and
    // device, synchronization2, dynamic rendering, a compute queue, storage-image support
    // for the formats every graph uses); throws one ag::Error (Runtime) naming the first
    // thing missing.
    explicit Context(const HostDevice& host);
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physical_device() const { return physical_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    uint32_t queue_family() const { return queue_family_; }
    const VkPhysicalDeviceProperties& properties() const { return properties_; }
    std::string device_name() const { return properties_.deviceName; }
    // "llvmpipe (LLVM 15.0.6, 256 bits)" etc., plus the driver version string.
    std::string device_description() const;
    bool validation_enabled() const { return validation_; }
    // False for an adopted host device: the destructor then destroys only afterglow's own
    // command pool.
    bool owns_device() const { return owns_; }
    // The host's hooks (HostDevice), or none (nullptr, VK_NULL_HANDLE, 0) for a device
    // afterglow created itself (its memory budget then comes from ContextOptions).
    const VkAllocationCallbacks* allocator() const { return allocator_; }
    VkPipelineCache pipeline_cache() const { return pipeline_cache_; }
    uint64_t memory_budget() const { return memory_budget_; }

    // Validation messages of VALIDATION type at WARNING or above since the last clear.
    size_t validation_error_count() const;
    std::vector<std::string> validation_messages() const;
    void clear_validation_messages();

    uint32_t find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags flags) const;
    // Records one command buffer, submits it and waits for its fence (the CPU-image path;
    // with a host device this uses the host's queue, which the host must not use meanwhile).
    void submit_and_wait(const std::function<void(VkCommandBuffer)>& record);

    // Debug names and labels; no-ops without VK_EXT_debug_utils.
    void set_name(uint64_t handle, VkObjectType type, const std::string& name) const;
    void begin_label(VkCommandBuffer cmd, const std::string& name) const;
    void end_label(VkCommandBuffer cmd) const;
    // Every name set_name gave, by handle (the last one wins: a handle the driver reuses
    // after a destroy is named again), so tests can check that what afterglow creates is
    // named. Empty without VK_EXT_debug_utils.
    std::map<uint64_t, std::pair<VkObjectType, std::string>> object_names() const;

    // Called by the debug messenger.
    void on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                    VkDebugUtilsMessageTypeFlagsEXT type, const char* message);

  private:
    void create_instance();
    void pick_device(const std::string& wanted);
    void create_device();
    void load_properties();
    void load_debug_utils();
    void create_command_pool();
    void check_host(const HostDevice& host) const;

    bool validation_ = false;
    bool owns_ = true;
    const VkAllocationCallbacks* allocator_ = nullptr;
    VkPipelineCache pipeline_cache_ = VK_NULL_HANDLE;
    uint64_t memory_budget_ = 0;
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties_{};
    VkPhysicalDeviceMemoryProperties memory_properties_{};
    std::string driver_info_;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queue_family_ = 0;
    VkCommandPool command_pool_ = VK_NULL_HANDLE;
    bool debug_utils_ = false;
    PFN_vkSetDebugUtilsObjectNameEXT set_name_fn_ = nullptr;
    PFN_vkCmdBeginDebugUtilsLabelEXT begin_label_fn_ = nullptr;
    PFN_vkCmdEndDebugUtilsLabelEXT end_label_fn_ = nullptr;

    mutable std::mutex names_mutex_; // set_name runs on the pipeline threads too
    mutable std::map<uint64_t, std::pair<VkObjectType, std::string>> names_;

    mutable std::mutex messages_mutex_;
    std::vector<std::string> messages_;
};

} // namespace ag::vk
