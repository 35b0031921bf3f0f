// Pointwise body of gamma (see pw_main.glsl). CURVE 0: exact piecewise sRGB
// (IEC 61966-2-1); 1: pure power 1/gamma; 2: PQ (SMPTE ST 2084); 3: HLG (ITU-R BT.2100,
// through the inverse of its OOTF for a display of peak_nits: the input is display light);
// 4: scRGB (linear BT.709, 1.0 = 80 cd/m², extended range). Linear 1.0 is white_nits for
// 2-4. PRIMARIES_2020 converts linear BT.709 to BT.2020 (ITU-R BT.2087) before encoding and
// back after decoding. DECODE inverts the whole encoding (for encoded inputs).
#include "hdr_transfer.glsl"
#ifndef CURVE
#define CURVE 0
#endif
struct AG_PW_PARAMS {
    float gamma;
    float white_nits; // the luminance of linear 1.0 (PQ, HLG, scRGB)
    float peak_nits;  // PQ: brighter light clips; HLG: the display peak L_W of the OOTF
    float hlg_gamma;  // HLG system gamma, 1.2 + 0.42 log10(L_W / 1000) (BT.2100 Table 5)
};

// The luminance weights of the primaries the OOTF works in.
#ifdef PRIMARIES_2020
const vec3 AG_PW_ID(kLuma) = vec3(0.2627, 0.6780, 0.0593);
#else
const vec3 AG_PW_ID(kLuma) = vec3(0.2126, 0.7152, 0.0722);
#endif

float AG_PW_ID(encode_sdr)(float v, float gamma) {
    v = min(max(v, 0.0), 1.0);
#if CURVE == 0
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
#else
    return pow(v, 1.0 / gamma);
#endif
}

float AG_PW_ID(decode_sdr)(float v, float gamma) {
    v = min(max(v, 0.0), 1.0);
#if CURVE == 0
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
#else
    return pow(v, gamma);
#endif
}

vec3 AG_PW_ID(encode)(vec3 v, AG_PW_PARAMS prm) {
#ifdef PRIMARIES_2020
    v = ag_bt709_to_bt2020(v);
#endif
#if CURVE <= 1
    return vec3(AG_PW_ID(encode_sdr)(v.r, prm.gamma), AG_PW_ID(encode_sdr)(v.g, prm.gamma),
                AG_PW_ID(encode_sdr)(v.b, prm.gamma));
#elif CURVE == 2
    return ag_pq_encode(clamp(v * prm.white_nits, 0.0, prm.peak_nits) / 10000.0);
#elif CURVE == 3
    // Display light normalised to the peak → scene light: Y_s = Y_d^(1/gamma), E = F_d /
    // Y_s^(gamma-1).
    vec3 fd = clamp(v * prm.white_nits, 0.0, prm.peak_nits) / prm.peak_nits;
    float yd = dot(AG_PW_ID(kLuma), fd);
    vec3 e = yd > 0.0 ? min(fd * pow(yd, (1.0 - prm.hlg_gamma) / prm.hlg_gamma), 1.0) : vec3(0.0);
    return vec3(ag_hlg_oetf(e.r), ag_hlg_oetf(e.g), ag_hlg_oetf(e.b));
#else
    // scRGB keeps negative (out-of-gamut) light; fp16's range bounds it.
    return clamp(v * (prm.white_nits / 80.0), -65504.0, 65504.0);
#endif
}

vec3 AG_PW_ID(decode)(vec3 e, AG_PW_PARAMS prm) {
#if CURVE <= 1
    vec3 v = vec3(AG_PW_ID(decode_sdr)(e.r, prm.gamma), AG_PW_ID(decode_sdr)(e.g, prm.gamma),
                  AG_PW_ID(decode_sdr)(e.b, prm.gamma));
#elif CURVE == 2
    vec3 v = ag_pq_decode(clamp(e, 0.0, 1.0)) * (10000.0 / prm.white_nits);
#elif CURVE == 3
    e = clamp(e, 0.0, 1.0);
    e = vec3(ag_hlg_inverse_oetf(e.r), ag_hlg_inverse_oetf(e.g), ag_hlg_inverse_oetf(e.b));
    float ys = dot(AG_PW_ID(kLuma), e);
    vec3 v =
        ys > 0.0 ? e * pow(ys, prm.hlg_gamma - 1.0) * (prm.peak_nits / prm.white_nits) : vec3(0.0);
#else
    vec3 v = clamp(e, -65504.0, 65504.0) * (80.0 / prm.white_nits);
#endif
#ifdef PRIMARIES_2020
    v = ag_bt2020_to_bt709(v);
#endif
    return v;
}

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    // NaN → 0 explicitly (min/max may return either operand for NaN); ±Inf → ±65504, the
    // pipeline's fp16 range, so the BT.2020 matrix never meets Inf - Inf.
    vec3 v = clamp(mix(c.rgb, vec3(0.0), isnan(c.rgb)), -65504.0, 65504.0);
#ifdef DECODE
    return vec4(AG_PW_ID(decode)(v, prm), c.a);
#else
    return vec4(AG_PW_ID(encode)(v, prm), c.a);
#endif
}
#undef CURVE
#undef DECODE
#undef PRIMARIES_2020
