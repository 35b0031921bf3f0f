// scene.motion written by the G-buffer raster from this and the previous frame's object and
// camera transforms (passes/gbuffer.cpp, shaders/gbuffer.vert/.frag, scene/objects.h),
// against an fp64 ray cast of the same box: each pixel centre's ray meets the box in its
// pose of this frame; that point of the box, carried to its pose of the previous frame and
// seen by the previous camera, is where the pixel was (docs/scene-input.md).
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/objects.h"
#include "support/test_scenes.h"
#include "support/vulkan_test.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <gtest/gtest.h>
#include <optional>

namespace ag {
namespace {

constexpr uint32_t kW = 96, kH = 64;
constexpr double kYfov = 0.8;
const scene::Vec3 kLo{-0.6f, -0.6f, -4.6f}, kHi{0.6f, 0.6f, -3.4f}; // the box at rest

const char* kGraph = R"({"version": "1.0", "passes": [],
  "outputs": {"motion": "scene.motion", "depth": "scene.depth"}})";

using M = std::array<double, 16>; // column-major, fp64

M to64(const scene::Mat4& m) {
    M r{};
    std::copy(m.begin(), m.end(), r.begin());
    return r;
}
std::array<double, 3> apply(const M& m, const std::array<double, 3>& p, double w) {
    return {m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12] * w,
            m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13] * w,
            m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14] * w};
}
// The inverse of a rigid transform (rotation + translation), exactly in fp64.
M rigid_inverse(const M& m) {
    M r{};
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k)
            r[size_t(c * 4 + k)] = m[size_t(k * 4 + c)];
    const std::array<double, 3> t = apply(r, {m[12], m[13], m[14]}, 1);
    r[12] = -t[0], r[13] = -t[1], r[14] = -t[2], r[15] = 1;
    return r;
}

// A turn by `angle` about the unit axis (x, y, z) through `centre`, then a shift.
scene::Mat4 pose(double angle, std::array<double, 3> axis, std::array<double, 3> centre,
                 std::array<double, 3> shift) {
    const double c = std::cos(angle), s = std::sin(angle), x = axis[0], y = axis[1], z = axis[2];
    const double r[3][3] = {
        {c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s},
        {y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s},
        {z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)}};
    scene::Mat4 m = scene::identity();
    for (int row = 0; row < 3; ++row) {
        double t = centre[size_t(row)] + shift[size_t(row)];
        for (int col = 0; col < 3; ++col) {
            scene::element(m, row, col) = float(r[row][col]);
            t -= r[row][col] * centre[size_t(col)];
        }
        scene::element(m, row, 3) = float(t);
    }
    return m;
}

struct Pinhole {
    double ty = std::tan(0.5 * kYfov), tx = ty * double(kW) / kH;
    std::array<double, 3> ray(double px, double py) const {
        return {((px / kW) * 2 - 1) * tx, -((py / kH) * 2 - 1) * ty, -1};
    }
    std::array<double, 2> project(const std::array<double, 3>& v) const {
        return {((v[0] / -v[2]) / tx * 0.5 + 0.5) * kW, (-(v[1] / -v[2]) / ty * 0.5 + 0.5) * kH};
    }
};

struct Frame {
    scene::Mat4 camera = scene::identity(); // world from camera
    scene::Mat4 box = scene::identity();    // world from rest
};

// The expected motion at a pixel centre (x, y), or nullopt where the ray misses the box.
std::optional<std::array<double, 2>> reference(const Frame& now, const Frame& before, double x,
                                               double y) {
    const Pinhole cam;
    const M cam_now = to64(now.camera), rest_from_world = rigid_inverse(to64(now.box));
    const std::array<double, 3> d = cam.ray(x, y);
    // The ray in the box's rest frame, where the box is the axis-aligned kLo..kHi (slabs).
    const std::array<double, 3> o = apply(rest_from_world, apply(cam_now, {0, 0, 0}, 1), 1);
    const std::array<double, 3> dir = apply(rest_from_world, apply(cam_now, d, 0), 0);
    double t0 = 0, t1 = 1e30;
    for (size_t a = 0; a < 3; ++a) {
        const double ta = (kLo[a] - o[a]) / dir[a], tb = (kHi[a] - o[a]) / dir[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
    }
    if (!(t0 <= t1)) return std::nullopt;
    const std::array<double, 3> rest = {o[0] + t0 * dir[0], o[1] + t0 * dir[1], o[2] + t0 * dir[2]};
    const std::array<double, 3> seen =
        apply(rigid_inverse(to64(before.camera)), apply(to64(before.box), rest, 1), 1);
    const std::array<double, 2> p = cam.project(seen);
    return std::array<double, 2>{p[0] - x, p[1] - y};
}

// The sky's expected motion: its direction, seen by this camera and the previous one (only
// their rotations matter).
std::array<double, 2> sky_reference(const Frame& now, const Frame& before, double x, double y) {
    const Pinhole cam;
    const std::array<double, 3> world = apply(to64(now.camera), cam.ray(x, y), 0);
    const std::array<double, 2> p =
        cam.project(apply(rigid_inverse(to64(before.camera)), world, 0));
    return {p[0] - x, p[1] - y};
}

class ObjectMotion : public test::VulkanTest {
  protected:
    scene::Scene box_scene() {
        test::Builder b;
        b.box(kLo, kHi, b.material({0.5f, 0.5f, 0.5f}));
        for (scene::Mesh& m : b.s.meshes)
            m.object = 1; // object 0 stays the still world (nothing here)
        b.s.camera.yfov = float(kYfov);
        b.s.camera.znear = 0.1f;
        return b.s;
    }
    // Renders `before` then `now` and checks every pixel's motion against the reference.
    // Returns how many box pixels lie on its silhouette (a 4-neighbour shows the sky).
    int check(const Frame& before, const Frame& now) {
        const scene::Scene s = box_scene();
        config::SceneInfo info;
        info.width = kW;
        info.height = kH;
        info.scene = &s;
        info.camera = s.camera;
        Pipeline p(*ctx, *shaders, config::parse(kGraph, "object-motion.json"), info);
        for (const Frame* f : {&before, &now}) {
            FrameInputs in;
            in.camera_pose = f->camera;
            in.object_poses = {scene::identity(), f->box};
            p.run(in);
        }
        const Image motion = p.output("motion"), depth = p.output("depth");
        auto drawn = [&](int x, int y) {
            return x >= 0 && y >= 0 && x < int(kW) && y < int(kH) &&
                   depth.data[size_t(y) * kW + size_t(x)] < 1e9f;
        };
        int silhouette = 0, box_pixels = 0;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                const double cx = x + 0.5, cy = y + 0.5;
                const auto expect = reference(now, before, cx, cy);
                // A centre within 0.01 px of the outline may fall either way in fp32.
                bool edge = false;
                const double nudges[4][2] = {{0.01, 0}, {-0.01, 0}, {0, 0.01}, {0, -0.01}};
                for (const auto& o : nudges)
                    edge = edge || reference(now, before, cx + o[0], cy + o[1]).has_value() !=
                                       expect.has_value();
                if (edge) continue;
                const float* m = &motion.data[(size_t(y) * kW + x) * 4];
                EXPECT_EQ(drawn(int(x), int(y)), expect.has_value()) << x << "," << y;
                if (!expect) { // the sky: moved by the camera's rotation alone
                    const std::array<double, 2> sky = sky_reference(now, before, cx, cy);
                    EXPECT_NEAR(m[0], sky[0], 2e-3) << x << "," << y << " (sky)";
                    EXPECT_NEAR(m[1], sky[1], 2e-3) << x << "," << y << " (sky)";
                    continue;
                }
                ++box_pixels;
                const bool rim = !drawn(int(x) - 1, int(y)) || !drawn(int(x) + 1, int(y)) ||
                                 !drawn(int(x), int(y) - 1) || !drawn(int(x), int(y) + 1);
                silhouette += rim;
                // 2e-3 px: fp32 positions of a few metres, interpolated clip coordinates and
                // one division each (test_motion's tolerance for the same projection).
                EXPECT_NEAR(m[0], (*expect)[0], 2e-3) << x << "," << y << (rim ? " (rim)" : "");
                EXPECT_NEAR(m[1], (*expect)[1], 2e-3) << x << "," << y << (rim ? " (rim)" : "");
                EXPECT_EQ(m[3], 1.0f) << x << "," << y;
            }
        EXPECT_GT(box_pixels, 400) << "the box covers a good part of the frame";
        return silhouette;
    }
};

} // namespace

// The box slides 0.1 m right and 0.05 m up between the frames: its front face (depth 3.4 m)
// moves by the pinhole's f * d / z, i.e. the pixel was f * 0.1 / 3.4 px further left.
TEST_F(ObjectMotion, ATranslatingBoxMatchesTheClosedForm) {
    Frame before, now;
    now.box = pose(0, {0, 1, 0}, {0, 0, 0}, {0.1, 0.05, 0});
    EXPECT_GT(check(before, now), 40);
    // The closed form on the front face, the centre pixel: motion = -f * (dx, -dy) / z.
    const double f = kW / (2 * Pinhole().tx);
    const auto centre = reference(now, before, kW / 2 + 0.5, kH / 2 + 0.5);
    ASSERT_TRUE(centre);
    // 1e-6 px: the box and the shift are fp32 numbers (0.1f, 3.4f), the closed form fp64.
    EXPECT_NEAR((*centre)[0], -f * 0.1 / 3.4, 1e-6);
    EXPECT_NEAR((*centre)[1], f * 0.05 / 3.4, 1e-6);
}

// The box turns 4 degrees about a tilted axis through its centre while the camera moves
// and turns 2 degrees: every face moves differently, the silhouette pixels keep the box's
// own motion, and the sky moves with the camera's turn.
TEST_F(ObjectMotion, ARotatingBoxUnderAMovingCameraMatchesTheReference) {
    const double k = 1 / std::sqrt(3.0), deg = 3.14159265358979 / 180;
    Frame before, now;
    before.box = pose(20 * deg, {k, k, k}, {0, 0, -4}, {0, 0, 0});
    now.box = pose(24 * deg, {k, k, k}, {0, 0, -4}, {0, 0, 0});
    now.camera = pose(2 * deg, {0, 1, 0}, {0, 0, 0}, {0.05, 0, 0});
    EXPECT_GT(check(before, now), 40);
}

// A still box under a moving camera: the raster's motion is test_motion's closed form for a
// translation, f * dx / z on the front face.
TEST_F(ObjectMotion, AStillBoxUnderAMovingCameraMatchesTheCamerasMotion) {
    Frame before, now;
    now.camera = pose(0, {0, 1, 0}, {0, 0, 0}, {0.2, 0, 0});
    check(before, now);
    const double f = kW / (2 * Pinhole().tx);
    const auto centre = reference(now, before, kW / 2 + 0.5, kH / 2 + 0.5);
    ASSERT_TRUE(centre);
    EXPECT_NEAR((*centre)[0], f * 0.2 / 3.4, 1e-6); // fp32 inputs, as above
}

// Poses the buffer cannot hold are input errors naming the pose, before anything runs.
TEST(ObjectPoses, BadPosesAreRefusedByName) {
    scene::Mat4 nan = scene::identity();
    nan[12] = std::nanf("");
    scene::Mat4 flat = scene::identity();
    flat[10] = 0;
    scene::Mat4 projective = scene::identity();
    projective[3] = 0.5f;
    const std::vector<std::pair<scene::Mat4, std::string>> cases = {
        {nan, "object pose 1: the matrix is not finite"},
        {flat, "object pose 1: the matrix is singular"},
        {projective, "object pose 1: not affine"}};
    for (const auto& [m, says] : cases) {
        try {
            scene::object_bytes(2, {scene::identity(), m}, nullptr);
            ADD_FAILURE() << "accepted: " << says;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::InputData);
            EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(scene::object_bytes(1, {scene::identity(), scene::identity()}, nullptr), Error);
}

} // namespace ag
