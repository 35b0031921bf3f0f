#include "samples/viewer/graph_edits.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/base/scene_slots.h"
#include "engine/nodes/registry.h"

#include <algorithm>
#include <set>
#include <sstream>

namespace viewer::edits {

using ag::config::GraphConfig;
using ag::config::NodeDesc;

namespace {

NodeDesc& node(GraphConfig& c, const std::string& id) {
    for (NodeDesc& n : c.nodes)
        if (n.id == id) return n;
    ag::fail_config("the graph has no node " + id);
}

std::string* input(NodeDesc& n, const std::string& slot) {
    for (auto& [s, ref] : n.inputs)
        if (s == slot) return &ref;
    return nullptr;
}

// Every reference to `from` (node inputs but `except`'s, graph outputs) now names `to`.
void redirect(GraphConfig& c, const std::string& from, const std::string& to,
              const std::string& except) {
    for (NodeDesc& n : c.nodes)
        if (n.id != except)
            for (auto& [slot, ref] : n.inputs)
                if (ref == from) ref = to;
    for (auto& [name, ref] : c.outputs)
        if (ref == from) ref = to;
}

size_t index_of(const GraphConfig& c, const std::string& id) {
    for (size_t i = 0; i < c.nodes.size(); ++i)
        if (c.nodes[i].id == id) return i;
    ag::fail_config("the graph has no node " + id);
}

// The one node reading `id`'s colour in its own colour slot.
std::string reader_of(GraphConfig& c, const std::string& id) {
    std::string found;
    for (NodeDesc& n : c.nodes)
        if (const std::string* r = input(n, "color"); r && *r == id + ".color") {
            if (!found.empty()) ag::fail_config(id + ": its colour feeds two nodes, not a chain");
            found = n.id;
        }
    return found;
}

} // namespace

std::string colour_feed(const GraphConfig& c, const std::string& id) {
    for (const NodeDesc& n : c.nodes)
        if (n.id == id)
            for (const auto& [slot, ref] : n.inputs)
                if (slot == "color")
                    return ref.rfind("scene.", 0) == 0 ? "" : ref.substr(0, ref.find('.'));
    ag::fail_config(id + ": no such node with a colour input");
}

std::string insert_node(GraphConfig& c, const std::string& type, const std::string& after) {
    const ag::nodes::NodeType* t = ag::nodes::builtin_nodes().find(type);
    if (!t) ag::fail_config("no node type " + type);
    if (t->inputs.empty() || t->inputs.front().name != "color")
        ag::fail_config(type + " has no colour input to put in a chain");
    std::string id = type;
    for (int k = 2;
         std::any_of(c.nodes.begin(), c.nodes.end(), [&](const NodeDesc& n) { return n.id == id; });
         ++k)
        id = type + std::to_string(k);
    const std::string src = after.empty() ? "scene.color" : after + ".color";
    if (!after.empty()) node(c, after); // exists
    NodeDesc n;
    n.id = id;
    n.type = type;
    n.inputs.emplace_back("color", src);
    for (size_t i = 1; i < t->inputs.size(); ++i)
        if (t->inputs[i].required && ag::find_scene_slot(t->inputs[i].name))
            n.inputs.emplace_back(t->inputs[i].name, "scene." + t->inputs[i].name);
    // Readers of the colour slot only: a depth or normal input stays on the scene.
    for (NodeDesc& m : c.nodes)
        if (std::string* r = input(m, "color"); r && *r == src) *r = id + ".color";
    for (auto& [name, ref] : c.outputs)
        if (ref == src) ref = id + ".color";
    const size_t at = after.empty() ? 0 : index_of(c, after) + 1;
    c.nodes.insert(c.nodes.begin() + long(at), std::move(n));
    return id;
}

void remove_node(GraphConfig& c, const std::string& id) {
    NodeDesc& n = node(c, id);
    const std::string* src = input(n, "color");
    if (!src) ag::fail_config(id + " has no colour input to pass on");
    const std::string from = *src;
    for (const NodeDesc& m : c.nodes)
        for (const auto& [slot, ref] : m.inputs)
            if (ref.rfind(id + ".", 0) == 0 && ref != id + ".color")
                ag::fail_config(m.id + " reads " + ref + ": rewire it before removing " + id);
    redirect(c, id + ".color", from, id);
    c.nodes.erase(c.nodes.begin() + long(index_of(c, id)));
}

void move_up(GraphConfig& c, const std::string& id) {
    std::string* mine = input(node(c, id), "color");
    if (!mine || mine->rfind("scene.", 0) == 0 || mine->find('.') == std::string::npos ||
        mine->substr(mine->find('.')) != ".color")
        ag::fail_config(id + " is first in its chain");
    const std::string prev = mine->substr(0, mine->find('.'));
    if (reader_of(c, prev) != id) ag::fail_config(prev + ": its colour feeds two nodes");
    std::string* theirs = input(node(c, prev), "color");
    if (!theirs) ag::fail_config(prev + " has no colour input");
    // X -> prev -> id -> readers   becomes   X -> id -> prev -> readers.
    redirect(c, id + ".color", prev + ".color", id);
    *input(node(c, id), "color") = *input(node(c, prev), "color");
    *input(node(c, prev), "color") = id + ".color";
    std::swap(c.nodes[index_of(c, id)], c.nodes[index_of(c, prev)]);
}

void move_down(GraphConfig& c, const std::string& id) {
    const std::string next = reader_of(c, id);
    if (next.empty()) ag::fail_config(id + " is last in its chain");
    move_up(c, next);
}

void rewire(GraphConfig& c, const std::string& id, const std::string& slot,
            const std::string& ref) {
    NodeDesc& n = node(c, id);
    if (std::string* r = input(n, slot))
        *r = ref;
    else
        n.inputs.emplace_back(slot, ref);
}

std::function<void(GraphConfig&)> parse_edit(const std::string& text) {
    std::istringstream in(text);
    std::string op, a, b, c, extra;
    in >> op >> a >> b >> c >> extra;
    const auto bad = [&]() -> std::function<void(GraphConfig&)> {
        ag::fail_config("--edit " + ag::config::echo(text) +
                        ": expected insert TYPE after|before ID, insert TYPE first, remove ID, "
                        "up ID, down ID or rewire ID.SLOT REF");
    };
    if (!extra.empty() || a.empty()) return bad();
    if (op == "insert" && b == "first" && c.empty())
        return [a](GraphConfig& g) { insert_node(g, a, ""); };
    if (op == "insert" && b == "after" && !c.empty())
        return [a, c](GraphConfig& g) { insert_node(g, a, c); };
    if (op == "insert" && b == "before" && !c.empty())
        return [a, c](GraphConfig& g) { insert_node(g, a, colour_feed(g, c)); };
    if (!b.empty() && op != "rewire") return bad();
    if (op == "remove") return [a](GraphConfig& g) { remove_node(g, a); };
    if (op == "up") return [a](GraphConfig& g) { move_up(g, a); };
    if (op == "down") return [a](GraphConfig& g) { move_down(g, a); };
    if (op == "rewire" && !b.empty() && c.empty() && a.find('.') != std::string::npos)
        return [a, b](GraphConfig& g) {
            rewire(g, a.substr(0, a.find('.')), a.substr(a.find('.') + 1), b);
        };
    return bad();
}

std::set<std::string> downstream(const GraphConfig& c, const std::string& id) {
    std::set<std::string> out = {id};
    for (bool grew = true; grew;) {
        grew = false;
        for (const NodeDesc& n : c.nodes)
            for (const auto& [slot, ref] : n.inputs)
                if (!out.count(n.id) && out.count(ref.substr(0, ref.find('.')))) {
                    out.insert(n.id);
                    grew = true;
                }
    }
    return out;
}

std::vector<std::string> sources(const GraphConfig& c, const std::string& id) {
    const std::set<std::string> below = downstream(c, id);
    std::vector<std::string> out;
    for (const ag::SceneSlot& s : ag::kSceneSlots)
        out.push_back("scene." + std::string(s.name));
    for (const NodeDesc& n : c.nodes)
        if (!below.count(n.id))
            if (const ag::nodes::NodeType* t = ag::nodes::builtin_nodes().find(n.type))
                for (const ag::nodes::SlotSpec& s : t->outputs)
                    out.push_back(n.id + "." + s.name);
    return out;
}

} // namespace viewer::edits
