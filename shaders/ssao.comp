#version 460
// ssao: ambient occlusion from planar depth and view-space normals, estimated as the
// ray tracer's render_ao defines it: the cosine-weighted fraction of the hemisphere around
// the normal whose rays meet nothing within radius_m (1 = open).
//   METHOD 0, hemisphere (the lecture's): `count` points around the view-space position Q,
//     along cosine-weighted directions of the normal's hemisphere, are projected back to
//     the image; a point lies in an occluder when the depth buffer there is in front of it
//     by more than bias_m and that surface is within radius_m of Q (the range check).
//   METHOD 1, horizon (Jimenez et al. 2016, "Practical Realtime Strategies for Accurate
//     Indirect Occlusion", GTAO): `count` slices through the view vector; in each, `steps`
//     depth samples per side find the highest horizon within radius_m, and the
//     cosine-weighted visible arc between the two horizons (clamped to the normal's
//     hemisphere) is integrated in closed form. Each depth sample is read as the point where
//     the ray through it meets its pixel's tangent plane (see sample_point).
// The result is raised to `power`. Sky pixels are exactly 1; sky samples never occlude.
// SCALE 2: one AO texel per 2x2 frame pixels, evaluated at the top-left pixel's centre.
// FUSED: also writes colour x AO (full resolution without the filter: one pass).
// TEMPORAL (passes/ssao.cpp, `temporal` auto/on): on the temporal path (always with `on`;
// with `auto` once the history is valid) the pass takes temporal_count slices of
// temporal_steps steps instead, and turns each pixel's slice angle and step offset by the
// frame index's point of the R2 sequence (see ag_ssao_frame_shift), so successive frames
// sample other directions and distances and ssao_temporal.comp averages them. Each slice
// then walks one side only (the side alternating in a checkerboard over texels and frames,
// so the filter and the history see both): the steps are most of the pass's cost, and a
// side keeps all its steps, where fewer steps per side bias the horizon's maximum towards
// open (measured: 1 slice x 10 steps on one side beats 1 x 8 on both, at 10 loads for 16;
// docs/performance.md). On the full
// path (auto's first frame, after a cut) it is exactly the single-frame estimate. The AO
// image is then RG16F: the AO (after `power`, as without TEMPORAL) and its weight (see
// occlusion()).
// Depth and normals come as the node's guide (xyz the camera-facing unit normal, w the
// depth, passes/ssao.h): one imageLoad per horizon step, which on lavapipe is most of the
// step's cost.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "ssao.glsl"
#ifndef METHOD
#define METHOD 1
#endif
#ifndef FUSED
#define FUSED 0
#endif
#ifndef TEMPORAL
#define TEMPORAL 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_guide_img) uniform readonly image2D guide_img;
layout(binding = 1, AG_FMT_ao_img) uniform writeonly image2D ao_img;
#if FUSED
layout(binding = 2, AG_FMT_color_in) uniform readonly image2D color_in;
layout(binding = 3, AG_FMT_color_out) uniform writeonly image2D color_out;
#endif
#if TEMPORAL
#define AG_FRAME_BINDING 4
#include "frame.glsl"
#endif
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size; // the frame (depth image), pixels
    float radius_m;
    float bias_m;
    float power;
    float max_radius_px;
    int count; // hemisphere: points; horizon: slices
    int steps; // horizon: depth samples per side of a slice
    int scale; // frame pixels per AO texel, per axis
    int temporal_count; // TEMPORAL: slices on the temporal path
    int temporal_steps; // TEMPORAL: steps per side on the temporal path
    int temporal_always; // TEMPORAL: 1 for `on` (temporal path on every frame), 0 for `auto`
} pc;

const float PI = 3.14159265358979;

float depth_at(ivec2 p) { return imageLoad(guide_img, p).w; }
bool inside(ivec2 p) { return all(greaterThanEqual(p, ivec2(0))) && all(lessThan(p, ivec2(pc.size))); }
vec3 position_at(ivec2 p, float d) { return ag_view_position(vec2(p) + 0.5, d, pc.tan_half, pc.size); }

#if METHOD == 0
// The occlusion functions return (AO, its weight): the weight is what averages of several
// frames' estimates weigh them by (ssao_temporal.comp), so their average is the estimate of
// all their samples together.
vec2 occlusion(ivec2 q, vec3 P, vec3 N, float noise0, float noise1, int count, int steps,
               int sides, float half_turn) {
    // An orthonormal frame around N.
    vec3 t = normalize(abs(N.z) < 0.999 ? cross(N, vec3(0, 0, 1)) : cross(N, vec3(1, 0, 0)));
    vec3 b = cross(N, t);
    vec3 origin = P + N * pc.bias_m;
    int open = 0;
    for (int k = 0; k < count; ++k) {
        // Malley: stratified radii and golden-angle turns on the disc, lifted to the
        // hemisphere, give cosine-weighted directions; the pixel's noise turns the set.
        float u = (float(k) + 0.5) / float(count);
        float phi = 2.0 * PI * fract(float(k) * 0.618034 + noise0);
        float r = sqrt(u);
        vec3 dir = t * (r * cos(phi)) + b * (r * sin(phi)) + N * sqrt(max(0.0, 1.0 - u));
        // Points in the outer half of the radius: one past an occluder lies behind it in
        // the depth buffer, so a blocked ray is seen wherever along it the blocker is.
        float len = pc.radius_m * (0.5 + 0.5 * fract(float(k) * 0.754878 + noise1));
        vec3 T = origin + dir * len;
        if (!(T.z < 0.0)) { ++open; continue; } // behind the camera: nothing to compare
        ivec2 s = ivec2(floor(ag_project(T, pc.tan_half, pc.size)));
        if (!inside(s)) { ++open; continue; }
        float ds = depth_at(s);
        if (ag_is_sky(ds) || ds > -T.z - pc.bias_m) { ++open; continue; }
        // The range check: the surface in front of T must lie within radius_m of Q in
        // depth, or it is a foreground object far from Q, not an occluder of Q. (Depth
        // only, not 3D distance: the surface point on T's pixel is not the point that
        // blocks the ray Q -> T, and the 3D test rejected too many true occluders.)
        if (abs(ds + P.z) > pc.radius_m) ++open;
    }
    return vec2(float(open) / float(count), float(count));
}
#else
// The cosine-weighted visible part of a slice between the view vector (angle 0) and a
// horizon at angle h, for a projected normal at angle n: integral of cos(t - n) |sin t| dt.
float arc(float h, float n) { return 0.25 * (-cos(2.0 * h - n) + cos(n) + 2.0 * h * sin(n)); }

// The surface point a horizon sample sees at image point `at` inside pixel s (depth ds).
// It must lie in the slice's plane (the plane through the eye and the image line of the
// slice), or an open plane's horizon would not be its tangent: so it is taken on the ray
// through `at`, not at the pixel centre. Its depth is where that ray meets the pixel's
// tangent plane (its stored normal through its centre's point), not the centre's depth:
// exact on planes, as before. Where a surface is seen edge-on (a silhouette) that plane is
// nearly parallel to the ray, and the ray through `at` may pass beside the surface
// altogether (above a sphere's rim, when the pixel centre is just inside it): the centre's
// depth there put the point half a pixel above the rim's tangent plane, and a lone convex
// object occluded itself (a lone sphere's silhouette came out at AO 0.917, issue 15). So a
// sample whose plane depth lies more than kMaxShiftPx pixel footprints from the centre's
// is not a surface the slice can see there: it is skipped (which errs towards open, as
// sky samples do). Returns false for such a sample.
const float kMaxShiftPx = 4.0;
bool sample_point(ivec2 s, vec2 at, vec4 g, float ppt, out vec3 X) {
    float ds = g.w;
    vec3 S = position_at(s, ds);
    vec3 Ns = g.xyz;
    vec3 R = ag_view_position(at, 1.0, pc.tan_half, pc.size); // the ray, planar depth 1
    float t = dot(S, Ns) / dot(R, Ns);                        // planar depth on the plane
    X = R * t;
    return abs(t - ds) <= kMaxShiftPx * ds / ppt; // false for a NaN or infinite t too
}

// Where the surface leaves the radius between a sample A within it and the next, B, beyond
// it (offsets from the origin; their normals NA, NB): the chord A -> B meets |X| = radius at
// A + s (B - A), s the root in (0, 1) of |A + s D|^2 = r2. Returns the cosine of that point's
// angle from V, or -1 (no horizon) unless the chord lies within kCrossingSlope of both
// tangent planes: a step to another surface (an edge in front of a far wall) is no surface
// between the two, and a crease's chord cuts through the air.
const float kCrossingSlope = 0.25; // sin 14.5 deg
float crossing_cos(vec3 A, vec3 B, vec3 NA, vec3 NB, vec3 V, float r2) {
    vec3 D = B - A;
    float dd = dot(D, D);
    float slope = kCrossingSlope * sqrt(dd);
    if (!(abs(dot(D, NA)) <= slope && abs(dot(D, NB)) <= slope)) return -1.0;
    float b = dot(A, D), c = dot(A, A) - r2; // c < 0: A is inside
    float s = (-b + sqrt(max(b * b - dd * c, 0.0))) / dd;
    vec3 X = A + clamp(s, 0.0, 1.0) * D;
    return dot(X, V) * inversesqrt(r2);
}

vec2 occlusion(ivec2 q, vec3 P, vec3 N, float noise0, float noise1, int count, int steps,
               int sides, float half_turn) {
    vec3 V = normalize(-P);
    vec3 origin = P + N * pc.bias_m;
    // The radius in frame pixels at this depth (a sphere of radius_m seen face-on).
    float ppt = 0.5 * pc.size.y / pc.tan_half.y;
    float radius_px = min(pc.radius_m * ppt / -P.z, pc.max_radius_px);
    if (radius_px < 1.0) return vec2(1.0, float(count)); // below a pixel: nothing resolvable
    vec2 centre = vec2(q) + 0.5;
    float r2 = pc.radius_m * pc.radius_m;
    float visible = 0.0, open = 0.0;
    for (int i = 0; i < count; ++i) {
        // One side (sides 1): the walk along +dir only; `half_turn` 1 turns it to the
        // slice's other side (a slice is symmetric: phi + pi is the same slice reversed).
        float phi = (float(i) + noise0) * PI / float(count) + PI * half_turn;
        vec2 dir_px = vec2(cos(phi), sin(phi)); // image y grows downward
        vec3 D = vec3(dir_px.x, -dir_px.y, 0.0);
        vec3 ortho = D - V * dot(D, V); // the slice's in-plane axis, perpendicular to V
        vec3 axis = normalize(cross(ortho, V));
        vec3 np = N - axis * dot(N, axis); // the normal projected into the slice
        float np_len = length(np);
        if (np_len < 1e-6) continue;
        float cos_n = clamp(dot(np, V) / np_len, -1.0, 1.0);
        float n = (dot(ortho, np) < 0.0 ? -1.0 : 1.0) * acos(cos_n);
        // Side +1 walks along +dir_px (positive angles, towards `ortho`), side -1 along -dir.
        float cos_h[2] = float[2](-1.0, -1.0);
        for (int side = 0; side < sides; ++side) {
            float sgn = side == 0 ? 1.0 : -1.0;
            // The previous sample, when it lay within the radius (for the crossing below).
            bool inner = false;
            vec3 inner_H = vec3(0.0), inner_N = vec3(0.0);
            for (int j = 0; j < steps; ++j) {
                // Quadratic spacing puts more samples close in, where contact occlusion
                // is; at least one pixel per step so no step re-reads the centre.
                float t = (float(j) + noise1) / float(steps);
                float off = max(radius_px * t * t, float(j + 1));
                if (off > radius_px) break;
                vec2 at = centre + sgn * dir_px * off;
                ivec2 s = ivec2(floor(at));
                if (!inside(s)) break;
                vec4 g = imageLoad(guide_img, s);
                bool was_inner = inner;
                inner = false;
                if (ag_is_sky(g.w)) continue; // the sky occludes nothing
                vec3 X;
                if (!sample_point(s, at, g, ppt, X)) continue;
                vec3 H = X - origin;
                float l2 = dot(H, H);
                if (l2 > r2) {
                    // Beyond the radius (render_ao ignores it), after a sample within it:
                    // the surface crosses the radius between the two, where its highest
                    // point within reach is (a wall rising away), and the sparse outer steps
                    // miss it. Taken as the point where the chord between the two samples
                    // meets the sphere, when both lie on one smooth surface.
                    if (was_inner) {
                        cos_h[side] =
                            max(cos_h[side], crossing_cos(inner_H, H, inner_N, g.xyz, V, r2));
                    }
                    continue;
                }
                if (l2 < 1e-12) continue;
                cos_h[side] = max(cos_h[side], dot(H, V) * inversesqrt(l2));
                inner = true;
                inner_H = H;
                inner_N = g.xyz;
            }
        }
        float h1 = acos(clamp(cos_h[0], -1.0, 1.0));
        // Nothing below the tangent plane counts: clamp to the normal's hemisphere.
        h1 = n + min(h1 - n, 0.5 * PI);
        if (sides == 1) {
            // The half-slice from the view vector to its + horizon, and its open value.
            visible += np_len * arc(h1, n);
            open += np_len * arc(n + 0.5 * PI, n);
            continue;
        }
        float h0 = -acos(clamp(cos_h[1], -1.0, 1.0));
        h0 = n + max(h0 - n, -0.5 * PI);
        visible += np_len * (arc(h0, n) + arc(h1, n));
        open += np_len * (cos(n) + n * sin(n)); // the same slice without occluders
    }
    // GTAO divides by the slice count: exact only as the slices cover every direction (an
    // open plane seen obliquely gives 0.92 with 3 slices). Dividing by the same slices'
    // open value instead is exact on open surfaces for any count, and far less noisy (a
    // ratio estimator: consistent as the slices grow).
    // The weight: the slices' open value (about 1 each), so that frames averaged by it give
    // this same ratio over all their slices together (an average of per-frame ratios of one
    // slice each measured +0.003 to +0.007 more bias towards open).
    return open > 0.0 ? vec2(clamp(visible / open, 0.0, 1.0), open) : vec2(1.0, float(count));
}
#endif

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(ao_img))) return;
    ivec2 q = min(p * pc.scale, ivec2(pc.size) - 1);
    vec4 g = imageLoad(guide_img, q);
    float d = g.w;
    float ao = 1.0, weight = 0.0;
    if (!ag_is_sky(d)) {
        vec3 P = position_at(q, d);
        vec3 N = g.xyz;
        int count = pc.count, steps = pc.steps, sides = 2;
        float half_turn = 0.0;
        vec2 shift = vec2(0.0);
#if TEMPORAL
        if (pc.temporal_always != 0 || ag_frame.history_valid != 0u) {
            count = pc.temporal_count;
            steps = pc.temporal_steps;
            shift = ag_ssao_frame_shift(ag_frame.frame_index);
            sides = 1;
            half_turn = float((uint(p.x + p.y) + ag_frame.frame_index) & 1u); // checkerboard
        }
#endif
        // Two decorrelated noise values: the second from a shifted pixel.
        vec2 o = occlusion(q, P, N, fract(ag_ign(vec2(q)) + shift.x),
                            fract(ag_ign(vec2(q) + vec2(47.0, 17.0)) + shift.y), count, steps,
                            sides, half_turn);
        // NaN guard: a NaN estimate (degenerate input) must not reach the colour.
        ao = isnan(o.x) ? 1.0 : pow(clamp(o.x, 0.0, 1.0), pc.power);
        // With its weight (ssao_temporal.comp averages by it); NaN or none: the nominal.
        weight = o.y > 0.0 && o.y < 1e6 ? o.y : float(count);
    }
    imageStore(ao_img, p, vec4(ao, weight, 0.0, 0.0));
#if FUSED
    vec4 c = imageLoad(color_in, p);
    imageStore(color_out, p, vec4(c.rgb * ao, c.a));
#endif
}
