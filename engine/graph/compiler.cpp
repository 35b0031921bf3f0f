#include "engine/graph/compiler.h"

#include "engine/base/error.h"
#include "engine/graph/fusion.h"
#include "engine/graph/host_targets.h"

#include <algorithm>
#include <functional>
#include <map>
#include <queue>
#include <set>

namespace ag::graph {

Access access_for(Usage u, PassKind kind) {
    // Descriptor reads happen in the compute shader, or in a raster pass's vertex and
    // fragment shaders.
    const VkPipelineStageFlags2 sh =
        kind == PassKind::Compute
            ? VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT
            : VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    constexpr auto none = VK_IMAGE_LAYOUT_UNDEFINED;
    switch (u) {
    case Usage::Sampled:
        return {sh, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                false};
    case Usage::StorageRead:
        return {sh, VK_ACCESS_2_SHADER_STORAGE_READ_BIT, VK_IMAGE_LAYOUT_GENERAL, false};
    case Usage::StorageWrite:
        return {sh, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL, true};
    case Usage::ReadWrite:
        return {sh, VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                VK_IMAGE_LAYOUT_GENERAL, true};
    case Usage::Uniform:
        return {sh, VK_ACCESS_2_UNIFORM_READ_BIT, none, false};
    case Usage::BufferRead:
        return {sh, VK_ACCESS_2_SHADER_STORAGE_READ_BIT, none, false};
    case Usage::BufferWrite:
        return {sh, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, none, true};
    case Usage::BufferReadWrite:
        return {sh, VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                none, true};
    case Usage::ColorAttachment:
        return {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                true};
    case Usage::DepthAttachment:
        return {VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT |
                    VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                    VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, true};
    case Usage::VertexBuffer:
        return {VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT,
                VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT, none, false};
    case Usage::IndexBuffer:
        return {VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT, none, false};
    case Usage::CopySource:
        return {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, false};
    case Usage::CopyDest:
        return {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, true};
    }
    return {};
}

Access import_access() {
    return {VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
            VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, true};
}

Access export_access() {
    return {VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
            VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, false};
}

namespace {

constexpr VkAccessFlags2 kWriteBits =
    VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT |
    VK_ACCESS_2_SHADER_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
    VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
constexpr uint32_t kMaxImageSide = 16384;

struct Sub {
    ResourceId resource;
    uint32_t mip;
    bool operator<(const Sub& o) const {
        return resource != o.resource ? resource < o.resource : mip < o.mip;
    }
};

std::string sub_name(const Graph& g, Sub s) {
    const Resource& r = g.resource(s.resource);
    if (r.kind == ResourceKind::Buffer || r.image.mips == 1) return "'" + r.name + "'";
    return "'" + r.name + "' mip " + std::to_string(s.mip);
}

// A copy pass (the host phase's): one whole single-mip image into another of its size class.
void validate_copy(const Graph& g, const Pass& p, const std::string& where) {
    const size_t n = g.resources().size();
    if (p.uses.size() != 2 || p.uses[0].usage != Usage::CopySource ||
        p.uses[1].usage != Usage::CopyDest || p.uses[0].resource >= n || p.uses[1].resource >= n)
        fail_config(where + " is a copy pass: it needs one copy_source and then one copy_dest");
    const Resource& src = g.resource(p.uses[0].resource);
    const Resource& dst = g.resource(p.uses[1].resource);
    for (const Resource* r : {&src, &dst})
        if (r->kind != ResourceKind::Image || r->image.mips != 1 ||
            format_is_depth(r->image.format))
            fail_config(where + " copies '" + r->name + "', which is not a one-mip colour image");
    if (format_bytes(src.image.format) != format_bytes(dst.image.format))
        fail_config(where + " copies " + format_name(src.image.format) + " into " +
                    format_name(dst.image.format) + " (texel sizes differ)");
}

void validate_raster(const Graph& g, const Pass& p, const std::string& where) {
    if (p.kind() == PassKind::Copy) return validate_copy(g, p, where);
    int color = 0, depth = 0, vertices = 0, indices = 0, copies = 0;
    for (const Use& u : p.uses) {
        if (u.resource >= g.resources().size()) continue; // reported by the caller
        const bool is_depth = format_is_depth(g.resource(u.resource).image.format);
        switch (u.usage) {
        case Usage::ColorAttachment:
            ++color;
            if (is_depth)
                fail_config(where + " uses depth image '" + g.resource(u.resource).name +
                            "' as a colour attachment");
            break;
        case Usage::DepthAttachment:
            ++depth;
            if (!is_depth)
                fail_config(where + " uses '" + g.resource(u.resource).name +
                            "' as a depth attachment; it needs format d32f");
            break;
        case Usage::VertexBuffer:
            ++vertices;
            break;
        case Usage::IndexBuffer:
            ++indices;
            break;
        case Usage::CopySource:
        case Usage::CopyDest:
            ++copies;
            break;
        default:
            if (g.resource(u.resource).kind == ResourceKind::Image &&
                format_is_depth(g.resource(u.resource).image.format) && u.usage != Usage::Sampled)
                fail_config(where + " uses depth image '" + g.resource(u.resource).name + "' as " +
                            usage_name(u.usage) + " (only sampling or a depth attachment)");
        }
    }
    if (copies) fail_config(where + " declares copy uses but is not a copy pass");
    if (p.kind() == PassKind::Compute) {
        if (color || depth || vertices || indices)
            fail_config(where + " is a compute pass but declares attachments or vertex input");
        return;
    }
    if (p.raster()->vertex_shader.empty() || p.raster()->fragment_shader.empty())
        fail_config(where + " is a raster pass without a vertex and a fragment shader");
    if (color + depth == 0) fail_config(where + " is a raster pass with no attachment");
    if (depth > 1 || vertices != 1 || indices != 1)
        fail_config(where +
                    " needs one vertex buffer, one index buffer and at most one depth attachment");
    for (const Use& u : p.uses)
        if ((u.usage == Usage::ColorAttachment || u.usage == Usage::DepthAttachment) &&
            u.base_mip != 0)
            fail_config(where + " renders into a mip other than 0");
}

void validate_uses(const Graph& g) {
    for (const Pass& p : g.passes()) {
        const std::string where = "render graph: pass '" + p.name + "'";
        if (p.label().empty()) fail_config(where + " names no shader");
        if (p.push_constants().size() > 128)
            fail_config(where + " has " + std::to_string(p.push_constants().size()) +
                        " bytes of push constants (at most 128)");
        validate_raster(g, p, where);
        if (const ComputeWork* c = p.compute(); c && c->dispatch.cover != kNoResource) {
            if (c->dispatch.cover >= g.resources().size() ||
                g.resource(c->dispatch.cover).kind != ResourceKind::Image)
                fail_config(where + " sizes its dispatch from something that is not an image");
            if (c->dispatch.local_x == 0 || c->dispatch.local_y == 0)
                fail_config(where + " has a zero workgroup size");
        }
        std::map<Sub, Usage> seen;
        for (const Use& u : p.uses) {
            if (u.resource >= g.resources().size())
                fail_config(where + " uses resource #" + std::to_string(u.resource) +
                            ", which does not exist");
            const Resource& r = g.resource(u.resource);
            const bool image = r.kind == ResourceKind::Image;
            if (image != usage_is_image(u.usage))
                fail_config(where + " uses " + (image ? "image '" : "buffer '") + r.name + "' as " +
                            usage_name(u.usage) + ", which is for " +
                            (image ? "buffers" : "images"));
            const uint32_t mips = image ? r.image.mips : 1;
            if (u.mip_count == 0 || u.base_mip + u.mip_count > mips)
                fail_config(where + " uses mips " + std::to_string(u.base_mip) + ".." +
                            std::to_string(u.base_mip + u.mip_count - 1) + " of '" + r.name +
                            "', which has " + std::to_string(mips));
            if (usage_write_only(u.usage) && r.imported)
                fail_config(where + " overwrites '" + r.name +
                            "', which is imported (its contents come from outside the graph)");
            for (uint32_t m = u.base_mip; m < u.base_mip + u.mip_count; ++m) {
                Sub s{u.resource, m};
                auto it = seen.find(s);
                if (it != seen.end() && (usage_writes(it->second) || usage_writes(u.usage) ||
                                         access_for(it->second, p.kind()).layout !=
                                             access_for(u.usage, p.kind()).layout))
                    fail_config(where + " uses " + sub_name(g, s) + " twice (" +
                                usage_name(it->second) + " and " + usage_name(u.usage) +
                                "); a pass that reads and writes one image declares read_write");
                seen[s] = u.usage;
            }
        }
    }
}

// Every resource's extent (graph::image_extents: the one walk of the size chains), checked
// against the side limit and the mip counts.
std::vector<Extent> resolve_extents(const Graph& g) {
    std::vector<Extent> out = image_extents(g);
    for (ResourceId id = 0; id < out.size(); ++id) {
        const Resource& r = g.resource(id);
        const Extent e = out[id];
        if (r.kind != ResourceKind::Image) {
            if (r.buffer_bytes == 0)
                fail_config("render graph: buffer '" + r.name + "' has size 0");
            continue;
        }
        if (e.width == 0 || e.height == 0 || e.width > kMaxImageSide || e.height > kMaxImageSide)
            fail_config("render graph: image '" + r.name + "' is " + std::to_string(e.width) + "x" +
                        std::to_string(e.height) + " (each side must be 1.." +
                        std::to_string(kMaxImageSide) + ")");
        if (r.image.mips == 0) fail_config("render graph: image '" + r.name + "' has 0 mips");
        const uint32_t full = full_mip_count(e);
        if (r.image.mips > full)
            fail_config("render graph: image '" + r.name + "' asks for " +
                        std::to_string(r.image.mips) + " mips; its size allows " +
                        std::to_string(full));
    }
    return out;
}

uint64_t physical_bytes(const Physical& p) {
    if (p.kind == ResourceKind::Buffer) return p.bytes;
    uint64_t total = 0;
    for (uint32_t m = 0; m < p.mips; ++m)
        total += uint64_t(std::max(1u, p.extent.width >> m)) * std::max(1u, p.extent.height >> m) *
                 format_bytes(p.format);
    return total;
}

// Per physical subresource: what the compiler knows about prior accesses.
struct SubState {
    ResourceId resident = kNoResource;
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkPipelineStageFlags2 write_stage = 0;
    VkAccessFlags2 write_access = 0;
    // What the last write was made visible to, barrier by barrier: each made its accesses
    // visible to its stages (a product, stages x accesses). Two masks would be their union
    // product, which claims too much: after a vertex-stage storage read and a compute
    // uniform read, a compute storage read is covered by neither.
    std::vector<std::pair<VkPipelineStageFlags2, VkAccessFlags2>> visible;
    VkPipelineStageFlags2 read_stages = 0; // reads since the last write (for WAR)
};

bool same_except_mips(const Barrier& a, const Barrier& b) {
    return a.resource == b.resource && a.src_stage == b.src_stage && a.dst_stage == b.dst_stage &&
           a.src_access == b.src_access && a.dst_access == b.dst_access &&
           a.old_layout == b.old_layout && a.new_layout == b.new_layout;
}

void push_merged(std::vector<Barrier>& list, const Barrier& b) {
    for (Barrier& x : list)
        if (same_except_mips(x, b) && x.base_mip + x.mip_count == b.base_mip) {
            x.mip_count += b.mip_count;
            return;
        }
    list.push_back(b);
}

// Decides the barrier (if any) a use needs and updates the tracked state.
bool plan_access(SubState& s, ResourceId resident, const Access& a, bool image, Barrier& b) {
    bool need = false;
    b.dst_stage = a.stage;
    b.dst_access = a.access;
    b.new_layout = image ? a.layout : VK_IMAGE_LAYOUT_UNDEFINED;
    if (s.resident != resident) {
        // A new resident of this memory (or its first use): earlier contents are discarded,
        // but earlier accesses of the previous resident must finish first (WAR/WAW).
        b.src_stage = s.write_stage | s.read_stages;
        b.src_access = s.write_access;
        b.old_layout = VK_IMAGE_LAYOUT_UNDEFINED;
        need = image || b.src_stage != 0;
    } else if (a.write) {
        b.src_stage = s.write_stage | s.read_stages;
        b.src_access = s.write_access;
        b.old_layout = s.layout;
        need = b.src_stage != 0 || (image && s.layout != a.layout);
    } else {
        const bool transition = image && s.layout != a.layout;
        const bool visible =
            s.write_stage == 0 ||
            std::any_of(s.visible.begin(), s.visible.end(), [&](const auto& v) {
                return (v.first & a.stage) == a.stage && (v.second & a.access) == a.access;
            });
        b.src_stage = s.write_stage | (transition ? s.read_stages : 0);
        b.src_access = s.write_access;
        b.old_layout = s.layout;
        need = transition || !visible;
        if (transition) {
            s.visible = {{a.stage, a.access}};
            s.read_stages = 0;
        } else if (need) {
            s.visible.emplace_back(a.stage, a.access);
        }
    }
    if (!b.src_stage) b.src_stage = VK_PIPELINE_STAGE_2_NONE;
    if (a.write) {
        s.write_stage = a.stage;
        s.write_access = a.access & kWriteBits;
        s.visible.clear();
        s.read_stages = 0; // a read-write pass's own read happens inside its dispatch
    } else {
        s.read_stages |= a.stage;
    }
    s.resident = resident;
    if (image) s.layout = a.layout;
    return need;
}

// Everything the phases share: the graph, the options, what each phase found, and the plan
// being built. Each phase reads what the ones before it filled in.
struct CompileState {
    const Graph& g;
    const CompileOptions& options;
    size_t np = 0, nr = 0;
    // versions
    std::vector<std::set<PassId>> data_deps, order_deps, users;
    std::map<ResourceId, std::set<PassId>> final_writers; // of the versions outputs see
    // order, cull
    std::vector<PassId> order;
    std::vector<bool> needed;
    std::vector<Extent> extents; // of every resource
    Plan plan;

    CompileState(const Graph& graph, const CompileOptions& opts)
        : g(graph), options(opts), np(graph.passes().size()), nr(graph.resources().size()) {}
};

// Versions: the pass that StorageWrites a subresource (or the upload of an imported one)
// creates its base version, wherever it is declared; each ReadWrite derives the next
// version, in declaration order; a read sees the version current at its place in
// declaration order (the base version if it comes first). Data dependencies (RAW) drive
// culling; WAR order (readers of a version before the pass that replaces it) only
// constrains the order.
void find_versions(CompileState& st) {
    const Graph& g = st.g;
    struct Version {
        PassId writer = ~0u; // ~0u: the upload of an imported resource
        std::vector<PassId> readers;
    };
    std::map<Sub, Version> current;
    auto writer_name = [&](PassId w) {
        return w == ~0u ? std::string("the upload") : "pass '" + g.passes()[w].name + "'";
    };
    for (ResourceId r = 0; r < st.nr; ++r)
        if (g.resource(r).imported) {
            const uint32_t mips =
                g.resource(r).kind == ResourceKind::Image ? g.resource(r).image.mips : 1;
            for (uint32_t m = 0; m < mips; ++m)
                current[{r, m}] = Version{};
        }
    for (PassId p = 0; p < st.np; ++p)
        for (const Use& u : g.passes()[p].uses)
            if (usage_write_only(u.usage))
                for (uint32_t m = u.base_mip; m < u.base_mip + u.mip_count; ++m) {
                    Sub s{u.resource, m};
                    auto [it, fresh] = current.emplace(s, Version{p, {}});
                    if (!fresh)
                        fail_config("render graph: two writers: " + writer_name(it->second.writer) +
                                    " and pass '" + g.passes()[p].name + "' both write " +
                                    sub_name(g, s) + " (declare read_write to update it)");
                }
    st.data_deps.assign(st.np, {});
    st.order_deps.assign(st.np, {});
    for (PassId p = 0; p < st.np; ++p)
        for (const Use& u : g.passes()[p].uses) {
            if (usage_write_only(u.usage)) continue;
            for (uint32_t m = u.base_mip; m < u.base_mip + u.mip_count; ++m) {
                Sub s{u.resource, m};
                auto it = current.find(s);
                if (it == current.end())
                    fail_config("render graph: missing producer: pass '" + g.passes()[p].name +
                                "' reads " + sub_name(g, s) + ", but no pass writes it");
                Version& v = it->second;
                if (v.writer != ~0u && v.writer != p) {
                    st.data_deps[p].insert(v.writer);
                    st.order_deps[p].insert(v.writer);
                }
                if (usage_writes(u.usage)) { // ReadWrite: a new version
                    for (PassId q : v.readers)
                        if (q != p) st.order_deps[p].insert(q);
                    v = Version{p, {}};
                } else {
                    v.readers.push_back(p);
                }
            }
        }
    for (auto& [s, v] : current)
        if (g.resource(s.resource).exported && v.writer != ~0u)
            st.final_writers[s.resource].insert(v.writer);
    st.users.assign(st.np, {});
    for (PassId p = 0; p < st.np; ++p)
        for (PassId d : st.order_deps[p])
            st.users[d].insert(p);
}

// Kahn's algorithm; ties go to declaration order so plans are deterministic.
void order_passes(CompileState& st) {
    std::vector<size_t> indegree(st.np);
    for (PassId p = 0; p < st.np; ++p)
        indegree[p] = st.order_deps[p].size();
    std::priority_queue<PassId, std::vector<PassId>, std::greater<>> ready;
    for (PassId p = 0; p < st.np; ++p)
        if (indegree[p] == 0) ready.push(p);
    while (!ready.empty()) {
        PassId p = ready.top();
        ready.pop();
        st.order.push_back(p);
        for (PassId q : st.users[p])
            if (--indegree[q] == 0) ready.push(q);
    }
    if (st.order.size() != st.np) {
        std::string left;
        for (PassId p = 0; p < st.np; ++p)
            if (indegree[p] > 0) left += (left.empty() ? "'" : ", '") + st.g.passes()[p].name + "'";
        fail_config("render graph: cycle among passes " + left);
    }
}

// Cull backwards from the outputs and the never-cull passes; the plan's steps follow.
void cull(CompileState& st) {
    const Graph& g = st.g;
    st.needed.assign(st.np, false);
    std::vector<PassId> work;
    bool has_output = false;
    for (ResourceId r = 0; r < st.nr; ++r)
        if (g.resource(r).exported) {
            has_output = true;
            for (PassId p : st.final_writers[r])
                if (!st.needed[p]) st.needed[p] = true, work.push_back(p);
        }
    for (PassId p = 0; p < st.np; ++p)
        if (g.passes()[p].never_cull && !st.needed[p]) st.needed[p] = true, work.push_back(p);
    if (!has_output) fail_config("render graph: no output is marked; nothing would run");
    while (!work.empty()) {
        PassId p = work.back();
        work.pop_back();
        for (PassId d : st.data_deps[p])
            if (!st.needed[d]) st.needed[d] = true, work.push_back(d);
    }

    Plan& plan = st.plan;
    plan.graph = g;
    plan.aliasing = st.options.aliasing;
    plan.fusion = st.options.fusion;
    plan.lut_bake = st.options.fusion && st.options.lut_bake;
    for (PassId p : st.order) {
        if (st.needed[p])
            plan.steps.push_back({p, {}});
        else
            plan.culled.push_back(p);
    }
    std::sort(plan.culled.begin(), plan.culled.end());
}

// Pointwise chains become one generated pass each (engine/graph/fusion.cpp).
void fuse(CompileState& st) {
    st.extents = resolve_extents(st.g);
    if (st.options.fusion) fuse_pointwise(st.plan, st.extents, st.options);
    // Fusion may add parameter buffers (FusedGroup::params) and baked LUTs.
    st.extents = resolve_extents(st.plan.graph);
}

// Sizes and lifetimes in steps (fusion adds passes, and parameter buffers of long chains).
void lifetimes(CompileState& st) {
    Plan& plan = st.plan;
    const Graph& g = plan.graph;
    const std::vector<Extent>& extents = st.extents;
    plan.resources.resize(g.resources().size());
    for (ResourceId r = 0; r < plan.resources.size(); ++r)
        plan.resources[r].extent = extents[r];
    const int last = int(plan.steps.size()) - 1;
    for (int i = 0; i <= last; ++i) {
        const Pass& pass = g.passes()[plan.steps[i].pass];
        auto touch = [&](ResourceId r) {
            PlannedResource& pr = plan.resources[r];
            if (!pr.used) pr.first_step = i;
            pr.used = true;
            pr.last_step = i;
        };
        for (const Use& u : pass.uses)
            touch(u.resource);
        if (const ComputeWork* c = pass.compute(); c && c->dispatch.cover != kNoResource)
            touch(c->dispatch.cover);
    }
    for (ResourceId r = 0; r < plan.resources.size(); ++r) {
        PlannedResource& pr = plan.resources[r];
        if (g.resource(r).exported) {
            if (!pr.used) pr.first_step = last + 1;
            pr.used = true;
            pr.last_step = last + 1; // lives through the readback
        }
        if (g.resource(r).imported && pr.used) pr.first_step = -1; // lives from the upload
    }
}

// Physical memory: reuse an image of the same description whose residents are done.
void alias(CompileState& st) {
    Plan& plan = st.plan;
    const Graph& g = plan.graph;
    std::vector<ResourceId> by_birth;
    for (ResourceId r = 0; r < plan.resources.size(); ++r)
        if (plan.resources[r].used) by_birth.push_back(r);
    std::stable_sort(by_birth.begin(), by_birth.end(), [&](ResourceId a, ResourceId b) {
        return plan.resources[a].first_step < plan.resources[b].first_step;
    });
    for (ResourceId r : by_birth) {
        const Resource& res = g.resource(r);
        PlannedResource& pr = plan.resources[r];
        const bool io = res.imported || res.exported;
        Physical want;
        want.kind = res.kind;
        want.format = res.image.format;
        want.extent = pr.extent;
        want.mips = res.kind == ResourceKind::Image ? res.image.mips : 1;
        want.bytes = res.buffer_bytes;
        uint32_t chosen = ~0u;
        if (st.options.aliasing && !io)
            for (uint32_t i = 0; i < plan.physicals.size() && chosen == ~0u; ++i) {
                const Physical& p = plan.physicals[i];
                const PlannedResource& tail = plan.resources[p.residents.back()];
                const Resource& tail_res = g.resource(p.residents.back());
                const bool same =
                    p.kind == want.kind && (p.kind == ResourceKind::Buffer
                                                ? p.bytes == want.bytes
                                                : p.format == want.format && p.mips == want.mips &&
                                                      p.extent.width == want.extent.width &&
                                                      p.extent.height == want.extent.height);
                if (same && !tail_res.imported && !tail_res.exported &&
                    tail.last_step < pr.first_step)
                    chosen = i;
            }
        if (chosen == ~0u) {
            want.bytes = physical_bytes(want);
            plan.physicals.push_back(want);
            chosen = uint32_t(plan.physicals.size() - 1);
        }
        plan.physicals[chosen].residents.push_back(r);
        pr.physical = chosen;
    }
}

// Barriers: replay the order with the state of every physical subresource.
void place_barriers(CompileState& st) {
    Plan& plan = st.plan;
    const Graph& g = plan.graph;
    std::map<std::pair<uint32_t, uint32_t>, SubState> state;
    plan.host = st.options.host;
    const size_t nr = plan.resources.size();
    for (HostBoundary& h : plan.host) { // the host's states write when their accesses do
        h.before.write = (h.before.access & kWriteBits) != 0;
        h.after.write = (h.after.access & kWriteBits) != 0;
    }
    for (const HostBoundary& h : plan.host)
        if (h.resource >= nr || g.resource(h.resource).kind != ResourceKind::Image ||
            !(g.resource(h.resource).imported || g.resource(h.resource).exported))
            fail_config("render graph: a host image can only be an imported or exported image");
    for (ResourceId r = 0; r < nr; ++r) {
        const Resource& res = g.resource(r);
        const HostBoundary* host = plan.host_boundary(r);
        // A host image starts as the host left it; an output bound to one too.
        if (!(res.imported || host) || !plan.resources[r].used) continue;
        const Access a = host ? host->before : import_access();
        const uint32_t mips = res.kind == ResourceKind::Image ? res.image.mips : 1;
        for (uint32_t m = 0; m < mips; ++m) {
            SubState& s = state[{plan.resources[r].physical, m}];
            // A host output holds nothing the graph wants: its first use discards it, after
            // the host's last access.
            s.resident = res.imported ? r : kNoResource;
            s.layout = res.kind == ResourceKind::Image ? a.layout : VK_IMAGE_LAYOUT_UNDEFINED;
            s.write_stage = a.write || res.imported ? a.stage : 0;
            s.write_access = a.write || res.imported ? a.access : 0;
            s.read_stages = a.write || res.imported ? 0 : a.stage;
        }
    }
    for (Step& step : plan.steps) {
        for (const Use& u : g.passes()[step.pass].uses) {
            const bool image = g.resource(u.resource).kind == ResourceKind::Image;
            const PassKind kind = g.passes()[step.pass].kind();
            const Access a = st.options.access_table ? st.options.access_table(u.usage, kind)
                                                     : access_for(u.usage, kind);
            for (uint32_t m = u.base_mip; m < u.base_mip + u.mip_count; ++m) {
                Barrier b;
                b.resource = u.resource;
                b.base_mip = m;
                b.mip_count = 1;
                if (plan_access(state[{plan.resources[u.resource].physical, m}], u.resource, a,
                                image, b))
                    push_merged(step.barriers, b);
            }
        }
    }
    for (ResourceId r = 0; r < plan.resources.size(); ++r) {
        const Resource& res = g.resource(r);
        // Host images leave the graph as the host asked, inputs included.
        if (!res.exported && !(plan.host_boundary(r) && plan.resources[r].used)) continue;
        const bool image = res.kind == ResourceKind::Image;
        const uint32_t mips = image ? res.image.mips : 1;
        for (uint32_t m = 0; m < mips; ++m) {
            SubState& s = state[{plan.resources[r].physical, m}];
            if (s.resident != r)
                fail_config("render graph: output '" + res.name + "' is never written");
            Barrier b;
            b.resource = r;
            b.base_mip = m;
            const HostBoundary* host = plan.host_boundary(r);
            if (plan_access(s, r, host ? host->after : export_access(), image, b))
                push_merged(plan.final_barriers, b);
        }
    }
}

} // namespace

namespace {

Plan compile_graph(const Graph& g, const CompileOptions& options) {
    CompileState st(g, options);
    validate_uses(g);
    find_versions(st);
    order_passes(st);
    cull(st);
    fuse(st);
    lifetimes(st);
    alias(st);
    place_barriers(st);
    return std::move(st.plan);
}

} // namespace

Plan compile(const Graph& g, const CompileOptions& options) {
    // The host phase: host outputs in formats of their own change the graph first (a copy,
    // so the caller's graph stays as built).
    if (!host_targets_differ(g, options.host)) return compile_graph(g, options);
    Graph retargeted = g;
    CompileOptions opts = options;
    retarget_host_outputs(retargeted, opts.host);
    return compile_graph(retargeted, opts);
}

const HostBoundary* Plan::host_boundary(ResourceId r) const {
    for (const HostBoundary& h : host)
        if (h.resource == r) return &h;
    return nullptr;
}

uint64_t Plan::transient_bytes() const {
    uint64_t total = 0;
    for (const Physical& p : physicals)
        total += p.bytes;
    return total;
}

uint64_t Plan::unaliased_bytes() const {
    uint64_t total = 0;
    for (const Physical& p : physicals)
        total += p.bytes * p.residents.size();
    return total;
}

} // namespace ag::graph
