#pragma once
// The G-buffer's material textures as storage buffers (shaders/include/material_textures.glsl):
// per-vertex tangents and TEXCOORD_1, per-material texture slots, and every texture's mip
// chain in RGBA fp16. Built only for scenes whose materials use a texture or alpha MASK;
// other scenes draw with the shader of old, which has none of this.
#include "engine/scene/scene.h"

#include <cstdint>
#include <vector>

namespace ag::nodes {

// Whether the scene needs the textured G-buffer (MATERIAL_TEXTURES).
bool scene_uses_material_textures(const scene::Scene& scene);

struct GBufferTextureData {
    std::vector<uint8_t> vertex_extras; // binding 5, one per vertex in the draw's order
    std::vector<uint8_t> materials;     // binding 6
    std::vector<uint8_t> textures;      // binding 7
    std::vector<uint8_t> texels;        // binding 8
};
GBufferTextureData gbuffer_texture_data(const scene::Scene& scene);

// The mip chain the G-buffer samples, level 0 first: each level half the last (floor, at
// least 1), each texel the mean of the 2x2 texels above it (the last row or column of an
// odd level repeated). RGBA floats, row 0 at the top. Exposed for the tests.
std::vector<std::vector<float>> mip_chain(const scene::Texture& t);

} // namespace ag::nodes
