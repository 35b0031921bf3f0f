// The built-in demo scene: deterministic, well-formed (finite, unit normals, front faces
// counter-clockwise around their normals, indices in range), and it has what the effects
// need: emission above 1, a glossy metal, objects close together, depth from ~1 to ~30 m,
// a camera that sees them, and a sun and a point light.
#include "engine/scene/camera_math.h"
#include "engine/scene/demo_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace ag::scene;

namespace {

Vec3 sub(const Vec3& a, const Vec3& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}

struct Box {
    Vec3 lo{std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
            std::numeric_limits<float>::infinity()};
    Vec3 hi{-lo[0], -lo[1], -lo[2]};
    void add(const Vec3& p) {
        for (size_t c = 0; c < 3; ++c)
            lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
    }
    Vec3 centre() const {
        return {0.5f * (lo[0] + hi[0]), 0.5f * (lo[1] + hi[1]), 0.5f * (lo[2] + hi[2])};
    }
};

Box bounds(const Mesh& m) {
    Box b;
    for (const Vec3& p : m.positions)
        b.add(p);
    return b;
}

TEST(DemoScene, IsDeterministic) {
    const Scene a = demo_scene(), b = demo_scene();
    ASSERT_EQ(a.meshes.size(), b.meshes.size());
    for (size_t i = 0; i < a.meshes.size(); ++i) {
        EXPECT_EQ(a.meshes[i].positions, b.meshes[i].positions);
        EXPECT_EQ(a.meshes[i].normals, b.meshes[i].normals);
        EXPECT_EQ(a.meshes[i].indices, b.meshes[i].indices);
    }
    EXPECT_EQ(a.camera.world_from_camera, b.camera.world_from_camera);
}

TEST(DemoScene, GeometryIsWellFormed) {
    const Scene s = demo_scene();
    ASSERT_GE(s.meshes.size(), 8u);
    ASSERT_FALSE(s.materials.empty());
    size_t triangles = 0;
    for (const Mesh& m : s.meshes) {
        SCOPED_TRACE(m.name);
        ASSERT_EQ(m.normals.size(), m.positions.size());
        ASSERT_TRUE(m.uvs.empty() || m.uvs.size() == m.positions.size());
        ASSERT_EQ(m.indices.size() % 3, 0u);
        ASSERT_GE(m.material, 0);
        ASSERT_LT(size_t(m.material), s.materials.size());
        for (size_t i = 0; i < m.positions.size(); ++i) {
            for (size_t c = 0; c < 3; ++c)
                ASSERT_TRUE(std::isfinite(m.positions[i][c]));
            // Normals are built in fp32 from unit vectors: |n| within a few ulps of 1.
            ASSERT_NEAR(length(m.normals[i]), 1.0f, 1e-5f) << "vertex " << i;
        }
        for (size_t t = 0; t < m.indices.size(); t += 3) {
            ASSERT_LT(m.indices[t], m.positions.size());
            ASSERT_LT(m.indices[t + 1], m.positions.size());
            ASSERT_LT(m.indices[t + 2], m.positions.size());
            const Vec3& a = m.positions[m.indices[t]];
            const Vec3 face =
                cross(sub(m.positions[m.indices[t + 1]], a), sub(m.positions[m.indices[t + 2]], a));
            ASSERT_GT(length(face), 0.0f) << "degenerate triangle " << t / 3;
            // Counter-clockwise around the outward normal (glTF's front face): the
            // geometric normal agrees with the shading normals at every corner.
            for (int k = 0; k < 3; ++k)
                ASSERT_GT(dot(face, m.normals[m.indices[t + size_t(k)]]), 0.0f)
                    << "triangle " << t / 3 << " corner " << k;
        }
        triangles += m.indices.size() / 3;
    }
    // Tessellated spheres, not icosahedra: enough triangles for smooth silhouettes.
    EXPECT_GT(triangles, 10000u);
}

TEST(DemoScene, HasWhatTheEffectsNeed) {
    const Scene s = demo_scene();
    float max_emissive = 0, min_metal_roughness = 1;
    for (const Material& m : s.materials) {
        for (float e : m.emissive)
            max_emissive = std::max(max_emissive, e);
        if (m.metallic >= 0.99f) min_metal_roughness = std::min(min_metal_roughness, m.roughness);
    }
    EXPECT_GT(max_emissive, 1.0f) << "an emitter above 1 for bloom";
    EXPECT_LT(min_metal_roughness, 0.1f) << "a polished metal for reflections";

    bool sun = false, point = false;
    for (const Light& l : s.lights) {
        sun = sun || (l.type == Light::Type::Directional && l.direction[1] < 0 && l.intensity > 0);
        point = point || (l.type == Light::Type::Point && l.intensity > 0);
    }
    EXPECT_TRUE(sun);
    EXPECT_TRUE(point);

    // Something close together for ambient occlusion: two objects (not floor tiles) whose
    // boxes come within 5 cm of each other.
    int close_pairs = 0;
    std::vector<Box> boxes;
    for (const Mesh& m : s.meshes)
        if (m.name.rfind("floor", 0) != 0) boxes.push_back(bounds(m));
    for (size_t i = 0; i < boxes.size(); ++i)
        for (size_t j = i + 1; j < boxes.size(); ++j) {
            float gap = 0;
            for (size_t c = 0; c < 3; ++c)
                gap = std::max(gap, std::max(boxes[i].lo[c] - boxes[j].hi[c],
                                             boxes[j].lo[c] - boxes[i].hi[c]));
            close_pairs += gap < 0.05f;
        }
    EXPECT_GE(close_pairs, 2);
    ASSERT_TRUE(s.camera.f_stop.has_value());
    ASSERT_TRUE(s.camera.focus_distance_m.has_value());
    EXPECT_GT(*s.camera.focus_distance_m, 3.0f);
    EXPECT_LT(*s.camera.focus_distance_m, 8.0f);
}

TEST(DemoScene, CameraSeesTheObjectsOverADepthRangeForDepthOfField) {
    const Scene s = demo_scene();
    // 16:9 and 4:3 (the camera takes the image's aspect).
    for (auto [w, h] : {std::pair{320u, 180u}, std::pair{320u, 240u}}) {
        size_t seen = 0, objects = 0;
        float nearest = 1e9f, farthest = 0;
        for (const Mesh& m : s.meshes) {
            if (m.name.rfind("floor", 0) != 0) {
                ++objects;
                seen += project(s.camera, w, h, bounds(m).centre()).inside(w, h);
            }
            for (const Vec3& p : m.positions) {
                const Projected q = project(s.camera, w, h, p);
                if (!q.inside(w, h)) continue;
                nearest = std::min(nearest, q.depth_m);
                farthest = std::max(farthest, q.depth_m);
            }
        }
        EXPECT_GE(double(seen), 0.8 * double(objects)) << w << "x" << h;
        // Visible vertices span ~1.3 m to ~30 m: near enough and far enough for depth of
        // field to blur both ends around the 5 m focus.
        EXPECT_LT(nearest, 2.0f) << w << "x" << h;
        EXPECT_GT(farthest, 25.0f) << w << "x" << h;
        EXPECT_LT(farthest, 40.0f) << w << "x" << h;
        EXPECT_GT(nearest, s.camera.znear);
    }
    // The emitter in particular is in view (bloom needs to see it).
    for (const Mesh& m : s.meshes) {
        if (s.materials[size_t(m.material)].emissive[0] > 1) {
            EXPECT_TRUE(project(s.camera, 320, 180, bounds(m).centre()).inside(320, 180)) << m.name;
        }
    }
}

} // namespace
