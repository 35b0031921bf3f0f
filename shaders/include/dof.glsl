// Depth of field: the thin-lens circle of confusion and the sample pattern the gather uses.
#ifndef AG_DOF_GLSL
#define AG_DOF_GLSL
#include "common.glsl"
#include "view.glsl"

// Signed CoC diameter in full-resolution pixels of a point at planar depth `depth`:
//     aperture_m * (1/focus_m - 1/depth) * pixels_per_tangent
// (tests/support/raytracer.h coc_diameter_px; the field of view stays yfov), negative in
// front of the focus plane, positive behind it; the sky is at infinite depth, so it gets
// the limit aperture * pixels_per_tangent / focus. Capped at +-max_coc.
// `scale` = aperture_m * pixels_per_tangent, `inv_focus` = 1 / focus_m.
float ag_dof_coc(float depth, float scale, float inv_focus, float max_coc) {
    float inv_depth = ag_is_sky(depth) ? 0.0 : 1.0 / depth;
    float c = scale * (inv_focus - inv_depth);
    return min(max(c, -max_coc), max_coc);
}

// Share of a disc of radius r (pixels) that covers a point at distance d: a one-pixel
// ramp at its rim, so coverage is continuous in r and d.
float ag_dof_cover(float r, float d) { return clamp(r - d + 0.5, 0.0, 1.0); }

// The far field's alpha where it was not computed (dof_gather.comp); CoCs are capped at
// +-256 px, so no CoC is this low.
const float AG_DOF_NO_FIELD = -1024.0;

#endif
