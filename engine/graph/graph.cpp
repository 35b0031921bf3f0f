#include "engine/graph/graph.h"

#include "engine/error.h"

namespace ag::graph {

VkFormat vk_format(Format f) {
    switch (f) {
    case Format::RGBA16F:
        return VK_FORMAT_R16G16B16A16_SFLOAT;
    case Format::RGBA32F:
        return VK_FORMAT_R32G32B32A32_SFLOAT;
    case Format::R32F:
        return VK_FORMAT_R32_SFLOAT;
    case Format::R16F:
        return VK_FORMAT_R16_SFLOAT;
    case Format::RG16F:
        return VK_FORMAT_R16G16_SFLOAT;
    case Format::RGBA8:
        return VK_FORMAT_R8G8B8A8_UNORM;
    }
    return VK_FORMAT_UNDEFINED;
}

const char* glsl_format(Format f) {
    switch (f) {
    case Format::RGBA16F:
        return "rgba16f";
    case Format::RGBA32F:
        return "rgba32f";
    case Format::R32F:
        return "r32f";
    case Format::R16F:
        return "r16f";
    case Format::RG16F:
        return "rg16f";
    case Format::RGBA8:
        return "rgba8";
    }
    return "?";
}

const char* format_name(Format f) {
    return glsl_format(f);
}

uint32_t format_channels(Format f) {
    switch (f) {
    case Format::R32F:
    case Format::R16F:
        return 1;
    case Format::RG16F:
        return 2;
    default:
        return 4;
    }
}

uint32_t format_bytes(Format f) {
    switch (f) {
    case Format::RGBA16F:
        return 8;
    case Format::RGBA32F:
        return 16;
    case Format::R32F:
        return 4;
    case Format::R16F:
        return 2;
    case Format::RG16F:
        return 4;
    case Format::RGBA8:
        return 4;
    }
    return 0;
}

const char* usage_name(Usage u) {
    switch (u) {
    case Usage::Sampled:
        return "sampled";
    case Usage::StorageRead:
        return "storage_read";
    case Usage::StorageWrite:
        return "storage_write";
    case Usage::ReadWrite:
        return "read_write";
    case Usage::Uniform:
        return "uniform";
    case Usage::BufferRead:
        return "buffer_read";
    case Usage::BufferWrite:
        return "buffer_write";
    case Usage::BufferReadWrite:
        return "buffer_read_write";
    }
    return "?";
}

bool usage_writes(Usage u) {
    return u == Usage::StorageWrite || u == Usage::ReadWrite || u == Usage::BufferWrite ||
           u == Usage::BufferReadWrite;
}
bool usage_reads(Usage u) {
    return u != Usage::StorageWrite && u != Usage::BufferWrite;
}
bool usage_is_image(Usage u) {
    return u == Usage::Sampled || u == Usage::StorageRead || u == Usage::StorageWrite ||
           u == Usage::ReadWrite;
}

ResourceId Graph::add(Resource r) {
    if (r.name.empty()) fail_config("render graph: a resource needs a name");
    if (find_resource(r.name) != kNoResource)
        fail_config("render graph: two resources are named '" + r.name + "'");
    resources_.push_back(std::move(r));
    return ResourceId(resources_.size() - 1);
}

ResourceId Graph::create_image(const std::string& name, const ImageDesc& desc) {
    Resource r;
    r.name = name;
    r.image = desc;
    return add(r);
}

ResourceId Graph::import_image(const std::string& name, const ImageDesc& desc) {
    if (desc.size.relative_to != kNoResource)
        fail_config("render graph: imported image '" + name + "' needs an absolute size");
    Resource r;
    r.name = name;
    r.image = desc;
    r.imported = true;
    return add(r);
}

ResourceId Graph::create_buffer(const std::string& name, uint64_t bytes) {
    Resource r;
    r.name = name;
    r.kind = ResourceKind::Buffer;
    r.buffer_bytes = bytes;
    return add(r);
}

ResourceId Graph::import_buffer(const std::string& name, uint64_t bytes) {
    Resource r;
    r.name = name;
    r.kind = ResourceKind::Buffer;
    r.buffer_bytes = bytes;
    r.imported = true;
    return add(r);
}

void Graph::mark_output(ResourceId id) {
    resources_.at(id).exported = true;
}

PassId Graph::add_pass(ComputePass pass) {
    for (auto& p : passes_)
        if (p.name == pass.name)
            fail_config("render graph: two passes are named '" + pass.name + "'");
    passes_.push_back(std::move(pass));
    return PassId(passes_.size() - 1);
}

ResourceId Graph::find_resource(const std::string& name) const {
    for (size_t i = 0; i < resources_.size(); ++i)
        if (resources_[i].name == name) return ResourceId(i);
    return kNoResource;
}

} // namespace ag::graph
