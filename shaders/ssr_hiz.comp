#version 460
// ssr, method hiz: one level of the min-depth pyramid (Uludag, "Hi-Z Screen-Space Cone-Traced
// Reflections", GPU Pro 5, 2014). Texel i of a level is the nearest depth over texels 2i and
// 2i + 1 of the level below (LEVEL0: of the depth buffer, the sky as +inf); the last texel of
// a row or column also takes 2i + 2 when the level below has an odd size (mip sizes round
// down), so every texel below is covered by exactly the texel its index clamps to.
// The compiler orders the levels and places the barriers between them.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "view.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
layout(binding = 1, AG_FMT_dst) uniform writeonly image2D dst;

const float AG_HIZ_SKY = 1e30; // nearer than nothing: a sky-only cell never stops a ray

float load(ivec2 p) {
    float d = imageLoad(src, p).r;
#if LEVEL0
    return ag_is_sky(d) ? AG_HIZ_SKY : d;
#else
    return d;
#endif
}

void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(dst);
    if (ag_outside(q, size)) return;
    ivec2 below = imageSize(src);
    // The footprint: 2 texels a side, 3 for the last one over an odd size below.
    ivec2 last = min(2 * q + 1 + ivec2(equal(q, size - 1)) * (below - 2 * size), below - 1);
    float m = AG_HIZ_SKY;
    for (int y = 2 * q.y; y <= last.y; ++y)
        for (int x = 2 * q.x; x <= last.x; ++x) m = min(m, load(ivec2(x, y)));
    imageStore(dst, q, vec4(m));
}
