// The ground-truth ray tracer (tests/support/raytracer.h) against closed forms: exact
// depths of planes, analytic sphere normals, brute force for the BVH, the cosine-weighted
// unoccluded fraction of a 90-degree wedge for AO, mirror geometry for reflections, the GGX
// distribution (integrated numerically) for glossy reflection, the thin-lens circle of
// confusion for depth of field, exact pixel coverage for the supersampled image, and
// bit-identical results across thread counts. Scenes are built in code.
#include "support/raytracer.h"

#include "engine/scene/camera_math.h"
#include "support/test_scenes.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <gtest/gtest.h>
#include <numbers>
#include <random>

namespace ag {
namespace {

using rt::Vec3d;
using scene::Vec3;
constexpr double kPi = std::numbers::pi;
using test::Builder;
using test::look_at;

// The pixel ray as the camera convention defines it, written independently of the tracer:
// the world direction (camera matrix columns normalised) whose camera-space z is -1, so
// planar depth is its t.
Vec3d pixel_direction(const scene::Camera& c, uint32_t w, uint32_t h, double x, double y) {
    const double ty = std::tan(0.5 * double(c.yfov));
    const double tx = ty * (c.aspect > 0 ? double(c.aspect) : double(w) / h);
    const double cam[3] = {(2 * x / w - 1) * tx, (1 - 2 * y / h) * ty, -1};
    const auto& m = c.world_from_camera;
    double out[3] = {0, 0, 0};
    for (int col = 0; col < 3; ++col) {
        const double len =
            std::sqrt(double(m[4 * col]) * m[4 * col] + double(m[4 * col + 1]) * m[4 * col + 1] +
                      double(m[4 * col + 2]) * m[4 * col + 2]);
        for (int row = 0; row < 3; ++row)
            out[row] += m[4 * col + row] / len * cam[col];
    }
    return {out[0], out[1], out[2]};
}
Vec3d camera_position(const scene::Camera& c) {
    return {c.world_from_camera[12], c.world_from_camera[13], c.world_from_camera[14]};
}

rt::RenderOptions options(uint32_t w, uint32_t h, unsigned threads = 2) {
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    o.threads = threads;
    return o;
}

// The wedge: for a point on a floor at distance s from a wall meeting it at 90 degrees,
// cosine-weighted directions are uniform on the unit disc below the hemisphere (Malley);
// a direction is blocked within radius r iff its disc coordinate towards the wall exceeds
// a = s / r, so the unoccluded fraction is 1 - (circular segment beyond a) / pi.
double wedge_ao(double s, double r) {
    const double a = std::min(1.0, s / r);
    return 1.0 - (std::acos(a) - a * std::sqrt(1 - a * a)) / kPi;
}

// ---- primary hits ----------------------------------------------------------------------

TEST(RayTracer, PlaneDepthIsExact) {
    Builder b;
    const int m = b.material({0.5f, 0.5f, 0.5f});
    b.quad({-100, -100, -3}, {100, -100, -3}, {100, 100, -3}, {-100, 100, -3}, m);
    const rt::Tracer tracer(b.s);
    scene::Camera cam; // identity: at the origin looking down -Z
    const uint32_t w = 48, h = 32;
    const auto img = rt::render_primary(tracer, cam, options(w, h));
    const double ty = std::tan(0.5 * double(cam.yfov)), tx = ty * w / h;
    double worst_pos = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            // Planar depth, not ray length: exactly 3 at every pixel, corners included.
            ASSERT_EQ(img.depth.at(x, y)[0], 3.0f) << x << "," << y;
            ASSERT_EQ(img.material.at(x, y)[0], 0.0f);
            EXPECT_EQ(img.normal.at(x, y)[0], 0.0f);
            EXPECT_EQ(img.normal.at(x, y)[1], 0.0f);
            EXPECT_EQ(img.normal.at(x, y)[2], 1.0f); // facing the camera
            const double ex = 3 * (2 * (x + 0.5) / w - 1) * tx,
                         ey = 3 * (1 - 2 * (y + 0.5) / h) * ty;
            worst_pos = std::max({worst_pos, std::fabs(img.position.at(x, y)[0] - ex),
                                  std::fabs(img.position.at(x, y)[1] - ey)});
            EXPECT_EQ(img.position.at(x, y)[2], -3.0f);
            EXPECT_EQ(img.position.at(x, y)[3], 1.0f);
        }
    // Row 0 is the top: positive view y there, and x grows to the right.
    EXPECT_GT(img.position.at(0, 0)[1], 0.0f);
    EXPECT_LT(img.position.at(0, 0)[0], 0.0f);
    // fp32 storage of values below 2: 2^-23 * 2.
    EXPECT_LT(worst_pos, 3e-7);

    // The same plane behind zfar or in front of znear is clipped, as a rasteriser would.
    cam.zfar = 2.5f;
    auto clipped = rt::render_primary(tracer, cam, options(8, 8));
    for (float d : clipped.depth.data)
        ASSERT_EQ(d, rt::kSkyDepth);
    for (float id : clipped.material.data)
        ASSERT_EQ(id, -1.0f);
    cam.zfar.reset();
    cam.znear = 3.5f;
    clipped = rt::render_primary(tracer, cam, options(8, 8));
    for (float d : clipped.depth.data)
        ASSERT_EQ(d, rt::kSkyDepth);
}

TEST(RayTracer, FloorDepthFromATiltedCameraMatchesTheClosedForm) {
    Builder b;
    const int m = b.material({0.5f, 0.5f, 0.5f});
    b.quad({-500, 0, 500}, {500, 0, 500}, {500, 0, -500}, {-500, 0, -500}, m);
    const rt::Tracer tracer(b.s);
    const scene::Camera cam = look_at({0.3, 1.5, 2}, {-0.4, 0.8, -3});
    const uint32_t w = 64, h = 48;
    const auto img = rt::render_primary(tracer, cam, options(w, h));
    double worst = 0;
    int floor = 0, sky = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const Vec3d d = pixel_direction(cam, w, h, x + 0.5, y + 0.5);
            const double t = d.y < 0 ? -1.5 / d.y : -1; // planar depth of the floor
            const double hx = 0.3 + t * d.x, hz = 2 + t * d.z;
            if (t > 0 && std::fabs(hx) < 500 && std::fabs(hz) < 500) {
                ++floor;
                ASSERT_EQ(img.material.at(x, y)[0], 0.0f) << x << "," << y;
                worst = std::max(worst, std::fabs(img.depth.at(x, y)[0] - t) / t);
                // The world +Y normal in view space is the camera's up row of the inverse.
                const auto& mw = cam.world_from_camera;
                EXPECT_NEAR(img.normal.at(x, y)[0], mw[1], 1e-6);
                EXPECT_NEAR(img.normal.at(x, y)[1], mw[5], 1e-6);
                EXPECT_NEAR(img.normal.at(x, y)[2], mw[9], 1e-6);
            } else {
                ++sky;
                ASSERT_EQ(img.depth.at(x, y)[0], rt::kSkyDepth) << x << "," << y;
                ASSERT_EQ(img.material.at(x, y)[0], -1.0f);
                ASSERT_EQ(img.position.at(x, y)[3], 0.0f);
            }
        }
    EXPECT_GT(floor, 500);
    EXPECT_GT(sky, 500);
    // fp32 storage: 2^-24 relative, twice for rounding the planar depth and its inputs.
    EXPECT_LT(worst, 2.5e-7) << "worst relative depth error " << worst;
    std::printf("tilted floor: %d floor pixels, worst relative depth error %.2e\n", floor, worst);
}

// The tracer's double-precision camera against the shared float conventions the raster
// G-buffer uses (engine/scene/camera_math.h): same rays, and a traced hit projects back to
// the centre of its pixel at the traced depth. An explicit aspect (2, on a 4:3 image) must
// win over the image's.
TEST(RayTracer, CameraAgreesWithTheSharedCameraConventions) {
    Builder b;
    const int m = b.material({0.5f, 0.5f, 0.5f});
    b.quad({-500, 0, 500}, {500, 0, 500}, {500, 0, -500}, {-500, 0, -500}, m);
    b.box({-1, 0, -5}, {1, 2, -3}, m);
    const rt::Tracer tracer(b.s);
    scene::Camera cam = look_at({0.5, 1.7, 1}, {0, 0.5, -4}, 0.9);
    cam.aspect = 2.0f;
    const uint32_t w = 64, h = 48;
    const rt::CameraModel model(cam, w, h);
    EXPECT_DOUBLE_EQ(model.tan_half_x / model.tan_half_y, 2.0);
    const auto img = rt::render_primary(tracer, cam, options(w, h));
    double worst_dir = 0, worst_px = 0, worst_depth = 0;
    int hits = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const rt::Ray ours = model.primary_ray(x + 0.5, y + 0.5);
            const auto ndc = scene::ndc_from_pixel(x + 0.5f, y + 0.5f, w, h);
            const scene::Ray theirs =
                scene::camera_ray(cam, scene::aspect_for(cam, w, h), ndc[0], ndc[1]);
            for (int a = 0; a < 3; ++a)
                worst_dir =
                    std::max(worst_dir, std::fabs(ours.dir[a] - theirs.direction[size_t(a)]));
            const auto hit = tracer.intersect(ours);
            if (!hit) continue;
            ++hits;
            const Vec3d p = tracer.surface(ours, *hit).position;
            const scene::Projected pr =
                scene::project(cam, w, h, {float(p.x), float(p.y), float(p.z)});
            worst_px = std::max(
                {worst_px, std::fabs(pr.x_px - (x + 0.5)), std::fabs(pr.y_px - (y + 0.5))});
            worst_depth =
                std::max(worst_depth, std::fabs(double(pr.depth_m) / img.depth.at(x, y)[0] - 1));
        }
    EXPECT_GT(hits, 1000);
    // The shared code works in fp32 (2^-24 = 6e-8 relative per rounding, a few roundings
    // deep): unit directions to ~1e-7, the reprojection of a point to ~1e-6 of its ~30 px
    // offset from the centre, depth to ~1e-7 (measured 1.0e-7, 7.6e-6 px, 1.2e-7).
    EXPECT_LT(worst_dir, 1e-6) << worst_dir;
    EXPECT_LT(worst_px, 1e-4) << worst_px;
    EXPECT_LT(worst_depth, 1e-6) << worst_depth;
    std::printf("camera vs camera_math.h: direction %.1e, reprojection %.1e px, depth %.1e\n",
                worst_dir, worst_px, worst_depth);
}

TEST(RayTracer, SphereNormalsMatchTheAnalyticOnes) {
    Builder b;
    const int m = b.material({0.8f, 0.8f, 0.8f});
    const Vec3d c = {0.2, -0.1, -4};
    const double r = 1.0;
    const int segments = 128, rings = 64;
    b.sphere({float(c.x), float(c.y), float(c.z)}, float(r), segments, rings, m);
    const rt::Tracer tracer(b.s);
    scene::Camera cam;
    cam.yfov = 0.6f;
    const uint32_t w = 96, h = 96;
    const auto img = rt::render_primary(tracer, cam, options(w, h));
    // (a) On the tessellation itself the interpolated normal is exactly the direction from
    //     the centre to the hit point (vertices lie on the sphere with normals (v - c)/r,
    //     and both are linear in the barycentrics): error = fp32 rounding only.
    // (b) Against the true sphere hit along the same ray, the facets add an angular error of
    //     the order of the sagitta over the facet size; away from silhouettes (n.v > 0.3).
    double worst_chord = 0, worst_true = 0, worst_depth = 0;
    int hits = 0, misses = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const Vec3d d = pixel_direction(cam, w, h, x + 0.5, y + 0.5); // z = -1
            const double dd = d.x * d.x + d.y * d.y + d.z * d.z;
            const double bq = d.x * c.x + d.y * c.y + d.z * c.z;
            const double disc = bq * bq - dd * (c.x * c.x + c.y * c.y + c.z * c.z - r * r);
            const float* n = img.normal.at(x, y);
            if (disc <= 0) {
                if (img.material.at(x, y)[0] < 0) ++misses;
                continue;
            }
            const double t = (bq - std::sqrt(disc)) / dd; // planar depth of the true hit
            const Vec3d p = {t * d.x - c.x, t * d.y - c.y, t * d.z - c.z};
            const double cos_view = -(p.x * d.x + p.y * d.y + p.z * d.z) / (r * std::sqrt(dd));
            if (cos_view < 0.3) continue;
            ASSERT_GE(img.material.at(x, y)[0], 0.0f) << x << "," << y;
            ++hits;
            const float* q = img.position.at(x, y);
            Vec3d e = {q[0] - c.x, q[1] - c.y, q[2] - c.z};
            const double el = std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z);
            const double nl =
                std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
            EXPECT_NEAR(nl, 1.0, 1e-6);
            auto angle = [&](Vec3d a, double al) {
                const double cs = (a.x * n[0] + a.y * n[1] + a.z * n[2]) / (al * nl);
                return std::acos(std::min(1.0, cs));
            };
            worst_chord = std::max(worst_chord, angle(e, el));
            worst_true = std::max(worst_true, angle(p, r));
            worst_depth = std::max(worst_depth, std::fabs(img.depth.at(x, y)[0] - t));
        }
    EXPECT_GT(hits, 1000);
    EXPECT_GT(misses, 1000);
    // fp32 position (~4 m * 2^-24) over a 1 m radius, and fp32 normal components.
    EXPECT_LT(worst_chord, 2e-6) << worst_chord;
    // Facets of 2 pi / 128 = pi / 64 = 0.049 rad a side: a triangle's circumradius is about
    // half the diagonal, 0.035 rad, so its centre lies r (1 - cos 0.035) = 6.1e-4 m inside
    // the sphere; along a ray that is <= 6.1e-4 / (n.v) = 2.0e-3 m at n.v = 0.3. The normal
    // error is of the order of the facet's half angle times the same factor, a few 1e-3 rad.
    EXPECT_LT(worst_depth, 2.1e-3) << worst_depth;
    EXPECT_LT(worst_true, 5e-3) << worst_true;
    std::printf("sphere: %d pixels, normal error on the chords %.2e rad, against the true "
                "sphere %.2e rad, depth %.2e m\n",
                hits, worst_chord, worst_true, worst_depth);
}

// The documented shading model, by hand: emissive + albedo * (ambient + sum E cos / pi), with
// a bilinear base colour texture, a directional, a ranged point and a spot light.
TEST(RayTracer, ShadingFollowsTheDocumentedModel) {
    Builder b;
    b.s.ambient = {0.1f, 0.1f, 0.1f};
    const int m = b.material({0.5f, 1, 1}, {0.1f, 0, 0});
    scene::Texture tex;
    tex.width = tex.height = 2;
    tex.rgba = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 1, 1}; // row 0: red, green
    b.s.textures.push_back(tex);
    b.s.materials[0].base_color_texture.texture = 0;
    b.quad({-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}, m);
    for (const auto& p : b.s.meshes[0].positions) // u along +x, v along +z
        b.s.meshes[0].uvs.push_back({(p[0] + 1) / 2, (p[2] + 1) / 2});
    scene::Light sun, point, spot;
    sun.direction = {0, -1, 0};
    sun.intensity = 2;
    point.type = scene::Light::Type::Point;
    point.position = {0, 2, 0};
    point.intensity = 8;
    point.range = 4.0f;
    spot.type = scene::Light::Type::Spot;
    spot.position = {1, 1, 0};
    spot.direction = {-1, -1, 0};
    spot.intensity = 4;
    spot.inner_cone = 0.2f;
    spot.outer_cone = 0.5f;
    b.s.lights = {sun, point, spot};
    const rt::Tracer tracer(b.s);
    auto shade_at = [&](double x, double z) {
        rt::Ray down;
        down.origin = {x, 1, z};
        down.dir = {0, -1, 0};
        return tracer.shade(tracer.surface(down, *tracer.intersect(down)));
    };
    // At the centre: uv (0.5, 0.5), the mean of the four texels; every light straight on
    // except the spot (45 degrees, on its axis). Point: 8 cd / 2^2 * (1 - (2/4)^4)^2.
    {
        const double direct = 2 + 2 * std::pow(15.0 / 16, 2) + 2 / std::sqrt(2.0);
        const double irr = 0.1 + direct / kPi;
        const Vec3d l = shade_at(0, 0);
        EXPECT_NEAR(l.x, 0.1 + 0.25 * irr, 1e-6);
        EXPECT_NEAR(l.y, 0.5 * irr, 1e-6);
        EXPECT_NEAR(l.z, 0.5 * irr, 1e-6);
    }
    // At (-0.5, -0.5): uv (0.25, 0.25), exactly texel (0, 0) = red; the spot is off its
    // axis by acos(cd) and falls in the penumbra, clamp((cd - cos 0.5)/(cos 0.2 - cos 0.5))^2.
    {
        const double px = -0.5, pz = -0.5;
        const double dpx = 0 - px, dpy = 2, dpz = 0 - pz,
                     dp = std::sqrt(dpx * dpx + dpy * dpy + dpz * dpz);
        const double window = std::pow(1 - std::pow(dp / 4, 4), 2);
        const double point_term = 8 / (dp * dp) * window * (dpy / dp);
        const double dsx = 1 - px, dsy = 1, dsz = 0 - pz,
                     ds = std::sqrt(dsx * dsx + dsy * dsy + dsz * dsz);
        const double cd = (dsx + dsy) / std::sqrt(2.0) / ds; // axis (-1,-1,0)/sqrt2 . -l
        const double att = std::pow(
            std::clamp((cd - std::cos(0.5)) / (std::cos(0.2) - std::cos(0.5)), 0.0, 1.0), 2);
        EXPECT_GT(att, 0.05);
        EXPECT_LT(att, 0.95);
        const double spot_term = 4 / (ds * ds) * att * (dsy / ds);
        const double irr = 0.1 + (2 + point_term + spot_term) / kPi;
        const Vec3d l = shade_at(px, pz);
        EXPECT_NEAR(l.x, 0.1 + 0.5 * irr, 1e-6);
        EXPECT_NEAR(l.y, 0.0, 1e-12);
        EXPECT_NEAR(l.z, 0.0, 1e-12);
    }
    // The bar is fp32 scene data (light values, positions) in fp64 maths: ~1e-7 relative.
}

// ---- the BVH ---------------------------------------------------------------------------

TEST(RayTracer, BvhGivesTheSameHitsAsBruteForce) {
    Builder b;
    const int m = b.material({1, 1, 1});
    std::mt19937 gen(7);
    std::uniform_real_distribution<float> pos(-5, 5), size(-0.8f, 0.8f);
    scene::Mesh soup;
    soup.name = "soup";
    soup.material = m;
    for (int i = 0; i < 3000; ++i) {
        const Vec3 p = {pos(gen), pos(gen), pos(gen)};
        for (int k = 0; k < 3; ++k)
            soup.positions.push_back({p[0] + size(gen), p[1] + size(gen), p[2] + size(gen)});
        soup.indices.insert(soup.indices.end(),
                            {uint32_t(3 * i), uint32_t(3 * i + 1), uint32_t(3 * i + 2)});
    }
    b.s.meshes.push_back(soup);
    b.sphere({1, 1, 1}, 1.5f, 32, 16, m);
    b.box({-4, -4, -4}, {-2, -1, -3}, m);
    const rt::Tracer tracer(b.s);
    const rt::BvhStats st = tracer.stats();
    EXPECT_EQ(st.triangles, 3000u + 32 * 16 * 2 + 12);
    EXPECT_LT(st.max_depth, 64u);
    std::printf("BVH: %zu triangles, %zu nodes, %zu leaves, depth %zu, largest leaf %zu\n",
                st.triangles, st.nodes, st.leaves, st.max_depth, st.max_leaf_size);

    std::uniform_real_distribution<double> o(-7, 7), d(-1, 1), u(0, 1);
    int hits = 0;
    for (int i = 0; i < 5000; ++i) {
        rt::Ray ray;
        ray.origin = {o(gen), o(gen), o(gen)};
        Vec3d dir = {d(gen), d(gen), d(gen)};
        // Some rays along axes and in axis planes: zero direction components.
        if (i % 5 == 1) dir.x = 0;
        if (i % 7 == 2) dir = {0, 0, i % 2 ? 1.0 : -1.0};
        const double l = std::sqrt(dir.x * dir.x + dir.y * dir.y + dir.z * dir.z);
        if (l < 1e-3) continue;
        ray.dir = {dir.x / l, dir.y / l, dir.z / l};
        if (i % 3 == 0) ray.tmax = 1 + 10 * u(gen);
        if (i % 11 == 0) ray.tmin = u(gen);
        const auto a = tracer.intersect(ray), bf = tracer.intersect_brute_force(ray);
        ASSERT_EQ(a.has_value(), bf.has_value()) << "ray " << i;
        ASSERT_EQ(tracer.occluded(ray), bf.has_value()) << "ray " << i;
        if (!a) continue;
        ++hits;
        ASSERT_EQ(a->triangle, bf->triangle) << "ray " << i;
        ASSERT_EQ(a->t, bf->t) << "ray " << i;
    }
    EXPECT_GT(hits, 1500);
}

// ---- ambient occlusion -----------------------------------------------------------------

TEST(RayTracer, AoOfAnOpenPlaneIsOne) {
    Builder b;
    const int m = b.material({0.5f, 0.5f, 0.5f});
    b.quad({-50, 0, 50}, {50, 0, 50}, {50, 0, -50}, {-50, 0, -50}, m);
    const rt::Tracer tracer(b.s);
    const scene::Camera cam = look_at({0, 2, 3}, {0, 0, -2});
    rt::AoSettings ao;
    ao.radius_m = 5.0;
    ao.samples = 64;
    const Image img = rt::render_ao(tracer, cam, options(48, 32), ao);
    for (float v : img.data)
        ASSERT_EQ(v, 1.0f); // nothing can occlude; the sky is 1 too
}

// A box standing on a floor: along its base the floor and the box face meet at 90 degrees.
struct CornerScene {
    Builder b;
    int floor = 0, box = 0;
    CornerScene() {
        floor = b.material({0.5f, 0.5f, 0.5f});
        box = b.material({0.7f, 0.2f, 0.2f});
        b.quad({-20, 0, 20}, {20, 0, 20}, {20, 0, -20}, {-20, 0, -20}, floor);
        b.box({0, 0, -6}, {4, 4, 6}, box); // the face x = 0 is the wall
    }
};

TEST(RayTracer, AoInARightAngledCornerMatchesTheWedge) {
    CornerScene cs;
    const rt::Tracer tracer(cs.b.s);
    const double radius = 1.0;
    // Single points, many samples. The estimator is a mean of N Bernoulli trials, its
    // standard deviation at most 0.5 / sqrt(N) = 0.0039 for N = 16384 (stratification only
    // lowers it): allow 4 of those. Uniform instead of cosine sampling gives 0.75 instead of
    // 0.8045 at s = r / 2: caught.
    const uint32_t n = 16384;
    for (double s : {0.0005, 0.1, 0.3, 0.5, 0.8, 0.99, 1.2}) {
        rt::Ray down;
        down.origin = {-s, 1.0, 0.3};
        down.dir = {0, -1, 0};
        const auto hit = tracer.intersect(down);
        ASSERT_TRUE(hit);
        const rt::Surface surf = tracer.surface(down, *hit);
        rt::Rng rng(0, 0, 42, 9);
        const double ao = tracer.ambient_occlusion(surf, radius, n, rng);
        EXPECT_NEAR(ao, wedge_ao(s, radius), 4 * 0.5 / std::sqrt(double(n))) << "s = " << s;
        std::printf("corner AO at s/r = %.4f: %.4f (analytic %.4f)\n", s, ao, wedge_ao(s, radius));
    }

    // Through the image: every floor pixel against the closed form for its distance.
    const scene::Camera cam = look_at({-2.5, 1.6, 2.5}, {0, 0, 0});
    const uint32_t w = 64, h = 48;
    rt::AoSettings settings;
    settings.radius_m = radius;
    settings.samples = 256;
    const Image img = rt::render_ao(tracer, cam, options(w, h), settings);
    const rt::CameraModel model(cam, w, h);
    double sum_err = 0, sum_sq = 0, worst = 0;
    int pixels = 0, near_wall = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const rt::Ray ray = model.primary_ray(x + 0.5, y + 0.5);
            const auto hit = tracer.intersect(ray);
            if (!hit) continue;
            const rt::Surface surf = tracer.surface(ray, *hit);
            const Vec3d p = surf.position;
            // Floor points in front of the face, away from the box's ends.
            if (surf.material != cs.floor || p.x >= 0 || std::fabs(p.z) > 6 - radius - 0.1)
                continue;
            const double err = img.at(x, y)[0] - wedge_ao(-p.x, radius);
            sum_err += err;
            sum_sq += err * err;
            worst = std::max(worst, std::fabs(err));
            ++pixels;
            near_wall += -p.x < radius;
        }
    ASSERT_GT(pixels, 500);
    ASSERT_GT(near_wall, 300);
    const double sigma = 0.5 / std::sqrt(256.0); // per pixel, at most
    const double rms = std::sqrt(sum_sq / pixels), mean = sum_err / pixels;
    EXPECT_LT(rms, sigma) << rms;
    EXPECT_LT(std::fabs(mean), 4 * sigma / std::sqrt(double(near_wall))) << mean;
    EXPECT_LT(worst, 5 * sigma) << worst;
    std::printf("corner AO image: %d floor pixels (%d within r), error mean %.2e rms %.4f max "
                "%.4f (binomial bound per pixel %.4f)\n",
                pixels, near_wall, mean, rms, worst, sigma);
}

// ---- reflections -----------------------------------------------------------------------

// A floor and, at z = -6, a wall of two emissive halves: red for x < 0, green for x > 0.
struct MirrorScene {
    Builder b;
    static constexpr double kWallZ = -6, kWallTop = 3, kHalfWidth = 10, kFloorFront = 10;
    MirrorScene() {
        const int floor = b.material({0, 0, 0}, {0, 0, 0}, 0.0f);
        const int red = b.material({0, 0, 0}, {1, 0, 0});
        const int green = b.material({0, 0, 0}, {0, 1, 0});
        const float w = float(kHalfWidth), z = float(kWallZ), top = float(kWallTop);
        const float front = float(kFloorFront);
        b.quad({-w, 0, front}, {w, 0, front}, {w, 0, z}, {-w, 0, z}, floor);
        b.quad({-w, 0, z}, {0, 0, z}, {0, top, z}, {-w, top, z}, red);
        b.quad({0, 0, z}, {w, 0, z}, {w, top, z}, {0, top, z}, green);
    }
};

TEST(RayTracer, MirrorReflectionOfAPlaneHitsWhatGeometrySays) {
    MirrorScene ms;
    const rt::Tracer tracer(ms.b.s);
    const scene::Camera cam = look_at({0.7, 1.0, 0}, {0.2, 0.1, -4}, 1.0);
    const uint32_t w = 64, h = 48;
    const auto refl = rt::render_reflection(tracer, cam, options(w, h), {});
    const Vec3d eye = camera_position(cam);
    int floor_hits = 0, wall_hits = 0, sky = 0, skipped = 0;
    double worst_dist = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const Vec3d d = pixel_direction(cam, w, h, x + 0.5, y + 0.5);
            const float* rad = refl.radiance.at(x, y);
            // Primary hit: the floor (y = 0) if it comes before the wall.
            const double tf = d.y < 0 ? -eye.y / d.y : 1e30;
            const double tw = d.z < 0 ? (MirrorScene::kWallZ - eye.z) / d.z : 1e30;
            Vec3d p, r;
            bool from_floor;
            if (tf < tw) {
                p = {eye.x + tf * d.x, 0, eye.z + tf * d.z};
                r = {d.x, -d.y, d.z}; // mirror about +Y
                from_floor = true;
            } else if (tw < 1e29 && eye.y + tw * d.y < MirrorScene::kWallTop) {
                p = {eye.x + tw * d.x, eye.y + tw * d.y, MirrorScene::kWallZ};
                r = {d.x, d.y, -d.z}; // mirror about +Z
                from_floor = false;
            } else {
                ++sky; // nothing hit: no reflection
                ASSERT_EQ(rad[3], 0.0f);
                ASSERT_EQ(refl.distance.at(x, y)[0], rt::kSkyDepth);
                continue;
            }
            const double rl = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
            r = {r.x / rl, r.y / rl, r.z / rl};
            // Where the reflected ray lands, by the planes' equations.
            double t = -1, ex = 0, ey = 0;
            if (from_floor && r.z < 0) {
                t = (MirrorScene::kWallZ - p.z) / r.z;
                ex = p.x + t * r.x;
                ey = p.y + t * r.y;
                const bool on_wall = ey < MirrorScene::kWallTop && std::fabs(ex) < 10;
                if (std::fabs(ex) < 1e-4 || std::fabs(ey - MirrorScene::kWallTop) < 1e-4) {
                    ++skipped; // within rounding of an edge
                    continue;
                }
                if (!on_wall) t = -1;
            } else if (!from_floor && r.y < 0) {
                t = -p.y / r.y;
                ex = p.x + t * r.x;
                const double ez = p.z + t * r.z;
                if (!(std::fabs(ex) < 10 && ez < MirrorScene::kFloorFront)) t = -1;
            }
            if (t < 0) {
                ++sky;
                ASSERT_EQ(rad[3], 0.0f) << x << "," << y;
                ASSERT_EQ(rad[0] + rad[1] + rad[2], 0.0f);
                continue;
            }
            ASSERT_EQ(rad[3], 1.0f) << x << "," << y;
            worst_dist = std::max(worst_dist, std::fabs(refl.distance.at(x, y)[0] - t) / t);
            if (from_floor) {
                ++floor_hits;
                ASSERT_EQ(rad[0], ex < 0 ? 1.0f : 0.0f) << x << "," << y;
                ASSERT_EQ(rad[1], ex < 0 ? 0.0f : 1.0f) << x << "," << y;
            } else {
                ++wall_hits; // the black floor
                ASSERT_EQ(rad[0] + rad[1] + rad[2], 0.0f);
            }
        }
    EXPECT_GT(floor_hits, 300);
    EXPECT_GT(wall_hits, 100);
    EXPECT_LT(skipped, 10);
    EXPECT_LT(worst_dist, 2.5e-7); // fp32 storage of the distance
    std::printf("mirror: %d floor->wall, %d wall->floor, %d none, worst distance error %.1e\n",
                floor_hits, wall_hits, sky, worst_dist);

    // A glossy lobe of roughness 0 is the mirror direction.
    rt::ReflectionSettings gs;
    gs.glossy = true;
    gs.samples = 4;
    gs.roughness = 0.0;
    const auto glossy = rt::render_reflection(tracer, cam, options(w, h), gs);
    int differ = 0;
    for (size_t i = 0; i < glossy.radiance.data.size(); ++i)
        differ += glossy.radiance.data[i] != refl.radiance.data[i];
    EXPECT_LE(differ, 2) << "glossy(roughness 0) differs from the mirror in " << differ
                         << " values";
}

// P(theta_h < theta) for the GGX pdf D(h) cos(theta_h), by Simpson's rule in fp64 (not the
// closed-form inverse the tracer samples with).
double ggx_cdf(double alpha, double theta) {
    auto f = [&](double th) {
        const double c = std::cos(th), a2 = alpha * alpha;
        const double den = c * c * (a2 - 1) + 1;
        return a2 / (kPi * den * den) * c * std::sin(th) * 2 * kPi;
    };
    const int n = 20000;
    const double hstep = theta / n;
    double sum = f(0) + f(theta);
    for (int i = 1; i < n; ++i)
        sum += f(i * hstep) * (i % 2 ? 4 : 2);
    return sum * hstep / 3;
}

TEST(RayTracer, GlossyLobeFollowsTheGgxDistribution) {
    // A glossy floor under an emissive disc (radius 1, 2 m up, facing down), seen straight
    // down, so v = n and a reflected ray leaves at 2 theta_h: it hits the disc iff
    // theta_h < atan(1/2) / 2, and it is valid iff theta_h < 45 degrees.
    Builder b;
    const int floor = b.material({0, 0, 0});
    const int light = b.material({0, 0, 0}, {1, 1, 1});
    b.quad({-50, 0, 50}, {50, 0, 50}, {50, 0, -50}, {-50, 0, -50}, floor);
    scene::Mesh disc;
    disc.material = light;
    disc.positions.push_back({0, 2, 0});
    const int sides = 1024; // inscribed polygon: radius short by 1 - cos(pi/1024) = 4.7e-6
    for (int i = 0; i <= sides; ++i)
        disc.positions.push_back(
            {float(std::cos(2 * kPi * i / sides)), 2, float(std::sin(2 * kPi * i / sides))});
    for (uint32_t i = 1; i <= uint32_t(sides); ++i)
        disc.indices.insert(disc.indices.end(), {0, i, i + 1});
    b.s.meshes.push_back(disc);
    const rt::Tracer tracer(b.s);
    rt::Ray down;
    down.origin = {0, 1, 0};
    down.dir = {0, -1, 0};
    const rt::Surface s = tracer.surface(down, *tracer.intersect(down));
    const uint32_t n = 65536;
    for (double roughness : {0.2, 0.4, 0.6, 0.9}) {
        const double alpha = roughness * roughness;
        const double expected = ggx_cdf(alpha, 0.5 * std::atan(0.5)) / ggx_cdf(alpha, kPi / 4);
        rt::Rng rng(0, 0, 5, 1);
        const auto r = tracer.glossy_reflection(s, down.dir, roughness, n, {0, 0, 0}, rng);
        // Bernoulli mean of N = 65536: sigma <= 0.002; allow 4.
        EXPECT_NEAR(r.radiance.x, expected, 4 * 0.5 / std::sqrt(double(n))) << roughness;
        EXPECT_NEAR(r.hit_fraction, expected, 4 * 0.5 / std::sqrt(double(n))) << roughness;
        // The share of valid rays: P(theta_h < 45 deg), also from the quadrature.
        EXPECT_NEAR(double(r.valid) / n, ggx_cdf(alpha, kPi / 4), 4 * 0.5 / std::sqrt(double(n)))
            << roughness;
        std::printf("glossy roughness %.1f: radiance %.4f (GGX %.4f), valid %.4f (GGX %.4f)\n",
                    roughness, r.radiance.x, expected, double(r.valid) / n,
                    ggx_cdf(alpha, kPi / 4));
    }
}

// ---- depth of field --------------------------------------------------------------------

// Boxes, a sphere and a floor under a sun and an ambient term: shading that varies.
Builder shaded_scene() {
    Builder b;
    b.s.ambient = {0.05f, 0.05f, 0.06f};
    scene::Light sun;
    sun.direction = {-0.3f, -1.0f, -0.5f};
    sun.intensity = 3.0f;
    b.s.lights.push_back(sun);
    scene::Light point;
    point.type = scene::Light::Type::Point;
    point.position = {1, 2, -2};
    point.intensity = 4;
    point.color = {1, 0.5f, 0.2f};
    b.s.lights.push_back(point);
    const int floor = b.material({0.6f, 0.6f, 0.6f});
    const int red = b.material({0.8f, 0.1f, 0.1f}, {0, 0, 0}, 0.2f);
    const int lamp = b.material({0.1f, 0.1f, 0.1f}, {4, 3, 2});
    b.quad({-20, 0, 20}, {20, 0, 20}, {20, 0, -20}, {-20, 0, -20}, floor);
    b.box({-1.5f, 0, -4}, {-0.5f, 1, -3}, red);
    b.box({0.5f, 0, -6}, {1.2f, 2, -5}, floor);
    b.sphere({0.3f, 0.5f, -2.5f}, 0.5f, 48, 24, red);
    b.sphere({-0.4f, 1.6f, -5}, 0.3f, 24, 12, lamp);
    return b;
}

TEST(RayTracer, ThinLensWithAHugeFStopIsThePinholeImage) {
    const Builder b = shaded_scene();
    const rt::Tracer tracer(b.s);
    scene::Camera cam = look_at({0, 1.2, 1}, {0, 0.5, -4});
    cam.focal_length_mm = 50;
    cam.focus_distance_m = 3;
    cam.f_stop = 1e9f; // aperture 5e-11 m
    const uint32_t w = 48, h = 40;
    const auto pin = rt::render_primary(tracer, cam, options(w, h));
    rt::ThinLensSettings lens;
    lens.samples = 9;
    const Image thin = rt::render_thin_lens(tracer, cam, options(w, h), lens);
    double worst = 0;
    int lit = 0;
    for (size_t i = 0; i < thin.data.size(); ++i) {
        worst = std::max(worst, double(std::fabs(thin.data[i] - pin.color.data[i])));
        lit += pin.color.data[i] > 0.01f;
    }
    EXPECT_GT(lit, 1000);
    // Lens offsets of 1e-11 m move the hits by ~1e-11 m: only fp32 rounding of the mean of 9
    // samples can remain (radiances below 5: 9 * 2^-24 * 5 < 3e-6; measured 0).
    EXPECT_LT(worst, 3e-6) << worst;
    std::printf("thin lens at f/1e9 against the pinhole: worst difference %.2e\n", worst);

    // Missing lens values are a clear error.
    cam.f_stop.reset();
    EXPECT_THROW(rt::render_thin_lens(tracer, cam, options(4, 4), lens), std::invalid_argument);
}

TEST(RayTracer, ThinLensBlurOfAnEdgeMatchesTheCircleOfConfusion) {
    // A plane at depth 2, emissive (1) for x < 0 and black for x > 0, focus at 1 m: each
    // pixel sees the plane through a disc of the CoC's diameter around its pinhole point, so
    // its value is the share of that disc left of the edge.
    Builder b;
    const int white = b.material({0, 0, 0}, {1, 1, 1});
    const int black = b.material({0, 0, 0});
    b.quad({-5, -5, -2}, {0, -5, -2}, {0, 5, -2}, {-5, 5, -2}, white);
    b.quad({0, -5, -2}, {5, -5, -2}, {5, 5, -2}, {0, 5, -2}, black);
    const rt::Tracer tracer(b.s);
    scene::Camera cam;
    const uint32_t w = 64, h = 4;
    cam.yfov = float(2 * std::atan(0.1 / 16)); // tan(xfov / 2) = 0.1 at aspect 16
    rt::ThinLensSettings lens;
    lens.samples = 1024;
    lens.focal_length_mm = 50;
    lens.f_stop = 1.4;
    lens.focus_distance_m = 1;
    const Image img = rt::render_thin_lens(tracer, cam, options(w, h), lens);
    const rt::CameraModel model(cam, w, h);
    const rt::ThinLens resolved = rt::resolve_lens(cam, lens);
    const double coc = rt::coc_diameter_px(resolved, model, 2.0);
    // By hand: aperture 50 mm / 1.4 = 35.7 mm; |1/1 - 1/2| = 0.5; 320 px per unit tangent
    // (to the fp32 rounding of yfov).
    EXPECT_NEAR(coc / (0.05 / 1.4 * 0.5 * 320), 1.0, 1e-6);
    double worst = 0;
    int partial = 0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const double a = (32.0 - (x + 0.5)) / (0.5 * coc); // edge offset in disc radii
            const double expected = a >= 1    ? 1
                                    : a <= -1 ? 0
                                              : 1 - (std::acos(a) - a * std::sqrt(1 - a * a)) / kPi;
            partial += expected > 0 && expected < 1;
            worst = std::max(worst, std::fabs(img.at(x, y)[0] - expected));
        }
    EXPECT_GE(partial, 4 * 4);
    // 1024 stratified lens samples: only the ~2 sqrt(1024) strata the edge cuts carry
    // variance, sigma ~ sqrt(64 / 4) / 1024 = 0.004 (measured 0.0044); allow 0.02. A lens
    // only 10% too wide already misses by 0.03.
    EXPECT_LT(worst, 0.02) << worst;
    std::printf("thin lens: CoC %.3f px, worst profile error %.4f over %d blurred pixels\n", coc,
                worst, partial);
}

// ---- supersampling ---------------------------------------------------------------------

// Area of the unit pixel square [x, x+1] x [y, y+1] where a x' + b y' < c (exact, by
// clipping the square against the half-plane).
double coverage(double x, double y, double a, double bb, double c) {
    std::vector<std::array<double, 2>> poly = {{x, y}, {x + 1, y}, {x + 1, y + 1}, {x, y + 1}};
    std::vector<std::array<double, 2>> out;
    for (size_t i = 0; i < poly.size(); ++i) {
        const auto p = poly[i], q = poly[(i + 1) % poly.size()];
        const double fp = a * p[0] + bb * p[1] - c, fq = a * q[0] + bb * q[1] - c;
        if (fp < 0) out.push_back(p);
        if ((fp < 0) != (fq < 0)) {
            const double t = fp / (fp - fq);
            out.push_back({p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])});
        }
    }
    double area = 0;
    for (size_t i = 0; i < out.size(); ++i) {
        const auto p = out[i], q = out[(i + 1) % out.size()];
        area += p[0] * q[1] - q[0] * p[1];
    }
    return std::fabs(area) / 2;
}

TEST(RayTracer, SupersampledCoverageOfAnEdgeIsWithinTheSampleSpacing) {
    // An emissive half-plane, at depth 1, left of the line x = 0.1 + 0.15 y (a slanted
    // near-vertical edge), and a second one below a near-horizontal edge.
    for (int horizontal = 0; horizontal < 2; ++horizontal) {
        Builder b;
        const int white = b.material({0, 0, 0}, {1, 1, 1});
        const float k = 0.15f, c0 = 0.013f;
        if (!horizontal)
            b.quad({-5, -5, -1}, {c0 - 5 * k, -5, -1}, {c0 + 5 * k, 5, -1}, {-5, 5, -1}, white);
        else
            b.quad({-5, -5, -1}, {5, -5, -1}, {5, c0 + 5 * k, -1}, {-5, c0 - 5 * k, -1}, white);
        const rt::Tracer tracer(b.s);
        scene::Camera cam;
        cam.yfov = float(2 * std::atan(0.16));
        const uint32_t w = 32, h = 32;
        const Image ss = rt::render_supersampled(tracer, cam, options(w, h));
        const auto pin = rt::render_primary(tracer, cam, options(w, h));
        // Image coordinates: x_img = (X / 0.16 + 1) * 16, y_img = (1 - Y / 0.16) * 16 at
        // depth 1; the edge X = c0 + k Y (or Y = c0 + k X) becomes a x_img + b y_img = c.
        const double s = 16 / 0.16;
        double a, bb, c;
        if (!horizontal) { // X < c0 + k Y  <=>  (x - 16)/s < c0 + k (16 - y)/s
            a = 1, bb = k, c = 16 + c0 * s + k * 16;
        } else { // Y < c0 + k X  <=>  (16 - y)/s < c0 + k (x - 16)/s
            a = -k, bb = -1, c = c0 * s - 16 - 16 * k;
        }
        double worst = 0, worst_pinhole = 0, sum = 0;
        int edge = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const double exact = coverage(x, y, a, bb, c);
                if (exact > 0 && exact < 1) ++edge;
                const double err = ss.at(x, y)[3] - exact;
                EXPECT_EQ(ss.at(x, y)[0], ss.at(x, y)[3]); // radiance 1 where covered
                worst = std::max(worst, std::fabs(err));
                sum += err;
                worst_pinhole = std::max(worst_pinhole, std::fabs(pin.color.at(x, y)[0] - exact));
            }
        EXPECT_GE(edge, 32);
        // 16 samples with distinct x and distinct y (spacing 1/16). A regular 4x4 grid has
        // only 5 coverage levels for such edges (errors up to 1/8), one sample up to 1/2;
        // the sheared grid measures 0.054 here: allow 0.07, below the regular grid's 1/8.
        // The mean over the edge pixels stays near 0 (the box filter is unbiased).
        EXPECT_LT(worst, 0.07) << worst;
        EXPECT_LT(std::fabs(sum / edge), 0.02) << sum / edge;
        EXPECT_GT(worst_pinhole, 0.3); // one sample per pixel: the aliasing it corrects
        std::printf("supersampled %s edge: worst coverage error %.4f, mean %.4f (pinhole %.3f)\n",
                    horizontal ? "horizontal" : "vertical", worst, sum / edge, worst_pinhole);
    }
}

// ---- determinism, bad input, timing ----------------------------------------------------

bool same(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && a.channels == b.channels &&
           std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0;
}

TEST(RayTracer, ResultsDoNotDependOnTheThreadCount) {
    const Builder b = shaded_scene();
    const rt::Tracer tracer(b.s);
    scene::Camera cam = look_at({0, 1.2, 1}, {0, 0.5, -4});
    cam.focal_length_mm = 50;
    cam.f_stop = 2;
    cam.focus_distance_m = 3;
    rt::RenderOptions one = options(37, 29, 1), two = options(37, 29, 2);
    two.tile_px = 7; // a different tiling too
    rt::AoSettings ao;
    ao.samples = 16;
    rt::ReflectionSettings gl;
    gl.glossy = true;
    gl.samples = 8;
    rt::ThinLensSettings lens;
    lens.samples = 8;
    const auto p1 = rt::render_primary(tracer, cam, one), p2 = rt::render_primary(tracer, cam, two);
    EXPECT_TRUE(same(p1.depth, p2.depth));
    EXPECT_TRUE(same(p1.normal, p2.normal));
    EXPECT_TRUE(same(p1.color, p2.color));
    EXPECT_TRUE(same(p1.position, p2.position));
    EXPECT_TRUE(same(p1.material, p2.material));
    const Image ao1 = rt::render_ao(tracer, cam, one, ao);
    EXPECT_TRUE(same(ao1, rt::render_ao(tracer, cam, two, ao)));
    const auto g1 = rt::render_reflection(tracer, cam, one, gl);
    const auto g2 = rt::render_reflection(tracer, cam, two, gl);
    EXPECT_TRUE(same(g1.radiance, g2.radiance));
    EXPECT_TRUE(same(g1.distance, g2.distance));
    EXPECT_TRUE(same(rt::render_thin_lens(tracer, cam, one, lens),
                     rt::render_thin_lens(tracer, cam, two, lens)));
    EXPECT_TRUE(
        same(rt::render_supersampled(tracer, cam, one), rt::render_supersampled(tracer, cam, two)));
    // The seed does matter (a check that could fail).
    one.seed = 2;
    EXPECT_FALSE(same(ao1, rt::render_ao(tracer, cam, one, ao)));
}

TEST(RayTracer, BadInputIsAClearError) {
    auto message = [](const scene::Scene& s) {
        try {
            rt::Tracer t(s);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    Builder b;
    const int m = b.material({1, 1, 1});
    b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, m);
    b.s.meshes[0].name = "floor";
    scene::Scene s = b.s;
    s.meshes[0].indices[4] = 9;
    EXPECT_NE(message(s).find("('floor') index 4 = 9 is out of range"), std::string::npos)
        << message(s);
    s = b.s;
    s.meshes[0].positions[2][1] = std::nanf("");
    EXPECT_NE(message(s).find("position 2 is not finite"), std::string::npos) << message(s);
    s = b.s;
    s.meshes[0].material = 3;
    EXPECT_NE(message(s).find("material 3 is out of range"), std::string::npos) << message(s);
    s = b.s;
    s.materials[0].base_color_texture.texture = 0;
    EXPECT_NE(message(s).find("base_color_texture 0 is out of range"), std::string::npos)
        << message(s);

    const rt::Tracer tracer(b.s);
    scene::Camera cam;
    EXPECT_THROW(rt::render_primary(tracer, cam, options(0, 4)), std::invalid_argument);
    rt::AoSettings ao;
    ao.samples = 0;
    EXPECT_THROW(rt::render_ao(tracer, cam, options(4, 4), ao), std::invalid_argument);
    ao.samples = 4;
    ao.radius_m = -1;
    EXPECT_THROW(rt::render_ao(tracer, cam, options(4, 4), ao), std::invalid_argument);
    cam.yfov = 0;
    EXPECT_THROW(rt::render_primary(tracer, cam, options(4, 4)), std::invalid_argument);
    cam = scene::Camera{};
    cam.world_from_camera[4] = 0.5f; // a sheared frame
    EXPECT_THROW(rt::render_primary(tracer, cam, options(4, 4)), std::invalid_argument);
}

TEST(RayTracer, TimingOfA128AoRender) {
    const Builder b = shaded_scene();
    const rt::Tracer tracer(b.s);
    const scene::Camera cam = look_at({0, 1.2, 1}, {0, 0.5, -4});
    rt::AoSettings ao;
    ao.samples = 64;
    ao.radius_m = 1.0;
    for (unsigned threads : {1u, 2u}) {
        // Wall time and process CPU time: on a shared machine the two tell contention apart.
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        const Image img = rt::render_ao(tracer, cam, options(128, 128, threads), ao);
        const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        double mean = 0;
        for (float v : img.data)
            mean += v;
        std::printf("AO 128x128, %u samples, %zu triangles, %u thread(s): %.0f ms wall, %.0f ms "
                    "CPU (%.2f M AO rays per CPU second), mean AO %.3f\n",
                    ao.samples, tracer.triangle_count(), threads, s * 1e3, cpu * 1e3,
                    128.0 * 128 * ao.samples / cpu * 1e-6, mean / img.data.size());
        EXPECT_LT(mean / img.data.size(), 1.0); // something is occluded
    }
}

} // namespace
} // namespace ag
