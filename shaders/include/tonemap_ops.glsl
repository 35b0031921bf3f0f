// Tone-mapping operators, evaluated in fp32 (ACES fits overflow in fp16 from ~160).
#ifndef AG_TONEMAP_OPS_GLSL
#define AG_TONEMAP_OPS_GLSL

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

#endif
