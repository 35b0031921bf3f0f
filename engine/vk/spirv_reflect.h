#pragma once
// What a compiled shader declares at its interface, by name: its descriptors, its
// push-constant block's members and its workgroup size. Read with SPIRV-Cross's C API
// (github.com/KhronosGroup/SPIRV-Cross, spirv_cross_c.h) from the SPIR-V words, which come
// from a disk cache, so glslang's own reflection is not there on a cache hit. Pure SPIR-V:
// matching against a pass is engine/graph/spirv_interface.h.
#include <cstdint>
#include <string>
#include <vector>

namespace ag::vk {

enum class BindingKind { StorageImage, SampledImage, UniformBuffer, StorageBuffer, Other };
const char* binding_kind_name(BindingKind k);

// A storage image or buffer as the shader qualifies it: readonly (NonWritable), writeonly
// (NonReadable) or neither.
enum class Access { ReadWrite, ReadOnly, WriteOnly };
const char* access_name(Access a);

enum class Scalar { Float, Int, Uint, Other };
const char* scalar_name(Scalar s);

// One member of an explicitly laid out block: `count` scalars of `scalar` (a vec2 and a
// float[2] are both 2 floats), from `offset`.
struct BlockMember {
    std::string name;
    uint32_t offset = 0, bytes = 0;
    Scalar scalar = Scalar::Other;
    uint32_t count = 0;
};

struct ShaderBinding {
    uint32_t set = 0, binding = 0;
    BindingKind kind = BindingKind::Other;
    Access access = Access::ReadWrite;
    uint32_t image_format = 0; // SPIR-V Image Format of a storage image (0: Unknown)
    // The variable's name; a block declared without an instance name goes by its block's.
    std::string name;
};

struct ShaderInterface {
    std::vector<ShaderBinding> bindings;
    bool has_push_constants = false;
    uint32_t push_constant_bytes = 0; // end of the block's last member (Offset + size)
    std::vector<BlockMember> push_members;
    bool compute = false; // a GLCompute entry point
    uint32_t local_size[3] = {0, 0, 0};
};

// Throws ag::Error (Runtime) naming `name` when the words are not a valid module (SPIRV-Tools'
// validator, Vulkan 1.3 rules: a bad header, a truncated or malformed instruction).
ShaderInterface reflect_spirv(const std::vector<uint32_t>& words, const std::string& name);

} // namespace ag::vk
