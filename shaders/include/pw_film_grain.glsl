// Pointwise body of film_grain (see film_grain.comp for the method and its sources). The
// frame constants (frame_members.glsl) are its buffer at binding AG_PW_B2: the noise's
// frame is their shot_frame plus the frame parameter. Named per stage (AG_PW_ID), not
// frame.glsl's block, so two grains fuse into one kernel.
#include "frame_members.glsl"
struct AG_PW_PARAMS {
    float intensity;
    float grain_size_px;
    float response;
    uint frame;
    uint seed_hash; // pcg_hash(seed), hashed once on the host (passes/film_grain.cpp)
};
// A uniform block: on lavapipe far cheaper to read than a storage buffer (engine/graph/fusion.cpp).
layout(std140, binding = AG_PW_B2) uniform AG_PW_ID(FrameConstants) {
    AG_FRAME_MEMBERS
}
AG_PW_ID(frame_constants);

uint AG_PW_ID(pcg_hash)(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// The lattice value at column x of the row whose hash is `row` (pcg_hash(y + base)): the
// pixel's four lattice points lie on two rows, hashed once each.
float AG_PW_ID(lattice)(int x, uint row) {
    uint h1 = AG_PW_ID(pcg_hash)(uint(x) + row);
    uint h2 = AG_PW_ID(pcg_hash)(h1);
    // Four uniforms (h + 0.5) / 2^16 summed, minus 2. Each is a multiple of 2^-17 below 1,
    // so the float sum is exact and equals (the integer sum + 2) / 2^16: one signed
    // conversion (one x86 instruction; the unsigned one is emulated) instead of four.
    int h = int((h1 & 0xffffu) + (h1 >> 16) + (h2 & 0xffffu) + (h2 >> 16));
    return ((float(h) + 2.0) / 65536.0 - 2.0) * sqrt(3.0);
}

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    vec3 rgb = max(ag_sanitize(c.rgb), vec3(0.0));
    uint frame = AG_PW_ID(frame_constants).shot_frame + prm.frame; // wraps like the CPU replica
    uint base = AG_PW_ID(pcg_hash)(frame + prm.seed_hash);
    vec2 s = (vec2(p) + 0.5) / prm.grain_size_px - 0.5;
    vec2 i0 = floor(s);
    vec2 f = s - i0;
    f = f * f * (3.0 - 2.0 * f);
    ivec2 q = ivec2(i0);
    vec4 w = vec4((1.0 - f.x) * (1.0 - f.y), f.x * (1.0 - f.y), (1.0 - f.x) * f.y, f.x * f.y);
    uint row0 = AG_PW_ID(pcg_hash)(uint(q.y) + base);
    uint row1 = AG_PW_ID(pcg_hash)(uint(q.y + 1) + base);
    float n = w.x * AG_PW_ID(lattice)(q.x, row0) + w.y * AG_PW_ID(lattice)(q.x + 1, row0) +
              w.z * AG_PW_ID(lattice)(q.x, row1) + w.w * AG_PW_ID(lattice)(q.x + 1, row1);
    // |w| >= 1/2 (the weights sum to 1): never a division by zero.
    n /= sqrt(dot(w, w));
    float l = ag_luminance(rgb);
    float r = 1.0 - prm.response * sqrt(min(l, 1.0));
    vec3 y = rgb * (1.0 + prm.intensity * r * n);
    return vec4(min(y, vec3(AG_HALF_MAX)), c.a);
}
