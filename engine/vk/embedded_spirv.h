#pragma once
// SPIR-V compiled at build time and linked into the library, so a host's first frame does
// not wait for glslang. The table holds every shader permutation (file or generated source,
// with its defines) that the shipped graphs' plans use; samples/spirv_table writes it by
// planning each graph-configs/*.json (no device) and compiling what the plans name.
// Entries are found by the ShaderCompiler's cache key (a hash of the name, defines, source,
// every include and the glslang version), so an edited shader, a user shader or a changed
// include simply misses and is compiled at run time.
#include <cstdint>
#include <span>

namespace ag::vk::embedded {

struct Module {
    uint64_t key;          // ShaderCompiler's cache key
    const uint32_t* words; // the SPIR-V
    uint32_t count;        // in words
};

// The linked table, sorted by key: the generated one in the library, an empty one in the
// tool that generates it.
std::span<const Module> modules();

// The module of `key`, or null.
const Module* find(uint64_t key);

} // namespace ag::vk::embedded
