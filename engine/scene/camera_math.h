#pragma once
// The camera conventions every consumer of a Scene shares: the raster G-buffer, the CPU
// ray tracer and the tests all build their matrices and rays here, so they cannot drift.
//
//   World and camera space: glTF's. Right-handed, +Y up, metres; in its own frame the
//   camera sits at the origin looking down -Z with +X to the right.
//   Clip space: Vulkan's, standard (not reversed) depth.
//     x_ndc: -1 at the left image edge, +1 at the right;
//     y_ndc: -1 at the TOP edge, +1 at the bottom (the projection flips Y, so a plain
//            positive-height viewport shows the image upright with row 0 at the top);
//     z_ndc: 0 at znear, 1 at zfar, or 1 at infinity when zfar is absent. Clear the depth
//            buffer to 1 and test with VK_COMPARE_OP_LESS.
//   Faces: a triangle that the camera sees counter-clockwise (glTF's front face) stays
//   counter-clockwise on screen, i.e. VK_FRONT_FACE_COUNTER_CLOCKWISE.
//   Pixels: (0, 0) is the top-left corner of the top-left pixel; pixel centres sit at +0.5.
//   Depth: "view depth" is planar, -z in camera space (metres), not the distance along the
//   ray (which is view depth / cos of the angle to the optical axis).
//
// Matrices are column-major (element [c * 4 + r] is row r of column c), as glTF stores
// them, which is also GLSL's layout: upload a Mat4 as a mat4 unchanged.
#include "engine/scene/scene.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

namespace ag::scene {

inline float& element(Mat4& m, int row, int col) {
    return m[size_t(col) * 4 + size_t(row)];
}
inline float element(const Mat4& m, int row, int col) {
    return m[size_t(col) * 4 + size_t(row)];
}

inline Mat4 identity() {
    return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
}

inline Mat4 mul(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr) {
            double s = 0;
            for (int k = 0; k < 4; ++k)
                s += double(element(a, rr, k)) * element(b, k, c);
            element(r, rr, c) = float(s);
        }
    return r;
}

inline Vec4 mul(const Mat4& m, const Vec4& v) {
    Vec4 r{};
    for (int rr = 0; rr < 4; ++rr) {
        double s = 0;
        for (int k = 0; k < 4; ++k)
            s += double(element(m, rr, k)) * v[size_t(k)];
        r[size_t(rr)] = float(s);
    }
    return r;
}

// Affine transforms (glTF node and camera matrices have a last row of 0 0 0 1).
inline Vec3 transform_point(const Mat4& m, const Vec3& p) {
    const Vec4 r = mul(m, Vec4{p[0], p[1], p[2], 1.0f});
    return {r[0], r[1], r[2]};
}
inline Vec3 transform_direction(const Mat4& m, const Vec3& d) {
    const Vec4 r = mul(m, Vec4{d[0], d[1], d[2], 0.0f});
    return {r[0], r[1], r[2]};
}

inline float dot(const Vec3& a, const Vec3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline float length(const Vec3& a) {
    return std::sqrt(dot(a, a));
}
// Zero (or non-finite) vectors stay as they are: callers that need a unit result check.
inline Vec3 normalize(const Vec3& a) {
    const float l = length(a);
    return l > 0 && std::isfinite(l) ? Vec3{a[0] / l, a[1] / l, a[2] / l} : a;
}

// The general inverse (cofactors in fp64); nullopt when singular or not finite.
// world_from_camera for a camera at `eye` looking at `target`, +Y up (the demo scene's and
// the tests' cameras).
inline Mat4 look_at(const Vec3& eye, const Vec3& target) {
    const Vec3 back = normalize(Vec3{eye[0] - target[0], eye[1] - target[1], eye[2] - target[2]});
    const Vec3 right = normalize(cross(Vec3{0, 1, 0}, back));
    const Vec3 up = cross(back, right);
    return {right[0], right[1], right[2], 0, up[0],  up[1],  up[2],  0,
            back[0],  back[1],  back[2],  0, eye[0], eye[1], eye[2], 1};
}

inline std::optional<Mat4> invert(const Mat4& m) {
    double a[16], inv[16];
    for (int i = 0; i < 16; ++i)
        a[i] = m[size_t(i)];
    // Laplace expansion by 2x2 minors; the index pattern is the textbook one and works for
    // either storage order, since inverse(transpose(M)) = transpose(inverse(M)).
    inv[0] = a[5] * a[10] * a[15] - a[5] * a[11] * a[14] - a[9] * a[6] * a[15] +
             a[9] * a[7] * a[14] + a[13] * a[6] * a[11] - a[13] * a[7] * a[10];
    inv[4] = -a[4] * a[10] * a[15] + a[4] * a[11] * a[14] + a[8] * a[6] * a[15] -
             a[8] * a[7] * a[14] - a[12] * a[6] * a[11] + a[12] * a[7] * a[10];
    inv[8] = a[4] * a[9] * a[15] - a[4] * a[11] * a[13] - a[8] * a[5] * a[15] +
             a[8] * a[7] * a[13] + a[12] * a[5] * a[11] - a[12] * a[7] * a[9];
    inv[12] = -a[4] * a[9] * a[14] + a[4] * a[10] * a[13] + a[8] * a[5] * a[14] -
              a[8] * a[6] * a[13] - a[12] * a[5] * a[10] + a[12] * a[6] * a[9];
    inv[1] = -a[1] * a[10] * a[15] + a[1] * a[11] * a[14] + a[9] * a[2] * a[15] -
             a[9] * a[3] * a[14] - a[13] * a[2] * a[11] + a[13] * a[3] * a[10];
    inv[5] = a[0] * a[10] * a[15] - a[0] * a[11] * a[14] - a[8] * a[2] * a[15] +
             a[8] * a[3] * a[14] + a[12] * a[2] * a[11] - a[12] * a[3] * a[10];
    inv[9] = -a[0] * a[9] * a[15] + a[0] * a[11] * a[13] + a[8] * a[1] * a[15] -
             a[8] * a[3] * a[13] - a[12] * a[1] * a[11] + a[12] * a[3] * a[9];
    inv[13] = a[0] * a[9] * a[14] - a[0] * a[10] * a[13] - a[8] * a[1] * a[14] +
              a[8] * a[2] * a[13] + a[12] * a[1] * a[10] - a[12] * a[2] * a[9];
    inv[2] = a[1] * a[6] * a[15] - a[1] * a[7] * a[14] - a[5] * a[2] * a[15] + a[5] * a[3] * a[14] +
             a[13] * a[2] * a[7] - a[13] * a[3] * a[6];
    inv[6] = -a[0] * a[6] * a[15] + a[0] * a[7] * a[14] + a[4] * a[2] * a[15] -
             a[4] * a[3] * a[14] - a[12] * a[2] * a[7] + a[12] * a[3] * a[6];
    inv[10] = a[0] * a[5] * a[15] - a[0] * a[7] * a[13] - a[4] * a[1] * a[15] +
              a[4] * a[3] * a[13] + a[12] * a[1] * a[7] - a[12] * a[3] * a[5];
    inv[14] = -a[0] * a[5] * a[14] + a[0] * a[6] * a[13] + a[4] * a[1] * a[14] -
              a[4] * a[2] * a[13] - a[12] * a[1] * a[6] + a[12] * a[2] * a[5];
    inv[3] = -a[1] * a[6] * a[11] + a[1] * a[7] * a[10] + a[5] * a[2] * a[11] -
             a[5] * a[3] * a[10] - a[9] * a[2] * a[7] + a[9] * a[3] * a[6];
    inv[7] = a[0] * a[6] * a[11] - a[0] * a[7] * a[10] - a[4] * a[2] * a[11] + a[4] * a[3] * a[10] +
             a[8] * a[2] * a[7] - a[8] * a[3] * a[6];
    inv[11] = -a[0] * a[5] * a[11] + a[0] * a[7] * a[9] + a[4] * a[1] * a[11] - a[4] * a[3] * a[9] -
              a[8] * a[1] * a[7] + a[8] * a[3] * a[5];
    inv[15] = a[0] * a[5] * a[10] - a[0] * a[6] * a[9] - a[4] * a[1] * a[10] + a[4] * a[2] * a[9] +
              a[8] * a[1] * a[6] - a[8] * a[2] * a[5];
    const double det = a[0] * inv[0] + a[1] * inv[4] + a[2] * inv[8] + a[3] * inv[12];
    if (det == 0 || !std::isfinite(det)) return std::nullopt;
    Mat4 r{};
    for (int i = 0; i < 16; ++i) {
        r[size_t(i)] = float(inv[i] / det);
        if (!std::isfinite(r[size_t(i)])) return std::nullopt;
    }
    return r;
}

// The aspect ratio (width / height) a camera renders an image of w x h pixels with: its
// own when set (glTF aspectRatio), else the image's.
inline float aspect_for(const Camera& cam, uint32_t width_px, uint32_t height_px) {
    if (cam.aspect > 0) return cam.aspect;
    return height_px > 0 ? float(width_px) / float(height_px) : 1.0f;
}

// Camera space from world space: the inverse of the camera's pose (identity when the pose
// is singular, which the loaders never produce).
inline Mat4 view_from_world(const Camera& cam) {
    return invert(cam.world_from_camera).value_or(identity());
}

// Vulkan clip space from camera space (conventions at the top of this file): glTF's
// perspective projection with its Y row negated and depth mapped to [0, 1]. zfar absent
// (or not beyond znear) gives the infinite-far limit, z_ndc = 1 - znear / depth.
inline Mat4 clip_from_view(const Camera& cam, float aspect) {
    const float t = std::tan(0.5f * cam.yfov);
    const float n = cam.znear;
    Mat4 p{};
    element(p, 0, 0) = 1.0f / (aspect * t);
    element(p, 1, 1) = -1.0f / t;
    element(p, 3, 2) = -1.0f; // w_clip = -z_view = view depth
    if (cam.zfar && *cam.zfar > n) {
        const float f = *cam.zfar;
        element(p, 2, 2) = -f / (f - n); // z_ndc = f / (f - n) * (1 - n / depth)
        element(p, 2, 3) = -f * n / (f - n);
    } else {
        element(p, 2, 2) = -1.0f;
        element(p, 2, 3) = -n;
    }
    return p;
}

inline Mat4 clip_from_world(const Camera& cam, float aspect) {
    return mul(clip_from_view(cam, aspect), view_from_world(cam));
}

// The planar view depth (metres) a depth-buffer value z_ndc in [0, 1) stands for; infinity
// at z_ndc = 1 (the far plane of an infinite projection, or a cleared depth buffer).
inline float view_depth_from_ndc(const Camera& cam, float z_ndc) {
    const double n = cam.znear;
    if (cam.zfar && *cam.zfar > cam.znear) {
        const double f = *cam.zfar;
        return float(n * f / (f - double(z_ndc) * (f - n)));
    }
    return z_ndc >= 1.0f ? std::numeric_limits<float>::infinity()
                         : float(n / (1.0 - double(z_ndc)));
}

// NDC of a point in an image of w x h pixels (pixel centres at +0.5; y_ndc -1 at the top).
inline std::array<float, 2> ndc_from_pixel(float x_px, float y_px, uint32_t width_px,
                                           uint32_t height_px) {
    return {2.0f * x_px / float(width_px) - 1.0f, 2.0f * y_px / float(height_px) - 1.0f};
}

struct Ray {
    Vec3 origin;
    Vec3 direction; // unit length, world space
};

// The pinhole ray through the NDC point (x_ndc, y_ndc): from the camera's centre through
// the point the projection above maps there.
inline Ray camera_ray(const Camera& cam, float aspect, float x_ndc, float y_ndc) {
    const float t = std::tan(0.5f * cam.yfov);
    const Vec3 d_cam = normalize(Vec3{x_ndc * aspect * t, -y_ndc * t, -1.0f});
    const Mat4& m = cam.world_from_camera;
    return {Vec3{element(m, 0, 3), element(m, 1, 3), element(m, 2, 3)},
            normalize(transform_direction(m, d_cam))};
}

struct Projected {
    float x_px = 0, y_px = 0; // image position (pixel centres at +0.5)
    float z_ndc = 0;          // depth-buffer value
    float depth_m = 0;        // planar view depth; <= 0 behind the camera
    bool in_front() const { return depth_m > 0; }
    bool inside(uint32_t width_px, uint32_t height_px) const {
        return in_front() && x_px >= 0 && y_px >= 0 && x_px <= float(width_px) &&
               y_px <= float(height_px);
    }
};

// Where a world point lands in a w x h image (meaningful only when in_front()).
inline Projected project(const Camera& cam, uint32_t width_px, uint32_t height_px,
                         const Vec3& world) {
    const Vec3 v = transform_point(view_from_world(cam), world);
    const Vec4 c = mul(clip_from_view(cam, aspect_for(cam, width_px, height_px)),
                       Vec4{v[0], v[1], v[2], 1.0f});
    Projected p;
    p.depth_m = -v[2];
    if (c[3] != 0) {
        p.x_px = (c[0] / c[3] * 0.5f + 0.5f) * float(width_px);
        p.y_px = (c[1] / c[3] * 0.5f + 0.5f) * float(height_px);
        p.z_ndc = c[2] / c[3];
    }
    return p;
}

// Thin-lens bookkeeping: the vertical field of view of a lens of focal length f on a
// sensor of the given height (both mm), and back.
inline float yfov_from_focal_length(float focal_length_mm, float sensor_height_mm) {
    return 2.0f * std::atan(0.5f * sensor_height_mm / focal_length_mm);
}
inline float focal_length_from_yfov(float yfov, float sensor_height_mm) {
    return 0.5f * sensor_height_mm / std::tan(0.5f * yfov);
}

} // namespace ag::scene
