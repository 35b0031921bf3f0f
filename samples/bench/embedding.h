#pragma once
// The embedding section of afterglow-bench (embedding.cpp): the recorded path against the
// CPU-image path, and the CLI's sequence throughput against the GPU-only frame time.
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"

#include <string>

namespace ag::bench {

// Measures at width x height (1920x1080 for the report) with `runs` rounds and rewrites the
// section between its markers in md_path (appended when absent; nothing written when empty).
// cli: the afterglow binary for the sequence rows (skipped when it does not exist).
void embedding_section(vk::Context& ctx, vk::ShaderCompiler& shaders, uint32_t width,
                       uint32_t height, int runs, const std::string& cli,
                       const std::string& md_path);

} // namespace ag::bench
