#include "samples/cli/scene_sequence.h"

#include "engine/base/echo.h"
#include "engine/base/json_messages.h"
#include "engine/scene/camera_path.h"

namespace ag::cli {

scene::FramePose SceneMotion::at(double t) const {
    scene::FramePose p;
    if (scene) p = scene::pose_at(*scene, t);
    if (camera_path) p.camera = scene::pose_at(*camera_path, t).camera; // the path wins
    return p;
}

SceneMotion scene_motion(const Args& a, scene::Animation gltf, double fps) {
    SceneMotion m;
    std::string d;
    if (!gltf.channels.empty()) {
        d = "animation " +
            (gltf.name.empty() ? std::string("(unnamed)") : config::echo(gltf.name)) + " (" +
            std::to_string(gltf.channels.size()) + " channels, " +
            config::number_text(gltf.duration()) + " s" + ")";
        m.scene = std::move(gltf);
    }
    if (a.has("--camera-path")) {
        m.camera_path = scene::load_camera_path(a.get("--camera-path"), fps);
        d += (d.empty() ? "" : "; ") + std::string("camera path ") +
             config::echo(a.get("--camera-path")) + " (" +
             config::number_text(m.camera_path->duration()) + " s" + ")";
        if (m.scene && m.scene->camera_node >= 0) d += ", replacing the animated camera";
    }
    m.description = d.empty() ? "no animation: every frame alike" : d;
    return m;
}

} // namespace ag::cli
