// The raster G-buffer: depth, normals and the camera conventions against closed forms.
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_math.h"
#include "support/vulkan_test.h"

#include <cmath>

using namespace ag;

namespace {

// A square of half-size h in the plane z = z0 (world), facing +Z, counter-clockwise.
scene::Mesh quad(float h, float z0, int material = 0) {
    scene::Mesh m;
    m.positions = {{-h, -h, z0}, {h, -h, z0}, {h, h, z0}, {-h, h, z0}};
    m.normals.assign(4, {0, 0, 1});
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = material;
    return m;
}

scene::Scene quad_scene(float h, float z0) {
    scene::Scene s;
    s.name = "quad";
    s.meshes.push_back(quad(h, z0));
    scene::Material mat;
    mat.base_color = {0.5f, 0.5f, 0.5f, 1};
    mat.roughness = 0.6f;
    s.materials.push_back(mat);
    scene::Light sun; // travelling down -Z: lights the quad head-on
    sun.direction = {0, 0, -1};
    sun.intensity = 3.0f;
    s.lights.push_back(sun);
    s.camera.yfov = 0.8f;
    return s;
}

// Reads scene.depth/normal/color through a graph whose outputs are the G-buffer slots.
const char* kGraph = R"({"version": "1.0", "passes": [],
  "outputs": {"depth": "scene.depth", "normal": "scene.normal", "color": "scene.color"}})";

class GBuffer : public test::VulkanTest {
  protected:
    struct Result {
        Image depth, normal, color;
    };
    Result render(const scene::Scene& s, uint32_t w, uint32_t h) {
        config::SceneInfo info;
        info.width = w;
        info.height = h;
        info.scene = &s;
        info.camera = s.camera;
        Pipeline p(*ctx, *shaders, config::parse(kGraph, "gbuffer-test"), info);
        p.run({});
        return {p.output("depth"), p.output("normal"), p.output("color")};
    }
};

} // namespace

TEST_F(GBuffer, PlaneInFrontOfTheCameraHasExactDepthAndNormal) {
    const scene::Scene s = quad_scene(1.0f, -5.0f);
    const uint32_t w = 64, h = 48;
    Result r = render(s, w, h);
    // The quad spans ±1 m at 5 m: tan(0.4)·5 ≈ 2.1 m half-height, so the centre is covered
    // and the corners see the sky.
    const float* d = r.depth.at(w / 2, h / 2);
    EXPECT_NEAR(d[0], 5.0f, 1e-4f); // r32f, planar depth: exact up to fp32 rounding
    const float* n = r.normal.at(w / 2, h / 2);
    EXPECT_NEAR(n[0], 0.0f, 2e-3f); // rgba16f
    EXPECT_NEAR(n[1], 0.0f, 2e-3f);
    EXPECT_NEAR(n[2], 1.0f, 2e-3f);
    EXPECT_EQ(r.depth.at(0, 0)[0], 1e10f);
    EXPECT_EQ(r.normal.at(0, 0)[2], 0.0f);
    const float* c = r.color.at(w / 2, h / 2);
    for (int i = 0; i < 3; ++i) {
        EXPECT_TRUE(std::isfinite(c[i]));
        EXPECT_GT(c[i], 0.1f); // lit head-on by the sun
    }
}

TEST_F(GBuffer, ProjectionMatchesTheCameraMathAtTheQuadsCorners) {
    scene::Scene s = quad_scene(1.0f, -4.0f);
    // Move the camera: 1 m to the right and 0.5 m up, still looking down -Z.
    s.camera.world_from_camera = scene::identity();
    scene::element(s.camera.world_from_camera, 0, 3) = 1.0f;
    scene::element(s.camera.world_from_camera, 1, 3) = 0.5f;
    const uint32_t w = 96, h = 64;
    Result r = render(s, w, h);
    // Where camera_math projects the corner (-1, 1, -4), the pixel just inside is covered and
    // the pixel just outside is sky: the raster pass uses the same conventions.
    const scene::Projected p = scene::project(s.camera, w, h, {-1.0f, 1.0f, -4.0f});
    ASSERT_TRUE(p.inside(w, h));
    const int x = int(std::floor(p.x_px)), y = int(std::floor(p.y_px));
    EXPECT_NEAR(r.depth.at(uint32_t(x + 1), uint32_t(y + 1))[0], 4.0f, 1e-4f);
    EXPECT_EQ(r.depth.at(uint32_t(x - 1), uint32_t(y - 1))[0], 1e10f);
    // The camera moved right and up, so the quad's centre appears left of and below the
    // image centre: the image is not mirrored.
    const scene::Projected c = scene::project(s.camera, w, h, {0.0f, 0.0f, -4.0f});
    EXPECT_LT(c.x_px, w / 2.0f);
    EXPECT_GT(c.y_px, h / 2.0f);
    EXPECT_NEAR(r.depth.at(uint32_t(c.x_px), uint32_t(c.y_px))[0], 4.0f, 1e-4f);
}

TEST_F(GBuffer, SlotsNobodyReadsAreNotRendered) {
    const scene::Scene s = quad_scene(1.0f, -5.0f);
    config::SceneInfo info;
    info.width = 16;
    info.height = 16;
    info.scene = &s;
    info.camera = s.camera;
    const graph::Plan plan = plan_for(
        config::parse(R"({"version": "1.0", "passes": [], "outputs": {"d": "scene.depth"}})", "t"),
        info);
    for (const graph::Resource& r : plan.graph.resources()) {
        EXPECT_NE(r.name, "scene.normal");
        EXPECT_NE(r.name, "scene.color");
    }
    EXPECT_NE(plan.graph.find_resource("scene.depth"), graph::kNoResource);
}
