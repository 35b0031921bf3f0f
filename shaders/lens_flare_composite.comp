#version 460
// Lens flare, step 4: the flare, upsampled bilinearly from 1/4 resolution, added to the frame.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
layout(binding = 1) uniform sampler2D flare;
layout(binding = 2, AG_FMT_2) uniform writeonly image2D dst;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = imageSize(dst);
    if (ag_outside(p, size)) return;
    const vec4 c = imageLoad(src, p);
    const vec3 f = texture(flare, (vec2(p) + 0.5) / vec2(size)).rgb;
    imageStore(dst, p, vec4(min(c.rgb + f, vec3(AG_HALF_MAX)), c.a));
}
