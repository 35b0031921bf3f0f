// Deterministic text, JSON and Graphviz views of a compiled plan. The text form is
// golden-tested: change it only on purpose.
#include "engine/graph/plan.h"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>
#include <sstream>

namespace ag::graph {

namespace {

template <class T>
std::string flag_names(T flags, std::initializer_list<std::pair<T, const char*>> names) {
    if (!flags) return "NONE";
    std::string s;
    for (auto& [bit, n] : names)
        if (flags & bit) {
            s += (s.empty() ? "" : "|") + std::string(n);
            flags &= ~bit;
        }
    if (flags) {
        char hex[24];
        std::snprintf(hex, sizeof hex, "0x%llx", static_cast<unsigned long long>(flags));
        s += (s.empty() ? "" : "|") + std::string(hex);
    }
    return s;
}

std::string extent_text(const Extent& e) {
    return std::to_string(e.width) + "x" + std::to_string(e.height);
}

std::string mips_text(const Plan& plan, const Barrier& b) {
    const Resource& r = plan.graph.resource(b.resource);
    if (r.kind == ResourceKind::Buffer || r.image.mips == 1) return "";
    if (b.mip_count == 1) return " mip " + std::to_string(b.base_mip);
    return " mips " + std::to_string(b.base_mip) + ".." +
           std::to_string(b.base_mip + b.mip_count - 1);
}

std::string barrier_text(const Plan& plan, const Barrier& b) {
    const Resource& r = plan.graph.resource(b.resource);
    std::string s = r.name + mips_text(plan, b) + ": " + stage_names(b.src_stage) + "/" +
                    access_names(b.src_access) + " -> " + stage_names(b.dst_stage) + "/" +
                    access_names(b.dst_access);
    if (r.kind == ResourceKind::Image)
        s += ", " + layout_name(b.old_layout) + " -> " + layout_name(b.new_layout);
    return s;
}

std::string resource_text(const Plan& plan, ResourceId id) {
    const Resource& r = plan.graph.resource(id);
    if (r.kind == ResourceKind::Buffer) return "buffer " + std::to_string(r.buffer_bytes) + " B";
    std::string s =
        std::string(format_name(r.image.format)) + " " + extent_text(plan.resources[id].extent);
    if (r.image.mips > 1) s += " mips " + std::to_string(r.image.mips);
    return s;
}

} // namespace

std::string stage_names(VkPipelineStageFlags2 s) {
    return flag_names<VkPipelineStageFlags2>(
        s, {{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, "COMPUTE"},
            {VK_PIPELINE_STAGE_2_TRANSFER_BIT, "TRANSFER"},
            {VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, "FRAGMENT"},
            {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, "COLOR_ATTACHMENT"},
            {VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT, "EARLY_FRAGMENT_TESTS"},
            {VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT, "LATE_FRAGMENT_TESTS"},
            {VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, "VERTEX"},
            {VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, "VERTEX_ATTRIBUTE_INPUT"},
            {VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, "INDEX_INPUT"},
            {VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, "ALL_COMMANDS"}});
}

std::string access_names(VkAccessFlags2 a) {
    return flag_names<VkAccessFlags2>(
        a, {{VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, "SAMPLED_READ"},
            {VK_ACCESS_2_SHADER_STORAGE_READ_BIT, "STORAGE_READ"},
            {VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, "STORAGE_WRITE"},
            {VK_ACCESS_2_UNIFORM_READ_BIT, "UNIFORM_READ"},
            {VK_ACCESS_2_TRANSFER_READ_BIT, "TRANSFER_READ"},
            {VK_ACCESS_2_TRANSFER_WRITE_BIT, "TRANSFER_WRITE"},
            {VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, "COLOR_ATTACHMENT_WRITE"},
            {VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT, "DEPTH_READ"},
            {VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, "DEPTH_WRITE"},
            {VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT, "VERTEX_ATTRIBUTE_READ"},
            {VK_ACCESS_2_INDEX_READ_BIT, "INDEX_READ"},
            {VK_ACCESS_2_MEMORY_READ_BIT, "MEMORY_READ"},
            {VK_ACCESS_2_MEMORY_WRITE_BIT, "MEMORY_WRITE"}});
}

std::string layout_name(VkImageLayout l) {
    switch (l) {
    case VK_IMAGE_LAYOUT_UNDEFINED:
        return "UNDEFINED";
    case VK_IMAGE_LAYOUT_GENERAL:
        return "GENERAL";
    case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL:
        return "SHADER_READ_ONLY";
    case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL:
        return "TRANSFER_SRC";
    case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL:
        return "TRANSFER_DST";
    case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL:
        return "COLOR_ATTACHMENT";
    case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL:
        return "DEPTH_ATTACHMENT";
    default:
        return "LAYOUT_" + std::to_string(int(l));
    }
}

// A measured error in plans: two decimals.
static std::string fixed2(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
}

static bool fused_away(const Plan& plan, ResourceId r) {
    for (const FusedGroup& f : plan.fused)
        if (std::find(f.intermediates.begin(), f.intermediates.end(), r) != f.intermediates.end())
            return true;
    return false;
}

std::string dump_text(const Plan& plan) {
    const Graph& g = plan.graph;
    std::ostringstream o;
    o << "plan: " << plan.steps.size() << " passes, " << plan.culled.size() << " culled, aliasing "
      << (plan.aliasing ? "on" : "off") << "\n";
    o << "culled:";
    if (plan.culled.empty()) o << " none";
    for (PassId p : plan.culled)
        o << " " << g.passes()[p].name;
    // Printed only where something was fused, so plans without pointwise chains read as
    // before fusion existed.
    for (const FusedGroup& f : plan.fused) {
        o << "\nfused: " << g.passes()[f.pass].name << " =";
        for (PassId m : f.members)
            o << " " << g.passes()[m].name;
        o << "; intermediates not allocated:";
        for (ResourceId r : f.intermediates)
            o << " " << g.resource(r).name;
        for (const LutBake& b : f.bakes) {
            o << "\nbaked: " << g.passes()[b.pass].name << " =";
            for (size_t k = b.first; k < b.first + b.count; ++k)
                o << " " << g.passes()[f.members[k]].name;
            o << "; " << b.size << "^3 LUT " << g.resource(b.lut).name << ", error max "
              << fixed2(b.max_code_error) << " mean " << fixed2(b.mean_code_error) << " codes";
        }
    }
    o << "\nresources:\n";
    for (ResourceId r = 0; r < g.resources().size(); ++r) {
        const Resource& res = g.resource(r);
        const PlannedResource& pr = plan.resources[r];
        o << "  " << res.name << ": " << resource_text(plan, r);
        if (res.imported) o << " imported";
        if (res.exported) o << " exported";
        if (res.history) o << " history";
        if (!pr.used) {
            o << (fused_away(plan, r) ? " fused away\n" : " unused\n");
            continue;
        }
        o << ", physical " << pr.physical << ", steps " << pr.first_step << ".." << pr.last_step
          << "\n";
    }
    o << "physical:\n";
    for (size_t i = 0; i < plan.physicals.size(); ++i) {
        const Physical& p = plan.physicals[i];
        o << "  " << i << ": " << p.bytes << " B:";
        for (ResourceId r : p.residents)
            o << " " << g.resource(r).name;
        o << "\n";
    }
    o << "memory: " << plan.transient_bytes() << " B (" << plan.unaliased_bytes()
      << " B without aliasing)\n";
    o << "steps:\n";
    for (size_t i = 0; i < plan.steps.size(); ++i) {
        const Pass& pass = g.passes()[plan.steps[i].pass];
        o << "  [" << i << "] " << pass.name << " (" << pass.label();
        for (const std::string& d : pass.defines())
            o << " " << d;
        o << ")\n";
        for (const Barrier& b : plan.steps[i].barriers)
            o << "      barrier " << barrier_text(plan, b) << "\n";
        for (const Use& u : pass.uses) {
            o << "      " << usage_name(u.usage) << " " << g.resource(u.resource).name;
            const Resource& r = g.resource(u.resource);
            if (r.kind == ResourceKind::Image && r.image.mips > 1)
                o << " mip " << u.base_mip
                  << (u.mip_count > 1 ? "+" + std::to_string(u.mip_count - 1) : "");
            o << "\n";
        }
    }
    o << "  [end] readback\n";
    for (const Barrier& b : plan.final_barriers)
        o << "      barrier " << barrier_text(plan, b) << "\n";
    return o.str();
}

std::string dump_json(const Plan& plan) {
    using nlohmann::json;
    const Graph& g = plan.graph;
    json j;
    j["aliasing"] = plan.aliasing;
    j["fusion"] = plan.fusion;
    j["lut_bake"] = plan.lut_bake;
    j["fused"] = json::array();
    for (const FusedGroup& f : plan.fused) {
        json members = json::array(), mids = json::array();
        for (PassId m : f.members)
            members.push_back(g.passes()[m].name);
        for (ResourceId r : f.intermediates)
            mids.push_back(g.resource(r).name);
        json bakes = json::array();
        for (const LutBake& b : f.bakes) {
            json baked = json::array();
            for (size_t k = b.first; k < b.first + b.count; ++k)
                baked.push_back(g.passes()[f.members[k]].name);
            bakes.push_back({{"pass", g.passes()[b.pass].name},
                             {"members", baked},
                             {"lut", g.resource(b.lut).name},
                             {"size", b.size},
                             {"max_code_error", b.max_code_error},
                             {"mean_code_error", b.mean_code_error}});
        }
        j["fused"].push_back({{"pass", g.passes()[f.pass].name},
                              {"members", members},
                              {"intermediates", mids},
                              {"bakes", bakes}});
    }
    auto barriers = [&](const std::vector<Barrier>& list) {
        json a = json::array();
        for (const Barrier& b : list)
            a.push_back({{"resource", g.resource(b.resource).name},
                         {"base_mip", b.base_mip},
                         {"mip_count", b.mip_count},
                         {"src_stage", stage_names(b.src_stage)},
                         {"src_access", access_names(b.src_access)},
                         {"dst_stage", stage_names(b.dst_stage)},
                         {"dst_access", access_names(b.dst_access)},
                         {"old_layout", layout_name(b.old_layout)},
                         {"new_layout", layout_name(b.new_layout)}});
        return a;
    };
    j["steps"] = json::array();
    for (const Step& s : plan.steps) {
        const Pass& pass = g.passes()[s.pass];
        json uses = json::array();
        for (const Use& u : pass.uses)
            uses.push_back({{"resource", g.resource(u.resource).name},
                            {"usage", usage_name(u.usage)},
                            {"base_mip", u.base_mip},
                            {"mip_count", u.mip_count}});
        j["steps"].push_back({{"pass", pass.name},
                              {"shader", pass.label()},
                              {"barriers", barriers(s.barriers)},
                              {"uses", uses}});
    }
    j["final_barriers"] = barriers(plan.final_barriers);
    j["culled"] = json::array();
    for (PassId p : plan.culled)
        j["culled"].push_back(g.passes()[p].name);
    j["resources"] = json::array();
    for (ResourceId r = 0; r < g.resources().size(); ++r) {
        const PlannedResource& pr = plan.resources[r];
        json e = {{"name", g.resource(r).name},         {"description", resource_text(plan, r)},
                  {"imported", g.resource(r).imported}, {"exported", g.resource(r).exported},
                  {"history", g.resource(r).history},   {"used", pr.used},
                  {"fused_away", fused_away(plan, r)}};
        if (pr.used) {
            e["physical"] = pr.physical;
            e["first_step"] = pr.first_step;
            e["last_step"] = pr.last_step;
        }
        j["resources"].push_back(e);
    }
    j["physicals"] = json::array();
    for (const Physical& p : plan.physicals) {
        json names = json::array();
        for (ResourceId r : p.residents)
            names.push_back(g.resource(r).name);
        j["physicals"].push_back({{"bytes", p.bytes}, {"residents", names}});
    }
    j["memory_bytes"] = plan.transient_bytes();
    j["memory_bytes_without_aliasing"] = plan.unaliased_bytes();
    return j.dump(2) + "\n";
}

std::string dump_dot(const Plan& plan) {
    const Graph& g = plan.graph;
    std::ostringstream o;
    o << "digraph plan {\n  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n";
    for (ResourceId r = 0; r < g.resources().size(); ++r) {
        if (!plan.resources[r].used) continue;
        o << "  r" << r << " [shape=ellipse,label=\"" << g.resource(r).name << "\\n"
          << resource_text(plan, r) << "\"];\n";
    }
    auto pass_node = [&](PassId p, bool culled) {
        const FusedGroup* group = nullptr;
        for (const FusedGroup& f : plan.fused)
            if (f.pass == p) group = &f;
        std::string label = g.passes()[p].name;
        if (group) { // a fused kernel: one box listing its members
            label = "fused:";
            for (PassId m : group->members)
                label += "\\n" + g.passes()[m].name;
        }
        o << "  p" << p << " [shape=box,style=" << (culled ? "dashed" : "filled")
          << ",fillcolor=" << (group ? "gold" : "lightblue") << ",label=\"" << label << "\"];\n";
    };
    for (const Step& s : plan.steps)
        pass_node(s.pass, false);
    for (PassId p : plan.culled)
        pass_node(p, true);
    for (const Step& s : plan.steps)
        for (const Use& u : g.passes()[s.pass].uses) {
            if (usage_reads(u.usage)) o << "  r" << u.resource << " -> p" << s.pass << ";\n";
            if (usage_writes(u.usage)) o << "  p" << s.pass << " -> r" << u.resource << ";\n";
        }
    o << "}\n";
    return o.str();
}

} // namespace ag::graph
