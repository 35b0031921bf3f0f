#version 460
// Temporal feedback (passes/trail.cpp): history += a * (frame - history) in fp32.
#extension GL_GOOGLE_include_directive : require
#define AG_FRAME_BINDING 4
#define AG_FRAME_UNIFORM
#include "common.glsl"
#include "frame.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
layout(binding = 1, AG_FMT_prev) uniform readonly image2D prev;
layout(binding = 2, AG_FMT_next) uniform writeonly image2D next;
layout(binding = 3, AG_FMT_dst) uniform writeonly image2D dst;
layout(push_constant) uniform Params { float alpha; } pc;

// BX pixels of a row per invocation (passes/trail.cpp dispatches 8*BX x 8 per group); every
// pixel runs the same expressions as one at a time.
#ifndef BX
#define BX 1
#endif
void main() {
    ivec2 size = imageSize(dst);
    ivec2 p0 = ivec2(gl_GlobalInvocationID.xy) * ivec2(BX, 1);
    if (ag_outside(p0, size)) return;
    // 1 - (1 - alpha)^(60 dt); alpha = 1 is exactly 1 (pow(0, y > 0) = 0), dt = 0 holds.
    float a = 1.0 - pow(1.0 - pc.alpha, 60.0 * ag_frame.dt_s);
    for (int i = 0; i < BX; ++i) {
        ivec2 p = p0 + ivec2(i, 0);
        if (p.x >= size.x) break;
        vec4 t = imageLoad(src, p);
        vec4 x = t;
        if (ag_frame.history_valid != 0u) {
            vec4 h = imageLoad(prev, p);
            x = h + a * (t - h);
        }
        imageStore(next, p, x);
        imageStore(dst, p, vec4(min(x.rgb, vec3(AG_HALF_MAX)), x.a));
    }
}
