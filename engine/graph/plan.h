#pragma once
// The compiled plan: what runs in which order, what was culled, every barrier with its
// stages, accesses and layouts, and which physical image backs each virtual resource.
#include "engine/graph/graph.h"

#include <string>
#include <vector>

namespace ag::graph {

// How a use touches memory; derived from Usage by the compiler and the verifier alike.
struct Access {
    VkPipelineStageFlags2 stage = 0;
    VkAccessFlags2 access = 0;
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED; // images only
    bool write = false;
};
Access access_for(Usage u, PassKind kind = PassKind::Compute);
// Before the graph: the executor's upload. After the graph: the executor's readback.
Access import_access();
Access export_access();

// A resource bound to one of the host's own images (embedding, docs/embedding.md): the
// state the host leaves it in before the graph and wants it in after, used instead of
// import_access() / export_access() at the graph's boundary.
// `format`: the host image's own format (VK_FORMAT_UNDEFINED: the resource's). An output in
// another format is retyped so its last pass writes straight into the host image, or, where
// no shader can write that format (sRGB, BGRA), fed by a copy pass the compiler adds; the
// plan's entry then names the copy's destination.
struct HostBoundary {
    ResourceId resource = kNoResource; // an imported or exported image
    Access before, after;
    VkFormat format = VK_FORMAT_UNDEFINED;
};

struct Barrier {
    ResourceId resource = kNoResource; // virtual resource the barrier is for
    uint32_t base_mip = 0, mip_count = 1;
    VkPipelineStageFlags2 src_stage = 0, dst_stage = 0;
    VkAccessFlags2 src_access = 0, dst_access = 0;
    VkImageLayout old_layout = VK_IMAGE_LAYOUT_UNDEFINED; // images only
    VkImageLayout new_layout = VK_IMAGE_LAYOUT_UNDEFINED;
};

struct Step {
    PassId pass = 0;
    std::vector<Barrier> barriers; // recorded as one vkCmdPipelineBarrier2 before the pass
};

struct PlannedResource {
    bool used = false;                   // false: only culled passes touch it
    Extent extent;                       // mip 0 (images)
    uint32_t physical = ~0u;             // index into Plan::physicals
    int first_step = -1, last_step = -1; // lifetime in steps, inclusive
};

struct Physical {
    ResourceKind kind = ResourceKind::Image;
    Format format = Format::RGBA16F;
    Extent extent;
    uint32_t mips = 1;
    uint64_t bytes = 0;                // buffer size, or estimated image size
    std::vector<ResourceId> residents; // virtual resources in order of lifetime
};

// A run of a fused chain's members evaluated once per frame into a 3D LUT, which the fused
// kernel looks up instead of calling them (engine/graph/lut_bake.h).
struct LutBake {
    PassId pass = 0;              // the bake kernel, appended to Plan::graph, a step before
    ResourceId lut = kNoResource; // its table: an RGBA16F image of size² x size texels
    size_t first = 0, count = 0;  // the baked members: FusedGroup::members[first, first+count)
    uint32_t size = 0;            // lattice points per axis
    // Measured against the exact chain in 8-bit codes (CompileOptions::lut_bake_measure).
    double max_code_error = 0, mean_code_error = 0;
};

// Pointwise passes the compiler fused into one generated kernel (engine/graph/fusion.h).
struct FusedGroup {
    PassId pass = 0;                       // the generated pass, appended to Plan::graph
    std::vector<PassId> members;           // the passes it replaces, in chain order
    std::vector<ResourceId> intermediates; // images between members: never allocated
    // When the members' parameters exceed the push-constant budget they travel in this
    // imported storage buffer instead (the fused pass's last use), uploaded by the executor
    // from `param_bytes`; kNoResource when they fit in push constants.
    ResourceId params = kNoResource;
    std::vector<uint8_t> param_bytes;
    std::vector<LutBake> bakes; // runs of members looked up from a baked LUT
};

struct Plan {
    Graph graph;
    std::vector<Step> steps;
    std::vector<Barrier> final_barriers; // exported resources → transfer source
    std::vector<PassId> culled;
    std::vector<PlannedResource> resources; // indexed by ResourceId
    std::vector<Physical> physicals;
    bool aliasing = true;
    std::vector<HostBoundary> host; // from CompileOptions::host

    const HostBoundary* host_boundary(ResourceId r) const;
    bool fusion = true;
    bool lut_bake = false;
    std::vector<FusedGroup> fused;

    uint64_t transient_bytes() const; // memory of all physical images/buffers
    uint64_t unaliased_bytes() const; // what it would be without aliasing
};

std::string dump_text(const Plan& plan);
std::string dump_json(const Plan& plan);
std::string dump_dot(const Plan& plan);

std::string stage_names(VkPipelineStageFlags2 s);
std::string access_names(VkAccessFlags2 a);
std::string layout_name(VkImageLayout l);

} // namespace ag::graph
