#pragma once
// The glTF JSON checked before tinygltf reads it: nesting depth (tinygltf recurses into
// extras and would overflow the stack), and the type of every field the loader uses
// (tinygltf replaces a field of the wrong type by its default without a word, so a
// material whose pbrMetallicRoughness is an array would silently render grey).
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace ag::scene {

// Deeper than any real glTF nests (extras included).
constexpr size_t kMaxGltfDepth = 128;

// Throws ag::Error (InputData) "<path>:<line>:<col>: JSON nested deeper than N levels".
void check_gltf_depth(std::string_view json_text, const std::string& path);

// Throws ag::Error (InputData) "<path>: <JSON pointer>: expected ..., got ..." at the
// first field the loader reads whose type or range is wrong. Keys the loader neither
// reads nor knows to ignore are appended to `warnings` ("<pointer>: unknown field,
// ignored").
void check_gltf_fields(const nlohmann::json& root, const std::string& path,
                       std::vector<std::string>& warnings);

} // namespace ag::scene
