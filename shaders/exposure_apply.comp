#version 460
// Multiplies colour by the exposure scale: in fixed mode a push constant (2^compensation_ev,
// and the EV100 camera factor 1 / (1.2 * 2^ev100) when an EV100 is given: Lagarde & de
// Rousiers 2014); with AUTO, the scale the metering passes left in a buffer this frame.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
#ifdef AUTO
layout(std430, binding = 1) readonly buffer Result { float scale; } result;
layout(binding = 2, AG_FMT_2) uniform writeonly image2D dst;
#else
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
layout(push_constant) uniform Params { float scale; } pc;
#endif

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(dst))) return;
    vec4 c = imageLoad(src, p);
#ifdef AUTO
    const float scale = result.scale;
#else
    const float scale = pc.scale;
#endif
    // Clamp to the half range so a huge scale cannot produce Inf in the RGBA16F output.
    imageStore(dst, p, vec4(min(c.rgb * scale, vec3(AG_HALF_MAX)), c.a));
}
