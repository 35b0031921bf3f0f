#pragma once
// What a compiled shader declares at its interface, read from the SPIR-V words themselves
// (the SPIR-V specification's binary layout, section 2.3): SPIR-V comes from a disk cache,
// so glslang's reflection is not there on a cache hit. Only what the executor binds is
// read: descriptor bindings, the push-constant block's size and the compute workgroup size.
#include "engine/graph/graph.h"

#include <cstdint>
#include <string>
#include <vector>

namespace ag::vk {

enum class BindingKind { StorageImage, SampledImage, UniformBuffer, StorageBuffer, Other };
const char* binding_kind_name(BindingKind k);

struct ShaderBinding {
    uint32_t set = 0, binding = 0;
    BindingKind kind = BindingKind::Other;
    uint32_t image_format = 0; // SPIR-V Image Format of a storage image (0: Unknown)
    std::string name;          // OpName of the variable, if any
};

struct ShaderInterface {
    std::vector<ShaderBinding> bindings;
    bool has_push_constants = false;
    uint32_t push_constant_bytes = 0; // end of the block's last member (Offset + size)
    bool compute = false;             // has a GLCompute entry point
    uint32_t local_size[3] = {0, 0, 0};
};

// Throws ag::Error (Runtime) naming `name` when the words are not a well-formed module: a
// bad header, an instruction that runs past the end, an operand missing. Never reads past
// the words given.
ShaderInterface reflect_spirv(const std::vector<uint32_t>& words, const std::string& name);

// The GLSL layout qualifier of a SPIR-V Image Format ("rgba16f"), or "format #<n>".
std::string spirv_format_name(uint32_t format);

// Compares a stage of `pass` with what the executor binds (ag::Error, Runtime like a shader
// that does not compile, naming the
// pass, `shader` and the binding, both sides): every descriptor the shader declares in set
// 0 is a use of the pass of the same kind at that binding, a storage image has the format
// of the resource bound, the push-constant block fits in the bytes pushed (the executor
// pushes exactly pass.push_constants.size() bytes, no padding; more bytes than the block is
// allowed), and a compute shader's workgroup tiles the dispatch's cover tile (local_x and
// local_y whole multiples of local_size x and y, z = 1: an invocation may do several texels,
// as bloom's first level does 2x2).
void check_shader_interface(const graph::Graph& g, const graph::Pass& pass,
                            const std::string& shader, const ShaderInterface& s);

} // namespace ag::vk
