#pragma once
// ssr's temporal path measured against the ray-traced mirror reflection, frame by frame, on a
// still camera and along a moving path: shared by tests/unit/test_ssr_temporal.cpp (which
// asserts on it) and the benchmark (samples/bench/rows_ssr_temporal.cpp, which reports it).
// Every frame's inputs are the ray tracer's own primary images of that frame's camera, so
// the error is the node's alone; the camera's pose reaches the node through
// FrameInputs::camera_pose (the frame constants' cameras, which the reprojection reads).
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_math.h"
#include "support/raytracer.h"
#include "support/screen_space.h"
#include "support/ssr_reference.h"

#include <cmath>
#include <string>
#include <vector>

namespace ag::test::ssr_temporal {

// One frame of a camera path: the camera, the tracer's primary images, the truth, the true
// hits a screen-space method can see, and (from the second frame on) the disoccluded pixels.
struct Frame {
    scene::Camera camera;
    rt::PrimaryImages primary;
    Image truth, visible;
    Image disoccluded; // 1 channel: 1 where this pixel's surface point was hidden or off screen
                       // in the previous frame (all 0 on the first frame)
};

// 1 where the surface point of `cur`'s pixel, seen from `prev_cam`, is off its image or more
// than 2 % of its depth away from what that pixel showed (it was hidden): the pixels with no
// history of their own.
inline Image disocclusion(const rt::PrimaryImages& cur, const scene::Camera& cur_cam,
                          const rt::PrimaryImages& prev, const scene::Camera& prev_cam) {
    const uint32_t w = cur.depth.width, h = cur.depth.height;
    const rt::CameraModel pm(prev_cam, w, h);
    const scene::Mat4 prev_view = scene::view_from_world(prev_cam);
    Image mask(w, h, 1, 0.0f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const float* pos = cur.position.at(x, y);
            if (pos[3] == 0) continue; // the sky has no surface to find
            const scene::Vec3 world =
                scene::transform_point(cur_cam.world_from_camera, {pos[0], pos[1], pos[2]});
            const scene::Vec3 v = scene::transform_point(prev_view, world);
            bool seen = v[2] < -1e-6f;
            if (seen) {
                const double qx = (v[0] / -v[2] / pm.tan_half_x * 0.5 + 0.5) * w;
                const double qy = (-v[1] / -v[2] / pm.tan_half_y * 0.5 + 0.5) * h;
                seen = qx >= 0 && qy >= 0 && qx < w && qy < h;
                if (seen) {
                    const double d = prev.depth.at(uint32_t(qx), uint32_t(qy))[0];
                    seen = std::abs(d + v[2]) <= 0.02 * -v[2];
                }
            }
            mask.at(x, y)[0] = seen ? 0.0f : 1.0f;
        }
    return mask;
}

// The frames of `poses` (world from camera) of scene s, traced at w x h.
inline std::vector<Frame> trace_path(const scene::Scene& s, const std::vector<scene::Mat4>& poses,
                                     uint32_t w, uint32_t h, unsigned threads = 2) {
    const rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    o.threads = threads;
    std::vector<Frame> frames;
    for (const scene::Mat4& pose : poses) {
        Frame f;
        f.camera = s.camera;
        f.camera.world_from_camera = pose;
        f.primary = rt::render_primary(tracer, f.camera, o);
        rt::ReflectionImages r = rt::render_reflection(tracer, f.camera, o, {});
        f.truth = std::move(r.radiance);
        f.visible = visible_hits(f.primary, r.distance, f.camera);
        f.disoccluded = frames.empty() ? Image(w, h, 1, 0.0f)
                                       : disocclusion(f.primary, f.camera, frames.back().primary,
                                                      frames.back().camera);
        frames.push_back(std::move(f));
    }
    return frames;
}

// n frames of the scene's own camera.
inline std::vector<scene::Mat4> still(const scene::Scene& s, size_t n) {
    return std::vector<scene::Mat4>(n, s.camera.world_from_camera);
}

// n frames of a sideways dolly: the camera moves `step_m` per frame along its own x axis,
// keeping its orientation, so near objects slide over far ones (disocclusions at their edges).
inline std::vector<scene::Mat4> strafe(const scene::Scene& s, size_t n, float step_m) {
    std::vector<scene::Mat4> poses;
    for (size_t i = 0; i < n; ++i) {
        scene::Mat4 m = s.camera.world_from_camera;
        for (int r = 0; r < 3; ++r) // column 3 (translation) += step * column 0 (camera x)
            m[12 + r] += float(i) * step_m * m[r];
        poses.push_back(m);
    }
    return poses;
}

// A one-pass graph: ssr with `params` on the scene's colour, depth and normals.
inline std::string graph(const std::string& params) {
    return R"({"version": "1.0", "passes": [{"id": "fx", "type": "ssr", "inputs": {"color":)"
           R"( "scene.color", "depth": "scene.depth", "normal": "scene.normal"}, "params": )" +
           params + R"(}], "outputs": {"reflection": "fx.reflection"}})";
}

// The score over the pixels of `mask` (1 channel, > 0.5) only: the others neither hit nor
// count in the truth.
inline SsrScore score_masked(const Image& reflection, const Image& truth, const Image& visible,
                             const Image& mask) {
    Image r = reflection, t = truth, v = visible;
    for (size_t i = 0; i < mask.pixel_count(); ++i)
        if (!(mask.data[i] > 0.5f)) {
            r.data[i * r.channels + 3] = 0.0f;
            t.data[i * t.channels + 3] = 0.0f;
            v.data[i] = 0.0f;
        }
    return score_reflection(r, t, &v);
}

struct FrameScore {
    SsrScore all;         // every pixel
    SsrScore disoccluded; // the pixels disoccluded in this frame
    Image reflection;     // the node's output
};

// Runs the frames through one pipeline (one history) and scores every frame's output.
inline std::vector<FrameScore> run(vk::Context& ctx, vk::ShaderCompiler& shaders,
                                   const std::vector<Frame>& frames, const std::string& params,
                                   const std::vector<FrameInputs>* inputs = nullptr) {
    const PrimaryInput in = primary_input(frames.front().primary, frames.front().camera);
    Pipeline p(ctx, shaders, config::parse(graph(params), "ssr-temporal"), in.info);
    std::vector<FrameScore> out;
    for (size_t i = 0; i < frames.size(); ++i) {
        const Frame& f = frames[i];
        FrameInputs fi = inputs ? (*inputs)[i] : primary_input(f.primary, f.camera).frame;
        fi.camera_pose = f.camera.world_from_camera;
        p.run(fi);
        FrameScore s;
        s.reflection = p.output("reflection");
        s.all = score_reflection(s.reflection, f.truth, &f.visible);
        s.disoccluded = score_masked(s.reflection, f.truth, f.visible, f.disoccluded);
        out.push_back(std::move(s));
    }
    return out;
}

// The miss measure of the report: the share of the true hits not found.
inline double misses(const SsrScore& s) {
    return 1.0 - s.hit_rate();
}
// The false hits as a share of the true hits.
inline double false_share(const SsrScore& s) {
    return s.truth_hits ? double(s.false_hits) / double(s.truth_hits) : 0.0;
}

} // namespace ag::test::ssr_temporal
