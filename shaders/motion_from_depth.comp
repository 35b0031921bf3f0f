#version 460
// Screen-space motion (docs/scene-input.md: this pixel + motion.xy = where its surface was
// in the previous frame) of a scene whose surfaces stand still while the camera moves: each
// pixel's point, placed by its planar depth, is taken from this frame's view into the
// previous frame's (the frame constants' view_from_world and prev_view_from_world) and
// projected again. Sky pixels are directions (w = 0): only the camera's rotation moves
// them. .w is 1 where the point lies in front of the previous camera, else 0 (motion 0):
// no previous position exists.
#extension GL_GOOGLE_include_directive : require
#define AG_FRAME_BINDING 2
#define AG_FRAME_UNIFORM
#include "view.glsl"
#include "frame.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 1, AG_FMT_motion_img) uniform writeonly image2D motion_img;
#ifdef SURFACE_MOTION
// The G-buffer's motion (passes/gbuffer.cpp): right for every drawn pixel, moving objects
// included; only the sky's is derived here.
layout(binding = 3, AG_FMT_surface_img) uniform readonly image2D surface_img;
#endif
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size;
} pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, ivec2(pc.size)))) return;
    // The unjittered image point this pixel's sample shows (engine/nodes/jitter.h), so the
    // motion is the unjittered one: history on the pixel grid is fetched at pixel + motion.
    vec2 pixel = vec2(p) + 0.5 - ag_frame.jitter_px;
    float d = imageLoad(depth_img, p).r;
    bool sky = ag_is_sky(d);
#ifdef SURFACE_MOTION
    if (!sky) {
        imageStore(motion_img, p, imageLoad(surface_img, p));
        return;
    }
#endif
    // Both views are rigid, so the product is too; one inverse per invocation.
    mat4 prev_from_view = ag_frame.prev_view_from_world * inverse(ag_frame.view_from_world);
    vec3 v = ag_view_position(pixel, sky ? 1.0 : d, pc.tan_half, pc.size);
    vec3 q = (prev_from_view * vec4(v, sky ? 0.0 : 1.0)).xyz;
    vec4 m = vec4(0);
    if (q.z < 0.0) m = vec4(ag_project(q, pc.tan_half, pc.size) - pixel, 0, 1);
    imageStore(motion_img, p, m);
}
