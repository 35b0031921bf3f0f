#pragma once
// The whole-graph section of afterglow-bench (whole_graph.cpp).
#include "engine/pipeline.h"
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"

#include <string>

namespace ag::bench {

// config_dir: where default.json and lecture.json are. quick: one size and small growth
// sizes only (a smoke run).
void whole_graph_section(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& csv_path,
                         const std::string& config_dir, int runs, bool quick);

// One graph (fused) beside the copy pass at w x h on the synthetic frame with depth: every
// pass's median time, costliest first, in ms and copies (afterglow-bench --profile G.json).
void profile_graph(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& graph_path,
                   uint32_t w, uint32_t h, int runs);

} // namespace ag::bench
