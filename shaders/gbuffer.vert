#version 460
#extension GL_GOOGLE_include_directive : require
// G-buffer: world-space vertices to view space and clip space (scene/camera_math.h). The
// view matrix is the frame's (frame constants), the projection the build's (push constant).
#define AG_FRAME_BINDING 4
#include "frame.glsl"
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in uint in_material;

layout(push_constant) uniform Push {
    mat4 clip;
} pc;

layout(location = 0) out vec3 view_position;
layout(location = 1) out vec3 view_normal;
layout(location = 2) out vec2 uv;
layout(location = 3) flat out uint material;
// The triangle's material, fetched here per vertex rather than per fragment (a lookup by a
// per-lane index is a gather on lavapipe): base colour, emissive, (metallic, roughness).
layout(location = 4) flat out vec4 base_color;
layout(location = 5) flat out vec4 emissive;
layout(location = 6) flat out vec2 metal_rough;

struct Material {
    vec4 base_color;
    vec4 emissive;
    vec4 metal_rough;
};
layout(std430, binding = 2) readonly buffer Materials { Material materials[]; };
#ifdef MATERIAL_TEXTURES
// What textured materials add to a vertex, by its index (the vertex layout is fixed).
struct VertexExtra {
    vec4 tangent; // world space, w the bitangent's sign
    vec4 uv1;     // TEXCOORD_1, unused, unused
};
layout(std430, binding = 5) readonly buffer VertexExtras { VertexExtra vertex_extras[]; };
layout(location = 7) out vec4 view_tangent;
layout(location = 8) out vec2 uv1;
#endif

void main() {
    vec4 v = ag_frame.view_from_world * vec4(in_position, 1.0);
    view_position = v.xyz;
    // The view matrix is rigid, so it transforms normals too.
    view_normal = mat3(ag_frame.view_from_world) * in_normal;
    uv = in_uv;
    material = in_material;
    Material m = materials[in_material];
    base_color = m.base_color;
    emissive = m.emissive;
    metal_rough = m.metal_rough.xy;
#ifdef MATERIAL_TEXTURES
    VertexExtra e = vertex_extras[gl_VertexIndex];
    view_tangent = vec4(mat3(ag_frame.view_from_world) * e.tangent.xyz, e.tangent.w);
    uv1 = e.uv1.xy;
#endif
    gl_Position = pc.clip * v;
}
