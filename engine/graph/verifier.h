#pragma once
// An independent replay of a compiled plan. It does not trust the compiler's state
// tracking: it enumerates every pair of conflicting accesses (RAW, WAR, WAW, and layout
// transitions) on each physical subresource and proves a barrier chain orders them, that
// every use sees the layout it declares, and that aliased resources never overlap.
// lavapipe serialises dispatches and validation 1.3.239 misses dispatch WAW, so this is the
// check that catches a missing barrier.
#include "engine/graph/plan.h"

#include <string>
#include <vector>

namespace ag::graph {

// Empty when the plan is hazard free; otherwise one line per problem.
std::vector<std::string> verify(const Plan& plan);

} // namespace ag::graph
