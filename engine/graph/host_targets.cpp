#include "engine/graph/host_targets.h"

#include "engine/base/error.h"

namespace ag::graph {

namespace {

enum class Route { Direct, Copy, SwizzleCopy };

struct HostFormat {
    VkFormat vk;
    const char* name;
    Route route;
    Format format; // the graph format the last pass writes
};

constexpr HostFormat kHostFormats[] = {
    {VK_FORMAT_R8G8B8A8_UNORM, "VK_FORMAT_R8G8B8A8_UNORM", Route::Direct, Format::RGBA8},
    {VK_FORMAT_R8G8B8A8_SRGB, "VK_FORMAT_R8G8B8A8_SRGB", Route::Copy, Format::RGBA8},
    {VK_FORMAT_B8G8R8A8_UNORM, "VK_FORMAT_B8G8R8A8_UNORM", Route::SwizzleCopy, Format::RGBA8},
    {VK_FORMAT_B8G8R8A8_SRGB, "VK_FORMAT_B8G8R8A8_SRGB", Route::SwizzleCopy, Format::RGBA8},
    {VK_FORMAT_R16G16B16A16_SFLOAT, "VK_FORMAT_R16G16B16A16_SFLOAT", Route::Direct,
     Format::RGBA16F},
    {VK_FORMAT_R32G32B32A32_SFLOAT, "VK_FORMAT_R32G32B32A32_SFLOAT", Route::Direct,
     Format::RGBA32F},
    // HDR10 swapchains: a storage format (shaderStorageImageExtendedFormats), written as is.
    {VK_FORMAT_A2B10G10R10_UNORM_PACK32, "VK_FORMAT_A2B10G10R10_UNORM_PACK32", Route::Direct,
     Format::RGB10A2},
};

constexpr std::pair<VkFormat, const char*> kOtherNames[] = {
    {VK_FORMAT_R32_SFLOAT, "VK_FORMAT_R32_SFLOAT"},
    {VK_FORMAT_R16_SFLOAT, "VK_FORMAT_R16_SFLOAT"},
    {VK_FORMAT_R16G16_SFLOAT, "VK_FORMAT_R16G16_SFLOAT"},
    {VK_FORMAT_D32_SFLOAT, "VK_FORMAT_D32_SFLOAT"},
};

const HostFormat* host_format(VkFormat f) {
    for (const HostFormat& h : kHostFormats)
        if (h.vk == f) return &h;
    return nullptr;
}

bool differs(const Graph& g, const HostBoundary& h) {
    return h.format != VK_FORMAT_UNDEFINED && h.resource < g.resources().size() &&
           h.format != vk_format(g.resource(h.resource).image.format);
}

std::string supported_list() {
    std::string s;
    for (const HostFormat& h : kHostFormats)
        s += std::string(s.empty() ? "" : ", ") + h.name;
    return s;
}

// Retyping or replacing an output changes what other passes would read: refuse that.
void require_no_readers(const Graph& g, ResourceId r, const std::string& what) {
    for (const Pass& p : g.passes())
        for (const Use& u : p.uses)
            if (u.resource == r && u.usage != Usage::StorageWrite &&
                u.usage != Usage::ColorAttachment)
                fail_config(what + ": pass '" + p.name + "' also uses it (" + usage_name(u.usage) +
                            "); only an image no pass reads can take the " +
                            "host's format. Bind it as " +
                            vk_format_name(vk_format(g.resource(r).image.format)));
}

ResourceId add_swizzle(Graph& g, ResourceId src) {
    const std::string name = g.resource(src).name;
    const ResourceId out = g.create_image(name + "@bgra", {Format::RGBA8, SizeSpec::like(src), 1});
    g.add_pass({.name = "host_swizzle." + name,
                .uses = {{kPointwiseIn, src, Usage::StorageRead},
                         {kPointwiseOut, out, Usage::StorageWrite}},
                .work = ComputeWork{.shader = "host_swizzle.comp",
                                    // the body's parameter block is never empty
                                    .push_constants = push_bytes(0.0f),
                                    .dispatch = {.cover = out},
                                    .pointwise = "host_swizzle"}});
    return out;
}

ResourceId add_copy(Graph& g, ResourceId src, const std::string& output) {
    const ResourceId dst =
        g.create_image(output + "@host", {Format::RGBA8, SizeSpec::like(src), 1});
    g.add_pass({.name = "host_copy." + output,
                .uses = {{src, Usage::CopySource}, {dst, Usage::CopyDest}},
                .work = CopyWork{}});
    return dst;
}

} // namespace

std::string vk_format_name(VkFormat f) {
    if (const HostFormat* h = host_format(f)) return h->name;
    for (auto& [vk, name] : kOtherNames)
        if (vk == f) return name;
    return "VkFormat " + std::to_string(int(f));
}

std::vector<VkFormat> host_output_formats() {
    std::vector<VkFormat> out;
    for (const HostFormat& h : kHostFormats)
        out.push_back(h.vk);
    return out;
}

VkImageUsageFlags host_usage(const Plan& plan, const HostBoundary& h) {
    if (h.resource >= plan.resources.size() || !plan.resources[h.resource].used) return 0;
    const uint32_t phys = plan.resources[h.resource].physical;
    VkImageUsageFlags usage = 0;
    for (const Step& s : plan.steps)
        for (const Use& u : plan.graph.passes()[s.pass].uses) {
            if (u.resource >= plan.resources.size() || !plan.resources[u.resource].used ||
                plan.resources[u.resource].physical != phys)
                continue;
            switch (u.usage) {
            case Usage::Sampled:
                usage |= VK_IMAGE_USAGE_SAMPLED_BIT;
                break;
            case Usage::StorageRead:
            case Usage::StorageWrite:
            case Usage::ReadWrite:
                usage |= VK_IMAGE_USAGE_STORAGE_BIT;
                break;
            case Usage::CopySource:
                usage |= VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
                break;
            case Usage::CopyDest:
                usage |= VK_IMAGE_USAGE_TRANSFER_DST_BIT;
                break;
            default:
                break; // attachments and buffers: refused for host images elsewhere
            }
        }
    return usage;
}

std::string image_usage_names(VkImageUsageFlags usage) {
    constexpr std::pair<VkImageUsageFlagBits, const char*> kNames[] = {
        {VK_IMAGE_USAGE_TRANSFER_SRC_BIT, "TRANSFER_SRC"},
        {VK_IMAGE_USAGE_TRANSFER_DST_BIT, "TRANSFER_DST"},
        {VK_IMAGE_USAGE_SAMPLED_BIT, "SAMPLED"},
        {VK_IMAGE_USAGE_STORAGE_BIT, "STORAGE"},
        {VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, "COLOR_ATTACHMENT"},
        {VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, "DEPTH_STENCIL_ATTACHMENT"},
    };
    std::string s;
    VkImageUsageFlags rest = usage;
    for (auto [bit, name] : kNames)
        if (usage & bit) {
            s += (s.empty() ? "" : "|") + std::string(name);
            rest &= ~VkImageUsageFlags(bit);
        }
    if (rest) s += (s.empty() ? "" : "|") + ("other bits " + std::to_string(rest));
    return s.empty() ? "none" : s;
}

bool host_targets_differ(const Graph& g, const std::vector<HostBoundary>& host) {
    for (const HostBoundary& h : host)
        if (differs(g, h)) return true;
    return false;
}

void retarget_host_outputs(Graph& g, std::vector<HostBoundary>& host) {
    for (HostBoundary& h : host) {
        if (!differs(g, h)) continue;
        const Resource res = g.resource(h.resource); // a copy: g grows below
        const std::string what = "host image '" + res.name + "' in " + vk_format_name(h.format);
        if (res.kind != ResourceKind::Image || !res.exported || res.imported || res.history)
            fail_config(what + ": an input is read in its graph format; bind it as " +
                        vk_format_name(vk_format(res.image.format)));
        const HostFormat* f = host_format(h.format);
        if (!f)
            fail_config(what + ": afterglow cannot write that format; use one of " +
                        supported_list());
        if (f->route == Route::SwizzleCopy) {
            g.unmark_output(h.resource);
            h.resource = add_copy(g, add_swizzle(g, h.resource), res.name);
        } else {
            require_no_readers(g, h.resource, what);
            g.set_image_format(h.resource, f->format);
            if (f->route == Route::Copy) {
                g.unmark_output(h.resource);
                h.resource = add_copy(g, h.resource, res.name);
            }
        }
        g.mark_output(h.resource);
    }
}

} // namespace ag::graph
