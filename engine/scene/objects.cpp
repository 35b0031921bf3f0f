#include "engine/scene/objects.h"

#include "engine/base/error.h"
#include "engine/scene/camera_math.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace ag::scene {

size_t object_count(const Scene& scene) {
    size_t count = 1;
    for (const Mesh& m : scene.meshes) {
        if (m.object < 0 || size_t(m.object) >= kMaxObjects)
            fail_input("scene '" + scene.name + "': mesh '" + m.name + "' has object " +
                       std::to_string(m.object) + ", beyond 0.." + std::to_string(kMaxObjects - 1) +
                       " (objects that move per frame)");
        count = std::max(count, size_t(m.object) + 1);
    }
    return count;
}

namespace {

void check_pose(const Mat4& m, size_t i) {
    const std::string what = "object pose " + std::to_string(i);
    for (float v : m)
        if (!std::isfinite(v)) fail_input(what + ": the matrix is not finite");
    if (element(m, 3, 0) != 0 || element(m, 3, 1) != 0 || element(m, 3, 2) != 0 ||
        element(m, 3, 3) != 1)
        fail_input(what + ": not affine (its last row must be 0 0 0 1)");
    if (!invert(m)) fail_input(what + ": the matrix is singular");
}

} // namespace

std::vector<uint8_t> object_bytes(size_t count, const std::vector<Mat4>& poses,
                                  const std::vector<Mat4>* previous) {
    if (poses.size() > count)
        fail_input(std::to_string(poses.size()) + " object poses for a scene of " +
                   std::to_string(count) + " objects");
    std::vector<uint8_t> out(count * kObjectBytes);
    for (size_t i = 0; i < count; ++i) {
        const Mat4 now = i < poses.size() ? poses[i] : identity();
        if (i < poses.size()) check_pose(now, i);
        const Mat4 before = !previous ? now : i < previous->size() ? (*previous)[i] : identity();
        std::memcpy(out.data() + i * kObjectBytes, now.data(), sizeof now);
        std::memcpy(out.data() + i * kObjectBytes + sizeof now, before.data(), sizeof before);
    }
    return out;
}

} // namespace ag::scene
