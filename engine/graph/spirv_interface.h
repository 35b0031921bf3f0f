#pragma once
// A pass's uses bound to its shaders' variables by name, and checked against what the
// shaders declare (engine/vk/spirv_reflect.h): kind, storage-image format, readonly /
// writeonly, the push-constant block's members and the workgroup against the dispatch.
#include "engine/graph/graph.h"
#include "engine/vk/spirv_reflect.h"

#include <cstdint>
#include <string>
#include <vector>

namespace ag::graph {

constexpr uint32_t kNoBinding = ~0u;

// One compiled stage of a pass: its file (or generated name) and what it declares.
struct StageInterface {
    std::string shader;
    vk::ShaderInterface iface;
};

// The GLSL layout qualifier of a SPIR-V Image Format ("rgba16f"), or "format #<n>".
std::string spirv_format_name(uint32_t format);

// The defines a pass's shaders are compiled with: its own, then the storage format of each
// image use, AG_FMT_<name> of a named use (the GLSL variable), AG_FMT_<i> of a pass bound by
// position. The executor and the build's SPIR-V table (samples/spirv_table) both use it.
std::vector<std::string> shader_defines(const Graph& g, const Pass& pass);

// The binding number of each of pass.uses (kNoBinding for a use that takes no descriptor),
// taken from the stages' SPIR-V: a use with a Use::binding name binds the variable of that
// name; a pass whose uses carry no names binds uses[i] at binding i (passes not yet named).
// Throws ag::Error (Runtime, like a shader that does not compile) naming the pass, the
// shader, the binding or member and both sides when: a descriptor of set 0 has no use or a
// use of another kind; a use names a variable no stage declares; a storage image's format or
// access (readonly for StorageRead, writeonly for StorageWrite) differs from the use; the
// push-constant block is larger than the bytes pushed (more is allowed: tail padding), or,
// where the pass gives push_members, a member differs by name, offset or type; a compute
// shader's workgroup does not tile the dispatch's cover tile (local_x, local_y whole
// multiples of local_size x and y, z = 1).
std::vector<uint32_t> bind_shader_interface(const Graph& g, const Pass& pass,
                                            const std::vector<StageInterface>& stages);

} // namespace ag::graph
