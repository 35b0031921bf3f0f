#pragma once
// What an effect node is: its slots, its parameter table, and how it adds compute passes
// to the render graph. Nodes never place barriers and never order themselves: they declare
// uses, and the graph compiler decides the rest.
#include "engine/graph/graph.h"
#include "engine/io/image.h"
#include "engine/scene/scene.h"

#include "afterglow_generated/frame_constants.h"

#include <array>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ag::nodes {

enum class ParamType { Number, Integer, Boolean, Enum, String, Path };
const char* param_type_name(ParamType t);

struct ParamSpec {
    std::string name;
    ParamType type = ParamType::Number;
    nlohmann::json default_value; // null: optional, no default
    std::string doc;
    std::string unit; // "EV", "m", "mm", "px", ... (also in the name: _ev, _m, _mm, _px)
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    std::vector<std::string> choices; // Enum
    std::vector<std::string> defines; // Enum: what choices[i] adds to the shader ("" = nothing)
};

// The parameter table's vocabulary: one call per parameter, read as a list. Ranges are
// inclusive; an absent end is unbounded.
struct Range {
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
};
// A real number; `def` null = optional, no default (Params::has says whether it was given).
ParamSpec number(std::string name, nlohmann::json def, Range range, std::string unit,
                 std::string doc);
ParamSpec integer(std::string name, nlohmann::json def, Range range, std::string unit,
                  std::string doc);
ParamSpec flag(std::string name, bool def, std::string doc);
ParamSpec text(std::string name, nlohmann::json def, std::string doc);
ParamSpec path(std::string name, std::string doc); // relative to the config file
// One named value of a choice and the shader define it selects ("" = none): the name and
// its define stand side by side, so the enum cannot drift from the shader's numbering.
struct Choice {
    std::string name;
    std::string define;
};
ParamSpec choice(std::string name, std::string def, std::vector<Choice> values, std::string doc);
// Choices numbered as a shader's `#if KEY == i` expects: {"a", "b"} → KEY=0, KEY=1.
std::vector<Choice> numbered(const std::string& key, std::vector<std::string> names);

struct SlotSpec {
    std::string name;
    std::string doc;
    bool required = true;
};

class Params {
  public:
    explicit Params(nlohmann::json values = nlohmann::json::object()) : v_(std::move(values)) {}
    double number(const std::string& n) const { return v_.at(n).get<double>(); }
    int integer(const std::string& n) const { return v_.at(n).get<int>(); }
    bool boolean(const std::string& n) const { return v_.at(n).get<bool>(); }
    std::string text(const std::string& n) const { return v_.at(n).get<std::string>(); }
    bool has(const std::string& n) const { return v_.contains(n) && !v_.at(n).is_null(); }
    const nlohmann::json& json() const { return v_; }

  private:
    nlohmann::json v_;
};

// Data a node supplies for one of its imported resources (a LUT, a table): uploaded by the
// pipeline before the first frame and kept for every frame after.
struct ConstantData {
    std::string resource;
    Image image;                // for images
    std::vector<uint8_t> bytes; // for buffers
};

// Per-frame values the pipeline fills before every frame, with no rebuild, into the
// imported buffer kFrameConstants (BuildContext::frame_constants()): the frame's index,
// time, camera (this and the previous frame's), projection and jitter. The struct
// FrameConstants is generated from shaders/include/frame_members.glsl, their one definition.
inline constexpr const char* kFrameConstants = "frame";
// The shader variable of that buffer (frame.glsl), the name a pass bound by name gives its use.
inline constexpr const char* kFrameVariable = "ag_frame";

struct NodeType;

// A compute pass, for BuildContext::compute, the one way nodes build them: `shader` over
// `cover` (its extent in tiles of tile_x x tile_y texels, one workgroup each; or `groups`
// workgroups when there is no cover), `uses` bound by their names (graph::Use::binding),
// push constants (with the C++ struct's member table, AG_PUSH_MEMBER, checked against the
// shader's block) and defines. `pointwise` names its fusable body, `source` its generated text
// (graph::ComputeWork). Written
// with designated initializers, in this order: {.shader = ..., .uses = ..., .cover = out}.
struct PassSpec {
    std::string shader;
    std::vector<std::string> defines;
    std::vector<graph::Use> uses;
    std::vector<uint8_t> push;
    std::vector<graph::PushMember> push_members;
    graph::ResourceId cover = graph::kNoResource;
    uint32_t mip = 0;                        // the mip of `cover` dispatched over
    uint32_t tile_x = 8, tile_y = 8;         // more than the local size: a block per invocation
    std::array<uint32_t, 3> groups{1, 1, 1}; // without a cover
    // Its fusable body; with no `shader`, the body's kernel is generated (pw_main.glsl).
    std::string pointwise;
    std::string source; // generated GLSL compiled instead of the file (`shader` then names it)
};

struct BuildContext {
    graph::Graph& graph;
    std::string id;                                   // the node's id: prefixes its names
    std::map<std::string, graph::ResourceId> inputs;  // slot → resource (absent if optional)
    Params params;                                    // validated, defaults filled in
    std::string config_dir;                           // relative paths resolve here
    std::map<std::string, graph::ResourceId> outputs; // filled in by the node
    std::vector<ConstantData>* constants = nullptr;   // set by the graph builder
    const scene::Scene* scene = nullptr;              // a scene to render, if there is one
    const scene::Camera* camera = nullptr;            // the camera of the frame, if known
    std::vector<std::string> wanted_outputs;          // empty: all (the gbuffer culls slots)
    uint32_t width = 0, height = 0;                   // the frame size
    const NodeType* type = nullptr;                   // set by the graph builder

    // The shader defines the chosen values of these choice parameters select (none for a
    // value bound to "").
    std::vector<std::string> defines_of(std::initializer_list<const char*> choices) const;

    graph::ResourceId input(const std::string& slot) const { return inputs.at(slot); }
    // The size the compiler will give image `r` (graph::extent_of: nodes never walk SizeSpec
    // chains themselves).
    graph::Extent extent(graph::ResourceId r) const { return graph::extent_of(graph, r); }
    // A new image named "<id>.<name>", by default the size of `like` in RGBA16F.
    graph::ResourceId image_like(const std::string& name, graph::ResourceId like,
                                 graph::Format format = graph::Format::RGBA16F, uint32_t num = 1,
                                 uint32_t den = 1);
    // An imported image / buffer named "<id>.<name>" whose contents the node supplies now.
    graph::ResourceId constant_image(const std::string& name, Image data, graph::Format format);
    graph::ResourceId constant_buffer(const std::string& name, std::vector<uint8_t> bytes);
    // The frame constants buffer (BufferRead it; shared by every temporal node).
    graph::ResourceId frame_constants();
    // A history pair (graph::Graph::add_history) of images named "<id>.<name>.prev/.next",
    // the frame's size: read prev, write next.
    std::pair<graph::ResourceId, graph::ResourceId> history_image(const std::string& name,
                                                                  graph::Format format);
    std::pair<graph::ResourceId, graph::ResourceId> history_buffer(const std::string& name,
                                                                   uint64_t bytes);
    // Adds a compute pass (PassSpec) named "<id>" or "<id>.<suffix>".
    graph::PassId compute(const std::string& suffix, PassSpec spec);
    // Adds a raster pass, named likewise (only the G-buffer draws).
    graph::PassId raster(const std::string& suffix, std::vector<graph::Use> uses,
                         graph::RasterWork draw);
    // The common shape: one pointwise pass from input `src` to a new image `out`; `body`
    // names its fusable body, shaders/include/pw_<body>.glsl (graph::ComputeWork::pointwise).
    // An empty `shader` runs the body's generated kernel (PassSpec::pointwise).
    graph::ResourceId pointwise(const std::string& shader, graph::ResourceId src,
                                std::vector<std::string> defines, std::vector<uint8_t> push,
                                graph::Format out_format = graph::Format::RGBA16F,
                                const std::string& body = "");
};

struct NodeType {
    std::string name;
    std::string doc;
    std::vector<SlotSpec> inputs;  // the main slot "color" comes first
    std::vector<SlotSpec> outputs; // likewise
    std::vector<ParamSpec> params;
    std::function<void(BuildContext&)> build;
    const ParamSpec* param(const std::string& n) const;
};

} // namespace ag::nodes
