#include "engine/nodes/registry.h"

#include "engine/base/error.h"

namespace ag::nodes {

Registry::Registry(std::vector<NodeType> types) {
    for (NodeType& t : types)
        add(std::move(t));
}

void Registry::add(NodeType type) {
    if (type.name.empty()) fail_runtime("node registry: a node type without a name");
    if (find(type.name)) fail_runtime("node registry: two node types named '" + type.name + "'");
    types_.push_back(std::move(type));
}

const NodeType* Registry::find(const std::string& name) const {
    for (const NodeType& t : types_)
        if (t.name == name) return &t;
    return nullptr;
}

std::vector<std::string> Registry::names() const {
    std::vector<std::string> out;
    for (const NodeType& t : types_)
        out.push_back(t.name);
    return out;
}

} // namespace ag::nodes
