#pragma once
// The measures of temporal anti-aliasing (tests/unit/test_taa_truth.cpp and the benchmark's
// taa rows, samples/bench/rows_taa.cpp), on the pipeline's own G-buffer:
//   - the truth: the same frame supersampled, kTruthGrid^2 = 64 renders of a graph with no
//     anti-aliasing, each with jitter_px set to one cell centre of an 8x8 grid over the
//     pixel, averaged (a box filter over the pixel: what the jittered history converges to);
//   - edge pixels: those whose 64 samples disagree (their luma spans more than kEdgeSpread),
//     the only ones where anti-aliasing can help or hurt;
//   - disoccluded pixels: those whose surface the previous frame did not see, found from
//     the two frames' unjittered depth and camera poses in fp64 (independent of the node);
//   - errors: RMSE over rgb of display-referred linear colour (after the ACES tone curve,
//     before encoding: FXAA's input and what a viewer sees, in [0, 1]).
#include "engine/config/config.h"
#include "engine/io/image.h"
#include "engine/nodes/jitter.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace ag::test::taa {

using nodes::jitter_for_frame;

inline constexpr int kTruthGrid = 8;
inline constexpr double kEdgeSpread = 0.02;

// Graphs on the scene, each output "final": display-referred linear colour. `aa`: "none",
// "fxaa" (fxaa.json's settings) or "taa" (its defaults, with motion and depth).
inline std::string aa_graph(const std::string& aa, const std::string& taa_params = "{}") {
    std::string passes, src = "scene.color";
    if (aa == "taa") {
        passes = R"({"id": "aa", "type": "taa", "inputs": {"color": "scene.color",
          "motion": "scene.motion", "depth": "scene.depth"}, "params": )" +
                 taa_params + "},";
        src = "aa.color";
    }
    passes += R"({"id": "tm", "type": "tonemap", "inputs": {"color": ")" + src +
              R"("}, "params": {"operator": "aces"}})";
    std::string out = "tm.color";
    if (aa == "fxaa") {
        passes += R"(, {"id": "fx", "type": "fxaa", "inputs": {"color": "tm.color"}, "params":
          {"input": "linear", "edge_threshold": 0.166, "edge_threshold_min": 0.0625,
           "subpixel": 0.75}})";
        out = "fx.color";
    }
    return R"({"version": "1.0", "passes": [)" + passes + R"(], "outputs": {"final": ")" + out +
           R"(", "depth": "scene.depth"}})";
}

inline config::SceneInfo scene_info(const scene::Scene& s, uint32_t w, uint32_t h) {
    config::SceneInfo info;
    info.width = w;
    info.height = h;
    info.scene = &s;
    info.camera = s.camera;
    return info;
}

// Frame f of an orbit about `target` (world), deg_per_frame about +Y, from the scene camera.
inline scene::Mat4 orbit_pose(const scene::Scene& s, scene::Vec3 target, int frame,
                              double deg_per_frame) {
    const scene::Mat4& m = s.camera.world_from_camera;
    const double a = frame * deg_per_frame * 3.14159265358979323846 / 180.0;
    const double ex = m[12] - target[0], ez = m[14] - target[2];
    const scene::Vec3 eye = {float(target[0] + std::cos(a) * ex + std::sin(a) * ez), m[13],
                             float(target[2] - std::sin(a) * ex + std::cos(a) * ez)};
    // The camera keeps looking where it looked, turned with it.
    const scene::Vec3 fwd = {-m[8], -m[9], -m[10]};
    const scene::Vec3 f2 = {float(std::cos(a) * fwd[0] + std::sin(a) * fwd[2]), fwd[1],
                            float(-std::sin(a) * fwd[0] + std::cos(a) * fwd[2])};
    return scene::look_at(eye, {eye[0] + f2[0], eye[1] + f2[1], eye[2] + f2[2]});
}

inline double luma(const float* c) {
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

struct Truth {
    Image mean;                 // display-referred linear, 4 channels
    std::vector<uint8_t> edges; // 1 where the samples disagree
    Image depth;                // the unjittered render's depth
};

// Renders truths with one no-AA pipeline (kept: the scene and size stay).
class TruthRenderer {
  public:
    TruthRenderer(vk::Context& ctx, vk::ShaderCompiler& shaders, const scene::Scene& s, uint32_t w,
                  uint32_t h)
        : p_(ctx, shaders, config::parse(aa_graph("none"), "taa-truth.json"), scene_info(s, w, h)) {
    }
    Truth render(const std::optional<scene::Mat4>& pose) {
        Truth t;
        std::vector<double> lo, hi, sum;
        for (int i = 0; i < kTruthGrid * kTruthGrid; ++i) {
            FrameInputs in;
            in.camera_pose = pose;
            in.jitter_px = std::array<float, 2>{float((i % kTruthGrid + 0.5) / kTruthGrid - 0.5),
                                                float((i / kTruthGrid + 0.5) / kTruthGrid - 0.5)};
            p_.run(in);
            const Image img = p_.output("final");
            if (i == 0) {
                t.mean = Image(img.width, img.height, 4, 0.0f);
                lo.assign(img.pixel_count(), 1e30);
                hi.assign(img.pixel_count(), -1e30);
                sum.assign(img.pixel_count() * 4, 0.0);
            }
            for (size_t k = 0; k < img.pixel_count(); ++k) {
                const double l = luma(&img.data[k * 4]);
                lo[k] = std::min(lo[k], l);
                hi[k] = std::max(hi[k], l);
                for (int c = 0; c < 4; ++c)
                    sum[k * 4 + c] += img.data[k * 4 + c];
            }
        }
        for (size_t k = 0; k < sum.size(); ++k)
            t.mean.data[k] = float(sum[k] / (kTruthGrid * kTruthGrid));
        t.edges.resize(lo.size());
        for (size_t k = 0; k < lo.size(); ++k)
            t.edges[k] = hi[k] - lo[k] > kEdgeSpread;
        FrameInputs still;
        still.camera_pose = pose;
        still.jitter_px = std::array<float, 2>{0, 0};
        p_.run(still);
        t.depth = p_.output("depth");
        return t;
    }

  private:
    Pipeline p_;
};

// RMSE over rgb of the pixels where mask is set (all where it is empty).
inline double rmse(const Image& a, const Image& b, const std::vector<uint8_t>& mask = {}) {
    double s = 0;
    size_t n = 0;
    for (size_t k = 0; k < a.pixel_count(); ++k) {
        if (!mask.empty() && !mask[k]) continue;
        for (int c = 0; c < 3; ++c) {
            const double d = double(a.data[k * a.channels + c]) - b.data[k * b.channels + c];
            s += d * d;
        }
        ++n;
    }
    return n ? std::sqrt(s / double(3 * n)) : 0.0;
}

// Pixels of frame `now` whose surface frame `before` did not see: the point its depth
// places, taken into the previous camera, lands off the image or more than 5% away from the
// depth the previous frame has there (its nearest pixel).
inline std::vector<uint8_t> disoccluded(const scene::Camera& cam, const Image& depth_now,
                                        const scene::Mat4& pose_now, const Image& depth_before,
                                        const scene::Mat4& pose_before) {
    const uint32_t w = depth_now.width, h = depth_now.height;
    const double ty = std::tan(0.5 * cam.yfov), tx = ty * scene::aspect_for(cam, w, h);
    const scene::Mat4 prev_view = *scene::invert(pose_before);
    std::vector<uint8_t> out(depth_now.pixel_count(), 0);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const double d = depth_now.at(x, y)[0];
            if (!(d < 1e9)) continue; // the sky is never disoccluded
            const double v[3] = {((x + 0.5) / w * 2 - 1) * tx * d,
                                 -((y + 0.5) / h * 2 - 1) * ty * d, -d};
            double world[3], q[3];
            for (int r = 0; r < 3; ++r)
                world[r] = pose_now[r] * v[0] + pose_now[4 + r] * v[1] + pose_now[8 + r] * v[2] +
                           pose_now[12 + r];
            for (int r = 0; r < 3; ++r)
                q[r] = prev_view[r] * world[0] + prev_view[4 + r] * world[1] +
                       prev_view[8 + r] * world[2] + prev_view[12 + r];
            const double px = (q[0] / -q[2] / tx * 0.5 + 0.5) * w;
            const double py = (-q[1] / -q[2] / ty * 0.5 + 0.5) * h;
            bool seen = q[2] < 0 && px >= 0 && py >= 0 && px < w && py < h;
            if (seen) {
                const double dp = depth_before.at(uint32_t(px), uint32_t(py))[0];
                seen = std::fabs(dp - (-q[2])) <= 0.05 * -q[2];
            }
            out[size_t(y) * w + x] = !seen;
        }
    return out;
}

// ---- the three measures, shared by the tests (which assert the goals) and the bench ----

inline Pipeline aa_pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders, const scene::Scene& s,
                            const std::string& aa, uint32_t w, uint32_t h) {
    return Pipeline(ctx, shaders, config::parse(aa_graph(aa), "taa-" + aa + ".json"),
                    scene_info(s, w, h));
}

// Still camera: edge RMSE of no AA, FXAA and TAA after 1, 4, 8 and 16 frames.
struct Still {
    size_t edge_px = 0;
    double none = 0, fxaa = 0;
    double taa[4] = {};                           // after kStillFrames[i] frames
    Image none_img, fxaa_img, taa_img, truth_img; // the outputs (TAA's after 16 frames)
};
inline constexpr int kStillFrames[4] = {1, 4, 8, 16};
inline Still still_camera(vk::Context& ctx, vk::ShaderCompiler& shaders, const scene::Scene& s,
                          uint32_t w, uint32_t h) {
    Still r;
    const Truth truth = TruthRenderer(ctx, shaders, s, w, h).render(std::nullopt);
    for (uint8_t e : truth.edges)
        r.edge_px += e;
    Pipeline none = aa_pipeline(ctx, shaders, s, "none", w, h);
    Pipeline fxaa = aa_pipeline(ctx, shaders, s, "fxaa", w, h);
    Pipeline taa = aa_pipeline(ctx, shaders, s, "taa", w, h);
    none.run({});
    fxaa.run({});
    r.none_img = none.output("final");
    r.fxaa_img = fxaa.output("final");
    r.none = rmse(r.none_img, truth.mean, truth.edges);
    r.fxaa = rmse(r.fxaa_img, truth.mean, truth.edges);
    for (int n = 1, i = 0; n <= kStillFrames[3]; ++n) {
        taa.run({}); // the pipeline's own jitter phase for frame n - 1
        if (n == kStillFrames[i]) r.taa[i++] = rmse(taa.output("final"), truth.mean, truth.edges);
    }
    r.taa_img = taa.output("final");
    r.truth_img = truth.mean;
    return r;
}

// The orbit (kPathFrames frames, deg_per_frame about `target`): the mean over frames
// kPathSettle.. of the edge RMSE against each frame's truth, and of the RMSE in pixels
// disoccluded during the last kFreshFrames frames (the ghosting measure).
struct Path {
    double edge_none = 0, edge_taa = 0, ghost_none = 0, ghost_taa = 0;
    size_t fresh_px = 0; // disoccluded pixels measured, all frames together
};
inline constexpr int kPathFrames = 24, kPathSettle = 4, kFreshFrames = 4;
inline Path orbit(vk::Context& ctx, vk::ShaderCompiler& shaders, const scene::Scene& s,
                  scene::Vec3 target, double deg_per_frame, uint32_t w, uint32_t h) {
    Path r;
    TruthRenderer truth_renderer(ctx, shaders, s, w, h);
    Pipeline none = aa_pipeline(ctx, shaders, s, "none", w, h);
    Pipeline taa = aa_pipeline(ctx, shaders, s, "taa", w, h);
    std::vector<Truth> truths;
    std::vector<scene::Mat4> poses;
    int measured = 0;
    for (int f = 0; f < kPathFrames; ++f) {
        poses.push_back(orbit_pose(s, target, f, deg_per_frame));
        truths.push_back(truth_renderer.render(poses.back()));
        none.run({.camera_pose = poses.back(), .jitter_px = std::array<float, 2>{0, 0}});
        taa.run({.camera_pose = poses.back()});
        if (f < kPathSettle) continue;
        const Image out_none = none.output("final"), out_taa = taa.output("final");
        r.edge_none += rmse(out_none, truths[f].mean, truths[f].edges);
        r.edge_taa += rmse(out_taa, truths[f].mean, truths[f].edges);
        std::vector<uint8_t> fresh(size_t(w) * h, 0);
        for (int k = f - kFreshFrames + 1; k <= f; ++k) {
            const std::vector<uint8_t> d =
                disoccluded(s.camera, truths[k].depth, poses[k], truths[k - 1].depth, poses[k - 1]);
            for (size_t i = 0; i < d.size(); ++i)
                fresh[i] |= d[i];
        }
        for (uint8_t v : fresh)
            r.fresh_px += v;
        r.ghost_none += rmse(out_none, truths[f].mean, fresh);
        r.ghost_taa += rmse(out_taa, truths[f].mean, fresh);
        ++measured;
    }
    r.edge_none /= measured, r.edge_taa /= measured;
    r.ghost_none /= measured, r.ghost_taa /= measured;
    return r;
}

// Bright lines 0.3 px wide on a dark wall 2 m behind them, still camera: each jittered frame
// shows a line in some phases only.
inline scene::Scene thin_lines(uint32_t h) {
    scene::Scene s;
    s.name = "thin lines";
    s.ambient = {0, 0, 0};
    auto material = [&](float e) {
        scene::Material m;
        m.base_color = {0, 0, 0, 1};
        m.emissive = {e, e, e};
        s.materials.push_back(m);
        return int(s.materials.size()) - 1;
    };
    auto quad = [&](float x0, float x1, float y0, float y1, float z, int mat) {
        scene::Mesh m;
        m.positions = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
        m.normals.assign(4, {0, 0, 1});
        m.indices = {0, 1, 2, 0, 2, 3};
        m.material = mat;
        s.meshes.push_back(m);
    };
    s.camera.yfov = 0.8f;
    const double z = 8.0, px_m = 2 * std::tan(0.5 * s.camera.yfov) * z / h; // a pixel there
    quad(-40, 40, -40, 40, -10, material(0.05f));
    const int line = material(1.0f);
    for (int i = 0; i < 12; ++i) {
        const double x0 = (i * 9.37 - 0.5 * 12 * 9.37) * px_m, half = 0.5 * h * px_m;
        quad(float(x0), float(x0 + 0.3 * px_m), float(-half), float(half), float(-z), line);
    }
    return s;
}

// Temporal stability: the RMS frame-to-frame change of the output over frames 16-31 of a
// still camera, TAA and its own input (no AA with the same jitter phases).
struct Stability {
    double input = 0, taa = 0;
};
inline Stability stability(vk::Context& ctx, vk::ShaderCompiler& shaders, const scene::Scene& s,
                           uint32_t w, uint32_t h) {
    Stability r;
    Pipeline none = aa_pipeline(ctx, shaders, s, "none", w, h);
    Pipeline taa = aa_pipeline(ctx, shaders, s, "taa", w, h);
    Image last_none, last_taa;
    for (uint64_t f = 0; f < 32; ++f) {
        none.run({.jitter_px = jitter_for_frame(f)});
        taa.run({}); // the pipeline's own phase for frame f: the same offset
        Image a = none.output("final"), t = taa.output("final");
        if (f >= 16) {
            r.input += rmse(a, last_none) / 16;
            r.taa += rmse(t, last_taa) / 16;
        }
        last_none = std::move(a);
        last_taa = std::move(t);
    }
    return r;
}

} // namespace ag::test::taa
