#pragma once
// The whole-graph section of afterglow-bench (whole_graph.cpp).
#include "engine/pipeline.h"
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"

#include <ostream>
#include <string>

namespace ag::bench {

// config_dir: where default.json and lecture.json are. quick: one size and small growth
// sizes only (a smoke run).
void whole_graph_section(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& csv_path,
                         const std::string& config_dir, int runs, bool quick);

// Chains of 100 .. 10,000 gamma nodes at 64x64: build, compile, pipelines (no shader
// cache) and the first frame, each timed once (afterglow-bench --long-chain).
void long_chains(vk::Context& ctx, std::ostream* csv);

// Warm start to the first frame of graph `def` at w x h (its rows go to csv when given), and
// the executor's setup split with one pipeline thread and with the default pool
// (afterglow-bench --warm-start).
void warm_start(vk::Context& ctx, vk::ShaderCompiler& shaders, const config::GraphConfig& def,
                uint32_t w, uint32_t h, std::ostream* csv);

// lecture.json at w x h beside the copy pass, round-robin: single-frame (ssao and ssr
// temporal off), temporal (as shipped) and temporal with the depth of field's composite
// tile skip and fxaa's luma tile; steady and first-frame copies, every pass of each, and the first
// frame on its own from a cold and a warm shader cache (afterglow-bench --lecture).
void lecture_budget(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& config_dir,
                    uint32_t w, uint32_t h, int runs);

// One graph (fused) beside the copy pass at w x h on the synthetic frame with depth (on_demo:
// on the demo scene's G-buffer): every pass's median time, costliest first, in ms and copies
// (afterglow-bench --profile G.json [--profile-demo]).
void profile_graph(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& graph_path,
                   uint32_t w, uint32_t h, int runs, bool on_demo);

// The whole-graph section's frame with depth and normals, and its scene description (a
// 50 mm f/2.8 camera focused at 3 m), for the other sections.
FrameInputs bench_frame_with_depth(uint32_t w, uint32_t h);
config::SceneInfo bench_scene_for(uint32_t w, uint32_t h, bool depth);

// The colour-LUT bake beside the exact chains (rows_lut_bake.cpp, afterglow-bench --lut-bake).
void lut_bake_section(vk::Context& ctx, vk::ShaderCompiler& shaders, const std::string& config_dir,
                      uint32_t w, uint32_t h, int runs);

} // namespace ag::bench
