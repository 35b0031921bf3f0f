#include "passes/gbuffer_textures.h"

#include "engine/base/error.h"
#include "engine/io/half.h"

#include <algorithm>
#include <cstring>

namespace ag::nodes {

namespace {

// std430 layouts of shaders/include/material_textures.glsl and gbuffer.vert.
struct GpuVertexExtra {
    float tangent[4];
    float uv1[4];
};
struct GpuSlot {
    float row0[4];
    float row1[4];
};
struct GpuMaterialTextures {
    GpuSlot slot[5];
    float params[4];
};
struct GpuTexture {
    uint32_t info[4];
    uint32_t mip_offset[16];
};
constexpr uint32_t kMaxLevels = 16; // 2^15 texels a side: beyond image_limits.h's 8192

template <class T> void append(std::vector<uint8_t>& out, const T& v) {
    const size_t at = out.size();
    out.resize(at + sizeof(T));
    std::memcpy(out.data() + at, &v, sizeof(T));
}

GpuSlot slot(const scene::TextureRef& r) {
    const auto& m = r.transform;
    return {{m[0], m[1], m[2], float(r.texcoord)}, {m[3], m[4], m[5], float(r.texture)}};
}

uint32_t sampler_bits(const scene::Sampler& s) {
    return uint32_t(s.wrap_s) | uint32_t(s.wrap_t) << 2 | uint32_t(s.mag_linear) << 4 |
           uint32_t(s.min_linear) << 5 | uint32_t(s.mipmaps) << 6 | uint32_t(s.mip_linear) << 7;
}

} // namespace

bool scene_uses_material_textures(const scene::Scene& sc) {
    for (const scene::Material& m : sc.materials)
        for (const scene::TextureRef* r :
             {&m.base_color_texture, &m.metallic_roughness_texture, &m.emissive_texture,
              &m.normal_texture, &m.occlusion_texture})
            if (r->texture >= 0 || m.alpha_mode == scene::Material::Alpha::Mask) return true;
    return false;
}

std::vector<std::vector<float>> mip_chain(const scene::Texture& t) {
    std::vector<std::vector<float>> levels{t.rgba};
    uint32_t w = t.width, h = t.height;
    while ((w > 1 || h > 1) && levels.size() < kMaxLevels) {
        const uint32_t nw = std::max(1u, w / 2), nh = std::max(1u, h / 2);
        const std::vector<float>& src = levels.back();
        std::vector<float> dst(size_t(nw) * nh * 4);
        for (uint32_t y = 0; y < nh; ++y)
            for (uint32_t x = 0; x < nw; ++x)
                for (uint32_t c = 0; c < 4; ++c) {
                    float sum = 0;
                    for (uint32_t k = 0; k < 4; ++k) {
                        const uint32_t sx = std::min(2 * x + (k & 1), w - 1);
                        const uint32_t sy = std::min(2 * y + (k >> 1), h - 1);
                        sum += src[(size_t(sy) * w + sx) * 4 + c];
                    }
                    dst[(size_t(y) * nw + x) * 4 + c] = 0.25f * sum;
                }
        levels.push_back(std::move(dst));
        w = nw;
        h = nh;
    }
    return levels;
}

GBufferTextureData gbuffer_texture_data(const scene::Scene& sc) {
    GBufferTextureData out;
    for (const scene::Mesh& m : sc.meshes)
        for (size_t i = 0; i < m.positions.size(); ++i) {
            GpuVertexExtra e{{1, 0, 0, 1}, {0, 0, 0, 0}};
            if (i < m.tangents.size())
                std::copy(m.tangents[i].begin(), m.tangents[i].end(), e.tangent);
            if (i < m.uvs1.size()) std::copy(m.uvs1[i].begin(), m.uvs1[i].end(), e.uv1);
            append(out.vertex_extras, e);
        }
    for (const scene::Material& m : sc.materials) {
        GpuMaterialTextures g{{slot(m.base_color_texture), slot(m.metallic_roughness_texture),
                               slot(m.emissive_texture), slot(m.normal_texture),
                               slot(m.occlusion_texture)},
                              {m.normal_scale, m.occlusion_strength, m.alpha_cutoff,
                               m.alpha_mode == scene::Material::Alpha::Mask ? 1.0f : 0.0f}};
        append(out.materials, g);
    }
    if (sc.materials.empty()) append(out.materials, GpuMaterialTextures{});
    uint32_t texel = 0;
    for (const scene::Texture& t : sc.textures) {
        if (t.width == 0 || t.height == 0 || t.rgba.size() != size_t(t.width) * t.height * 4)
            fail_input("scene '" + sc.name + "': a texture's size does not match its texels");
        // A scene from the glTF loader holds at most 2^24 texels; one from elsewhere is
        // held to 2^27 with its mips (1 GiB of fp16 texels, within 32-bit offsets).
        if (texel + uint64_t(t.width) * t.height * 4 / 3 + 16 > (uint64_t(1) << 27))
            fail_input("scene '" + sc.name + "': its textures hold more than 2^27 texels");
        const std::vector<std::vector<float>> levels = mip_chain(t);
        GpuTexture g{{t.width, t.height, uint32_t(levels.size()), sampler_bits(t.sampler)}, {}};
        for (size_t l = 0; l < levels.size(); ++l) {
            g.mip_offset[l] = texel;
            for (size_t i = 0; i + 3 < levels[l].size(); i += 4) {
                const uint32_t lo =
                    float_to_half(levels[l][i]) | uint32_t(float_to_half(levels[l][i + 1])) << 16;
                const uint32_t hi = float_to_half(levels[l][i + 2]) |
                                    uint32_t(float_to_half(levels[l][i + 3])) << 16;
                append(out.texels, lo);
                append(out.texels, hi);
            }
            texel += uint32_t(levels[l].size() / 4);
        }
        append(out.textures, g);
    }
    // Storage buffers of no bytes cannot be bound: one unused element each.
    if (out.textures.empty()) append(out.textures, GpuTexture{});
    if (out.texels.empty()) append(out.texels, uint64_t(0));
    return out;
}

} // namespace ag::nodes
