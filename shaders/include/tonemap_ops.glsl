// Tone-mapping operators, evaluated in fp32 (ACES fits overflow in fp16 from ~160).
#ifndef AG_TONEMAP_OPS_GLSL
#define AG_TONEMAP_OPS_GLSL
#include "hdr_transfer.glsl"

// ACES fitted: Stephen Hill's fit of the ACES RRT + sRGB ODT, with its input and output
// matrices (sRGB/Rec.709 linear in and out).
vec3 ag_aces_fitted(vec3 c) {
    const mat3 input_mat = mat3(0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383,
                                0.04823, 0.01566, 0.83777);
    const mat3 output_mat = mat3(1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276,
                                 -0.07367, -0.00605, 1.07602);
    vec3 v = input_mat * c;
    vec3 a = v * (v + 0.0245786) - 0.000090537;
    vec3 b = v * (0.983729 * v + 0.4329510) + 0.238081;
    return clamp(output_mat * (a / b), 0.0, 1.0);
}

vec3 ag_reinhard(vec3 c) { return c / (1.0 + c); }

// Reinhard et al. 2002, eq. 4: white maps to 1.
vec3 ag_reinhard_extended(vec3 c, float white) {
    return c * (1.0 + c / (white * white)) / (1.0 + c);
}

// John Hable's filmic curve (Uncharted 2), exposure bias 2, white point 11.2.
vec3 ag_hable_partial(vec3 x) {
    const float A = 0.15, B = 0.50, C = 0.10, D = 0.20, E = 0.02, F = 0.30;
    return ((x * (A * x + C * B) + D * E) / (x * (A * x + B) + D * F)) - E / F;
}
vec3 ag_hable(vec3 c) {
    const float W = 11.2;
    return ag_hable_partial(2.0 * c) / ag_hable_partial(vec3(W));
}

// Khronos PBR Neutral (2024).
vec3 ag_pbr_neutral(vec3 c) {
    const float start = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(c.r, min(c.g, c.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    c -= offset;
    float peak = max(c.r, max(c.g, c.b));
    if (peak < start) return c;
    const float d = 1.0 - start;
    float new_peak = 1.0 - d * d / (peak + d - start);
    c *= new_peak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(c, vec3(new_peak), g);
}

// AgX (Troy Sobotka), in the form Blender 4 ships and Filament / three.js port: linear
// sRGB → linear Rec.2020, the inset matrix, log2 encoding of [-12.47393, 4.026069] EV
// (10 stops under and 6.5 over middle grey 0.18) onto [0, 1], the 6th-order polynomial
// fit of the default contrast sigmoid (Benjamin Wrensch, iolite), the outset matrix, then
// decoding with the 2.2 power the sigmoid was built for, back to linear sRGB. The output is
// display-referred LINEAR in [0, 1] like every other operator here: the gamma node encodes
// it (with the piecewise sRGB curve, which differs from a pure 2.2 only in the deep shadows).
vec3 ag_agx(vec3 c) {
    // Blender's AgX inset and (inverted) outset matrices, columns.
    const mat3 inset = mat3(0.856627153315983, 0.137318972929847, 0.11189821299995,
                            0.0951212405381588, 0.761241990602591, 0.0767994186031903,
                            0.0482516061458583, 0.101439036467562, 0.811302368396859);
    const mat3 outset = mat3(1.1271005818144368, -0.1413297634984383, -0.14132976349843826,
                             -0.11060664309660323, 1.157823702216272, -0.11060664309660294,
                             -0.016493938717834573, -0.016493938717834257, 1.2519364065950405);
    const float min_ev = -12.47393, max_ev = 4.026069;
    vec3 v = inset * ag_bt709_to_bt2020(c);
    // 1e-10 keeps log2 finite for black; anything under 2^min_ev clamps to 0 anyway.
    v = (log2(max(v, vec3(1e-10))) - min_ev) / (max_ev - min_ev);
    v = min(max(v, vec3(0.0)), vec3(1.0));
    vec3 v2 = v * v, v4 = v2 * v2;
    v = 15.5 * v4 * v2 - 40.14 * v4 * v + 31.96 * v4 - 6.868 * v2 * v + 0.4298 * v2 +
        0.1191 * v - 0.00232;
    v = pow(max(outset * v, vec3(0.0)), vec3(2.2));
    return min(max(ag_bt2020_to_bt709(v), vec3(0.0)), vec3(1.0));
}

// The ITU-R BT.2390 EETF (section 5.4, black level 0), per channel, nits in and out: in
// the PQ domain normalised to the source peak, the identity up to the knee
// KS = 1.5 max_lum - 0.5, then a Hermite spline that ends at max_lum (the display peak,
// normalised alike) at the source peak. Light above the source peak clips to it.
vec3 ag_bt2390(vec3 nits, float src_pq, float max_lum) {
    vec3 e1 = min(ag_pq_encode(nits / 10000.0) / src_pq, 1.0);
    float ks = 1.5 * max_lum - 0.5;
    vec3 t = (e1 - ks) / (1.0 - ks), t2 = t * t, t3 = t2 * t;
    vec3 p = (2.0 * t3 - 3.0 * t2 + 1.0) * ks + (t3 - 2.0 * t2 + t) * (1.0 - ks) +
             (-2.0 * t3 + 3.0 * t2) * max_lum;
    // At e1 = ks the spline equals ks: <= also keeps ks = 1 (no roll-off) clear of 0/0.
    vec3 e2 = mix(p, e1, lessThanEqual(e1, vec3(ks)));
    return ag_pq_decode(e2 * src_pq) * 10000.0;
}

#endif
