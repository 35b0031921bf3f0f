#include "engine/config/builder.h"

#include "engine/base/error.h"
#include "engine/base/scene_slots.h"
#include "engine/nodes/node.h"
#include "engine/nodes/view.h"

#include <map>

namespace ag::config {

using graph::Format;
using graph::ResourceId;

std::string scene_resource(const std::string& slot) {
    return "scene." + slot;
}

namespace {

Format scene_format(const std::string& slot) {
    switch (find_scene_slot(slot)->storage) {
    case SlotStorage::R32F:
        return Format::R32F;
    case SlotStorage::RGBA16F:
        return Format::RGBA16F;
    case SlotStorage::RGBA32F:
        return Format::RGBA32F;
    }
    return Format::RGBA32F;
}

} // namespace

BuiltGraph build_graph(const GraphConfig& config, const SceneInfo& scene) {
    BuiltGraph out;
    graph::Graph& g = out.graph;
    const nodes::Registry& types = registry_of(config);
    // What each reference resolves to; a missing entry with a reason = unavailable.
    std::map<std::string, ResourceId> available;
    std::map<std::string, std::string> unavailable;

    auto context = [&](const std::string& id, const nodes::Params& params) {
        nodes::BuildContext ctx{g, id, {}, params, config.dir, {}};
        ctx.constants = &out.constants;
        ctx.scene = scene.scene;
        ctx.camera = scene.camera ? &*scene.camera : nullptr;
        ctx.width = scene.width;
        ctx.height = scene.height;
        return ctx;
    };

    // The scene slots some pass or output reads.
    std::set<std::string> read;
    for (const NodeDesc& n : config.nodes)
        for (auto& [slot, ref] : n.inputs)
            if (ref.rfind("scene.", 0) == 0) read.insert(ref.substr(6));
    for (auto& [name, ref] : config.outputs)
        if (ref.rfind("scene.", 0) == 0) read.insert(ref.substr(6));

    if (scene.scene) {
        // Render only the slots somebody reads.
        nodes::BuildContext ctx = context("scene", nodes::Params());
        ctx.wanted_outputs.assign(read.begin(), read.end());
        const nodes::NodeType* gbuffer = types.find("gbuffer");
        if (!gbuffer)
            fail_config(config.path + ": the scene needs the node type 'gbuffer', which the "
                                      "registry the config was loaded with does not have");
        gbuffer->build(ctx);
        for (const std::string& slot : scene_slots()) {
            auto it = ctx.outputs.find(slot);
            if (it != ctx.outputs.end())
                available["scene." + slot] = it->second;
            else
                unavailable["scene." + slot] = "the scene renders no " + slot;
        }
    } else {
        for (const std::string& slot : scene_slots()) {
            const std::string ref = "scene." + slot;
            if (!scene.slots.count(slot)) {
                unavailable[ref] = "the scene provides no " + slot;
                continue;
            }
            graph::ImageDesc d;
            d.format = scene_format(slot);
            d.size = graph::SizeSpec::absolute(scene.width, scene.height);
            const ResourceId id = g.import_image(scene_resource(slot), d);
            available[ref] = id;
        }
        // Depth without normals: reconstruct them, when somebody needs them and the camera
        // is known.
        if (read.count("normal") && !scene.slots.count("normal") && scene.slots.count("depth")) {
            if (scene.camera) {
                nodes::BuildContext ctx = context("scene", nodes::Params());
                available["scene.normal"] =
                    nodes::normals_from_depth(ctx, available["scene.depth"]);
                unavailable.erase("scene.normal");
                out.notes.push_back("scene.normal reconstructed from scene.depth (the input has "
                                    "no normals)");
            } else {
                unavailable["scene.normal"] =
                    "the scene provides no normal, and without a camera (--camera) they cannot "
                    "be reconstructed from depth";
            }
        }
    }
    // Sanitise a colour input once, so no node sees NaN, Inf or negative light. (A rendered
    // scene's colour is finite by construction: its shader clamps.)
    if (!scene.scene && available.count("scene.color")) {
        graph::ImageDesc d;
        d.size = graph::SizeSpec::like(available["scene.color"]);
        const ResourceId clean = g.create_image("scene.color.sanitized", d);
        graph::Pass p;
        p.name = "scene.sanitize";
        p.shader = "sanitize.comp";
        p.uses = {{available["scene.color"], graph::Usage::StorageRead},
                  {clean, graph::Usage::StorageWrite}};
        p.dispatch.cover = clean;
        g.add_pass(p);
        available["scene.color"] = clean;
    }

    for (const NodeDesc* n : dependency_order(config)) {
        const nodes::NodeType* type = types.find(n->type);
        nodes::BuildContext ctx = context(n->id, nodes::Params(n->params));
        ctx.type = type;
        std::string missing, missing_slot;
        std::vector<std::string> left_out; // noted only if the pass runs
        for (auto& [slot, ref] : n->inputs) {
            const nodes::SlotSpec* spec = nullptr;
            for (const nodes::SlotSpec& sl : type->inputs)
                if (sl.name == slot) spec = &sl;
            if (auto it = available.find(ref); it != available.end()) {
                ctx.inputs[slot] = it->second;
            } else if (spec && !spec->required) {
                // An optional slot whose source is absent is left unwired: the node runs
                // without it (ssr without a material input uses its roughness parameter).
                left_out.push_back("pass '" + n->id + "': optional input '" + slot + "' (" + ref +
                                   ") left out: " + unavailable[ref]);
            } else if (missing.empty()) {
                missing = "input '" + slot + "' (" + ref + "): " + unavailable[ref];
                missing_slot = slot;
            }
        }
        const std::string main_ref = n->id + ".color";
        auto bypass = [&](const std::string& why) {
            out.notes.push_back("pass '" + n->id + "' bypassed: " + why);
            auto main = ctx.inputs.find("color");
            for (const nodes::SlotSpec& s : type->outputs)
                unavailable[n->id + "." + s.name] = "'" + n->id + "' is bypassed";
            if (main != ctx.inputs.end()) {
                available[main_ref] = main->second;
                unavailable.erase(main_ref);
            }
        };
        // A disabled pass needs nothing from the scene: it is bypassed either way.
        if (!n->enabled) {
            bypass("disabled");
            continue;
        }
        if (!missing.empty()) {
            if (!n->optional)
                fail_config(
                    config.path + ": " + n->pointer + "/inputs/" + missing_slot + ": pass '" +
                    n->id + "' cannot run: " + missing +
                    " (mark the pass \"optional\": true to bypass it when the input is absent)");
            bypass(missing);
            continue;
        }
        out.notes.insert(out.notes.end(), left_out.begin(), left_out.end());
        type->build(ctx);
        for (const nodes::SlotSpec& s : type->outputs) {
            auto it = ctx.outputs.find(s.name);
            if (it == ctx.outputs.end())
                fail_runtime("node type " + n->type + " did not produce its output '" + s.name +
                             "'");
            available[n->id + "." + s.name] = it->second;
        }
    }

    for (auto& [name, ref] : config.outputs) {
        auto it = available.find(ref);
        if (it == available.end())
            fail_config(config.path + ": /outputs/" + name + ": '" + ref +
                        "' is unavailable: " + unavailable[ref]);
        g.mark_output(it->second);
        out.outputs.emplace_back(name, it->second);
    }
    return out;
}

} // namespace ag::config
