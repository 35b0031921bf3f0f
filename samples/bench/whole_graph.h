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

} // namespace ag::bench
