#version 460
// View-space normals reconstructed from planar depth alone, for inputs without a normal
// pass. For each axis the neighbour on the side whose depth continues the centre best is
// used (the one whose depth the next pixel out continues with the smaller second
// difference), so a pixel on a silhouette takes its normal from its own surface, not from
// the one behind the edge.
// Sky pixels get (0, 0, 0).
// GUIDE (ssao's guide, passes/ssao.h): writes (camera-facing unit normal, depth) instead.
#extension GL_GOOGLE_include_directive : require
#include "view.glsl"
#ifndef GUIDE
#define GUIDE 0
#endif
#if GUIDE
#include "ssao.glsl"
#endif
// UNJITTER (engine/nodes/view.cpp): positions from the unjittered image point each pixel's
// sample shows, p + 0.5 - jitter_px (engine/nodes/jitter.h), read from the frame constants.
#ifndef UNJITTER
#define UNJITTER 0
#endif
#if UNJITTER
#define AG_FRAME_BINDING 2
#include "frame.glsl"
vec2 ag_jitter() { return ag_frame.jitter_px; }
#else
vec2 ag_jitter() { return vec2(0.0); }
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 1, AG_FMT_normal_img) uniform writeonly image2D normal_img;
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size;
} pc;

float depth_at(ivec2 p) {
    ivec2 s = imageSize(depth_img);
    if (any(lessThan(p, ivec2(0))) || any(greaterThanEqual(p, s))) return 0.0;
    return imageLoad(depth_img, p).r;
}

vec3 position_at(ivec2 p, float d) {
    return ag_view_position(vec2(p) + 0.5 - ag_jitter(), d, pc.tan_half, pc.size);
}

// The tangent along one axis: from the centre to the neighbour that fits better. A missing
// neighbour (sky, outside) loses; with both missing the axis has no tangent.
bool tangent(ivec2 p, float d, ivec2 step_dir, out vec3 t) {
    float dm = depth_at(p - step_dir), dp = depth_at(p + step_dir);
    bool has_m = !ag_is_sky(dm), has_p = !ag_is_sky(dp);
    if (!has_m && !has_p) return false;
    bool use_p = has_p;
    if (has_m && has_p) {
        // Extrapolate one more step each way: the side whose second difference is smaller
        // lies on the same surface as the centre.
        float dmm = depth_at(p - 2 * step_dir), dpp = depth_at(p + 2 * step_dir);
        float em = ag_is_sky(dmm) ? abs(dm - d) : abs(2.0 * dm - dmm - d);
        float ep = ag_is_sky(dpp) ? abs(dp - d) : abs(2.0 * dp - dpp - d);
        use_p = ep <= em;
    }
    vec3 c = position_at(p, d);
    t = use_p ? position_at(p + step_dir, dp) - c : c - position_at(p - step_dir, dm);
    return true;
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(normal_img)))) return;
    float d = depth_at(p);
    vec3 n = vec3(0.0);
    vec3 tx, ty;
    if (!ag_is_sky(d) && tangent(p, d, ivec2(1, 0), tx) && tangent(p, d, ivec2(0, 1), ty)) {
        // Image y grows downward: x right, y down gives a normal facing the camera after the
        // orientation test below.
        vec3 c = cross(tx, ty);
        float len = length(c);
        if (len > 0.0) {
            n = c / len;
            if (dot(n, -position_at(p, d)) < 0.0) n = -n;
        }
    }
#if GUIDE
    // The same normal ssao made of the stored one (a zero one faces the camera).
    if (!ag_is_sky(d)) n = ag_ssao_normal(n, position_at(p, d));
    imageStore(normal_img, p, vec4(n, ag_ssao_guide_depth(d)));
#else
    imageStore(normal_img, p, vec4(n, 0.0));
#endif
}
