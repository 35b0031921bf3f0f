#version 460
// Colour grading: the analytic grade (ASC CDL slope/offset/power and saturation, then
// contrast), then an optional LUT. The analytic grade comes first, as in Unity's
// post-processing, where the built-in grading feeds the user's LUT.
//   HAS_GRADE 0/1   the analytic grade is not the identity; then HAS_POWER, HAS_CONTRAST
//                   0/1: those steps are not the identity (pow is dear on lavapipe)
//   LUT_DIM   0/1/3 no LUT, a 1D LUT, a 3D LUT
//   INTERP    0/1   3D: trilinear / tetrahedral
//   SHAPER    0/1/2 the LUT's input space: domain-normalised value / sRGB-encoded (and the
//                   LUT's output decoded again) / log2 stops around 0.18
//   LUT_HALF  0/1   the table is stored as fp16 (LUTs over the 128 MiB buffer range)
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "grade.glsl"
#ifndef HAS_GRADE
#define HAS_GRADE 1
#endif
#ifndef HAS_POWER
#define HAS_POWER 1
#endif
#ifndef HAS_CONTRAST
#define HAS_CONTRAST 1
#endif
#ifndef LUT_DIM
#define LUT_DIM 0
#endif
#ifndef INTERP
#define INTERP 1
#endif
#ifndef SHAPER
#define SHAPER 0
#endif
#ifndef LUT_HALF
#define LUT_HALF 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
#if LUT_DIM != 0
#if LUT_HALF
layout(std430, binding = 2) readonly buffer Lut { uvec2 lut_h[]; };
#else
layout(std430, binding = 2) readonly buffer Lut { float lut_f[]; };
#endif
#include "grade_lut.glsl"
#endif
layout(push_constant) uniform Params {
    vec4 slope;      // .w: saturation
    vec4 offset;     // .w: contrast
    vec4 power;      // .w: contrast pivot
    vec4 domain_min; // .w: log2 shaper min_ev
    vec4 domain_inv; // 1 / (domain_max - domain_min); .w: log2 shaper 1 / (max_ev - min_ev)
    ivec4 size;      // .x: LUT entries per axis
} pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(dst))) return;
    vec4 c = imageLoad(src, p);
    // The graph sanitises its input, but a node in between may not: NaN -> 0 explicitly.
    vec3 x = max(ag_sanitize(c.rgb), vec3(0.0));
#if HAS_GRADE
#if HAS_POWER
    x = ag_grade_cdl(x, pc.slope.rgb, pc.offset.rgb, pc.power.rgb);
#else
    x = min(max(x * pc.slope.rgb + pc.offset.rgb, vec3(0.0)), vec3(AG_HALF_MAX));
#endif
    x = ag_grade_saturation(x, pc.slope.w);
#if HAS_CONTRAST
    x = ag_grade_contrast(x, pc.offset.w, pc.power.w);
#endif
#endif
#if LUT_DIM != 0
#if SHAPER == 1
    vec3 u = ag_grade_srgb_encode(x);
#elif SHAPER == 2
    vec3 u = ag_grade_log2_shaper(x, pc.domain_min.w, pc.domain_inv.w);
#else
    vec3 u = x;
#endif
    vec3 t = clamp((u - pc.domain_min.rgb) * pc.domain_inv.rgb, 0.0, 1.0);
#if LUT_DIM == 1
    vec3 y = ag_lut_1d(t, pc.size.x);
#elif INTERP == 0
    vec3 y = ag_lut_trilinear(t, pc.size.x);
#else
    vec3 y = ag_lut_tetrahedral(t, pc.size.x);
#endif
#if SHAPER == 1
    y = ag_grade_srgb_decode(y);
#endif
    x = max(ag_sanitize(y), vec3(0.0));
#endif
    imageStore(dst, p, vec4(x, c.a));
}
