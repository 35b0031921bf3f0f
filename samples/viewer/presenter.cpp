#include "samples/viewer/presenter.h"
#include "samples/viewer/image_barrier.h"
#include "samples/viewer/print_line.h"

#include "engine/base/error.h"
#include "engine/vk/check.h"

#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstring>
#include <iostream>

namespace viewer {

using ag::fail_runtime;

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL on_debug(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                        VkDebugUtilsMessageTypeFlagsEXT type,
                                        const VkDebugUtilsMessengerCallbackDataEXT* data,
                                        void* user) {
    // As ag::vk::Context: VALIDATION messages at WARNING or above are findings.
    if ((type & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT) &&
        severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT)
        static_cast<Presenter*>(user)->on_message(data->pMessage);
    return VK_FALSE;
}

void on_resize(GLFWwindow*, int, int) {
    // Nothing to do here: present() notices the new framebuffer size itself.
}

} // namespace

Presenter::Presenter(const PresenterOptions& options) : options_(options) {
    if (!glfwInit()) {
        const char* why = nullptr;
        glfwGetError(&why);
        fail_runtime(std::string("no display: cannot open a window (") +
                     (why ? why : "glfwInit failed") +
                     "); set DISPLAY, or run under xvfb-run -a for a virtual one");
    }
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        fail_runtime("no Vulkan loader or surface support for windows (GLFW: vulkan not "
                     "supported)");
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    window_ = glfwCreateWindow(int(options.width), int(options.height), options.title.c_str(),
                               nullptr, nullptr);
    if (!window_) {
        glfwTerminate();
        fail_runtime("no display: glfwCreateWindow failed");
    }
    glfwSetFramebufferSizeCallback(window_, on_resize);
    create_instance();
    VK_CHECK(glfwCreateWindowSurface(instance_, window_, nullptr, &surface_));
    pick_device();

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    q.queueFamilyIndex = family_;
    q.queueCount = 1;
    q.pQueuePriorities = &priority;
    // What afterglow checks for when it adopts this device (docs/embedding.md).
    VkPhysicalDeviceFeatures supported{};
    vkGetPhysicalDeviceFeatures(physical_, &supported);
    features13_ = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    features13_.synchronization2 = VK_TRUE;
    features13_.dynamicRendering = VK_TRUE;
    features2_ = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    features2_.pNext = &features13_;
    features2_.features.shaderStorageImageExtendedFormats =
        supported.shaderStorageImageExtendedFormats;
    std::vector<const char*> exts = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
    uint32_t n_ext = 0;
    vkEnumerateDeviceExtensionProperties(physical_, nullptr, &n_ext, nullptr);
    std::vector<VkExtensionProperties> device_exts(n_ext);
    vkEnumerateDeviceExtensionProperties(physical_, nullptr, &n_ext, device_exts.data());
    for (const char* e : hdr_extensions(device_exts, false))
        exts.push_back(e);
    hdr_metadata_ = exts.size() > 1;
    VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    di.pNext = &features2_;
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &q;
    di.enabledExtensionCount = uint32_t(exts.size());
    di.ppEnabledExtensionNames = exts.data();
    VK_CHECK(vkCreateDevice(physical_, &di, nullptr, &device_));
    vkGetDeviceQueue(device_, family_, 0, &queue_);

    VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pi.queueFamilyIndex = family_;
    VK_CHECK(vkCreateCommandPool(device_, &pi, nullptr, &pool_));
    for (Frame& f : frames_) {
        VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        ai.commandPool = pool_;
        ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        ai.commandBufferCount = 1;
        VK_CHECK(vkAllocateCommandBuffers(device_, &ai, &f.cmd));
        VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
        VK_CHECK(vkCreateFence(device_, &fi, nullptr, &f.fence));
        VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VK_CHECK(vkCreateSemaphore(device_, &si, nullptr, &f.acquired));
    }
    create_swapchain();
}

Presenter::~Presenter() {
    if (device_) {
        vkDeviceWaitIdle(device_);
        destroy_swapchain_objects();
        if (swapchain_) vkDestroySwapchainKHR(device_, swapchain_, nullptr);
        if (render_pass_) vkDestroyRenderPass(device_, render_pass_, nullptr);
        for (Frame& f : frames_) {
            vkDestroyFence(device_, f.fence, nullptr);
            vkDestroySemaphore(device_, f.acquired, nullptr);
            if (f.readback) vkDestroyBuffer(device_, f.readback, nullptr);
            if (f.readback_memory) vkFreeMemory(device_, f.readback_memory, nullptr);
        }
        vkDestroyCommandPool(device_, pool_, nullptr);
        vkDestroyDevice(device_, nullptr);
    }
    if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

void Presenter::on_message(const char* message) {
    messages_.emplace_back(message);
}

bool Presenter::should_close() const {
    return glfwWindowShouldClose(window_);
}

void Presenter::wait_idle() {
    ++device_waits_;
    vkDeviceWaitIdle(device_);
}

void Presenter::create_instance() {
    uint32_t count = 0;
    const char** glfw_exts = glfwGetRequiredInstanceExtensions(&count);
    if (!glfw_exts) fail_runtime("no Vulkan surface extensions for this display");
    std::vector<const char*> exts(glfw_exts, glfw_exts + count);
    uint32_t n_ext = 0;
    vkEnumerateInstanceExtensionProperties(nullptr, &n_ext, nullptr);
    std::vector<VkExtensionProperties> available(n_ext);
    vkEnumerateInstanceExtensionProperties(nullptr, &n_ext, available.data());
    for (const char* e : hdr_extensions(available, true))
        exts.push_back(e); // lists the HDR colour spaces among the surface's formats
    std::vector<const char*> layers;
    if (options_.validation) {
        layers.push_back("VK_LAYER_KHRONOS_validation");
        exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "afterglow-view";
    app.apiVersion = VK_API_VERSION_1_3;
    VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT;
    mi.pfnUserCallback = on_debug;
    mi.pUserData = this;
    // Synchronisation validation as the engine's context turns it on (VK_LAYER_ENABLES
    // from the environment does the same for both instances).
    VkValidationFeatureEnableEXT enables[] = {
        VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;
    features.pNext = &mi;
    VkInstanceCreateInfo ii{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ii.pNext = options_.validation ? &features : nullptr;
    ii.pApplicationInfo = &app;
    ii.enabledExtensionCount = uint32_t(exts.size());
    ii.ppEnabledExtensionNames = exts.data();
    ii.enabledLayerCount = uint32_t(layers.size());
    ii.ppEnabledLayerNames = layers.data();
    VK_CHECK(vkCreateInstance(&ii, nullptr, &instance_));
    if (options_.validation) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
        if (create) VK_CHECK(create(instance_, &mi, nullptr, &messenger_));
    }
}

void Presenter::pick_device() {
    uint32_t count = 0;
    vkEnumeratePhysicalDevices(instance_, &count, nullptr);
    std::vector<VkPhysicalDevice> devices(count);
    vkEnumeratePhysicalDevices(instance_, &count, devices.data());
    // A Vulkan 1.3 device with a graphics queue that can present to the window; a discrete
    // GPU first (what ag::vk::Context picks by default too).
    int best = -1;
    for (size_t k = 0; k < devices.size(); ++k) {
        const VkPhysicalDevice d = devices[k];
        VkPhysicalDeviceProperties props;
        vkGetPhysicalDeviceProperties(d, &props);
        if (props.apiVersion < VK_API_VERSION_1_3) continue;
        if (!options_.device.empty() && options_.device != std::to_string(k) &&
            std::string(props.deviceName).find(options_.device) == std::string::npos)
            continue;
        uint32_t n = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(d, &n, nullptr);
        std::vector<VkQueueFamilyProperties> families(n);
        vkGetPhysicalDeviceQueueFamilyProperties(d, &n, families.data());
        for (uint32_t i = 0; i < n; ++i) {
            VkBool32 present = VK_FALSE;
            vkGetPhysicalDeviceSurfaceSupportKHR(d, i, surface_, &present);
            if (!present || !(families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT)) continue;
            const int score = props.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ? 2 : 1;
            if (score > best) {
                best = score;
                physical_ = d;
                family_ = i;
                device_name_ = props.deviceName;
            }
            break;
        }
    }
    if (!physical_)
        fail_runtime(options_.device.empty()
                         ? "no Vulkan 1.3 device can present to this window"
                         : "device '" + options_.device +
                               "': no Vulkan 1.3 device of that index or name can present to "
                               "this window");
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_props_);
}

void Presenter::create_swapchain() {
    VkSurfaceCapabilitiesKHR caps;
    VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical_, surface_, &caps));
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window_, &fw, &fh);
    if (caps.currentExtent.width != UINT32_MAX) {
        extent_ = caps.currentExtent;
    } else {
        extent_.width =
            std::clamp(uint32_t(fw), caps.minImageExtent.width, caps.maxImageExtent.width);
        extent_.height =
            std::clamp(uint32_t(fh), caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    if (extent_.width == 0 || extent_.height == 0) return; // minimised: try again later

    uint32_t n = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(physical_, surface_, &n, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(n);
    vkGetPhysicalDeviceSurfaceFormatsKHR(physical_, surface_, &n, formats.data());
    const SwapchainChoice choice = choose_swapchain_format(formats, options_.output);
    if (choice.note != swapchain_choice_.note)
        print_line(std::cout, "afterglow-view: " + choice.note);
    swapchain_choice_ = choice;
    const VkSurfaceFormatKHR chosen = choice.format;
    if (chosen.format == VK_FORMAT_UNDEFINED)
        fail_runtime("the window offers no 8-bit RGBA/BGRA swapchain format");
    const bool new_format = chosen.format != format_;
    format_ = chosen.format;

    vkGetPhysicalDeviceSurfacePresentModesKHR(physical_, surface_, &n, nullptr);
    std::vector<VkPresentModeKHR> modes(n);
    vkGetPhysicalDeviceSurfacePresentModesKHR(physical_, surface_, &n, modes.data());
    VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR; // always there
    const VkPresentModeKHR wanted =
        options_.mode == PresentMode::Mailbox     ? VK_PRESENT_MODE_MAILBOX_KHR
        : options_.mode == PresentMode::Immediate ? VK_PRESENT_MODE_IMMEDIATE_KHR
                                                  : VK_PRESENT_MODE_FIFO_KHR;
    if (std::find(modes.begin(), modes.end(), wanted) != modes.end()) mode = wanted;

    const VkImageUsageFlags usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                    VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                    VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    if ((caps.supportedUsageFlags & usage) != usage)
        fail_runtime("the swapchain cannot be a transfer source and destination");
    uint32_t image_count = std::max(caps.minImageCount + 1, 3u);
    if (caps.maxImageCount) image_count = std::min(image_count, caps.maxImageCount);

    VkSwapchainCreateInfoKHR si{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    si.surface = surface_;
    si.minImageCount = image_count;
    si.imageFormat = chosen.format;
    si.imageColorSpace = chosen.colorSpace;
    si.imageExtent = extent_;
    si.imageArrayLayers = 1;
    si.imageUsage = usage;
    si.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    si.preTransform = caps.currentTransform;
    si.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    si.presentMode = mode;
    si.clipped = VK_TRUE;
    si.oldSwapchain = swapchain_;
    VkSwapchainKHR next = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSwapchainKHR(device_, &si, nullptr, &next));
    if (swapchain_) vkDestroySwapchainKHR(device_, swapchain_, nullptr);
    swapchain_ = next;
    if (choice.hdr && hdr_metadata_) {
        auto set = reinterpret_cast<PFN_vkSetHdrMetadataEXT>(
            vkGetDeviceProcAddr(device_, "vkSetHdrMetadataEXT"));
        const VkHdrMetadataEXT m = hdr_metadata(choice, options_.output);
        if (set) set(device_, 1, &swapchain_, &m);
    }

    if (new_format && render_pass_) {
        vkDestroyRenderPass(device_, render_pass_, nullptr);
        render_pass_ = VK_NULL_HANDLE;
    }
    if (!render_pass_) {
        // The overlay's pass: loads the copied frame and draws over it. The copy before it
        // and the layout change after it are explicit barriers in record().
        VkAttachmentDescription a{};
        a.format = format_;
        a.samples = VK_SAMPLE_COUNT_1_BIT;
        a.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
        a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        a.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        a.finalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
        VkSubpassDescription sub{};
        sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
        sub.colorAttachmentCount = 1;
        sub.pColorAttachments = &ref;
        VkRenderPassCreateInfo ri{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
        ri.attachmentCount = 1;
        ri.pAttachments = &a;
        ri.subpassCount = 1;
        ri.pSubpasses = &sub;
        VK_CHECK(vkCreateRenderPass(device_, &ri, nullptr, &render_pass_));
    }

    vkGetSwapchainImagesKHR(device_, swapchain_, &n, nullptr);
    images_.resize(n);
    vkGetSwapchainImagesKHR(device_, swapchain_, &n, images_.data());
    for (VkImage img : images_) {
        VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vi.image = img;
        vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vi.format = format_;
        vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView view;
        VK_CHECK(vkCreateImageView(device_, &vi, nullptr, &view));
        views_.push_back(view);
        VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fi.renderPass = render_pass_;
        fi.attachmentCount = 1;
        fi.pAttachments = &view;
        fi.width = extent_.width;
        fi.height = extent_.height;
        fi.layers = 1;
        VkFramebuffer fb;
        VK_CHECK(vkCreateFramebuffer(device_, &fi, nullptr, &fb));
        framebuffers_.push_back(fb);
        VkSemaphoreCreateInfo si2{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore s;
        VK_CHECK(vkCreateSemaphore(device_, &si2, nullptr, &s));
        rendered_.push_back(s);
    }
}

void Presenter::destroy_swapchain_objects() {
    for (VkFramebuffer fb : framebuffers_)
        vkDestroyFramebuffer(device_, fb, nullptr);
    for (VkImageView v : views_)
        vkDestroyImageView(device_, v, nullptr);
    for (VkSemaphore s : rendered_)
        vkDestroySemaphore(device_, s, nullptr);
    framebuffers_.clear();
    views_.clear();
    rendered_.clear();
    images_.clear();
}

void Presenter::recreate_swapchain() {
    // Every frame in flight and every presentation must be done with the old images
    // (and their semaphores) before they go.
    wait_idle();
    destroy_swapchain_objects();
    create_swapchain();
}

void Presenter::ensure_buffer(VkBuffer& buffer, VkDeviceMemory& memory, void*& map,
                              VkDeviceSize& size, VkDeviceSize wanted, VkBufferUsageFlags usage) {
    if (size >= wanted) return;
    if (buffer) {
        vkDestroyBuffer(device_, buffer, nullptr);
        vkFreeMemory(device_, memory, nullptr);
    }
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = wanted;
    bi.usage = usage;
    VK_CHECK(vkCreateBuffer(device_, &bi, nullptr, &buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, buffer, &req);
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                             VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    VK_CHECK(vkAllocateMemory(device_, &ai, nullptr, &memory));
    VK_CHECK(vkBindBufferMemory(device_, buffer, memory, 0));
    VK_CHECK(vkMapMemory(device_, memory, 0, VK_WHOLE_SIZE, 0, &map));
    size = wanted;
}

namespace {
bool is_bgra(VkFormat f) {
    return f == VK_FORMAT_B8G8R8A8_UNORM || f == VK_FORMAT_B8G8R8A8_SRGB;
}
} // namespace

uint32_t Presenter::memory_type(uint32_t bits, VkMemoryPropertyFlags flags) const {
    for (uint32_t i = 0; i < memory_props_.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (memory_props_.memoryTypes[i].propertyFlags & flags) == flags)
            return i;
    fail_runtime("no memory type for an image or buffer of the viewer");
}

// The whole swapchain image into the frame's readback buffer; leaves the image in
// TRANSFER_SRC_OPTIMAL and the buffer visible to the host after the frame's fence.
void Presenter::copy_to_readback(Frame& f, VkImage image, VkPipelineStageFlags2 stage,
                                 VkAccessFlags2 access, VkImageLayout layout) {
    ensure_buffer(f.readback, f.readback_memory, f.readback_map, f.readback_size,
                  VkDeviceSize(extent_.width) * extent_.height * 4,
                  VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    image_barrier(f.cmd, image, stage, access, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                  VK_ACCESS_2_TRANSFER_READ_BIT, layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(f.cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, f.readback, 1,
                           &region);
    memory_barrier(f.cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

void Presenter::record(Frame& f, uint32_t index, const FrameRecorder& source,
                       const std::function<void(VkCommandBuffer)>& overlay, Capture capture) {
    const VkImage image = images_[index];
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(f.cmd, &bi));
    const std::vector<Blit> blits = source(f.cmd);
    bool covered = !blits.empty();
    for (const Blit& b : blits)
        covered &= b.width >= extent_.width && b.height >= extent_.height;
    // The acquire semaphore is waited on at the transfer stage; this barrier chains to it.
    image_barrier(f.cmd, image, VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0,
                  VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                  VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    if (!covered) {
        // A frame smaller than the window (the graph is being rebuilt for a new size).
        VkClearColorValue black{};
        VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vkCmdClearColorImage(f.cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &black, 1, &range);
        image_barrier(f.cmd, image, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    }
    // A blit, not a copy: the graph's output format (rgba8 or float) becomes the swapchain's
    // (B8G8R8A8 swaps channels; float -> UNORM rounds to nearest), texel for texel (NEAREST,
    // same offsets), so the presented codes are the CLI's PNG codes (within 1 for float).
    for (const Blit& b : blits) {
        const uint32_t x1 = std::min({b.x_end, b.width, extent_.width});
        const uint32_t y1 = std::min(b.height, extent_.height);
        if (b.x_begin >= x1 || y1 == 0) continue;
        VkImageBlit region{};
        region.srcSubresource = region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.srcOffsets[0] = region.dstOffsets[0] = {int32_t(b.x_begin), 0, 0};
        region.srcOffsets[1] = region.dstOffsets[1] = {int32_t(x1), int32_t(y1), 1};
        vkCmdBlitImage(f.cmd, b.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, image,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region, VK_FILTER_NEAREST);
    }
    const VkAccessFlags2 attachment =
        VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    if (capture == Capture::Frame) {
        // Without the UI: the frame as blitted, read before the overlay draws on it.
        copy_to_readback(f, image, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                         VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
        image_barrier(f.cmd, image, VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0,
                      VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, attachment,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                      VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    } else {
        image_barrier(
            f.cmd, image, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
            VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, attachment,
            VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    }
    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = render_pass_;
    rp.framebuffer = framebuffers_[index];
    rp.renderArea = {{0, 0}, extent_};
    vkCmdBeginRenderPass(f.cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
    if (overlay) overlay(f.cmd);
    vkCmdEndRenderPass(f.cmd);

    if (capture == Capture::WithOverlay) {
        copy_to_readback(f, image, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                         VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                         VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
        image_barrier(f.cmd, image, VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0,
                      VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, 0, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                      VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
    } else {
        image_barrier(f.cmd, image, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                      VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                      0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
    }
    VK_CHECK(vkEndCommandBuffer(f.cmd));
}

bool Presenter::present(const FrameRecorder& source,
                        const std::function<void(VkCommandBuffer)>& overlay, Pixels* capture,
                        bool with_overlay) {
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window_, &fw, &fh);
    if (fw == 0 || fh == 0) return false; // minimised
    if (!swapchain_ || extent_.width == 0 || uint32_t(fw) != extent_.width ||
        uint32_t(fh) != extent_.height || resized_) {
        resized_ = false;
        recreate_swapchain();
        if (extent_.width == 0 || extent_.height == 0) return false;
    }
    Frame& f = frames_[frame_];
    VK_CHECK(vkWaitForFences(device_, 1, &f.fence, VK_TRUE, UINT64_MAX));
    uint32_t index = 0;
    VkResult r =
        vkAcquireNextImageKHR(device_, swapchain_, UINT64_MAX, f.acquired, VK_NULL_HANDLE, &index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
        recreate_swapchain();
        return false;
    }
    if (r != VK_SUBOPTIMAL_KHR) VK_CHECK(r);
    VK_CHECK(vkResetFences(device_, 1, &f.fence));
    record(f, index, source, overlay,
           !capture       ? Capture::None
           : with_overlay ? Capture::WithOverlay
                          : Capture::Frame);

    VkSemaphoreSubmitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    wait.semaphore = f.acquired;
    wait.stageMask = VK_PIPELINE_STAGE_2_TRANSFER_BIT;
    VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    signal.semaphore = rendered_[index];
    // The layout transitions to PRESENT_SRC have ALL_COMMANDS as their second scope, so this
    // signal comes after them and the presentation engine sees the finished layout.
    signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    VkCommandBufferSubmitInfo cb{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cb.commandBuffer = f.cmd;
    VkSubmitInfo2 si{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    si.waitSemaphoreInfoCount = 1;
    si.pWaitSemaphoreInfos = &wait;
    si.commandBufferInfoCount = 1;
    si.pCommandBufferInfos = &cb;
    si.signalSemaphoreInfoCount = 1;
    si.pSignalSemaphoreInfos = &signal;
    VK_CHECK(vkQueueSubmit2(queue_, 1, &si, f.fence));

    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &rendered_[index];
    pi.swapchainCount = 1;
    pi.pSwapchains = &swapchain_;
    pi.pImageIndices = &index;
    r = vkQueuePresentKHR(queue_, &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
        resized_ = true;
    else
        VK_CHECK(r);

    if (capture) {
        VK_CHECK(vkWaitForFences(device_, 1, &f.fence, VK_TRUE, UINT64_MAX));
        capture->width = extent_.width;
        capture->height = extent_.height;
        capture->rgba.resize(size_t(extent_.width) * extent_.height * 4);
        const auto* src = static_cast<const uint8_t*>(f.readback_map);
        for (size_t i = 0; i < capture->rgba.size(); i += 4) {
            capture->rgba[i + 0] = is_bgra(format_) ? src[i + 2] : src[i + 0];
            capture->rgba[i + 1] = src[i + 1];
            capture->rgba[i + 2] = is_bgra(format_) ? src[i + 0] : src[i + 2];
            capture->rgba[i + 3] = src[i + 3];
        }
    }
    frame_ = (frame_ + 1) % kFramesInFlight;
    return true;
}

void Presenter::submit_once(const std::function<void(VkCommandBuffer)>& record_fn) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cmd;
    VK_CHECK(vkAllocateCommandBuffers(device_, &ai, &cmd));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
    record_fn(cmd);
    VK_CHECK(vkEndCommandBuffer(cmd));
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    VK_CHECK(vkQueueSubmit(queue_, 1, &si, VK_NULL_HANDLE));
    ++device_waits_;
    VK_CHECK(vkQueueWaitIdle(queue_));
    vkFreeCommandBuffers(device_, pool_, 1, &cmd);
}

} // namespace viewer
