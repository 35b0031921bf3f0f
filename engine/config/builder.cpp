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

namespace {

// One build: what each reference resolves to so far, and why the unavailable ones are.
class GraphBuild {
  public:
    GraphBuild(const GraphConfig& config, const SceneInfo& scene)
        : config_(config), scene_(scene), types_(registry_of(config)) {}

    BuiltGraph run() {
        if (scene_.scene)
            render_scene();
        else
            import_scene();
        derive_motion();
        for (const NodeDesc* n : dependency_order(config_))
            add_node(*n);
        mark_outputs();
        return std::move(out_);
    }

  private:
    nodes::BuildContext context(const std::string& id, const nodes::Params& params) {
        nodes::BuildContext ctx{out_.graph, id, {}, params, config_.dir, {}};
        ctx.constants = &out_.constants;
        ctx.scene = scene_.scene;
        ctx.camera = scene_.camera ? &*scene_.camera : nullptr;
        ctx.width = scene_.width;
        ctx.height = scene_.height;
        return ctx;
    }

    // The scene slots some pass or output reads.
    std::set<std::string> read_slots() const {
        std::set<std::string> read;
        for (const NodeDesc& n : config_.nodes)
            for (auto& [slot, ref] : n.inputs)
                if (ref.rfind("scene.", 0) == 0) read.insert(ref.substr(6));
        for (auto& [name, ref] : config_.outputs)
            if (ref.rfind("scene.", 0) == 0) read.insert(ref.substr(6));
        return read;
    }

    // A scene to render: its G-buffer pass, for only the slots somebody reads.
    void render_scene() {
        nodes::BuildContext ctx = context("scene", nodes::Params());
        std::set<std::string> read = read_slots();
        if (read.count("motion")) read.insert("depth"); // the sky's motion reads it
        ctx.wanted_outputs.assign(read.begin(), read.end());
        const nodes::NodeType* gbuffer = types_.find("gbuffer");
        if (!gbuffer)
            fail_config(config_.path + ": the scene needs the node type 'gbuffer', which the "
                                       "registry the config was loaded with does not have");
        gbuffer->build(ctx);
        for (const std::string& slot : scene_slots()) {
            auto it = ctx.outputs.find(slot);
            if (it != ctx.outputs.end())
                available_["scene." + slot] = it->second;
            else
                unavailable_["scene." + slot] = "the scene renders no " + slot;
        }
        // The raster's motion knows the objects' transforms but not the sky's: that one
        // comes from the camera's rotation, as derive_motion's does.
        if (auto m = ctx.outputs.find("motion"); m != ctx.outputs.end()) {
            available_["scene.motion"] =
                nodes::motion_from_depth(ctx, available_.at("scene.depth"), m->second);
            out_.notes.push_back("scene.motion from the G-buffer's camera and object transforms "
                                 "(the sky's from the camera's rotation)");
        }
    }

    // Images from outside: one imported image per slot the scene has, in the table's format.
    void import_scene() {
        for (const std::string& slot : scene_slots()) {
            const std::string ref = "scene." + slot;
            if (!scene_.slots.count(slot)) {
                unavailable_[ref] = "the scene provides no " + slot;
                continue;
            }
            graph::ImageDesc d;
            d.format = scene_format(slot);
            d.size = graph::SizeSpec::absolute(scene_.width, scene_.height);
            available_[ref] = out_.graph.import_image(scene_resource(slot), d);
        }
        // Depth without normals: reconstruct them, when somebody needs them and the camera
        // is known.
        if (read_slots().count("normal") && !scene_.slots.count("normal") &&
            scene_.slots.count("depth")) {
            if (scene_.camera) {
                nodes::BuildContext ctx = context("scene", nodes::Params());
                available_["scene.normal"] =
                    nodes::normals_from_depth(ctx, available_["scene.depth"]);
                unavailable_.erase("scene.normal");
                out_.notes.push_back("scene.normal reconstructed from scene.depth (the input "
                                     "has no normals)");
            } else {
                unavailable_["scene.normal"] =
                    "the scene provides no normal, and without a camera (--camera) they cannot "
                    "be reconstructed from depth";
            }
        }
        // Sanitise the colour once, so no node sees NaN, Inf or negative light. (A rendered
        // scene's colour is finite by construction: its shader clamps.)
        if (available_.count("scene.color")) {
            nodes::BuildContext ctx = context("scene", nodes::Params());
            const ResourceId raw = available_["scene.color"];
            const ResourceId clean = ctx.image_like("color.sanitized", raw);
            ctx.compute("sanitize", {.shader = "sanitize.comp",
                                     .uses = {{"src", raw, graph::Usage::StorageRead},
                                              {"dst", clean, graph::Usage::StorageWrite}},
                                     .cover = clean});
            available_["scene.color"] = clean;
        }
    }

    // Motion nobody supplied, where somebody reads it: the camera's, for still surfaces,
    // from depth and the frame constants (object motion needs its producer: the raster).
    void derive_motion() {
        if (!read_slots().count("motion") || available_.count("scene.motion")) return;
        if (!available_.count("scene.depth") || !scene_.camera) {
            unavailable_["scene.motion"] = "the scene provides no motion, and without depth and "
                                           "a camera it cannot be derived";
            return;
        }
        nodes::BuildContext ctx = context("scene", nodes::Params());
        available_["scene.motion"] = nodes::motion_from_depth(ctx, available_["scene.depth"]);
        unavailable_.erase("scene.motion");
        out_.notes.push_back("scene.motion derived from scene.depth and the camera's motion "
                             "(surfaces taken as still)");
    }

    // A pass whose node does not run: its main input flows on to its main output.
    void bypass(const NodeDesc& n, const nodes::NodeType& type, const nodes::BuildContext& ctx,
                const std::string& why) {
        out_.notes.push_back("pass '" + n.id + "' bypassed: " + why);
        for (const nodes::SlotSpec& s : type.outputs)
            unavailable_[n.id + "." + s.name] = "'" + n.id + "' is bypassed";
        if (auto main = ctx.inputs.find("color"); main != ctx.inputs.end()) {
            available_[n.id + ".color"] = main->second;
            unavailable_.erase(n.id + ".color");
        }
    }

    void add_node(const NodeDesc& n) {
        const nodes::NodeType* type = types_.find(n.type);
        nodes::BuildContext ctx = context(n.id, nodes::Params(n.params));
        ctx.type = type;
        std::string missing, missing_slot;
        std::vector<std::string> left_out; // noted only if the pass runs
        for (auto& [slot, ref] : n.inputs) {
            const nodes::SlotSpec* spec = nullptr;
            for (const nodes::SlotSpec& sl : type->inputs)
                if (sl.name == slot) spec = &sl;
            if (auto it = available_.find(ref); it != available_.end()) {
                ctx.inputs[slot] = it->second;
            } else if (spec && !spec->required) {
                // An optional slot whose source is absent is left unwired: the node runs
                // without it (ssr without a material input uses its roughness parameter).
                left_out.push_back("pass '" + n.id + "': optional input '" + slot + "' (" + ref +
                                   ") left out: " + unavailable_[ref]);
            } else if (missing.empty()) {
                missing = "input '" + slot + "' (" + ref + "): " + unavailable_[ref];
                missing_slot = slot;
            }
        }
        // A disabled pass needs nothing from the scene: it is bypassed either way.
        if (!n.enabled) return bypass(n, *type, ctx, "disabled");
        if (!missing.empty()) {
            if (!n.optional)
                fail_config(
                    config_.path + ": " + n.pointer + "/inputs/" + missing_slot + ": pass '" +
                    n.id + "' cannot run: " + missing +
                    " (mark the pass \"optional\": true to bypass it when the input is absent)");
            return bypass(n, *type, ctx, missing);
        }
        out_.notes.insert(out_.notes.end(), left_out.begin(), left_out.end());
        type->build(ctx);
        for (const nodes::SlotSpec& s : type->outputs) {
            auto it = ctx.outputs.find(s.name);
            if (it == ctx.outputs.end())
                fail_runtime("node type " + n.type + " did not produce its output '" + s.name +
                             "'");
            available_[n.id + "." + s.name] = it->second;
        }
    }

    void mark_outputs() {
        for (auto& [name, ref] : config_.outputs) {
            auto it = available_.find(ref);
            if (it == available_.end())
                fail_config(config_.path + ": /outputs/" + name + ": '" + ref +
                            "' is unavailable: " + unavailable_[ref]);
            out_.graph.mark_output(it->second);
            out_.outputs.emplace_back(name, it->second);
        }
    }

    const GraphConfig& config_;
    const SceneInfo& scene_;
    const nodes::Registry& types_;
    BuiltGraph out_;
    // What each reference resolves to; a missing entry with a reason = unavailable.
    std::map<std::string, ResourceId> available_;
    std::map<std::string, std::string> unavailable_;
};

} // namespace

BuiltGraph build_graph(const GraphConfig& config, const SceneInfo& scene) {
    return GraphBuild(config, scene).run();
}

} // namespace ag::config
