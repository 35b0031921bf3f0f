// Pointwise body of the host phase's swizzle (see pw_main.glsl): RGBA -> BGRA.
struct AG_PW_PARAMS {
    float unused; // a parameter block is never empty
};

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    return c.bgra;
}
