#pragma once
// Config → render graph: instantiates every node through the registry, wires references,
// bypasses disabled nodes and optional nodes whose inputs the scene lacks.
#include "engine/config/config.h"
#include "engine/graph/graph.h"
#include "engine/nodes/node.h"

#include <optional>
#include <set>
#include <string>
#include <vector>

namespace ag::config {

struct SceneInfo {
    uint32_t width = 0, height = 0;
    std::set<std::string> slots = {"color"}; // which scene.<slot> inputs exist (images)
    // A scene to render instead: the builder adds its G-buffer pass (id "scene") for the
    // slots the graph reads. Not owned; must outlive the build.
    const scene::Scene* scene = nullptr;
    std::optional<scene::Camera> camera; // the frame's camera (from the scene or a file)
};

struct BuiltGraph {
    graph::Graph graph;
    std::vector<std::pair<std::string, graph::ResourceId>> outputs; // config output name → image
    std::vector<std::string> notes;             // bypassed nodes and why, for plans and logs
    std::vector<nodes::ConstantData> constants; // node-supplied inputs (LUTs, tables)
};

// The imported resource names the executor uploads into.
std::string scene_resource(const std::string& slot); // "scene.color" ...

BuiltGraph build_graph(const GraphConfig& config, const SceneInfo& scene);

} // namespace ag::config
