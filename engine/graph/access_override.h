#pragma once
// Tests only: while an AccessOverride lives, access_for() (the compiler's usage -> stage /
// access / layout table, plan.h) passes each entry through `mutate` first. A mutated table
// gives plans whose barriers and declared layouts agree with it; the hazard verifier keeps
// its own statement of what each usage requires, so it must still object
// (Verifier.ObjectsToAMutatedCompilerAccessTable). Not thread-safe; one at a time.
#include "engine/graph/plan.h"

#include <functional>

namespace ag::graph {

class AccessOverride {
  public:
    explicit AccessOverride(std::function<void(Usage, PassKind, Access&)> mutate);
    ~AccessOverride();
    AccessOverride(const AccessOverride&) = delete;
    AccessOverride& operator=(const AccessOverride&) = delete;
};

} // namespace ag::graph
