#version 460
#extension GL_GOOGLE_include_directive : require
// G-buffer: world-space vertices to view space and clip space (scene/camera_math.h). The
// view matrix is the frame's (frame constants), the projection the build's (push constant).
#define AG_FRAME_BINDING 4
#include "frame.glsl"
// The frame's size (passes/gbuffer.cpp), to take jitter_px (engine/nodes/jitter.h) to clip.
#ifndef AG_WIDTH_PX
#define AG_WIDTH_PX 1
#define AG_HEIGHT_PX 1
#endif
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in uint in_material;

layout(push_constant) uniform Push {
    mat4 clip;
    vec2 size;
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
// Motion (gbuffer.frag): this and the previous frame's position in unjittered clip space.
layout(location = 7) out vec4 clip_now;
layout(location = 8) out vec4 clip_before;

struct Material {
    vec4 base_color;
    vec4 emissive;
    vec4 metal_rough;
};
layout(std430, binding = 2) readonly buffer Materials { Material materials[]; };
// Per object, world from rest pose, this frame's and the previous one's (scene/objects.h).
struct Object {
    mat4 world_from_rest;
    mat4 prev_world_from_rest;
};
layout(std430, binding = 5) readonly buffer Objects { Object objects[]; };
#ifdef MATERIAL_TEXTURES
// What textured materials add to a vertex, by its index (the vertex layout is fixed).
struct VertexExtra {
    vec4 tangent; // world space, w the bitangent's sign
    vec4 uv1;     // TEXCOORD_1, unused, unused
};
layout(std430, binding = 6) readonly buffer VertexExtras { VertexExtra vertex_extras[]; };
layout(location = 9) out vec4 view_tangent;
layout(location = 10) out vec2 uv1;
#endif

void main() {
    // The vertex's material in the low 16 bits, its object in the high (passes/gbuffer.cpp).
    Object o = objects[in_material >> 16];
    uint mat = in_material & 0xFFFFu;
    vec4 world = o.world_from_rest * vec4(in_position, 1.0);
    vec4 v = ag_frame.view_from_world * world;
    view_position = v.xyz;
    // Normals by the object's cofactor matrix (the inverse transpose up to a positive scale,
    // which the fragment's normalize removes); the view matrix is rigid, so it turns them too.
    mat3 a = mat3(o.world_from_rest);
    mat3 cofactor = mat3(cross(a[1], a[2]), cross(a[2], a[0]), cross(a[0], a[1]));
    if (determinant(a) < 0.0) cofactor = -cofactor; // a mirror: keep the normal's side
    view_normal = mat3(ag_frame.view_from_world) * (cofactor * in_normal);
    clip_now = pc.clip * v;
    clip_before = pc.clip * (ag_frame.prev_view_from_world *
                             (o.prev_world_from_rest * vec4(in_position, 1.0)));
    uv = in_uv;
    material = mat;
    Material m = materials[mat];
    base_color = m.base_color;
    emissive = m.emissive;
    metal_rough = m.metal_rough.xy;
#ifdef MATERIAL_TEXTURES
    VertexExtra e = vertex_extras[gl_VertexIndex];
    // Tangents move with the object as its surface does (a linear map; the fragment
    // normalises and re-orthogonalises them against the normal).
    view_tangent = vec4(mat3(ag_frame.view_from_world) * (a * e.tangent.xyz), e.tangent.w);
    uv1 = e.uv1.xy;
#endif
    gl_Position = pc.clip * v;
    gl_Position.xy += 2.0 * ag_frame.jitter_px / vec2(AG_WIDTH_PX, AG_HEIGHT_PX) * gl_Position.w;
}
