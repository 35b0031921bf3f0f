#include "engine/scene/animation.h"

#include "engine/base/json_messages.h"
#include "engine/scene/camera_math.h"

#include <algorithm>
#include <cmath>

namespace ag::scene {

namespace {

const char* interpolation_name(Interpolation i) {
    return i == Interpolation::Linear ? "LINEAR"
           : i == Interpolation::Step ? "STEP"
                                      : "CUBICSPLINE";
}

using Quat = std::array<double, 4>; // x, y, z, w

Quat normalized(Quat q) {
    const double l = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(l > 0)) return {0, 0, 0, 1};
    for (double& c : q)
        c /= l;
    return q;
}

// Spherical linear interpolation the shorter way round (Shoemake 1985, "Animating Rotation
// with Quaternion Curves"); nearly parallel keys fall back to a normalised lerp.
Quat slerp(Quat a, const Quat& b, double s) {
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if (d < 0) {
        for (double& c : a)
            c = -c;
        d = -d;
    }
    double wa = 1 - s, wb = s;
    if (d < 0.9995) {
        const double theta = std::acos(std::min(d, 1.0)), sn = std::sin(theta);
        wa = std::sin((1 - s) * theta) / sn;
        wb = std::sin(s * theta) / sn;
    }
    return normalized({wa * a[0] + wb * b[0], wa * a[1] + wb * b[1], wa * a[2] + wb * b[2],
                       wa * a[3] + wb * b[3]});
}

// Mat4 (column-major) from TRS: M = T * R * S, as glTF composes a node's transform.
Mat4 trs_matrix(const std::array<double, 3>& t, const Quat& q0, const std::array<double, 3>& s) {
    const Quat q = normalized(q0);
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                            {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                            {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    Mat4 m = identity();
    for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col)
            element(m, row, col) = float(r[row][col] * s[size_t(col)]);
        element(m, row, 3) = float(t[size_t(row)]);
    }
    return m;
}

} // namespace

std::string channel_problem(const Channel& c) {
    const size_t keys = c.times.size();
    if (keys == 0) return "no keyframes";
    const size_t groups = c.interpolation == Interpolation::CubicSpline ? 3 : 1;
    if (c.values.size() != keys * c.width() * groups)
        return std::to_string(c.values.size() / c.width()) + " output values for " +
               std::to_string(keys) + " keys (" + interpolation_name(c.interpolation) + " needs " +
               std::to_string(keys * groups) + ")";
    for (size_t k = 0; k < keys; ++k) {
        if (!std::isfinite(c.times[k]) || c.times[k] < 0)
            return "times[" + std::to_string(k) + "] (" + config::number_text(c.times[k]) +
                   ") must be a finite time >= 0 s";
        if (k > 0 && !(c.times[k] > c.times[k - 1]))
            return "times[" + std::to_string(k) + "] (" + config::number_text(c.times[k]) +
                   ") is not after times[" + std::to_string(k - 1) + "] (" +
                   config::number_text(c.times[k - 1]) + "): key times must increase";
    }
    for (size_t i = 0; i < c.values.size(); ++i)
        if (!std::isfinite(c.values[i]))
            return "values[" + std::to_string(i / c.width()) + "] is not finite";
    if (c.path == TrsPath::Rotation)
        for (size_t i = 0; i < c.values.size(); i += 4) {
            const bool tangent = groups == 3 && (i / 4) % 3 != 1;
            const double l = std::hypot(c.values[i], c.values[i + 1], c.values[i + 2]) +
                             std::fabs(c.values[i + 3]);
            if (!tangent && !(l > 1e-6))
                return "values[" + std::to_string(i / 4) + "] is a zero quaternion, not a rotation";
        }
    return "";
}

std::array<double, 4> sample(const Channel& c, double t) {
    const size_t w = c.width(), keys = c.times.size();
    const bool cubic = c.interpolation == Interpolation::CubicSpline;
    // Key k's value (cubic keys store in-tangent, value, out-tangent).
    auto value = [&](size_t k, size_t group) {
        std::array<double, 4> v{0, 0, 0, 0};
        const size_t base = (cubic ? (3 * k + group) : k) * w;
        std::copy_n(c.values.begin() + ptrdiff_t(base), w, v.begin());
        return v;
    };
    auto finish = [&](std::array<double, 4> v) {
        return c.path == TrsPath::Rotation ? normalized(v) : v;
    };
    if (t <= c.times.front()) return finish(value(0, 1));
    if (t >= c.times.back()) return finish(value(keys - 1, 1));
    // The interval [times[k], times[k + 1]) holding t.
    const size_t k =
        size_t(std::upper_bound(c.times.begin(), c.times.end(), t) - c.times.begin()) - 1;
    const double td = c.times[k + 1] - c.times[k], s = (t - c.times[k]) / td;
    switch (c.interpolation) {
    case Interpolation::Step:
        return finish(value(k, 1));
    case Interpolation::Linear: {
        const std::array<double, 4> a = value(k, 1), b = value(k + 1, 1);
        if (c.path == TrsPath::Rotation) return slerp(a, b, s);
        std::array<double, 4> r{};
        for (size_t i = 0; i < w; ++i)
            r[i] = a[i] + s * (b[i] - a[i]);
        return r;
    }
    case Interpolation::CubicSpline: {
        // glTF Appendix C: p(s) = h00 v_k + h10 td b_k + h01 v_k+1 + h11 td a_k+1.
        const double s2 = s * s, s3 = s2 * s;
        const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
                     h11 = s3 - s2;
        const std::array<double, 4> v0 = value(k, 1), b0 = value(k, 2), v1 = value(k + 1, 1),
                                    a1 = value(k + 1, 0);
        std::array<double, 4> r{};
        for (size_t i = 0; i < w; ++i)
            r[i] = h00 * v0[i] + h10 * td * b0[i] + h01 * v1[i] + h11 * td * a1[i];
        return finish(r);
    }
    }
    return finish(value(k, 1));
}

double Animation::duration() const {
    double d = 0;
    for (const Channel& c : channels)
        if (!c.times.empty()) d = std::max(d, c.times.back());
    return d;
}

std::vector<Mat4> node_worlds(const Animation& a, double t) {
    std::vector<std::array<double, 3>> tr(a.nodes.size()), sc(a.nodes.size());
    std::vector<Quat> rot(a.nodes.size());
    for (size_t n = 0; n < a.nodes.size(); ++n) {
        tr[n] = a.nodes[n].translation;
        rot[n] = a.nodes[n].rotation;
        sc[n] = a.nodes[n].scale;
    }
    for (const Channel& c : a.channels) {
        const std::array<double, 4> v = sample(c, t);
        const size_t n = size_t(c.node);
        if (c.path == TrsPath::Translation) std::copy_n(v.begin(), 3, tr[n].begin());
        if (c.path == TrsPath::Rotation) rot[n] = v;
        if (c.path == TrsPath::Scale) std::copy_n(v.begin(), 3, sc[n].begin());
    }
    std::vector<Mat4> world(a.nodes.size());
    for (size_t n = 0; n < a.nodes.size(); ++n) {
        const AnimNode& node = a.nodes[n];
        const Mat4 local = node.matrix ? *node.matrix : trs_matrix(tr[n], rot[n], sc[n]);
        world[n] = node.parent >= 0 ? mul(world[size_t(node.parent)], local) : local;
    }
    return world;
}

std::optional<Mat4> camera_pose_from(const Mat4& world) {
    const Vec3 back = normalize(Vec3{world[8], world[9], world[10]});
    const Vec3 up0{world[4], world[5], world[6]};
    const Vec3 right = normalize(cross(up0, back));
    if (!(std::fabs(length(back) - 1) < 1e-3f) || !(std::fabs(length(right) - 1) < 1e-3f))
        return std::nullopt;
    const Vec3 up = cross(back, right);
    return Mat4{right[0], right[1], right[2], 0, up[0],     up[1],     up[2],     0,
                back[0],  back[1],  back[2],  0, world[12], world[13], world[14], 1};
}

FramePose pose_at(const Animation& a, double t) {
    const std::vector<Mat4> world = node_worlds(a, t);
    FramePose p;
    if (a.camera_node >= 0) p.camera = camera_pose_from(world[size_t(a.camera_node)]);
    for (const AnimObject& o : a.objects) {
        if (p.object_poses.size() <= size_t(o.index))
            p.object_poses.resize(size_t(o.index) + 1, identity());
        p.object_poses[size_t(o.index)] = mul(world[size_t(o.node)], o.rest_inverse);
    }
    return p;
}

} // namespace ag::scene
