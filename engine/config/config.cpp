#include "engine/config/config.h"

#include "engine/config/echo.h"
#include "engine/config/json_messages.h"
#include "engine/error.h"
#include "engine/io/read_capped.h"
#include "passes/node.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <queue>
#include <set>
#include <sstream>
#include <unordered_map>

namespace ag::config {

using nlohmann::json;
// The file is read in its own key order, so outputs and inputs keep the order written
// (`afterglow run` writes the first output) and to_json writes them back the same way.
using ojson = nlohmann::ordered_json;

const std::vector<std::string>& scene_slots() {
    static const std::vector<std::string> slots = {"color", "depth", "normal", "material"};
    return slots;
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
        fail_config(echo(path) + ": " + (pointer.empty() ? "/" : echo(pointer)) + ": " + what);
    }
};

// Deeper nesting than any graph needs; the limit keeps recursive JSON copies and dumps of
// hostile input (a megabyte of '[') off the stack.
constexpr int kMaxDepth = 64;
// Nodes in one graph at most: a 10,000-node chain builds and compiles in about a second;
// 100,000 took 24 s and 330 MB (issue 29), far past any real graph.
constexpr size_t kMaxPasses = 20000;

// A value for a message: scalars as written (shortened), containers by their type.
template <class J> std::string describe(const J& j) {
    if (j.is_structured()) return type_of(j);
    std::string s = j.dump(-1, ' ', false, J::error_handler_t::replace);
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
}

std::string escape_pointer(const std::string& key) {
    std::string s;
    for (char c : key)
        s += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
    return s;
}

// A word from the user, quoted and shortened for a message.
// Control characters are escaped and long words cut (echo.h), so hostile ids and keys
// cannot drive the terminal or blow up the message.
std::string quote_word(const std::string& s) {
    return "'" + echo(s, 60) + "'";
}

template <class J>
void check_keys(const Ctx& c, const J& obj, const std::string& pointer,
                const std::vector<std::string>& allowed) {
    for (auto& [k, v] : obj.items())
        if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
            c.fail(pointer + "/" + escape_pointer(k),
                   "unknown key " + quote_word(k) + nearest(k, allowed));
}

// Integer parameters reach the nodes as int: the range is never wider than int's.
double spec_min(const nodes::ParamSpec& s) {
    return s.type == nodes::ParamType::Integer
               ? std::max(s.min, double(std::numeric_limits<int>::min()))
               : s.min;
}
double spec_max(const nodes::ParamSpec& s) {
    return s.type == nodes::ParamType::Integer
               ? std::min(s.max, double(std::numeric_limits<int>::max()))
               : s.max;
}

bool valid_id(const std::string& id) {
    // [A-Za-z_][A-Za-z0-9_-]*, by hand: std::regex recurses per character and overflows
    // the stack on long inputs.
    auto alpha = [](char ch) {
        return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || ch == '_';
    };
    if (id.empty() || !alpha(id[0])) return false;
    return std::all_of(id.begin(), id.end(),
                       [&](char ch) { return alpha(ch) || (ch >= '0' && ch <= '9') || ch == '-'; });
}

// The path policy (docs/graph-format.md): a file a config names (a LUT) is relative to
// the config and stays inside its directory, so a config from elsewhere cannot make
// afterglow read /etc/passwd or ../../secret and echo its first token in a parse error.
// AFTERGLOW_ALLOW_OUTSIDE_PATHS=1 lifts it for configs one trusts. (Lexical: a symlink
// inside the directory is followed.)
bool outside_paths_allowed() {
    const char* e = std::getenv("AFTERGLOW_ALLOW_OUTSIDE_PATHS");
    return e && std::string(e) == "1";
}

void check_path(const Ctx& c, const std::string& s, const std::string& pointer) {
    if (outside_paths_allowed()) return;
    const std::filesystem::path p(s);
    const char* why = nullptr;
    if (p.is_absolute() || p.has_root_name() || p.has_root_directory())
        why = " is an absolute path";
    else if (const auto n = p.lexically_normal(); !n.empty() && *n.begin() == "..")
        why = " climbs out of the config's directory";
    if (why)
        c.fail(pointer, quote_word(s) + why +
                            "; paths in a config are relative to it and stay inside its "
                            "directory (AFTERGLOW_ALLOW_OUTSIDE_PATHS=1 allows others)");
}

json check_param(const Ctx& c, const nodes::ParamSpec& spec, const json& v,
                 const std::string& pointer) {
    using nodes::ParamType;
    switch (spec.type) {
    case ParamType::Number:
    case ParamType::Integer: {
        const bool integer = spec.type == ParamType::Integer;
        if (!v.is_number())
            c.fail(pointer, "expected " + std::string(integer ? "an integer" : "a number") +
                                ", got " + type_of(v));
        const double d = v.get<double>();
        // JSON Schema counts 3.0 as an integer; so does the loader.
        if (integer && d != std::floor(d))
            c.fail(pointer, "expected an integer, got " + describe(v));
        const double lo = spec_min(spec), hi = spec_max(spec);
        if (!(d >= lo && d <= hi))
            c.fail(pointer, "value " + number_text(d) + " is out of range [" + number_text(lo) +
                                ", " + number_text(hi) + "]");
        if (integer) return json(int64_t(d));
        return v;
    }
    case ParamType::Boolean:
        if (!v.is_boolean()) c.fail(pointer, "expected a boolean, got " + type_of(v));
        return v;
    case ParamType::Enum: {
        if (!v.is_string()) c.fail(pointer, "expected a string, got " + type_of(v));
        const std::string s = v.get<std::string>();
        if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end())
            c.fail(pointer,
                   quote_word(s) + " is not a valid " + spec.name + nearest(s, spec.choices));
        return v;
    }
    case ParamType::String:
        if (!v.is_string()) c.fail(pointer, "expected a string, got " + type_of(v));
        return v;
    case ParamType::Path:
        if (!v.is_string()) c.fail(pointer, "expected a string, got " + type_of(v));
        check_path(c, v.get<std::string>(), pointer);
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
        c.fail(pointer,
               quote_word(ref) + " is not a reference of the form 'pass.slot' or 'scene.slot'");
    if (node == "scene") {
        const auto& slots = scene_slots();
        if (std::find(slots.begin(), slots.end(), slot) == slots.end())
            c.fail(pointer, "the scene has no slot " + quote_word(slot) + nearest(slot, slots));
        return;
    }
    const NodeDesc* n = g.find(node);
    if (!n) {
        std::vector<std::string> ids = {"scene"};
        for (const NodeDesc& d : g.nodes)
            ids.push_back(d.id);
        c.fail(pointer, "dangling reference " + quote_word(ref) + ": no pass has id " +
                            quote_word(node) + nearest(node, ids));
    }
    const nodes::NodeType* t = nodes::find_node_type(n->type);
    std::vector<std::string> outs;
    for (const nodes::SlotSpec& s : t->outputs)
        outs.push_back(s.name);
    if (std::find(outs.begin(), outs.end(), slot) == outs.end())
        c.fail(pointer, "dangling reference " + quote_word(ref) + ": pass '" + node + "' (" +
                            n->type + ") has no output " + quote_word(slot) + nearest(slot, outs));
}

// Skips whitespace and comments from i; returns the index of the next other character.
size_t skip_blank(const std::string& text, size_t i) {
    while (i < text.size()) {
        const char ch = text[i];
        if (ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r') {
            ++i;
        } else if (ch == '/' && i + 1 < text.size() && text[i + 1] == '/') {
            while (i < text.size() && text[i] != '\n')
                ++i;
        } else if (ch == '/' && i + 1 < text.size() && text[i + 1] == '*') {
            const size_t end = text.find("*/", i + 2);
            i = end == std::string::npos ? text.size() : end + 2;
        } else {
            break;
        }
    }
    return i;
}

// One pass over the text before the parser sees it: fails at the first bracket nested
// deeper than kMaxDepth, and at the second use of a key in one object (nlohmann keeps the
// last silently; a config that says a thing twice is a mistake, so both places are named).
// Strings and comments are skipped as the parser skips them; anything malformed is left to
// the parser. Used for --set values too (no duplicates possible there that matter).
void check_structure(const std::string& text, const std::string& path) {
    struct Level {
        bool object;
        std::unordered_map<std::string, size_t> keys; // key as written -> offset
    };
    std::vector<Level> stack;
    for (size_t i = 0; i < text.size(); ++i) {
        const char ch = text[i];
        if (ch == '"') {
            const size_t start = i;
            for (++i; i < text.size() && text[i] != '"'; ++i)
                if (text[i] == '\\') ++i;
            if (stack.empty() || !stack.back().object) continue;
            const size_t after = skip_blank(text, i + 1);
            if (after >= text.size() || text[after] != ':') continue;
            std::string key = text.substr(start, std::min(i, text.size() - 1) - start + 1);
            if (key.find('\\') != std::string::npos) {
                // "\u0061" and "a" are the same key: compare decoded names.
                try {
                    key = json::parse(key).get<std::string>();
                } catch (const json::exception&) {
                    continue; // a bad escape: the parser reports it
                }
            } else {
                key = key.substr(1, key.size() - 2);
            }
            const auto [it, fresh] = stack.back().keys.emplace(key, start);
            if (!fresh)
                fail_config(echo(path) + ":" + line_column(text, start) + ": duplicate key " +
                            quote_word(key) + " (first at " + line_column(text, it->second) +
                            "); each key may appear once in an object");
        } else if (ch == '/' && i + 1 < text.size() && (text[i + 1] == '/' || text[i + 1] == '*')) {
            i = skip_blank(text, i) - 1;
        } else if (ch == '[' || ch == '{') {
            if (stack.size() >= size_t(kMaxDepth))
                fail_config(echo(path) + ":" + line_column(text, i) + ": JSON nested deeper than " +
                            std::to_string(kMaxDepth) + " levels");
            stack.push_back({ch == '{', {}});
        } else if (ch == ']' || ch == '}') {
            if (!stack.empty()) stack.pop_back();
        }
    }
}

ojson parse_json(const std::string& text, const std::string& path) {
    check_structure(text, path);
    try {
        return ojson::parse(text, nullptr, true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
        // e.byte is one past the last character read: the position of the error.
        std::string what = e.what();
        const size_t colon = what.find(": ", what.find("parse error"));
        if (colon != std::string::npos) what = what.substr(colon + 2);
        fail_config(path + ":" + line_column(text, e.byte ? e.byte - 1 : 0) +
                    ": JSON syntax error: " + what);
    } catch (const json::exception& e) {
        // Number overflow (1e999) is an out_of_range error without a position: find the
        // literal the message quotes.
        std::string what = e.what();
        const size_t q = what.find('\'');
        size_t at = std::string::npos;
        if (q != std::string::npos && what.back() == '\'')
            at = text.find(what.substr(q + 1, what.size() - q - 2));
        const size_t bracket = what.find("] ");
        if (bracket != std::string::npos) what = what.substr(bracket + 2);
        fail_config(path + (at == std::string::npos ? "" : ":" + line_column(text, at)) +
                    ": JSON error: " + what);
    }
}

std::string string_field(const Ctx& c, const ojson& obj, const std::string& key,
                         const std::string& pointer) {
    if (!obj.contains(key)) c.fail(pointer + "/" + key, "missing (expected a string)");
    if (!obj[key].is_string())
        c.fail(pointer + "/" + key, "expected a string, got " + type_of(obj[key]));
    return obj[key].get<std::string>();
}

} // namespace

GraphConfig parse(const std::string& text, const std::string& path) {
    Ctx c{path};
    const ojson root = parse_json(text, path);
    if (!root.is_object()) c.fail("", "expected an object, got " + type_of(root));
    check_keys(c, root, "", {"$schema", "version", "description", "passes", "outputs"});

    GraphConfig g;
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

    std::vector<std::string> type_names;
    for (const nodes::NodeType& t : nodes::node_types())
        type_names.push_back(t.name);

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
        const nodes::NodeType* t = nodes::find_node_type(n.type);
        if (!t)
            c.fail(ptr + "/type",
                   "unknown node type " + quote_word(n.type) + nearest(n.type, type_names));
        for (const char* flag : {"enabled", "optional"})
            if (p.contains(flag) && !p[flag].is_boolean())
                c.fail(ptr + "/" + flag, "expected a boolean, got " + type_of(p[flag]));
        n.enabled = p.value("enabled", true);
        n.optional = p.value("optional", false);
        if (p.contains("comment")) n.comment = string_field(c, p, "comment", ptr);

        std::vector<std::string> slot_names;
        for (const nodes::SlotSpec& s : t->inputs)
            slot_names.push_back(s.name);
        if (p.contains("inputs")) {
            if (!p["inputs"].is_object())
                c.fail(ptr + "/inputs", "expected an object, got " + type_of(p["inputs"]));
            for (auto& [slot, ref] : p["inputs"].items()) {
                const std::string sp = ptr + "/inputs/" + escape_pointer(slot);
                if (std::find(slot_names.begin(), slot_names.end(), slot) == slot_names.end())
                    c.fail(sp, n.type + " has no input slot " + quote_word(slot) +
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
            for (auto& [k, v] : p["params"].items()) {
                const nodes::ParamSpec* spec = t->param(k);
                const std::string pp = ptr + "/params/" + escape_pointer(k);
                if (!spec)
                    c.fail(pp,
                           n.type + " has no parameter " + quote_word(k) + nearest(k, param_names));
                n.params[k] = check_param(c, *spec, json(v), pp);
                n.written_params[k] = n.params[k];
            }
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
        c.fail("/outputs", "expected a non-empty object of name → reference, got " +
                               (root["outputs"].is_object() ? std::string("an empty object")
                                                            : type_of(root["outputs"])));
    for (auto& [name, ref] : root["outputs"].items()) {
        const std::string op = "/outputs/" + escape_pointer(name);
        if (name.empty()) c.fail(op, "an output needs a name");
        if (!ref.is_string()) c.fail(op, "expected a reference string, got " + type_of(ref));
        check_ref(c, g, ref, op);
        g.outputs.emplace_back(name, ref.get<std::string>());
    }
    dependency_order(g); // reports cycles now rather than at build time
    return g;
}

GraphConfig load_file(const std::string& path) {
    return parse(read_file_capped(path, kMaxConfigBytes, "graph config", ErrorKind::Config), path);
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

void apply_override(GraphConfig& g, const std::string& assignment) {
    const std::string head = "--set " + assignment;
    const size_t eq = assignment.find('=');
    const size_t dot = assignment.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq)
        fail_config(head + ": expected pass.param=value, e.g. tm.operator=aces");
    const std::string id = assignment.substr(0, dot);
    const std::string name = assignment.substr(dot + 1, eq - dot - 1);
    const std::string text = assignment.substr(eq + 1);
    NodeDesc* n = nullptr;
    std::vector<std::string> ids;
    for (NodeDesc& d : g.nodes) {
        ids.push_back(d.id);
        if (d.id == id) n = &d;
    }
    if (!n)
        fail_config(head + ": " + g.path + " has no pass with id " + quote_word(id) +
                    nearest(id, ids));
    const nodes::NodeType* t = nodes::find_node_type(n->type);
    // Checked exactly as the file is: same messages, with the pointer the value would have
    // in the file.
    Ctx c{head + ": " + g.path};
    if (name == "enabled" || name == "optional") {
        if (text != "true" && text != "false")
            c.fail(n->pointer + "/" + name, "expected true or false, got " + quote_word(text));
        (name == "enabled" ? n->enabled : n->optional) = text == "true";
        return;
    }
    const nodes::ParamSpec* spec = t->param(name);
    std::vector<std::string> names;
    for (const nodes::ParamSpec& s : t->params)
        names.push_back(s.name);
    const std::string pointer = n->pointer + "/params/" + escape_pointer(name);
    if (!spec)
        c.fail(pointer, n->type + " has no parameter " + quote_word(name) + nearest(name, names));
    json v;
    if (spec->type == nodes::ParamType::Enum || spec->type == nodes::ParamType::String ||
        spec->type == nodes::ParamType::Path) {
        // Text parameters take the word as written; a quoted JSON string also works.
        v = text;
        if (text.size() >= 2 && text.front() == '"' && text.back() == '"') {
            try {
                v = json::parse(text);
            } catch (const json::exception&) {
            }
        }
    } else {
        try {
            check_structure(text, head);
            v = json::parse(text);
        } catch (const json::out_of_range&) { // 1e999: a number, but no double holds it
            c.fail(pointer, "the number " + quote_word(text) + " is out of range");
        } catch (const json::exception&) {
            v = text; // not JSON: a bare word, reported as a string of the wrong type
        }
    }
    n->params[name] = check_param(c, *spec, v, pointer);
    n->written_params[name] = n->params[name];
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

// ---- generated reference: the schema and docs/passes.md --------------------------------

namespace {

const char* kIdPattern = "^[A-Za-z_][A-Za-z0-9_-]*$";
const char* kRefPattern = "^[A-Za-z_][A-Za-z0-9_-]*\\.[A-Za-z0-9_-]+$";

// Integral doubles as integers, so the schema reads as written by hand.
ojson schema_number(double v) {
    if (v == std::floor(v) && std::fabs(v) < 1e15) return ojson(int64_t(v));
    return ojson(v);
}

ojson to_ordered(const json& j) {
    if (j.is_number_float()) return schema_number(j.get<double>());
    return ojson::parse(j.dump());
}

std::string unit_suffix(const nodes::ParamSpec& p) {
    return p.unit.empty() ? "" : " [" + p.unit + "]";
}

ojson param_schema(const nodes::ParamSpec& p) {
    using nodes::ParamType;
    ojson s;
    s["description"] = p.doc + unit_suffix(p);
    switch (p.type) {
    case ParamType::Number:
    case ParamType::Integer: {
        s["type"] = p.type == ParamType::Integer ? "integer" : "number";
        const double lo = spec_min(p), hi = spec_max(p);
        if (std::isfinite(lo)) s["minimum"] = schema_number(lo);
        if (std::isfinite(hi)) s["maximum"] = schema_number(hi);
        break;
    }
    case ParamType::Boolean:
        s["type"] = "boolean";
        break;
    case ParamType::Enum:
        s["type"] = "string";
        s["enum"] = p.choices;
        break;
    case ParamType::String:
    case ParamType::Path:
        s["type"] = "string";
        break;
    }
    if (!p.default_value.is_null()) s["default"] = to_ordered(p.default_value);
    return s;
}

ojson node_schema(const nodes::NodeType& t) {
    ojson inputs = {{"type", "object"}};
    ojson slots = ojson::object();
    std::vector<std::string> required;
    for (const nodes::SlotSpec& s : t.inputs) {
        slots[s.name] = {{"description", s.doc}, {"$ref", "#/definitions/reference"}};
        if (s.required) required.push_back(s.name);
    }
    inputs["properties"] = slots;
    if (!required.empty()) inputs["required"] = required;
    inputs["additionalProperties"] = false;

    ojson params = {{"type", "object"}};
    ojson props = ojson::object();
    for (const nodes::ParamSpec& p : t.params)
        props[p.name] = param_schema(p);
    params["properties"] = props;
    params["additionalProperties"] = false;

    ojson s;
    s["description"] = t.doc;
    s["properties"] = {{"inputs", inputs}, {"params", params}};
    if (!required.empty()) s["required"] = {"inputs"};
    return s;
}

std::string md_escape(const std::string& s) {
    std::string out;
    for (char ch : s)
        out += ch == '|' ? "\\|" : std::string(1, ch);
    return out;
}

std::string md_value(const json& v) {
    if (v.is_null()) return "—";
    if (v.is_number_float()) return "`" + number_text(v.get<double>()) + "`";
    return "`" + v.dump() + "`";
}

std::string md_range(const nodes::ParamSpec& p) {
    using nodes::ParamType;
    switch (p.type) {
    case ParamType::Number:
    case ParamType::Integer: {
        const double lo = spec_min(p), hi = spec_max(p);
        const bool has_lo = std::isfinite(lo) && !(p.type == ParamType::Integer &&
                                                   lo == std::numeric_limits<int>::min());
        const bool has_hi = std::isfinite(hi) && !(p.type == ParamType::Integer &&
                                                   hi == std::numeric_limits<int>::max());
        if (has_lo && has_hi) return number_text(lo) + " … " + number_text(hi);
        if (has_lo) return "≥ " + number_text(lo);
        if (has_hi) return "≤ " + number_text(hi);
        return "any";
    }
    case ParamType::Boolean:
        return "`true`, `false`";
    case ParamType::Enum: {
        std::string s;
        for (const std::string& c : p.choices)
            s += (s.empty() ? "`" : ", `") + c + "`";
        return s;
    }
    case ParamType::String:
        return "text";
    case ParamType::Path:
        return "file path, relative to the config file";
    }
    return "";
}

} // namespace

std::string json_schema_text() {
    ojson root;
    root["$schema"] = "http://json-schema.org/draft-07/schema#";
    root["$comment"] = "Generated from the node registry by `afterglow schema`; do not edit. "
                       "Regenerate with scripts/gen-docs.sh.";
    root["title"] = "afterglow graph config, version 1.0";
    root["description"] =
        "A render graph of post-processing passes; see docs/graph-format.md and docs/passes.md.";
    root["type"] = "object";
    root["required"] = {"version", "passes", "outputs"};
    root["additionalProperties"] = false;

    std::vector<std::string> type_names;
    for (const nodes::NodeType& t : nodes::node_types())
        type_names.push_back(t.name);
    std::vector<std::string> scene_refs;
    for (const std::string& s : scene_slots())
        scene_refs.push_back("scene." + s);

    ojson props;
    props["$schema"] = {{"type", "string"},
                        {"description", "path or URL of this schema, for editors"}};
    props["version"] = {{"const", "1.0"}, {"description", "the format version"}};
    props["description"] = {{"type", "string"}, {"description", "free text"}};
    props["passes"] = {{"type", "array"},
                       {"description", "the passes; order is free, data flow decides it"},
                       {"items", {{"$ref", "#/definitions/pass"}}}};
    props["outputs"] = {{"type", "object"},
                        {"description", "output name → the reference it shows"},
                        {"minProperties", 1},
                        {"propertyNames", {{"minLength", 1}}},
                        {"additionalProperties", {{"$ref", "#/definitions/reference"}}}};
    root["properties"] = props;

    ojson defs;
    ojson pattern_ref = {{"type", "string"}, {"pattern", kRefPattern}};
    pattern_ref["not"] = {{"pattern", "^scene\\."}};
    defs["reference"] = {
        {"description", "'scene.<slot>' (a graph input) or '<pass id>.<output slot>'"},
        {"anyOf", {{{"enum", scene_refs}}, pattern_ref}}};

    ojson pass;
    pass["type"] = "object";
    pass["required"] = {"id", "type"};
    pass["additionalProperties"] = false;
    ojson pass_props;
    pass_props["id"] = {{"type", "string"},
                        {"description", "unique name; other passes refer to '<id>.<slot>'"},
                        {"pattern", kIdPattern},
                        {"not", {{"const", "scene"}}}};
    pass_props["type"] = {{"description", "the node type (docs/passes.md)"}, {"enum", type_names}};
    pass_props["inputs"] = {{"type", "object"},
                            {"description", "input slot → reference"},
                            {"additionalProperties", {{"$ref", "#/definitions/reference"}}}};
    pass_props["params"] = {{"type", "object"},
                            {"description", "parameters; absent ones take their defaults"}};
    pass_props["enabled"] = {
        {"type", "boolean"},
        {"default", true},
        {"description", "false: bypassed, its main input flows on to its main output"}};
    pass_props["optional"] = {{"type", "boolean"},
                              {"default", false},
                              {"description", "true: bypassed (and noted in the plan) when the "
                                              "scene lacks one of its inputs"}};
    pass_props["comment"] = {{"type", "string"}, {"description", "free text"}};
    pass["properties"] = pass_props;
    ojson branches = ojson::array();
    for (const nodes::NodeType& t : nodes::node_types()) {
        ojson branch;
        branch["if"] = {{"properties", {{"type", {{"const", t.name}}}}}, {"required", {"type"}}};
        branch["then"] = {{"$ref", "#/definitions/node_" + t.name}};
        branches.push_back(branch);
        defs["node_" + t.name] = node_schema(t);
    }
    pass["allOf"] = branches;
    defs["pass"] = pass;
    root["definitions"] = defs;
    return root.dump(2) + "\n";
}

std::string passes_markdown() {
    std::ostringstream o;
    o << "<!-- Generated from the node registry (passes/*.cpp) by `afterglow passes --format "
         "markdown`.\n     Do not edit: run scripts/gen-docs.sh to regenerate. -->\n"
      << "# Passes\n\n"
      << "Every node type a graph config can name in a pass's `\"type\"`, with its input and "
         "output slots\nand its parameters. Parameters go in the pass's `\"params\"`; an absent "
         "parameter takes its\ndefault. Ranges are inclusive. The main input and output slot of "
         "every node is `color`;\n`\"enabled\": false` bypasses a node (its `color` input flows "
         "on unchanged). The format is\ndescribed in [graph-format.md](graph-format.md); "
         "`afterglow passes` prints the same table.\n\n"
      << "| type | what it does |\n|---|---|\n";
    for (const nodes::NodeType& t : nodes::node_types())
        o << "| [`" << t.name << "`](#" << t.name << ") | " << md_escape(t.doc) << " |\n";
    for (const nodes::NodeType& t : nodes::node_types()) {
        o << "\n## " << t.name << "\n\n" << t.doc << "\n\n";
        if (t.inputs.empty())
            o << "No inputs.\n";
        else
            o << "| input | required | meaning |\n|---|---|---|\n";
        for (const nodes::SlotSpec& s : t.inputs)
            o << "| `" << s.name << "` | " << (s.required ? "yes" : "no") << " | "
              << md_escape(s.doc) << " |\n";
        o << "\n| output | meaning |\n|---|---|\n";
        for (const nodes::SlotSpec& s : t.outputs)
            o << "| `" << s.name << "` | " << md_escape(s.doc) << " |\n";
        if (t.params.empty()) {
            o << "\nNo parameters.\n";
        } else {
            o << "\n| parameter | type | default | values | unit | meaning |\n"
                 "|---|---|---|---|---|---|\n";
            for (const nodes::ParamSpec& p : t.params)
                o << "| `" << p.name << "` | " << nodes::param_type_name(p.type) << " | "
                  << md_value(p.default_value) << " | " << md_range(p) << " | " << p.unit << " | "
                  << md_escape(p.doc) << " |\n";
        }
        // A pass to copy: the required inputs and every parameter at its default, in the
        // registry's order, wrapped to stay readable.
        std::vector<std::string> inputs;
        for (const nodes::SlotSpec& s : t.inputs) {
            if (!s.required) continue;
            const auto& scene = scene_slots();
            const bool from_scene = std::find(scene.begin(), scene.end(), s.name) != scene.end();
            inputs.push_back(ojson(s.name).dump() + ": " +
                             ojson((from_scene ? "scene." : "PASS.") + s.name).dump());
        }
        std::vector<std::string> params;
        for (const nodes::ParamSpec& p : t.params)
            if (!p.default_value.is_null())
                params.push_back(ojson(p.name).dump() + ": " + to_ordered(p.default_value).dump());
        auto join = [](const std::vector<std::string>& items, const std::string& head) {
            std::string out = head + "{";
            size_t width = out.size();
            for (size_t i = 0; i < items.size(); ++i) {
                const std::string item = items[i] + (i + 1 < items.size() ? "," : " }");
                if (i > 0 && width + 1 + item.size() > 92) {
                    out += "\n   ";
                    width = 3;
                }
                out += " " + item;
                width += 1 + item.size();
            }
            return items.empty() ? head + "{}" : out;
        };
        o << "\nAt its defaults:\n\n```json\n{ \"id\": " << ojson(t.name).dump()
          << ", \"type\": " << ojson(t.name).dump() << ",\n"
          << join(inputs, "  \"inputs\": ");
        if (!params.empty()) o << ",\n" << join(params, "  \"params\": ");
        o << " }\n```\n";
    }
    return o.str();
}

} // namespace ag::config
