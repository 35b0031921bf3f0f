// The tool that writes the built-in SPIR-V table links the library without it: this empty
// table stands in, so every module it needs is compiled by glslang.
#include "engine/vk/embedded_spirv.h"

namespace ag::vk::embedded {

std::span<const Module> modules() {
    return {};
}

} // namespace ag::vk::embedded
