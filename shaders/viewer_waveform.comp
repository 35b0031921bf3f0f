#version 460
// afterglow-view's RGB parade (samples/viewer/scopes.h): per channel, a count of the
// display-encoded values (the code values a video scope shows) in 128 levels over [0, 1]
// for each of 256 columns of the image; channel c's column x, level v at
// 512 + (c * 256 + x) * 128 + v.
layout(local_size_x = 16, local_size_y = 16) in;
layout(binding = 0) uniform sampler2D src;
layout(std430, binding = 1) buffer Scopes { uint counts[]; } scopes;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = textureSize(src, 0);
    if (any(greaterThanEqual(p, size))) return;
    const vec3 d = clamp(texelFetch(src, p, 0).rgb, 0.0, 1.0);
    const uint column = uint(p.x) * 256u / uint(size.x);
    for (uint c = 0u; c < 3u; ++c) {
        const uint level = min(uint(d[c] * 128.0), 127u);
        atomicAdd(scopes.counts[512u + (c * 256u + column) * 128u + level], 1u);
    }
}
