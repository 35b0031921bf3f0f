// Pointwise body of gamma (see pw_main.glsl). CURVE 0: exact piecewise sRGB
// (IEC 61966-2-1); 1: pure power 1/gamma. DECODE inverts it (for sRGB-encoded inputs).
#ifndef CURVE
#define CURVE 0
#endif
struct AG_PW_PARAMS {
    float gamma;
};

float AG_PW_ID(encode)(float v, float gamma) {
    v = isnan(v) ? 0.0 : min(max(v, 0.0), 1.0);
#if CURVE == 0
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
#else
    return pow(v, 1.0 / gamma);
#endif
}

float AG_PW_ID(decode)(float v, float gamma) {
    v = isnan(v) ? 0.0 : min(max(v, 0.0), 1.0);
#if CURVE == 0
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
#else
    return pow(v, gamma);
#endif
}

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
#ifdef DECODE
    return vec4(AG_PW_ID(decode)(c.r, prm.gamma), AG_PW_ID(decode)(c.g, prm.gamma),
                AG_PW_ID(decode)(c.b, prm.gamma), c.a);
#else
    return vec4(AG_PW_ID(encode)(c.r, prm.gamma), AG_PW_ID(encode)(c.g, prm.gamma),
                AG_PW_ID(encode)(c.b, prm.gamma), c.a);
#endif
}
#undef CURVE
#undef DECODE
