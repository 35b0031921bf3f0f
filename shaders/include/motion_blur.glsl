// motion_blur (passes/motion_blur.cpp): the blur vector of a pixel from the scene's motion
// slot, shared by the tile pass and the gather. After McGuire, Hennessy, Bukowski & Osman
// 2012, "A Reconstruction Filter for Plausible Motion Blur" (I3D): V is the half blur, the
// surface's travel over half the shutter, in pixels, capped at the maximum radius.
#ifndef AG_MOTION_BLUR_GLSL
#define AG_MOTION_BLUR_GLSL

// The motion slot holds where the surface was a frame ago (pixel + motion), so it moves by
// -motion a frame; a shutter open for `shutter` frames centred on the frame's time sweeps
// it over pixel +- (shutter / 2) motion. half_shutter = shutter / 2. NaN or Inf motion has
// no direction: no blur. A longer vector keeps its direction and is cut to max_radius;
// scaling by the larger component first keeps length() finite for any finite input.
vec2 ag_mb_velocity(vec4 motion, float half_shutter, float max_radius) {
    vec2 v = -motion.xy * half_shutter;
    if (any(isnan(v)) || any(isinf(v))) return vec2(0.0);
    float big = max(abs(v.x), abs(v.y));
    if (big == 0.0) return v;
    vec2 u = v / big; // |u| in [1, sqrt(2)]; big * |u| may overflow, and is then too long
    return big * length(u) > max_radius ? u * (max_radius / length(u)) : v;
}

#endif
