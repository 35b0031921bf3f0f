#version 460
// Film grain: multiplicative, zero-mean, per-frame noise from an integer hash, so a given
// (seed, frame) gives the same grain on every run and every device.
//   noise: the PCG hash of Jarzynski & Olano, "Hash Functions for GPU Rendering" (JCGT 2020),
//          nested over (seed, frame, lattice y, lattice x); two hashes give four 16-bit
//          uniforms, their Irwin-Hall sum, centred and scaled, is zero-mean, unit-variance
//          and bounded by 2 sqrt(3).
//   size:  lattice values grain_size_px apart, smoothstep-blended and divided by the 2-norm
//          of the weights, so every pixel's noise keeps unit variance.
//   response (the idea of Unity's post-processing stack v2): 1 - response sqrt(min(L, 1)),
//          less grain in highlights, as on film.
//   out = c (1 + intensity response(L) n): E[out] = c.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    float intensity;
    float grain_size_px;
    float response;
    uint frame;
    uint seed;
}
pc;

uint pcg_hash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

float lattice(ivec2 q, uint base) {
    uint h1 = pcg_hash(uint(q.x) + pcg_hash(uint(q.y) + base));
    uint h2 = pcg_hash(h1);
    vec4 u = (vec4(uvec4(h1 & 0xffffu, h1 >> 16, h2 & 0xffffu, h2 >> 16)) + 0.5) / 65536.0;
    return (u.x + u.y + u.z + u.w - 2.0) * sqrt(3.0);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(dst))) return;
    vec4 c = imageLoad(src, p);
    vec3 rgb = max(ag_sanitize(c.rgb), vec3(0.0));
    uint base = pcg_hash(pc.frame + pcg_hash(pc.seed));
    vec2 s = (vec2(p) + 0.5) / pc.grain_size_px - 0.5;
    vec2 i0 = floor(s);
    vec2 f = s - i0;
    f = f * f * (3.0 - 2.0 * f);
    ivec2 q = ivec2(i0);
    vec4 w = vec4((1.0 - f.x) * (1.0 - f.y), f.x * (1.0 - f.y), (1.0 - f.x) * f.y, f.x * f.y);
    float n = w.x * lattice(q, base) + w.y * lattice(q + ivec2(1, 0), base) +
              w.z * lattice(q + ivec2(0, 1), base) + w.w * lattice(q + ivec2(1, 1), base);
    // |w| >= 1/2 (the weights sum to 1): never a division by zero.
    n /= sqrt(dot(w, w));
    float l = ag_luminance(rgb);
    float r = 1.0 - pc.response * sqrt(min(l, 1.0));
    vec3 y = rgb * (1.0 + pc.intensity * r * n);
    imageStore(dst, p, vec4(min(y, vec3(AG_HALF_MAX)), c.a));
}
