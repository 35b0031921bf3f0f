#pragma once
// Small scenes built in code for the tests and the benchmark: quads, boxes, UV spheres and
// a look-at camera, in the scene conventions (right-handed, +Y up, metres, camera looking
// down -Z).
#include "engine/scene/camera_math.h"
#include "engine/scene/scene.h"
#include "support/raytracer.h"

#include <cmath>
#include <numbers>
#include <string>

namespace ag::test {

struct Builder {
    scene::Scene s;
    Builder() {
        s.ambient = {0, 0, 0};
        s.name = "test";
    }
    int material(scene::Vec3 albedo, scene::Vec3 emissive = {0, 0, 0}, float roughness = 0.5f) {
        scene::Material m;
        m.name = "m" + std::to_string(s.materials.size());
        m.base_color = {albedo[0], albedo[1], albedo[2], 1};
        m.emissive = emissive;
        m.roughness = roughness;
        s.materials.push_back(m);
        return int(s.materials.size()) - 1;
    }
    // A quad p0 p1 p2 p3, counter-clockwise seen from its front.
    void quad(scene::Vec3 p0, scene::Vec3 p1, scene::Vec3 p2, scene::Vec3 p3, int mat) {
        scene::Mesh m;
        m.name = "quad";
        m.positions = {p0, p1, p2, p3};
        m.indices = {0, 1, 2, 0, 2, 3};
        m.material = mat;
        s.meshes.push_back(m);
    }
    // An axis-aligned box, faces outward.
    void box(scene::Vec3 lo, scene::Vec3 hi, int mat) {
        const float x0 = lo[0], y0 = lo[1], z0 = lo[2], x1 = hi[0], y1 = hi[1], z1 = hi[2];
        quad({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, mat); // +z
        quad({x1, y0, z0}, {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, mat); // -z
        quad({x1, y0, z1}, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, mat); // +x
        quad({x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}, mat); // -x
        quad({x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}, {x0, y1, z0}, mat); // +y
        quad({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, mat); // -y
    }
    // A UV sphere with analytic vertex normals.
    void sphere(scene::Vec3 c, float r, int segments, int rings, int mat) {
        scene::Mesh m;
        m.name = "sphere";
        m.material = mat;
        for (int i = 0; i <= rings; ++i) {
            const double theta = std::numbers::pi * i / rings;
            for (int j = 0; j <= segments; ++j) {
                const double phi = 2 * std::numbers::pi * j / segments;
                const scene::Vec3 n = {float(std::sin(theta) * std::cos(phi)),
                                       float(std::cos(theta)),
                                       float(std::sin(theta) * std::sin(phi))};
                m.normals.push_back(n);
                m.positions.push_back({c[0] + r * n[0], c[1] + r * n[1], c[2] + r * n[2]});
            }
        }
        for (int i = 0; i < rings; ++i)
            for (int j = 0; j < segments; ++j) {
                const uint32_t a = i * (segments + 1) + j, b = a + segments + 1;
                m.indices.insert(m.indices.end(), {a, a + 1, b, a + 1, b + 1, b});
            }
        s.meshes.push_back(m);
    }
};

// A camera at `eye` looking at `target` (scene::look_at, the demo scene's rule).
inline scene::Camera look_at(rt::Vec3d eye, rt::Vec3d target, double yfov = 0.8) {
    scene::Camera c;
    c.yfov = float(yfov);
    c.world_from_camera = scene::look_at({float(eye.x), float(eye.y), float(eye.z)},
                                         {float(target.x), float(target.y), float(target.z)});
    return c;
}

// Planes, a sphere and a box without vertex normals, so the ray tracer's normals are the
// facets' own: what normals reconstructed from depth can at best give. Seen by
// facet_scene_camera().
inline Builder facet_scene() {
    Builder b;
    const int grey = b.material({0.5f, 0.5f, 0.5f});
    b.quad({-6, 0, 2}, {6, 0, 2}, {6, 0, -12}, {-6, 0, -12}, grey); // floor
    b.quad({-6, 0, -8}, {6, 0, -8}, {6, 5, -6}, {-6, 5, -6}, grey); // a wall leaning back
    b.sphere({-1.0f, 1.0f, -4.0f}, 1.0f, 96, 48, grey);
    b.box({1.0f, 0.0f, -4.5f}, {2.0f, 1.2f, -3.5f}, grey);
    for (scene::Mesh& m : b.s.meshes)
        m.normals.clear();
    return b;
}
inline scene::Camera facet_scene_camera() {
    return look_at({0.3, 1.6, 3.0}, {0.0, 0.8, -4.0});
}

} // namespace ag::test
