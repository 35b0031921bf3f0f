#version 460
// FXAA in the manner of Lottes' FXAA 3.11 quality path (NVIDIA, 2011), written from the
// algorithm's description:
//  1. local contrast of the luma cross; below max(edge_threshold_min, edge_threshold * max)
//     the pixel is left alone;
//  2. edge orientation from the 3x3 second differences; the pixel pair across the edge is the
//     steeper side;
//  3. walk along the edge in both directions from the midpoint between the pair, reading the
//     bilinear luma (the pair's mean while the edge continues) until it leaves the pair's
//     local average by a quarter of the gradient - the edge's ends;
//  4. the nearer end decides: if its luma lies on the other side of the average than this
//     pixel's, shift the sample across the edge by 1/2 - distance / edge length;
//  5. subpixel aliasing: the 3x3 low-pass against the centre, smoothstepped and squared, sets
//     a minimum shift, times `subpixel`;
//  6. one bilinear read of the colour at the shifted position.
// All-black or flat neighbourhoods stop at step 1 or divide only by quantities kept > 0.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2D color; // linear, clamp to edge
layout(binding = 1) uniform sampler2D luma;  // linear, clamp to edge
layout(binding = 2, AG_FMT_2) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    float edge_threshold;
    float edge_threshold_min;
    float subpixel;
}
pc;

ivec2 g_size;
float L(ivec2 q) { return texelFetch(luma, clamp(q, ivec2(0), g_size - 1), 0).r; }
float Ls(vec2 uv) { return textureLod(luma, uv, 0.0).r; }

// Search step lengths in pixels after the first (a 12-tap schedule: fine near the pixel,
// coarse far away, as the 3.11 quality presets do).
const int STEPS = 12;
const float kStep[STEPS] = float[](1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0);

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    g_size = imageSize(dst);
    if (ag_outside(p, g_size)) return;
    vec2 inv = 1.0 / vec2(g_size);
    vec2 uv = (vec2(p) + 0.5) * inv;
    vec4 center = texelFetch(color, p, 0);

    float m = L(p), n = L(p + ivec2(0, -1)), s = L(p + ivec2(0, 1));
    float w = L(p + ivec2(-1, 0)), e = L(p + ivec2(1, 0));
    float mx = max(max(max(n, s), max(w, e)), m), mn = min(min(min(n, s), min(w, e)), m);
    float range = mx - mn;
    if (range <= 0.0 || range < max(pc.edge_threshold_min, mx * pc.edge_threshold)) {
        imageStore(dst, p, vec4(ag_sanitize(center.rgb), center.a));
        return;
    }
    float nw = L(p + ivec2(-1, -1)), ne = L(p + ivec2(1, -1));
    float sw = L(p + ivec2(-1, 1)), se = L(p + ivec2(1, 1));

    // Change along x (a vertical edge) against change along y (a horizontal edge).
    float dxx = abs(nw - 2.0 * n + ne) + 2.0 * abs(w - 2.0 * m + e) + abs(sw - 2.0 * s + se);
    float dyy = abs(nw - 2.0 * w + sw) + 2.0 * abs(n - 2.0 * m + s) + abs(ne - 2.0 * e + se);
    bool horizontal = dyy >= dxx;

    float l1 = horizontal ? n : w, l2 = horizontal ? s : e;
    float g1 = abs(l1 - m), g2 = abs(l2 - m);
    bool first = g1 >= g2;
    float gradient = 0.25 * max(g1, g2);
    float across = horizontal ? inv.y : inv.x;
    float average;
    if (first) {
        across = -across;
        average = 0.5 * (l1 + m);
    } else {
        average = 0.5 * (l2 + m);
    }

    vec2 uv0 = uv;
    if (horizontal) uv0.y += 0.5 * across;
    else uv0.x += 0.5 * across;
    vec2 along = horizontal ? vec2(inv.x, 0.0) : vec2(0.0, inv.y);
    vec2 uv1 = uv0 - along, uv2 = uv0 + along;
    float e1 = Ls(uv1) - average, e2 = Ls(uv2) - average;
    bool done1 = abs(e1) >= gradient, done2 = abs(e2) >= gradient;
    for (int i = 1; i < STEPS && !(done1 && done2); ++i) {
        if (!done1) {
            uv1 -= along * kStep[i];
            e1 = Ls(uv1) - average;
            done1 = abs(e1) >= gradient;
        }
        if (!done2) {
            uv2 += along * kStep[i];
            e2 = Ls(uv2) - average;
            done2 = abs(e2) >= gradient;
        }
    }
    float d1 = horizontal ? uv.x - uv1.x : uv.y - uv1.y;
    float d2 = horizontal ? uv2.x - uv.x : uv2.y - uv.y;
    bool nearer1 = d1 < d2;
    float dist = min(d1, d2), edge_len = d1 + d2; // each >= one pixel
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

    vec2 uvf = uv;
    if (horizontal) uvf.y += offset * across;
    else uvf.x += offset * across;
    vec4 c = textureLod(color, uvf, 0.0);
    imageStore(dst, p, vec4(ag_sanitize(c.rgb), center.a));
}
