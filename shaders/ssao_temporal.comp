#version 460
// ssao's temporal accumulation (passes/ssao.cpp, `temporal` auto/on), after GTAO's
// (Jimenez et al. 2016) and XeGTAO's (Intel 2021) practice of spreading the slices over
// frames: this frame's raw AO (ssao.comp, its directions turned per frame) is averaged with
// the history, reprojected by the scene's motion, at the AO's own resolution and before the
// bilateral filter (the history holds unfiltered estimates, so the filter does not compound
// over frames).
//
// The history, RGBA32F, one texel per AO texel: x the average AO (after `power`), y its
// weight (ssao.comp's: the slices' open value, about 1 a slice, 0.5 a temporal frame's
// one-sided slice; 0: none), z the planar depth it was estimated at, w its camera-facing normal
// (octahedral, 10 bits a coordinate, as an integer-valued float: exact in fp32, never NaN).
// Each of the four history texels around the reprojected point counts with its bilinear
// weight where its depth lies within depth_tolerance (relative) of this texel's and its
// normal within normal_cos: elsewhere the surface was not visible there (a disocclusion) or
// is another surface. Motion that is NaN, infinite or off the image, a cut
// (history_valid == 0) and a sky texel keep no history; nothing non-finite is written.
//   AO = (history * n + current * k) / (n + k), n the history's weight (the accepted taps'
//   weights times their bilinear weights), k this frame's (ssao.comp's); the new weight is
//   at most max_weight (history_frames frames' nominal weight): a uniform average until
//   then, an exponential one after.
// COMPOSITE (full resolution without the filter): also writes colour x AO.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "ssao.glsl"
#define AG_FRAME_BINDING 6
#include "frame.glsl"
#ifndef HAS_MOTION
#define HAS_MOTION 0
#endif
#ifndef COMPOSITE
#define COMPOSITE 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_ao_in) uniform readonly image2D ao_in; // this frame's raw AO
layout(binding = 1, AG_FMT_guide_img) uniform readonly image2D guide_img; // passes/ssao.h
layout(binding = 2, AG_FMT_history_prev) uniform readonly image2D history_prev;
layout(binding = 3, AG_FMT_history_next) uniform writeonly image2D history_next;
layout(binding = 4, AG_FMT_ao_out) uniform writeonly image2D ao_out;
#if HAS_MOTION
layout(binding = 5, AG_FMT_motion_img) uniform readonly image2D motion_img;
#endif
#if COMPOSITE
layout(binding = 7, AG_FMT_color_in) uniform readonly image2D color_in;
layout(binding = 8, AG_FMT_color_out) uniform writeonly image2D color_out;
#endif
layout(push_constant) uniform Push {
    vec2 size;            // the frame, pixels
    float depth_tolerance; // relative depth difference of a history tap still on the surface
    float normal_cos;     // least cosine between this normal and a history tap's
    float max_weight;     // the history's weight cap (passes/ssao.cpp)
    int count;            // slices of the full path (auto's first frame, after a cut)
    int temporal_count;   // slices of the temporal path
    int temporal_always;  // 1: `on` (temporal path every frame)
    int scale;            // frame pixels per AO texel
} pc;

// Octahedral unit-vector encoding (Meyer et al. 2010, "On Floating-Point Normal Vectors"):
// the octahedron's faces folded onto the square [0, 1]^2.
vec2 oct_encode(vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    vec2 e = n.xy;
    if (n.z < 0.0) e = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return e * 0.5 + 0.5;
}
vec3 oct_decode(vec2 e) {
    e = e * 2.0 - 1.0;
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    float t = max(-n.z, 0.0);
    n.xy -= t * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return normalize(n);
}
float pack_normal(vec3 n) {
    uvec2 q = uvec2(clamp(oct_encode(n), 0.0, 1.0) * 1023.0 + 0.5);
    return float(q.x * 1024u + q.y);
}
vec3 unpack_normal(float w) {
    uint c = uint(clamp(w, 0.0, 1048575.0));
    return oct_decode(vec2(c >> 10u, c & 1023u) / 1023.0);
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    ivec2 n_ao = imageSize(ao_out);
    if (ag_outside(t, n_ao)) return;
    ivec2 q = min(t * pc.scale, ivec2(pc.size) - 1);
    vec4 g = imageLoad(guide_img, q);
    float d = g.w;
    float ao = 1.0;
    vec4 next = vec4(1.0, 0.0, 0.0, 0.0); // the sky: no history
    if (!ag_is_sky(d)) {
        vec2 raw = imageLoad(ao_in, t).rg;
        float cur = isnan(raw.x) ? 1.0 : clamp(raw.x, 0.0, 1.0);
        bool temporal = pc.temporal_always != 0 || ag_frame.history_valid != 0u;
        int slices = temporal ? pc.temporal_count : pc.count;
        float k = raw.y > 0.0 && raw.y < 1e6 ? raw.y : float(slices); // ssao.comp's guard
        float max_weight = pc.max_weight;
        float hist = 0.0, n = 0.0;
#if HAS_MOTION
        vec2 motion = imageLoad(motion_img, q).xy;
#else
        vec2 motion = vec2(0.0);
#endif
        // NaN and Inf fail the comparison: no history.
        if (ag_frame.history_valid != 0u && all(lessThan(abs(motion), vec2(1e6)))) {
            // Where this texel's frame point was, in the previous frame's AO texels (texel i
            // sits at frame pixel i * scale's centre).
            vec2 f = (vec2(q) + motion) / float(pc.scale);
            ivec2 i0 = ivec2(floor(f));
            vec2 fr = f - vec2(i0);
            float wsum = 0.0, hsum = 0.0, nsum = 0.0;
            for (int k4 = 0; k4 < 4; ++k4) {
                ivec2 o = ivec2(k4 & 1, k4 >> 1);
                ivec2 ti = i0 + o;
                if (any(lessThan(ti, ivec2(0))) || ag_outside(ti, n_ao)) continue;
                vec2 bw = mix(vec2(1.0) - fr, fr, vec2(o));
                float w = bw.x * bw.y;
                if (!(w > 0.0)) continue;
                vec4 h = imageLoad(history_prev, ti);
                if (!(h.y > 0.0) || isnan(h.x)) continue;
                if (!(abs(h.z - d) <= pc.depth_tolerance * d)) continue; // another surface
                if (!(dot(unpack_normal(h.w), g.xyz) >= pc.normal_cos)) continue;
                wsum += w;
                hsum += w * h.x;
                nsum += w * min(h.y, max_weight);
            }
            if (wsum > 0.0) {
                hist = clamp(hsum / wsum, 0.0, 1.0);
                n = nsum; // partly covered: less confidence
            }
        }
        float acc = n > 0.0 ? (hist * n + cur * k) / (n + k) : cur;
        next = vec4(acc, min(n + k, max_weight), d, pack_normal(g.xyz));
        ao = acc;
    }
    imageStore(ao_out, t, vec4(ao, 0.0, 0.0, 0.0));
    imageStore(history_next, t, next);
#if COMPOSITE
    vec4 c = imageLoad(color_in, t);
    imageStore(color_out, t, vec4(c.rgb * ao, c.a));
#endif
}
