#include "engine/scene/demo_scene.h"

#include "engine/scene/camera_math.h"

#include <cmath>
#include <numbers>

namespace ag::scene {

namespace {

Vec3 add(const Vec3& a, const Vec3& b) {
    return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Vec3 scale(const Vec3& a, float s) {
    return {a[0] * s, a[1] * s, a[2] * s};
}

// A rotation about +Y by yaw_deg (counter-clockwise seen from above).
Vec3 yaw(const Vec3& v, float yaw_deg) {
    const float a = yaw_deg * std::numbers::pi_v<float> / 180.0f;
    const float c = std::cos(a), s = std::sin(a);
    return {c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]};
}

// One quad (two triangles) with a flat normal n; corners counter-clockwise seen from the
// side n points to (glTF's front face).
void quad(Mesh& m, const Vec3& centre, const Vec3& u, const Vec3& v, const Vec3& n) {
    const uint32_t base = uint32_t(m.positions.size());
    const float su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; ++k) {
        m.positions.push_back(add(centre, add(scale(u, su[k]), scale(v, sv[k]))));
        m.normals.push_back(n);
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

// A box of half-extents h, rotated about +Y, its bottom face at `centre` - h.y.
Mesh box(const char* name, int material, const Vec3& centre, const Vec3& h, float yaw_deg) {
    Mesh m;
    m.name = name;
    m.material = material;
    // For each face: outward normal n and "up" axis v in the face; u = v x n gives the
    // counter-clockwise corner order (u x v = n). Half-extents along n, u, v follow.
    struct Face {
        Vec3 n, v;
    };
    const Face faces[6] = {{{1, 0, 0}, {0, 1, 0}},  {{-1, 0, 0}, {0, 1, 0}},
                           {{0, 0, 1}, {0, 1, 0}},  {{0, 0, -1}, {0, 1, 0}},
                           {{0, 1, 0}, {0, 0, -1}}, {{0, -1, 0}, {0, 0, 1}}};
    auto extent = [&](const Vec3& axis) {
        return std::fabs(axis[0]) * h[0] + std::fabs(axis[1]) * h[1] + std::fabs(axis[2]) * h[2];
    };
    for (const Face& f : faces) {
        const Vec3 u = cross(f.v, f.n);
        const Vec3 c = add(centre, yaw(scale(f.n, extent(f.n)), yaw_deg));
        quad(m, c, yaw(scale(u, extent(u)), yaw_deg), yaw(scale(f.v, extent(f.v)), yaw_deg),
             yaw(f.n, yaw_deg));
    }
    return m;
}

// A UV sphere: `rings` latitude bands, `segments` longitude ones, analytic unit normals.
Mesh sphere(const char* name, int material, const Vec3& centre, float radius, uint32_t segments,
            uint32_t rings) {
    Mesh m;
    m.name = name;
    m.material = material;
    const float pi = std::numbers::pi_v<float>;
    for (uint32_t r = 0; r <= rings; ++r) {
        const float theta = pi * float(r) / float(rings); // from +Y down
        for (uint32_t s = 0; s <= segments; ++s) {
            const float phi = 2.0f * pi * float(s) / float(segments);
            // The poles' rows are exactly on the axis, so their normals are exactly unit.
            const Vec3 n = r == 0 ? Vec3{0, 1, 0}
                           : r == rings
                               ? Vec3{0, -1, 0}
                               : normalize(Vec3{std::sin(theta) * std::cos(phi), std::cos(theta),
                                                -std::sin(theta) * std::sin(phi)});
            m.positions.push_back(add(centre, scale(n, radius)));
            m.normals.push_back(n);
        }
    }
    const uint32_t row = segments + 1;
    for (uint32_t r = 0; r < rings; ++r)
        for (uint32_t s = 0; s < segments; ++s) {
            const uint32_t a = r * row + s, b = a + row, c = b + 1, d = a + 1;
            // Counter-clockwise seen from outside (phi grows towards -Z from +X, i.e.
            // counter-clockwise seen from above); the pole rows' degenerate halves are left out.
            if (r != 0) m.indices.insert(m.indices.end(), {a, b, d});
            if (r != rings - 1) m.indices.insert(m.indices.end(), {d, b, c});
        }
    return m;
}

Material material(const char* name, Vec3 color, float metallic, float roughness,
                  Vec3 emissive = {0, 0, 0}) {
    Material m;
    m.name = name;
    m.base_color = {color[0], color[1], color[2], 1.0f};
    m.metallic = metallic;
    m.roughness = roughness;
    m.emissive = emissive;
    return m;
}

enum : int { FloorLight, FloorDark, Mirror, Red, White, Gold, Blue, Lamp, Green, Stone };

} // namespace

Scene demo_scene() {
    Scene s;
    s.name = "demo";
    s.materials = {
        material("floor_light", {0.60f, 0.58f, 0.55f}, 0.0f, 0.75f),
        material("floor_dark", {0.16f, 0.16f, 0.17f}, 0.0f, 0.6f),
        material("polished_metal", {0.95f, 0.95f, 0.95f}, 1.0f, 0.05f),
        material("red_paint", {0.70f, 0.10f, 0.08f}, 0.0f, 0.5f),
        material("white_plastic", {0.85f, 0.85f, 0.85f}, 0.0f, 0.35f),
        material("gold", {1.0f, 0.77f, 0.34f}, 1.0f, 0.2f),
        material("blue_paint", {0.10f, 0.25f, 0.65f}, 0.0f, 0.45f),
        // A lamp: emissive far above 1 so bloom and glare have something to find.
        material("lamp", {1.0f, 0.9f, 0.8f}, 0.0f, 0.5f, {12.0f, 8.4f, 4.2f}),
        material("green_paint", {0.15f, 0.55f, 0.20f}, 0.0f, 0.4f),
        material("stone", {0.45f, 0.42f, 0.38f}, 0.0f, 0.9f),
    };

    // Floor: 1 m tiles over x in [-16, 16], z in [-26, 5], alternating two materials (a
    // checker in geometry, so raster and ray tracer agree on it exactly).
    Mesh light_tiles, dark_tiles;
    light_tiles.name = "floor_light_tiles";
    light_tiles.material = FloorLight;
    dark_tiles.name = "floor_dark_tiles";
    dark_tiles.material = FloorDark;
    for (int ix = -16; ix < 16; ++ix)
        for (int iz = -26; iz < 5; ++iz) {
            Mesh& m = ((ix + iz) & 1) ? dark_tiles : light_tiles;
            // u = +X, v = -Z: u x v = +Y, the tile faces up.
            quad(m, {float(ix) + 0.5f, 0.0f, float(iz) + 0.5f}, {0.5f, 0, 0}, {0, 0, -0.5f},
                 {0, 1, 0});
        }
    s.meshes.push_back(std::move(light_tiles));
    s.meshes.push_back(std::move(dark_tiles));

    // The hero group around the focus distance (~5 m), close together for contact AO.
    s.meshes.push_back(box("mirror_plate", Mirror, {0.0f, 0.01f, -1.0f}, {1.5f, 0.01f, 1.1f}, 0));
    s.meshes.push_back(box("red_cube", Red, {-1.1f, 0.5f, -1.3f}, {0.5f, 0.5f, 0.5f}, 25.0f));
    s.meshes.push_back(sphere("lamp", Lamp, {-1.1f, 1.12f, -1.3f}, 0.12f, 24, 12));
    s.meshes.push_back(sphere("white_sphere", White, {0.26f, 0.52f, -1.2f}, 0.5f, 48, 24));
    s.meshes.push_back(sphere("gold_sphere", Gold, {1.05f, 0.37f, -0.5f}, 0.35f, 40, 20));
    s.meshes.push_back(box("blue_pillar", Blue, {1.7f, 0.8f, -2.2f}, {0.25f, 0.8f, 0.25f}, 10.0f));

    // Near (~1.4 m): a pedestal and a ball at the left edge, out of focus.
    s.meshes.push_back(box("pedestal", Stone, {-0.75f, 0.35f, 2.6f}, {0.17f, 0.35f, 0.17f}, 0));
    s.meshes.push_back(sphere("near_ball", Green, {-0.75f, 0.85f, 2.6f}, 0.15f, 32, 16));

    // Middle and far distance (~10-30 m).
    s.meshes.push_back(sphere("mid_sphere", White, {-3.0f, 0.8f, -7.0f}, 0.8f, 48, 24));
    s.meshes.push_back(box("mid_box", Red, {-5.5f, 0.75f, -11.0f}, {0.75f, 0.75f, 0.75f}, 40.0f));
    s.meshes.push_back(box("far_block", Stone, {7.0f, 1.5f, -17.0f}, {1.0f, 1.5f, 1.0f}, 15.0f));
    s.meshes.push_back(sphere("far_sphere", Gold, {3.8f, 1.5f, -21.0f}, 1.5f, 48, 24));
    s.meshes.push_back(box("far_wall", Blue, {1.0f, 3.0f, -25.0f}, {2.0f, 3.0f, 0.5f}, 0));

    // Camera 1.2 m up, 5 degrees down, f/2.8 focused on the white sphere.
    const Vec3 eye{0.0f, 1.2f, 4.0f};
    s.camera.yfov = 0.8f;
    s.camera.aspect = 0.0f;
    s.camera.znear = 0.1f;
    s.camera.zfar.reset();
    s.camera.world_from_camera = look_at(eye, {0.0f, 0.5f, -4.0f});
    s.camera.f_stop = 2.8f;
    const Vec3 target{0.26f, 0.52f, -1.2f};
    const Mat4 v = view_from_world(s.camera);
    s.camera.focus_distance_m = -transform_point(v, target)[2];

    Light sun;
    sun.type = Light::Type::Directional;
    sun.color = {1.0f, 0.96f, 0.9f};
    sun.intensity = 3.0f;
    sun.direction = normalize(Vec3{-0.45f, -0.8f, -0.4f});
    Light bulb;
    bulb.type = Light::Type::Point;
    bulb.color = {1.0f, 0.7f, 0.4f};
    bulb.intensity = 20.0f;
    bulb.position = {-2.2f, 2.2f, 0.8f};
    s.lights = {sun, bulb};
    s.ambient = {0.04f, 0.05f, 0.07f}; // a bluish sky
    return s;
}

} // namespace ag::scene
