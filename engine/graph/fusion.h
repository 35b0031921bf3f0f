#pragma once
// Fusion of pointwise chains: the compiler phase between culling and lifetimes.
//
// A chain is a run of passes that declare a pointwise body (Pass::pointwise) where
// each member's colour in is the previous member's colour out, all of one extent, and
// every intermediate image is read by the next member only (no other step, not an output,
// not a history). Each maximal chain of two or more becomes one generated compute pass:
// load once, call every body in order, store once. Its intermediates are never written,
// so they get no memory; the members leave the plan's steps (Plan::fused lists them).
//
// A body named "head_<name>" is a gather (chromatic aberration): its function is
// vec4 AG_PW_FN(ivec2 p, ivec2 size, AG_PW_PARAMS prm) and reads the source `ag_pw_src`
// itself (a storage image, or a sampler2D when its first use is Sampled), so it may only
// begin a chain.
#include "engine/graph/compiler.h"
#include "engine/graph/plan.h"

#include <string>
#include <vector>

namespace ag::graph {

// The members' parameters, each at a 16-byte aligned offset, go in push constants when
// they fit this (Vulkan's guaranteed minimum, lavapipe's limit); a longer chain reads them
// from a storage buffer of the same std430 layout (FusedGroup::params), so the budget no
// longer splits a chain.
constexpr size_t kMaxFusedPushBytes = 128;
// A chain's parameters beyond this stop it (far beyond any real chain; a bound on the
// buffer the executor uploads each frame).
constexpr size_t kMaxFusedParamBytes = 16384;

// Stages in one fused kernel at most: lavapipe's compile of a kernel grows faster than its
// length (Mesa 22.3: a 400-stage kernel took minutes), so a longer chain becomes several
// kernels, each of this length but the last; those of the same bodies are one text, one
// compile and one pipeline. Each kernel still loads and stores once.
constexpr size_t kMaxFusedStages = 16;

// `plan` has its graph, steps and culled passes; `extents` are the graph's image sizes.
// Appends the generated passes to plan.graph, rewrites plan.steps, fills plan.fused; with
// options.lut_bake, bakes the chains' pure colour runs (engine/graph/lut_bake.h).
void fuse_pointwise(Plan& plan, const std::vector<Extent>& extents,
                    const CompileOptions& options = {});

// Member k's body in a generated kernel: its defines, the AG_PW_* names of stage k, its own
// reads' bindings from `binding` on (advanced), the include, and the #undefs.
std::string stage_source(const Pass& p, size_t k, uint32_t& binding);
// The parameter block of a generated kernel: stage k's struct at offsets[k] for each of
// `stages`, in push constants or, with `params_binding` >= 0, a uniform buffer there.
std::string param_block(const std::vector<size_t>& stages, const std::vector<size_t>& offsets,
                        int params_binding);

// The GLSL of the fused kernel for `members` (in chain order) of `g`; `push_offsets` are
// each member's offset in the fused parameter block, which is the push constants, or with
// `params_binding` >= 0 a readonly storage buffer at that binding. Exposed for tests and
// plan dumps. `bakes` replace their members' calls by a look-up of their LUTs, bound after
// the members' own reads.
std::string fused_source(const Graph& g, const std::vector<PassId>& members,
                         const std::vector<size_t>& push_offsets, int params_binding = -1,
                         const std::vector<LutBake>& bakes = {});

} // namespace ag::graph
