#pragma once
// A set of node types by name: what a graph config may instantiate. The config layer
// validates and builds against the registry it is given; the node layer (passes/) fills
// the built-in one. A host may build its own registry (the built-in types plus its own).
#include "engine/nodes/node.h"

#include <string>
#include <vector>

namespace ag::nodes {

class Registry {
  public:
    Registry() = default;
    // Throws ag::Error (Runtime) on a duplicate or empty name: a table error.
    explicit Registry(std::vector<NodeType> types);
    void add(NodeType type);

    const NodeType* find(const std::string& name) const;
    const std::vector<NodeType>& types() const { return types_; } // in documentation order
    std::vector<std::string> names() const;

  private:
    std::vector<NodeType> types_;
};

// The built-in node types (passes/registry.cpp). The core only declares it: the node layer
// defines it, and only the layers above the nodes (config defaults, tools) call it.
const Registry& builtin_nodes();

} // namespace ag::nodes
