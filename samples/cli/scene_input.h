#pragma once
// What a command runs on: the graph config (with --set applied) and the scene input (an
// EXR frame, a glTF scene, the demo scene or the test frame), from the parsed arguments.
#include "engine/config/builder.h"
#include "engine/io/exr.h"
#include "engine/pipeline.h"
#include "engine/scene/animation.h"
#include "samples/cli/args.h"

#include <memory>
#include <optional>
#include <string>

namespace ag::cli {

config::GraphConfig default_graph();
// --no-aliasing, --no-fusion and --lut-bake, as run and plan take them.
graph::CompileOptions compile_options(const Args& a);
void parse_size(const std::string& s, uint32_t& w, uint32_t& h);

struct Loaded {
    config::GraphConfig config;
    std::unique_ptr<scene::Scene> rendered; // a glTF or the demo scene, drawn by the G-buffer
    config::SceneInfo scene;
    FrameInputs frame;
    std::string input_description;
    scene::Animation animation; // a glTF scene's, read only for a sequence (--frames)
};

// The graph config named by --graph (or the default) with every --set applied.
config::GraphConfig load_graph(const Args& a);

// One EXR frame as the engine's scene inputs: the channels chosen by `channels` (the
// --channels overrides). scene.slots, width and height describe it; scene.camera is left
// unset (the caller loads it once, camera_for). Throws ag::Error (InputData) naming path.
struct ExrInput {
    FrameInputs frame;
    config::SceneInfo scene;
    std::string description;
    bool normals_world_space = false;
};
ExrInput read_exr_input(const std::string& path, const ChannelOverrides& channels);
// World-space normals turned into view space by the camera, or dropped without one (the
// screen-space nodes want view space); the description says which.
void orient_normals(ExrInput& in, const std::optional<scene::Camera>& camera);
ChannelOverrides channel_overrides(const Args& a);
// --camera for an image of this aspect ratio, if given.
std::optional<scene::Camera> camera_for(const Args& a, float aspect);

// need_pixels false: only the description and the scene are wanted (plan).
Loaded load(const Args& a, bool need_pixels);

} // namespace ag::cli
