#include "engine/graph/verifier.h"

#include <algorithm>
#include <map>
#include <optional>

namespace ag::graph {

namespace {

// What each usage requires of the memory it touches, stated here from the Vulkan
// specification's descriptor and attachment rules, apart from the compiler's access_for():
// a plan placed from a wrong table there fails these requirements (tests/unit/test_verifier
// mutates that table). `shader` marks the descriptor uses, whose stage is the pass's shader
// stages (compute, or vertex + fragment for a raster pass).
struct Requirement {
    Usage usage;
    bool shader;
    VkPipelineStageFlags2 stage; // when not `shader`
    VkAccessFlags2 access;
    VkImageLayout layout; // images; UNDEFINED for buffers
    bool write;
};
constexpr VkImageLayout kBuffer = VK_IMAGE_LAYOUT_UNDEFINED;
constexpr Requirement kRequirements[] = {
    // A sampler reads through the texture path, in the read-only layout.
    {Usage::Sampled, true, 0, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
     VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, false},
    // Storage images must be in GENERAL (VUID-VkWriteDescriptorSet-descriptorType-04152).
    {Usage::StorageRead, true, 0, VK_ACCESS_2_SHADER_STORAGE_READ_BIT, VK_IMAGE_LAYOUT_GENERAL,
     false},
    {Usage::StorageWrite, true, 0, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL,
     true},
    {Usage::ReadWrite, true, 0,
     VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
     VK_IMAGE_LAYOUT_GENERAL, true},
    {Usage::Uniform, true, 0, VK_ACCESS_2_UNIFORM_READ_BIT, kBuffer, false},
    {Usage::BufferRead, true, 0, VK_ACCESS_2_SHADER_STORAGE_READ_BIT, kBuffer, false},
    {Usage::BufferWrite, true, 0, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, kBuffer, true},
    {Usage::BufferReadWrite, true, 0,
     VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, kBuffer, true},
    // Cleared on load and written in the colour-output stage.
    {Usage::ColorAttachment, false, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
     VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, true},
    // Depth tests read and write in both fragment-test stages.
    {Usage::DepthAttachment, false,
     VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
     VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
     VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, true},
    {Usage::VertexBuffer, false, VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT,
     VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT, kBuffer, false},
    {Usage::IndexBuffer, false, VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT,
     kBuffer, false},
    // vkCmdCopyImage runs in the copy stage, source and destination in their transfer layouts
    // (VUID-vkCmdCopyImage-srcImageLayout-00128, -dstImageLayout-00133).
    {Usage::CopySource, false, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
     VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, false},
    {Usage::CopyDest, false, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
     VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, true},
};

Access required(Usage u, PassKind kind) {
    for (const Requirement& r : kRequirements)
        if (r.usage == u) {
            const VkPipelineStageFlags2 shader_stages =
                kind == PassKind::Compute ? VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT
                                          : VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT |
                                                VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
            return {r.shader ? shader_stages : r.stage, r.access, r.layout, r.write};
        }
    return {}; // an unknown usage requires what nothing provides: every check objects
}

// Execution scopes intersect (ALL_COMMANDS meets every stage).
bool meets(VkPipelineStageFlags2 a, VkPipelineStageFlags2 b) {
    if (!a || !b) return false;
    if ((a | b) & VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT) return true;
    return (a & b) != 0;
}

bool covers_access(VkAccessFlags2 have, VkAccessFlags2 want) {
    if (have & VK_ACCESS_2_MEMORY_READ_BIT)
        have |= ~VkAccessFlags2(0) & ~VK_ACCESS_2_MEMORY_WRITE_BIT;
    return (have & want) == want;
}

constexpr VkAccessFlags2 kWrites =
    VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT |
    VK_ACCESS_2_SHADER_WRITE_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT |
    VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;

// One access to a physical subresource: a pass's use, the upload, the readback, or the
// layout transition a barrier performs.
struct Event {
    int batch = 0; // pass events happen after barrier batch `batch`
    const Barrier* transition = nullptr;
    VkPipelineStageFlags2 stage = 0;
    VkAccessFlags2 access = 0;
    bool write = false;
    std::string who;
};

struct SubTrack {
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
    ResourceId content = kNoResource; // whose data the memory holds
    std::optional<Event> last_write;
    std::vector<Event> reads_since;
    std::vector<std::pair<int, const Barrier*>> barriers;
};

// Is event e ordered before a later access (stage, access) by the barriers recorded on
// this subresource up to batch `until` (inclusive)? For a write e, the write must also be
// made available and (when `access` is non-zero) visible to `access`.
bool ordered(const SubTrack& t, const Event& e, int until, VkPipelineStageFlags2 stage,
             VkAccessFlags2 access, const Barrier* target_barrier) {
    // `reached`: the second scopes the dependency chain from e has reached so far. A
    // barrier extends the chain when its first scope takes in e itself or what was reached.
    VkPipelineStageFlags2 reached = 0;
    bool available = !e.write;
    // Visibility is per stage: an access mask means nothing outside its barrier's stages.
    std::vector<std::pair<VkPipelineStageFlags2, VkAccessFlags2>> visible;
    const int from = e.batch + 1;
    if (e.transition) {
        // A layout transition happens between its barrier's scopes and is made available
        // and visible to the barrier's second scope.
        reached = e.transition->dst_stage;
        available = true;
        visible.emplace_back(e.transition->dst_stage, e.transition->dst_access);
    }
    // Barriers are recorded in batch order: start at the first after e (a long chain of
    // ping-ponged aliased images gives one subresource thousands of barriers).
    auto it = std::lower_bound(t.barriers.begin(), t.barriers.end(), from,
                               [](const auto& b, int f) { return b.first < f; });
    for (; it != t.barriers.end() && it->first <= until; ++it) {
        const Barrier* b = it->second;
        if (b == target_barrier) continue;
        if (!meets(b->src_stage, e.stage | reached)) continue;
        if (!available && covers_access(b->src_access, e.access & kWrites)) available = true;
        if (available) visible.emplace_back(b->dst_stage, b->dst_access);
        reached |= b->dst_stage;
    }
    if (target_barrier) {
        // The access is the transition itself: its barrier must take e into its first scope.
        if (!meets(target_barrier->src_stage, e.stage | reached)) return false;
        return available || covers_access(target_barrier->src_access, e.access & kWrites);
    }
    if (!meets(reached, stage)) return false;
    if (!e.write) return true;
    if (!available) return false;
    for (auto& [vs, va] : visible)
        if (meets(vs, stage) && covers_access(va, access)) return true;
    return false;
}

class Verifier {
  public:
    explicit Verifier(const Plan& p) : plan(p), g(p.graph) {}

    std::vector<std::string> run() {
        const int n = int(plan.steps.size());
        for (ResourceId r = 0; r < g.resources().size(); ++r)
            if ((g.resource(r).imported || plan.host_boundary(r)) && plan.resources[r].used)
                import(r);
        for (int k = 0; k <= n; ++k) {
            const std::vector<Barrier>& batch =
                k < n ? plan.steps[k].barriers : plan.final_barriers;
            for (const Barrier& b : batch)
                on_barrier(k, b);
            if (k < n) {
                const Pass& pass = g.passes()[plan.steps[k].pass];
                for (const Use& u : pass.uses)
                    for (uint32_t m = u.base_mip; m < u.base_mip + u.mip_count; ++m)
                        on_access(k, u.resource, m, required(u.usage, pass.kind()),
                                  usage_reads(u.usage), is_image(u.resource),
                                  "pass '" + pass.name + "' (" + usage_name(u.usage) + ")");
            }
        }
        for (ResourceId r = 0; r < g.resources().size(); ++r)
            if (g.resource(r).exported || (plan.host_boundary(r) && plan.resources[r].used))
                for (uint32_t m = 0; m < mips_of(r); ++m) {
                    const HostBoundary* host = plan.host_boundary(r);
                    on_access(n, r, m, host ? host->after : export_access(), true, is_image(r),
                              host ? "the host after the graph" : "the readback");
                }
        check_lifetimes();
        return problems;
    }

  private:
    const Plan& plan;
    const Graph& g;
    std::map<std::pair<uint32_t, uint32_t>, SubTrack> tracks;
    std::vector<std::string> problems;

    bool is_image(ResourceId r) const { return g.resource(r).kind == ResourceKind::Image; }
    uint32_t mips_of(ResourceId r) const { return is_image(r) ? g.resource(r).image.mips : 1; }
    std::string name(ResourceId r, uint32_t m) const {
        std::string s = "'" + g.resource(r).name + "'";
        if (mips_of(r) > 1) s += " mip " + std::to_string(m);
        return s;
    }
    SubTrack& track(ResourceId r, uint32_t m) { return tracks[{plan.resources[r].physical, m}]; }

    void import(ResourceId r) {
        const HostBoundary* host = plan.host_boundary(r);
        const Access a = host ? host->before : import_access();
        for (uint32_t m = 0; m < mips_of(r); ++m) {
            SubTrack& t = track(r, m);
            t.layout = is_image(r) ? a.layout : VK_IMAGE_LAYOUT_UNDEFINED;
            if (host && !g.resource(r).imported) {
                // A host output: nothing of it is wanted, but the host's last access to the
                // memory must come before the graph's.
                const Event e{-1, nullptr, a.stage, a.access, a.write, "the host"};
                if (a.write)
                    t.last_write = e;
                else if (a.stage != VK_PIPELINE_STAGE_2_NONE)
                    t.reads_since.push_back(e);
                continue;
            }
            t.content = r;
            t.last_write =
                Event{-1, nullptr, a.stage, a.access, true, host ? "the host" : "the upload"};
        }
    }

    void on_barrier(int k, const Barrier& b) {
        if (b.resource >= g.resources().size() || !plan.resources[b.resource].used) {
            problems.push_back("barrier before step " + std::to_string(k) +
                               " names a resource that is not in the plan");
            return;
        }
        const bool image = is_image(b.resource);
        for (uint32_t m = b.base_mip; m < b.base_mip + b.mip_count; ++m) {
            SubTrack& t = track(b.resource, m);
            t.barriers.emplace_back(k, &b);
            if (!image || b.old_layout == b.new_layout) continue;
            const std::string where =
                "barrier before step " + std::to_string(k) + " on " + name(b.resource, m);
            if (b.old_layout == VK_IMAGE_LAYOUT_UNDEFINED) {
                if (t.content == b.resource)
                    problems.push_back(where + " discards contents that are still live");
            } else if (b.old_layout != t.layout) {
                problems.push_back(where + " transitions from " + layout_name(b.old_layout) +
                                   " but the image is in " + layout_name(t.layout));
            }
            // The transition reads and writes the whole subresource.
            Event e{k, &b, b.dst_stage, b.dst_access, true, "the layout transition " + where};
            check_against_prior(t, e, k - 1, 0, 0, &b, "layout transition " + where);
            t.layout = b.new_layout;
            if (b.old_layout == VK_IMAGE_LAYOUT_UNDEFINED) t.content = kNoResource;
            t.last_write = e;
            t.reads_since.clear();
        }
    }

    void check_against_prior(const SubTrack& t, const Event& x, int until,
                             VkPipelineStageFlags2 stage, VkAccessFlags2 access,
                             const Barrier* target, const std::string& what) {
        if (t.last_write && !ordered(t, *t.last_write, until, stage, access, target))
            problems.push_back(std::string(x.write ? "WAW" : "RAW") + " hazard: " + what +
                               " is not ordered after the write by " + t.last_write->who +
                               (x.write ? "" : " (or the write is not made visible)"));
        if (x.write)
            for (const Event& r : t.reads_since)
                if (!ordered(t, r, until, stage, 0, target))
                    problems.push_back("WAR hazard: " + what +
                                       " is not ordered after the read by " + r.who);
    }

    // `reads`: the access needs the data (attachments cleared on load do not).
    void on_access(int k, ResourceId r, uint32_t m, const Access& a, bool reads, bool image,
                   const std::string& who) {
        SubTrack& t = track(r, m);
        const std::string what = who + " on " + name(r, m) + " at step " + std::to_string(k);
        if (image && t.layout != a.layout)
            problems.push_back(what + " expects " + layout_name(a.layout) +
                               " but the image is in " + layout_name(t.layout));
        if (reads) {
            if (t.content != r) {
                if (t.content == kNoResource)
                    problems.push_back(what + " reads memory that holds no written data");
                else
                    problems.push_back(what + " reads memory that now holds '" +
                                       g.resource(t.content).name + "' (aliasing overlap)");
            }
        }
        Event e{k, nullptr, a.stage, a.access, a.write, who};
        check_against_prior(t, e, k, a.stage, a.access, nullptr, what);
        if (a.write) {
            t.last_write = e;
            t.reads_since.clear();
            t.content = r;
        } else {
            t.reads_since.push_back(e);
        }
    }

    // Residents of one physical resource must have disjoint lifetimes; inputs and
    // outputs are never aliased.
    void check_lifetimes() {
        const int n = int(plan.steps.size());
        std::vector<int> first(g.resources().size(), 1 << 30), last(g.resources().size(), -2);
        for (int k = 0; k < n; ++k)
            for (const Use& u : g.passes()[plan.steps[k].pass].uses) {
                first[u.resource] = std::min(first[u.resource], k);
                last[u.resource] = std::max(last[u.resource], k);
            }
        for (ResourceId r = 0; r < g.resources().size(); ++r) {
            if (g.resource(r).imported) first[r] = -1;
            if (g.resource(r).exported) last[r] = n;
        }
        for (size_t p = 0; p < plan.physicals.size(); ++p) {
            const auto& res = plan.physicals[p].residents;
            for (size_t i = 0; i < res.size(); ++i) {
                const Resource& a = g.resource(res[i]);
                if (res.size() > 1 && (a.imported || a.exported))
                    problems.push_back("physical " + std::to_string(p) + " aliases '" + a.name +
                                       "', an input or output");
                for (size_t j = i + 1; j < res.size(); ++j)
                    if (!(last[res[i]] < first[res[j]] || last[res[j]] < first[res[i]]))
                        problems.push_back("physical " + std::to_string(p) + " holds '" + a.name +
                                           "' and '" + g.resource(res[j]).name +
                                           "' with overlapping lifetimes");
            }
        }
    }
};

} // namespace

std::vector<std::string> verify(const Plan& plan) {
    return Verifier(plan).run();
}

} // namespace ag::graph
