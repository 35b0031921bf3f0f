#version 460
// Lens flare, step 1: the bright parts at 1/4 resolution. Four bilinear taps one full-res
// texel either side of the low-res texel's centre average the 4x4 block under it (at any
// size: the taps follow the uv, not a fixed 4:1 grid). Only the excess over the threshold
// is kept, in the pixel's own colour, so a ghost is as bright as its source is above it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2D src;
layout(binding = 1, AG_FMT_bright) uniform writeonly image2D bright;
layout(push_constant) uniform Params { float threshold; } pc;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = imageSize(bright);
    if (ag_outside(p, size)) return;
    const vec2 uv = (vec2(p) + 0.5) / vec2(size);
    const vec2 t = 1.0 / vec2(textureSize(src, 0));
    vec3 c = texture(src, uv + vec2(-t.x, -t.y)).rgb + texture(src, uv + vec2(t.x, -t.y)).rgb +
             texture(src, uv + vec2(-t.x, t.y)).rgb + texture(src, uv + vec2(t.x, t.y)).rgb;
    c = max(ag_sanitize(0.25 * c), vec3(0.0));
    const float l = ag_luminance(c);
    // max(l, 1e-4): black stays black without 0/0.
    imageStore(bright, p, vec4(c * (max(l - pc.threshold, 0.0) / max(l, 1e-4)), 1.0));
}
