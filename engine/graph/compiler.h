#pragma once
// Graph → Plan: validation, topological order (Kahn), culling from the outputs, fusion of
// pointwise chains, lifetimes,
// aliasing of transient images with disjoint lifetimes, and barrier placement (sync2).
#include "engine/graph/plan.h"

#include <functional>
#include <utility>

namespace ag::graph {

struct CompileOptions {
    bool aliasing = true;
    // Host images at the boundary: their first and last barriers go from / to these states.
    std::vector<HostBoundary> host;
    bool fusion = true; // fuse chains of pointwise passes into one kernel (--no-fusion)
    // Bake runs of pure colour members of a fused chain into a 3D LUT (--lut-bake), where
    // `lut_bake_measure` (the candidate's member passes and lattice size → its error against
    // the exact chain in 8-bit codes: max, mean) finds at most 1 code; without a measure (no
    // device: `afterglow plan`) nothing bakes. Pipeline measures on its device.
    // engine/graph/lut_bake.h. Off by default: on llvmpipe a baked chain is slower than the
    // exact one (docs/performance.md, "The colour-LUT bake"), and the probe adds ~0.1 s to
    // every pipeline's creation.
    bool lut_bake = false;
    std::function<std::pair<double, double>(const std::vector<Pass>&, uint32_t)> lut_bake_measure;
    // The usage -> stage / access / layout table barriers are placed from; empty: access_for()
    // (plan.h). Tests give a wrong one to prove the hazard verifier keeps its own statement
    // of what each usage requires (Verifier.ObjectsToAMutatedCompilerAccessTable).
    std::function<Access(Usage, PassKind)> access_table;
};

// Throws ag::Error (Config) with a message naming the passes and resources involved.
Plan compile(const Graph& graph, const CompileOptions& options = {});

} // namespace ag::graph
