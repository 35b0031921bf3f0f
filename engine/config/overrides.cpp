// --set pass.param=value: a parameter (or enabled/optional) changed after loading, checked
// exactly as the same value in the file would be.
#include "engine/config/config_check.h"

namespace ag::config {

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
    const nodes::NodeType* t = registry_of(g).find(n->type);
    // Checked exactly as the file is: same messages, with the pointer the value would have
    // in the file.
    Ctx c{head + ": " + g.path, g.dir};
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

} // namespace ag::config
