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

config::SceneInfo info_for(const scene::Scene& s, uint32_t w, uint32_t h) {
    config::SceneInfo info;
    info.width = w;
    info.height = h;
    info.scene = &s;
    info.camera = s.camera;
    return info;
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
        Pipeline p(*ctx, *shaders, config::parse(kGraph, "gbuffer-test"), info_for(s, w, h));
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
    const config::SceneInfo info = info_for(s, 16, 16);
    const graph::Plan plan = plan_for(
        config::parse(R"({"version": "1.0", "passes": [], "outputs": {"d": "scene.depth"}})", "t"),
        info);
    for (const graph::Resource& r : plan.graph.resources()) {
        EXPECT_NE(r.name, "scene.normal");
        EXPECT_NE(r.name, "scene.color");
    }
    EXPECT_NE(plan.graph.find_resource("scene.depth"), graph::kNoResource);
}

namespace {

const char* kEverySlot = R"({"version": "1.0", "passes": [], "outputs": {"depth": "scene.depth",
  "normal": "scene.normal", "color": "scene.color", "material": "scene.material"}})";

} // namespace

// A pixel nothing hits holds the sky's values in every slot (the attachments' clear values).
TEST_F(GBuffer, SkyPixelsHoldTheSkyValuesInEverySlot) {
    const scene::Scene s = quad_scene(1.0f, -5.0f);
    const config::SceneInfo info = info_for(s, 64, 48);
    Pipeline p(*ctx, *shaders, config::parse(kEverySlot, "gbuffer-sky"), info);
    p.run({});
    const Image depth = p.output("depth"), normal = p.output("normal"), color = p.output("color"),
                material = p.output("material");
    size_t sky = 0;
    for (uint32_t y = 0; y < info.height; ++y)
        for (uint32_t x = 0; x < info.width; ++x) {
            if (depth.at(x, y)[0] != 1e10f) continue; // exact: r32f holds 1e10's float
            ++sky;
            for (int c = 0; c < 4; ++c)
                ASSERT_EQ(normal.at(x, y)[c], 0.0f) << x << "," << y; // no normal, exactly
            // The ambient radiance through rgba16f: within half a half-float step (2^-11).
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(color.at(x, y)[c], s.ambient[c], s.ambient[c] * 4.9e-4f);
            ASSERT_EQ(color.at(x, y)[3], 1.0f);
            ASSERT_EQ(material.at(x, y)[0], 1.0f); // roughness 1, metallic 0
            ASSERT_EQ(material.at(x, y)[1], 0.0f);
        }
    // The quad (±1 m at 5 m) covers the middle; the corners and edges are sky.
    EXPECT_GT(sky, size_t(info.width * info.height / 4));
    EXPECT_LT(sky, size_t(info.width * info.height));
    EXPECT_NEAR(depth.at(32, 24)[0], 5.0f, 1e-4f);
}

// Geometry far away (a depth-buffer value within 1e-6 of the cleared 1) is still drawn.
TEST_F(GBuffer, AFarSurfaceCoversTheSky) {
    const scene::Scene s = quad_scene(1e5f, -1e5f); // 100 km away, filling the view
    const Result r = render(s, 32, 32);
    for (uint32_t y : {0u, 16u, 31u})
        for (uint32_t x : {0u, 16u, 31u})
            EXPECT_NEAR(r.depth.at(x, y)[0], 1e5f, 1e5f * 1e-4f) << x << "," << y;
}
