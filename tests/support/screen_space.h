#pragma once
// The ray tracer's primary images as a pipeline's inputs, for the screen-space nodes: their
// error against the ray-traced ground truth is then the method's alone (the colour, depth
// and normals they start from are exact).
#include "engine/config/builder.h"
#include "engine/pipeline.h"
#include "support/raytracer.h"

namespace ag::test {

struct PrimaryInput {
    config::SceneInfo info; // slots color, depth (+ normal), the camera, no scene to render
    FrameInputs frame;
};

inline PrimaryInput primary_input(const rt::PrimaryImages& p, const scene::Camera& camera,
                                  bool with_normals = true) {
    PrimaryInput in;
    in.info.width = p.color.width;
    in.info.height = p.color.height;
    in.info.slots = {"color", "depth"};
    in.info.camera = camera;
    in.frame.color = p.color;
    in.frame.depth = p.depth;
    if (with_normals) {
        in.info.slots.insert("normal");
        in.frame.normal = p.normal;
    }
    return in;
}

} // namespace ag::test
