// Pointwise body of exposure's apply step (see pw_main.glsl). Fixed: the scale is a push
// constant. AUTO: the metered scale is read from a buffer at binding AG_PW_B2 (the pass's
// third use), so the apply still fuses with what follows.
struct AG_PW_PARAMS {
    float scale;
};
#ifdef AUTO
// A uniform block: on lavapipe far cheaper to read than a storage buffer (engine/graph/fusion.cpp).
layout(std140, binding = AG_PW_B2) uniform AG_PW_ID(Result) { float scale; }
AG_PW_ID(result);
#endif

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
#ifdef AUTO
    const float scale = AG_PW_ID(result).scale;
#else
    const float scale = prm.scale;
#endif
    // Clamp to the half range so a huge scale cannot produce Inf in the RGBA16F output.
    return vec4(min(c.rgb * scale, vec3(AG_HALF_MAX)), c.a);
}
#undef AUTO
