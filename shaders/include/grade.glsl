// Analytic colour grading and the LUT shapers for color_grade.comp (the node's parameters
// are documented in passes/color_grade.cpp). Everything in fp32, on non-negative linear
// light; each step leaves finite, non-negative values.
#ifndef AG_GRADE_GLSL
#define AG_GRADE_GLSL
#include "common.glsl"

// x^p for x >= 0, written out because GLSL leaves pow(0, p) undefined.
vec3 ag_grade_pow(vec3 x, vec3 p) {
    return vec3(x.r > 0.0 ? pow(x.r, p.r) : 0.0, x.g > 0.0 ? pow(x.g, p.g) : 0.0,
                x.b > 0.0 ? pow(x.b, p.b) : 0.0);
}

// ASC CDL v1.2 slope/offset/power: (x * slope + offset)^power, clamped below at 0 before the
// power. The specification also clamps at 1; HDR input keeps its range here (only the
// fp16 maximum caps it).
vec3 ag_grade_cdl(vec3 x, vec3 slope, vec3 offset, vec3 power) {
    vec3 v = max(x * slope + offset, vec3(0.0));
    return min(ag_grade_pow(v, power), vec3(AG_HALF_MAX));
}

// ASC CDL saturation: luma + s (x - luma) with Rec. 709 weights, clamped at 0.
vec3 ag_grade_saturation(vec3 x, float s) {
    float l = ag_luminance(x);
    return min(max(vec3(l) + s * (x - vec3(l)), vec3(0.0)), vec3(AG_HALF_MAX));
}

// Contrast as a power around a pivot: pivot (x / pivot)^c. This is a scale by c of log2(x)
// around log2(pivot), which is what Unity's grading does in its LogC space (up to LogC's
// small linear offset): 0 and the pivot stay put, HDR values stay finite.
vec3 ag_grade_contrast(vec3 x, float c, float pivot) {
    return min(pivot * ag_grade_pow(x / pivot, vec3(c)), vec3(AG_HALF_MAX));
}

// The exact piecewise sRGB curve (IEC 61966-2-1), continued above 1 by the same formula.
vec3 ag_grade_srgb_encode(vec3 x) {
    vec3 hi = 1.055 * ag_grade_pow(x, vec3(1.0 / 2.4)) - 0.055;
    return mix(hi, 12.92 * x, lessThanEqual(x, vec3(0.0031308)));
}
vec3 ag_grade_srgb_decode(vec3 v) {
    v = max(v, vec3(0.0));
    vec3 hi = ag_grade_pow((v + 0.055) / 1.055, vec3(2.4));
    return mix(hi, v / 12.92, lessThanEqual(v, vec3(0.04045)));
}

// log2 shaper: stops relative to mid grey 0.18, mapped linearly from [min_ev, max_ev] onto
// [0, 1] (below min_ev, 0 included, is 0; above max_ev is 1). inv_range = 1/(max_ev-min_ev).
vec3 ag_grade_log2_shaper(vec3 x, float min_ev, float inv_range) {
    vec3 ev = log2(max(x, vec3(1e-30)) / 0.18);
    return (ev - vec3(min_ev)) * inv_range;
}

#endif
