// HDR display encodings, in fp32: the BT.709 ↔ BT.2020 primaries (ITU-R BT.2087), SMPTE
// ST 2084 (PQ) and ITU-R BT.2100 HLG. Include-guarded: the gamma and tonemap bodies share it.
#ifndef AG_HDR_TRANSFER_GLSL
#define AG_HDR_TRANSFER_GLSL

// Linear BT.709 → linear BT.2020, both D65 (BT.2087's matrix to 10 digits; columns, as GLSL
// stores them), and its inverse.
vec3 ag_bt709_to_bt2020(vec3 c) {
    const mat3 m = mat3(0.6274038959, 0.0690972894, 0.0163914389, 0.3292830384, 0.9195403951,
                        0.0880133079, 0.0433130657, 0.0113623156, 0.8955952532);
    return m * c;
}
vec3 ag_bt2020_to_bt709(vec3 c) {
    const mat3 m = mat3(1.6604910021, -0.1245504745, -0.0181507634, -0.5876411388, 1.1328998971,
                        -0.1005788980, -0.0728498633, -0.0083494226, 1.1187296614);
    return m * c;
}

// ST 2084: y = luminance / 10000 cd/m² in [0, 1] ↔ the signal in [0, 1].
const float kAgPqM1 = 2610.0 / 16384.0;
const float kAgPqM2 = 2523.0 / 4096.0 * 128.0;
const float kAgPqC1 = 3424.0 / 4096.0;
const float kAgPqC2 = 2413.0 / 4096.0 * 32.0;
const float kAgPqC3 = 2392.0 / 4096.0 * 32.0;
vec3 ag_pq_encode(vec3 y) {
    vec3 p = pow(y, vec3(kAgPqM1));
    return pow((kAgPqC1 + kAgPqC2 * p) / (1.0 + kAgPqC3 * p), vec3(kAgPqM2));
}
vec3 ag_pq_decode(vec3 e) {
    vec3 p = pow(e, vec3(1.0 / kAgPqM2));
    return pow(max(p - kAgPqC1, 0.0) / (kAgPqC2 - kAgPqC3 * p), vec3(1.0 / kAgPqM1));
}

// BT.2100 HLG OETF: normalised scene light E in [0, 1] ↔ the signal in [0, 1].
const float kAgHlgA = 0.17883277;
const float kAgHlgB = 0.28466892; // 1 - 4a
const float kAgHlgC = 0.55991073; // 0.5 - a ln(4a)
float ag_hlg_oetf(float e) {
    return e <= 1.0 / 12.0 ? sqrt(3.0 * e) : kAgHlgA * log(12.0 * e - kAgHlgB) + kAgHlgC;
}
float ag_hlg_inverse_oetf(float s) {
    return s <= 0.5 ? s * s / 3.0 : (exp((s - kAgHlgC) / kAgHlgA) + kAgHlgB) / 12.0;
}

#endif
