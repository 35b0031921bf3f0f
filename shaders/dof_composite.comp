#version 460
// depth_of_field (gather): full resolution composite. The background is the sharp input,
// blended into the far field over CoC diameters IN_FOCUS .. 2 IN_FOCUS; the near field
// (premultiplied) goes over it: out = near.rgb + (1 - near.a) * background. The near field
// is upsampled bilinearly, one linear-filtered fetch (lavapipe filters in fp32; the
// weights here are 1/4 and 3/4, exact at any sub-texel precision). The far field is
// upsampled by the same weights over the texels of this pixel's layer only (far_field).
#extension GL_GOOGLE_include_directive : require
#include "dof.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_color_img) uniform readonly image2D color_img;
layout(binding = 1, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 2) uniform sampler2D near_img;
layout(binding = 3, AG_FMT_far_img) uniform readonly image2D far_img; // rgb, a = the texel's CoC
layout(binding = 4, AG_FMT_out_img) uniform writeonly image2D out_img;
#ifndef TILE_SKIP
#define TILE_SKIP 0
#endif
#if TILE_SKIP
layout(binding = 5, AG_FMT_class_img) uniform readonly image2D class_img; // dof_tile_dilate.comp
#endif
layout(push_constant) uniform Push {
    float scale, inv_focus, max_coc, sharp, wide;
    int tile; // full-resolution pixels per tile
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

const float PI = 3.14159265358979;

// The far field at pixel p of CoC `coc`: the bilinear weights of the four texels around
// it, each texel kept only where it belongs to p's layer by the far field's rule of
// dof_gather.comp (at p's depth or behind: its CoC no smaller than p's, less a pixel). A
// 2x2 block an object in front touches carries that object's CoC (dof_prefilter.comp), so
// its colour is not spread over the blurred background around the object (issue 25: a
// 40x highlight behind the focus grew by 2-3 px); what of that object does reach p is
// spill()'s. `boundary`: a texel was left out. Returns the weight kept (0: none).
float far_field(ivec2 p, float coc, out vec3 rgb, out bool boundary) {
    ivec2 hs = imageSize(far_img);
    vec2 u = (vec2(p) + 0.5) * 0.5 - 0.5; // p in texel units, texel centres at integers
    ivec2 base = ivec2(floor(u));
    vec2 f = u - vec2(base);
    vec3 sum = vec3(0.0);
    float wsum = 0.0;
    boundary = false;
    for (int k = 0; k < 4; ++k) {
        ivec2 o = ivec2(k & 1, k >> 1);
        vec4 s = imageLoad(far_img, clamp(base + o, ivec2(0), hs - 1));
        bool layer = s.a > 0.5 * AG_DOF_NO_FIELD && s.a >= coc - 1.0;
        boundary = boundary || !layer;
        vec2 bw = mix(vec2(1.0) - f, f, vec2(o));
        float w = layer ? bw.x * bw.y : 0.0;
        sum += w * s.rgb;
        wsum += w;
    }
    rgb = wsum > 0.0 ? sum / wsum : vec3(0.0);
    return wsum;
}

// Scatter as gather for the pixels in front of p's layer and not in the near field (CoC
// within +-wide): each pixel q within 2 px whose own disc (radius |CoC_q| / 2) reaches p
// gives it cover / disc area of its colour, premultiplied (Jimenez 2014's coverage rule),
// laid over p's background. An in-focus object then spreads by its own CoC only: not at
// all under half a pixel (issue 25's highlight), a little for a 1.5 px one.
vec4 spill(ivec2 p, float coc) {
    ivec2 size = imageSize(color_img);
    vec4 acc = vec4(0.0);
    for (int j = -2; j <= 2; ++j)
        for (int i = -2; i <= 2; ++i) {
            float d = length(vec2(i, j));
            ivec2 q = clamp(p + ivec2(i, j), ivec2(0), size - 1);
            float cq = ag_dof_coc(imageLoad(depth_img, q).r, pc.scale, pc.inv_focus, pc.max_coc);
            float r = 0.5 * abs(cq);
            if (!(cq < coc - 1.0) || cq < -pc.wide || r + 0.5 <= d) continue;
            float rr = max(r, 0.5);
            float w = ag_dof_cover(r, d) / (PI * rr * rr);
            acc += vec4(imageLoad(color_img, q).rgb * w, w);
        }
    // More than full coverage is the estimate's noise (as in the near field).
    return acc.a > 1.0 ? acc / acc.a : acc;
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(out_img))) return;
    vec4 sharp = imageLoad(color_img, p);
#if TILE_SKIP
    // The tile classification: no near field within reach means its texels are all zero
    // (no fetch), and a tile wholly in focus as well is its sharp input as it stands: the
    // same values the full path computes, at the cost of a copy.
    vec4 cls = imageLoad(class_img, p / pc.tile);
    bool no_near = cls.g <= 0.5 * pc.wide;
    if (no_near && cls.b <= pc.sharp) {
        imageStore(out_img, p, sharp);
        return;
    }
#else
    const bool no_near = false;
#endif
    float coc = ag_dof_coc(imageLoad(depth_img, p).r, pc.scale, pc.inv_focus, pc.max_coc);

    // Half-resolution texel space: (p + 0.5) / 2; clamp-to-edge is the old index clamp.
    vec2 uv = (vec2(p) + 0.5) * 0.5 / vec2(textureSize(near_img, 0));
    float ac = abs(coc);
    // The far field only where the crossfade to it has begun (fetches are what costs here).
    vec4 near = no_near ? vec4(0.0) : textureLod(near_img, uv, 0.0);
    vec3 far = vec3(0.0);
    bool boundary = false;
    float far_w = ac > pc.wide - 1.0 ? far_field(p, coc, far, boundary) : 0.0;
    // Small CoCs: the full-resolution field; wide ones: the half-resolution field, whose
    // gather radius is reduced so its 2x2 box and bilinear upsample make up the rest of
    // the disc's variance; a one-pixel crossfade between them.
    vec3 bg = sharp.rgb;
    if (ac > pc.sharp) {
        float t = far_w > 0.0 ? clamp(ac - (pc.wide - 1.0), 0.0, 1.0) : 0.0;
        vec3 small = t < 1.0 ? small_field(p, coc, sharp.rgb) : vec3(0.0);
        bg = t > 0.0 ? mix(small, far, t) : small;
        if (boundary) {
            vec4 s = spill(p, coc);
            bg = s.rgb + (1.0 - s.a) * bg;
        }
    }
    vec3 c = near.rgb + (1.0 - near.a) * bg;
    imageStore(out_img, p, vec4(c, sharp.a));
}
