#version 460
// The ocio node's baked path (passes/ocio.cpp): OpenColorIO's CPU processor evaluated on a
// lattice^3 grid, looked up tetrahedrally (shaders/include/grade_lut.glsl) through a log2
// shaper whose lattice point 0 is black exactly and points 1..n-1 are log2-spaced from
// 0.18 * 2^min_ev to 0.18 * 2^max_ev (passes/ocio_backend.cpp builds the grid with the
// inverse). Values between 0 and the first log step are linear in the shaper; negatives
// read as black and values above the top as the top: the path's stated domain. Alpha
// passes unchanged.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define LUT_HALF 0
layout(std430, binding = 2) readonly buffer Lut { float lut_f[]; };
#include "grade_lut.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_ocio_src) uniform readonly image2D ocio_src;
layout(binding = 1, AG_FMT_ocio_dst) uniform writeonly image2D ocio_dst;
layout(push_constant) uniform Push {
    float min_ev;    // the shaper's lowest stop below 0.18
    float inv_range; // 1 / (max_ev - min_ev)
    int lattice;     // entries per axis
} pc;

vec3 ag_ocio_shaper(vec3 x) {
    float step = 1.0 / float(pc.lattice - 1), x_min = 0.18 * exp2(pc.min_ev);
    vec3 lin = x / x_min * step;
    vec3 lg = step + (log2(max(x, vec3(x_min)) / 0.18) - pc.min_ev) * pc.inv_range * (1.0 - step);
    vec3 t = mix(lg, lin, lessThan(x, vec3(x_min)));
    return clamp(t, 0.0, 1.0);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(ocio_dst);
    if (ag_outside(p, size)) return;
    vec4 c = imageLoad(ocio_src, p);
    vec3 x = max(ag_sanitize(c.rgb), vec3(0.0));
    vec3 y = ag_lut_tetrahedral(ag_ocio_shaper(x), pc.lattice);
    imageStore(ocio_dst, p, vec4(ag_sanitize(y), ag_sanitize(c.a)));
}
