#pragma once
// A scene as the engine renders it: flattened triangle meshes in world space, PBR
// materials, one perspective camera and punctual lights. glTF conventions: right-handed,
// +Y up, metres, the camera looks down -Z in its own frame.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ag::scene {

using Vec3 = std::array<float, 3>;
using Vec4 = std::array<float, 4>;
using Mat4 = std::array<float, 16>; // column-major, as glTF

// How a texture is sampled, from the glTF sampler (glTF 2.0 spec 5.26; absent filters are
// the renderer's choice: linear, trilinear through the mips).
struct Sampler {
    enum class Wrap { Repeat, ClampToEdge, MirroredRepeat };
    Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
    bool mag_linear = true;
    bool min_linear = true; // within a level
    bool mipmaps = true;    // minification uses the mip chain (…_MIPMAP_…)
    bool mip_linear = true; // between two levels (…_MIPMAP_LINEAR)
};

struct Texture {
    uint32_t width = 0, height = 0;
    std::vector<float> rgba; // linear for base colour/emissive (decoded from sRGB on load)
    Sampler sampler;
};

// A material's reference to a texture: which one, which TEXCOORD_n, and the
// KHR_texture_transform as a 2x3 matrix (uv' = M * (u, v, 1), rows first).
struct TextureRef {
    int texture = -1; // index into Scene::textures; -1: none
    int texcoord = 0; // 0 or 1
    std::array<float, 6> transform = {1, 0, 0, 0, 1, 0};
};

struct Material {
    std::string name;
    Vec4 base_color = {1, 1, 1, 1}; // linear
    float metallic = 0.0f;
    float roughness = 0.5f;
    Vec3 emissive = {0, 0, 0}; // linear, may exceed 1 (KHR_materials_emissive_strength folded in)
    TextureRef base_color_texture;         // rgb · base_color, a · base_color alpha
    TextureRef metallic_roughness_texture; // b · metallic, g · roughness
    TextureRef emissive_texture;           // rgb · emissive
    TextureRef normal_texture;             // tangent-space normal, (2c - 1) · (scale, scale, 1)
    TextureRef occlusion_texture;          // r: ambient occlusion, applied to the ambient term
    float normal_scale = 1.0f;             // normalTexture.scale
    float occlusion_strength = 1.0f;       // occlusionTexture.strength
    enum class Alpha { Opaque, Mask, Blend } alpha_mode = Alpha::Opaque;
    float alpha_cutoff = 0.5f; // MASK: drawn where base colour alpha >= cutoff
};

// World-space triangles of one material (node transforms already applied).
struct Mesh {
    std::string name;
    std::vector<Vec3> positions;
    std::vector<Vec3> normals; // per vertex, unit length
    std::vector<std::array<float, 2>> uvs; // may be empty
    std::vector<std::array<float, 2>> uvs1; // TEXCOORD_1; may be empty
    // World-space tangents, xyz unit and orthogonal to the normal, w = ±1 the bitangent's
    // sign (bitangent = w * cross(normal, tangent), glTF); only where a normal map needs
    // them, from the file or generated (engine/scene/tangents.h). May be empty.
    std::vector<Vec4> tangents;
    std::vector<uint32_t> indices; // triangle list
    int material = 0;
    // Which per-frame transform moves it (engine/scene/objects.h): the positions above are
    // its rest pose; FrameInputs::object_poses[object] (world from rest) moves them.
    int object = 0;
};

struct Camera {
    float yfov = 0.8f;        // radians, vertical
    float aspect = 0.0f;      // 0: from the image
    float znear = 0.05f;
    std::optional<float> zfar; // absent: infinite
    Mat4 world_from_camera = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    // Thin-lens values for depth of field (absent ones come from defaults).
    std::optional<float> focal_length_mm, sensor_width_mm, f_stop, focus_distance_m;
};

struct Light {
    enum class Type { Directional, Point, Spot } type = Type::Directional;
    Vec3 color = {1, 1, 1};
    float intensity = 1.0f;  // lux (directional) or candela (point/spot), as KHR_lights_punctual
    Vec3 position = {0, 0, 0};   // world
    Vec3 direction = {0, 0, -1}; // world, the way the light travels
    std::optional<float> range;
    float inner_cone = 0.0f, outer_cone = 0.7853982f;
};

struct Scene {
    std::string name;
    std::vector<Mesh> meshes;
    std::vector<Material> materials; // at least one
    std::vector<Texture> textures;
    Camera camera;
    std::vector<Light> lights;
    Vec3 ambient = {0.03f, 0.03f, 0.03f}; // simple ambient term (linear radiance)
    // Non-fatal notes from loading (features ignored, tinygltf's warnings), one per line,
    // for the CLI to print.
    std::vector<std::string> warnings;
};

} // namespace ag::scene
