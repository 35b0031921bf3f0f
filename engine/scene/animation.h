#pragma once
// Keyframe animation of node transforms, sampled at a time: glTF 2.0's animation model
// (spec section 3.11, "Animations"; Appendix C for the cubic spline). A channel drives one
// node's translation, rotation or scale with LINEAR (rotations by spherical linear
// interpolation, the shorter way), STEP or CUBICSPLINE (Hermite, the in/out tangents scaled
// by the key interval) keys. Before the first key the first value holds, after the last
// the last. The glTF loader fills it (load_gltf with an Animation*), the camera path file
// too (camera_path.h); pose_at turns it into what a frame needs: the camera's pose and the
// objects' (scene/objects.h).
#include "engine/scene/scene.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace ag::scene {

enum class Interpolation { Linear, Step, CubicSpline };
enum class TrsPath { Translation, Rotation, Scale };

struct Channel {
    int node = 0; // index into Animation::nodes
    TrsPath path = TrsPath::Translation;
    Interpolation interpolation = Interpolation::Linear;
    std::vector<double> times; // seconds, >= 0, strictly increasing, at least one
    // Per key, width() numbers (rotations: a quaternion x, y, z, w); CUBICSPLINE keys hold
    // three such groups: in-tangent, value, out-tangent.
    std::vector<double> values;
    size_t width() const { return path == TrsPath::Rotation ? 4 : 3; }
};

// Checks a channel as sampling needs it; returns "" or what is wrong ("times[3] (0.5) is not
// after times[2] (0.5)", "12 output values for 5 keys of 3 (CUBICSPLINE: 45)", "values[7]
// is not finite"), for the caller to prefix with the element it came from.
std::string channel_problem(const Channel& c);

// The channel's value at time t (width() numbers; a rotation comes back unit length).
std::array<double, 4> sample(const Channel& c, double t);

// A node of the animated hierarchy: its parent and rest transform (TRS, or a fixed matrix
// that no channel may target: glTF forbids animating a node given by a matrix).
struct AnimNode {
    int parent = -1;
    std::array<double, 3> translation{0, 0, 0};
    std::array<double, 4> rotation{0, 0, 0, 1};
    std::array<double, 3> scale{1, 1, 1};
    std::optional<Mat4> matrix;
};

// An object that moves: Mesh::object `index` follows node `node`; its meshes are stored in
// the node's rest pose, so its pose is world(node, t) * rest_inverse.
struct AnimObject {
    int index = 1;
    int node = 0;
    Mat4 rest_inverse{};
};

struct Animation {
    std::string name;
    std::vector<AnimNode> nodes; // parents before children
    std::vector<Channel> channels;
    std::vector<AnimObject> objects;
    int camera_node = -1;    // the node whose pose is the camera's, or -1 (the camera stays)
    double duration() const; // the last key's time over all channels
};

// world from node at time t, for every node (parents first, so one pass).
std::vector<Mat4> node_worlds(const Animation& a, double t);

// A camera pose from a node's world matrix: its axes made orthonormal (the view direction
// -Z and the up +Y kept), scale removed, translation kept; nullopt when degenerate.
std::optional<Mat4> camera_pose_from(const Mat4& world);

struct FramePose {
    std::optional<Mat4> camera;     // world from camera, when the camera is animated
    std::vector<Mat4> object_poses; // FrameInputs::object_poses (index 0: the still world)
};
FramePose pose_at(const Animation& a, double t);

} // namespace ag::scene
