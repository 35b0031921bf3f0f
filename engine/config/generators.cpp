// The generated reference: the JSON Schema of the format and docs/passes.md, both from the
// node registry's tables (scripts/gen-docs.sh; tests fail when the committed copies are stale).
#include "engine/config/generators.h"

#include "engine/config/config_check.h"

#include <sstream>

namespace ag::config {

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

std::string json_schema_text(const nodes::Registry& types) {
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
    for (const nodes::NodeType& t : types.types())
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
    for (const nodes::NodeType& t : types.types()) {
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

std::string passes_markdown(const nodes::Registry& types) {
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
    for (const nodes::NodeType& t : types.types())
        o << "| [`" << t.name << "`](#" << t.name << ") | " << md_escape(t.doc) << " |\n";
    for (const nodes::NodeType& t : types.types()) {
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
