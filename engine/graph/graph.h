#pragma once
// The render graph as declared: virtual resources and the compute passes that use them.
// Plain data, no Vulkan objects: the compiler turns it into a Plan, the executor records it.
//
// Resources are single-assignment per subresource (image mip): exactly one pass writes
// each mip (StorageWrite or ReadWrite), every other use reads it. Imported resources are
// written before the graph runs (upload) and are never written by a pass.
#include "engine/vk/spirv_reflect.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>
#include <variant>
#include <vector>
#include <vulkan/vulkan.h>

namespace ag::graph {

using ResourceId = uint32_t;
using PassId = uint32_t;
constexpr ResourceId kNoResource = ~0u;

// RGB10A2: A2B10G10R10_UNORM_PACK32, the HDR10 swapchain format (a host output only).
enum class Format { RGBA16F, RGBA32F, R32F, R16F, RG16F, RGBA8, D32F, RGB10A2 };
bool format_is_depth(Format f);
VkFormat vk_format(Format f);
const char* glsl_format(Format f); // the storage-image layout qualifier: "rgba16f" ...
const char* format_name(Format f);
uint32_t format_channels(Format f);
uint32_t format_bytes(Format f); // per texel

// An absolute size, or a size relative to another image: ceil(base * num / den), min 1.
struct SizeSpec {
    uint32_t width = 0, height = 0;
    ResourceId relative_to = kNoResource;
    uint32_t num = 1, den = 1;
    static SizeSpec absolute(uint32_t w, uint32_t h) { return {w, h, kNoResource, 1, 1}; }
    static SizeSpec like(ResourceId base, uint32_t num = 1, uint32_t den = 1) {
        return {0, 0, base, num, den};
    }
};

// An image's mip-0 size in texels.
struct Extent {
    uint32_t width = 0, height = 0;
};

// The one size rule: a relative image is ceil(base * num / den) per side, at least 1
// (num, den > 0).
Extent scaled(Extent base, uint32_t num, uint32_t den);
// Mip levels a full chain of `e` has: 1 + floor(log2(longest side)).
uint32_t full_mip_count(Extent e);

struct ImageDesc {
    Format format = Format::RGBA16F;
    SizeSpec size;
    uint32_t mips = 1;
};

enum class ResourceKind { Image, Buffer };

struct Resource {
    std::string name;
    ResourceKind kind = ResourceKind::Image;
    ImageDesc image;
    uint64_t buffer_bytes = 0;
    bool imported = false; // contents supplied before the graph runs
    bool exported = false; // read back after the graph runs; never aliased
    bool history = false;  // one half of a history pair (Graph::add_history); never read back
};

enum class Usage {
    Sampled,      // combined image sampler, texture()/texelFetch()
    StorageRead,  // readonly storage image
    StorageWrite, // writeonly storage image
    ReadWrite,    // storage image read and written by the same pass (the pass is the writer)
    Uniform,      // uniform buffer
    BufferRead,   // readonly storage buffer
    BufferWrite,  // writeonly storage buffer
    BufferReadWrite,
    ColorAttachment, // raster passes: cleared, then written by the fragment shader
    DepthAttachment, // raster passes: cleared to 1, depth-tested and written
    VertexBuffer,    // raster passes: the interleaved vertices
    IndexBuffer,     // raster passes: 32-bit indices
    CopySource,      // copy passes: the image vkCmdCopyImage reads
    CopyDest,        // copy passes: the image it writes whole (creates a version)
};
const char* usage_name(Usage u);
bool usage_writes(Usage u);
bool usage_reads(Usage u);
bool usage_write_only(Usage u); // creates a subresource's base version
bool usage_is_image(Usage u);
bool usage_is_descriptor(Usage u); // takes a binding in the pass's descriptor set

enum class Filter { Linear, Nearest };

struct Use {
    // The shader's variable this use binds to, by its GLSL name (engine/graph/spirv_interface.h):
    // the executor takes the binding number from the SPIR-V. Attachments and vertex input
    // have none.
    std::string binding;
    ResourceId resource = kNoResource;
    Usage usage = Usage::Sampled;
    uint32_t base_mip = 0;
    uint32_t mip_count = 1;
    Filter filter = Filter::Linear; // for Sampled
    float clear[4] = {0, 0, 0, 0};  // for ColorAttachment

    Use() = default;
    Use(std::string binding_name, ResourceId r, Usage u, uint32_t base = 0, uint32_t mips = 1,
        Filter f = Filter::Linear)
        : binding(std::move(binding_name)), resource(r), usage(u), base_mip(base), mip_count(mips),
          filter(f) {}
    // A use not bound to a shader variable: an attachment, vertex input, a copy's end.
    Use(ResourceId r, Usage u, uint32_t base = 0, uint32_t mips = 1, Filter f = Filter::Linear)
        : Use("", r, u, base, mips, f) {}
};

// Workgroup count: either fixed, or enough groups of local_x*local_y to cover an image mip.
struct Dispatch {
    ResourceId cover = kNoResource;
    uint32_t mip = 0;
    uint32_t local_x = 8, local_y = 8;
    uint32_t groups_x = 1, groups_y = 1, groups_z = 1; // used when cover is kNoResource
};

// One member of a C++ push-constant struct: `count` scalars (a float[2] is 2 floats, like
// a vec2) from `offset`.
struct PushMember {
    std::string name;
    uint32_t offset = 0;
    vk::Scalar scalar = vk::Scalar::Other;
    uint32_t count = 0;
};

// What a pass is, by the work it does; graph::Pass holds one of these (Pass::work), so each
// field means one thing.
enum class PassKind { Compute, Raster, Copy }; // the order of Pass::work's alternatives

// One compute shader dispatched over `dispatch`.
struct ComputeWork {
    std::string shader;                  // file name under shaders/, e.g. "tonemap.comp"
    std::vector<std::string> defines;    // "NAME" or "NAME=VALUE"
    std::vector<uint8_t> push_constants; // at most 128 bytes
    // The C++ struct behind push_constants, member by member (AG_PUSH_MEMBER): checked by
    // name, offset and type against the shader's block. Empty: only the size is checked.
    std::vector<PushMember> push_members;
    Dispatch dispatch;
    // Fusion (engine/graph/fusion.cpp, docs/architecture.md). A per-pixel pass names its body,
    // shaders/include/pw_<name>.glsl that defines vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size,
    // AG_PW_PARAMS prm) over the push constants; uses[0] is its colour in (StorageRead,
    // bound to kPointwiseIn), uses[1] its colour out (StorageWrite, kPointwiseOut), later
    // uses (buffers, samplers) are the body's, bound to the names it gives in AG_PW_ID(x).
    // Empty: never fused.
    std::string pointwise;
    // A fused kernel's generated GLSL: the executor compiles it instead of reading `shader`,
    // which then only names the kind of pass in plans.
    std::string source;
};

// One indexed triangle list drawn with dynamic rendering into the pass's attachments.
// Vertices are interleaved: vec3 position, vec3 normal, vec2 uv, uint material (36 bytes),
// locations 0-3.
struct RasterWork {
    std::string label;                          // names the pass's kind in plans ("gbuffer")
    std::string vertex_shader, fragment_shader; // under shaders/
    std::vector<std::string> defines;           // for both stages
    std::vector<uint8_t> push_constants;        // both stages', at most 128 bytes
    uint32_t index_count = 0;
    bool cull_back_faces = true; // counter-clockwise is front (glTF)
};

// vkCmdCopyImage of uses[0] (CopySource) into uses[1] (CopyDest), one mip, same extent,
// formats of one size class. Only the compiler's host phase makes one (a host output in a
// format no shader can write, docs/embedding.md).
struct CopyWork {};

struct Pass {
    std::string name;      // unique, shown in plans, labels and timings
    std::vector<Use> uses; // bound by Use::binding, their order free
    bool never_cull = false;
    std::variant<ComputeWork, RasterWork, CopyWork> work;

    PassKind kind() const { return PassKind(work.index()); }
    // What plans print beside the name: the compute shader, the raster pass's label, or
    // "vkCmdCopyImage".
    const std::string& label() const;
    // The compute or raster pass's defines and push constants (none for a copy).
    const std::vector<std::string>& defines() const;
    const std::vector<uint8_t>& push_constants() const;
    // The compute work (a pass known to be one); null for other kinds.
    const ComputeWork* compute() const { return std::get_if<ComputeWork>(&work); }
    ComputeWork* compute() { return std::get_if<ComputeWork>(&work); }
    const RasterWork* raster() const { return std::get_if<RasterWork>(&work); }
};

// The colour in and out of a pointwise pass: their names in shaders/include/pw_main.glsl
// and in the fused kernels.
inline constexpr const char* kPointwiseIn = "ag_pw_src";
inline constexpr const char* kPointwiseOut = "ag_pw_dst";

class Graph {
  public:
    ResourceId create_image(const std::string& name, const ImageDesc& desc);
    ResourceId import_image(const std::string& name, const ImageDesc& desc);
    ResourceId create_buffer(const std::string& name, uint64_t bytes);
    ResourceId import_buffer(const std::string& name, uint64_t bytes);
    void mark_output(ResourceId id);
    // For the compiler's host phase (a host output in a format of its own): retypes an image,
    // or moves the output mark to the copy that feeds the host image.
    void set_image_format(ResourceId id, Format format);
    void unmark_output(ResourceId id);
    PassId add_pass(Pass pass);
    // State carried from one frame to the next (exposure adaptation, trails): `prev`, an
    // imported resource, holds what `next` held at the end of the previous frame (zeros
    // before the first frame); `next` is written this frame. Same kind, format and size.
    // The executor copies next into prev after each frame; both stay out of aliasing and
    // readback. A pass reads prev and writes next like any other resources, so the
    // compiler orders and guards them as usual.
    void add_history(ResourceId prev, ResourceId next);
    const std::vector<std::pair<ResourceId, ResourceId>>& histories() const { return histories_; }

    const std::vector<Resource>& resources() const { return resources_; }
    const std::vector<Pass>& passes() const { return passes_; }
    std::vector<Pass>& passes() { return passes_; }
    const Resource& resource(ResourceId id) const { return resources_.at(id); }
    ResourceId find_resource(const std::string& name) const; // kNoResource if absent

  private:
    ResourceId add(Resource r);
    std::vector<Resource> resources_;
    // By name, so building a graph of n passes costs O(n), not O(n^2). Names are fixed once
    // added (passes() hands out the passes for their shaders and uses, not their names).
    std::unordered_map<std::string, ResourceId> resource_index_;
    std::unordered_set<std::string> pass_names_;
    std::vector<Pass> passes_;
    std::vector<std::pair<ResourceId, ResourceId>> histories_; // (prev, next)
};

template <class M> constexpr vk::Scalar push_scalar() {
    using E = std::remove_all_extents_t<M>;
    static_assert(std::is_same_v<E, float> || std::is_same_v<E, int32_t> ||
                      std::is_same_v<E, uint32_t>,
                  "push-constant members are 32-bit floats and integers");
    return std::is_same_v<E, float>     ? vk::Scalar::Float
           : std::is_same_v<E, int32_t> ? vk::Scalar::Int
                                        : vk::Scalar::Uint;
}

// The member table entry of T::m, its name as the GLSL block spells it.
#define AG_PUSH_MEMBER(T, m)                                                                       \
    ::ag::graph::PushMember {                                                                      \
#m, uint32_t(offsetof(T, m)), ::ag::graph::push_scalar < decltype(T::m)>(),                \
            uint32_t(sizeof(T::m) / sizeof(std::remove_all_extents_t <decltype(T::m)>))            \
    }

// Helpers for pass authors: push constants from a trivially copyable struct.
template <class T> std::vector<uint8_t> push_bytes(const T& value) {
    static_assert(sizeof(T) <= 128, "push constants are limited to 128 bytes");
    const auto* p = reinterpret_cast<const uint8_t*>(&value);
    return std::vector<uint8_t>(p, p + sizeof(T));
}

// The extent the compiler gives image `id` (mip 0), following its SizeSpec chain to an
// absolute size by the rule of scaled(). A zero ratio, a chain through a non-image and a
// size that depends on itself are errors (fail_config) naming the image, the same that
// compile() reports.
Extent extent_of(const Graph& g, ResourceId id);
// The same for every resource at once (buffers get {0, 0}), each chain walked once.
std::vector<Extent> image_extents(const Graph& g);

} // namespace ag::graph
