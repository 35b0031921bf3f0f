// Graph configs: the parser (JSON text → GraphConfig, every value checked against the node
// registry it is given), dependency order and the way back to JSON.
#include "engine/config/config.h"

#include "engine/base/scene_slots.h"
#include "engine/config/config_check.h"
#include "engine/io/read_capped.h"

#include <filesystem>
#include <map>
#include <queue>
#include <set>

namespace ag::config {

const std::vector<std::string>& scene_slots() {
    static const std::vector<std::string> slots = [] {
        std::vector<std::string> names;
        for (const SceneSlot& s : kSceneSlots)
            names.emplace_back(s.name);
        return names;
    }();
    return slots;
}

const nodes::Registry& registry_of(const GraphConfig& g) {
    return g.types ? *g.types : nodes::builtin_nodes();
}

const NodeDesc* GraphConfig::find(const std::string& id) const {
    // Indexed as nodes are appended (parse calls this once per pass), so loading n passes
    // costs O(n) instead of the O(n^2) of a scan each time: with unique ids (parse allows
    // no other) the index holds exactly nodes[0, index_.size()). Nodes removed, or replaced
    // so that a hit names another id, rebuild it once (ids are not renamed in place).
    const auto extend = [&] {
        for (size_t i = index_.size(); i < nodes.size(); ++i)
            index_.emplace(nodes[i].id, i);
    };
    if (index_.size() > nodes.size()) index_.clear();
    extend();
    auto it = index_.find(id);
    if (it != index_.end() && (it->second >= nodes.size() || nodes[it->second].id != id)) {
        index_.clear();
        extend();
        it = index_.find(id);
    }
    return it == index_.end() ? nullptr : &nodes[it->second];
}

namespace {

// Nodes in one graph at most: a 10,000-node chain builds and compiles in about a second;
// 100,000 took 24 s and 330 MB (issue 29), far past any real graph.
constexpr size_t kMaxPasses = 20000;

// A pass's "inputs": slots its type has, references as strings, every required one given.
void parse_inputs(const Ctx& c, const ojson& p, const std::string& ptr, const nodes::NodeType& type,
                  NodeDesc& n) {
    std::vector<std::string> slot_names;
    for (const nodes::SlotSpec& s : type.inputs)
        slot_names.push_back(s.name);
    if (p.contains("inputs")) {
        if (!p["inputs"].is_object())
            c.fail(ptr + "/inputs", "expected an object, got " + type_of(p["inputs"]));
        for (auto& [slot, ref] : p["inputs"].items()) {
            const std::string sp = ptr + "/inputs/" + escape_pointer(slot);
            if (std::find(slot_names.begin(), slot_names.end(), slot) == slot_names.end())
                c.fail(sp, n.type + " has no input slot " + quote_word(slot) +
                               nearest(slot, slot_names));
            if (!ref.is_string()) c.fail(sp, "expected a reference string, got " + type_of(ref));
            n.inputs.emplace_back(slot, ref.get<std::string>());
        }
    }
    for (const nodes::SlotSpec& s : type.inputs) {
        const bool given = std::any_of(n.inputs.begin(), n.inputs.end(),
                                       [&](auto& in) { return in.first == s.name; });
        if (s.required && !given)
            c.fail(ptr + "/inputs",
                   "pass '" + n.id + "' (" + n.type + ") needs input '" + s.name + "'");
    }
}

// A pass's "params": each checked against its spec; defaults filled in for the rest.
void parse_params(const Ctx& c, const ojson& p, const std::string& ptr, const nodes::NodeType& type,
                  NodeDesc& n) {
    std::vector<std::string> param_names;
    for (const nodes::ParamSpec& s : type.params)
        param_names.push_back(s.name);
    if (p.contains("params")) {
        if (!p["params"].is_object())
            c.fail(ptr + "/params", "expected an object, got " + type_of(p["params"]));
        for (auto& [k, v] : p["params"].items()) {
            const nodes::ParamSpec* spec = type.param(k);
            const std::string pp = ptr + "/params/" + escape_pointer(k);
            if (!spec)
                c.fail(pp, n.type + " has no parameter " + quote_word(k) + nearest(k, param_names));
            n.params[k] = check_param(c, *spec, json(v), pp);
            n.written_params[k] = n.params[k];
        }
    }
    for (const nodes::ParamSpec& s : type.params)
        if (!n.params.contains(s.name) && !s.default_value.is_null())
            n.params[s.name] = s.default_value;
}

} // namespace

GraphConfig parse(const std::string& text, const std::string& path, const nodes::Registry& types) {
    Ctx c{path, std::filesystem::path(path).parent_path().string()};
    const ojson root = parse_json(text, path);
    if (!root.is_object()) c.fail("", "expected an object, got " + type_of(root));
    check_keys(c, root, "", {"$schema", "version", "description", "passes", "outputs"});

    GraphConfig g;
    g.types = &types;
    g.path = path;
    g.dir = std::filesystem::path(path).parent_path().string();
    if (root.contains("$schema")) g.schema = string_field(c, root, "$schema", "");
    if (root.contains("description")) g.description = string_field(c, root, "description", "");
    if (!root.contains("version")) c.fail("/version", "missing; this format is version \"1.0\"");
    if (!root["version"].is_string() || root["version"] != "1.0")
        c.fail("/version", "unsupported version " + describe(root["version"]) +
                               " (supported: the string \"1.0\")");
    if (!root.contains("passes")) c.fail("/passes", "missing: a graph needs a list of passes");
    if (!root["passes"].is_array())
        c.fail("/passes", "expected an array, got " + type_of(root["passes"]));
    if (root["passes"].size() > kMaxPasses) // issue 29: build and compile stay within seconds
        c.fail("/passes", std::to_string(root["passes"].size()) + " passes; a graph has at most " +
                              std::to_string(kMaxPasses));

    const std::vector<std::string> type_names = types.names();

    for (size_t i = 0; i < root["passes"].size(); ++i) {
        const ojson& p = root["passes"][i];
        const std::string ptr = "/passes/" + std::to_string(i);
        if (!p.is_object()) c.fail(ptr, "expected an object, got " + type_of(p));
        check_keys(c, p, ptr, {"id", "type", "inputs", "params", "enabled", "optional", "comment"});
        NodeDesc n;
        n.pointer = ptr;
        n.id = string_field(c, p, "id", ptr);
        if (!valid_id(n.id))
            c.fail(ptr + "/id", quote_word(n.id) +
                                    " is not a valid id (a letter or '_', then letters, digits, "
                                    "'_' and '-')");
        if (n.id == "scene") c.fail(ptr + "/id", "'scene' is reserved for the graph's inputs");
        if (const NodeDesc* first = g.find(n.id))
            c.fail(ptr + "/id",
                   "duplicate id " + quote_word(n.id) + " (first used at " + first->pointer + ")");
        n.type = string_field(c, p, "type", ptr);
        const nodes::NodeType* t = types.find(n.type);
        if (!t)
            c.fail(ptr + "/type",
                   "unknown node type " + quote_word(n.type) + nearest(n.type, type_names));
        for (const char* flag : {"enabled", "optional"})
            if (p.contains(flag) && !p[flag].is_boolean())
                c.fail(ptr + "/" + flag, "expected a boolean, got " + type_of(p[flag]));
        n.enabled = p.value("enabled", true);
        n.optional = p.value("optional", false);
        if (p.contains("comment")) n.comment = string_field(c, p, "comment", ptr);

        parse_inputs(c, p, ptr, *t, n);
        parse_params(c, p, ptr, *t, n);
        g.nodes.push_back(std::move(n));
    }

    // References can point forward in the file, so check them once every id is known.
    for (const NodeDesc& n : g.nodes)
        for (auto& [slot, ref] : n.inputs)
            check_ref(c, g, types, ref, n.pointer + "/inputs/" + escape_pointer(slot));

    if (!root.contains("outputs"))
        c.fail("/outputs", "missing: name at least one output, e.g. {\"final\": \"out.color\"}");
    if (!root["outputs"].is_object() || root["outputs"].empty())
        c.fail("/outputs", "expected a non-empty object of name → reference, got " +
                               (root["outputs"].is_object() ? std::string("an empty object")
                                                            : type_of(root["outputs"])));
    for (auto& [name, ref] : root["outputs"].items()) {
        const std::string op = "/outputs/" + escape_pointer(name);
        if (name.empty()) c.fail(op, "an output needs a name");
        if (!ref.is_string()) c.fail(op, "expected a reference string, got " + type_of(ref));
        check_ref(c, g, types, ref, op);
        g.outputs.emplace_back(name, ref.get<std::string>());
    }
    dependency_order(g); // reports cycles now rather than at build time
    return g;
}

GraphConfig load_file(const std::string& path, const nodes::Registry& types) {
    return parse(read_file_capped(path, kMaxConfigBytes, "graph config", ErrorKind::Config), path,
                 types);
}

std::vector<const NodeDesc*> dependency_order(const GraphConfig& g) {
    const size_t n = g.nodes.size();
    std::map<std::string, size_t> index;
    for (size_t i = 0; i < n; ++i)
        index[g.nodes[i].id] = i;
    std::vector<std::set<size_t>> users(n), deps(n);
    std::vector<size_t> indegree(n, 0);
    for (size_t i = 0; i < n; ++i) {
        for (auto& [slot, ref] : g.nodes[i].inputs) {
            auto it = index.find(ref.substr(0, ref.find('.')));
            if (it != index.end()) deps[i].insert(it->second);
        }
        indegree[i] = deps[i].size();
        for (size_t d : deps[i])
            users[d].insert(i);
    }
    // Kahn's algorithm; among ready passes the earliest in the file goes first, so the
    // order is deterministic and follows the file where the data flow allows.
    std::priority_queue<size_t, std::vector<size_t>, std::greater<>> ready;
    for (size_t i = 0; i < n; ++i)
        if (!indegree[i]) ready.push(i);
    std::vector<const NodeDesc*> order;
    while (!ready.empty()) {
        size_t i = ready.top();
        ready.pop();
        order.push_back(&g.nodes[i]);
        for (size_t u : users[i])
            if (--indegree[u] == 0) ready.push(u);
    }
    if (order.size() != n) {
        // The passes left over are on a cycle or downstream of one. Trim those that feed no
        // other leftover pass (downstream only), then walk users until a pass repeats: that
        // walk is one cycle, named in data-flow order.
        std::set<size_t> left;
        for (size_t i = 0; i < n; ++i)
            if (indegree[i]) left.insert(i);
        for (bool trimmed = true; trimmed;) {
            trimmed = false;
            for (auto it = left.begin(); it != left.end();) {
                const bool feeds = std::any_of(users[*it].begin(), users[*it].end(),
                                               [&](size_t u) { return left.count(u) > 0; });
                if (feeds) {
                    ++it;
                } else {
                    it = left.erase(it);
                    trimmed = true;
                }
            }
        }
        std::vector<size_t> walk;
        std::map<size_t, size_t> seen;
        for (size_t i = *left.begin(); !seen.count(i);) {
            seen[i] = walk.size();
            walk.push_back(i);
            for (size_t u : users[i])
                if (left.count(u)) {
                    i = u;
                    break;
                }
        }
        const size_t again = [&] {
            for (size_t u : users[walk.back()])
                if (seen.count(u)) return u;
            return walk.front();
        }();
        std::string cycle;
        for (size_t k = seen[again]; k < walk.size(); ++k)
            cycle += "'" + g.nodes[walk[k]].id + "' → ";
        cycle += "'" + g.nodes[again].id + "'";
        std::string all;
        for (size_t i : left)
            all += (all.empty() ? "" : ", ") + g.nodes[i].pointer;
        fail_config(g.path + ": /passes: cycle among passes " + cycle + " (at " + all +
                    "); a pass cannot read its own output, directly or through others");
    }
    return order;
}

ojson to_json(const GraphConfig& g) {
    ojson root;
    if (!g.schema.empty()) root["$schema"] = g.schema;
    root["version"] = g.version;
    if (!g.description.empty()) root["description"] = g.description;
    root["passes"] = ojson::array();
    for (const NodeDesc& n : g.nodes) {
        ojson p = {{"id", n.id}, {"type", n.type}};
        ojson inputs = ojson::object();
        for (auto& [slot, ref] : n.inputs)
            inputs[slot] = ref;
        p["inputs"] = inputs;
        if (!n.written_params.empty()) p["params"] = ojson(n.written_params);
        if (!n.enabled) p["enabled"] = false;
        if (n.optional) p["optional"] = true;
        if (!n.comment.empty()) p["comment"] = n.comment;
        root["passes"].push_back(p);
    }
    ojson outputs = ojson::object();
    for (auto& [name, ref] : g.outputs)
        outputs[name] = ref;
    root["outputs"] = outputs;
    return root;
}

} // namespace ag::config
