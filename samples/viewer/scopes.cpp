#include "samples/viewer/scopes.h"

#include "engine/vk/check.h"
#include "engine/vk/shader_compiler.h"
#include "samples/viewer/image_barrier.h"

#include <cstring>

namespace viewer {

Scopes::Scopes(Presenter& presenter) : presenter_(presenter) {
    const VkDevice dev = presenter.device();
    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = si.minFilter = VK_FILTER_NEAREST; // texelFetch only
    VK_CHECK(vkCreateSampler(dev, &si, nullptr, &sampler_));
    VkDescriptorSetLayoutBinding b[2] = {};
    b[0].binding = 0;
    b[0].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    b[1].binding = 1;
    b[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    for (VkDescriptorSetLayoutBinding& x : b) {
        x.descriptorCount = 1;
        x.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = 2;
    li.pBindings = b;
    VK_CHECK(vkCreateDescriptorSetLayout(dev, &li, nullptr, &set_layout_));
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &set_layout_;
    VK_CHECK(vkCreatePipelineLayout(dev, &pl, nullptr, &layout_));
    VkDescriptorPoolSize sizes[] = {
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, Presenter::kFramesInFlight},
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, Presenter::kFramesInFlight}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = Presenter::kFramesInFlight;
    pi.poolSizeCount = 2;
    pi.pPoolSizes = sizes;
    VK_CHECK(vkCreateDescriptorPool(dev, &pi, nullptr, &pool_));
    for (Slot& s : slots_) {
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = pool_;
        ai.descriptorSetCount = 1;
        ai.pSetLayouts = &set_layout_;
        VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &s.set));
        presenter.ensure_buffer(
            s.buffer, s.memory, s.map, s.size, ScopeCounts::kTotal * sizeof(uint32_t),
            VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    }
    // The built-in shaders (or AFTERGLOW_SHADER_DIR's), as the graph's own.
    ag::vk::ShaderCompiler shaders;
    const char* files[3] = {"viewer_histogram.comp", "viewer_waveform.comp",
                            "viewer_vectorscope.comp"};
    for (int i = 0; i < 3; ++i) {
        const std::vector<uint32_t> spirv = shaders.compile(files[i], {});
        VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
        mi.codeSize = spirv.size() * sizeof(uint32_t);
        mi.pCode = spirv.data();
        VkShaderModule module;
        VK_CHECK(vkCreateShaderModule(dev, &mi, nullptr, &module));
        VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
        ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
        ci.stage.module = module;
        ci.stage.pName = "main";
        ci.layout = layout_;
        const VkResult r =
            vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &pipelines_[i]);
        vkDestroyShaderModule(dev, module, nullptr);
        VK_CHECK(r);
    }
}

Scopes::~Scopes() {
    const VkDevice dev = presenter_.device();
    presenter_.wait_idle();
    for (VkPipeline p : pipelines_)
        if (p) vkDestroyPipeline(dev, p, nullptr);
    for (Slot& s : slots_) {
        if (s.buffer) vkDestroyBuffer(dev, s.buffer, nullptr);
        if (s.memory) vkFreeMemory(dev, s.memory, nullptr);
    }
    vkDestroyDescriptorPool(dev, pool_, nullptr);
    vkDestroyPipelineLayout(dev, layout_, nullptr);
    vkDestroyDescriptorSetLayout(dev, set_layout_, nullptr);
    vkDestroySampler(dev, sampler_, nullptr);
}

void Scopes::record(VkCommandBuffer cmd, uint32_t slot, VkImage image, VkImageView view, uint32_t w,
                    uint32_t h, uint32_t which) {
    Slot& s = slots_[slot];
    if (!which || !w || !h) return;
    // The slot's last frame has finished (its fence): its set may be rewritten.
    VkDescriptorImageInfo ii{sampler_, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorBufferInfo bi{s.buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet wr[2] = {{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET},
                                  {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}};
    for (uint32_t i = 0; i < 2; ++i) {
        wr[i].dstSet = s.set;
        wr[i].dstBinding = i;
        wr[i].descriptorCount = 1;
    }
    wr[0].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    wr[0].pImageInfo = &ii;
    wr[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    wr[1].pBufferInfo = &bi;
    vkUpdateDescriptorSets(presenter_.device(), 2, wr, 0, nullptr);

    vkCmdFillBuffer(cmd, s.buffer, 0, VK_WHOLE_SIZE, 0);
    // Validation layers 1.3.239 count vkCmdFillBuffer as a copy: all transfer stages.
    memory_barrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                   VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    // After the graph's transfer-stage hand-over (and the probe's copies): sampled reads.
    image_barrier(cmd, image, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_NONE,
                  VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                  VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &s.set, 0, nullptr);
    bool first = true;
    for (uint32_t i = 0; i < 3; ++i) {
        if (!(which & (1u << i))) continue;
        // One buffer for all three: each dispatch's atomics after the last one's.
        if (!first)
            memory_barrier(
                cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
        first = false;
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_[i]);
        vkCmdDispatch(cmd, (w + 15) / 16, (h + 15) / 16, 1);
    }
    memory_barrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                   VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                   VK_ACCESS_2_HOST_READ_BIT);
    image_barrier(cmd, image, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_NONE,
                  VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                  VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    s.which = which;
    s.width = w;
    s.height = h;
}

void Scopes::collect(uint32_t slot) {
    Slot& s = slots_[slot];
    if (!s.which) return;
    latest_.counts.resize(ScopeCounts::kTotal);
    std::memcpy(latest_.counts.data(), s.map, ScopeCounts::kTotal * sizeof(uint32_t));
    latest_.which = s.which;
    latest_.width = s.width;
    latest_.height = s.height;
    s.which = 0;
}

} // namespace viewer
