#version 460
// depth_of_field (gather): full resolution composite. The background is the sharp input,
// blended into the far field over CoC diameters IN_FOCUS .. 2 IN_FOCUS; the near field
// (premultiplied) goes over it: out = near.rgb + (1 - near.a) * background. Both fields are
// upsampled bilinearly, one linear-filtered fetch each (lavapipe filters in fp32; the
// weights here are 1/4 and 3/4, exact at any sub-texel precision); the far field only from
// texels where it was computed: dof_gather.comp stores it as (rgb, 1) or (0, 0, 0, 0), which
// is premultiplied by its alpha, so the filtered fetch is the alpha-weighted sum.
#extension GL_GOOGLE_include_directive : require
#include "dof.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D color_img;
layout(binding = 1, AG_FMT_1) uniform readonly image2D depth_img;
layout(binding = 2) uniform sampler2D near_img;
layout(binding = 3) uniform sampler2D far_img;
layout(binding = 4, AG_FMT_4) uniform writeonly image2D out_img;
layout(push_constant) uniform Push {
    float scale, inv_focus, max_coc, sharp, wide;
} pc;

// The pixel's own field at full resolution for the small CoCs the half-resolution field
// cannot blur by (radius <= wide / 2 < 2 px, so a 5x5 footprint holds it), by the same
// rule as the far field in dof_gather.comp: neighbours at its depth or behind, their radii
// clamped to its own, weighted by coverage over disc area.
vec3 small_field(ivec2 p, float coc, vec3 centre) {
    ivec2 size = imageSize(color_img);
    float rp = 0.5 * abs(coc);
    vec3 sum = vec3(0.0);
    float wsum = 0.0;
    int reach = min(int(rp + 0.5), 2); // taps beyond rp + 0.5 have no coverage
    if (reach == 0) return centre;
    for (int j = -reach; j <= reach; ++j)
        for (int i = -reach; i <= reach; ++i) {
            float d = length(vec2(i, j));
            if (d > rp + 0.5) continue;
            ivec2 q = clamp(p + ivec2(i, j), ivec2(0), size - 1);
            float cq = ag_dof_coc(imageLoad(depth_img, q).r, pc.scale, pc.inv_focus, pc.max_coc);
            if (!(cq >= coc - 1.0)) continue;
            float r = min(0.5 * abs(cq), rp);
            float rr = max(r, 0.5);
            float w = ag_dof_cover(r, d) / (rr * rr);
            sum += w * imageLoad(color_img, q).rgb;
            wsum += w;
        }
    return wsum > 0.0 ? sum / wsum : centre;
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(out_img))) return;
    vec4 sharp = imageLoad(color_img, p);
    float coc = ag_dof_coc(imageLoad(depth_img, p).r, pc.scale, pc.inv_focus, pc.max_coc);

    // Half-resolution texel space: (p + 0.5) / 2; clamp-to-edge is the old index clamp.
    vec2 uv = (vec2(p) + 0.5) * 0.5 / vec2(textureSize(near_img, 0));
    float ac = abs(coc);
    // The far field only where the crossfade to it has begun (fetches are what costs here).
    vec4 near = textureLod(near_img, uv, 0.0);
    vec4 far = ac > pc.wide - 1.0 ? textureLod(far_img, uv, 0.0) : vec4(0.0);
    // Small CoCs: the full-resolution field; wide ones: the half-resolution field, whose
    // gather radius is reduced so its 2x2 box and bilinear upsample make up the rest of
    // the disc's variance; a one-pixel crossfade between them.
    vec3 bg = sharp.rgb;
    if (ac > pc.sharp) {
        float t = far.a > 0.0 ? clamp(ac - (pc.wide - 1.0), 0.0, 1.0) : 0.0;
        vec3 small = t < 1.0 ? small_field(p, coc, sharp.rgb) : vec3(0.0);
        bg = t > 0.0 ? mix(small, far.rgb / far.a, t) : small;
    }
    vec3 c = near.rgb + (1.0 - near.a) * bg;
    imageStore(out_img, p, vec4(c, sharp.a));
}
