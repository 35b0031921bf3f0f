#pragma once
// The glTF JSON checked before tinygltf reads it: nesting depth (tinygltf recurses into
// extras and would overflow the stack) and repeated keys; the version and the required
// extensions (so a glTF 1.0 or Draco file says so, not what breaks first); the type of every
// field the loader uses (tinygltf replaces a field of the wrong type by its default without
// a word, so a material whose pbrMetallicRoughness is an array would silently render grey);
// and every size the loader would allocate from, against the bytes the file really holds
// and the stated limits below (a 449-byte file claiming 2^26 vertices took 58 s and 7 GB).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ag::scene {

// Deeper than any real glTF nests (extras included).
constexpr size_t kMaxGltfDepth = 128;

// An accessor without a bufferView is zeros (until sparse values replace some): the file
// holds nothing that bounds it, so this does. Morph-target deltas are the real use.
constexpr uint64_t kMaxZeroAccessorCount = uint64_t(1) << 20;

// The scene after instancing (every node that draws a mesh counted), in vertices as the
// loader makes them (a primitive without normals gets three per triangle). Loading and
// planning cost ~110 bytes and ~3.4 us per vertex (lavapipe host, 12.6 M vertices: 1.4 GB,
// 44 s), so: an absolute cap a 4-million-triangle scene still fits, and a cap by the bytes
// the file and its buffers hold, since instancing and view-less accessors multiply them (a
// 350-byte file drew 12 x 2^20 vertices). The free allowance lets small files instance.
constexpr uint64_t kMaxSceneTriangles = uint64_t(1) << 22;
constexpr uint64_t kMaxSceneVertices = 3 * kMaxSceneTriangles;
constexpr uint64_t kFreeSceneVertices = uint64_t(1) << 18;
constexpr uint64_t kSceneVerticesPerByte = 32;

// Throws ag::Error (InputData) "<path>:<line>:<col>: JSON nested deeper than N levels" or
// "...: duplicate key 'k' (first at l:c)...".
void check_gltf_text(std::string_view json_text, const std::string& path);

// Throws "<path>: /asset/version: glTF 1.0 is not supported (...)" and "<path>:
// /extensionsRequired/i: 'X' is not supported (supported: ...)".
void check_gltf_version_and_extensions(const nlohmann::json& root, const std::string& path,
                                       const std::vector<std::string>& supported_extensions);

// Throws ag::Error (InputData) "<path>: <JSON pointer>: expected ..., got ..." at the
// first field the loader reads whose type or range is wrong. Keys the loader neither
// reads nor knows to ignore are appended to `warnings` ("<pointer>: unknown field,
// ignored").
void check_gltf_fields(const nlohmann::json& root, const std::string& path,
                       std::vector<std::string>& warnings);

// Throws "<path>: <JSON pointer>: ..." where a buffer's byteLength exceeds the bytes that
// hold it (buffer_bytes[i]: its file, data URI or GLB chunk), a bufferView runs past its
// buffer, an accessor's count x stride past its bufferView (or a view-less accessor past
// kMaxZeroAccessorCount), or the default scene, instances counted, past the limits above
// (file_bytes: the glTF or GLB file and the external files it names). Run after
// check_gltf_fields (it relies on the field types).
void check_gltf_sizes(const nlohmann::json& root, const std::string& path,
                      const std::vector<uint64_t>& buffer_bytes, uint64_t file_bytes);

} // namespace ag::scene
