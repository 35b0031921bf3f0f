#pragma once
// The colour-LUT bake's measure on a device (CompileOptions::lut_bake_measure): a
// candidate run is compiled twice into a small graph over the probe (engine/graph/
// lut_bake.h), exact and baked, both run, and their outputs compared in 8-bit codes.
#include "engine/graph/compiler.h"
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"

namespace ag::graph {

// A probe that fails (no runtime shader compiler, a memory budget) measures an infinite
// error: the chain stays exact. Results are kept per process by device, the run's bodies, defines,
// parameters and size, so a graph rebuilt with the same colour chain measures it once. `ctx` and
// `shaders` must outlive the function.
std::function<std::pair<double, double>(const std::vector<Pass>&, uint32_t)>
lut_bake_measure(vk::Context& ctx, vk::ShaderCompiler& shaders);

} // namespace ag::graph
