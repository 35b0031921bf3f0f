// Positions from planar view depth and back, for the screen-space passes. The camera looks
// down -Z with +Y up; pixel (x, y) has its centre at (x + 0.5, y + 0.5), row 0 at the top;
// tan_half is tan(half the field of view) in x and y (passes/view.h fills it).
#ifndef AG_VIEW_GLSL
#define AG_VIEW_GLSL

// Depths at or beyond this are the sky: Blender writes 1e10 where nothing was hit, and the
// G-buffer clears to 1e10. NaN, zero, negative and Inf depths are the sky too.
const float AG_SKY_DEPTH = 1e9;
bool ag_is_sky(float depth) { return !(depth > 0.0) || depth >= AG_SKY_DEPTH; }

// View-space position of the point at planar depth `depth` seen through image point `pixel`
// (pixel units).
vec3 ag_view_position(vec2 pixel, float depth, vec2 tan_half, vec2 size) {
    vec2 ndc = pixel / size * 2.0 - 1.0;
    return vec3(ndc.x * tan_half.x * depth, -ndc.y * tan_half.y * depth, -depth);
}

// The image point (pixel units) a view-space point projects to; p.z must be < 0.
vec2 ag_project(vec3 p, vec2 tan_half, vec2 size) {
    vec2 t = p.xy / -p.z;
    return vec2(t.x / tan_half.x * 0.5 + 0.5, -t.y / tan_half.y * 0.5 + 0.5) * size;
}

#endif
