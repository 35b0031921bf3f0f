#version 460
// Lens flare, step 2: the bright image's mip chain (one bilinear tap = the 2x2 average), so
// the shrunk ghosts read a prefiltered source instead of skipping over small lights.
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2D src; // the previous mip only
layout(binding = 1, AG_FMT_dst) uniform writeonly image2D dst;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = imageSize(dst);
    if (any(greaterThanEqual(p, size))) return;
    imageStore(dst, p, textureLod(src, (vec2(p) + 0.5) / vec2(size), 0.0));
}
