#pragma once
// Graph configs (JSON, version 1.0): loading (config.cpp), validation against a node registry
// (config_check.cpp), and overrides (overrides.cpp); the generated schema and docs are
// generators.h. Every error names the file and the JSON pointer (line:column for syntax).
#include "engine/nodes/registry.h"

#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace ag::config {

// The graph inputs a scene can provide, scene.<slot>: the names of kSceneSlots
// (engine/base/scene_slots.h).
const std::vector<std::string>& scene_slots();

struct NodeDesc {
    std::string id;
    std::string type;
    std::vector<std::pair<std::string, std::string>> inputs;  // slot → "pass.slot" | "scene.slot"
    nlohmann::json params = nlohmann::json::object();         // validated, defaults filled in
    nlohmann::json written_params = nlohmann::json::object(); // as the file wrote them
    bool enabled = true;
    bool optional = false;
    std::string comment; // free text, kept for the round trip
    std::string pointer; // "/passes/3"
};

struct GraphConfig {
    std::string path; // for messages
    std::string dir;  // relative paths in params resolve against it
    std::string schema;
    std::string version = "1.0";
    std::string description;
    std::vector<NodeDesc> nodes;                              // in file order
    std::vector<std::pair<std::string, std::string>> outputs; // in file order
    // The node types it was checked against (parse); the graph builder instantiates from
    // the same. Null: the built-in ones.
    const nodes::Registry* types = nullptr;

    const NodeDesc* find(const std::string& id) const;

  private:
    mutable std::unordered_map<std::string, size_t> index_; // id -> nodes[i], built by find
};

// Throw ag::Error (Config) on any problem. `types` must outlive the config.
GraphConfig load_file(const std::string& path,
                      const nodes::Registry& types = nodes::builtin_nodes());
GraphConfig parse(const std::string& text, const std::string& path,
                  const nodes::Registry& types = nodes::builtin_nodes());
// The registry a config was checked against.
const nodes::Registry& registry_of(const GraphConfig& config);
// "pass.param=value": value is JSON (number, true/false, "string") or a bare word.
void apply_override(GraphConfig& config, const std::string& assignment);
// Nodes in dependency order; throws naming the passes of a cycle.
std::vector<const NodeDesc*> dependency_order(const GraphConfig& config);
// The config as JSON again, keys in the file's order (load → dump → load gives the same
// graph; JSON comments are not kept, "description" and "comment" are).
nlohmann::ordered_json to_json(const GraphConfig& config);

// "did you mean" helper: the candidates closest to `word` by edit distance.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

} // namespace ag::config
