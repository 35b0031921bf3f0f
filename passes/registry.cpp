// The built-in node types: each effect's pass file defines one `NodeType <name>_node()`,
// which the build finds (CMakeLists.txt writes afterglow_generated/node_types.inc), so a new
// node is registered by its own file. (Not static registrars: a static library drops object
// files nothing refers to.)
#include "engine/nodes/registry.h"

#include <algorithm>
#include <iterator>

#define AG_NODE_TYPE(f) NodeType f();
namespace ag::nodes {
#include "afterglow_generated/node_types.inc"
} // namespace ag::nodes
#undef AG_NODE_TYPE

namespace ag::nodes {

namespace {

// Documentation order: the lecture's pipeline order. A node type not listed follows these,
// by name.
constexpr const char* kDocumentationOrder[] = {
    "gbuffer",    "ssao",           "ssr",
    "fog",        "light_shafts",   "taa",
    "exposure",   "depth_of_field", "motion_blur",
    "bloom",      "glow",           "lens_flare",
    "tonemap",    "vignette",       "chromatic_aberration",
    "film_grain", "trail",          "color_grade",
    "ocio",       "gamma",          "fxaa",
    "sharpen"};

size_t documentation_rank(const std::string& name) {
    const auto* it =
        std::find(std::begin(kDocumentationOrder), std::end(kDocumentationOrder), name);
    return size_t(it - std::begin(kDocumentationOrder));
}

std::vector<NodeType> discovered_nodes() {
#define AG_NODE_TYPE(f) f(),
    std::vector<NodeType> types = {
#include "afterglow_generated/node_types.inc"
    };
#undef AG_NODE_TYPE
    std::stable_sort(types.begin(), types.end(), [](const NodeType& a, const NodeType& b) {
        const size_t ra = documentation_rank(a.name), rb = documentation_rank(b.name);
        return ra != rb ? ra < rb : a.name < b.name;
    });
    return types;
}

} // namespace

const Registry& builtin_nodes() {
    static const Registry registry(discovered_nodes());
    return registry;
}

} // namespace ag::nodes
