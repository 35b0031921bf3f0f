// Rows of motion_blur (McGuire et al. 2012) against what a shutter records, centred on the
// frame (shutter 0.5, the default):
//   moving square, at the image rows' size (1920x1080): tests/support/motion_blur_reference.h,
//     a bright square moving 101 px a frame in front of a still textured background, and its
//     shutter average in closed form (fp64);
//   moving camera, at the scene rows' size: the demo scene by the ray tracer's primary
//     colour and depth, the camera moving right and turning left; the input's motion is the
//     pinhole's reprojection (fp64) of each hit into the previous frame's camera, the truth
//     the average of 32 sub-frame renders over the shutter interval.
// Each against the sharp frame's own error (shutter 0: no blur) as the baseline to beat.
#include "rows.h"
#include "support/motion_blur_reference.h"
#include "support/raytracer.h"

#include "engine/scene/demo_scene.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace ag::bench {

namespace {

constexpr int kSubFrames = 32;
constexpr double kShutter = 0.5;

struct Input {
    bool ready = false;
    Row::SceneInput input;
    Image truth;
};

const Row::SceneInput& square_input(Input& d, const Settings& s) {
    if (d.ready) return d.input;
    mbref::MovingSquare sq;
    sq.width = s.width;
    sq.height = s.height;
    sq.side = s.height / 4.0;
    sq.cx = 0.4 * s.width;
    sq.cy = 0.45 * s.height;
    sq.vx = 96.0 * s.height / 1080.0;
    sq.vy = 32.0 * s.height / 1080.0;
    const mbref::Frame f = mbref::frame(sq);
    d.input.frame.color = f.color;
    d.input.frame.depth = f.depth;
    d.input.frame.slots["motion"] = f.motion;
    d.truth = mbref::truth(sq, kShutter);
    d.ready = true;
    return d.input;
}

// The demo camera at time tau (mbref::moving_camera, as the unit test moves the raster's).
scene::Camera camera_at(const scene::Camera& base, double tau) {
    scene::Camera c = base;
    c.world_from_camera = mbref::moving_camera(base.world_from_camera, tau);
    return c;
}

// scene.motion of the tracer's hits: each view-space position taken to the world by this
// frame's camera and projected by the previous frame's (the pinhole in fp64); misses
// (the tracer's sky is black) get none.
Image reprojected_motion(const rt::PrimaryImages& p, const rt::CameraModel& now,
                         const rt::CameraModel& prev) {
    Image m(p.position.width, p.position.height, 4, 0.0f);
    for (uint32_t y = 0; y < m.height; ++y)
        for (uint32_t x = 0; x < m.width; ++x) {
            const float* v = p.position.at(x, y);
            if (v[3] == 0) continue;
            auto axis = [&](double e, double r, double u, double b) {
                return e + r * v[0] + u * v[1] + b * v[2];
            };
            const rt::Vec3d world{axis(now.eye.x, now.right.x, now.up.x, now.back.x),
                                  axis(now.eye.y, now.right.y, now.up.y, now.back.y),
                                  axis(now.eye.z, now.right.z, now.up.z, now.back.z)};
            const rt::Vec3d q = prev.to_view_point(world);
            if (!(q.z < 0)) continue;
            const double px = (q.x / -q.z / prev.tan_half_x * 0.5 + 0.5) * m.width;
            const double py = (-(q.y / -q.z) / prev.tan_half_y * 0.5 + 0.5) * m.height;
            m.at(x, y)[0] = float(px - (x + 0.5));
            m.at(x, y)[1] = float(py - (y + 0.5));
            m.at(x, y)[3] = 1.0f;
        }
    return m;
}

const Row::SceneInput& camera_input(Input& d, const Settings& s) {
    if (d.ready) return d.input;
    const scene::Scene demo = scene::demo_scene();
    const rt::Tracer tracer(demo);
    rt::RenderOptions o;
    o.width = s.scene_width;
    o.height = s.scene_height;
    o.threads = 0;
    const scene::Camera now = camera_at(demo.camera, 0.0), prev = camera_at(demo.camera, -1.0);
    const rt::PrimaryImages p = rt::render_primary(tracer, now, o);
    d.input.frame.color = p.color;
    d.input.frame.depth = p.depth;
    d.input.frame.slots["motion"] = reprojected_motion(p, rt::CameraModel(now, o.width, o.height),
                                                       rt::CameraModel(prev, o.width, o.height));
    d.input.camera = now;
    char key[96];
    std::snprintf(key, sizeof key, "motion_blur_camera_%ux%u_s%d_shutter%.3g", o.width, o.height,
                  kSubFrames, kShutter);
    d.truth = cached_truth(s, key, [&] {
        Image sum(o.width, o.height, 4, 0.0f);
        for (int i = 0; i < kSubFrames; ++i) {
            const double tau = kShutter * ((i + 0.5) / kSubFrames - 0.5);
            const Image c = rt::render_primary(tracer, camera_at(demo.camera, tau), o).color;
            for (size_t k = 0; k < sum.data.size(); ++k)
                sum.data[k] += c.data[k] / kSubFrames;
        }
        return sum;
    });
    d.ready = true;
    return d.input;
}

} // namespace

void motion_blur_rows(std::vector<Row>& r, const Settings& s) {
    auto square = std::make_shared<Input>(), camera = std::make_shared<Input>();
    struct Setting {
        std::string text, params;
        bool is_default;
    };
    const Setting settings[] = {
        {"off (shutter 0: the sharp frame's own error)", R"("shutter":0)", false},
        {"7 samples, max radius 32 px", R"("samples":7)", false},
        {"15 samples, max radius 32 px (defaults)", R"("samples":15)", true},
        {"31 samples, max radius 32 px", R"("samples":31)", false},
        {"15 samples, max radius 16 px", R"("samples":15,"max_radius_px":16)", false},
    };
    for (const bool moving_camera : {false, true})
        for (const Setting& set : settings) {
            const auto d = moving_camera ? camera : square;
            Row row;
            row.node = "motion_blur";
            row.setting =
                std::string(moving_camera ? "moving camera: " : "moving square: ") + set.text;
            row.group = std::string("motion_blur, ") + (moving_camera ? "camera" : "square");
            row.pass_json = R"({"id":"fx","type":"motion_blur","inputs":{"color":"scene.color",)"
                            R"("motion":"scene.motion","depth":"scene.depth"},"params":{)" +
                            set.params + "}}";
            row.is_default = set.is_default;
            if (set.is_default && !moving_camera)
                row.note = "on the moving square fewer samples measure better: the filter's "
                           "error there is its bias at the silhouettes (the square stays too "
                           "opaque over the background it uncovers), which more samples "
                           "resolve rather than hide; on the moving camera 15 samples beat 7";
            row.scene_input = [d, s, moving_camera]() -> const Row::SceneInput& {
                return moving_camera ? camera_input(*d, s) : square_input(*d, s);
            };
            row.measure = [d](const Image& out) {
                return std::vector<Measure>{compare("", out, d->truth, 3)};
            };
            r.push_back(std::move(row));
        }
}

} // namespace ag::bench
