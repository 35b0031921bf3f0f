#pragma once
// Objects that move per frame. A Mesh's positions are its rest pose in world space (as
// loaded); Mesh::object names the per-frame transform that moves it, world from rest. The
// G-buffer draws every mesh with this frame's transform and writes scene.motion from this
// and the previous frame's (shaders/gbuffer.vert), so moving an object needs no rebuild:
// the transforms ride in one small buffer the pipeline fills per frame, like the frame
// constants (FrameInputs::object_poses).
#include "engine/scene/scene.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ag::scene {

// The G-buffer's buffer of transforms (imported, filled per frame).
inline constexpr const char* kObjectsResource = "scene.objects";
// Two mat4 per object (this frame's and the previous frame's world-from-rest): 128 bytes,
// so 512 objects fill the 64 KiB a command buffer may carry inline (vkCmdUpdateBuffer).
inline constexpr size_t kObjectBytes = 128;
inline constexpr size_t kMaxObjects = 512;

// 1 + the largest Mesh::object (at least 1); ag::Error (InputData) beyond kMaxObjects.
size_t object_count(const Scene& scene);

// The buffer's bytes for `count` objects: pose i is poses[i] (identity where the list is
// shorter), its previous one (*previous)[i] (identity where that list is shorter; the pose
// itself without a previous frame, previous == nullptr: no motion on the first). Throws ag::Error
// (InputData) naming the pose for more poses than objects, a non-finite or singular matrix, or one
// whose last row is not 0 0 0 1.
std::vector<uint8_t> object_bytes(size_t count, const std::vector<Mat4>& poses,
                                  const std::vector<Mat4>* previous);

} // namespace ag::scene
