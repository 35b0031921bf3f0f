// scene.motion derived from depth and the camera's motion (engine/nodes/view.h,
// shaders/motion_from_depth.comp) against the closed form of a pinhole camera: a known
// translation in front of a plane, a known rotation under the sky, and the first frame
// (no motion). The convention (docs/scene-input.md): pixel + motion.xy = where the surface
// was in the previous frame.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_math.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <gtest/gtest.h>

namespace ag {
namespace {

const char* kMotionGraph = R"({"version": "1.0",
  "passes": [{"id": "g", "type": "gamma", "inputs": {"color": "scene.color"}}],
  "outputs": {"final": "g.color", "motion": "scene.motion"}})";

constexpr uint32_t kW = 48, kH = 32;
constexpr double kYfov = 0.8;

class Motion : public test::VulkanTest {
  protected:
    Pipeline make() {
        config::SceneInfo info;
        info.width = kW;
        info.height = kH;
        info.slots = {"color", "depth"};
        scene::Camera cam;
        cam.yfov = float(kYfov);
        info.camera = cam;
        return Pipeline(*ctx, *shaders, config::parse(kMotionGraph, "motion.json"), info);
    }
    static FrameInputs frame(float depth, const scene::Mat4& pose) {
        FrameInputs in;
        in.color = Image(kW, kH, 4, 0.5f);
        in.depth = Image(kW, kH, 1, depth);
        in.camera_pose = pose;
        return in;
    }
};

// The camera's pose (world from camera): a translation, or a turn about +Y.
scene::Mat4 moved(double x, double yaw) {
    scene::Mat4 m = scene::identity();
    m[0] = float(std::cos(yaw));
    m[2] = float(-std::sin(yaw));
    m[8] = float(std::sin(yaw));
    m[10] = float(std::cos(yaw));
    m[12] = float(x);
    return m;
}

// Pinhole maths in fp64: the view-space direction through a pixel centre and back.
struct Pinhole {
    double tx = std::tan(0.5 * kYfov) * double(kW) / kH, ty = std::tan(0.5 * kYfov);
    void ray(double px, double py, double v[3]) const {
        v[0] = ((px / kW) * 2 - 1) * tx;
        v[1] = -((py / kH) * 2 - 1) * ty;
        v[2] = -1;
    }
    void project(const double v[3], double& px, double& py) const {
        px = ((v[0] / -v[2]) / tx * 0.5 + 0.5) * kW;
        py = (-(v[1] / -v[2]) / ty * 0.5 + 0.5) * kH;
    }
};

} // namespace

// One pixel of camera translation: the camera moves +dx; a point at depth z was, in the
// previous frame's image, f * dx / z pixels further right (f = W / (2 tan(fov_x / 2))).
// Tolerance 1e-3 px: fp32 of positions of a few metres and an inverse per pixel.
TEST_F(Motion, ATranslationMovesAPlaneByTheClosedForm) {
    Pipeline p = make();
    const double dx = 0.25, z = 4.0;
    p.run(frame(float(z), moved(0, 0)));
    const Image first = p.output("motion");
    // The first frame is its own previous one: 0, up to the rounding of view * view^-1.
    for (size_t i = 0; i < first.pixel_count(); ++i) {
        ASSERT_NEAR(first.data[i * 4 + 0], 0.0f, 1e-4) << "the first frame has no previous one";
        ASSERT_NEAR(first.data[i * 4 + 1], 0.0f, 1e-4);
    }
    p.run(frame(float(z), moved(dx, 0)));
    const Image m = p.output("motion");
    const double expect_x = double(kW) / (2.0 * Pinhole().tx) * dx / z;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const float* v = &m.data[(size_t(y) * kW + x) * 4];
            ASSERT_NEAR(v[0], expect_x, 1e-3) << x << "," << y;
            ASSERT_NEAR(v[1], 0.0, 1e-3) << x << "," << y;
            ASSERT_EQ(v[3], 1.0f) << "in front of the previous camera";
        }
}

// A turn under the sky (depth 1e10, Blender's): directions move by the rotation alone.
// The previous camera saw direction R_prev^-1 R_this d; projected in fp64 here.
TEST_F(Motion, ARotationMovesTheSkyAsDirections) {
    Pipeline p = make();
    const double yaw = 3.0 * 3.14159265358979 / 180.0;
    p.run(frame(1e10f, moved(0, 0)));
    p.run(frame(1e10f, moved(0, yaw)));
    const Image m = p.output("motion");
    const Pinhole cam;
    for (uint32_t y = 0; y < kH; y += 3)
        for (uint32_t x = 0; x < kW; x += 5) {
            double d[3];
            cam.ray(x + 0.5, y + 0.5, d);
            // this camera's view -> world (turned by yaw about +Y) -> the previous view (identity)
            const double c = std::cos(yaw), s = std::sin(yaw);
            const double w[3] = {c * d[0] + s * d[2], d[1], -s * d[0] + c * d[2]};
            double px, py;
            cam.project(w, px, py);
            const float* v = &m.data[(size_t(y) * kW + x) * 4];
            ASSERT_NEAR(v[0], px - (x + 0.5), 2e-3) << x << "," << y;
            ASSERT_NEAR(v[1], py - (y + 0.5), 2e-3) << x << "," << y;
        }
}

// Without depth there is nothing to derive it from: a clear message naming the reference.
TEST_F(Motion, WithoutDepthItIsUnavailable) {
    config::SceneInfo info;
    info.width = kW;
    info.height = kH;
    try {
        Pipeline p(*ctx, *shaders, config::parse(kMotionGraph, "motion.json"), info);
        FAIL() << "built without depth";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("scene.motion"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("without depth"), std::string::npos) << e.what();
    }
}

} // namespace ag
