#version 460
// depth_of_field (gather): the near and far fields at half resolution, after Jimenez 2014
// ("Next Generation Post Processing in Call of Duty: Advanced Warfare") and Sousa 2013
// (CryENGINE 3): scatter as gather. Each sample q of a disc around the pixel contributes
// what its own CoC disc would have scattered onto the pixel: coverage(r_q, distance) over
// the disc's area pi r_q^2.
//   near: samples well in front of the focus (CoC < -wide) within the 3x3 tiles' largest
//         near radius; premultiplied colour and coverage alpha (the share of the lens the
//         near field hides), so the composite lays it over the background.
//   far:  the pixel's own field (its CoC beyond `sharp`, either side of the focus): samples
//         within its radius at its depth or behind it, each radius clamped to the pixel's
//         (Jimenez: a sample behind the pixel is hidden by it), normalised. Samples in front
//         of it are left out, so a sharp foreground never bleeds into the blurred
//         background behind it. Stored as (rgb, the texel's signed CoC), or kNoField where
//         it was not computed: the composite's upsample keeps a texel only where its layer
//         reaches the pixel (dof_composite.comp).
// Samples lie on up to RINGS concentric rings of 8k samples (ring k), an even density over
// the disc, fewer rings for small discs; distances are measured to the texel actually read.
#extension GL_GOOGLE_include_directive : require
#include "dof.glsl"
#ifndef RINGS
#define RINGS 3
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_half_img) uniform readonly image2D half_img; // rgb, a = signed CoC
layout(binding = 1, AG_FMT_tile_img) uniform readonly image2D tile_img; // r: near radius (3x3)
layout(binding = 2, AG_FMT_near_img) uniform writeonly image2D near_img;
layout(binding = 3, AG_FMT_far_img) uniform writeonly image2D far_img;
layout(push_constant) uniform Push {
    float sharp; // CoC diameter (px) below which a pixel is left sharp
    float wide;  // near samples with a CoC wider than this (px) form the near field
    int tile;    // full-resolution pixels per tile
} pc;

const float PI = 3.14159265358979;

// The disc radius to gather with so that, after the 2x2 box of the half-resolution image
// and the bilinear upsample (together ~0.75 px^2 per axis), the blur has the variance of
// the lens's disc of radius r (r^2 / 4 per axis).
float gather_radius(float r) { return sqrt(max(r * r - 3.0, 0.0)); }

ivec2 hsize;

// cos and sin of an angle the compiler folds to a constant.
#define AG_UNIT(a) vec2(cos(a), sin(a))

// The one of v1..v8 that k (1..8, the rings parameter's range) names, by selects: llvmpipe
// evaluates sin and cos as long polynomials, and per ring and texel they cost about a tenth
// of this pass; the constants are the same angles (the image is the same bits).
vec2 pick(int k, vec2 v1, vec2 v2, vec2 v3, vec2 v4, vec2 v5, vec2 v6, vec2 v7, vec2 v8) {
    vec2 v = v8;
    v = k == 7 ? v7 : v;
    v = k == 6 ? v6 : v;
    v = k == 5 ? v5 : v;
    v = k == 4 ? v4 : v;
    v = k == 3 ? v3 : v;
    v = k == 2 ? v2 : v;
    return k == 1 ? v1 : v;
}

// The first sample of ring k (odd rings turned by half a step, pi / 8k, so rings do not
// line up), and the rotation from one sample of the ring to the next (2 pi / 8k).
vec2 ring_start(int k, int rings) {
    vec2 u = pick(k, AG_UNIT(PI / 8.0), vec2(1.0, 0.0), AG_UNIT(PI / 24.0), vec2(1.0, 0.0),
                  AG_UNIT(PI / 40.0), vec2(1.0, 0.0), AG_UNIT(PI / 56.0), vec2(1.0, 0.0));
    return u * (float(k) / float(rings));
}

// Rings for a disc of radius r (full-resolution px): rings closer than one half-resolution
// texel (2 px) apart would read the same texels again.
int rings_for(float r) { return clamp(int(ceil(0.5 * r)), 1, RINGS); }
mat2 ring_step(int k) {
    vec2 u = pick(k, AG_UNIT(PI / 4.0), AG_UNIT(PI / 8.0), AG_UNIT(PI / 12.0), AG_UNIT(PI / 16.0),
                  AG_UNIT(PI / 20.0), AG_UNIT(PI / 24.0), AG_UNIT(PI / 28.0), AG_UNIT(PI / 32.0));
    return mat2(u.x, u.y, -u.y, u.x);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    hsize = imageSize(half_img);
    if (ag_outside(p, hsize)) return;
    vec2 P = (vec2(p) + 0.5) * 2.0; // the texel centre in full-resolution pixels
    vec4 centre = imageLoad(half_img, p);

    ivec2 tsize = imageSize(tile_img);
    ivec2 t = ivec2(P) / pc.tile;
    // The 3x3 tiles' largest near radius, dilated once per tile (dof_tile_dilate.comp): one
    // load instead of nine. At an odd size the last texel's centre can lie one pixel outside
    // the image: its tile is the last one.
    float near_r = imageLoad(tile_img, min(t, tsize - 1)).r;

    vec4 near = vec4(0.0);
    if (near_r > 0.5 * pc.wide) {
        // The area each sample stands for: the disc out to half a ring beyond the last.
        int rings = rings_for(near_r);
        float reach = near_r * (float(rings) + 0.5) / float(rings);
        float area = PI * reach * reach / float(1 + 4 * rings * (rings + 1));
        for (int k = 0; k <= rings; ++k) {
            vec2 dir = k == 0 ? vec2(0.0) : ring_start(k, rings);
            mat2 rot = k == 0 ? mat2(1.0) : ring_step(k);
            for (int j = 0; j < max(1, 8 * k); ++j, dir = rot * dir) {
                vec2 o = dir * near_r;
                ivec2 q = clamp(ivec2(floor((P + o) * 0.5)), ivec2(0), hsize - 1);
                vec4 s = imageLoad(half_img, q);
                if (!(s.a < -pc.wide)) continue;
                float r = max(gather_radius(-0.5 * s.a), 0.5);
                float d = length((vec2(q) + 0.5) * 2.0 - P);
                float w = ag_dof_cover(r, d) * area / (PI * r * r);
                near += vec4(s.rgb * w, w);
            }
        }
        // More than full coverage is the estimate's noise: scale colour and alpha together,
        // which keeps a flat field flat.
        if (near.a > 1.0) near /= near.a;
    }

    vec4 far = vec4(0.0, 0.0, 0.0, AG_DOF_NO_FIELD);
    if (abs(centre.a) > pc.sharp) {
        // The pixel's own field: samples at its depth or behind it (CoC no smaller than its
        // own, less a pixel), radii clamped to its own.
        float rp = gather_radius(0.5 * abs(centre.a));
        vec4 acc = vec4(0.0);
        // Within half a texel of the centre the disc reads only the centre texel.
        int rings = rp < 0.5 ? 0 : rings_for(rp);
        for (int k = 0; k <= rings; ++k) {
            vec2 dir = k == 0 ? vec2(0.0) : ring_start(k, rings);
            mat2 rot = k == 0 ? mat2(1.0) : ring_step(k);
            for (int j = 0; j < max(1, 8 * k); ++j, dir = rot * dir) {
                vec2 o = dir * rp;
                ivec2 q = clamp(ivec2(floor((P + o) * 0.5)), ivec2(0), hsize - 1);
                vec4 s = imageLoad(half_img, q);
                if (!(s.a >= centre.a - 1.0)) continue;
                float r = min(gather_radius(0.5 * abs(s.a)), rp);
                float d = length((vec2(q) + 0.5) * 2.0 - P);
                float rr = max(r, 0.5);
                float w = ag_dof_cover(r, d) / (rr * rr);
                acc += vec4(s.rgb * w, w);
            }
        }
        if (acc.a > 0.0) far = vec4(acc.rgb / acc.a, centre.a);
    }
    imageStore(near_img, p, near);
    imageStore(far_img, p, far);
}
