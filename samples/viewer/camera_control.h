#pragma once
// Orbit / fly camera for rendered scenes. Left drag orbits around a target in front of the
// camera (at its focus distance), right drag looks around in place, W/A/S/D/Q/E fly while
// the right button is held (S alone is the save key), the wheel dollies. The camera is the
// scene's own until the first input moves it, so a scripted run renders exactly what
// `afterglow run` does.
#include "engine/scene/scene.h"

#include <string>

struct GLFWwindow;

namespace viewer {

class CameraControl {
  public:
    explicit CameraControl(const ag::scene::Camera& start);
    // Reads the mouse and keys (unless the overlay wants them); true if the camera moved.
    bool update(GLFWwindow* window, float dt_s, bool mouse_free, bool keys_free);
    void scroll(float amount) { pending_scroll_ += amount; }
    const ag::scene::Camera& camera() const { return camera_; }
    // Orbits around the target (at the focus distance in front): yaw to the right and
    // pitch up, radians. The left drag does this; --orbit scripts it.
    void orbit(float yaw, float pitch);

  private:
    void write_matrix();
    ag::scene::Camera camera_;
    ag::scene::Vec3 position_{};
    float yaw_ = 0, pitch_ = 0; // radians; yaw 0 looks down -Z
    float target_distance_ = 5;
    double last_x_ = 0, last_y_ = 0;
    bool dragging_ = false;
    float pending_scroll_ = 0;
};

// The camera as a camera file (engine/scene/camera_file.h: yfov, znear, zfar, aspectRatio,
// matrix, lens), so `afterglow run --camera` renders the view the viewer shows. Floats are
// written with round-trip precision: the file loads back to the same camera bit for bit.
std::string camera_file_text(const ag::scene::Camera& camera);

} // namespace viewer
