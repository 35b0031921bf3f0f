#pragma once
// A rendered scene played over a sequence (`afterglow run --scene shot.glb --frames A-B
// [--fps N] [--camera-path path.json]`): frame f is the scene at time (f - A) / fps
// seconds, so the range's first frame shows the animation's start. The glTF file's
// animation moves its objects and its camera; a camera path file moves the camera
// instead (of the demo scene too).
#include "engine/scene/animation.h"
#include "samples/cli/args.h"

#include <optional>
#include <string>

namespace ag::cli {

struct SceneMotion {
    std::optional<scene::Animation> scene;       // the glTF's animation, if it has channels
    std::optional<scene::Animation> camera_path; // --camera-path
    std::string description;                     // "animation 'Take' (2.5 s)", for the log
    // The poses of time t (seconds from the range's first frame).
    scene::FramePose at(double t) const;
};

// From the glTF's animation as loaded (empty: none) and --camera-path, with `fps` for a path
// timed in frames. Throws ag::Error (InputData) for a bad path file.
SceneMotion scene_motion(const Args& a, scene::Animation gltf, double fps);

} // namespace ag::cli
