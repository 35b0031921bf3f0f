// Pointwise body of tonemap (see pw_main.glsl); OPERATOR picks the curve.
#include "tonemap_ops.glsl"
#ifndef OPERATOR
#define OPERATOR 3
#endif
struct AG_PW_PARAMS {
    float white;
    float white_nits; // bt2390: the luminance of 1.0, in and out
    float src_pq;     // bt2390: PQ of the source peak
    float max_lum;    // bt2390: PQ of the display peak / src_pq
};

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    // The input is sanitised at the graph's entry, but a node in between may not be:
    // NaN -> 0 explicitly (max(NaN, 0) may return either operand).
    vec3 x = max(ag_sanitize(c.rgb), vec3(0.0));
#if OPERATOR == 0
    vec3 y = min(x, vec3(1.0));
#elif OPERATOR == 1
    vec3 y = ag_reinhard(x);
#elif OPERATOR == 2
    vec3 y = min(ag_reinhard_extended(x, prm.white), vec3(1.0));
#elif OPERATOR == 3
    vec3 y = ag_aces_fitted(x);
#elif OPERATOR == 4
    vec3 y = min(ag_hable(x), vec3(1.0));
#elif OPERATOR == 5
    vec3 y = min(ag_pbr_neutral(x), vec3(1.0));
#elif OPERATOR == 6
    vec3 y = ag_agx(x);
#else
    vec3 y = ag_bt2390(x * prm.white_nits, prm.src_pq, prm.max_lum) / prm.white_nits;
#endif
    return vec4(y, c.a);
}
#undef OPERATOR
