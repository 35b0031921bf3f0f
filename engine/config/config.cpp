#include "engine/config/config.h"

#include "engine/error.h"
#include "passes/node.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <queue>
#include <regex>
#include <set>
#include <sstream>

namespace ag::config {

using nlohmann::json;

const std::vector<std::string>& scene_slots() {
    static const std::vector<std::string> slots = {"color", "depth", "normal", "material"};
    return slots;
}

const NodeDesc* GraphConfig::find(const std::string& id) const {
    for (const NodeDesc& n : nodes)
        if (n.id == id) return &n;
    return nullptr;
}

static size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j)
        row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
    if (candidates.empty()) return "";
    size_t best = ~size_t(0);
    for (const std::string& c : candidates)
        best = std::min(best, edit_distance(word, c));
    std::string close;
    if (best <= std::max<size_t>(2, word.size() / 3))
        for (const std::string& c : candidates)
            if (edit_distance(word, c) == best) close += (close.empty() ? "'" : ", '") + c + "'";
    std::string all;
    for (const std::string& c : candidates)
        all += (all.empty() ? "" : ", ") + c;
    return close.empty() ? " (valid: " + all + ")"
                         : "; did you mean " + close + "? (valid: " + all + ")";
}

namespace {

struct Ctx {
    std::string path;
    [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
        fail_config(path + ": " + (pointer.empty() ? "/" : pointer) + ": " + what);
    }
};

std::string type_of(const json& j) {
    if (j.is_null()) return "null";
    if (j.is_boolean()) return "a boolean";
    if (j.is_number_integer() || j.is_number_unsigned()) return "an integer";
    if (j.is_number()) return "a number";
    if (j.is_string()) return "a string";
    if (j.is_array()) return "an array";
    return "an object";
}

std::string escape_pointer(const std::string& key) {
    std::string s;
    for (char c : key)
        s += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
    return s;
}

void check_keys(const Ctx& c, const json& obj, const std::string& pointer,
                const std::vector<std::string>& allowed) {
    for (auto& [k, v] : obj.items())
        if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
            c.fail(pointer + "/" + escape_pointer(k),
                   "unknown key '" + k + "'" + nearest(k, allowed));
}

std::string number_text(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

json check_param(const Ctx& c, const nodes::ParamSpec& spec, const json& v,
                 const std::string& pointer) {
    using nodes::ParamType;
    switch (spec.type) {
    case ParamType::Number:
    case ParamType::Integer: {
        const bool integer = spec.type == ParamType::Integer;
        if (!v.is_number() || (integer && !(v.is_number_integer() || v.is_number_unsigned())))
            c.fail(pointer, "expected " + std::string(integer ? "an integer" : "a number") +
                                ", got " + type_of(v));
        const double d = v.get<double>();
        if (!(d >= spec.min && d <= spec.max))
            c.fail(pointer, "value " + number_text(d) + " is out of range [" +
                                number_text(spec.min) + ", " + number_text(spec.max) + "]");
        return v;
    }
    case ParamType::Boolean:
        if (!v.is_boolean()) c.fail(pointer, "expected a boolean, got " + type_of(v));
        return v;
    case ParamType::Enum: {
        if (!v.is_string()) c.fail(pointer, "expected a string, got " + type_of(v));
        const std::string s = v.get<std::string>();
        if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end())
            c.fail(pointer, "'" + s + "' is not a valid " + spec.name + nearest(s, spec.choices));
        return v;
    }
    case ParamType::String:
    case ParamType::Path:
        if (!v.is_string()) c.fail(pointer, "expected a string, got " + type_of(v));
        return v;
    }
    return v;
}

bool split_ref(const std::string& ref, std::string& node, std::string& slot) {
    const size_t dot = ref.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == ref.size()) return false;
    node = ref.substr(0, dot);
    slot = ref.substr(dot + 1);
    return slot.find('.') == std::string::npos;
}

// Checks that `ref` names a scene slot or an output slot of a node in the config.
void check_ref(const Ctx& c, const GraphConfig& g, const std::string& ref,
               const std::string& pointer) {
    std::string node, slot;
    if (!split_ref(ref, node, slot))
        c.fail(pointer, "'" + ref + "' is not a reference of the form 'pass.slot' or 'scene.slot'");
    if (node == "scene") {
        const auto& slots = scene_slots();
        if (std::find(slots.begin(), slots.end(), slot) == slots.end())
            c.fail(pointer, "the scene has no slot '" + slot + "'" + nearest(slot, slots));
        return;
    }
    const NodeDesc* n = g.find(node);
    if (!n) {
        std::vector<std::string> ids = {"scene"};
        for (const NodeDesc& d : g.nodes)
            ids.push_back(d.id);
        c.fail(pointer, "dangling reference '" + ref + "': no pass has id '" + node + "'" +
                            nearest(node, ids));
    }
    const nodes::NodeType* t = nodes::find_node_type(n->type);
    std::vector<std::string> outs;
    for (const nodes::SlotSpec& s : t->outputs)
        outs.push_back(s.name);
    if (std::find(outs.begin(), outs.end(), slot) == outs.end())
        c.fail(pointer, "dangling reference '" + ref + "': pass '" + node + "' (" + n->type +
                            ") has no output '" + slot + "'" + nearest(slot, outs));
}

} // namespace

GraphConfig parse(const std::string& text, const std::string& path) {
    Ctx c{path};
    json root;
    try {
        root = json::parse(text, nullptr, true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
        // Turn the byte offset into line:column so an editor can jump there.
        size_t line = 1, col = 1;
        for (size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
            if (text[i] == '\n')
                ++line, col = 1;
            else
                ++col;
        }
        std::string what = e.what();
        const size_t colon = what.find(": ", what.find("parse error"));
        if (colon != std::string::npos) what = what.substr(colon + 2);
        fail_config(path + ":" + std::to_string(line) + ":" + std::to_string(col) +
                    ": JSON syntax error: " + what);
    }
    if (!root.is_object()) c.fail("", "expected an object, got " + type_of(root));
    check_keys(c, root, "", {"$schema", "version", "description", "passes", "outputs"});

    GraphConfig g;
    g.path = path;
    g.dir = std::filesystem::path(path).parent_path().string();
    if (root.contains("$schema")) {
        if (!root["$schema"].is_string()) c.fail("/$schema", "expected a string");
        g.schema = root["$schema"];
    }
    if (!root.contains("version")) c.fail("/version", "missing; this format is version \"1.0\"");
    if (!root["version"].is_string() || root["version"] != "1.0")
        c.fail("/version",
               "unsupported version " + root["version"].dump() + " (supported: \"1.0\")");
    if (!root.contains("passes")) c.fail("/passes", "missing: a graph needs a list of passes");
    if (!root["passes"].is_array())
        c.fail("/passes", "expected an array, got " + type_of(root["passes"]));

    std::vector<std::string> type_names;
    for (const nodes::NodeType& t : nodes::node_types())
        type_names.push_back(t.name);
    const std::regex id_pattern("[A-Za-z_][A-Za-z0-9_-]*");

    for (size_t i = 0; i < root["passes"].size(); ++i) {
        const json& p = root["passes"][i];
        const std::string ptr = "/passes/" + std::to_string(i);
        if (!p.is_object()) c.fail(ptr, "expected an object, got " + type_of(p));
        check_keys(c, p, ptr, {"id", "type", "inputs", "params", "enabled", "optional", "comment"});
        NodeDesc n;
        n.pointer = ptr;
        if (!p.contains("id") || !p["id"].is_string())
            c.fail(ptr + "/id", "missing or not a string");
        n.id = p["id"];
        if (!std::regex_match(n.id, id_pattern))
            c.fail(ptr + "/id", "'" + n.id + "' is not a valid id (letters, digits, '_' and '-')");
        if (n.id == "scene") c.fail(ptr + "/id", "'scene' is reserved for the graph's inputs");
        if (g.find(n.id)) c.fail(ptr + "/id", "duplicate id '" + n.id + "'");
        if (!p.contains("type") || !p["type"].is_string())
            c.fail(ptr + "/type", "missing or not a string");
        n.type = p["type"];
        const nodes::NodeType* t = nodes::find_node_type(n.type);
        if (!t)
            c.fail(ptr + "/type",
                   "unknown node type '" + n.type + "'" + nearest(n.type, type_names));
        for (const char* flag : {"enabled", "optional"})
            if (p.contains(flag) && !p[flag].is_boolean())
                c.fail(ptr + "/" + flag, "expected a boolean, got " + type_of(p[flag]));
        n.enabled = p.value("enabled", true);
        n.optional = p.value("optional", false);

        std::vector<std::string> slot_names;
        for (const nodes::SlotSpec& s : t->inputs)
            slot_names.push_back(s.name);
        if (p.contains("inputs")) {
            if (!p["inputs"].is_object())
                c.fail(ptr + "/inputs", "expected an object, got " + type_of(p["inputs"]));
            for (auto& [slot, ref] : p["inputs"].items()) {
                const std::string sp = ptr + "/inputs/" + escape_pointer(slot);
                if (std::find(slot_names.begin(), slot_names.end(), slot) == slot_names.end())
                    c.fail(sp, n.type + " has no input slot '" + slot + "'" +
                                   nearest(slot, slot_names));
                if (!ref.is_string())
                    c.fail(sp, "expected a reference string, got " + type_of(ref));
                n.inputs.emplace_back(slot, ref.get<std::string>());
            }
        }
        for (const nodes::SlotSpec& s : t->inputs) {
            const bool given = std::any_of(n.inputs.begin(), n.inputs.end(),
                                           [&](auto& in) { return in.first == s.name; });
            if (s.required && !given)
                c.fail(ptr + "/inputs",
                       "pass '" + n.id + "' (" + n.type + ") needs input '" + s.name + "'");
        }

        std::vector<std::string> param_names;
        for (const nodes::ParamSpec& s : t->params)
            param_names.push_back(s.name);
        if (p.contains("params")) {
            if (!p["params"].is_object())
                c.fail(ptr + "/params", "expected an object, got " + type_of(p["params"]));
            n.written_params = p["params"];
        }
        for (auto& [k, v] : n.written_params.items()) {
            const nodes::ParamSpec* spec = t->param(k);
            const std::string pp = ptr + "/params/" + escape_pointer(k);
            if (!spec)
                c.fail(pp, n.type + " has no parameter '" + k + "'" + nearest(k, param_names));
            n.params[k] = check_param(c, *spec, v, pp);
        }
        for (const nodes::ParamSpec& s : t->params)
            if (!n.params.contains(s.name) && !s.default_value.is_null())
                n.params[s.name] = s.default_value;
        g.nodes.push_back(std::move(n));
    }

    // References can point forward in the file, so check them once every id is known.
    for (const NodeDesc& n : g.nodes)
        for (auto& [slot, ref] : n.inputs)
            check_ref(c, g, ref, n.pointer + "/inputs/" + escape_pointer(slot));

    if (!root.contains("outputs"))
        c.fail("/outputs", "missing: name at least one output, e.g. {\"final\": \"out.color\"}");
    if (!root["outputs"].is_object() || root["outputs"].empty())
        c.fail("/outputs", "expected a non-empty object of name → reference");
    for (auto& [name, ref] : root["outputs"].items()) {
        const std::string op = "/outputs/" + escape_pointer(name);
        if (!ref.is_string()) c.fail(op, "expected a reference string, got " + type_of(ref));
        check_ref(c, g, ref, op);
        g.outputs.emplace_back(name, ref.get<std::string>());
    }
    dependency_order(g); // reports cycles now rather than at build time
    return g;
}

GraphConfig load_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail_config(path + ": cannot open the graph config");
    std::ostringstream ss;
    ss << in.rdbuf();
    return parse(ss.str(), path);
}

std::vector<const NodeDesc*> dependency_order(const GraphConfig& g) {
    const size_t n = g.nodes.size();
    std::map<std::string, size_t> index;
    for (size_t i = 0; i < n; ++i)
        index[g.nodes[i].id] = i;
    std::vector<std::set<size_t>> users(n);
    std::vector<size_t> indegree(n, 0);
    for (size_t i = 0; i < n; ++i) {
        std::set<size_t> deps;
        for (auto& [slot, ref] : g.nodes[i].inputs) {
            auto it = index.find(ref.substr(0, ref.find('.')));
            if (it != index.end()) deps.insert(it->second);
        }
        indegree[i] = deps.size();
        for (size_t d : deps)
            users[d].insert(i);
    }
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
        std::string left;
        for (size_t i = 0; i < n; ++i)
            if (indegree[i]) left += (left.empty() ? "'" : ", '") + g.nodes[i].id + "'";
        fail_config(g.path + ": /passes: cycle among passes " + left);
    }
    return order;
}

void apply_override(GraphConfig& g, const std::string& assignment) {
    const size_t eq = assignment.find('=');
    const size_t dot = assignment.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq)
        fail_config("--set " + assignment + ": expected pass.param=value");
    const std::string id = assignment.substr(0, dot);
    const std::string name = assignment.substr(dot + 1, eq - dot - 1);
    const std::string text = assignment.substr(eq + 1);
    NodeDesc* n = nullptr;
    std::vector<std::string> ids;
    for (NodeDesc& d : g.nodes) {
        ids.push_back(d.id);
        if (d.id == id) n = &d;
    }
    if (!n) fail_config("--set " + assignment + ": no pass has id '" + id + "'" + nearest(id, ids));
    const nodes::NodeType* t = nodes::find_node_type(n->type);
    if (name == "enabled" || name == "optional") {
        if (text != "true" && text != "false")
            fail_config("--set " + assignment + ": expected true or false");
        (name == "enabled" ? n->enabled : n->optional) = text == "true";
        return;
    }
    const nodes::ParamSpec* spec = t->param(name);
    std::vector<std::string> names;
    for (const nodes::ParamSpec& s : t->params)
        names.push_back(s.name);
    if (!spec)
        fail_config("--set " + assignment + ": " + n->type + " has no parameter '" + name + "'" +
                    nearest(name, names));
    json v;
    try {
        v = json::parse(text);
    } catch (const json::exception&) {
        v = text; // a bare word: a string
    }
    if ((spec->type == nodes::ParamType::Enum || spec->type == nodes::ParamType::String ||
         spec->type == nodes::ParamType::Path) &&
        !v.is_string())
        v = text;
    Ctx c{"--set " + assignment};
    n->params[name] = check_param(c, *spec, v, "/" + id + "/" + name);
    n->written_params[name] = v;
}

json to_json(const GraphConfig& g) {
    json root;
    if (!g.schema.empty()) root["$schema"] = g.schema;
    root["version"] = g.version;
    root["passes"] = json::array();
    for (const NodeDesc& n : g.nodes) {
        json p = {{"id", n.id}, {"type", n.type}};
        json inputs = json::object();
        for (auto& [slot, ref] : n.inputs)
            inputs[slot] = ref;
        p["inputs"] = inputs;
        if (!n.written_params.empty()) p["params"] = n.written_params;
        if (!n.enabled) p["enabled"] = false;
        if (n.optional) p["optional"] = true;
        root["passes"].push_back(p);
    }
    json outputs = json::object();
    for (auto& [name, ref] : g.outputs)
        outputs[name] = ref;
    root["outputs"] = outputs;
    return root;
}

} // namespace ag::config
