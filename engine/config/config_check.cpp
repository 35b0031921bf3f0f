// The checks a graph config's values pass, shared by the parser (config.cpp) and the
// command-line overrides (overrides.cpp), so a value set with --set gets exactly the
// message the same value in the file would.
#include "engine/config/config_check.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/base/json_depth.h"
#include "engine/base/json_messages.h"
#include "engine/io/path_policy.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <unordered_map>

namespace ag::config {

namespace {

size_t edit_distance(const std::string& a, const std::string& b) {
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

} // namespace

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

// The path policy (engine/io/path_policy.h, docs/graph-format.md): a file a config names
// (a LUT) is relative to the config and stays inside its directory, symlinks resolved.
void check_path(const Ctx& c, const std::string& s, const std::string& pointer) {
    const std::string why = path_policy_violation(c.dir, s, "config");
    if (!why.empty())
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
void check_ref(const Ctx& c, const GraphConfig& g, const nodes::Registry& types,
               const std::string& ref, const std::string& pointer) {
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
    const nodes::NodeType* t = types.find(n->type);
    std::vector<std::string> outs;
    for (const nodes::SlotSpec& s : t->outputs)
        outs.push_back(s.name);
    if (std::find(outs.begin(), outs.end(), slot) == outs.end())
        c.fail(pointer, "dangling reference " + quote_word(ref) + ": pass '" + node + "' (" +
                            n->type + ") has no output " + quote_word(slot) + nearest(slot, outs));
}

// Before the parser sees the text (json_depth.h): fails at the first bracket nested deeper
// than kMaxDepth, then at the second use of a key in one object (nlohmann keeps the last
// silently; a config that says a thing twice is a mistake, so both places are named). Used
// for --set values too.
void check_structure(const std::string& text, const std::string& path) {
    if (const size_t at = first_too_deep(text, size_t(kMaxDepth)); at != std::string::npos)
        fail_config(echo(path) + ":" + line_column(text, at) + ": JSON nested deeper than " +
                    std::to_string(kMaxDepth) + " levels");
    if (const DuplicateKey d = first_duplicate_key(text); d.at != std::string::npos)
        fail_config(echo(path) + ":" + duplicate_key_message(text, d));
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

} // namespace ag::config
