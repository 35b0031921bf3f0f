#version 460
// FXAA in the manner of Lottes' FXAA 3.11 quality path (NVIDIA, 2011), written from the
// algorithm's description:
//  1. local contrast of the luma cross; below max(edge_threshold_min, edge_threshold * max)
//     the pixel is left alone;
//  2. edge orientation from the 3x3 second differences; the pixel pair across the edge is the
//     steeper side;
//  3. walk along the edge in both directions from the midpoint between the pair, reading the
//     luma there (the pair's mean while the edge continues) until it leaves the pair's local
//     average by a quarter of the gradient - the edge's ends;
//  4. the nearer end decides: if its luma lies on the other side of the average than this
//     pixel's, shift the sample across the edge by 1/2 - distance / edge length;
//  5. subpixel aliasing: the 3x3 low-pass against the centre, smoothstepped and squared, sets
//     a minimum shift, times `subpixel`;
//  6. one read of the colour at the shifted position.
// Every read sits halfway between two texels across the edge or at a fraction of the way
// across it, so a bilinear tap (BILINEAR 1, FXAA's way: cheap on GPUs) and the mean or mix of
// two texel loads (BILINEAR 0: exact, and about 2x cheaper on lavapipe, where a filtered tap
// costs ~7 loads: 57 vs 121 ms at 1080p) give the same value. The search steps are whole
// pixels for that reason.
// The search's first step reads pairs inside the 3x3 already loaded (issue 13: fewer loads on
// the edge path).
// All-black or flat neighbourhoods stop at step 1 or divide only by quantities kept > 0.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifndef BILINEAR
#define BILINEAR 0
#endif
#ifndef LUMA_TILE
#define LUMA_TILE 0
#endif
#define GROUP 8
layout(local_size_x = GROUP, local_size_y = GROUP) in;
#if BILINEAR
layout(binding = 0) uniform sampler2D color; // linear, clamp to edge
layout(binding = 1) uniform sampler2D luma;  // linear, clamp to edge
#else
layout(binding = 0, AG_FMT_color) uniform readonly image2D color;
layout(binding = 1, AG_FMT_luma) uniform readonly image2D luma;
#endif
layout(binding = 2, AG_FMT_dst) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    float edge_threshold;
    float edge_threshold_min;
    float subpixel;
}
pc;

ivec2 g_size;
vec2 g_inv;
ivec2 edge_clamp(ivec2 q) { return clamp(q, ivec2(0), g_size - 1); }
#if BILINEAR
float L(ivec2 q) { return texelFetch(luma, edge_clamp(q), 0).r; }
vec4 C(ivec2 q) { return texelFetch(color, edge_clamp(q), 0); }
// Luma halfway between texel q and q + a; colour the fraction f of the way from q to q + a.
float Lmid(ivec2 q, ivec2 a) { return textureLod(luma, (vec2(q) + 0.5 + 0.5 * vec2(a)) * g_inv, 0.0).r; }
vec4 Cmix(ivec2 q, ivec2 a, float f) { return textureLod(color, (vec2(q) + 0.5 + f * vec2(a)) * g_inv, 0.0); }
#else
float L(ivec2 q) { return imageLoad(luma, edge_clamp(q)).r; }
vec4 C(ivec2 q) { return imageLoad(color, edge_clamp(q)); }
float Lmid(ivec2 q, ivec2 a) { return 0.5 * (L(q) + L(q + a)); }
#endif

#if LUMA_TILE
// The group's luma and a one-pixel apron, loaded once per group: the 3x3 each pixel tests
// first then reads shared memory instead of nine image loads (neighbours share eight of
// them). The edge search beyond it reads the image.
const int APRON = GROUP + 2;
shared float s_luma[APRON * APRON];
void load_tile(ivec2 origin) {
    for (uint i = gl_LocalInvocationIndex; i < APRON * APRON; i += GROUP * GROUP)
        s_luma[i] = L(origin + ivec2(int(i) % APRON, int(i) / APRON) - 1);
    barrier();
}
float L3(ivec2 p, ivec2 o) {
    ivec2 q = ivec2(gl_LocalInvocationID.xy) + 1 + o;
    return s_luma[q.y * APRON + q.x];
}
#else
float L3(ivec2 p, ivec2 o) { return L(p + o); }
#endif

// Search step lengths in pixels (the first is the initial offset): fine near the pixel,
// coarse far away, as the 3.11 quality presets do; 27 px reach each way.
const int STEPS = 12;
const int kStep[STEPS] = int[](1, 1, 1, 1, 1, 2, 2, 2, 2, 2, 4, 8); // kStep[0] == 1: see below

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    g_size = imageSize(dst);
#if LUMA_TILE
    load_tile(ivec2(gl_WorkGroupID.xy) * GROUP); // before the return: every invocation waits
#endif
    if (ag_outside(p, g_size)) return;
    g_inv = 1.0 / vec2(g_size);
    vec4 center = C(p);

    float m = L3(p, ivec2(0)), n = L3(p, ivec2(0, -1)), s = L3(p, ivec2(0, 1));
    float w = L3(p, ivec2(-1, 0)), e = L3(p, ivec2(1, 0));
    float mx = max(max(max(n, s), max(w, e)), m), mn = min(min(min(n, s), min(w, e)), m);
    float range = mx - mn;
    if (range <= 0.0 || range < max(pc.edge_threshold_min, mx * pc.edge_threshold)) {
        imageStore(dst, p, vec4(ag_sanitize(center.rgb), center.a));
        return;
    }
    float nw = L3(p, ivec2(-1, -1)), ne = L3(p, ivec2(1, -1));
    float sw = L3(p, ivec2(-1, 1)), se = L3(p, ivec2(1, 1));

    // Change along x (a vertical edge) against change along y (a horizontal edge).
    float dxx = abs(nw - 2.0 * n + ne) + 2.0 * abs(w - 2.0 * m + e) + abs(sw - 2.0 * s + se);
    float dyy = abs(nw - 2.0 * w + sw) + 2.0 * abs(n - 2.0 * m + s) + abs(ne - 2.0 * e + se);
    bool horizontal = dyy >= dxx;

    float l1 = horizontal ? n : w, l2 = horizontal ? s : e;
    float g1 = abs(l1 - m), g2 = abs(l2 - m);
    bool first = g1 >= g2; // the pair is (p, the n/w neighbour)
    float gradient = 0.25 * max(g1, g2);
    float average = 0.5 * ((first ? l1 : l2) + m);
    ivec2 across = horizontal ? ivec2(0, 1) : ivec2(1, 0);
    if (first) across = -across;
    ivec2 along = horizontal ? ivec2(1, 0) : ivec2(0, 1);

    // The first step (one pixel each way) reads pairs inside the 3x3 already loaded.
    int k1 = 1, k2 = 1;
    float e1 = 0.5 * (horizontal ? w + (first ? nw : sw) : n + (first ? nw : ne)) - average;
    float e2 = 0.5 * (horizontal ? e + (first ? ne : se) : s + (first ? sw : se)) - average;
    bool done1 = abs(e1) >= gradient, done2 = abs(e2) >= gradient;
    for (int i = 1; i < STEPS && !(done1 && done2); ++i) {
        if (!done1) {
            k1 += kStep[i];
            e1 = Lmid(p - along * k1, across) - average;
            done1 = abs(e1) >= gradient;
        }
        if (!done2) {
            k2 += kStep[i];
            e2 = Lmid(p + along * k2, across) - average;
            done2 = abs(e2) >= gradient;
        }
    }
    bool nearer1 = k1 < k2;
    float dist = float(min(k1, k2)), edge_len = float(k1 + k2); // each >= one pixel
    float edge_offset = 0.5 - dist / edge_len;
    // Shift only towards the side this pixel does not belong to: the nearer end's luma has to
    // lie on the far side of the average from this pixel's.
    bool m_below = m < average;
    bool correct = ((nearer1 ? e1 : e2) < 0.0) != m_below;
    float offset = correct ? edge_offset : 0.0;

    float lowpass = (2.0 * (n + s + w + e) + (nw + ne + sw + se)) / 12.0;
    float sub = min(abs(lowpass - m) / range, 1.0); // range > 0 here
    sub = sub * sub * (3.0 - 2.0 * sub);
    offset = max(offset, sub * sub * pc.subpixel);

#if BILINEAR
    vec4 c = Cmix(p, across, offset);
#else
    vec4 c = mix(center, C(p + across), offset); // the centre's colour is already loaded
#endif
    imageStore(dst, p, vec4(ag_sanitize(c.rgb), center.a));
}
