#version 460
// Temporal feedback (passes/trail.cpp): history += a * (frame - history) in fp32.
#extension GL_GOOGLE_include_directive : require
#define AG_FRAME_BINDING 4
#include "common.glsl"
#include "frame.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
layout(binding = 1, AG_FMT_1) uniform readonly image2D prev;
layout(binding = 2, AG_FMT_2) uniform writeonly image2D next;
layout(binding = 3, AG_FMT_3) uniform writeonly image2D dst;
layout(push_constant) uniform Params { float alpha; } pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(dst))) return;
    vec4 t = imageLoad(src, p);
    vec4 x = t;
    if (ag_frame.history_valid != 0u) {
        // 1 - (1 - alpha)^(60 dt); alpha = 1 is exactly 1 (pow(0, y > 0) = 0), dt = 0 holds.
        float a = 1.0 - pow(1.0 - pc.alpha, 60.0 * ag_frame.dt_s);
        vec4 h = imageLoad(prev, p);
        x = h + a * (t - h);
    }
    imageStore(next, p, x);
    imageStore(dst, p, vec4(min(x.rgb, vec3(AG_HALF_MAX)), x.a));
}
