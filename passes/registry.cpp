// The node registry: each effect's pass file provides one NodeType; this list is where
// they are registered by name. (An explicit list, not static registrars: a static library
// drops object files nothing refers to.)
#include "passes/node.h"

namespace ag::nodes {

NodeType exposure_node();
NodeType tonemap_node();
NodeType gamma_node();

const char* param_type_name(ParamType t) {
    switch (t) {
    case ParamType::Number:
        return "number";
    case ParamType::Integer:
        return "integer";
    case ParamType::Boolean:
        return "boolean";
    case ParamType::Enum:
        return "enum";
    case ParamType::String:
        return "string";
    case ParamType::Path:
        return "path";
    }
    return "?";
}

const std::vector<NodeType>& node_types() {
    static const std::vector<NodeType> types = {exposure_node(), tonemap_node(), gamma_node()};
    return types;
}

const NodeType* find_node_type(const std::string& name) {
    for (const NodeType& t : node_types())
        if (t.name == name) return &t;
    return nullptr;
}

const ParamSpec* NodeType::param(const std::string& n) const {
    for (const ParamSpec& p : params)
        if (p.name == n) return &p;
    return nullptr;
}

graph::ResourceId BuildContext::image_like(const std::string& name, graph::ResourceId like,
                                           graph::Format format, uint32_t num, uint32_t den) {
    graph::ImageDesc d;
    d.format = format;
    d.size = graph::SizeSpec::like(like, num, den);
    return graph.create_image(id + "." + name, d);
}

graph::PassId BuildContext::add_pass(graph::ComputePass pass, const std::string& suffix) {
    pass.name = suffix.empty() ? id : id + "." + suffix;
    return graph.add_pass(std::move(pass));
}

graph::ResourceId BuildContext::pointwise(const std::string& shader, graph::ResourceId src,
                                          std::vector<std::string> defines,
                                          std::vector<uint8_t> push, graph::Format out_format) {
    const graph::ResourceId out = image_like("color", src, out_format);
    graph::ComputePass p;
    p.shader = shader;
    p.defines = std::move(defines);
    p.uses = {{src, graph::Usage::StorageRead}, {out, graph::Usage::StorageWrite}};
    p.push_constants = std::move(push);
    p.dispatch.cover = out;
    add_pass(std::move(p));
    return out;
}

} // namespace ag::nodes
