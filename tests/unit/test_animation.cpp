// Keyframe sampling (engine/scene/animation.h) against interpolation worked out by hand for
// each glTF mode, the node hierarchy and object poses it drives, and the camera path file
// (engine/scene/camera_path.h) with its bad inputs.
#include "engine/base/error.h"
#include "engine/scene/animation.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/camera_path.h"
#include "support/input_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

using namespace ag;
using namespace ag::scene;

namespace {

Channel channel(TrsPath path, Interpolation i, std::vector<double> times,
                std::vector<double> values) {
    Channel c;
    c.path = path;
    c.interpolation = i;
    c.times = std::move(times);
    c.values = std::move(values);
    EXPECT_EQ(channel_problem(c), "");
    return c;
}

void expect_near(const std::array<double, 4>& got, const std::array<double, 4>& want, double tol,
                 const std::string& what) {
    for (size_t i = 0; i < 4; ++i)
        EXPECT_NEAR(got[i], want[i], tol) << what << " [" << i << "]";
}

using test::input_error;

const double kS45 = std::sin(std::numbers::pi / 4), kS225 = std::sin(std::numbers::pi / 8),
             kC225 = std::cos(std::numbers::pi / 8);

} // namespace

// Keys at 1 s and 3 s: halfway is the mean; before the first key the first value holds,
// after the last the last (the glTF spec leaves the outside to the implementation).
TEST(AnimationSampling, LinearTranslationAndTheTimesOutside) {
    const Channel c =
        channel(TrsPath::Translation, Interpolation::Linear, {1, 3}, {0, 0, 0, 4, 2, -2});
    expect_near(sample(c, 2), {2, 1, -1, 0}, 1e-12, "t = 2");
    expect_near(sample(c, 1.5), {1, 0.5, -0.5, 0}, 1e-12, "t = 1.5");
    expect_near(sample(c, 0.5), {0, 0, 0, 0}, 0, "before the first key");
    expect_near(sample(c, 5), {4, 2, -2, 0}, 0, "after the last key");
}

// From no turn to 90 degrees about +Y: halfway is 45 degrees, (0, sin 22.5, 0, cos 22.5), by
// slerp; a normalised lerp gives the same axis but the same only at s = 0.5, so s = 0.25 is
// checked too (22.5 degrees: sin 11.25). The second key written as -q is the same rotation:
// the shorter way is taken either way.
TEST(AnimationSampling, LinearRotationIsSlerpTheShorterWay) {
    for (double sign : {1.0, -1.0}) {
        const Channel c = channel(TrsPath::Rotation, Interpolation::Linear, {0, 1},
                                  {0, 0, 0, 1, 0, sign * kS45, 0, sign * kS45});
        std::array<double, 4> h = sample(c, 0.5);
        if (h[3] < 0)
            for (double& v : h)
                v = -v;
        expect_near(h, {0, kS225, 0, kC225}, 1e-12, "halfway");
        std::array<double, 4> q = sample(c, 0.25);
        if (q[3] < 0)
            for (double& v : q)
                v = -v;
        const double a = std::numbers::pi / 16; // half of 22.5 degrees
        expect_near(q, {0, std::sin(a), 0, std::cos(a)}, 1e-12, "a quarter of the way");
    }
}

// STEP holds each key's value until the next key's time, which takes the next value.
TEST(AnimationSampling, StepHoldsUntilTheNextKey) {
    const Channel c =
        channel(TrsPath::Scale, Interpolation::Step, {0, 1, 2}, {1, 1, 1, 2, 2, 2, 3, 3, 3});
    expect_near(sample(c, 0.999), {1, 1, 1, 0}, 0, "just before 1");
    expect_near(sample(c, 1.0), {2, 2, 2, 0}, 0, "at 1");
    expect_near(sample(c, 1.5), {2, 2, 2, 0}, 0, "between 1 and 2");
    expect_near(sample(c, 7), {3, 3, 3, 0}, 0, "after the last");
}

// Keys at 0 and 2 s (td = 2): x goes from 0 with out-tangent 1 to 1 with in-tangent 0. At
// s = 1/2 the Hermite weights are h00 = 1/2, h10 = 1/8, h01 = 1/2, h11 = -1/8, so
// x = 1/8 * td * 1 + 1/2 * 1 = 0.75 (0.625 if the tangent were not scaled by td). At
// s = 1/4: h10 = 9/64, h01 = 5/32: x = 9/64 * 2 + 5/32 = 0.4375. y carries in-tangent 3 at
// the second key: at s = 1/2, y = 1/2 * 1 + (-1/8) * 2 * 3 = -0.25.
TEST(AnimationSampling, CubicSplineScalesTangentsByTheKeyInterval) {
    // Per key: in-tangent, value, out-tangent (3 numbers each).
    const Channel c = channel(TrsPath::Translation, Interpolation::CubicSpline, {0, 2},
                              {9, 9, 9, 0, 0, 0, 1, 0, 0, //
                               0, 3, 0, 1, 1, 0, 9, 9, 9});
    expect_near(sample(c, 1), {0.75, -0.25, 0, 0}, 1e-12, "s = 1/2");
    expect_near(sample(c, 0.5), {0.4375, sample(c, 0.5)[1], 0, 0}, 1e-12, "s = 1/4");
    expect_near(sample(c, 0), {0, 0, 0, 0}, 0, "the first key's value, not its tangent");
    expect_near(sample(c, 2), {1, 1, 0, 0}, 0, "the last key's value");
    expect_near(sample(c, 3), {1, 1, 0, 0}, 0, "after the last");
}

// One key: that value at every time, in every mode.
TEST(AnimationSampling, ASingleKeyIsConstant) {
    for (Interpolation i : {Interpolation::Linear, Interpolation::Step}) {
        const Channel c = channel(TrsPath::Translation, i, {0.5}, {1, 2, 3});
        for (double t : {0.0, 0.5, 10.0})
            expect_near(sample(c, t), {1, 2, 3, 0}, 0, "t = " + std::to_string(t));
    }
    const Channel cubic =
        channel(TrsPath::Translation, Interpolation::CubicSpline, {1}, {7, 7, 7, 1, 2, 3, 7, 7, 7});
    expect_near(sample(cubic, 4), {1, 2, 3, 0}, 0, "cubic");
}

TEST(AnimationSampling, BadChannelsSayWhatIsWrong) {
    Channel c;
    c.times = {0, 1, 1};
    c.values = std::vector<double>(9, 0);
    EXPECT_EQ(channel_problem(c),
              "times[2] (1) is not after times[1] (1): key times must increase");
    c.times = {0, 1, 2};
    c.values.resize(6);
    EXPECT_EQ(channel_problem(c), "2 output values for 3 keys (LINEAR needs 3)");
    c.interpolation = Interpolation::CubicSpline;
    c.values.resize(9);
    EXPECT_EQ(channel_problem(c), "3 output values for 3 keys (CUBICSPLINE needs 9)");
    c.interpolation = Interpolation::Linear;
    c.values[4] = std::nan("");
    EXPECT_EQ(channel_problem(c), "values[1] is not finite");
    c.values[4] = 0;
    c.times[0] = -1;
    EXPECT_EQ(channel_problem(c), "times[0] (-1) must be a finite time >= 0 s");
    c.times.clear();
    c.values.clear();
    EXPECT_EQ(channel_problem(c), "no keyframes");
    Channel r;
    r.path = TrsPath::Rotation;
    r.times = {0};
    r.values = {0, 0, 0, 0};
    EXPECT_EQ(channel_problem(r), "values[0] is a zero quaternion, not a rotation");
}

// A parent that slides +X carries its child (turned 90 degrees about +Y at rest); the
// object following the child moves its rest-pose meshes by world(t) * world(rest)^-1.
TEST(AnimationPose, ParentsCarryChildrenAndObjectsMoveFromTheirRest) {
    Animation a;
    a.nodes.resize(2);
    a.nodes[1].parent = 0;
    a.nodes[1].translation = {0, 0, -5};
    a.nodes[1].rotation = {0, kS45, 0, kS45};
    a.channels.push_back(
        channel(TrsPath::Translation, Interpolation::Linear, {0, 1}, {0, 0, 0, 2, 0, 0}));
    a.channels.back().node = 0;
    const Mat4 rest = node_worlds(a, 0)[1];
    a.objects.push_back({1, 1, *invert(rest)});
    const FramePose p = pose_at(a, 0.5);
    ASSERT_EQ(p.object_poses.size(), 2u);
    // Half way: the whole subtree moved by +1 in X, so the object's pose is that shift.
    const Mat4& m = p.object_poses[1];
    const Vec3 moved = transform_point(m, {0.3f, 0.2f, -5.1f});
    EXPECT_NEAR(moved[0], 1.3f, 1e-5f);
    EXPECT_NEAR(moved[1], 0.2f, 1e-5f);
    EXPECT_NEAR(moved[2], -5.1f, 1e-5f);
    EXPECT_FALSE(p.camera) << "no camera node";
    // The child's world position is the parent's shift plus its own offset.
    const Mat4 w = node_worlds(a, 1)[1];
    EXPECT_NEAR(w[12], 2.0f, 1e-6f);
    EXPECT_NEAR(w[14], -5.0f, 1e-6f);
}

// ---- the camera path file -------------------------------------------------------------------

// Two keys a second apart: halfway the position is the mean and the rotation the slerp; a
// look_at key faces its point; times in frames are divided by the fps.
TEST(CameraPath, KeysInterpolateLikeGltfLinear) {
    const Animation a = parse_camera_path(R"({"keys": [
        {"time": 0, "position": [0, 1, 4], "rotation": [0, 0, 0, 1]},
        {"time": 1, "position": [2, 1, 4], "rotation": [0, 0.7071067811865476, 0, 0.7071067811865476]}]})",
                                          "path.json", 24);
    const std::optional<Mat4> half = pose_at(a, 0.5).camera;
    ASSERT_TRUE(half);
    EXPECT_NEAR((*half)[12], 1.0f, 1e-6f);
    EXPECT_NEAR((*half)[13], 1.0f, 1e-6f);
    // 45 degrees about +Y: the view direction -Z turned toward -X.
    const Vec3 fwd = transform_direction(*half, {0, 0, -1});
    EXPECT_NEAR(fwd[0], -std::sin(std::numbers::pi / 4), 1e-6);
    EXPECT_NEAR(fwd[2], -std::cos(std::numbers::pi / 4), 1e-6);

    const Animation f = parse_camera_path(R"({"times": "frames", "keys": [
        {"time": 0, "position": [0, 0, 0], "look_at": [0, 0, -1]},
        {"time": 48, "position": [0, 0, 0], "look_at": [1, 0, 0]}]})",
                                          "path.json", 24);
    EXPECT_DOUBLE_EQ(f.duration(), 2.0);
    const Mat4 end = *pose_at(f, 2).camera;
    const Vec3 looks = transform_direction(end, {0, 0, -1});
    EXPECT_NEAR(looks[0], 1.0f, 1e-6f) << "looks at +X";
    EXPECT_NEAR(looks[2], 0.0f, 1e-6f);
}

TEST(CameraPath, BadFilesNameTheFileAndThePlace) {
    auto err = [](const std::string& text) {
        return input_error([&] { parse_camera_path(text, "shot.path.json", 24); });
    };
    auto has = [](const std::string& msg, const std::string& part) {
        EXPECT_NE(msg.find(part), std::string::npos) << msg;
    };
    has(err(R"({"keys": [{"time": 1, "position": [0,0,0], "rotation": [0,0,0,1]},
                         {"time": 1, "position": [0,0,0], "rotation": [0,0,0,1]}]})"),
        "shot.path.json: /keys/1/time: 1 is not after the previous key's");
    has(err(R"({"keys": [{"time": 0, "position": [0,0], "rotation": [0,0,0,1]}]})"),
        "shot.path.json: /keys/0/position: expected an array of 3 numbers, got 2 elements");
    has(err(R"({"keys": [{"time": 0, "position": [0,0,0]}]})"),
        "/keys/0: give exactly one of rotation");
    has(err(R"({"keys": [{"time": 0, "position": [0,0,0], "rotation": [0,0,0,0]}]})"),
        "/keys/0/rotation: a zero quaternion");
    has(err(R"({"keys": [{"time": 0, "position": [0,0,0], "look_at": [0,3,0]}]})"),
        "/keys/0/look_at: the point must differ");
    has(err(R"({"keys": [{"time": "0", "position": [0,0,0], "rotation": [0,0,0,1]}]})"),
        "/keys/0/time: expected a number, got a string");
    has(err(R"({"keys": [{"time": 0, "position": [0,1e999,0], "rotation": [0,0,0,1]}]})"),
        "shot.path.json");
    has(err(R"({"keys": []})"), "/keys: expected a non-empty array");
    has(err(R"({"kees": []})"), "/kees: unknown key");
    has(err(R"({"times": "hours", "keys": []})"), "/times: expected \"seconds\" or \"frames\"");
    has(err(R"({"keys": [)"), "shot.path.json:1:");
}
