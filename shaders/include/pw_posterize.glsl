// Pointwise body of posterize (passes/posterize.cpp, see pw_main.glsl): each colour channel
// clamped to [0, 1] and rounded to one of `levels` evenly spaced values, in linear light or
// (SPACE 1) in sRGB-encoded values, so the steps look even on a display. Alpha is kept.
#ifndef SPACE
#define SPACE 0
#endif
struct AG_PW_PARAMS {
    float steps; // levels - 1
};

vec3 AG_PW_ID(srgb_encode)(vec3 v) {
    return mix(12.92 * v, 1.055 * pow(v, vec3(1.0 / 2.4)) - 0.055, greaterThan(v, vec3(0.0031308)));
}
vec3 AG_PW_ID(srgb_decode)(vec3 v) {
    return mix(v / 12.92, pow((v + 0.055) / 1.055, vec3(2.4)), greaterThan(v, vec3(0.04045)));
}

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    vec3 v = clamp(c.rgb, 0.0, 1.0);
#if SPACE == 1
    v = AG_PW_ID(srgb_encode)(v);
#endif
    v = floor(v * prm.steps + 0.5) / prm.steps;
#if SPACE == 1
    v = AG_PW_ID(srgb_decode)(v);
#endif
    return vec4(v, c.a);
}
#undef SPACE
