// The node interface's vocabulary (parameter tables) and BuildContext, the helpers every
// node type builds its passes with. Node types themselves live in passes/.
#include "engine/nodes/node.h"

#include "engine/base/error.h"

#include <algorithm>

namespace ag::nodes {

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

ParamSpec number(std::string name, nlohmann::json def, Range range, std::string unit,
                 std::string doc) {
    return {std::move(name), ParamType::Number, std::move(def), std::move(doc),
            std::move(unit), range.min,         range.max,      {}};
}

ParamSpec integer(std::string name, nlohmann::json def, Range range, std::string unit,
                  std::string doc) {
    ParamSpec p = number(std::move(name), std::move(def), range, std::move(unit), std::move(doc));
    p.type = ParamType::Integer;
    return p;
}

ParamSpec flag(std::string name, bool def, std::string doc) {
    ParamSpec p;
    p.name = std::move(name);
    p.type = ParamType::Boolean;
    p.default_value = def;
    p.doc = std::move(doc);
    return p;
}

ParamSpec text(std::string name, nlohmann::json def, std::string doc) {
    ParamSpec p;
    p.name = std::move(name);
    p.type = ParamType::String;
    p.default_value = std::move(def);
    p.doc = std::move(doc);
    return p;
}

ParamSpec path(std::string name, std::string doc) {
    ParamSpec p = text(std::move(name), nullptr, std::move(doc));
    p.type = ParamType::Path;
    return p;
}

ParamSpec choice(std::string name, std::string def, std::vector<Choice> values, std::string doc) {
    ParamSpec p;
    p.name = std::move(name);
    p.type = ParamType::Enum;
    p.doc = std::move(doc);
    for (Choice& c : values) {
        p.choices.push_back(std::move(c.name));
        p.defines.push_back(std::move(c.define));
    }
    // A table error, found by the first test that lists the node types.
    if (std::find(p.choices.begin(), p.choices.end(), def) == p.choices.end())
        fail_runtime("parameter '" + p.name + "': default '" + def + "' is not one of its values");
    p.default_value = std::move(def);
    return p;
}

std::vector<Choice> numbered(const std::string& key, std::vector<std::string> names) {
    std::vector<Choice> out;
    for (size_t i = 0; i < names.size(); ++i)
        out.push_back({std::move(names[i]), key + "=" + std::to_string(i)});
    return out;
}

std::vector<std::string>
BuildContext::defines_of(std::initializer_list<const char*> choices) const {
    if (!type) fail_runtime("node '" + id + "': defines_of needs BuildContext::type");
    std::vector<std::string> out;
    for (const char* name : choices) {
        const ParamSpec* spec = type->param(name);
        if (!spec || spec->type != ParamType::Enum)
            fail_runtime("node type " + type->name + ": '" + name + "' is not a choice");
        const std::string value = params.text(name);
        for (size_t i = 0; i < spec->choices.size(); ++i)
            if (spec->choices[i] == value && !spec->defines[i].empty())
                out.push_back(spec->defines[i]);
    }
    return out;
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

graph::ResourceId BuildContext::constant_image(const std::string& name, Image data,
                                               graph::Format format) {
    if (!constants) fail_runtime("node '" + id + "': constant data needs the graph builder");
    graph::ImageDesc d;
    d.format = format;
    d.size = graph::SizeSpec::absolute(data.width, data.height);
    const graph::ResourceId r = graph.import_image(id + "." + name, d);
    constants->push_back({id + "." + name, std::move(data), {}});
    return r;
}

graph::ResourceId BuildContext::constant_buffer(const std::string& name,
                                                std::vector<uint8_t> bytes) {
    if (!constants) fail_runtime("node '" + id + "': constant data needs the graph builder");
    const graph::ResourceId r = graph.import_buffer(id + "." + name, bytes.size());
    constants->push_back({id + "." + name, {}, std::move(bytes)});
    return r;
}

graph::ResourceId BuildContext::frame_constants() {
    const graph::ResourceId r = graph.find_resource(kFrameConstants);
    return r != graph::kNoResource ? r
                                   : graph.import_buffer(kFrameConstants, sizeof(FrameConstants));
}

std::pair<graph::ResourceId, graph::ResourceId> BuildContext::history_image(const std::string& name,
                                                                            graph::Format format) {
    graph::ImageDesc d;
    d.format = format;
    d.size = graph::SizeSpec::absolute(width, height);
    const graph::ResourceId prev = graph.import_image(id + "." + name + ".prev", d);
    const graph::ResourceId next = graph.create_image(id + "." + name + ".next", d);
    graph.add_history(prev, next);
    return {prev, next};
}

std::pair<graph::ResourceId, graph::ResourceId>
BuildContext::history_buffer(const std::string& name, uint64_t bytes) {
    const graph::ResourceId prev = graph.import_buffer(id + "." + name + ".prev", bytes);
    const graph::ResourceId next = graph.create_buffer(id + "." + name + ".next", bytes);
    graph.add_history(prev, next);
    return {prev, next};
}

namespace {

std::string pass_name(const BuildContext& ctx, const std::string& suffix) {
    return suffix.empty() ? ctx.id : ctx.id + "." + suffix;
}

// A pointwise body's kernel on its own, for a pass that names a body but no shader: what a
// hand-written .comp of the body holds (the fusion contract, docs/architecture.md), so a
// per-pixel node needs only its body. Its own reads (uses 2...) bind at AG_PW_B<i> = i.
std::string pointwise_kernel(const std::string& body, size_t uses) {
    std::string s = "#version 460\n"
                    "// Generated by BuildContext::compute (engine/nodes/node.cpp) for pw_" +
                    body +
                    ".glsl.\n"
                    "#extension GL_GOOGLE_include_directive : require\n"
                    "#include \"common.glsl\"\n"
                    "#define AG_PW_FN ag_pw_body\n"
                    "#define AG_PW_PARAMS AgPwBodyParams\n"
                    "#define AG_PW_ID(x) x\n";
    for (size_t i = 2; i < uses; ++i)
        s += "#define AG_PW_B" + std::to_string(i) + " " + std::to_string(i) + "\n";
    return s + "#include \"pw_" + body + ".glsl\"\n#include \"pw_main.glsl\"\n";
}

} // namespace

graph::PassId BuildContext::compute(const std::string& suffix, PassSpec spec) {
    if (spec.shader.empty() && !spec.pointwise.empty() && spec.source.empty()) {
        if (spec.pointwise.rfind("head_", 0) == 0)
            fail_runtime("node '" + id + "': the gather body '" + spec.pointwise +
                         "' needs a .comp of its own");
        spec.shader = "pw_" + spec.pointwise + ".comp"; // its name in plans and messages
        spec.source = pointwise_kernel(spec.pointwise, spec.uses.size());
    }
    graph::Dispatch d{.cover = spec.cover,
                      .mip = spec.mip,
                      .local_x = spec.tile_x,
                      .local_y = spec.tile_y,
                      .groups_x = spec.groups[0],
                      .groups_y = spec.groups[1],
                      .groups_z = spec.groups[2]};
    return graph.add_pass({.name = pass_name(*this, suffix),
                           .uses = std::move(spec.uses),
                           .work = graph::ComputeWork{.shader = std::move(spec.shader),
                                                      .defines = std::move(spec.defines),
                                                      .push_constants = std::move(spec.push),
                                                      .push_members = std::move(spec.push_members),
                                                      .dispatch = d,
                                                      .pointwise = std::move(spec.pointwise),
                                                      .source = std::move(spec.source)}});
}

graph::PassId BuildContext::raster(const std::string& suffix, std::vector<graph::Use> uses,
                                   graph::RasterWork draw) {
    return graph.add_pass(
        {.name = pass_name(*this, suffix), .uses = std::move(uses), .work = std::move(draw)});
}

graph::ResourceId BuildContext::pointwise(const std::string& shader, graph::ResourceId src,
                                          std::vector<std::string> defines,
                                          std::vector<uint8_t> push, graph::Format out_format,
                                          const std::string& body) {
    const graph::ResourceId out = image_like("color", src, out_format);
    compute("", {.shader = shader,
                 .defines = std::move(defines),
                 .uses = {{graph::kPointwiseIn, src, graph::Usage::StorageRead},
                          {graph::kPointwiseOut, out, graph::Usage::StorageWrite}},
                 .push = std::move(push),
                 .cover = out,
                 .pointwise = body});
    return out;
}

} // namespace ag::nodes
