#include "samples/cli/scene_input.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/config/cli_values.h"
#include "engine/config/shipped_config.h"
#include "engine/io/exr_layers.h"
#include "engine/scene/camera_file.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/demo_scene.h"
#include "engine/scene/gltf.h"
#include "engine/scene/test_frame.h"
#include "engine/shipped/shipped.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace ag::cli {

// Without --graph: AFTERGLOW_CONFIG_DIR/default.json, else the copy built into the library.
config::GraphConfig default_graph() {
    if (const char* d = std::getenv("AFTERGLOW_CONFIG_DIR"))
        return config::load_file(std::string(d) + "/default.json");
    return shipped::load_config("default.json");
}

graph::CompileOptions compile_options(const Args& a) {
    graph::CompileOptions opts;
    opts.aliasing = !a.has("--no-aliasing");
    opts.fusion = !a.has("--no-fusion");
    opts.lut_bake = a.has("--lut-bake");
    return opts;
}

void parse_size(const std::string& s, uint32_t& w, uint32_t& h) {
    config::parse_size_value(s, w, h);
}

config::GraphConfig load_graph(const Args& a) {
    config::GraphConfig c =
        a.has("--graph") ? config::load_file(a.get("--graph")) : default_graph();
    for (const std::string& s : a.sets)
        config::apply_override(c, s);
    return c;
}

// "R,G,B" names colour; "slot=A,B" switches to another slot, so
// "R,G,B,motion=Vec.X,Vec.Y" names colour and motion, "depth=Z" depth alone.
ChannelOverrides channel_overrides(const Args& a) {
    ChannelOverrides ov;
    if (!a.has("--channels")) return ov;
    std::vector<std::string>* slot = &ov.color;
    std::vector<std::string> depth;
    std::stringstream ss(a.get("--channels"));
    for (std::string c; std::getline(ss, c, ',');) {
        if (const size_t eq = c.find('='); eq != std::string::npos) {
            const std::string key = c.substr(0, eq);
            slot = key == "color"    ? &ov.color
                   : key == "depth"  ? &depth
                   : key == "normal" ? &ov.normal
                   : key == "motion" ? &ov.motion
                                     : nullptr;
            if (!slot)
                fail_config("--channels: no slot '" + config::echo(key) +
                            "' (color, depth, normal, motion)");
            c = c.substr(eq + 1);
        }
        slot->push_back(c);
    }
    if (depth.size() > 1)
        fail_config("--channels: depth takes 1 channel name, got " + std::to_string(depth.size()));
    if (!depth.empty()) ov.depth = depth.front();
    return ov;
}

std::optional<scene::Camera> camera_for(const Args& a, float aspect) {
    if (!a.has("--camera")) return std::nullopt;
    return scene::load_camera_file(a.get("--camera"), aspect);
}

ExrInput read_exr_input(const std::string& path, const ChannelOverrides& channels) {
    ExrInput in;
    const ExrFrame file = read_exr(path, channels);
    SceneFrame sf = map_exr_channels(file, path, channels);
    in.scene.width = sf.color.width;
    in.scene.height = sf.color.height;
    in.description = path + " (" + sf.mapping + ")";
    in.normals_world_space = sf.normal && sf.normals_world_space;
    in.scene.slots = {"color"};
    if (sf.depth) in.scene.slots.insert("depth");
    if (sf.normal) in.scene.slots.insert("normal");
    if (const auto motion = find_motion_channels(file.channel_names, channels.motion)) {
        in.frame.slots["motion"] = motion_image(file, path, *motion);
        in.scene.slots.insert("motion");
        in.description += "; motion=" + config::echo(motion->description, 400);
    }
    in.frame.color = std::move(sf.color);
    in.frame.depth = std::move(sf.depth);
    in.frame.normal = std::move(sf.normal);
    return in;
}

void orient_normals(ExrInput& in, const std::optional<scene::Camera>& camera) {
    if (!in.normals_world_space) return;
    in.normals_world_space = false;
    if (!camera) {
        // Left out: they are reconstructed from depth where a node needs them.
        in.frame.normal.reset();
        in.scene.slots.erase("normal");
        in.description += "; world-space normals ignored (no --camera to turn "
                          "them into view space)";
        return;
    }
    const scene::Mat4 view = scene::view_from_world(*camera);
    Image& normal = *in.frame.normal;
    for (size_t i = 0; i < normal.pixel_count(); ++i) {
        float* n = &normal.data[i * normal.channels];
        const scene::Vec3 v = scene::transform_direction(view, {n[0], n[1], n[2]});
        const float len = scene::length(v);
        for (int c = 0; c < 3; ++c)
            n[c] = len > 0 ? v[size_t(c)] / len : 0.0f;
    }
    in.description += "; world-space normals turned into view space";
}

Loaded load(const Args& a, bool need_pixels) {
    Loaded l;
    if (a.has("--scene") && a.has("--input")) fail_config("--scene and --input: give one of them");
    l.config = load_graph(a);
    if (a.has("--input")) {
        const std::string path = a.get("--input");
        ExrInput in = read_exr_input(path, channel_overrides(a));
        // The camera's default aspect ratio is the frame's.
        const auto camera = camera_for(a, float(in.scene.width) / float(in.scene.height));
        orient_normals(in, camera);
        l.scene = std::move(in.scene);
        l.scene.camera = camera;
        l.frame = std::move(in.frame);
        l.input_description = in.description;
    } else if (a.has("--test-frame")) {
        uint32_t w = 960, h = 540;
        if (a.has("--size")) parse_size(a.get("--size"), w, h);
        l.scene.width = w;
        l.scene.height = h;
        l.input_description = "built-in test frame " + std::to_string(w) + "x" + std::to_string(h);
        if (need_pixels) l.frame.color = make_test_frame(w, h);
    } else {
        // A glTF scene, or the built-in demo scene: rendered by the G-buffer pass.
        const std::string path = a.get("--scene");
        // A sequence plays the file's animation; a single frame shows the rest pose.
        scene::Animation* animation = a.has("--frames") ? &l.animation : nullptr;
        l.rendered = std::make_unique<scene::Scene>(
            path.empty() ? scene::demo_scene() : scene::load_gltf(path, animation));
        for (const std::string& w : l.rendered->warnings) // the loader's notes reach the user
            std::cerr << "afterglow: warning: " << config::echo(path) << ": "
                      << config::echo(w, 400) << "\n";
        uint32_t w = 960, h = 540;
        if (a.has("--size")) parse_size(a.get("--size"), w, h);
        l.scene.width = w;
        l.scene.height = h;
        l.scene.scene = l.rendered.get();
        l.scene.camera = l.rendered->camera;
        if (a.has("--camera"))
            l.scene.camera = scene::load_camera_file(a.get("--camera"), float(w) / float(h));
        l.input_description = (path.empty() ? std::string("built-in demo scene") : path) + " " +
                              std::to_string(w) + "x" + std::to_string(h);
    }
    return l;
}

} // namespace ag::cli
