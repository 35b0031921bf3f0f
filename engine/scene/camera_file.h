#pragma once
// The camera description file (`--camera cam.json`, DESIGN.md "A camera file"): the camera
// of an input that carries none, such as an EXR G-buffer. It mirrors a glTF perspective
// camera, plus the lens:
//
//   {
//     "yfov": 0.6911,            radians, vertical, in (0, pi)
//     "znear": 0.1,              metres, > 0
//     "zfar": 100,               optional, > znear; absent: infinite
//     "aspectRatio": 1.7778,     optional, width / height; absent: the image's
//     "matrix": [16 numbers],    optional, column-major world-from-camera (rotation and
//                                translation only; the camera looks down -Z, +Y up);
//                                absent: identity. Needed when normals are in world space.
//     "focal_length_mm": 35,     optional lens values for depth of field, each > 0
//     "sensor_width_mm": 36,
//     "f_stop": 2.8,
//     "focus_distance_m": 4
//   }
//
// Instead of yfov, focal_length_mm + sensor_width_mm may give the field of view: the
// sensor height is sensor_width_mm / aspect, yfov = 2 atan(height / (2 focal_length_mm)),
// with the aspect from aspectRatio or, when that is absent, image_aspect. Giving both yfov
// and the lens pair is allowed when they agree (to 1%) at the known aspect. "$schema" (a
// string) is accepted and ignored, for editors. Comments (// and /* */) are allowed, as in
// graph configs.
//
// Any other key, a wrong type, an out-of-range value or a syntax error is an ag::Error
// (InputData) naming the file and the JSON pointer (line:column for syntax errors).
#include "engine/scene/scene.h"

#include <string>

namespace ag::scene {

Camera load_camera_file(const std::string& path, float image_aspect = 0.0f);

// The same from text in memory; `path` is only used in messages.
Camera parse_camera_json(const std::string& text, const std::string& path,
                         float image_aspect = 0.0f);

} // namespace ag::scene
