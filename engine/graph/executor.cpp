#include "engine/graph/executor.h"

#include "engine/error.h"
#include "engine/graph/device_fit.h"
#include "engine/graph/verifier.h"
#include "engine/io/half.h"
#include "engine/vk/check.h"

#include <cmath>
#include <cstring>
#include <tuple>

namespace ag::graph {

using vk::check;

struct Executor::Impl {
    struct Memory {
        VkDeviceMemory memory = VK_NULL_HANDLE;
        void* mapped = nullptr;
    };
    struct PhysImage {
        VkImage image = VK_NULL_HANDLE;
        Memory mem;
    };
    struct Buffer {
        VkBuffer buffer = VK_NULL_HANDLE;
        Memory mem;
        VkDeviceSize bytes = 0;
    };
    struct StepObjects {
        VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
        VkPipelineLayout layout = VK_NULL_HANDLE;
        VkPipeline pipeline = VK_NULL_HANDLE;
        VkDescriptorSet set = VK_NULL_HANDLE;
        uint32_t groups[3] = {1, 1, 1};
        VkShaderStageFlags stages = VK_SHADER_STAGE_COMPUTE_BIT;
        // Raster passes only:
        std::vector<VkImageView> color_views;
        std::vector<VkClearColorValue> clears;
        VkImageView depth_view = VK_NULL_HANDLE;
        VkExtent2D extent{};
        VkBuffer vertices = VK_NULL_HANDLE, indices = VK_NULL_HANDLE;
    };

    VkDevice device = VK_NULL_HANDLE;
    std::vector<PhysImage> images; // by physical index (empty for buffers)
    std::vector<Buffer> buffers;   // by physical index (empty for images)
    std::map<ResourceId, Buffer> staging_in, staging_out;
    std::map<std::tuple<uint32_t, uint32_t, uint32_t>, VkImageView> views;
    VkSampler linear = VK_NULL_HANDLE, nearest = VK_NULL_HANDLE;
    std::vector<StepObjects> steps;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkQueryPool queries = VK_NULL_HANDLE;
    bool timestamps = false;
    uint64_t frames = 0; // frames run: history resources hold the last one's state after 1

    ~Impl() {
        if (!device) return;
        for (auto& s : steps) {
            vkDestroyPipeline(device, s.pipeline, nullptr);
            vkDestroyPipelineLayout(device, s.layout, nullptr);
            vkDestroyDescriptorSetLayout(device, s.set_layout, nullptr);
        }
        vkDestroyDescriptorPool(device, pool, nullptr);
        vkDestroyQueryPool(device, queries, nullptr);
        for (auto& [k, v] : views)
            vkDestroyImageView(device, v, nullptr);
        vkDestroySampler(device, linear, nullptr);
        vkDestroySampler(device, nearest, nullptr);
        for (auto& i : images) {
            vkDestroyImage(device, i.image, nullptr);
            vkFreeMemory(device, i.mem.memory, nullptr);
        }
        auto free_buffer = [&](Buffer& b) {
            vkDestroyBuffer(device, b.buffer, nullptr);
            vkFreeMemory(device, b.mem.memory, nullptr);
        };
        for (auto& b : buffers)
            free_buffer(b);
        for (auto& [k, b] : staging_in)
            free_buffer(b);
        for (auto& [k, b] : staging_out)
            free_buffer(b);
    }
};

namespace {

VkDescriptorType descriptor_type(Usage u) {
    switch (u) {
    case Usage::Sampled:
        return VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    case Usage::StorageRead:
    case Usage::StorageWrite:
    case Usage::ReadWrite:
        return VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    case Usage::Uniform:
        return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    default:
        return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    }
}

Executor::Impl::Buffer make_buffer(vk::Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage,
                                   bool host) {
    Executor::Impl::Buffer b;
    b.bytes = bytes;
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = bytes;
    info.usage = usage;
    check(vkCreateBuffer(ctx.device(), &info, nullptr, &b.buffer), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(ctx.device(), b.buffer, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex =
        ctx.find_memory_type(req.memoryTypeBits, host ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                            VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                                      : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    check(vkAllocateMemory(ctx.device(), &alloc, nullptr, &b.mem.memory), "vkAllocateMemory");
    check(vkBindBufferMemory(ctx.device(), b.buffer, b.mem.memory, 0), "vkBindBufferMemory");
    if (host)
        check(vkMapMemory(ctx.device(), b.mem.memory, 0, bytes, 0, &b.mem.mapped), "vkMapMemory");
    return b;
}

VkImageAspectFlags aspect_of(Format f) {
    return format_is_depth(f) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}

uint64_t mip0_bytes(const Plan& plan, ResourceId r) {
    const Resource& res = plan.graph.resource(r);
    if (res.kind == ResourceKind::Buffer) return res.buffer_bytes;
    const Extent e = plan.resources[r].extent;
    return uint64_t(e.width) * e.height * format_bytes(res.image.format);
}

VkShaderModule make_module(vk::Context& ctx, const std::vector<uint32_t>& spirv) {
    VkShaderModuleCreateInfo sm{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    sm.codeSize = spirv.size() * 4;
    sm.pCode = spirv.data();
    VkShaderModule module;
    check(vkCreateShaderModule(ctx.device(), &sm, nullptr, &module), "vkCreateShaderModule");
    return module;
}

VkPipeline make_compute_pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders,
                                 const std::string& shader, const std::vector<std::string>& defines,
                                 VkPipelineLayout layout) {
    VkShaderModule module = make_module(ctx, shaders.compile(shader, defines));
    VkComputePipelineCreateInfo cp{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    cp.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    cp.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cp.stage.module = module;
    cp.stage.pName = "main";
    cp.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkResult r = vkCreateComputePipelines(ctx.device(), VK_NULL_HANDLE, 1, &cp, nullptr, &pipeline);
    vkDestroyShaderModule(ctx.device(), module, nullptr);
    check(r, "vkCreateComputePipelines");
    return pipeline;
}

// Dynamic rendering, the fixed vertex layout of RasterDraw, viewport and scissor dynamic.
VkPipeline make_raster_pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders, const Graph& g,
                                const ComputePass& pass, const std::vector<std::string>& defines,
                                VkPipelineLayout layout) {
    VkShaderModule vert = make_module(ctx, shaders.compile(pass.raster.vertex_shader, defines));
    VkShaderModule frag = make_module(ctx, shaders.compile(pass.raster.fragment_shader, defines));
    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vert;
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = frag;
    stages[1].pName = "main";

    VkVertexInputBindingDescription binding{0, 36, VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription attributes[4] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                       {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12},
                                                       {2, 0, VK_FORMAT_R32G32_SFLOAT, 24},
                                                       {3, 0, VK_FORMAT_R32_UINT, 32}};
    VkPipelineVertexInputStateCreateInfo vi{
        VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vi.vertexBindingDescriptionCount = 1;
    vi.pVertexBindingDescriptions = &binding;
    vi.vertexAttributeDescriptionCount = 4;
    vi.pVertexAttributeDescriptions = attributes;
    VkPipelineInputAssemblyStateCreateInfo ia{
        VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{
        VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = pass.raster.cull_back_faces ? VK_CULL_MODE_BACK_BIT : VK_CULL_MODE_NONE;
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{
        VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;

    std::vector<VkFormat> color_formats;
    VkFormat depth_format = VK_FORMAT_UNDEFINED;
    for (const Use& u : pass.uses) {
        if (u.usage == Usage::ColorAttachment)
            color_formats.push_back(vk_format(g.resource(u.resource).image.format));
        if (u.usage == Usage::DepthAttachment)
            depth_format = vk_format(g.resource(u.resource).image.format);
    }
    VkPipelineDepthStencilStateCreateInfo ds{
        VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = ds.depthWriteEnable = depth_format != VK_FORMAT_UNDEFINED;
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    std::vector<VkPipelineColorBlendAttachmentState> blend(color_formats.size());
    for (auto& b : blend)
        b.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                           VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    VkPipelineColorBlendStateCreateInfo cb{
        VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = uint32_t(blend.size());
    cb.pAttachments = blend.data();
    VkDynamicState dynamic[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dyn{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dyn.dynamicStateCount = 2;
    dyn.pDynamicStates = dynamic;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = uint32_t(color_formats.size());
    rendering.pColorAttachmentFormats = color_formats.data();
    rendering.depthAttachmentFormat = depth_format;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.pNext = &rendering;
    info.stageCount = 2;
    info.pStages = stages;
    info.pVertexInputState = &vi;
    info.pInputAssemblyState = &ia;
    info.pViewportState = &vp;
    info.pRasterizationState = &rs;
    info.pMultisampleState = &ms;
    info.pDepthStencilState = &ds;
    info.pColorBlendState = &cb;
    info.pDynamicState = &dyn;
    info.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkResult r =
        vkCreateGraphicsPipelines(ctx.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline);
    vkDestroyShaderModule(ctx.device(), vert, nullptr);
    vkDestroyShaderModule(ctx.device(), frag, nullptr);
    check(r, "vkCreateGraphicsPipelines");
    return pipeline;
}

// One draw with dynamic rendering: attachments cleared on load, stored at the end.
void record_draw(VkCommandBuffer cmd, const Executor::Impl::StepObjects& so, uint32_t index_count) {
    std::vector<VkRenderingAttachmentInfo> colors;
    for (size_t i = 0; i < so.color_views.size(); ++i) {
        VkRenderingAttachmentInfo a{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
        a.imageView = so.color_views[i];
        a.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
        a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        a.clearValue.color = so.clears[i];
        colors.push_back(a);
    }
    VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depth.imageView = so.depth_view;
    depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    depth.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo info{VK_STRUCTURE_TYPE_RENDERING_INFO};
    info.renderArea = {{0, 0}, so.extent};
    info.layerCount = 1;
    info.colorAttachmentCount = uint32_t(colors.size());
    info.pColorAttachments = colors.data();
    if (so.depth_view) info.pDepthAttachment = &depth;
    vkCmdBeginRendering(cmd, &info);
    VkViewport viewport{0, 0, float(so.extent.width), float(so.extent.height), 0, 1};
    VkRect2D scissor{{0, 0}, so.extent};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &so.vertices, &offset);
    vkCmdBindIndexBuffer(cmd, so.indices, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, index_count, 1, 0, 0, 0);
    vkCmdEndRendering(cmd);
}

} // namespace

Executor::Executor(vk::Context& ctx, vk::ShaderCompiler& shaders, Plan plan,
                   const ExecutorOptions& options)
    : ctx_(ctx), plan_(std::move(plan)), impl_(std::make_unique<Impl>()) {
    if (options.verify) {
        const auto problems = verify(plan_);
        if (!problems.empty()) {
            std::string all;
            for (auto& p : problems)
                all += "\n  " + p;
            fail_runtime("hazard verifier rejected the plan:" + all);
        }
    }
    Impl& m = *impl_;
    m.device = ctx.device();
    const Graph& g = plan_.graph;
    for (auto [prev, next] : g.histories()) {
        const Extent a = plan_.resources[prev].extent, b = plan_.resources[next].extent;
        if (g.resource(prev).kind == ResourceKind::Image &&
            (a.width != b.width || a.height != b.height))
            fail_config("render graph: history '" + g.resource(prev).name + "' is " +
                        std::to_string(a.width) + "x" + std::to_string(a.height) + " but '" +
                        g.resource(next).name + "' is " + std::to_string(b.width) + "x" +
                        std::to_string(b.height));
    }

    check_fits_device(plan_, device_limits(ctx)); // before anything is created
    // Physical resources.
    m.images.resize(plan_.physicals.size());
    m.buffers.resize(plan_.physicals.size());
    for (size_t i = 0; i < plan_.physicals.size(); ++i) {
        const Physical& p = plan_.physicals[i];
        std::string names;
        for (ResourceId r : p.residents)
            names += (names.empty() ? "" : "+") + g.resource(r).name;
        if (p.kind == ResourceKind::Buffer) {
            m.buffers[i] = make_buffer(
                ctx, p.bytes,
                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT |
                    VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                    VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                false);
            ctx.set_name(uint64_t(m.buffers[i].buffer), VK_OBJECT_TYPE_BUFFER, names);
            continue;
        }
        const VkFormat format = vk_format(p.format);
        const bool depth = format_is_depth(p.format);
        VkFormatProperties fp;
        vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), format, &fp);
        const VkFormatFeatureFlags need = depth ? VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT
                                                : VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
        if (!(fp.optimalTilingFeatures & need))
            fail_runtime(ctx.device_name() + " cannot use " + format_name(p.format) + " as " +
                         (depth ? "a depth attachment" : "a storage image") + " (needed by " +
                         names + ")");
        const bool attachment =
            !depth && (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT);
        VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
        info.imageType = VK_IMAGE_TYPE_2D;
        info.format = format;
        info.extent = {p.extent.width, p.extent.height, 1};
        info.mipLevels = p.mips;
        info.arrayLayers = 1;
        info.samples = VK_SAMPLE_COUNT_1_BIT;
        info.tiling = VK_IMAGE_TILING_OPTIMAL;
        info.usage =
            VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
            VK_IMAGE_USAGE_TRANSFER_DST_BIT |
            (depth ? VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT : VK_IMAGE_USAGE_STORAGE_BIT) |
            (attachment ? VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT : 0);
        info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        check(vkCreateImage(m.device, &info, nullptr, &m.images[i].image), "vkCreateImage");
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(m.device, m.images[i].image, &req);
        VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        alloc.allocationSize = req.size;
        alloc.memoryTypeIndex =
            ctx.find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        check(vkAllocateMemory(m.device, &alloc, nullptr, &m.images[i].mem.memory),
              "vkAllocateMemory");
        check(vkBindImageMemory(m.device, m.images[i].image, m.images[i].mem.memory, 0),
              "vkBindImageMemory");
        ctx.set_name(uint64_t(m.images[i].image), VK_OBJECT_TYPE_IMAGE, names);
    }

    // Staging for uploads and readbacks.
    for (ResourceId r = 0; r < g.resources().size(); ++r) {
        const Resource& res = g.resource(r);
        if (!plan_.resources[r].used) continue;
        if (res.imported)
            m.staging_in[r] =
                make_buffer(ctx, mip0_bytes(plan_, r), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
        if (res.exported && !res.history)
            m.staging_out[r] =
                make_buffer(ctx, mip0_bytes(plan_, r), VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
        if (res.imported) std::memset(m.staging_in[r].mem.mapped, 0, mip0_bytes(plan_, r));
    }

    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = sampler.minFilter = VK_FILTER_LINEAR;
    sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW =
        VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    sampler.maxLod = VK_LOD_CLAMP_NONE;
    check(vkCreateSampler(m.device, &sampler, nullptr, &m.linear), "vkCreateSampler");
    sampler.magFilter = sampler.minFilter = VK_FILTER_NEAREST;
    check(vkCreateSampler(m.device, &sampler, nullptr, &m.nearest), "vkCreateSampler");

    // Descriptor pool sized for every step.
    std::map<VkDescriptorType, uint32_t> counts;
    for (const Step& s : plan_.steps)
        for (const Use& u : g.passes()[s.pass].uses)
            if (usage_is_descriptor(u.usage)) ++counts[descriptor_type(u.usage)];
    std::vector<VkDescriptorPoolSize> sizes;
    for (auto& [t, n] : counts)
        sizes.push_back({t, n});
    VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool_info.maxSets = uint32_t(std::max<size_t>(1, plan_.steps.size()));
    pool_info.poolSizeCount = uint32_t(sizes.size());
    pool_info.pPoolSizes = sizes.data();
    if (!sizes.empty())
        check(vkCreateDescriptorPool(m.device, &pool_info, nullptr, &m.pool),
              "vkCreateDescriptorPool");

    auto view_of = [&](ResourceId r, uint32_t base, uint32_t count) {
        const uint32_t phys = plan_.resources[r].physical;
        auto key = std::make_tuple(phys, base, count);
        if (auto it = m.views.find(key); it != m.views.end()) return it->second;
        VkImageViewCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        info.image = m.images[phys].image;
        info.viewType = VK_IMAGE_VIEW_TYPE_2D;
        info.format = vk_format(plan_.physicals[phys].format);
        info.subresourceRange = {aspect_of(plan_.physicals[phys].format), base, count, 0, 1};
        VkImageView v;
        check(vkCreateImageView(m.device, &info, nullptr, &v), "vkCreateImageView");
        return m.views[key] = v;
    };

    // Pipelines and descriptor sets, one per step.
    m.steps.resize(plan_.steps.size());
    for (size_t i = 0; i < plan_.steps.size(); ++i) {
        const ComputePass& pass = g.passes()[plan_.steps[i].pass];
        Impl::StepObjects& so = m.steps[i];
        std::vector<VkDescriptorSetLayoutBinding> bindings;
        std::vector<std::string> defines = pass.defines;
        const bool raster = pass.kind == PassKind::Raster;
        const VkShaderStageFlags stages =
            raster ? VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT
                   : VK_SHADER_STAGE_COMPUTE_BIT;
        so.stages = stages;
        for (uint32_t b = 0; b < pass.uses.size(); ++b) {
            const Use& u = pass.uses[b];
            if (!usage_is_descriptor(u.usage)) continue; // attachments, vertex input
            bindings.push_back({b, descriptor_type(u.usage), 1, stages, nullptr});
            if (usage_is_image(u.usage))
                defines.push_back("AG_FMT_" + std::to_string(b) + "=" +
                                  glsl_format(g.resource(u.resource).image.format));
        }
        VkDescriptorSetLayoutCreateInfo dsl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
        dsl.bindingCount = uint32_t(bindings.size());
        dsl.pBindings = bindings.data();
        check(vkCreateDescriptorSetLayout(m.device, &dsl, nullptr, &so.set_layout),
              "vkCreateDescriptorSetLayout");
        VkPushConstantRange range{stages, 0, uint32_t(pass.push_constants.size())};
        VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        pl.setLayoutCount = 1;
        pl.pSetLayouts = &so.set_layout;
        pl.pushConstantRangeCount = pass.push_constants.empty() ? 0 : 1;
        pl.pPushConstantRanges = &range;
        check(vkCreatePipelineLayout(m.device, &pl, nullptr, &so.layout), "vkCreatePipelineLayout");

        if (raster)
            so.pipeline = make_raster_pipeline(ctx, shaders, g, pass, defines, so.layout);
        else
            so.pipeline = make_compute_pipeline(ctx, shaders, pass.shader, defines, so.layout);
        ctx.set_name(uint64_t(so.pipeline), VK_OBJECT_TYPE_PIPELINE, pass.name);

        if (!bindings.empty()) {
            VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
            alloc.descriptorPool = m.pool;
            alloc.descriptorSetCount = 1;
            alloc.pSetLayouts = &so.set_layout;
            check(vkAllocateDescriptorSets(m.device, &alloc, &so.set), "vkAllocateDescriptorSets");
            std::vector<VkDescriptorImageInfo> image_infos(pass.uses.size());
            std::vector<VkDescriptorBufferInfo> buffer_infos(pass.uses.size());
            std::vector<VkWriteDescriptorSet> writes;
            for (uint32_t b = 0; b < pass.uses.size(); ++b) {
                const Use& u = pass.uses[b];
                if (!usage_is_descriptor(u.usage)) continue;
                VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
                w.dstSet = so.set;
                w.dstBinding = b;
                w.descriptorCount = 1;
                w.descriptorType = descriptor_type(u.usage);
                if (usage_is_image(u.usage)) {
                    image_infos[b].imageView = view_of(u.resource, u.base_mip, u.mip_count);
                    image_infos[b].imageLayout = access_for(u.usage, pass.kind).layout;
                    image_infos[b].sampler = u.filter == Filter::Linear ? m.linear : m.nearest;
                    w.pImageInfo = &image_infos[b];
                } else {
                    buffer_infos[b].buffer = m.buffers[plan_.resources[u.resource].physical].buffer;
                    buffer_infos[b].range = g.resource(u.resource).buffer_bytes;
                    w.pBufferInfo = &buffer_infos[b];
                }
                writes.push_back(w);
            }
            vkUpdateDescriptorSets(m.device, uint32_t(writes.size()), writes.data(), 0, nullptr);
        }

        if (raster) {
            for (const Use& u : pass.uses) {
                const PlannedResource& pr = plan_.resources[u.resource];
                if (u.usage == Usage::ColorAttachment) {
                    so.color_views.push_back(view_of(u.resource, 0, 1));
                    VkClearColorValue c;
                    std::memcpy(c.float32, u.clear, sizeof u.clear);
                    so.clears.push_back(c);
                    so.extent = {pr.extent.width, pr.extent.height};
                } else if (u.usage == Usage::DepthAttachment) {
                    so.depth_view = view_of(u.resource, 0, 1);
                    so.extent = {pr.extent.width, pr.extent.height};
                } else if (u.usage == Usage::VertexBuffer) {
                    so.vertices = m.buffers[pr.physical].buffer;
                } else if (u.usage == Usage::IndexBuffer) {
                    so.indices = m.buffers[pr.physical].buffer;
                }
            }
        }
        const Dispatch& d = pass.dispatch;
        if (d.cover != kNoResource) {
            const Extent e = plan_.resources[d.cover].extent;
            const uint32_t w = std::max(1u, e.width >> d.mip), h = std::max(1u, e.height >> d.mip);
            so.groups[0] = (w + d.local_x - 1) / d.local_x;
            so.groups[1] = (h + d.local_y - 1) / d.local_y;
            so.groups[2] = 1;
        } else {
            so.groups[0] = d.groups_x;
            so.groups[1] = d.groups_y;
            so.groups[2] = d.groups_z;
        }
    }

    m.timestamps = ctx.properties().limits.timestampComputeAndGraphics && !plan_.steps.empty();
    if (m.timestamps) {
        VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        q.queryType = VK_QUERY_TYPE_TIMESTAMP;
        q.queryCount = uint32_t(plan_.steps.size() * 2);
        check(vkCreateQueryPool(m.device, &q, nullptr, &m.queries), "vkCreateQueryPool");
    }
}

Executor::~Executor() = default;

void Executor::upload(const std::string& name, const Image& image) {
    const Graph& g = plan_.graph;
    const ResourceId r = g.find_resource(name);
    if (r == kNoResource || !g.resource(r).imported || g.resource(r).kind != ResourceKind::Image)
        fail_runtime("upload: '" + name + "' is not an imported image of the graph");
    auto it = impl_->staging_in.find(r);
    if (it == impl_->staging_in.end()) return; // culled: nothing reads it
    const Extent e = plan_.resources[r].extent;
    if (image.width != e.width || image.height != e.height)
        fail_runtime("upload: '" + name + "' is " + std::to_string(e.width) + "x" +
                     std::to_string(e.height) + " but the image is " + std::to_string(image.width) +
                     "x" + std::to_string(image.height));
    const Format f = g.resource(r).image.format;
    const uint32_t channels = format_channels(f);
    const size_t n = image.pixel_count();
    auto value = [&](size_t px, uint32_t c) -> float {
        if (c < image.channels) return image.data[px * image.channels + c];
        return c == 3 ? 1.0f : 0.0f; // missing alpha is opaque
    };
    auto* dst = static_cast<uint8_t*>(it->second.mem.mapped);
    for (size_t px = 0; px < n; ++px)
        for (uint32_t c = 0; c < channels; ++c) {
            const float v = value(px, c);
            switch (f) {
            case Format::RGBA32F:
            case Format::R32F:
            case Format::D32F:
                std::memcpy(dst + (px * channels + c) * 4, &v, 4);
                break;
            case Format::RGBA16F:
            case Format::R16F:
            case Format::RG16F: {
                const uint16_t h = float_to_half(v);
                std::memcpy(dst + (px * channels + c) * 2, &h, 2);
                break;
            }
            case Format::RGBA8:
                dst[px * 4 + c] = uint8_t(std::lround(std::min(1.0f, std::max(0.0f, v)) * 255.0f));
                break;
            }
        }
}

void Executor::upload_buffer(const std::string& name, const void* data, size_t bytes) {
    const ResourceId r = plan_.graph.find_resource(name);
    if (r == kNoResource || !plan_.graph.resource(r).imported ||
        plan_.graph.resource(r).kind != ResourceKind::Buffer)
        fail_runtime("upload: '" + name + "' is not an imported buffer of the graph");
    auto it = impl_->staging_in.find(r);
    if (it == impl_->staging_in.end()) return;
    if (bytes > it->second.bytes) fail_runtime("upload: too many bytes for '" + name + "'");
    std::memcpy(it->second.mem.mapped, data, bytes);
}

void Executor::run() {
    Impl& m = *impl_;
    const Graph& g = plan_.graph;
    auto to_vk = [&](const Barrier& b, std::vector<VkImageMemoryBarrier2>& images,
                     std::vector<VkBufferMemoryBarrier2>& buffers) {
        const uint32_t phys = plan_.resources[b.resource].physical;
        if (g.resource(b.resource).kind == ResourceKind::Image) {
            VkImageMemoryBarrier2 ib{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
            ib.srcStageMask = b.src_stage;
            ib.srcAccessMask = b.src_access;
            ib.dstStageMask = b.dst_stage;
            ib.dstAccessMask = b.dst_access;
            ib.oldLayout = b.old_layout;
            ib.newLayout = b.new_layout;
            ib.srcQueueFamilyIndex = ib.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            ib.image = m.images[phys].image;
            ib.subresourceRange = {aspect_of(g.resource(b.resource).image.format), b.base_mip,
                                   b.mip_count, 0, 1};
            images.push_back(ib);
        } else {
            VkBufferMemoryBarrier2 bb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
            bb.srcStageMask = b.src_stage;
            bb.srcAccessMask = b.src_access;
            bb.dstStageMask = b.dst_stage;
            bb.dstAccessMask = b.dst_access;
            bb.srcQueueFamilyIndex = bb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            bb.buffer = m.buffers[phys].buffer;
            bb.size = VK_WHOLE_SIZE;
            buffers.push_back(bb);
        }
    };
    auto emit = [&](VkCommandBuffer cmd, const std::vector<VkImageMemoryBarrier2>& images,
                    const std::vector<VkBufferMemoryBarrier2>& buffers,
                    const VkMemoryBarrier2* global = nullptr) {
        if (images.empty() && buffers.empty() && !global) return;
        VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dep.imageMemoryBarrierCount = uint32_t(images.size());
        dep.pImageMemoryBarriers = images.data();
        dep.bufferMemoryBarrierCount = uint32_t(buffers.size());
        dep.pBufferMemoryBarriers = buffers.data();
        dep.memoryBarrierCount = global ? 1 : 0;
        dep.pMemoryBarriers = global;
        vkCmdPipelineBarrier2(cmd, &dep);
    };

    ctx_.submit_and_wait([&](VkCommandBuffer cmd) {
        if (m.timestamps) vkCmdResetQueryPool(cmd, m.queries, 0, uint32_t(plan_.steps.size() * 2));
        // Uploads: the plan starts imported resources in import_access().
        std::vector<VkImageMemoryBarrier2> ib;
        std::vector<VkBufferMemoryBarrier2> bb;
        // A history resource is uploaded (zeros) before the first frame only; after that it
        // holds the previous frame's state, left by the copy at the end of that frame in the
        // same state an upload leaves (import_access).
        auto uploaded = [&](ResourceId r) { return !g.resource(r).history || m.frames == 0; };
        for (auto& [r, staging] : m.staging_in) {
            if (g.resource(r).kind != ResourceKind::Image || !uploaded(r)) continue;
            Barrier b;
            b.resource = r;
            b.mip_count = g.resource(r).image.mips;
            b.src_stage = VK_PIPELINE_STAGE_2_NONE;
            b.dst_stage = import_access().stage;
            b.dst_access = import_access().access;
            b.new_layout = import_access().layout;
            to_vk(b, ib, bb);
        }
        emit(cmd, ib, bb);
        for (auto& [r, staging] : m.staging_in) {
            if (!uploaded(r)) continue;
            const uint32_t phys = plan_.resources[r].physical;
            if (g.resource(r).kind == ResourceKind::Image) {
                VkBufferImageCopy copy{};
                copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
                copy.imageExtent = {plan_.resources[r].extent.width,
                                    plan_.resources[r].extent.height, 1};
                vkCmdCopyBufferToImage(cmd, staging.buffer, m.images[phys].image,
                                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
            } else {
                VkBufferCopy copy{0, 0, staging.bytes};
                vkCmdCopyBuffer(cmd, staging.buffer, m.buffers[phys].buffer, 1, &copy);
            }
        }
        // The graph: exactly the plan's barriers.
        for (size_t i = 0; i < plan_.steps.size(); ++i) {
            const Step& step = plan_.steps[i];
            const ComputePass& pass = g.passes()[step.pass];
            const Impl::StepObjects& so = m.steps[i];
            ctx_.begin_label(cmd, pass.name);
            if (m.timestamps)
                vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, m.queries,
                                     uint32_t(2 * i));
            ib.clear();
            bb.clear();
            for (const Barrier& b : step.barriers)
                to_vk(b, ib, bb);
            emit(cmd, ib, bb);
            const bool raster = pass.kind == PassKind::Raster;
            const VkPipelineBindPoint point =
                raster ? VK_PIPELINE_BIND_POINT_GRAPHICS : VK_PIPELINE_BIND_POINT_COMPUTE;
            vkCmdBindPipeline(cmd, point, so.pipeline);
            if (so.set) vkCmdBindDescriptorSets(cmd, point, so.layout, 0, 1, &so.set, 0, nullptr);
            if (!pass.push_constants.empty())
                vkCmdPushConstants(cmd, so.layout, so.stages, 0,
                                   uint32_t(pass.push_constants.size()),
                                   pass.push_constants.data());
            if (raster)
                record_draw(cmd, so, pass.raster.index_count);
            else
                vkCmdDispatch(cmd, so.groups[0], so.groups[1], so.groups[2]);
            if (m.timestamps)
                vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_BOTTOM_OF_PIPE_BIT, m.queries,
                                     uint32_t(2 * i + 1));
            ctx_.end_label(cmd);
        }
        ib.clear();
        bb.clear();
        for (const Barrier& b : plan_.final_barriers)
            to_vk(b, ib, bb);
        emit(cmd, ib, bb);
        // History: next -> prev. The final barriers left both in export_access (transfer
        // source); prev becomes a transfer destination after every command of the frame (a
        // buffer read by a shader needs no final barrier, so its reads are ordered here), and
        // after the copy it is as an upload leaves it.
        ib.clear();
        bb.clear();
        for (auto [prev, next] : g.histories()) {
            Barrier b;
            b.resource = prev;
            b.src_stage = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
            b.dst_stage = import_access().stage;
            b.dst_access = import_access().access;
            b.old_layout = export_access().layout;
            b.new_layout = import_access().layout;
            to_vk(b, ib, bb);
        }
        emit(cmd, ib, bb);
        for (auto [prev, next] : g.histories()) {
            const uint32_t from = plan_.resources[next].physical,
                           to = plan_.resources[prev].physical;
            if (g.resource(prev).kind == ResourceKind::Image) {
                VkImageCopy copy{};
                copy.srcSubresource = copy.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
                copy.extent = {plan_.resources[prev].extent.width,
                               plan_.resources[prev].extent.height, 1};
                vkCmdCopyImage(cmd, m.images[from].image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                               m.images[to].image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
            } else {
                VkBufferCopy copy{0, 0, g.resource(prev).buffer_bytes};
                vkCmdCopyBuffer(cmd, m.buffers[from].buffer, m.buffers[to].buffer, 1, &copy);
            }
        }
        // Readbacks: the plan leaves exported resources in export_access().
        for (auto& [r, staging] : m.staging_out) {
            const uint32_t phys = plan_.resources[r].physical;
            if (g.resource(r).kind == ResourceKind::Image) {
                VkBufferImageCopy copy{};
                copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
                copy.imageExtent = {plan_.resources[r].extent.width,
                                    plan_.resources[r].extent.height, 1};
                vkCmdCopyImageToBuffer(cmd, m.images[phys].image,
                                       VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.buffer, 1,
                                       &copy);
            } else {
                VkBufferCopy copy{0, 0, staging.bytes};
                vkCmdCopyBuffer(cmd, m.buffers[phys].buffer, staging.buffer, 1, &copy);
            }
        }
        VkMemoryBarrier2 host{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
        host.srcStageMask = VK_PIPELINE_STAGE_2_TRANSFER_BIT;
        host.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        host.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
        host.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
        ib.clear();
        bb.clear();
        emit(cmd, ib, bb, &host);
    });

    ++m.frames;
    timings_.clear();
    frame_ms_ = 0;
    if (m.timestamps) {
        std::vector<uint64_t> ticks(plan_.steps.size() * 2);
        check(vkGetQueryPoolResults(m.device, m.queries, 0, uint32_t(ticks.size()),
                                    ticks.size() * sizeof(uint64_t), ticks.data(), sizeof(uint64_t),
                                    VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
              "vkGetQueryPoolResults");
        const double period = ctx_.properties().limits.timestampPeriod;
        for (size_t i = 0; i < plan_.steps.size(); ++i)
            timings_.push_back({g.passes()[plan_.steps[i].pass].name,
                                double(ticks[2 * i + 1] - ticks[2 * i]) * period * 1e-6});
        frame_ms_ = double(ticks.back() - ticks.front()) * period * 1e-6;
    }
}

Image Executor::download(const std::string& name) const {
    const Graph& g = plan_.graph;
    const ResourceId r = g.find_resource(name);
    if (r == kNoResource || !impl_->staging_out.count(r) ||
        g.resource(r).kind != ResourceKind::Image)
        fail_runtime("download: '" + name + "' is not an exported image of the graph");
    const Format f = g.resource(r).image.format;
    const Extent e = plan_.resources[r].extent;
    const uint32_t channels = format_channels(f);
    Image out(e.width, e.height, channels);
    const auto* src = static_cast<const uint8_t*>(impl_->staging_out.at(r).mem.mapped);
    for (size_t i = 0; i < out.data.size(); ++i) {
        switch (f) {
        case Format::RGBA32F:
        case Format::R32F:
        case Format::D32F:
            std::memcpy(&out.data[i], src + i * 4, 4);
            break;
        case Format::RGBA16F:
        case Format::R16F:
        case Format::RG16F: {
            uint16_t h;
            std::memcpy(&h, src + i * 2, 2);
            out.data[i] = half_to_float(h);
            break;
        }
        case Format::RGBA8:
            out.data[i] = src[i] / 255.0f;
            break;
        }
    }
    return out;
}

std::vector<uint8_t> Executor::download_buffer(const std::string& name) const {
    const ResourceId r = plan_.graph.find_resource(name);
    if (r == kNoResource || !impl_->staging_out.count(r) ||
        plan_.graph.resource(r).kind != ResourceKind::Buffer)
        fail_runtime("download: '" + name + "' is not an exported buffer of the graph");
    const auto& s = impl_->staging_out.at(r);
    const auto* p = static_cast<const uint8_t*>(s.mem.mapped);
    return std::vector<uint8_t>(p, p + s.bytes);
}

} // namespace ag::graph
