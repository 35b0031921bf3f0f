// Pointwise body of color_grade (see color_grade.comp). Without a LUT the parameters are
// the CDL's three vectors only (48 bytes), so a grade fuses with its neighbours; a LUT
// pass (LUT_DIM != 0) reads its table at binding AG_PW_B2 and is not fused.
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
#if LUT_DIM != 0
#if LUT_HALF
layout(std430, binding = AG_PW_B2) readonly buffer Lut { uvec2 lut_h[]; };
#else
layout(std430, binding = AG_PW_B2) readonly buffer Lut { float lut_f[]; };
#endif
#include "grade_lut.glsl"
#endif
struct AG_PW_PARAMS {
    vec4 slope;  // .w: saturation
    vec4 offset; // .w: contrast
    vec4 power;  // .w: contrast pivot
#if LUT_DIM != 0
    vec4 domain_min; // .w: log2 shaper min_ev
    vec4 domain_inv; // 1 / (domain_max - domain_min); .w: log2 shaper 1 / (max_ev - min_ev)
    ivec4 size;      // .x: LUT entries per axis
#endif
};

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    // The graph sanitises its input, but a node in between may not: NaN -> 0 explicitly.
    vec3 x = max(ag_sanitize(c.rgb), vec3(0.0));
#if HAS_GRADE
#if HAS_POWER
    x = ag_grade_cdl(x, prm.slope.rgb, prm.offset.rgb, prm.power.rgb);
#else
    x = min(max(x * prm.slope.rgb + prm.offset.rgb, vec3(0.0)), vec3(AG_HALF_MAX));
#endif
    x = ag_grade_saturation(x, prm.slope.w);
#if HAS_CONTRAST
    x = ag_grade_contrast(x, prm.offset.w, prm.power.w);
#endif
#endif
#if LUT_DIM != 0
#if SHAPER == 1
    vec3 u = ag_grade_srgb_encode(x);
#elif SHAPER == 2
    vec3 u = ag_grade_log2_shaper(x, prm.domain_min.w, prm.domain_inv.w);
#else
    vec3 u = x;
#endif
    vec3 t = clamp((u - prm.domain_min.rgb) * prm.domain_inv.rgb, 0.0, 1.0);
#if LUT_DIM == 1
    vec3 y = ag_lut_1d(t, prm.size.x);
#elif INTERP == 0
    vec3 y = ag_lut_trilinear(t, prm.size.x);
#else
    vec3 y = ag_lut_tetrahedral(t, prm.size.x);
#endif
#if SHAPER == 1
    y = ag_grade_srgb_decode(y);
#endif
    x = max(ag_sanitize(y), vec3(0.0));
#endif
    return vec4(x, c.a);
}
#undef HAS_GRADE
#undef HAS_POWER
#undef HAS_CONTRAST
#undef LUT_DIM
#undef INTERP
#undef SHAPER
#undef LUT_HALF
