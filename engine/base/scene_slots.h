#pragma once
// The scene's inputs to a graph, `scene.<name>`: one table. The config checks references
// against it, the graph builder imports its images in the formats it names, Pipeline
// uploads FrameInputs by it and checks host bindings by it, and the generated schema and
// docs list it. A new slot is one line here plus whatever produces it (the G-buffer pass,
// a file reader, the host).
#include <array>
#include <string_view>

namespace ag {

// How a scene slot is stored in the graph (mapped to graph::Format by the builder).
enum class SlotStorage { R32F, RGBA16F, RGBA32F };

struct SceneSlot {
    std::string_view name;
    SlotStorage storage;
    int channels; // what a reader or host must supply: 1, 2, 3 or 4 (3 = xyz, padded to 4)
    std::string_view doc;
};

// In documentation order; "color" first.
inline constexpr std::array<SceneSlot, 5> kSceneSlots = {{
    {"color", SlotStorage::RGBA32F, 4, "linear HDR colour (3 or 4 channels)"},
    // Metres; the sky is 1e10 (Blender), beyond half precision's range.
    {"depth", SlotStorage::R32F, 1, "planar view depth in metres; >= 1e9, Inf or <= 0 is sky"},
    {"normal", SlotStorage::RGBA32F, 3, "unit normal xyz (view space; world space with a camera)"},
    {"material", SlotStorage::RGBA16F, 2, "roughness in .r, metallic in .g"},
    // Room for motion (docs/scene-input.md): a host may bind it today; producers follow.
    // fp32: fp16 steps are half a pixel at 1000 px of motion.
    {"motion", SlotStorage::RGBA32F, 2,
     "screen-space motion in pixels: this frame's pixel + motion = where the surface was in "
     "the previous frame"},
}};

inline const SceneSlot* find_scene_slot(std::string_view name) {
    for (const SceneSlot& s : kSceneSlots)
        if (s.name == name) return &s;
    return nullptr;
}

} // namespace ag
