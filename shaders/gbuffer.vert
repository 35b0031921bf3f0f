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
    gl_Position = pc.clip * v;
    gl_Position.xy += 2.0 * ag_frame.jitter_px / vec2(AG_WIDTH_PX, AG_HEIGHT_PX) * gl_Position.w;
}
