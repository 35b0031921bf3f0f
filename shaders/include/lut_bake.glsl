// The colour-LUT bake's shaper (engine/graph/lut_bake.h, whose C++ twin it has):
// u = log2(1 + x / eps) / log2(1 + 65504 / eps), eps = 2^-8, per channel.
#ifndef AG_LUT_BAKE_GLSL
#define AG_LUT_BAKE_GLSL
#include "common.glsl"

const float kAgLutEps = 1.0 / 256.0;
const float kAgLutRange = 23.99929547; // log2(1 + 65504 * 256)

// NaN -> 0 explicitly (min/max may return either operand), negative -> 0, above the fp16
// maximum (Inf too) -> 65504: what every bakeable body does to its input first.
vec3 ag_lut_shaper(vec3 x) {
    x = min(max(mix(x, vec3(0.0), isnan(x)), vec3(0.0)), vec3(AG_HALF_MAX));
    return log2(1.0 + x * (1.0 / kAgLutEps)) * (1.0 / kAgLutRange);
}

vec3 ag_lut_shaper_inverse(vec3 u) { return kAgLutEps * (exp2(u * kAgLutRange) - 1.0); }

#endif
