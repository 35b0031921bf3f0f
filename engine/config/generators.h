#pragma once
// Generated from a node registry's tables; the built-in one is committed as
// graph-configs/schema/graph.schema.json and docs/passes.md (scripts/gen-docs.sh; tests
// fail when the committed files are stale).
#include "engine/nodes/registry.h"

#include <string>

namespace ag::config {

// The JSON Schema (draft-07) of the format, one if/then branch per node type.
std::string json_schema_text(const nodes::Registry& types = nodes::builtin_nodes());
// The pass reference in Markdown.
std::string passes_markdown(const nodes::Registry& types = nodes::builtin_nodes());

} // namespace ag::config
