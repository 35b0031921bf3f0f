#pragma once
// The checks behind every graph config message (config_check.cpp): the parser and the
// overrides share them. Internal to engine/config.
#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/base/json_messages.h"
#include "engine/config/config.h"
#include "engine/nodes/registry.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ag::config {

using nlohmann::json;
// The file is read in its own key order, so outputs and inputs keep the order written
// (`afterglow run` writes the first output) and to_json writes them back the same way.
using ojson = nlohmann::ordered_json;

// Deeper nesting than any graph needs; the limit keeps recursive JSON copies and dumps of
// hostile input (a megabyte of '[') off the stack.
constexpr int kMaxDepth = 64;

struct Ctx {
    std::string path;
    std::string dir; // the config's directory, for the path policy's symlink check
    [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
        fail_config(echo(path) + ": " + (pointer.empty() ? "/" : echo(pointer)) + ": " + what);
    }
};

// A value for a message: scalars as written (shortened), containers by their type.
template <class J> std::string describe(const J& j) {
    if (j.is_structured()) return type_of(j);
    std::string s = j.dump(-1, ' ', false, J::error_handler_t::replace);
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
}

std::string escape_pointer(const std::string& key);
// A word from the user, quoted and shortened for a message (control characters escaped).
std::string quote_word(const std::string& s);

template <class J>
void check_keys(const Ctx& c, const J& obj, const std::string& pointer,
                const std::vector<std::string>& allowed) {
    for (auto& [k, v] : obj.items())
        if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
            c.fail(pointer + "/" + escape_pointer(k),
                   "unknown key " + quote_word(k) + nearest(k, allowed));
}

// The range a parameter accepts (integers: never wider than int's).
double spec_min(const nodes::ParamSpec& s);
double spec_max(const nodes::ParamSpec& s);
// [A-Za-z_][A-Za-z0-9_-]*
bool valid_id(const std::string& id);
// The path policy for a file a config names (docs/graph-format.md).
void check_path(const Ctx& c, const std::string& s, const std::string& pointer);
// A parameter's value against its spec; returns it normalised (integers as int64).
json check_param(const Ctx& c, const nodes::ParamSpec& spec, const json& v,
                 const std::string& pointer);
// "node.slot" → its two halves; false if it is not of that form.
bool split_ref(const std::string& ref, std::string& node, std::string& slot);
// `ref` names a scene slot or an output slot of a node in the config.
void check_ref(const Ctx& c, const GraphConfig& g, const nodes::Registry& types,
               const std::string& ref, const std::string& pointer);
// Nesting depth and duplicate keys, before the parser sees the text.
void check_structure(const std::string& text, const std::string& path);
ojson parse_json(const std::string& text, const std::string& path);
std::string string_field(const Ctx& c, const ojson& obj, const std::string& key,
                         const std::string& pointer);

} // namespace ag::config
