// Pointwise body of vignette (see pw_main.glsl and vignette.comp for the two modes).
#ifndef MODE
#define MODE 0
#endif
struct AG_PW_PARAMS {
    vec4 color;        // rgb: the tint where the vignette is complete
    vec2 center;       // uv
    float scale;       // 3 * intensity
    float smooth_exp;  // 5 * smoothness
    float round_exp;   // 6 - 5 * roundness: 1 is a circle (ellipse), larger is squarer
    float rounded;     // 1: circular in pixels (x scaled by the aspect); 0: fits the frame
    float tan_half_fov_y;
};

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    vec2 uv = (vec2(p) + 0.5) / vec2(size);
    float aspect = float(size.x) / float(size.y);
#if MODE == 0
    vec2 d = abs(uv - prm.center) * prm.scale;
    d.x *= mix(1.0, aspect, prm.rounded);
    // x^1 = x (also at 0, where GLSL leaves pow undefined): the host defines these when
    // an exponent is exactly 1, the defaults.
#ifdef ROUND_EXP_ONE
    d = min(d, vec2(1.0));
#else
    d = pow(min(d, vec2(1.0)), vec2(prm.round_exp));
#endif
#ifdef SMOOTH_EXP_ONE
    float f = max(1.0 - dot(d, d), 0.0);
#else
    float f = pow(max(1.0 - dot(d, d), 0.0), prm.smooth_exp);
#endif
    vec3 k = mix(prm.color.rgb, vec3(1.0), f);
#else
    vec2 t = 2.0 * (uv - prm.center) * vec2(prm.tan_half_fov_y * aspect, prm.tan_half_fov_y);
    float q = 1.0 + dot(t, t);
    vec3 k = vec3(1.0 / (q * q));
#endif
    // Finite, non-negative in; k in [0, 1]: the product cannot overflow or make NaN, but an
    // unsanitised upstream NaN is zeroed explicitly rather than multiplied through.
    return vec4(ag_sanitize(c.rgb) * k, c.a);
}
#undef MODE
#undef ROUND_EXP_ONE
#undef SMOOTH_EXP_ONE
