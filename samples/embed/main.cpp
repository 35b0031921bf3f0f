// afterglow as a rendering backend: this program is the host. It creates its own Vulkan
// instance and device, fills its own HDR image on the GPU with a compute pass of its own,
// records a shipped graph into its own command buffers (two frames in flight) writing
// straight into its own output images, and checks the result. It writes the first frame's
// input (frame.exr) and output (embed.png), which the tests compare with the CLI's.
//
//   afterglow-embed [--out DIR] [--size WxH] [--frames N] [--measure N]
//                   [--out-format rgba32f|rgba16f|rgba8|srgb|bgra8|bgra8_srgb]
//   afterglow-embed --compare A.png B.png
// --compare: the largest difference of two PNGs in 8-bit codes (the package tests compare the
// sample's embed.png with the CLI's); exit 1 if over one code or the sizes differ.
// --out-format: the host's output image format (default: the graph's, rgba32f); afterglow
// writes it directly or through a copy it adds (docs/embedding.md, "Output formats").
// --measure N: after the frames, N rounds of (recorded frame, CPU-path frame on the same
// input, one image copy of the HDR frame), each submitted and waited for; prints medians.
//
// Exit 0: ok; 1: a check failed (or a validation message with AFTERGLOW_VALIDATION=1);
// 4: afterglow or Vulkan refused (the message names why).
#include "described.h"
#include "engine/base/error.h"
#include "engine/io/exr.h"
#include "engine/io/half.h"
#include "engine/io/png.h"
#include "engine/pipeline.h"
#include "engine/shipped/shipped.h"
#include "host.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

// ---- the host's own Vulkan setup ---------------------------------------------------
struct HostVulkan {
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    VkPhysicalDevice physical = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    uint32_t family = 0;
    VkQueue queue = VK_NULL_HANDLE;
    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    bool validation = false;
    int messages = 0;
};

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                          VkDebugUtilsMessageTypeFlagsEXT type,
                                          const VkDebugUtilsMessengerCallbackDataEXT* data,
                                          void* user) {
    if ((type & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT) &&
        severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        ++static_cast<HostVulkan*>(user)->messages;
        std::fprintf(stderr, "[validation] %s\n", data->pMessage);
    }
    return VK_FALSE;
}

void create_host(HostVulkan& h) {
    const char* v = std::getenv("AFTERGLOW_VALIDATION");
    h.validation = v && std::strcmp(v, "0") != 0;
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "afterglow-embed";
    app.apiVersion = VK_API_VERSION_1_3;
    std::vector<const char*> layers, extensions;
    if (h.validation) {
        layers.push_back("VK_LAYER_KHRONOS_validation");
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    info.enabledLayerCount = uint32_t(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    host::check(vkCreateInstance(&info, nullptr, &h.instance), "vkCreateInstance");
    if (h.validation) {
        VkDebugUtilsMessengerCreateInfoEXT m{
            VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
        m.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                            VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
        m.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT;
        m.pfnUserCallback = on_message;
        m.pUserData = &h;
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(h.instance, "vkCreateDebugUtilsMessengerEXT"));
        host::check(create(h.instance, &m, nullptr, &h.messenger),
                    "vkCreateDebugUtilsMessengerEXT");
    }
    uint32_t count = 1;
    VkResult r = vkEnumeratePhysicalDevices(h.instance, &count, &h.physical);
    if ((r != VK_SUCCESS && r != VK_INCOMPLETE) || count == 0)
        throw std::runtime_error("no Vulkan device");
    vkGetPhysicalDeviceQueueFamilyProperties(h.physical, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(h.physical, &count, families.data());
    for (uint32_t i = 0; i < count; ++i)
        if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
            h.family = i;
            break;
        }
    // What afterglow needs (ag::vk::Context checks it and names what is missing).
    h.f13.synchronization2 = VK_TRUE;
    h.f13.dynamicRendering = VK_TRUE;
    h.features.pNext = &h.f13;
    VkPhysicalDeviceFeatures supported;
    vkGetPhysicalDeviceFeatures(h.physical, &supported);
    h.features.features.shaderStorageImageExtendedFormats =
        supported.shaderStorageImageExtendedFormats;
    float priority = 1.0f;
    VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    q.queueFamilyIndex = h.family;
    q.queueCount = 1;
    q.pQueuePriorities = &priority;
    VkDeviceCreateInfo d{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    d.pNext = &h.features;
    d.queueCreateInfoCount = 1;
    d.pQueueCreateInfos = &q;
    host::check(vkCreateDevice(h.physical, &d, nullptr, &h.device), "vkCreateDevice");
    vkGetDeviceQueue(h.device, h.family, 0, &h.queue);
}

void destroy_host(HostVulkan& h) {
    vkDestroyDevice(h.device, nullptr);
    if (h.messenger) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(h.instance, "vkDestroyDebugUtilsMessengerEXT"));
        destroy(h.instance, h.messenger, nullptr);
    }
    vkDestroyInstance(h.instance, nullptr);
}

// ---- the host's own render pass: an HDR frame from a compute shader -----------------
// A dim gradient and a bright light (values up to 12) that moves with the frame.
const char* kFillShader = R"(#version 460
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, HDR_FORMAT) uniform writeonly image2D frame;
layout(push_constant) uniform Push { int index; } push;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy), size = imageSize(frame);
    if (any(greaterThanEqual(p, size))) return;
    vec2 uv = (vec2(p) + 0.5) / vec2(size);
    vec3 c = vec3(0.6 * uv.x, 0.4 * uv.y, 0.2 + 0.1 * uv.x * uv.y);
    if (abs(uv.x - 0.3 - 0.1 * push.index) < 0.06 && abs(uv.y - 0.5) < 0.06) c = vec3(12, 10, 8);
    imageStore(frame, p, vec4(c, 1.0));
}
)";

struct FillPass {
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;
};

FillPass make_fill(VkDevice d, ag::vk::ShaderCompiler& compiler, const host::Image& target) {
    FillPass f;
    const char* fmt = target.format == VK_FORMAT_R32G32B32A32_SFLOAT ? "rgba32f" : "rgba16f";
    const std::vector<uint32_t> spirv =
        compiler.compile_source("host_fill.comp", kFillShader, {std::string("HDR_FORMAT=") + fmt});
    VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1,
                                   VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo dsl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    dsl.bindingCount = 1;
    dsl.pBindings = &b;
    host::check(vkCreateDescriptorSetLayout(d, &dsl, nullptr, &f.set_layout), "set layout");
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, 4};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &f.set_layout;
    pl.pushConstantRangeCount = 1;
    pl.pPushConstantRanges = &range;
    host::check(vkCreatePipelineLayout(d, &pl, nullptr, &f.layout), "pipeline layout");
    VkShaderModuleCreateInfo sm{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    sm.codeSize = spirv.size() * 4;
    sm.pCode = spirv.data();
    VkShaderModule module;
    host::check(vkCreateShaderModule(d, &sm, nullptr, &module), "shader module");
    VkComputePipelineCreateInfo cp{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    cp.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    cp.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cp.stage.module = module;
    cp.stage.pName = "main";
    cp.layout = f.layout;
    host::check(vkCreateComputePipelines(d, VK_NULL_HANDLE, 1, &cp, nullptr, &f.pipeline),
                "compute pipeline");
    vkDestroyShaderModule(d, module, nullptr);
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = 1;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &size;
    host::check(vkCreateDescriptorPool(d, &pi, nullptr, &f.pool), "descriptor pool");
    VkDescriptorSetAllocateInfo a{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    a.descriptorPool = f.pool;
    a.descriptorSetCount = 1;
    a.pSetLayouts = &f.set_layout;
    host::check(vkAllocateDescriptorSets(d, &a, &f.set), "descriptor set");
    VkDescriptorImageInfo ii{VK_NULL_HANDLE, target.view, VK_IMAGE_LAYOUT_GENERAL};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = f.set;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    w.pImageInfo = &ii;
    vkUpdateDescriptorSets(d, 1, &w, 0, nullptr);
    return f;
}

void destroy_fill(VkDevice d, FillPass& f) {
    vkDestroyDescriptorPool(d, f.pool, nullptr);
    vkDestroyPipeline(d, f.pipeline, nullptr);
    vkDestroyPipelineLayout(d, f.layout, nullptr);
    vkDestroyDescriptorSetLayout(d, f.set_layout, nullptr);
}

bool bgra(VkFormat f) {
    return f == VK_FORMAT_B8G8R8A8_UNORM || f == VK_FORMAT_B8G8R8A8_SRGB;
}

bool eight_bit(VkFormat f) {
    return bgra(f) || f == VK_FORMAT_R8G8B8A8_UNORM || f == VK_FORMAT_R8G8B8A8_SRGB;
}

// Texel i (RGBA order) of a host image's bytes. 8-bit sRGB formats hold the display-encoded
// values the graph's gamma node wrote, as their UNORM twins do.
float texel(const uint8_t* p, VkFormat format, size_t i) {
    if (bgra(format)) {
        static constexpr size_t kFromRgba[4] = {2, 1, 0, 3};
        return p[i / 4 * 4 + kFromRgba[i % 4]] / 255.0f;
    }
    if (eight_bit(format)) return p[i] / 255.0f;
    if (format == VK_FORMAT_R16G16B16A16_SFLOAT) {
        uint16_t h;
        std::memcpy(&h, p + 2 * i, 2);
        return ag::half_to_float(h);
    }
    float f;
    std::memcpy(&f, p + 4 * i, 4);
    return f;
}

size_t texel_bytes(VkFormat f) {
    return eight_bit(f) ? 4 : f == VK_FORMAT_R16G16B16A16_SFLOAT ? 8 : 16;
}

VkFormat parse_out_format(const std::string& s) {
    if (s == "rgba32f") return VK_FORMAT_R32G32B32A32_SFLOAT;
    if (s == "rgba16f") return VK_FORMAT_R16G16B16A16_SFLOAT;
    if (s == "rgba8") return VK_FORMAT_R8G8B8A8_UNORM;
    if (s == "srgb") return VK_FORMAT_R8G8B8A8_SRGB;
    if (s == "bgra8") return VK_FORMAT_B8G8R8A8_UNORM;
    if (s == "bgra8_srgb") return VK_FORMAT_B8G8R8A8_SRGB;
    throw std::runtime_error("--out-format " + s +
                             ": expected rgba32f, rgba16f, rgba8, srgb, bgra8 or bgra8_srgb");
}

ag::Image to_image(const host::Buffer& b, VkFormat format, uint32_t w, uint32_t h) {
    ag::Image img(w, h, 4);
    for (size_t i = 0; i < img.data.size(); ++i)
        img.data[i] = texel(static_cast<const uint8_t*>(b.mapped), format, i);
    return img;
}

int compare(const std::string& a_path, const std::string& b_path) {
    const ag::Image a = ag::read_png(a_path), b = ag::read_png(b_path);
    if (a.width != b.width || a.height != b.height || a.channels != b.channels) {
        std::fprintf(stderr, "afterglow-embed: %s and %s differ in size\n", a_path.c_str(),
                     b_path.c_str());
        return 1;
    }
    float worst = 0;
    for (size_t i = 0; i < a.data.size(); ++i)
        worst = std::max(worst, std::abs(a.data[i] - b.data[i]) * 255.0f);
    std::printf("afterglow-embed: largest difference %.2f codes in 8 bits\n", worst);
    return worst <= 1.0f ? 0 : 1;
}

int run(int argc, char** argv) {
    if (argc == 4 && std::string(argv[1]) == "--compare") return compare(argv[2], argv[3]);
    std::string out_dir = ".";
    uint32_t w = 96, h = 64;
    int frames = 4, measure = 0;
    VkFormat requested_out = VK_FORMAT_UNDEFINED; // the graph's
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--out")
            out_dir = argv[i + 1];
        else if (a == "--size")
            std::sscanf(argv[i + 1], "%ux%u", &w, &h);
        else if (a == "--frames")
            frames = std::max(1, std::atoi(argv[i + 1]));
        else if (a == "--measure")
            measure = std::max(0, std::atoi(argv[i + 1]));
        else if (a == "--out-format")
            requested_out = parse_out_format(argv[i + 1]);
    }

    HostVulkan hv;
    create_host(hv);
    int status = 0;
    {
        // ---- afterglow on the host's device -------------------------------------
        ag::vk::HostDevice hd;
        hd.instance = hv.instance;
        hd.physical_device = hv.physical;
        hd.device = hv.device;
        hd.queue_family = hv.family;
        hd.api_version = VK_API_VERSION_1_3;
        hd.enabled_features = &hv.features;
        hd.debug_utils = hv.validation;
        ag::vk::Context ctx(hd);
        ag::vk::ShaderCompiler shaders;

        // The boundary: the host's fill pass writes scene.color in GENERAL from compute and
        // writes it again next frame; the host copies "final" out after the graph.
        const ag::graph::Access host_writes{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                            VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                            VK_IMAGE_LAYOUT_GENERAL};
        ag::EmbedOptions embed;
        embed.frames_in_flight = 2;
        embed.images = {
            {"scene.color", host_writes, host_writes},
            {"final",
             {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
             {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
              VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL},
             requested_out}};
        ag::config::SceneInfo scene;
        scene.width = w;
        scene.height = h;
        ag::Pipeline pipeline(ctx, shaders, ag::shipped::load_config("default.json"), scene, embed);

        // ---- the host's images, in the formats the graph asks for ----------------
        const VkFormat in_format = pipeline.host_format("scene.color");
        const VkFormat out_format = pipeline.host_format("final");
        host::Image color =
            host::make_image(hv.physical, hv.device, in_format, w, h,
                             VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                 VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
        host::Image out[2];
        host::Buffer readback[2];
        // A storage format is written by the graph's last pass, any other by its copy.
        VkFormatProperties out_props;
        vkGetPhysicalDeviceFormatProperties(hv.physical, out_format, &out_props);
        const VkImageUsageFlags out_usage =
            VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
            VK_IMAGE_USAGE_TRANSFER_DST_BIT |
            (out_props.optimalTilingFeatures & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT
                 ? VK_IMAGE_USAGE_STORAGE_BIT
                 : 0);
        for (int i = 0; i < 2; ++i) {
            out[i] = host::make_image(hv.physical, hv.device, out_format, w, h, out_usage);
            readback[i] = host::make_host_buffer(hv.physical, hv.device,
                                                 size_t(w) * h * texel_bytes(out_format),
                                                 VK_BUFFER_USAGE_TRANSFER_DST_BIT);
        }
        host::Buffer hdr =
            host::make_host_buffer(hv.physical, hv.device, size_t(w) * h * texel_bytes(in_format),
                                   VK_BUFFER_USAGE_TRANSFER_DST_BIT);
        FillPass fill = make_fill(hv.device, shaders, color);

        // ---- frames in flight: one command buffer and fence per slot --------------
        VkCommandPool pool;
        VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pi.queueFamilyIndex = hv.family;
        host::check(vkCreateCommandPool(hv.device, &pi, nullptr, &pool), "command pool");
        VkCommandBuffer cmds[2];
        VkCommandBufferAllocateInfo ca{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        ca.commandPool = pool;
        ca.commandBufferCount = 2;
        host::check(vkAllocateCommandBuffers(hv.device, &ca, cmds), "command buffers");
        VkFence fences[2];
        for (VkFence& f : fences) {
            VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
            fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
            host::check(vkCreateFence(hv.device, &fi, nullptr, &f), "fence");
        }
        double gpu_ms = 0;
        for (int k = 0; k < frames; ++k) {
            const int slot = k % 2;
            // Frame k - 2 used this slot: the host waits for it, then may read its timings.
            host::check(vkWaitForFences(hv.device, 1, &fences[slot], VK_TRUE, UINT64_MAX), "wait");
            if (k >= 2)
                for (auto& t : pipeline.frame_timings(uint64_t(k - 2)))
                    gpu_ms += t.ms;
            vkResetFences(hv.device, 1, &fences[slot]);
            VkCommandBuffer cmd = cmds[slot];
            vkResetCommandBuffer(cmd, 0);
            VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
            begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
            host::check(vkBeginCommandBuffer(cmd, &begin), "begin");
            // The host's own pass. Frame 0 starts from nothing; later frames find the image
            // where the graph left it (host_writes), so no barrier is needed, except after
            // frame 0's copy below.
            if (k == 0)
                host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
                              VK_PIPELINE_STAGE_2_NONE, 0, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                              VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
            if (k == 1)
                host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL,
                              VK_PIPELINE_STAGE_2_COPY_BIT, 0,
                              VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                              VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, fill.pipeline);
            vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, fill.layout, 0, 1,
                                    &fill.set, 0, nullptr);
            vkCmdPushConstants(cmd, fill.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, 4, &k);
            vkCmdDispatch(cmd, (w + 7) / 8, (h + 7) / 8, 1);

            // afterglow: the whole graph, into the host's command buffer and images.
            pipeline.record(
                cmd, uint64_t(k),
                {{"scene.color", host::described(color)}, {"final", host::described(out[slot])}},
                1.0f / 60.0f, uint32_t(k)); // dt, the shot's frame (film grain)

            // The host's own readback of what it wants to look at.
            host::copy_to_buffer(cmd, out[slot], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                 readback[slot]);
            if (k == 0) {
                host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL,
                              VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                              VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                              VK_ACCESS_2_TRANSFER_READ_BIT);
                host::copy_to_buffer(cmd, color, VK_IMAGE_LAYOUT_GENERAL, hdr);
            }
            host::check(vkEndCommandBuffer(cmd), "end");
            VkCommandBufferSubmitInfo ci{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
            ci.commandBuffer = cmd;
            VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
            submit.commandBufferInfoCount = 1;
            submit.pCommandBufferInfos = &ci;
            host::check(vkQueueSubmit2(hv.queue, 1, &submit, fences[slot]), "submit");
            if (k == 0) {
                // Frame 0's output is what the tests compare: keep it before slot 0 reuses
                // the buffer (the host would normally present instead).
                host::check(vkWaitForFences(hv.device, 1, &fences[0], VK_TRUE, UINT64_MAX), "wait");
                ag::write_png(out_dir + "/embed.png", to_image(readback[0], out_format, w, h));
                ag::write_exr(out_dir + "/frame.exr", to_image(hdr, in_format, w, h),
                              in_format == VK_FORMAT_R16G16B16A16_SFLOAT);
            }
        }
        host::check(vkWaitForFences(hv.device, 2, fences, VK_TRUE, UINT64_MAX), "wait");
        const ag::Image last = to_image(readback[(frames - 1) % 2], out_format, w, h);
        float lo = 1e9f, hi = -1e9f;
        for (float v : last.data) {
            if (!std::isfinite(v)) status = 1;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        if (hi - lo < 0.1f) {
            std::fprintf(stderr, "afterglow-embed: the output is flat (%g .. %g)\n", lo, hi);
            status = 1;
        }
        if (measure > 0) {
            // Wall time of a whole frame, submit to fence, for the two paths and a copy.
            using clock = std::chrono::steady_clock;
            auto timed = [&](const auto& body) {
                const auto t = clock::now();
                body();
                return std::chrono::duration<double, std::milli>(clock::now() - t).count();
            };
            auto submit_wait = [&](const auto& rec) {
                vkResetFences(hv.device, 1, &fences[0]);
                vkResetCommandBuffer(cmds[0], 0);
                VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
                host::check(vkBeginCommandBuffer(cmds[0], &begin), "begin");
                rec(cmds[0]);
                host::check(vkEndCommandBuffer(cmds[0]), "end");
                VkCommandBufferSubmitInfo ci{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
                ci.commandBuffer = cmds[0];
                VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
                submit.commandBufferInfoCount = 1;
                submit.pCommandBufferInfos = &ci;
                host::check(vkQueueSubmit2(hv.queue, 1, &submit, fences[0]), "submit");
                host::check(vkWaitForFences(hv.device, 1, &fences[0], VK_TRUE, UINT64_MAX), "wait");
            };
            const ag::Image frame0 = to_image(hdr, in_format, w, h);
            ag::Pipeline cpu(ctx, shaders, ag::shipped::load_config("default.json"), scene);
            host::Image copy =
                host::make_image(hv.physical, hv.device, in_format, w, h,
                                 VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT);
            std::vector<double> recorded, cpu_path, copies;
            uint64_t next = uint64_t(frames);
            for (int i = 0; i < measure; ++i) {
                recorded.push_back(timed([&] {
                    submit_wait([&](VkCommandBuffer cmd) {
                        const uint64_t f = next++;
                        pipeline.record(cmd, f,
                                        {{"scene.color", host::described(color)},
                                         {"final", host::described(out[f % 2])}},
                                        1.0f / 60.0f, uint32_t(f));
                    });
                }));
                cpu_path.push_back(timed([&] {
                    cpu.run({.color = frame0});
                    (void)cpu.output("final");
                }));
                copies.push_back(timed([&] {
                    submit_wait([&](VkCommandBuffer cmd) {
                        host::barrier(cmd, copy.image, VK_IMAGE_LAYOUT_UNDEFINED,
                                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                      VK_PIPELINE_STAGE_2_COPY_BIT, 0, VK_PIPELINE_STAGE_2_COPY_BIT,
                                      VK_ACCESS_2_TRANSFER_WRITE_BIT);
                        host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_GENERAL,
                                      VK_IMAGE_LAYOUT_GENERAL,
                                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                      VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
                        VkImageCopy region{};
                        region.srcSubresource =
                            region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
                        region.extent = {w, h, 1};
                        vkCmdCopyImage(cmd, color.image, VK_IMAGE_LAYOUT_GENERAL, copy.image,
                                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
                        host::barrier(cmd, color.image, VK_IMAGE_LAYOUT_GENERAL,
                                      VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_COPY_BIT, 0,
                                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
                    });
                }));
            }
            auto median = [](std::vector<double> v) {
                std::sort(v.begin(), v.end());
                return v[v.size() / 2];
            };
            const double r = median(recorded), c = median(cpu_path), k = median(copies);
            std::printf(
                "measure %ux%u, median of %d: recorded path %.1f ms (%.1f copies), CPU-image "
                "path %.1f ms (%.1f copies), one %s image copy %.2f ms\n",
                w, h, measure, r, r / k, c, c / k,
                in_format == VK_FORMAT_R32G32B32A32_SFLOAT ? "rgba32f" : "rgba16f", k);
            host::destroy(hv.device, copy);
        }
        // A new extent rebuilds the graph (after the host's frames are done).
        const std::string resized = pipeline.resize(w / 2, h / 2);
        if (!resized.empty()) {
            std::fprintf(stderr, "afterglow-embed: resize: %s\n", resized.c_str());
            status = 1;
        }
        std::printf("afterglow-embed: %d frames of %ux%u on %s, %.3f ms of GPU time in "
                    "the graph for the frames read back\n",
                    frames, w, h, ctx.device_name().c_str(), gpu_ms);

        for (VkFence f : fences)
            vkDestroyFence(hv.device, f, nullptr);
        vkDestroyCommandPool(hv.device, pool, nullptr);
        destroy_fill(hv.device, fill);
        host::destroy(hv.device, color);
        host::destroy(hv.device, hdr);
        for (int i = 0; i < 2; ++i) {
            host::destroy(hv.device, out[i]);
            host::destroy(hv.device, readback[i]);
        }
    } // afterglow's objects go before the host's device
    if (hv.messages) {
        std::fprintf(stderr, "afterglow-embed: %d validation messages\n", hv.messages);
        status = 1;
    }
    destroy_host(hv);
    if (status == 0) std::printf("afterglow-embed: ok\n");
    return status;
}

} // namespace

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const ag::Error& e) {
        std::fprintf(stderr, "afterglow-embed: error: %s\n", e.what());
        return 4;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "afterglow-embed: error: %s\n", e.what());
        return 4;
    }
}
