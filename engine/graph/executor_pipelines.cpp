// Pipelines and descriptors: one set layout, pipeline layout, pipeline and descriptor set per
// step, the descriptor writes that point each set at the step's physical resources, and the
// attachments (raster) or workgroup counts (compute) of each step.
#include "engine/graph/executor_impl.h"
#include "engine/graph/spirv_interface.h"
#include "engine/vk/check.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <exception>
#include <functional>
#include <map>
#include <system_error>
#include <thread>

namespace ag::graph {

using vk::check;

namespace detail {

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

} // namespace detail

namespace {

using detail::descriptor_type;

VkShaderModule make_module(vk::Context& ctx, const std::vector<uint32_t>& spirv,
                           const std::string& name) {
    VkShaderModuleCreateInfo sm{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    sm.codeSize = spirv.size() * 4;
    sm.pCode = spirv.data();
    VkShaderModule module;
    check(vkCreateShaderModule(ctx.device(), &sm, ctx.allocator(), &module),
          "vkCreateShaderModule");
    ctx.set_name(uint64_t(module), VK_OBJECT_TYPE_SHADER_MODULE, name);
    return module;
}

double now_ms() {
    using namespace std::chrono;
    return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

// Adds the time `f` takes to `total` (one thread's share of SetupTimes).
template <class F> auto timed(double& total, F&& f) {
    const double t0 = now_ms();
    auto r = f();
    total += now_ms() - t0;
    return r;
}

// VK_SUCCESS or the driver's refusal (the caller may retry with freshly compiled SPIR-V).
VkResult make_compute_pipeline(vk::Context& ctx, const std::vector<uint32_t>& spirv,
                               VkPipelineLayout layout, SetupTimes& t, VkPipeline& pipeline,
                               const std::string& name) {
    VkShaderModule module = make_module(ctx, spirv, name);
    VkComputePipelineCreateInfo cp{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    cp.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    cp.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cp.stage.module = module;
    cp.stage.pName = "main";
    cp.layout = layout;
    const VkResult r = timed(t.create_ms, [&] {
        return vkCreateComputePipelines(ctx.device(), ctx.pipeline_cache(), 1, &cp, ctx.allocator(),
                                        &pipeline);
    });
    vkDestroyShaderModule(ctx.device(), module, ctx.allocator());
    return r;
}

// Dynamic rendering, the fixed vertex layout of RasterDraw, viewport and scissor dynamic.
VkPipeline make_raster_pipeline(vk::Context& ctx, const Graph& g, const Pass& pass,
                                const std::vector<uint32_t>& vert_spirv,
                                const std::vector<uint32_t>& frag_spirv, VkPipelineLayout layout,
                                SetupTimes& t) {
    VkShaderModule vert = make_module(ctx, vert_spirv, pass.name + " vertex"),
                   frag = make_module(ctx, frag_spirv, pass.name + " fragment");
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
    rs.cullMode = pass.raster()->cull_back_faces ? VK_CULL_MODE_BACK_BIT : VK_CULL_MODE_NONE;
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
    const VkResult r = timed(t.create_ms, [&] {
        return vkCreateGraphicsPipelines(ctx.device(), ctx.pipeline_cache(), 1, &info,
                                         ctx.allocator(), &pipeline);
    });
    vkDestroyShaderModule(ctx.device(), vert, ctx.allocator());
    vkDestroyShaderModule(ctx.device(), frag, ctx.allocator());
    check(r, "vkCreateGraphicsPipelines");
    return pipeline;
}

VkShaderStageFlags stages_of(const Pass& pass) {
    return pass.kind() == PassKind::Raster
               ? VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT
               : VK_SHADER_STAGE_COMPUTE_BIT;
}

} // namespace

// Sized for every step.
void Executor::Impl::create_descriptor_pool(const Plan& plan) {
    const Graph& g = plan.graph;
    std::map<VkDescriptorType, uint32_t> counts;
    for (const Step& s : plan.steps)
        for (const Use& u : g.passes()[s.pass].uses)
            if (usage_is_descriptor(u.usage)) counts[descriptor_type(u.usage)] += slots;
    std::vector<VkDescriptorPoolSize> sizes;
    for (auto& [t, n] : counts)
        sizes.push_back({t, n});
    VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool_info.maxSets = uint32_t(std::max<size_t>(1, plan.steps.size() * slots));
    pool_info.poolSizeCount = uint32_t(sizes.size());
    pool_info.pPoolSizes = sizes.data();
    if (!sizes.empty()) {
        check(vkCreateDescriptorPool(device, &pool_info, allocator, &pool),
              "vkCreateDescriptorPool");
        namer->set_name(uint64_t(pool), VK_OBJECT_TYPE_DESCRIPTOR_POOL, "afterglow descriptors");
    }
}

namespace {

// Threads for the pipeline phase (vkCreate*Pipelines is thread-safe for distinct objects).
// By default one per core (at most 4), except on a CPU device: on lavapipe (Mesa 22.3) two
// threads were slower than one (default graph, 22 pipelines: 105-114 ms on one thread,
// 150-195 ms on two, the summed create time tripling), so its creation serialises inside.
unsigned pipeline_threads(const vk::Context& ctx, size_t steps, unsigned asked) {
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const bool cpu = ctx.properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    const unsigned fallback = cpu ? 1u : std::min(hw, 4u);
    return unsigned(std::clamp<size_t>(steps, 1, asked ? asked : fallback));
}

// What makes a compute step's layouts and pipeline: its shader text, defines, descriptor
// bindings (with the images' formats) and push-constant size. Steps of one key share them:
// a long chain fused into many kernels of one text, or thousands of one node type
// unfused, would otherwise create (and on lavapipe, compile) one pipeline each.
std::string pipeline_key(const Graph& g, const Pass& pass) {
    const ComputeWork& c = *pass.compute();
    std::string k = c.shader + '\n' + c.source + '\n' + std::to_string(c.push_constants.size());
    for (const std::string& d : c.defines)
        k += '\n' + d;
    for (uint32_t b = 0; b < pass.uses.size(); ++b) {
        const Use& u = pass.uses[b];
        if (!usage_is_descriptor(u.usage)) continue;
        k += '\n' + std::to_string(b) + ' ' + u.binding + ' ' + usage_name(u.usage);
        if (usage_is_image(u.usage))
            k += std::string(" ") + glsl_format(g.resource(u.resource).image.format);
    }
    return k;
}

} // namespace

// Steps are handed out one at a time, so a slow compile does not hold up a thread's share;
// each step writes only its own StepObjects. The first failure in step order is rethrown,
// so a broken graph reports what the serial loop did.
void Executor::Impl::create_step_pipelines(vk::Context& ctx, vk::ShaderCompiler& shaders,
                                           const Plan& plan, unsigned asked) {
    const size_t n = plan.steps.size();
    steps.resize(n);
    // Each distinct compute shape is created once, by its first step.
    std::vector<size_t> owner(n);
    std::map<std::string, size_t> first_of;
    for (size_t i = 0; i < n; ++i) {
        const Pass& pass = plan.graph.passes()[plan.steps[i].pass];
        owner[i] = pass.kind() == PassKind::Compute
                       ? first_of.emplace(pipeline_key(plan.graph, pass), i).first->second
                       : i;
    }
    std::vector<std::exception_ptr> errors(n);
    const unsigned threads = pipeline_threads(ctx, n, asked);
    std::vector<SetupTimes> times(threads); // each thread's share, summed after the join
    std::atomic<size_t> next{0};
    auto work = [&](unsigned t) {
        for (size_t i; (i = next.fetch_add(1)) < n;) {
            if (owner[i] != i) continue;
            try {
                create_step_pipeline(ctx, shaders, plan, i, times[t]);
            } catch (...) {
                errors[i] = std::current_exception();
            }
        }
    };
    const double t0 = now_ms();
    std::vector<std::thread> workers;
    for (unsigned t = 1; t < threads; ++t) {
        try {
            workers.emplace_back(work, t);
        } catch (const std::system_error&) {
            break; // no thread to be had: the ones running take the rest
        }
    }
    work(0);
    for (std::thread& th : workers)
        th.join();
    setup.pipelines_ms = now_ms() - t0;
    setup.threads = threads;
    for (const SetupTimes& t : times) {
        setup.spirv_ms += t.spirv_ms;
        setup.create_ms += t.create_ms;
    }
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
    for (size_t i = 0; i < n; ++i)
        setup.pipelines += owner[i] == i && steps[i].pipeline != VK_NULL_HANDLE;
    for (size_t i = 0; i < n; ++i)
        if (owner[i] != i) {
            const StepObjects& o = steps[owner[i]];
            StepObjects& so = steps[i];
            so.set_layout = o.set_layout;
            so.layout = o.layout;
            so.pipeline = o.pipeline;
            so.stages = o.stages;
            so.binding_of = o.binding_of; // same key: the same names at the same positions
            so.shares_pipeline = true;
        }
}

namespace {

struct Stage {
    std::string shader;
    std::vector<uint32_t> spirv;
};

// The pass's stages compiled: a fused pass brings its generated GLSL
// (engine/graph/fusion.cpp), a raster pass its two files.
// fresh: compile again even if the disk cache has the file (ShaderCompiler::compile).
std::vector<Stage> compile_stages(vk::ShaderCompiler& shaders, const Pass& pass,
                                  const std::vector<std::string>& defines, SetupTimes& t,
                                  bool fresh = false) {
    return timed(t.spirv_ms, [&] {
        std::vector<Stage> out;
        if (const RasterWork* r = pass.raster()) {
            for (const std::string& file : {r->vertex_shader, r->fragment_shader})
                out.push_back({file, shaders.compile(file, defines, fresh)});
        } else if (const ComputeWork* c = pass.compute()) {
            out.push_back(
                {c->shader, c->source.empty()
                                ? shaders.compile(c->shader, defines, fresh)
                                : shaders.compile_source(c->shader, c->source, defines, fresh)});
        }
        return out;
    });
}

// The uses bound to the stages' variables by name (engine/graph/spirv_interface.h), checked
// before Vulkan sees them: a mismatch is one message naming the pass and binding, not a
// validation error or a wrong image.
std::vector<uint32_t> bind_stages(const Graph& g, const Pass& pass,
                                  const std::vector<Stage>& stages) {
    std::vector<StageInterface> ifaces;
    for (const Stage& st : stages)
        ifaces.push_back({st.shader, vk::reflect_spirv(st.spirv, st.shader)});
    return bind_shader_interface(g, pass, ifaces);
}

} // namespace

void Executor::Impl::create_step_pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders,
                                          const Plan& plan, size_t i, SetupTimes& t) {
    const Graph& g = plan.graph;
    const Pass& pass = g.passes()[plan.steps[i].pass];
    StepObjects& so = steps[i];
    if (pass.kind() == PassKind::Copy) return; // recorded as vkCmdCopyImage: nothing to bind
    const std::vector<Stage> stages = compile_stages(shaders, pass, shader_defines(g, pass), t);
    so.binding_of = bind_stages(g, pass, stages);
    so.stages = stages_of(pass);
    std::vector<VkDescriptorSetLayoutBinding> bindings;
    for (uint32_t u = 0; u < pass.uses.size(); ++u)
        if (usage_is_descriptor(pass.uses[u].usage))
            bindings.push_back(
                {so.binding_of[u], descriptor_type(pass.uses[u].usage), 1, so.stages, nullptr});
    VkDescriptorSetLayoutCreateInfo dsl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    dsl.bindingCount = uint32_t(bindings.size());
    dsl.pBindings = bindings.data();
    check(vkCreateDescriptorSetLayout(device, &dsl, allocator, &so.set_layout),
          "vkCreateDescriptorSetLayout");
    ctx.set_name(uint64_t(so.set_layout), VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, pass.name);
    const std::vector<uint8_t>& push = pass.push_constants();
    VkPushConstantRange range{so.stages, 0, uint32_t(push.size())};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &so.set_layout;
    pl.pushConstantRangeCount = push.empty() ? 0 : 1;
    pl.pPushConstantRanges = &range;
    check(vkCreatePipelineLayout(device, &pl, allocator, &so.layout), "vkCreatePipelineLayout");
    ctx.set_name(uint64_t(so.layout), VK_OBJECT_TYPE_PIPELINE_LAYOUT, pass.name);

    if (pass.kind() == PassKind::Raster)
        so.pipeline =
            make_raster_pipeline(ctx, g, pass, stages[0].spirv, stages[1].spirv, so.layout, t);
    else {
        VkResult r =
            make_compute_pipeline(ctx, stages[0].spirv, so.layout, t, so.pipeline, pass.name);
        // The driver refused the module, which may be a cached file gone bad: compile it
        // again, once.
        if (r != VK_SUCCESS)
            r = make_compute_pipeline(
                ctx, compile_stages(shaders, pass, shader_defines(g, pass), t, true)[0].spirv,
                so.layout, t, so.pipeline, pass.name);
        check(r, "vkCreateComputePipelines");
    }
    ctx.set_name(uint64_t(so.pipeline), VK_OBJECT_TYPE_PIPELINE, pass.name);
}

namespace {

bool host_use(const Executor::Impl& m, const Plan& plan, const Use& u) {
    return m.host_of[plan.resources[u.resource].physical] >= 0;
}

} // namespace

void Executor::Impl::write_step_descriptors(const Plan& plan, size_t i) {
    const Pass& pass = plan.graph.passes()[plan.steps[i].pass];
    StepObjects& so = steps[i];
    bool any = false;
    for (const Use& u : pass.uses)
        any = any || usage_is_descriptor(u.usage);
    if (!any) return;
    so.sets.assign(slots, VK_NULL_HANDLE);
    for (VkDescriptorSet& set : so.sets) {
        VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        alloc.descriptorPool = pool;
        alloc.descriptorSetCount = 1;
        alloc.pSetLayouts = &so.set_layout;
        check(vkAllocateDescriptorSets(device, &alloc, &set), "vkAllocateDescriptorSets");
        namer->set_name(uint64_t(set), VK_OBJECT_TYPE_DESCRIPTOR_SET,
                        pass.name + " slot " + std::to_string(&set - so.sets.data()));
    }
    write_descriptors(
        plan, i, [&](const Use& u) { return !host_use(*this, plan, u); },
        [&](const Use& u) { return view_of(plan, u.resource, u.base_mip, u.mip_count); }, 0, slots);
}

void Executor::Impl::write_host_descriptors(const Plan& plan, uint32_t slot, uint32_t phys,
                                            VkImageView view) {
    for (size_t i = 0; i < steps.size(); ++i)
        write_descriptors(
            plan, i, [&](const Use& u) { return plan.resources[u.resource].physical == phys; },
            [&](const Use&) { return view; }, slot, slot + 1);
}

void Executor::Impl::write_descriptors(const Plan& plan, size_t i,
                                       const std::function<bool(const Use&)>& which,
                                       const std::function<VkImageView(const Use&)>& view,
                                       uint32_t first_slot, uint32_t end_slot) {
    const Graph& g = plan.graph;
    const Pass& pass = g.passes()[plan.steps[i].pass];
    const StepObjects& so = steps[i];
    if (so.sets.empty()) return;
    std::vector<VkDescriptorImageInfo> image_infos(pass.uses.size());
    std::vector<VkDescriptorBufferInfo> buffer_infos(pass.uses.size());
    std::vector<VkWriteDescriptorSet> writes;
    for (uint32_t b = 0; b < pass.uses.size(); ++b) {
        const Use& u = pass.uses[b];
        if (!usage_is_descriptor(u.usage) || !which(u)) continue;
        VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstBinding = so.binding_of[b];
        w.descriptorCount = 1;
        w.descriptorType = descriptor_type(u.usage);
        if (usage_is_image(u.usage)) {
            image_infos[b].imageView = view(u);
            image_infos[b].imageLayout = access_for(u.usage, pass.kind()).layout;
            image_infos[b].sampler = u.filter == Filter::Linear ? linear : nearest;
            w.pImageInfo = &image_infos[b];
        } else {
            buffer_infos[b].buffer = buffers[plan.resources[u.resource].physical].buffer;
            buffer_infos[b].range = g.resource(u.resource).buffer_bytes;
            w.pBufferInfo = &buffer_infos[b];
        }
        for (uint32_t slot = first_slot; slot < end_slot; ++slot) {
            w.dstSet = so.sets[slot];
            writes.push_back(w);
        }
    }
    if (!writes.empty())
        vkUpdateDescriptorSets(device, uint32_t(writes.size()), writes.data(), 0, nullptr);
}

void Executor::Impl::bind_step_targets(const Plan& plan, size_t i) {
    const Pass& pass = plan.graph.passes()[plan.steps[i].pass];
    StepObjects& so = steps[i];
    if (pass.kind() == PassKind::Raster) {
        for (const Use& u : pass.uses) {
            const PlannedResource& pr = plan.resources[u.resource];
            if (u.usage == Usage::ColorAttachment) {
                so.color_views.push_back(view_of(plan, u.resource, 0, 1));
                VkClearColorValue c;
                std::memcpy(c.float32, u.clear, sizeof u.clear);
                so.clears.push_back(c);
                so.extent = {pr.extent.width, pr.extent.height};
            } else if (u.usage == Usage::DepthAttachment) {
                so.depth_view = view_of(plan, u.resource, 0, 1);
                so.extent = {pr.extent.width, pr.extent.height};
            } else if (u.usage == Usage::VertexBuffer) {
                so.vertices = buffers[pr.physical].buffer;
            } else if (u.usage == Usage::IndexBuffer) {
                so.indices = buffers[pr.physical].buffer;
            }
        }
    }
    const Dispatch d = pass.compute() ? pass.compute()->dispatch : Dispatch{};
    if (d.cover != kNoResource) {
        const Extent e = plan.resources[d.cover].extent;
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

} // namespace ag::graph
