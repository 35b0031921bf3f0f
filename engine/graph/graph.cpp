#include "engine/graph/graph.h"

#include "engine/base/error.h"

#include <algorithm>
#include <optional>

namespace ag::graph {

namespace {

struct FormatInfo {
    Format format;
    VkFormat vk;
    const char* glsl; // storage-image layout qualifier
    const char* name;
    uint32_t channels, bytes;
};

constexpr FormatInfo kFormats[] = {
    {Format::RGBA16F, VK_FORMAT_R16G16B16A16_SFLOAT, "rgba16f", "rgba16f", 4, 8},
    {Format::RGBA32F, VK_FORMAT_R32G32B32A32_SFLOAT, "rgba32f", "rgba32f", 4, 16},
    {Format::R32F, VK_FORMAT_R32_SFLOAT, "r32f", "r32f", 1, 4},
    {Format::R16F, VK_FORMAT_R16_SFLOAT, "r16f", "r16f", 1, 2},
    {Format::RG16F, VK_FORMAT_R16G16_SFLOAT, "rg16f", "rg16f", 2, 4},
    {Format::RGBA8, VK_FORMAT_R8G8B8A8_UNORM, "rgba8", "rgba8", 4, 4},
    {Format::D32F, VK_FORMAT_D32_SFLOAT, "r32f", "d32f", 1, 4}, // never a storage image
    {Format::RGB10A2, VK_FORMAT_A2B10G10R10_UNORM_PACK32, "rgb10_a2", "rgb10a2", 4, 4},
};

const FormatInfo& info(Format f) {
    for (const FormatInfo& i : kFormats)
        if (i.format == f) return i;
    return kFormats[0];
}

struct UsageInfo {
    Usage usage;
    const char* name;
    bool reads, writes, image, descriptor;
};

// Attachments are cleared on load: they create a version, they do not read one.
constexpr UsageInfo kUsages[] = {
    {Usage::Sampled, "sampled", true, false, true, true},
    {Usage::StorageRead, "storage_read", true, false, true, true},
    {Usage::StorageWrite, "storage_write", false, true, true, true},
    {Usage::ReadWrite, "read_write", true, true, true, true},
    {Usage::Uniform, "uniform", true, false, false, true},
    {Usage::BufferRead, "buffer_read", true, false, false, true},
    {Usage::BufferWrite, "buffer_write", false, true, false, true},
    {Usage::BufferReadWrite, "buffer_read_write", true, true, false, true},
    {Usage::ColorAttachment, "color_attachment", false, true, true, false},
    {Usage::DepthAttachment, "depth_attachment", false, true, true, false},
    {Usage::VertexBuffer, "vertex_buffer", true, false, false, false},
    {Usage::IndexBuffer, "index_buffer", true, false, false, false},
    {Usage::CopySource, "copy_source", true, false, true, false},
    {Usage::CopyDest, "copy_dest", false, true, true, false},
};

const UsageInfo& info(Usage u) {
    for (const UsageInfo& i : kUsages)
        if (i.usage == u) return i;
    return kUsages[0];
}

} // namespace

VkFormat vk_format(Format f) {
    return info(f).vk;
}
const char* glsl_format(Format f) {
    return info(f).glsl;
}
const char* format_name(Format f) {
    return info(f).name;
}
uint32_t format_channels(Format f) {
    return info(f).channels;
}
uint32_t format_bytes(Format f) {
    return info(f).bytes;
}
bool format_is_depth(Format f) {
    return f == Format::D32F;
}

const char* usage_name(Usage u) {
    return info(u).name;
}
bool usage_writes(Usage u) {
    return info(u).writes;
}
bool usage_reads(Usage u) {
    return info(u).reads;
}
bool usage_write_only(Usage u) {
    return info(u).writes && !info(u).reads;
}
bool usage_is_image(Usage u) {
    return info(u).image;
}
bool usage_is_descriptor(Usage u) {
    return info(u).descriptor;
}

ResourceId Graph::add(Resource r) {
    if (r.name.empty()) fail_config("render graph: a resource needs a name");
    if (!resource_index_.emplace(r.name, ResourceId(resources_.size())).second)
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

void Graph::set_image_format(ResourceId id, Format format) {
    resources_.at(id).image.format = format;
}

void Graph::unmark_output(ResourceId id) {
    resources_.at(id).exported = false;
}

void Graph::add_history(ResourceId prev, ResourceId next) {
    Resource& a = resources_.at(prev);
    Resource& b = resources_.at(next);
    if (!a.imported || b.imported)
        fail_config("render graph: history '" + a.name + "' -> '" + b.name +
                    "': the previous frame's resource must be imported, the next one not");
    if (a.kind != b.kind || (a.kind == ResourceKind::Buffer && a.buffer_bytes != b.buffer_bytes) ||
        (a.kind == ResourceKind::Image &&
         (a.image.format != b.image.format || a.image.mips != 1 || b.image.mips != 1)))
        fail_config("render graph: history '" + a.name + "' -> '" + b.name +
                    "': both must be the same kind, format and size (images: one mip)");
    // Exported: never culled, never aliased, and left in the transfer state the copy wants.
    a.exported = b.exported = true;
    a.history = b.history = true;
    histories_.emplace_back(prev, next);
}

const std::string& Pass::label() const {
    static const std::string copy = "vkCmdCopyImage";
    if (const ComputeWork* c = compute()) return c->shader;
    if (const RasterWork* r = raster()) return r->label;
    return copy;
}

const std::vector<std::string>& Pass::defines() const {
    static const std::vector<std::string> none;
    if (const ComputeWork* c = compute()) return c->defines;
    if (const RasterWork* r = raster()) return r->defines;
    return none;
}

const std::vector<uint8_t>& Pass::push_constants() const {
    static const std::vector<uint8_t> none;
    if (const ComputeWork* c = compute()) return c->push_constants;
    if (const RasterWork* r = raster()) return r->push_constants;
    return none;
}

PassId Graph::add_pass(Pass pass) {
    if (!pass_names_.insert(pass.name).second)
        fail_config("render graph: two passes are named '" + pass.name + "'");
    passes_.push_back(std::move(pass));
    return PassId(passes_.size() - 1);
}

ResourceId Graph::find_resource(const std::string& name) const {
    const auto it = resource_index_.find(name);
    return it == resource_index_.end() ? kNoResource : it->second;
}

Extent scaled(Extent base, uint32_t num, uint32_t den) {
    auto side = [&](uint32_t v) {
        return std::max<uint32_t>(1, uint32_t((uint64_t(v) * num + den - 1) / den));
    };
    return {side(base.width), side(base.height)};
}

uint32_t full_mip_count(Extent e) {
    uint32_t longest = std::max(e.width, e.height), mips = 1;
    while (longest > 1)
        longest >>= 1, ++mips;
    return mips;
}

namespace {

// Follows id's SizeSpec chain to an absolute size, iteratively (a 20,000-pass chain must not
// overflow the stack), reusing and filling `known` (extents already resolved; may be null).
Extent walk_size_chain(const Graph& g, ResourceId id, std::vector<std::optional<Extent>>* known) {
    std::vector<ResourceId> chain;
    Extent e{};
    for (ResourceId r = id;;) {
        if (r >= g.resources().size() || g.resource(r).kind != ResourceKind::Image)
            fail_config("render graph: '" +
                        (chain.empty() ? "#" + std::to_string(r) : g.resource(chain.back()).name) +
                        "' is " +
                        (chain.empty() ? "not an image" : "sized relative to a non-image"));
        if (known && (*known)[r]) {
            e = *(*known)[r];
            break;
        }
        const Resource& res = g.resource(r);
        if (chain.size() > g.resources().size())
            fail_config("render graph: the size of '" + res.name + "' depends on itself");
        chain.push_back(r);
        if (res.image.size.relative_to == kNoResource) {
            e = {res.image.size.width, res.image.size.height};
            if (known) (*known)[r] = e;
            chain.pop_back();
            break;
        }
        r = res.image.size.relative_to;
    }
    for (size_t i = chain.size(); i-- > 0;) {
        const Resource& res = g.resource(chain[i]);
        const SizeSpec& s = res.image.size;
        if (s.num == 0 || s.den == 0)
            fail_config("render graph: '" + res.name + "' has a zero size ratio");
        e = scaled(e, s.num, s.den);
        if (known) (*known)[chain[i]] = e;
    }
    return e;
}

} // namespace

Extent extent_of(const Graph& g, ResourceId id) {
    return walk_size_chain(g, id, nullptr);
}

std::vector<Extent> image_extents(const Graph& g) {
    const size_t n = g.resources().size();
    std::vector<std::optional<Extent>> known(n);
    std::vector<Extent> out(n);
    for (ResourceId r = 0; r < n; ++r)
        if (g.resource(r).kind == ResourceKind::Image) out[r] = walk_size_chain(g, r, &known);
    return out;
}

} // namespace ag::graph
