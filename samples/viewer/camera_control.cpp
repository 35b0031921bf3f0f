#include "samples/viewer/camera_control.h"

#include "engine/scene/camera_math.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace viewer {

using ag::scene::Vec3;

namespace {
Vec3 forward_of(float yaw, float pitch) {
    return {std::sin(yaw) * std::cos(pitch), std::sin(pitch), -std::cos(yaw) * std::cos(pitch)};
}
Vec3 add(Vec3 a, Vec3 b, float s) {
    return {a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s};
}
} // namespace

CameraControl::CameraControl(const ag::scene::Camera& start) : camera_(start) {
    const auto& m = start.world_from_camera; // column-major: column 2 is +Z (backwards)
    position_ = {m[12], m[13], m[14]};
    const Vec3 f = ag::scene::normalize({-m[8], -m[9], -m[10]});
    yaw_ = std::atan2(f[0], -f[2]);
    pitch_ = std::asin(std::clamp(f[1], -1.0f, 1.0f));
    target_distance_ = start.focus_distance_m.value_or(5.0f);
}

void CameraControl::write_matrix() {
    const Vec3 f = forward_of(yaw_, pitch_);
    const Vec3 r = ag::scene::normalize(ag::scene::cross(f, {0, 1, 0}));
    const Vec3 u = ag::scene::cross(r, f);
    camera_.world_from_camera = {
        r[0],  r[1],  r[2],  0, u[0],         u[1],         u[2],         0,
        -f[0], -f[1], -f[2], 0, position_[0], position_[1], position_[2], 1};
}

void CameraControl::orbit(float yaw, float pitch) {
    // Keep the target, move the eye around it.
    const Vec3 target = add(position_, forward_of(yaw_, pitch_), target_distance_);
    yaw_ += yaw;
    pitch_ = std::clamp(pitch_ + pitch, -1.5f, 1.5f);
    position_ = add(target, forward_of(yaw_, pitch_), -target_distance_);
    write_matrix();
}

std::string camera_file_text(const ag::scene::Camera& c) {
    nlohmann::json j;
    j["yfov"] = c.yfov;
    j["znear"] = c.znear;
    if (c.zfar) j["zfar"] = *c.zfar;
    if (c.aspect > 0) j["aspectRatio"] = c.aspect;
    j["matrix"] = c.world_from_camera;
    if (c.focal_length_mm) j["focal_length_mm"] = *c.focal_length_mm;
    if (c.sensor_width_mm) j["sensor_width_mm"] = *c.sensor_width_mm;
    if (c.f_stop) j["f_stop"] = *c.f_stop;
    if (c.focus_distance_m) j["focus_distance_m"] = *c.focus_distance_m;
    return j.dump(2) + "\n";
}

bool CameraControl::update(GLFWwindow* window, float dt_s, bool mouse_free, bool keys_free) {
    bool moved = false;
    double x = 0, y = 0;
    glfwGetCursorPos(window, &x, &y);
    const bool left = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    if (mouse_free && (left || right)) {
        if (dragging_ && (x != last_x_ || y != last_y_)) {
            const float dx = float(x - last_x_) * 0.005f, dy = float(y - last_y_) * 0.005f;
            if (left) {
                orbit(dx, -dy);
            } else { // look around in place
                yaw_ += dx;
                pitch_ = std::clamp(pitch_ - dy, -1.5f, 1.5f);
            }
            moved = true;
        }
        dragging_ = true;
    } else {
        dragging_ = false;
    }
    last_x_ = x;
    last_y_ = y;
    if (mouse_free && pending_scroll_ != 0) {
        const float step = pending_scroll_ * 0.1f * target_distance_;
        position_ = add(position_, forward_of(yaw_, pitch_), step);
        target_distance_ = std::max(0.2f, target_distance_ - step);
        moved = true;
    }
    pending_scroll_ = 0;
    if (keys_free && right) { // fly only while looking: S alone is the save key
        const Vec3 f = forward_of(yaw_, pitch_);
        const Vec3 r = ag::scene::normalize(ag::scene::cross(f, {0, 1, 0}));
        const float speed = 3.0f * dt_s; // metres per second
        const struct {
            int key;
            Vec3 dir;
        } keys[] = {{GLFW_KEY_W, f},         {GLFW_KEY_S, {-f[0], -f[1], -f[2]}},
                    {GLFW_KEY_D, r},         {GLFW_KEY_A, {-r[0], -r[1], -r[2]}},
                    {GLFW_KEY_E, {0, 1, 0}}, {GLFW_KEY_Q, {0, -1, 0}}};
        for (const auto& k : keys)
            if (glfwGetKey(window, k.key) == GLFW_PRESS) {
                position_ = add(position_, k.dir, speed);
                moved = true;
            }
    }
    if (moved) write_matrix();
    return moved;
}

} // namespace viewer
