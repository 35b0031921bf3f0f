#pragma once
// A graph that reads every G-buffer slot through the screen-space nodes (ssao, ssr,
// depth_of_field) and has no temporal node: a node that baked the camera's pose at build
// time would show in the camera-move tests, and one CLI frame is comparable to any frame.
namespace viewer_test {

inline const char* const kScreenSpaceGraph = R"({ "version": "1.0", "passes": [
  { "id": "ao", "type": "ssao",
    "inputs": { "color": "scene.color", "depth": "scene.depth", "normal": "scene.normal" } },
  { "id": "ssr", "type": "ssr", "inputs": { "color": "ao.color", "depth": "scene.depth",
    "normal": "scene.normal", "material": "scene.material" }, "params": { "temporal": "off" } },
  { "id": "dof", "type": "depth_of_field",
    "inputs": { "color": "ssr.color", "depth": "scene.depth" } },
  { "id": "tm", "type": "tonemap", "inputs": { "color": "dof.color" } },
  { "id": "out", "type": "gamma", "inputs": { "color": "tm.color" } } ],
  "outputs": { "final": "out.color" } })";

} // namespace viewer_test
