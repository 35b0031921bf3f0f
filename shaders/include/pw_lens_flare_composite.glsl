// Pointwise body of the lens flare's last step (see pw_main.glsl and
// lens_flare_composite.comp): the flare, upsampled bilinearly from 1/4 resolution from the
// sampler at binding AG_PW_B2 (the pass's third use), added to the colour.
struct AG_PW_PARAMS {
    float max_value; // the sum's clamp: the RGBA16F range, so a bright flare cannot make Inf
};
layout(binding = AG_PW_B2) uniform sampler2D AG_PW_ID(flare);

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    const vec3 f = texture(AG_PW_ID(flare), (vec2(p) + 0.5) / vec2(size)).rgb;
    return vec4(min(c.rgb + f, vec3(prm.max_value)), c.a);
}
