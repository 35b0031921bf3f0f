#pragma once
// The camera path file (`afterglow run --camera-path path.json`): keyframed camera poses
// that move the camera of the demo scene or of a glTF scene over a sequence.
//
//   {
//     "times": "seconds",             optional: "seconds" (default) or "frames" (key times
//                                     counted in frames of the run's --fps, from its first)
//     "keys": [                       at least one; times >= 0 and strictly increasing
//       {"time": 0, "position": [0, 1.6, 4], "rotation": [0, 0, 0, 1]},
//       {"time": 2, "position": [2, 1.6, 3], "look_at": [0, 1, 0]}
//     ]
//   }
//
// position: the camera's, world space (metres). Each key has exactly one of rotation (a
// quaternion x, y, z, w: world from camera, the camera looking down -Z; normalised here)
// or look_at (a point it looks at, +Y up; not straight above or below it). Between keys:
// glTF LINEAR (positions lerped, rotations slerped the shorter way); before the first key
// the first pose, after the last the last. "$schema" (a string) is ignored, for editors.
//
// Anything else (unknown keys, wrong types, non-finite numbers, times out of order, more
// than kMaxCameraPathKeys keys) is an ag::Error (InputData) naming the file and the JSON
// pointer.
#include "engine/scene/animation.h"

#include <string>

namespace ag::scene {

inline constexpr size_t kMaxCameraPathKeys = 100000;

// As an Animation of one node (the camera: camera_node 0); fps turns "frames" into seconds.
Animation parse_camera_path(const std::string& text, const std::string& path, double fps);
Animation load_camera_path(const std::string& path, double fps);

} // namespace ag::scene
