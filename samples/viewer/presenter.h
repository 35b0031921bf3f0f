#pragma once
// The window and its swapchain: a GLFW window, a VkSurfaceKHR, a swapchain in B8G8R8A8 or
// R8G8B8A8 (UNORM preferred), 2 frames in flight, resize by recreation. Each frame records
// its producers (the graph, through record_frames.h) into the frame's command buffer,
// blits their output images (already display-encoded by the gamma node) into the acquired
// image, lets the overlay draw on top in a render pass, and presents. Its instance and
// device are the ones afterglow adopts (ag::vk::HostDevice), with the features it needs.
#include "samples/viewer/swapchain_format.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>
#include <vulkan/vulkan.h>

struct GLFWwindow;

namespace viewer {

enum class PresentMode { Fifo, Mailbox, Immediate };

struct PresenterOptions {
    uint32_t width = 960, height = 540;
    PresentMode mode = PresentMode::Fifo;
    bool validation = false;
    std::string device; // a device index or part of its name (--device, AFTERGLOW_DEVICE)
    std::string title = "afterglow-view";
    // What the graph ends in: an HDR10 or scRGB swapchain when the display offers it
    // (swapchain_format.h); the host sets it from the graph's gamma node.
    GraphOutput output;
};

// 8-bit RGBA, display-encoded, top row first.
struct Pixels {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;
};

// A part of the frame: columns [x_begin, x_end) of the window come from `image` (same
// coordinates), which the recorded graph left in TRANSFER_SRC_OPTIMAL for the BLIT stage.
struct Blit {
    VkImage image = VK_NULL_HANDLE;
    uint32_t width = 0, height = 0;
    uint32_t x_begin = 0, x_end = UINT32_MAX;
};
// Records the frame's producers (the graph) into the frame's command buffer, after its
// fence was waited on, and returns what to blit into the swapchain image.
using FrameRecorder = std::function<std::vector<Blit>(VkCommandBuffer)>;

class Presenter {
  public:
    static constexpr uint32_t kFramesInFlight = 2;

    // Throws ag::Error (Runtime) when there is no display or no device can present.
    explicit Presenter(const PresenterOptions& options);
    ~Presenter();
    Presenter(const Presenter&) = delete;
    Presenter& operator=(const Presenter&) = delete;

    GLFWwindow* window() const { return window_; }
    // The size the swapchain has now (what the graph should render at).
    uint32_t width() const { return extent_.width; }
    uint32_t height() const { return extent_.height; }
    bool should_close() const;

    // Draws `pixels` (any size; the part that fits, the rest black), then `overlay` records
    // into the render pass, then presents. With `capture`, the presented image is read back
    // into *capture (RGBA; with the overlay, or the frame as blitted before the overlay
    // draws when `with_overlay` is false). Returns false if the frame was skipped (the
    // swapchain was out of date or the window minimised; it is recreated).
    bool present(const FrameRecorder& source, const std::function<void(VkCommandBuffer)>& overlay,
                 Pixels* capture = nullptr, bool with_overlay = true);
    // The device's enabled features (the VkDeviceCreateInfo::pNext chain), for
    // ag::vk::HostDevice; and a memory type of `bits` with `flags`.
    const void* enabled_features() const { return &features2_; }
    uint32_t memory_type(uint32_t bits, VkMemoryPropertyFlags flags) const;
    bool debug_utils() const { return options_.validation; }
    // A host-visible, coherent, mapped buffer of at least `wanted` bytes (recreated if smaller).
    void ensure_buffer(VkBuffer& buffer, VkDeviceMemory& memory, void*& map, VkDeviceSize& size,
                       VkDeviceSize wanted, VkBufferUsageFlags usage);

    // For the overlay (Dear ImGui's Vulkan backend).
    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physical_device() const { return physical_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    uint32_t queue_family() const { return family_; }
    VkRenderPass render_pass() const { return render_pass_; }
    uint32_t image_count() const { return uint32_t(images_.size()); }
    VkFormat format() const { return format_; }
    // What the swapchain is and why (HDR10, scRGB, SDR or the SDR fallback), for the screen.
    const std::string& swapchain_note() const { return swapchain_choice_.note; }
    std::string device_name() const { return device_name_; }
    // Runs `record` in a one-off command buffer and waits (font upload).
    void submit_once(const std::function<void(VkCommandBuffer)>& record);

    // Validation messages of the presenter's instance (WARNING or above).
    size_t validation_message_count() const { return messages_.size(); }
    const std::vector<std::string>& validation_messages() const { return messages_; }
    void on_message(const char* message);
    void wait_idle();
    // vkDeviceWaitIdle / vkQueueWaitIdle calls so far (rebuilds, swapchain recreation,
    // one-off submits): the frame loop's only other waits are the per-frame fences.
    uint64_t device_waits() const { return device_waits_; }
    // The frame-in-flight slot being recorded (0..kFramesInFlight-1): its previous use has
    // finished (present() waited on its fence before recording).
    uint32_t frame_slot() const { return frame_; }

  private:
    struct Frame {
        VkCommandBuffer cmd = VK_NULL_HANDLE;
        VkFence fence = VK_NULL_HANDLE;
        VkSemaphore acquired = VK_NULL_HANDLE;
        VkBuffer readback = VK_NULL_HANDLE;
        VkDeviceMemory readback_memory = VK_NULL_HANDLE;
        void* readback_map = nullptr;
        VkDeviceSize readback_size = 0;
    };
    void create_instance();
    void pick_device();
    void create_swapchain();
    void destroy_swapchain_objects();
    void recreate_swapchain();
    enum class Capture { None, Frame, WithOverlay };
    void record(Frame& f, uint32_t image, const FrameRecorder& source,
                const std::function<void(VkCommandBuffer)>& overlay, Capture capture);
    void copy_to_readback(Frame& f, VkImage image, VkPipelineStageFlags2 stage,
                          VkAccessFlags2 access, VkImageLayout layout);

    PresenterOptions options_;
    GLFWwindow* window_ = nullptr;
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkPhysicalDeviceMemoryProperties memory_props_{};
    std::string device_name_;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t family_ = 0;
    VkCommandPool pool_ = VK_NULL_HANDLE;
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    SwapchainChoice swapchain_choice_;
    bool hdr_metadata_ = false; // VK_EXT_hdr_metadata is enabled
    VkExtent2D extent_{};
    VkRenderPass render_pass_ = VK_NULL_HANDLE;
    std::vector<VkImage> images_;
    std::vector<VkImageView> views_;
    std::vector<VkFramebuffer> framebuffers_;
    std::vector<VkSemaphore> rendered_; // per swapchain image: presentation waits on it
    Frame frames_[kFramesInFlight];
    uint32_t frame_ = 0;
    bool resized_ = false;
    uint64_t device_waits_ = 0;
    std::vector<std::string> messages_;
    VkPhysicalDeviceVulkan13Features features13_{};
    VkPhysicalDeviceFeatures2 features2_{};
};

} // namespace viewer
