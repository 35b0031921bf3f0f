#pragma once
// A camera moving through a ray-traced scene, frame by frame, for the temporal nodes' tests:
// each frame's exact primary images, its screen-space motion (this pixel + motion = where
// its surface point was in the previous frame, computed in fp64 from the view-space
// position and the two cameras) and which pixels were disoccluded (not visible in the
// previous frame: off its image, or hidden there behind a nearer surface).
#include "engine/io/image.h"
#include "support/raytracer.h"

#include <cmath>

namespace ag::test {

struct PathFrame {
    rt::PrimaryImages primary;
    scene::Camera camera;
    Image motion;      // 4 channels, xy the motion in pixels (0 on the first frame and the sky)
    Image disoccluded; // 1 channel: 1 where the surface was not visible in the previous frame
};

// The frame seen by `camera`, with motion and disocclusion against `prev` (null: the first).
inline PathFrame path_frame(const rt::Tracer& tracer, const scene::Camera& camera,
                            const PathFrame* prev, uint32_t w, uint32_t h) {
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    PathFrame f{rt::render_primary(tracer, camera, o), camera, Image(w, h, 4, 0.0f),
                Image(w, h, 1, 0.0f)};
    if (!prev) return f;
    const rt::CameraModel now(camera, w, h), before(prev->camera, w, h);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const float* p = f.primary.position.at(x, y);
            if (p[3] == 0.0f) continue; // the sky
            const rt::Vec3d d = now.to_world_direction({double(p[0]), double(p[1]), double(p[2])});
            const rt::Vec3d world = {now.eye.x + d.x, now.eye.y + d.y, now.eye.z + d.z};
            const rt::Vec3d v = before.to_view_point(world);
            // camera_direction inverted: image point from the tangents at planar depth -v.z.
            const double px = (v.x / -v.z / before.tan_half_x + 1.0) * 0.5 * w;
            const double py = (1.0 - v.y / -v.z / before.tan_half_y) * 0.5 * h;
            f.motion.at(x, y)[0] = float(px - (x + 0.5));
            f.motion.at(x, y)[1] = float(py - (y + 0.5));
            // Visible before: on the image, and the previous depth there is this point's
            // (within 2 %, a pixel's depth slope on the scenes' slanted floors).
            bool visible = v.z < 0.0 && px >= 0.0 && py >= 0.0 && px < w && py < h;
            if (visible) {
                const float dp = prev->primary.depth.at(uint32_t(px), uint32_t(py))[0];
                visible = std::abs(double(dp) + v.z) <= 0.02 * -v.z;
            }
            f.disoccluded.at(x, y)[0] = visible ? 0.0f : 1.0f;
        }
    return f;
}

} // namespace ag::test
