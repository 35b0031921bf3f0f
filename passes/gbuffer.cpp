// gbuffer: the scene's raster pass. Draws every mesh once with dynamic rendering into the
// slots the graph reads — colour (linear HDR: direct PBR lighting, ambient, emissive),
// depth (planar view depth in metres, 1e10 where nothing was hit, Blender's convention),
// normal (view space) and material (roughness, metallic) — plus a depth buffer.
// The camera's pose is not baked in: the shaders read the view matrix from the frame
// constants (FrameConstants::view_from_world, set per frame by the pipeline), so a moving
// camera records the next frame without a rebuild. The projection (field of view,
// near/far) is a push constant of the build, like the screen-space nodes' tan_half.
// Objects move the same way: each mesh is drawn with its object's transform of this frame
// (scene/objects.h, a buffer the pipeline fills per frame), and the motion slot is the
// difference of this and the previous frame's projected positions (both unjittered).
#include "engine/base/error.h"
#include "engine/nodes/node.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/objects.h"
#include "passes/gbuffer_textures.h"

#include <algorithm>
#include <cstring>

namespace ag::nodes {

namespace {

struct Vertex {
    float position[3], normal[3], uv[2];
    uint32_t material;
};
static_assert(sizeof(Vertex) == 36, "matches RasterDraw's vertex layout");

// std430 layouts of shaders/gbuffer.frag.
struct GpuMaterial {
    float base_color[4];
    float emissive[4];    // rgb, unused
    float metal_rough[4]; // metallic, roughness, unused, unused
};
struct GpuLight {
    float position_type[4]; // world-space position, type (0 directional, 1 point, 2 spot)
    float direction[4];     // world-space direction the light travels, range (0 = none)
    float color[4];         // rgb · intensity, unused
    float cone[4];          // cos inner, cos outer
};
struct Push {
    float clip[16]; // clip from view: the projection
    float size[2];  // the frame in pixels (motion)
};
static_assert(sizeof(Push) == 72);
// Vertex::material carries the mesh's object in its upper half (the vertex layout has one
// integer): 16 bits each.
constexpr uint32_t kObjectShift = 16, kMaxMaterials = 1u << kObjectShift;

template <class T> std::vector<uint8_t> bytes_of(const std::vector<T>& v) {
    std::vector<uint8_t> out(v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(out.data(), v.data(), out.size());
    return out;
}

// Every mesh's vertices in the raster's layout, and their indices into that one list.
struct Geometry {
    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;
};

Geometry scene_geometry(const scene::Scene& sc) {
    Geometry out;
    std::vector<Vertex>& vertices = out.vertices;
    std::vector<uint32_t>& indices = out.indices;
    for (const scene::Mesh& m : sc.meshes) {
        const uint32_t base = uint32_t(vertices.size());
        for (size_t i = 0; i < m.positions.size(); ++i) {
            Vertex v{};
            std::copy(m.positions[i].begin(), m.positions[i].end(), v.position);
            if (i < m.normals.size()) std::copy(m.normals[i].begin(), m.normals[i].end(), v.normal);
            if (i < m.uvs.size()) std::copy(m.uvs[i].begin(), m.uvs[i].end(), v.uv);
            v.material = uint32_t(std::max(0, m.material)) | uint32_t(m.object) << kObjectShift;
            vertices.push_back(v);
        }
        for (uint32_t idx : m.indices)
            indices.push_back(base + idx);
    }
    return out;
}

std::vector<GpuMaterial> gpu_materials(const scene::Scene& sc) {
    std::vector<GpuMaterial> materials;
    for (const scene::Material& m : sc.materials)
        materials.push_back({{m.base_color[0], m.base_color[1], m.base_color[2], m.base_color[3]},
                             {m.emissive[0], m.emissive[1], m.emissive[2], 0},
                             {m.metallic, m.roughness, 0, 0}});
    if (materials.empty())
        materials.push_back({{0.8f, 0.8f, 0.8f, 1}, {0, 0, 0, 0}, {0, 0.5f, 0, 0}});
    return materials;
}

std::vector<GpuLight> gpu_lights(const scene::Scene& sc) {
    std::vector<GpuLight> lights;
    for (const scene::Light& l : sc.lights) {
        const scene::Vec3& p = l.position;
        const scene::Vec3 d = scene::normalize(l.direction);
        const float type = l.type == scene::Light::Type::Directional ? 0.f
                           : l.type == scene::Light::Type::Point     ? 1.f
                                                                     : 2.f;
        lights.push_back(
            {{p[0], p[1], p[2], type},
             {d[0], d[1], d[2], l.range.value_or(0.0f)},
             {l.color[0] * l.intensity, l.color[1] * l.intensity, l.color[2] * l.intensity, 0},
             {std::cos(l.inner_cone), std::cos(l.outer_cone), 0, 0}});
    }
    // The ambient term rides along as a light of type 3 so the shader needs no uniform.
    lights.push_back(
        {{0, 0, 0, 3}, {0, 0, 0, 0}, {sc.ambient[0], sc.ambient[1], sc.ambient[2], 0}, {}});
    return lights;
}

// The material textures' four buffers (passes/gbuffer_textures.h), bound by their
// blocks' names in gbuffer.vert and material_textures.glsl; placed ahead of the attachments,
// where plans have always listed them.
void add_texture_buffers(BuildContext& ctx, const scene::Scene& sc, std::vector<graph::Use>& uses) {
    GBufferTextureData tex = gbuffer_texture_data(sc);
    struct TextureBuffer {
        const char* resource;
        const char* block;
        std::vector<uint8_t>* bytes;
    };
    const TextureBuffer buffers[] = {{"vertex_extras", "VertexExtras", &tex.vertex_extras},
                                     {"material_textures", "MaterialTextureTable", &tex.materials},
                                     {"textures", "TextureTable", &tex.textures},
                                     {"texels", "Texels", &tex.texels}};
    for (size_t k = 0; k < 4; ++k)
        uses.insert(uses.begin() + 6 + ptrdiff_t(k),
                    {buffers[k].block,
                     ctx.constant_buffer(buffers[k].resource, std::move(*buffers[k].bytes)),
                     graph::Usage::BufferRead});
}

void build_gbuffer(BuildContext& ctx) {
    if (!ctx.scene || !ctx.camera)
        fail_config("pass '" + ctx.id +
                    "' (gbuffer) needs a scene; run with --scene or the "
                    "built-in demo scene");
    const scene::Scene& sc = *ctx.scene;
    const scene::Camera& cam = *ctx.camera;
    const float aspect = scene::aspect_for(cam, ctx.width, ctx.height);

    const size_t objects = scene::object_count(sc);
    if (sc.materials.size() > kMaxMaterials)
        fail_input("scene '" + sc.name + "' has " + std::to_string(sc.materials.size()) +
                   " materials; the G-buffer draws at most " + std::to_string(kMaxMaterials));
    const auto [vertices, indices] = scene_geometry(sc);
    if (indices.empty()) fail_input("scene '" + sc.name + "' has no triangles to draw");

    const std::vector<GpuMaterial> materials = gpu_materials(sc);

    const std::vector<GpuLight> lights = gpu_lights(sc);

    const graph::ResourceId vbuf = ctx.constant_buffer("vertices", bytes_of(vertices));
    const graph::ResourceId ibuf = ctx.constant_buffer("indices", bytes_of(indices));
    const graph::ResourceId mbuf = ctx.constant_buffer("materials", bytes_of(materials));
    const graph::ResourceId lbuf = ctx.constant_buffer("lights", bytes_of(lights));
    // At rest until the pipeline's first frame fills it (Pipeline::run / record).
    const graph::ResourceId obuf =
        ctx.constant_buffer("objects", scene::object_bytes(objects, {}, nullptr));

    auto wanted = [&](const std::string& slot) {
        return ctx.wanted_outputs.empty() ||
               std::find(ctx.wanted_outputs.begin(), ctx.wanted_outputs.end(), slot) !=
                   ctx.wanted_outputs.end();
    };
    auto image = [&](const std::string& name, graph::Format f) {
        graph::ImageDesc d;
        d.format = f;
        d.size = graph::SizeSpec::absolute(ctx.width, ctx.height);
        return ctx.graph.create_image(ctx.id + "." + name, d);
    };
    graph::RasterWork draw{.label = "gbuffer",
                           .vertex_shader = "gbuffer.vert",
                           .fragment_shader = "gbuffer.frag",
                           .index_count = uint32_t(indices.size())};
    std::vector<graph::Use> uses = {
        {vbuf, graph::Usage::VertexBuffer},
        {ibuf, graph::Usage::IndexBuffer},
        {"Materials", mbuf, graph::Usage::BufferRead},
        {"Lights", lbuf, graph::Usage::BufferRead},
        // the view
        {kFrameVariable, ctx.frame_constants(), graph::Usage::BufferRead},
        {"Objects", obuf, graph::Usage::BufferRead}};
    // Colour attachments in this order: location = its index among them.
    int location = 0;
    auto attach = [&](const std::string& slot, graph::Format f, std::array<float, 4> clear,
                      const char* define) {
        if (!wanted(slot)) return;
        const graph::ResourceId r = image(slot, f);
        graph::Use u{r, graph::Usage::ColorAttachment};
        std::copy(clear.begin(), clear.end(), u.clear);
        uses.push_back(u);
        draw.defines.push_back(std::string(define) + "=" + std::to_string(location++));
        ctx.outputs[slot] = r;
    };
    attach("color", graph::Format::RGBA16F, {sc.ambient[0], sc.ambient[1], sc.ambient[2], 1},
           "OUT_COLOR");
    attach("depth", graph::Format::R32F, {1e10f, 0, 0, 0}, "OUT_DEPTH");
    attach("normal", graph::Format::RGBA16F, {0, 0, 0, 0}, "OUT_NORMAL");
    attach("material", graph::Format::RGBA16F, {1, 0, 0, 0}, "OUT_MATERIAL");
    attach("motion", graph::Format::RGBA32F, {0, 0, 0, 0}, "OUT_MOTION");
    if (location == 0) attach("color", graph::Format::RGBA16F, {0, 0, 0, 1}, "OUT_COLOR");
    uses.push_back({image("zbuffer", graph::Format::D32F), graph::Usage::DepthAttachment});
    draw.defines.push_back("LIGHT_COUNT=" + std::to_string(lights.size()));
    draw.defines.push_back("AG_WIDTH_PX=" + std::to_string(ctx.width)); // jitter_px to clip
    draw.defines.push_back("AG_HEIGHT_PX=" + std::to_string(ctx.height));
    if (scene_uses_material_textures(sc)) {
        add_texture_buffers(ctx, sc, uses);
        draw.defines.push_back("MATERIAL_TEXTURES");
    }

    Push push{};
    const scene::Mat4 clip = scene::clip_from_view(cam, aspect);
    std::copy(clip.begin(), clip.end(), push.clip);
    push.size[0] = float(ctx.width);
    push.size[1] = float(ctx.height);
    draw.push_constants = graph::push_bytes(push);
    ctx.raster("", std::move(uses), std::move(draw));
}

} // namespace

NodeType gbuffer_node() {
    NodeType t;
    t.name = "gbuffer";
    t.doc = "The scene's raster pass (built in when the input is a scene): colour, planar view "
            "depth, view-space normals and material, for the screen-space nodes.";
    t.outputs = {{"color", "linear HDR colour: direct lighting (no shadows) + ambient + emissive"},
                 {"depth", "planar view depth in metres (r32f); 1e10 where nothing was hit"},
                 {"normal", "view-space unit normal (xyz), 0 where nothing was hit"},
                 {"material", "roughness, metallic"},
                 {"motion", "screen-space motion in pixels to the previous frame (rgba32f: xy, "
                            "w = 1 where it exists), from the camera and object transforms"}};
    t.build = build_gbuffer;
    return t;
}

} // namespace ag::nodes
