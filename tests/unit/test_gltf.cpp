// glTF scenes: the camera conventions (camera_math.h) every consumer relies on, the node
// hierarchy, meshes in every index form, materials and textures, cameras and lights, the
// defaults, .glb round trips, and every kind of bad input as a clear ag::Error.
#include "engine/base/error.h"
#include "engine/io/image.h"
#include "engine/io/png.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/gltf.h"
#include "support/input_error.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace ag;
using namespace ag::scene;
using nlohmann::json;

namespace {

const float kPi = std::numbers::pi_v<float>;

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

using test::input_error;

std::string base64(const std::vector<uint8_t>& b) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string s;
    for (size_t i = 0; i < b.size(); i += 3) {
        const uint32_t v = uint32_t(b[i]) << 16 | (i + 1 < b.size() ? uint32_t(b[i + 1]) << 8 : 0) |
                           (i + 2 < b.size() ? uint32_t(b[i + 2]) : 0);
        s += k[v >> 18 & 63];
        s += k[v >> 12 & 63];
        s += i + 1 < b.size() ? k[v >> 6 & 63] : '=';
        s += i + 2 < b.size() ? k[v & 63] : '=';
    }
    return s;
}

// A glTF document under construction: JSON plus one binary buffer, written either as a
// .gltf with the buffer embedded as a data URI or as a .glb.
struct Doc {
    json j = json::parse(R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
                             "nodes": [{"mesh": 0}], "bufferViews": [], "accessors": []})");
    std::vector<uint8_t> bin;

    template <class T> int view(const std::vector<T>& data) {
        while (bin.size() % 4)
            bin.push_back(0);
        const size_t at = bin.size();
        bin.resize(at + data.size() * sizeof(T));
        std::memcpy(bin.data() + at, data.data(), data.size() * sizeof(T));
        j["bufferViews"].push_back(
            {{"buffer", 0}, {"byteOffset", at}, {"byteLength", data.size() * sizeof(T)}});
        return int(j["bufferViews"].size() - 1);
    }
    template <class T>
    int accessor(const std::vector<T>& data, int component_type, const char* type, int comps) {
        const int v = view(data);
        j["accessors"].push_back({{"bufferView", v},
                                  {"componentType", component_type},
                                  {"count", data.size() / size_t(comps)},
                                  {"type", type}});
        return int(j["accessors"].size() - 1);
    }
    int positions(const std::vector<float>& p) { return accessor(p, 5126, "VEC3", 3); }
    int normals(const std::vector<float>& n) { return accessor(n, 5126, "VEC3", 3); }
    int indices_u8(const std::vector<uint8_t>& i) { return accessor(i, 5121, "SCALAR", 1); }
    int indices_u16(const std::vector<uint16_t>& i) { return accessor(i, 5123, "SCALAR", 1); }
    int indices_u32(const std::vector<uint32_t>& i) { return accessor(i, 5125, "SCALAR", 1); }

    // Mesh 0 with one primitive.
    json& primitive(int pos, int idx = -1, int nrm = -1) {
        json p = {{"attributes", {{"POSITION", pos}}}};
        if (idx >= 0) p["indices"] = idx;
        if (nrm >= 0) p["attributes"]["NORMAL"] = nrm;
        j["meshes"] = json::array({{{"primitives", json::array({p})}}});
        return j["meshes"][0]["primitives"][0];
    }

    // Buffer 0 as the document's own (a test may have set "buffers" itself).
    json with_buffer(const std::string& uri) const {
        json out = j;
        if (out.contains("buffers")) return out;
        out["buffers"] = json::array({{{"byteLength", bin.size()}}});
        if (!uri.empty()) out["buffers"][0]["uri"] = uri;
        return out;
    }
    std::string gltf() const {
        return with_buffer("data:application/octet-stream;base64," + base64(bin)).dump(1);
    }
    std::vector<uint8_t> glb() const {
        std::string js = with_buffer("").dump();
        while (js.size() % 4)
            js += ' ';
        std::vector<uint8_t> b = bin;
        while (b.size() % 4)
            b.push_back(0);
        std::vector<uint8_t> out;
        auto u32 = [&](uint32_t v) {
            for (int k = 0; k < 4; ++k)
                out.push_back(uint8_t(v >> (8 * k)));
        };
        for (char c : std::string("glTF")) // (a push_back loop: GCC 12 misreads insert here)
            out.push_back(uint8_t(c));
        u32(2);
        u32(uint32_t(12 + 8 + js.size() + 8 + b.size()));
        u32(uint32_t(js.size()));
        u32(0x4E4F534Au); // JSON
        out.insert(out.end(), js.begin(), js.end());
        u32(uint32_t(b.size()));
        u32(0x004E4942u); // BIN
        out.insert(out.end(), b.begin(), b.end());
        return out;
    }
};

// The unit square in the XY plane at z = 0, counter-clockwise seen from +Z.
const std::vector<float> kQuad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
const std::vector<float> kQuadNormals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};

Doc quad_doc() {
    Doc d;
    const int pos = d.positions(kQuad);
    d.primitive(pos, d.indices_u16({0, 1, 2, 0, 2, 3}), d.normals(kQuadNormals));
    return d;
}

class Gltf : public test::ScratchDir {
  protected:
    Scene load(const Doc& d, const std::string& name = "scene.gltf") const {
        return load_gltf(write(name, d.gltf()));
    }
    std::string load_error(const Doc& d, const std::string& name = "scene.gltf") const {
        const std::string path = write(name, d.gltf());
        const std::string msg = input_error([&] { load_gltf(path); });
        EXPECT_TRUE(contains(msg, path)) << "the message must name the file: " << msg;
        return msg;
    }
};

void expect_near3(const Vec3& got, const Vec3& want, float tol, const std::string& what) {
    for (size_t c = 0; c < 3; ++c)
        EXPECT_NEAR(got[c], want[c], tol) << what << " component " << c;
}

// The rotation about unit axis by angle as a glTF quaternion (x, y, z, w).
json quaternion(const Vec3& axis, float angle) {
    const float s = std::sin(0.5f * angle);
    return {axis[0] * s, axis[1] * s, axis[2] * s, std::cos(0.5f * angle)};
}

// Tolerances: positions and directions go through fp32 matrix products of O(1) to O(10)
// values, a few ulps (1e-7 relative) each; 1e-5 absolute leaves room and still catches any
// wrong sign, axis or order, which are O(1) errors.
constexpr float kTol = 1e-5f;

// ---- camera_math.h ------------------------------------------------------------------------

TEST(CameraMath, ObjectAtMinusZIsInFrontAndCentred) {
    Camera cam; // identity pose: at the origin, looking down -Z
    cam.yfov = 0.9f;
    const Projected p = project(cam, 320, 180, {0, 0, -5});
    EXPECT_TRUE(p.in_front());
    EXPECT_TRUE(p.inside(320, 180));
    EXPECT_NEAR(p.x_px, 160.0f, 1e-3f);
    EXPECT_NEAR(p.y_px, 90.0f, 1e-3f);
    EXPECT_NEAR(p.depth_m, 5.0f, kTol);
    EXPECT_FALSE(project(cam, 320, 180, {0, 0, 5}).in_front()) << "behind the camera";
}

TEST(CameraMath, YfovAndAspectSpanTheImageEdges) {
    // A point on the upper edge of the vertical field of view lands on the top row (y
    // down), one on the right edge of the horizontal field (tan(h/2) = aspect tan(v/2)) on
    // the right column: yfov and aspect are honoured, and +Y is up in the image.
    Camera cam;
    cam.yfov = 0.7f;
    const float d = 4.0f, t = std::tan(0.35f);
    Projected top = project(cam, 400, 100, {0, d * t, -d});
    EXPECT_NEAR(top.y_px, 0.0f, 1e-3f);
    EXPECT_NEAR(top.x_px, 200.0f, 1e-3f);
    Projected right = project(cam, 400, 100, {d * t * 4.0f, 0, -d});
    EXPECT_NEAR(right.x_px, 400.0f, 1e-2f);
    // The camera's own aspect, when set, overrides the image's.
    cam.aspect = 2.0f;
    right = project(cam, 400, 100, {d * t * 2.0f, 0, -d});
    EXPECT_NEAR(right.x_px, 400.0f, 1e-2f);
    EXPECT_FLOAT_EQ(aspect_for(cam, 400, 100), 2.0f);
    cam.aspect = 0;
    EXPECT_FLOAT_EQ(aspect_for(cam, 400, 100), 4.0f);
}

TEST(CameraMath, DepthMapsNearToZeroFarToOneAndBack) {
    Camera cam;
    cam.znear = 0.25f;
    for (bool infinite : {false, true}) {
        if (infinite)
            cam.zfar.reset();
        else
            cam.zfar = 40.0f;
        EXPECT_NEAR(project(cam, 64, 64, {0, 0, -0.25f}).z_ndc, 0.0f, 1e-6f);
        if (!infinite) {
            EXPECT_NEAR(project(cam, 64, 64, {0, 0, -40.0f}).z_ndc, 1.0f, 1e-6f);
        }
        float last = -1;
        for (float d : {0.3f, 1.0f, 3.0f, 10.0f, 39.0f}) {
            const Projected p = project(cam, 64, 64, {0.1f, -0.2f, -d});
            EXPECT_GT(p.z_ndc, last) << "depth must grow with distance";
            last = p.z_ndc;
            // fp32 z_ndc near 1 has a spacing of 6e-8; the relative depth error is that
            // times d / znear, below 1e-5 for d < 40 m (1e-4 is the bound checked).
            EXPECT_NEAR(view_depth_from_ndc(cam, p.z_ndc), d, 1e-4f * d)
                << (infinite ? "infinite" : "finite") << " far, d = " << d;
        }
        if (infinite) {
            EXPECT_TRUE(std::isinf(view_depth_from_ndc(cam, 1.0f)));
        }
    }
}

TEST(CameraMath, RaysAndProjectionAgreeUnderAnyPose) {
    Camera cam;
    cam.yfov = 1.1f;
    Mat4 pose = identity();
    // A rotation about a tilted axis plus a translation.
    const Vec3 axis = normalize(Vec3{0.3f, 1.0f, -0.2f});
    const float a = 0.8f, c = std::cos(a), s = std::sin(a), k = 1 - c;
    const float r[3][3] = {{c + axis[0] * axis[0] * k, axis[0] * axis[1] * k - axis[2] * s,
                            axis[0] * axis[2] * k + axis[1] * s},
                           {axis[1] * axis[0] * k + axis[2] * s, c + axis[1] * axis[1] * k,
                            axis[1] * axis[2] * k - axis[0] * s},
                           {axis[2] * axis[0] * k - axis[1] * s,
                            axis[2] * axis[1] * k + axis[0] * s, c + axis[2] * axis[2] * k}};
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col)
            element(pose, row, col) = r[row][col];
    pose[12] = 1.5f, pose[13] = -2.0f, pose[14] = 7.0f;
    cam.world_from_camera = pose;

    // view_from_world really is the inverse.
    const Mat4 id = mul(view_from_world(cam), cam.world_from_camera);
    for (int i = 0; i < 16; ++i)
        EXPECT_NEAR(id[size_t(i)], identity()[size_t(i)], kTol) << i;

    // A point along the ray through a pixel centre projects back onto that pixel.
    const uint32_t w = 300, h = 200;
    for (float px : {0.5f, 77.5f, 299.5f})
        for (float py : {0.5f, 101.5f, 199.5f}) {
            const auto ndc = ndc_from_pixel(px, py, w, h);
            const Ray ray = camera_ray(cam, aspect_for(cam, w, h), ndc[0], ndc[1]);
            EXPECT_NEAR(length(ray.direction), 1.0f, kTol);
            const Vec3 p{ray.origin[0] + 6 * ray.direction[0], ray.origin[1] + 6 * ray.direction[1],
                         ray.origin[2] + 6 * ray.direction[2]};
            const Projected q = project(cam, w, h, p);
            EXPECT_TRUE(q.in_front());
            // fp32 through two matrix products at coordinates ~10: ~1e-6 relative, i.e.
            // ~1e-4 px at 300 px; 1e-2 px is far below any convention error (>= 0.5 px).
            EXPECT_NEAR(q.x_px, px, 1e-2f);
            EXPECT_NEAR(q.y_px, py, 1e-2f);
        }
}

TEST(CameraMath, CounterClockwiseFrontFacesStayCounterClockwiseOnScreen) {
    // Vulkan's front-face rule (spec 28.7.1): a = -1/2 sum(x_i y_{i+1} - x_{i+1} y_i) in
    // framebuffer coordinates; VK_FRONT_FACE_COUNTER_CLOCKWISE means a > 0 is front. A
    // triangle facing the camera, counter-clockwise seen from it (glTF's front), must give
    // a > 0 through our projection; the same triangle seen from behind, a < 0.
    Camera cam;
    const Vec3 tri[3] = {{-1, -1, -5}, {1, -1, -5}, {0, 1, -5}}; // normal +Z, towards the camera
    auto area = [&](const Camera& c) {
        float x[3], y[3];
        for (int i = 0; i < 3; ++i) {
            const Projected p = project(c, 100, 100, tri[i]);
            x[i] = p.x_px, y[i] = p.y_px;
        }
        float s = 0;
        for (int i = 0; i < 3; ++i)
            s += x[i] * y[(i + 1) % 3] - x[(i + 1) % 3] * y[i];
        return -0.5f * s;
    };
    EXPECT_GT(area(cam), 0.0f);
    // Behind the triangle, looking back at it (rotated 180 degrees about Y).
    Camera back;
    back.world_from_camera = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, -10, 1};
    EXPECT_GT(project(back, 100, 100, {0, 0, -5}).depth_m, 0.0f);
    EXPECT_LT(area(back), 0.0f);
}

TEST(CameraMath, FocalLengthAndFieldOfViewInvert) {
    // A 50 mm lens on a 24 mm high sensor: 2 atan(12 / 50) = 0.47109 rad (27.0 degrees).
    EXPECT_NEAR(yfov_from_focal_length(50, 24), 0.4710899f, 1e-6f);
    EXPECT_NEAR(focal_length_from_yfov(0.4710899f, 24), 50.0f, 1e-4f);
}

// ---- glTF: cameras and conventions ----------------------------------------------------------

TEST_F(Gltf, CameraNodeLooksDownMinusZAndSeesTheObject) {
    Doc d = quad_doc();
    // The quad sits at z = 0 in front of a camera 5 m back along +Z in its default
    // orientation; a second camera further down the node list must not win.
    d.j["scenes"][0]["nodes"] = {0, 1, 2};
    d.j["nodes"].push_back({{"camera", 0}, {"translation", {0.5, 0.5, 5}}});
    d.j["nodes"].push_back({{"camera", 1}, {"translation", {0, 0, -50}}});
    d.j["cameras"] = {
        {{"type", "perspective"},
         {"perspective", {{"yfov", 0.5}, {"aspectRatio", 2.0}, {"znear", 0.1}}}},
        {{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 1}, {"zfar", 9}}}}};
    const Scene s = load(d);
    EXPECT_FLOAT_EQ(s.camera.yfov, 0.5f);
    EXPECT_FLOAT_EQ(s.camera.aspect, 2.0f);
    EXPECT_FLOAT_EQ(s.camera.znear, 0.1f);
    EXPECT_FALSE(s.camera.zfar.has_value()) << "no zfar: infinite";
    const Projected c = project(s.camera, 200, 100, {0.5f, 0.5f, 0});
    EXPECT_TRUE(c.inside(200, 100));
    EXPECT_NEAR(c.x_px, 100.0f, 1e-3f);
    EXPECT_NEAR(c.y_px, 50.0f, 1e-3f);
    EXPECT_NEAR(c.depth_m, 5.0f, kTol);
    // yfov honoured: a point 5 m ahead on the upper edge of the field lands on row 0.
    const Projected top = project(s.camera, 200, 100, {0.5f, 0.5f + 5 * std::tan(0.25f), 0});
    EXPECT_NEAR(top.y_px, 0.0f, 1e-3f);
    // Corner (1, 1, 0) is up and to the right of the centre: right and up in the image.
    const Projected corner = project(s.camera, 200, 100, {1, 1, 0});
    EXPECT_GT(corner.x_px, c.x_px);
    EXPECT_LT(corner.y_px, c.y_px);
}

TEST_F(Gltf, RotatedCameraNodeAndScaleIgnored) {
    // A camera turned 90 degrees left (about +Y) looks down world -X; scale on its node is
    // dropped (the pose stays rigid) and a finite zfar is kept.
    Doc d = quad_doc();
    d.j["scenes"][0]["nodes"] = {0, 1};
    d.j["nodes"].push_back({{"camera", 0},
                            {"translation", {5, 0.5, -0.5}},
                            {"rotation", quaternion({0, 1, 0}, kPi / 2)},
                            {"scale", {3, 3, 3}}});
    d.j["nodes"][0]["rotation"] = quaternion({0, 1, 0}, kPi / 2); // the quad faces +X now
    d.j["cameras"] = {
        {{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.5}, {"zfar", 100}}}}};
    const Scene s = load(d);
    ASSERT_TRUE(s.camera.zfar.has_value());
    EXPECT_FLOAT_EQ(*s.camera.zfar, 100.0f);
    const Mat4& m = s.camera.world_from_camera;
    expect_near3({m[8], m[9], m[10]}, {1, 0, 0}, kTol, "camera +Z (backwards) is world +X");
    expect_near3({m[4], m[5], m[6]}, {0, 1, 0}, kTol, "camera up");
    expect_near3({m[12], m[13], m[14]}, {5, 0.5f, -0.5f}, kTol, "camera position");
    // The quad's centre, rotated to (0, 0.5, -0.5), is straight ahead at 5 m.
    const Projected p = project(s.camera, 64, 64, {0, 0.5f, -0.5f});
    EXPECT_NEAR(p.depth_m, 5.0f, kTol);
    EXPECT_NEAR(p.x_px, 32.0f, 1e-3f);
    EXPECT_FALSE(project(s.camera, 64, 64, {10, 0, 0}).in_front());
}

TEST_F(Gltf, DefaultCameraFramesTheBoundingBoxLookingDownMinusZ) {
    Doc d;
    // A box-shaped cloud of triangles away from the origin.
    std::vector<float> p;
    const float lo[3] = {3, -1, -20}, hi[3] = {7, 2, -12};
    for (int i = 0; i < 8; ++i)
        for (int k : {0, 1, 2})
            for (int c = 0; c < 3; ++c)
                p.push_back(((i + k) >> c & 1) ? hi[c] : lo[c]);
    d.primitive(d.positions(p));
    const Scene s = load(d);
    const Mat4& m = s.camera.world_from_camera;
    expect_near3({m[8], m[9], m[10]}, {0, 0, 1}, kTol, "default camera looks down -Z");
    ASSERT_EQ(s.lights.size(), 1u) << "a default light";
    EXPECT_EQ(s.lights[0].type, Light::Type::Directional);
    EXPECT_GT(s.lights[0].intensity, 0.0f);
    EXPECT_LT(s.lights[0].direction[1], 0.0f) << "it shines downwards";
    EXPECT_LT(s.lights[0].direction[2], 0.0f) << "and away from the camera, onto the scene";
    for (auto [w, h] : {std::pair{320u, 180u}, std::pair{100u, 100u}})
        for (int i = 0; i < 8; ++i) {
            const Vec3 corner{(i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1],
                              (i & 4) ? hi[2] : lo[2]};
            const Projected q = project(s.camera, w, h, corner);
            EXPECT_TRUE(q.inside(w, h)) << "corner " << i << " at " << w << "x" << h;
            EXPECT_GT(q.depth_m, s.camera.znear);
            ASSERT_TRUE(s.camera.zfar.has_value());
            EXPECT_LT(q.depth_m, *s.camera.zfar);
        }
    const Projected centre = project(s.camera, 320, 180, {5, 0.5f, -16});
    EXPECT_NEAR(centre.x_px, 160.0f, 1e-2f);
    EXPECT_NEAR(centre.y_px, 90.0f, 1e-2f);
    EXPECT_FALSE(s.warnings.empty()) << "the defaults are reported";
}

// ---- glTF: hierarchy ------------------------------------------------------------------------

TEST_F(Gltf, ChildUnderRotatedParentLandsWhereExpected) {
    // parent: rotate +90 degrees about Y, then translate (10, 0, 0); child: translate
    // (0, 0, -2). R_y(90) takes +Z to +X, so the child's origin is (10, 0, 0) + (-2, 0, 0)
    // and its +Z normal becomes +X.
    Doc d = quad_doc();
    d.j["nodes"] = {{{"translation", {10, 0, 0}},
                     {"rotation", quaternion({0, 1, 0}, kPi / 2)},
                     {"children", {1}}},
                    {{"translation", {0, 0, -2}}, {"mesh", 0}}};
    const Scene s = load(d);
    ASSERT_EQ(s.meshes.size(), 1u);
    const Mesh& m = s.meshes[0];
    ASSERT_EQ(m.positions.size(), 4u);
    expect_near3(m.positions[0], {8, 0, 0}, kTol, "local (0,0,0)");
    expect_near3(m.positions[1], {8, 0, -1}, kTol, "local (1,0,0) -> R_y(90) (0,0,-1)");
    expect_near3(m.positions[2], {8, 1, -1}, kTol, "local (1,1,0)");
    for (const Vec3& n : m.normals)
        expect_near3(n, {1, 0, 0}, kTol, "normal");

    // The same parent as a matrix gives the same world positions.
    d.j["nodes"][0].erase("translation");
    d.j["nodes"][0].erase("rotation");
    d.j["nodes"][0]["matrix"] = {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 10, 0, 0, 1};
    const Scene s2 = load(d, "matrix.gltf");
    for (size_t i = 0; i < 4; ++i)
        expect_near3(s2.meshes[0].positions[i], m.positions[i], kTol, "matrix form");
}

TEST_F(Gltf, NormalsUseTheInverseTransposeAndMirrorsKeepFrontFaces) {
    // A triangle in the plane x + y = 1 with its normal (1, 1, 0)/sqrt2. Under scale
    // (2, 1, 1) the plane becomes x/2 + y = 1, normal (1/2, 1, 0)/|.| — not the scaled
    // normal (2, 1, 0)/|.| that transforming by M itself would give.
    Doc d;
    const float r = 1 / std::sqrt(2.0f);
    d.primitive(d.positions({1, 0, 0, 0, 1, 0, 1, 0, 1}), -1,
                d.normals({r, r, 0, r, r, 0, r, r, 0}));
    d.j["nodes"][0]["scale"] = {2, 1, 1};
    Scene s = load(d);
    const Vec3 want = normalize(Vec3{0.5f, 1, 0});
    for (const Vec3& n : s.meshes[0].normals)
        expect_near3(n, want, kTol, "inverse-transpose normal");

    // Mirrored (scale -1 on X): normals flip with the geometry and the winding is swapped
    // so that the geometric normal of the front face still agrees with them.
    d.j["nodes"][0]["scale"] = {-1, 1, 1};
    s = load(d, "mirror.gltf");
    const Mesh& m = s.meshes[0];
    expect_near3(m.normals[0], {-r, r, 0}, kTol, "mirrored normal");
    const Vec3 &p0 = m.positions[m.indices[0]], &p1 = m.positions[m.indices[1]],
               &p2 = m.positions[m.indices[2]];
    const Vec3 face = cross(Vec3{p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]},
                            Vec3{p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]});
    EXPECT_GT(dot(face, m.normals[0]), 0.0f) << "counter-clockwise front face after a mirror";
}

// ---- glTF: meshes ---------------------------------------------------------------------------

TEST_F(Gltf, ZeroNormalsInTheFileAreReplacedByFaceNormals) {
    // Vertex 1's normal is zero (broken exporters write these): it gets the normal of the
    // faces around it, +Z for this counter-clockwise quad; the others keep theirs.
    Doc d;
    const int pos = d.positions(kQuad);
    d.primitive(pos, d.indices_u8({0, 1, 2, 0, 2, 3}),
                d.normals({0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 1}));
    const Scene s = load(d);
    const Mesh& m = s.meshes[0];
    expect_near3(m.normals[0], {0, 1, 0}, kTol, "kept");
    expect_near3(m.normals[1], {0, 0, 1}, kTol, "replaced");
    EXPECT_FALSE(s.warnings.empty());
}

TEST_F(Gltf, IndexWidthsAndNonIndexedGiveTheSameTriangles) {
    std::vector<Vec3> reference;
    for (int form = 0; form < 4; ++form) {
        Doc d;
        std::vector<float> p = kQuad;
        int idx = -1;
        if (form == 0) idx = d.indices_u8({0, 1, 2, 0, 2, 3});
        if (form == 1) idx = d.indices_u16({0, 1, 2, 0, 2, 3});
        if (form == 2) idx = d.indices_u32({0, 1, 2, 0, 2, 3});
        if (form == 3) p = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0};
        d.primitive(d.positions(p), idx, -1);
        const Scene s = load(d, "form" + std::to_string(form) + ".gltf");
        ASSERT_EQ(s.meshes.size(), 1u);
        const Mesh& m = s.meshes[0];
        // No normals in the file: flat ones, three vertices per triangle.
        ASSERT_EQ(m.indices.size(), 6u);
        ASSERT_EQ(m.positions.size(), 6u);
        std::vector<Vec3> corners;
        for (uint32_t i : m.indices)
            corners.push_back(m.positions[i]);
        for (const Vec3& n : m.normals)
            expect_near3(n, {0, 0, 1}, kTol, "flat normal of a counter-clockwise quad");
        if (form == 0)
            reference = corners;
        else
            for (size_t i = 0; i < 6; ++i)
                expect_near3(corners[i], reference[i], 0, "form " + std::to_string(form));
    }
}

TEST_F(Gltf, StripsAndFansAreTriangulatedWithConsistentWinding) {
    for (int mode : {5, 6}) {
        Doc d;
        // Strip order (0,1,2,3) and fan order (0,1,2,3) over the unit square, both
        // counter-clockwise from +Z.
        const std::vector<float> p =
            mode == 5 ? std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0} : kQuad;
        d.primitive(d.positions(p), -1, d.normals(kQuadNormals))["mode"] = mode;
        const Scene s = load(d, "mode" + std::to_string(mode) + ".gltf");
        const Mesh& m = s.meshes[0];
        ASSERT_EQ(m.indices.size(), 6u) << "mode " << mode;
        for (size_t t = 0; t < 6; t += 3) {
            const Vec3 &a = m.positions[m.indices[t]], &b = m.positions[m.indices[t + 1]],
                       &c = m.positions[m.indices[t + 2]];
            const Vec3 n = cross(Vec3{b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                                 Vec3{c[0] - a[0], c[1] - a[1], c[2] - a[2]});
            EXPECT_NEAR(n[2], 1.0f, kTol) << "mode " << mode << " triangle " << t / 3;
        }
    }
}

TEST_F(Gltf, SparseAndQuantizedAccessors) {
    // Positions as normalised unsigned shorts (KHR_mesh_quantization), with a sparse
    // override moving vertex 2 to (0.5, 0.5, 0).
    Doc d;
    const std::vector<uint16_t> q = {0, 0, 0, 0, 65535, 0, 0, 0, 0, 0, 0, 0};
    const int pos = d.accessor(q, 5123, "VEC3", 3);
    d.j["accessors"][size_t(pos)]["normalized"] = true;
    const int iv = d.view(std::vector<uint8_t>{2, 0, 0, 0});
    const int vv = d.view(std::vector<uint16_t>{32768, 32768, 0});
    d.j["accessors"][size_t(pos)]["sparse"] = {
        {"count", 1},
        {"indices", {{"bufferView", iv}, {"componentType", 5121}}},
        {"values", {{"bufferView", vv}}}};
    d.j["extensionsRequired"] = {"KHR_mesh_quantization"};
    d.j["extensionsUsed"] = {"KHR_mesh_quantization"};
    d.primitive(pos, d.indices_u8({0, 1, 2}));
    // Vertex 1 is (0, 65535 -> 1, 0); vertex 3 is unused.
    const Scene s = load(d);
    const Mesh& m = s.meshes[0];
    ASSERT_EQ(m.positions.size(), 3u);
    expect_near3(m.positions[0], {0, 0, 0}, kTol, "v0");
    expect_near3(m.positions[1], {0, 1, 0}, kTol, "v1 (normalised 65535 = 1)");
    expect_near3(m.positions[2], {32768 / 65535.0f, 32768 / 65535.0f, 0}, kTol, "v2 (sparse)");
}

// ---- glTF: materials, textures, lights -----------------------------------------------------

TEST_F(Gltf, MaterialsAndTexturesDecodeToLinear) {
    // A 2x1 texture, written as 8-bit PNG next to the file: (128, 64, 255) and (0, 255, 10).
    Image tex(2, 1, 4, 1.0f);
    const float texels[2][3] = {{128, 64, 255}, {0, 255, 10}};
    for (int x = 0; x < 2; ++x)
        for (int c = 0; c < 3; ++c)
            tex.at(uint32_t(x), 0)[c] = texels[x][c] / 255.0f;
    write_png(file("tex.png"), tex);

    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    d.j["images"] = {{{"uri", "tex.png"}}};
    d.j["textures"] = {{{"source", 0}}};
    d.j["materials"] = {
        {{"name", "m"},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", {0.5, 0.25, 1.0, 0.75}},
           {"metallicFactor", 0.3},
           {"roughnessFactor", 0.7},
           {"baseColorTexture", {{"index", 0}}},
           {"metallicRoughnessTexture", {{"index", 0}}}}},
         {"emissiveFactor", {1.0, 0.5, 0.25}},
         {"emissiveTexture", {{"index", 0}}},
         {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 8.0}}}}}}};
    d.j["extensionsUsed"] = {"KHR_materials_emissive_strength"};
    const Scene s = load(d);
    ASSERT_EQ(s.materials.size(), 1u);
    const Material& m = s.materials[0];
    EXPECT_EQ(m.name, "m");
    EXPECT_FLOAT_EQ(m.base_color[0], 0.5f);
    EXPECT_FLOAT_EQ(m.base_color[3], 0.75f);
    EXPECT_FLOAT_EQ(m.metallic, 0.3f);
    EXPECT_FLOAT_EQ(m.roughness, 0.7f);
    EXPECT_FLOAT_EQ(m.emissive[0], 8.0f) << "emissiveFactor x emissiveStrength";
    EXPECT_FLOAT_EQ(m.emissive[2], 2.0f);

    // Colour textures are sRGB-decoded (the exact IEC 61966-2-1 curve, in fp64 here),
    // the metallic-roughness one is not; the same image makes two textures.
    auto srgb = [](double v) {
        v /= 255.0;
        return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    };
    ASSERT_GE(m.base_color_texture.texture, 0);
    ASSERT_GE(m.metallic_roughness_texture.texture, 0);
    EXPECT_NE(m.base_color_texture.texture, m.metallic_roughness_texture.texture);
    EXPECT_EQ(m.emissive_texture.texture, m.base_color_texture.texture)
        << "same image, same decode: shared";
    const Texture& colour = s.textures[size_t(m.base_color_texture.texture)];
    const Texture& linear = s.textures[size_t(m.metallic_roughness_texture.texture)];
    ASSERT_EQ(colour.width, 2u);
    ASSERT_EQ(colour.height, 1u);
    ASSERT_EQ(colour.rgba.size(), 8u);
    for (int x = 0; x < 2; ++x)
        for (int c = 0; c < 3; ++c) {
            // fp32 of an fp64 value: 2^-24 relative.
            EXPECT_NEAR(colour.rgba[size_t(x * 4 + c)], srgb(texels[x][c]), 1e-7)
                << "x " << x << " c " << c;
            EXPECT_NEAR(linear.rgba[size_t(x * 4 + c)], texels[x][c] / 255.0, 1e-7);
        }
    EXPECT_FLOAT_EQ(colour.rgba[3], 1.0f) << "alpha stays linear";
}

TEST_F(Gltf, ImagesInBufferViewsAsInGlb) {
    // The PNG's bytes inside the binary buffer (how .glb files carry images), decoded; and
    // the same view made to run past the buffer's end, rejected before any decoder reads it.
    Image tex(1, 1, 4, 1.0f);
    tex.at(0, 0)[0] = 0.0f;
    write_png(file("t.png"), tex);
    std::ifstream in(file("t.png"), std::ios::binary);
    const std::vector<uint8_t> png((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
    Doc d = quad_doc();
    const int view = d.view(png);
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    d.j["images"] = {{{"bufferView", view}, {"mimeType", "image/png"}}};
    d.j["textures"] = {{{"source", 0}}};
    d.j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    const Scene s = load_gltf(write("img.glb", d.glb()));
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_FLOAT_EQ(s.textures[0].rgba[0], 0.0f);
    EXPECT_FLOAT_EQ(s.textures[0].rgba[1], 1.0f);

    d.j["bufferViews"][size_t(view)]["byteLength"] = 1 << 20;
    const std::string path = write("bad-img.glb", d.glb());
    const std::string msg = input_error([&] { load_gltf(path); });
    EXPECT_TRUE(contains(msg, "/bufferViews/3: byteOffset 108 + byteLength 1048576 runs past "
                              "the end of /buffers/0"))
        << msg;
}

TEST_F(Gltf, PrimitiveWithoutMaterialGetsTheGltfDefault) {
    const Scene s = load(quad_doc());
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.meshes[0].material, 0);
    EXPECT_FLOAT_EQ(s.materials[0].metallic, 1.0f);
    EXPECT_FLOAT_EQ(s.materials[0].roughness, 1.0f);
    EXPECT_FLOAT_EQ(s.materials[0].base_color[1], 1.0f);
}

TEST_F(Gltf, HandWrittenFileWithEmbeddedImageCameraAndLights) {
    const std::string path = std::string(AG_TEST_DATA_DIR) + "/gltf/textured_quad.gltf";
    const Scene s = load_gltf(path);
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.name, "textured");
    EXPECT_EQ(s.meshes[0].uvs.size(), 4u);
    // Camera at (0, 0, 3), yfov 0.6, aspectRatio 1.5, no zfar.
    EXPECT_FLOAT_EQ(s.camera.yfov, 0.6f);
    EXPECT_FLOAT_EQ(s.camera.aspect, 1.5f);
    EXPECT_FALSE(s.camera.zfar.has_value());
    EXPECT_TRUE(project(s.camera, 150, 100, {0, 0, 0}).inside(150, 100));
    // Emissive [1, .5, .25] x strength 4; the embedded 2x2 PNG: red, green, blue, 128 grey.
    const Material& m = s.materials[0];
    EXPECT_FLOAT_EQ(m.emissive[1], 2.0f);
    ASSERT_GE(m.base_color_texture.texture, 0);
    const Texture& t = s.textures[size_t(m.base_color_texture.texture)];
    ASSERT_EQ(t.width, 2u);
    EXPECT_FLOAT_EQ(t.rgba[0], 1.0f);
    EXPECT_FLOAT_EQ(t.rgba[1], 0.0f);
    EXPECT_NEAR(t.rgba[12], 0.2158605, 1e-6) << "sRGB 128 decoded";
    // Lights: the sun tilted 45 degrees down about X, the spot pointing straight down.
    ASSERT_EQ(s.lights.size(), 2u);
    const Light& sun = s.lights[0];
    EXPECT_EQ(sun.type, Light::Type::Directional);
    EXPECT_FLOAT_EQ(sun.intensity, 2.5f);
    EXPECT_FLOAT_EQ(sun.color[2], 0.8f);
    expect_near3(sun.direction, {0, -std::sqrt(0.5f), -std::sqrt(0.5f)}, 1e-5f, "sun direction");
    const Light& spot = s.lights[1];
    EXPECT_EQ(spot.type, Light::Type::Spot);
    expect_near3(spot.position, {0, 2, 1}, kTol, "spot position");
    expect_near3(spot.direction, {0, -1, 0}, 1e-5f, "spot direction");
    ASSERT_TRUE(spot.range.has_value());
    EXPECT_FLOAT_EQ(*spot.range, 12.0f);
    EXPECT_FLOAT_EQ(spot.inner_cone, 0.2f);
    EXPECT_FLOAT_EQ(spot.outer_cone, 0.5f);
}

TEST_F(Gltf, GlbRoundTripMatchesTheGltf) {
    Doc d = quad_doc();
    d.j["nodes"][0]["translation"] = {1, 2, 3};
    const Scene a = load(d);
    const Scene b = load_gltf(write("scene.glb", d.glb()));
    ASSERT_EQ(b.meshes.size(), 1u);
    EXPECT_EQ(a.meshes[0].positions, b.meshes[0].positions);
    EXPECT_EQ(a.meshes[0].normals, b.meshes[0].normals);
    EXPECT_EQ(a.meshes[0].indices, b.meshes[0].indices);
    expect_near3(b.meshes[0].positions[2], {2, 3, 3}, kTol, "translated corner");
    // The content decides, not the name: a .glb called .gltf still loads.
    EXPECT_NO_THROW(load_gltf(write("binary.gltf", d.glb())));
}

// ---- glTF: bad input ------------------------------------------------------------------------

TEST_F(Gltf, MissingFilesNameTheFileAndTheElement) {
    std::string msg = input_error([&] { load_gltf(file("nothing.gltf")); });
    EXPECT_TRUE(contains(msg, "nothing.gltf")) << msg;

    const std::string data = std::string(AG_TEST_DATA_DIR) + "/gltf/missing_bin.gltf";
    msg = input_error([&] { load_gltf(data); });
    EXPECT_TRUE(contains(msg, data)) << msg;
    EXPECT_TRUE(contains(msg, "buffers[0] ('absent.bin'): file not found")) << msg;
    // The same from a .glb whose buffer points to a missing file.
    Doc g = quad_doc();
    g.j["buffers"] = {{{"byteLength", 4}, {"uri", "gone%20away.bin"}}};
    msg = input_error([&] { load_gltf(write("ext.glb", g.glb())); });
    EXPECT_TRUE(contains(msg, "buffers[0] ('gone%20away.bin'): file not found")) << msg;
    EXPECT_TRUE(contains(msg, "gone away.bin")) << msg;

    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    d.j["images"] = {{{"uri", "no-such-image.png"}}};
    d.j["textures"] = {{{"source", 0}}};
    d.j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    msg = load_error(d);
    EXPECT_TRUE(contains(msg, "images[0] ('no-such-image.png')")) << msg;
    EXPECT_TRUE(contains(msg, "could not be loaded")) << msg;

    // An image no material uses may be missing: a warning, not an error.
    d.j["materials"] = {{{"name", "plain"}}};
    const Scene s = load(d, "unused.gltf");
    EXPECT_FALSE(s.warnings.empty());
}

TEST_F(Gltf, IndexOutOfRange) {
    Doc d;
    d.primitive(d.positions({0, 0, 0, 1, 0, 0, 0, 1, 0}), d.indices_u16({0, 1, 2, 0, 2, 9}));
    const std::string msg = load_error(d);
    EXPECT_TRUE(contains(msg, "meshes[0].primitives[0]: index 9 out of range (3 vertices) at "
                              "indices[5]"))
        << msg;
}

TEST_F(Gltf, NonFinitePositions) {
    for (float bad : {NAN, INFINITY, -INFINITY}) {
        Doc d;
        d.primitive(d.positions({0, 0, 0, 1, bad, 0, 0, 1, 0}));
        const std::string msg = load_error(d);
        EXPECT_TRUE(contains(msg, "meshes[0].primitives[0]: POSITION of vertex 1 is not finite"))
            << msg;
    }
    // Finite in the file, infinite after a huge scale.
    Doc d = quad_doc();
    d.j["nodes"][0]["scale"] = {1e38, 1e38, 1e38};
    d.j["nodes"][0]["translation"] = {3e38, 0, 0};
    const std::string msg = load_error(d);
    EXPECT_TRUE(contains(msg, "not finite")) << msg;
}

TEST_F(Gltf, RecursiveNodeGraphs) {
    Doc d = quad_doc();
    d.j["nodes"] = {{{"children", {1}}}, {{"children", {2}}, {"mesh", 0}}, {{"children", {0}}}};
    std::string msg = load_error(d);
    EXPECT_TRUE(contains(msg, "nodes[0]: recursive node graph: node 0 is its own ancestor "
                              "(nodes[0] > nodes[1] > nodes[2] > nodes[0])"))
        << msg;
    d.j["nodes"] = {{{"children", {0}}, {"mesh", 0}}};
    msg = load_error(d, "self.gltf");
    EXPECT_TRUE(contains(msg, "node 0 is its own ancestor")) << msg;
    // Two parents (a DAG, not a tree) is also invalid glTF.
    d.j["nodes"] = {{{"children", {1, 2}}}, {{"children", {2}}}, {{"mesh", 0}}};
    msg = load_error(d, "dag.gltf");
    EXPECT_TRUE(contains(msg, "nodes[2]: has more than one parent")) << msg;
    // And a child index out of range.
    d.j["nodes"] = {{{"children", {7}}, {"mesh", 0}}};
    msg = load_error(d, "range.gltf");
    EXPECT_TRUE(contains(msg, "nodes[0].children[0]: node 7 out of range (1 nodes)")) << msg;
}

TEST_F(Gltf, NoSceneOrNoMeshes) {
    Doc d = quad_doc();
    d.j.erase("scenes");
    d.j.erase("scene");
    std::string msg = load_error(d);
    EXPECT_TRUE(contains(msg, "no scene")) << msg;

    d = quad_doc();
    d.j["nodes"][0].erase("mesh");
    msg = load_error(d, "empty.gltf");
    EXPECT_TRUE(contains(msg, "scenes[0]: no meshes")) << msg;

    d = quad_doc();
    d.j["scene"] = 4;
    msg = load_error(d, "badscene.gltf");
    EXPECT_TRUE(contains(msg, "scene: scene 4 out of range (1 scenes)")) << msg;
}

TEST_F(Gltf, UnsupportedRequiredExtensions) {
    Doc d = quad_doc();
    d.j["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    d.j["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    const std::string msg = load_error(d);
    EXPECT_TRUE(contains(msg, "extensionsRequired: 'KHR_draco_mesh_compression' is not supported"))
        << msg;
    // Merely used (not required): loads, with a warning.
    d.j.erase("extensionsRequired");
    const Scene s = load(d, "used.gltf");
    EXPECT_FALSE(s.warnings.empty());
}

TEST_F(Gltf, BadGlbHeaders) {
    const std::vector<uint8_t> good = quad_doc().glb();
    auto error_for = [&](std::vector<uint8_t> bytes, const std::string& name) {
        const std::string path = write(name, bytes);
        const std::string msg = input_error([&] { load_gltf(path); });
        EXPECT_TRUE(contains(msg, path)) << msg;
        return msg;
    };
    std::vector<uint8_t> b = good;
    b[0] = 'x';
    EXPECT_TRUE(
        contains(error_for(b, "magic.glb"), "GLB header: magic is 'xlTF', expected 'glTF'"));
    b = good;
    b[4] = 1;
    EXPECT_TRUE(contains(error_for(b, "version.glb"), "GLB header: version 1, expected 2"));
    b = good;
    b.resize(good.size() - 8);
    EXPECT_TRUE(contains(error_for(b, "short.glb"), "does not match the file size"));
    EXPECT_TRUE(contains(error_for({'g', 'l'}, "tiny.glb"), "shorter than the 12-byte header"));
    b = good;
    b[16] = 'X'; // chunk type
    EXPECT_TRUE(contains(error_for(b, "chunk.glb"), "the first chunk is not JSON"));
    b = good;
    b[12] = 0xff, b[13] = 0xff; // JSON chunk length
    EXPECT_TRUE(contains(error_for(b, "chunklen.glb"), "runs past the end of the file"));
}

TEST_F(Gltf, NonTrianglePrimitivesAreRejected) {
    for (auto [mode, name] : {std::pair{0, "POINTS"}, std::pair{1, "LINES"},
                              std::pair{2, "LINE_LOOP"}, std::pair{3, "LINE_STRIP"}}) {
        Doc d = quad_doc();
        d.j["meshes"][0]["primitives"][0]["mode"] = mode;
        const std::string msg = load_error(d, std::string(name) + ".gltf");
        EXPECT_TRUE(contains(msg, "meshes[0].primitives[0]: mode " + std::to_string(mode) + " (" +
                                      name + ") is not supported"))
            << msg;
    }
}

TEST_F(Gltf, AccessorsAndViewsOutOfBounds) {
    Doc d = quad_doc();
    d.j["accessors"][0]["count"] = 5; // 4 positions in the view
    std::string msg = load_error(d);
    // Checked before tinygltf runs (gltf_check.h), by JSON pointer.
    EXPECT_TRUE(contains(msg, "/accessors/0/count: 5 elements of 12 bytes")) << msg;
    EXPECT_TRUE(contains(msg, "but /bufferViews/0 holds 48")) << msg;

    d = quad_doc();
    d.j["bufferViews"][0]["byteOffset"] = 4000;
    msg = load_error(d, "view.gltf");
    EXPECT_TRUE(contains(msg, "/bufferViews/0: byteOffset 4000")) << msg;

    d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 17;
    msg = load_error(d, "acc.gltf");
    EXPECT_TRUE(contains(msg, "accessor 17 out of range")) << msg;

    d = quad_doc();
    d.j["accessors"][0]["type"] = "VEC2";
    msg = load_error(d, "type.gltf");
    EXPECT_TRUE(contains(msg, "must be VEC3, is VEC2")) << msg;

    d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["material"] = 3;
    msg = load_error(d, "mat.gltf");
    EXPECT_TRUE(contains(msg, "meshes[0].primitives[0].material: material 3 out of range")) << msg;
}

TEST_F(Gltf, NotGltfAtAll) {
    std::string msg = input_error([&] { load_gltf(write("junk.gltf", std::string("{ nope"))); });
    EXPECT_TRUE(contains(msg, "junk.gltf")) << msg;
    EXPECT_GT(msg.size(), file("junk.gltf").size() + 4) << "tinygltf's reason is included";
    msg = input_error([&] { load_gltf(dir_.string()); });
    EXPECT_TRUE(contains(msg, "directory")) << msg;
}

// Random damage to a valid file: every outcome is a Scene or an ag::Error, never a crash
// or another exception. (Loads of damaged files must also keep the scene's invariants.)
TEST_F(Gltf, DamagedFilesNeverCrash) {
    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    d.j["materials"] = {{{"emissiveFactor", {1, 1, 1}}}};
    const std::vector<uint8_t> glb = d.glb();
    const std::string text = d.gltf();
    std::mt19937 rng(1234);
    int loaded = 0, rejected = 0;
    for (int round = 0; round < 400; ++round) {
        const bool binary = round % 2 == 0;
        std::vector<uint8_t> b = binary ? glb : std::vector<uint8_t>(text.begin(), text.end());
        const int edits = 1 + int(rng() % 4);
        for (int e = 0; e < edits; ++e) {
            const size_t at = rng() % b.size();
            switch (rng() % 3) {
            case 0:
                b[at] = uint8_t(rng());
                break; // overwrite
            case 1:
                b.resize(at + 1);
                break; // truncate
            default:
                b[at] = uint8_t("0123456789-e.\"[]{},"[rng() % 19]); // JSON-ish
            }
        }
        const std::string path = write(binary ? "d.glb" : "d.gltf", b);
        try {
            const Scene s = load_gltf(path);
            ++loaded;
            for (const Mesh& m : s.meshes) {
                ASSERT_EQ(m.normals.size(), m.positions.size());
                for (uint32_t i : m.indices)
                    ASSERT_LT(i, m.positions.size());
            }
        } catch (const Error& e) {
            ++rejected;
            EXPECT_EQ(int(e.kind()), int(ErrorKind::InputData));
        }
    }
    EXPECT_GT(rejected, 0);
    EXPECT_EQ(loaded + rejected, 400);
}

} // namespace

// ---- hostile input (issue 15) -----------------------------------------------------------

namespace {

// Twenty thousand nested arrays in extras: tinygltf recursed into them and overflowed the
// stack (SIGSEGV) before the depth check.
TEST_F(Gltf, DeeplyNestedExtrasAreRefusedBeforeTinygltf) {
    std::string text = quad_doc().gltf();
    const std::string deep = std::string(20000, '[') + std::string(20000, ']');
    text.insert(text.rfind('}'), ", \"extras\": " + deep);
    const std::string path = write("deep.gltf", text);
    const std::string msg = input_error([&] { load_gltf(path); });
    EXPECT_TRUE(contains(msg, path + ":")) << msg;
    EXPECT_TRUE(contains(msg, "nested deeper than 128 levels")) << msg;
    // A GLB's JSON chunk is checked the same way.
    Doc d = quad_doc();
    d.j["extras"] = json::array();
    json* at = &d.j["extras"];
    for (int i = 0; i < 200; ++i) {
        at->push_back(json::array());
        at = &(*at)[0];
    }
    const std::string glb = write("deep.glb", d.glb());
    EXPECT_TRUE(contains(input_error([&] { load_gltf(glb); }), "nested deeper")) << glb;
}

// /dev/zero grew to 2 GB and ended in "internal error: std::bad_alloc".
TEST_F(Gltf, EndlessInputIsCappedWithAMessage) {
    const std::string msg = input_error([&] { load_gltf("/dev/zero"); });
    EXPECT_TRUE(contains(msg, "/dev/zero: larger than the 1 GiB a glTF scene may have")) << msg;
}

// Fields the loader reads, of the wrong type: tinygltf took its defaults silently (a grey
// material, texture -1 meaning none, 0.5 as a string meaning 1).
TEST_F(Gltf, TypeErrorsInReadFieldsNameTheJsonPointer) {
    struct Case {
        const char* what;
        std::function<void(json&)> edit;
        const char* pointer;
        const char* expected;
    };
    const Case cases[] = {
        {"pbr not an object",
         [](json& j) { j["materials"][0]["pbrMetallicRoughness"] = json::array(); },
         "/materials/0/pbrMetallicRoughness", "expected an object, got an array"},
        {"negative texture index",
         [](json& j) {
             j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", -1}};
         },
         "/materials/0/pbrMetallicRoughness/baseColorTexture/index",
         "expected an index (an integer >= 0), got an integer (-1)"},
        {"number as a string",
         [](json& j) { j["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = "0.5"; },
         "/materials/0/pbrMetallicRoughness/metallicFactor", "expected a number, got a string"},
        {"short translation",
         [](json& j) {
             j["nodes"][0]["translation"] = {1, 2};
         },
         "/nodes/0/translation", "expected 3 numbers, got 2"},
        {"mesh index as a float", [](json& j) { j["nodes"][0]["mesh"] = 0.5; }, "/nodes/0/mesh",
         "expected an index"},
    };
    for (const Case& c : cases) {
        Doc d = quad_doc();
        d.j["materials"] = json::array({{{"pbrMetallicRoughness", json::object()}}});
        d.j["meshes"][0]["primitives"][0]["material"] = 0;
        c.edit(d.j);
        const std::string msg = load_error(d);
        EXPECT_TRUE(contains(msg, std::string(c.pointer) + ": " + c.expected))
            << c.what << ": " << msg;
    }
}

TEST_F(Gltf, UnknownFieldsAreWarnings) {
    Doc d = quad_doc();
    d.j["nodes"][0]["meshh"] = 0;
    const Scene s = load(d);
    EXPECT_NE(
        std::find(s.warnings.begin(), s.warnings.end(), "/nodes/0/meshh: unknown field, ignored"),
        s.warnings.end());
}

// A few hundred bytes of PNG claiming 16384^2: the header is checked before the decoder
// allocates (it cost 5 GB and rendered).
TEST_F(Gltf, TextureHeaderClaimsAreCheckedBeforeDecoding) {
    std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0,
                                13,   'I', 'H', 'D', 'R',  0,    0,    0x40, 0, 0, 0,
                                0x40, 0,   8,   6,   0,    0,    0,    0,    0, 0, 0};
    Doc d = quad_doc();
    d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(png)}}});
    d.j["textures"] = json::array({{{"source", 0}}});
    d.j["materials"] =
        json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    const std::string msg = load_error(d);
    EXPECT_TRUE(contains(msg, "images[0]")) << msg;
    EXPECT_TRUE(contains(msg, "16384x16384 pixels, over the limit")) << msg;
}

} // namespace

// ---- animation (engine/scene/animation.h) -------------------------------------------------

namespace {

// The quad (node 0) slides 2 m along +X over a second, its parent-less camera (node 1) turns
// by STEP; one animation, two samplers.
Doc animated_doc() {
    Doc d = quad_doc();
    d.j["scenes"][0]["nodes"] = {0, 1};
    d.j["nodes"].push_back({{"camera", 0}, {"translation", {0.5, 0.5, 5}}});
    d.j["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}}}}};
    const int times = d.accessor(std::vector<float>{0, 1}, 5126, "SCALAR", 1);
    const int moves = d.accessor(std::vector<float>{0, 0, 0, 2, 0, 0}, 5126, "VEC3", 3);
    const float s = std::sin(kPi / 8), c = std::cos(kPi / 8);
    const int turns = d.accessor(std::vector<float>{0, 0, 0, 1, 0, s, 0, c}, 5126, "VEC4", 4);
    d.j["animations"] = {{{"name", "Take"},
                          {"channels",
                           {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                            {{"sampler", 1}, {"target", {{"node", 1}, {"path", "rotation"}}}}}},
                          {"samplers",
                           {{{"input", times}, {"output", moves}},
                            {{"input", times}, {"output", turns}, {"interpolation", "STEP"}}}}}};
    return d;
}

} // namespace

TEST_F(Gltf, AnimationMovesItsMeshesAndCamera) {
    const std::string path = write("anim.gltf", animated_doc().gltf());
    Animation a;
    const Scene s = load_gltf(path, &a);
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].object, 1) << "the animated node's mesh is its own object";
    EXPECT_EQ(a.name, "Take");
    EXPECT_EQ(a.channels.size(), 2u);
    EXPECT_DOUBLE_EQ(a.duration(), 1.0);
    const FramePose p = pose_at(a, 0.25);
    ASSERT_EQ(p.object_poses.size(), 2u);
    // A quarter of the way: the quad's rest pose moved by 0.5 m in X.
    expect_near3(transform_point(p.object_poses[1], {1, 1, 0}), {1.5f, 1, 0}, kTol, "moved");
    // STEP: the camera keeps its first key until t = 1, then turns 45 degrees about +Y.
    ASSERT_TRUE(p.camera);
    expect_near3(transform_direction(*p.camera, {0, 0, -1}), {0, 0, -1}, kTol, "before");
    const Mat4 turned = *pose_at(a, 1).camera;
    expect_near3(transform_direction(turned, {0, 0, -1}),
                 {-std::sin(kPi / 4), 0, -std::cos(kPi / 4)}, kTol, "after");
    expect_near3({turned[12], turned[13], turned[14]}, {0.5f, 0.5f, 5}, kTol, "its position");
    // Without asking for the animation: the rest pose and a warning.
    const Scene still = load_gltf(path);
    EXPECT_EQ(still.meshes[0].object, 0);
    bool warned = false;
    for (const std::string& w : still.warnings)
        warned = warned || contains(w, "animations ignored");
    EXPECT_TRUE(warned);
}

TEST_F(Gltf, BadAnimationsNameTheSamplerOrChannel) {
    auto error = [&](const std::function<void(Doc&)>& spoil) {
        Doc d = animated_doc();
        spoil(d);
        const std::string path = write("bad_anim.gltf", d.gltf());
        Animation a;
        const std::string msg = input_error([&] { load_gltf(path, &a); });
        EXPECT_TRUE(contains(msg, path)) << msg;
        return msg;
    };
    std::string m = error([](Doc& d) {
        d.j["animations"][0]["samplers"][0]["input"] =
            d.accessor(std::vector<float>{0.5f, 0.5f}, 5126, "SCALAR", 1);
    });
    EXPECT_TRUE(contains(m, "animations[0].samplers[0]: times[1] (0.5) is not after times[0]"))
        << m;
    m = error([](Doc& d) {
        d.j["animations"][0]["samplers"][0]["output"] =
            d.accessor(std::vector<float>{0, 0, 0}, 5126, "VEC3", 3);
    });
    EXPECT_TRUE(contains(m, "animations[0].samplers[0]: 1 output values for 2 keys")) << m;
    m = error([](Doc& d) {
        d.j["animations"][0]["samplers"][0]["output"] =
            d.accessor(std::vector<float>{0, 0, 0, std::nanf(""), 0, 0}, 5126, "VEC3", 3);
    });
    EXPECT_TRUE(contains(m, "animations[0].samplers[0]: values[1] is not finite")) << m;
    m = error([](Doc& d) { d.j["animations"][0]["samplers"][1]["interpolation"] = "SMOOTH"; });
    EXPECT_TRUE(contains(m, "animations[0].samplers[1].interpolation: 'SMOOTH' is not")) << m;
    m = error([](Doc& d) { d.j["animations"][0]["channels"][1]["sampler"] = 7; });
    EXPECT_TRUE(contains(m, "animations[0].channels[1].sampler: sampler 7 out of range")) << m;
    m = error([](Doc& d) { d.j["animations"][0]["channels"][0]["target"]["node"] = 9; });
    EXPECT_TRUE(contains(m, "animations[0].channels[0].target.node: node 9 out of range")) << m;
    m = error([](Doc& d) {
        d.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    });
    EXPECT_TRUE(contains(m, "has a matrix; glTF animates only TRS nodes")) << m;
    // The input accessor claims more keys than its bufferView holds: refused before reading.
    m = error([](Doc& d) {
        d.j["accessors"][d.j["animations"][0]["samplers"][0]["input"].get<int>()]["count"] = 1000;
    });
    EXPECT_TRUE(contains(m, "/count: 1000 elements")) << m;
    // A channel that is not an object is a type error naming the JSON pointer.
    m = error([](Doc& d) { d.j["animations"][0]["channels"][0]["target"] = "node 0"; });
    EXPECT_TRUE(contains(m, "/animations/0/channels/0/target: expected an object")) << m;
}
