// The scene inputs against the ray-traced ground truth of the same triangles and camera:
// the raster G-buffer's depth and normals against the tracer's primary hits, and normals
// reconstructed from depth (inputs without a normal pass) against the true ones.
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "support/raytracer.h"
#include "support/screen_space.h"
#include "support/test_scenes.h"
#include "support/vulkan_test.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace ag;

namespace {

bool sky(float d) {
    return !(d > 0.0f) || d >= 1e9f;
}

// Interior pixels: the pixel and its 8 neighbours are all sky, or all surface within 2% of
// the centre's depth. Silhouettes (where a pixel's centre may fall on either side of an
// edge in two renderers that both are right) are left out.
Image interior_mask(const Image& depth) {
    Image m(depth.width, depth.height, 1, 0.0f);
    for (uint32_t y = 1; y + 1 < depth.height; ++y)
        for (uint32_t x = 1; x + 1 < depth.width; ++x) {
            const float d = depth.at(x, y)[0];
            bool ok = true;
            for (int dy = -1; dy <= 1 && ok; ++dy)
                for (int dx = -1; dx <= 1 && ok; ++dx) {
                    const float e = depth.at(uint32_t(int(x) + dx), uint32_t(int(y) + dy))[0];
                    ok = sky(d) ? sky(e) : (!sky(e) && std::abs(e - d) <= 0.02f * d);
                }
            m.at(x, y)[0] = ok ? 1.0f : 0.0f;
        }
    return m;
}

double angle_deg(const float* a, const float* b) {
    const double la = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
    const double lb = std::sqrt(double(b[0]) * b[0] + double(b[1]) * b[1] + double(b[2]) * b[2]);
    if (la == 0 || lb == 0) return 180.0;
    const double c = (double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2]) / (la * lb);
    return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

class SceneTruth : public test::VulkanTest {};

} // namespace

TEST_F(SceneTruth, GBufferAgreesWithRayTracedPrimaryHitsOnTheDemoScene) {
    const scene::Scene s = scene::demo_scene();
    const uint32_t w = 192, h = 108;
    config::SceneInfo info;
    info.width = w;
    info.height = h;
    info.scene = &s;
    info.camera = s.camera;
    Pipeline p(*ctx, *shaders,
               config::parse(R"({"version": "1.0", "passes": [],
                   "outputs": {"depth": "scene.depth", "normal": "scene.normal"}})",
                             "gbuffer-truth"),
               info);
    p.run({});
    const Image depth = p.output("depth"), normal = p.output("normal");

    rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    const rt::PrimaryImages truth = rt::render_primary(tracer, s.camera, o);
    const Image mask = interior_mask(truth.depth);

    size_t surface = 0, sky_px = 0, depth_bad = 0, normal_bad = 0, sky_bad = 0;
    double worst_rel = 0, worst_deg = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            if (mask.at(x, y)[0] < 0.5f) continue;
            const float want = truth.depth.at(x, y)[0], got = depth.at(x, y)[0];
            if (sky(want)) {
                ++sky_px;
                sky_bad += got != 1e10f;
                continue;
            }
            ++surface;
            // Depth: R32F from the same triangles; 1e-3 relative leaves room for the raster's
            // fp32 perspective interpolation and nothing more (a wrong projection or a depth
            // along the ray instead of planar is off by percent).
            const double rel = std::abs(double(got) - want) / want;
            worst_rel = std::max(worst_rel, rel);
            depth_bad += rel > 1e-3;
            // Normals: RGBA16F, interpolated vertex normals in both; 1 degree is ~17x the
            // fp16 quantisation of a unit vector.
            const double deg = angle_deg(normal.at(x, y), truth.normal.at(x, y));
            worst_deg = std::max(worst_deg, deg);
            normal_bad += deg > 1.0;
        }
    std::printf("demo scene %ux%u: %zu interior surface px, %zu sky px; depth worst %.2e rel, "
                "%zu over 1e-3; normal worst %.3f deg, %zu over 1 deg\n",
                w, h, surface, sky_px, worst_rel, depth_bad, worst_deg, normal_bad);
    ASSERT_GT(surface, size_t(w * h / 5)); // the floor and the objects fill the lower frame
    ASSERT_GT(sky_px, size_t(100));        // and there is open sky above them
    EXPECT_EQ(sky_bad, 0u);
    // Interior pixels can still straddle a crease between two faces of a box (same depth,
    // different normal) or a triangle edge of a tessellated sphere; allow 0.5% of them.
    EXPECT_LE(depth_bad, surface / 200);
    EXPECT_LE(normal_bad, surface / 200);
}

TEST_F(SceneTruth, NormalsReconstructedFromDepthMatchTheTrueOnesOnPlanesAndSpheres) {
    const test::Builder b = test::facet_scene();
    const scene::Camera cam = test::facet_scene_camera();
    const uint32_t w = 160, h = 120;
    rt::Tracer tracer(b.s);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    const rt::PrimaryImages truth = rt::render_primary(tracer, cam, o);

    test::PrimaryInput in = test::primary_input(truth, cam, /*with_normals=*/false);
    Pipeline p(*ctx, *shaders,
               config::parse(R"({"version": "1.0", "passes": [],
                   "outputs": {"n": "scene.normal"}})",
                             "reconstruct"),
               in.info);
    p.run(in.frame);
    const Image n = p.output("n");
    ASSERT_EQ(p.notes().size(), 1u);
    EXPECT_NE(p.notes()[0].find("reconstructed from scene.depth"), std::string::npos);

    const Image mask = interior_mask(truth.depth);
    std::vector<double> errors, edge_errors;
    size_t sky_bad = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const float d = truth.depth.at(x, y)[0];
            if (sky(d)) {
                // The sky has no normal, silhouettes or not.
                sky_bad += n.at(x, y)[0] != 0 || n.at(x, y)[1] != 0 || n.at(x, y)[2] != 0;
                continue;
            }
            const double e = angle_deg(n.at(x, y), truth.normal.at(x, y));
            if (mask.at(x, y)[0] > 0.5f)
                errors.push_back(e);
            else if (x > 1 && y > 1 && x + 2 < w && y + 2 < h)
                edge_errors.push_back(e); // next to a depth edge: the side choice matters
        }
    ASSERT_GT(errors.size(), size_t(w * h / 3));
    std::sort(errors.begin(), errors.end());
    const double median = errors[errors.size() / 2], p95 = errors[errors.size() * 95 / 100];
    std::sort(edge_errors.begin(), edge_errors.end());
    const double edge_median = edge_errors[edge_errors.size() / 2];
    const double edge_p95 = edge_errors[edge_errors.size() * 95 / 100];
    std::printf("normals from depth: %zu interior px, median %.3f deg, 95th %.3f deg, worst "
                "%.2f deg; %zu px next to depth edges, median %.3f deg, 95th %.3f deg\n",
                errors.size(), median, p95, errors.back(), edge_errors.size(), edge_median,
                edge_p95);
    EXPECT_EQ(sky_bad, 0u);
    // Within a facet, positions rebuilt from fp32 depth give the facet's plane to ~0.01
    // degree (and the fp16 output adds ~0.06): the median. A pixel whose chosen neighbour
    // lies on the next facet of the sphere gets a normal between the two, off by at most
    // one facet turn (3.75 degrees here); those and the box creases make the tail.
    EXPECT_LT(median, 0.2);
    EXPECT_LT(p95, 3.75);
    // Next to depth edges (silhouettes, creases, the grazing floor) the neighbour must be
    // taken from the pixel's own side: measured 2.97 degrees at the 95th percentile; always
    // taking the right/lower neighbour gives 36, so 5 (a facet turn and a margin) tells them
    // apart.
    EXPECT_LT(edge_p95, 5.0);
}

TEST_F(SceneTruth, NormalsFromDepthNeedACamera) {
    config::SceneInfo info;
    info.width = 8;
    info.height = 8;
    info.slots = {"color", "depth"};
    const config::GraphConfig g = config::parse(
        R"({"version": "1.0", "passes": [], "outputs": {"n": "scene.normal"}})", "no-camera");
    try {
        Pipeline p(*ctx, *shaders, g, info);
        FAIL() << "built a graph that reads normals nobody can make";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--camera"), std::string::npos) << e.what();
    }
}
