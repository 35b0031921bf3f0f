// glTF material textures end to end: what the loader reads (samplers, TEXCOORD_1,
// KHR_texture_transform, normal and occlusion textures, alpha modes, limits), the tangents
// it generates (MikkTSpace convention, engine/scene/tangents.h), and the G-buffer drawing
// them against the CPU ray tracer sampling the same textures by the same rule
// (tests/support/texture_sampler.h), on a checker quad written here and on the Khronos
// sample models Debian ships (assimp-testmodels).
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/io/image.h"
#include "engine/io/png.h"
#include "engine/pipeline.h"
#include "engine/scene/gltf.h"
#include "engine/scene/tangents.h"
#include "passes/gbuffer_textures.h"
#include "support/raytracer.h"
#include "support/scratch_dir.h"
#include "support/vulkan_test.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

using namespace ag;
using nlohmann::json;

namespace {

// A unit quad (-1..1 in x and y, z = 0, facing +Z) with normals, TEXCOORD_0 (u right, v
// down: image row 0 at the top edge) and TEXCOORD_1 = 2 * TEXCOORD_0, in quad.bin; a camera
// on +Z at `distance` looking at it; one material, whose JSON the test fills.
struct QuadFile {
    json j;
    std::vector<uint8_t> bin;

    explicit QuadFile(double distance = 3.0, bool mirrored_u = false) {
        const float p[] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
        const float n[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
        float uv0[] = {0, 1, 1, 1, 1, 0, 0, 0};
        if (mirrored_u)
            for (int i = 0; i < 8; i += 2)
                uv0[i] = 1 - uv0[i];
        float uv1[8];
        for (int i = 0; i < 8; ++i)
            uv1[i] = 2 * uv0[i];
        const uint16_t idx[] = {0, 1, 2, 0, 2, 3};
        auto add = [&](const void* data, size_t bytes) {
            const size_t at = bin.size();
            bin.resize(at + bytes);
            std::memcpy(bin.data() + at, data, bytes);
            j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", bytes}});
            return j["bufferViews"].size() - 1;
        };
        j["asset"] = {{"version", "2.0"}};
        j["bufferViews"] = json::array();
        const size_t vp = add(p, sizeof p), vn = add(n, sizeof n), v0 = add(uv0, sizeof uv0),
                     v1 = add(uv1, sizeof uv1), vi = add(idx, sizeof idx);
        j["accessors"] = {
            {{"bufferView", vp},
             {"componentType", 5126},
             {"count", 4},
             {"type", "VEC3"},
             {"min", {-1, -1, 0}},
             {"max", {1, 1, 0}}},
            {{"bufferView", vn}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
            {{"bufferView", v0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
            {{"bufferView", v1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
            {{"bufferView", vi}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}};
        json prim;
        prim["attributes"] = {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}, {"TEXCOORD_1", 3}};
        prim["indices"] = 4;
        prim["material"] = 0;
        j["meshes"] = json::array({{{"primitives", json::array({prim})}}});
        j["cameras"] = {{{"type", "perspective"},
                         {"perspective", {{"yfov", 0.9}, {"znear", 0.1}, {"aspectRatio", 1.0}}}}};
        j["nodes"] = {{{"mesh", 0}}, {{"camera", 0}, {"translation", {0, 0, distance}}}};
        j["scenes"] = {{{"nodes", {0, 1}}}};
        j["scene"] = 0;
        j["materials"] = {{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}}};
        j["samplers"] = json::array();
        j["images"] = json::array();
        j["textures"] = json::array();
    }
    json& material() { return j["materials"][0]; }
    // A texture of `image` (written as name.png beside the file) with a sampler.
    int texture(const std::string& name, json sampler = json::object()) {
        j["images"].push_back({{"uri", name + ".png"}});
        j["samplers"].push_back(sampler);
        j["textures"].push_back(
            {{"source", j["images"].size() - 1}, {"sampler", j["samplers"].size() - 1}});
        return int(j["textures"].size() - 1);
    }
    void write(const std::string& dir) const {
        json out = j;
        out["buffers"] = {{{"uri", "quad.bin"}, {"byteLength", bin.size()}}};
        std::ofstream(dir + "/quad.gltf") << out.dump(1);
        std::ofstream(dir + "/quad.bin", std::ios::binary)
            .write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
    }
};

// An n x n checker of `cell`-texel cells: colours a and b (RGBA, 0..1, stored as 8-bit).
Image checker(uint32_t n, uint32_t cell, std::array<float, 4> a, std::array<float, 4> b) {
    Image img(n, n, 4);
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            const auto& c = ((x / cell + y / cell) % 2) ? b : a;
            std::copy(c.begin(), c.end(), img.at(x, y));
        }
    return img;
}

class TexturesOnDevice : public test::VulkanTest {
  protected:
    void SetUp() override {
        test::VulkanTest::SetUp();
        dir_ = std::filesystem::temp_directory_path() /
               ("afterglow-gltftex-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        std::filesystem::remove_all(dir_, ec);
        test::VulkanTest::TearDown();
    }
    std::string dir() const { return dir_.string(); }
    void png(const std::string& name, const Image& img) const {
        write_png(dir() + "/" + name + ".png", img);
    }

    // The G-buffer's colour, normal and material images and the tracer's truth, lit by a
    // uniform ambient of 1 only (no lights): the G-buffer's colour is then
    // emissive + albedo * occlusion (metallic 0), the tracer's exactly that, so the two
    // differ only in how they sample textures and interpolate.
    struct Renders {
        Image color, normal, material, depth;
        rt::PrimaryImages truth;
    };
    Renders render(scene::Scene& s, uint32_t size = 96) {
        s.lights.clear();
        s.ambient = {1, 1, 1};
        config::SceneInfo info;
        info.width = info.height = size;
        info.scene = &s;
        info.camera = s.camera;
        Pipeline p(*ctx, *shaders,
                   config::parse(R"({"version": "1.0", "passes": [],
                       "outputs": {"color": "scene.color", "normal": "scene.normal",
                                   "material": "scene.material", "depth": "scene.depth"}})",
                                 "gltf-textures"),
                   info);
        p.run({});
        Renders r{
            p.output("color"), p.output("normal"), p.output("material"), p.output("depth"), {}};
        rt::Tracer tracer(s);
        rt::RenderOptions o;
        o.width = o.height = size;
        r.truth = rt::render_primary(tracer, s.camera, o);
        return r;
    }

    // The quad written to this test's folder, loaded and rendered.
    Renders render(const QuadFile& q) {
        q.write(dir());
        scene::Scene s = scene::load_gltf(dir() + "/quad.gltf");
        return render(s);
    }

    std::filesystem::path dir_;
};

// Pixels whose 3x3 neighbourhood the tracer sees all on one surface (no silhouette, where
// either renderer may rightly take the pixel centre on the other side of an edge).
std::vector<std::pair<uint32_t, uint32_t>> interior(const rt::PrimaryImages& t) {
    std::vector<std::pair<uint32_t, uint32_t>> out;
    for (uint32_t y = 1; y + 1 < t.depth.height; ++y)
        for (uint32_t x = 1; x + 1 < t.depth.width; ++x) {
            bool ok = true;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    ok = ok && t.depth.at(uint32_t(int(x) + dx), uint32_t(int(y) + dy))[0] < 1e9f;
            if (ok) out.emplace_back(x, y);
        }
    return out;
}

struct ColourError {
    double mean = 0, worst = 0, over = 0; // over: share of pixels off by more than 0.05
    size_t pixels = 0;
};
ColourError colour_error(const Image& got, const Image& truth,
                         const std::vector<std::pair<uint32_t, uint32_t>>& px) {
    ColourError e;
    for (auto [x, y] : px) {
        double d = 0;
        for (int c = 0; c < 3; ++c)
            d = std::max(d, std::fabs(double(got.at(x, y)[c]) - truth.at(x, y)[c]));
        e.mean += d;
        e.worst = std::max(e.worst, d);
        e.over += d > 0.05;
    }
    e.pixels = px.size();
    if (!px.empty()) {
        e.mean /= double(px.size());
        e.over /= double(px.size());
    }
    return e;
}

// The spread of a render's colour over its surface pixels: 0 for one flat colour.
double colour_spread(const Image& color, const std::vector<std::pair<uint32_t, uint32_t>>& px) {
    double lo = 1e30, hi = -1e30;
    for (auto [x, y] : px)
        for (int c = 0; c < 3; ++c) {
            lo = std::min(lo, double(color.at(x, y)[c]));
            hi = std::max(hi, double(color.at(x, y)[c]));
        }
    return hi - lo;
}

} // namespace

// ---- the loader ------------------------------------------------------------------------------

class TexturesLoad : public test::ScratchDir {};

TEST_F(TexturesLoad, SamplersTexcoordsTransformsAndAlphaAreRead) {
    QuadFile q;
    write_png(file("c.png"), checker(4, 1, {1, 0, 0, 1}, {0, 0, 1, 0.25f}));
    const int t0 = q.texture(
        "c", {{"wrapS", 33071}, {"wrapT", 33648}, {"magFilter", 9728}, {"minFilter", 9985}});
    const int t1 = q.texture("c");
    json& m = q.material();
    m["pbrMetallicRoughness"]["baseColorTexture"] = {
        {"index", t0},
        {"texCoord", 1},
        {"extensions",
         {{"KHR_texture_transform",
           {{"offset", {0.5, -0.25}}, {"rotation", 0.5}, {"scale", {2.0, 3.0}}}}}}};
    m["normalTexture"] = {{"index", t1}, {"scale", 0.5}};
    m["occlusionTexture"] = {{"index", t1}, {"strength", 0.25}};
    m["alphaMode"] = "MASK";
    m["alphaCutoff"] = 0.3;
    q.j["extensionsUsed"] = {"KHR_texture_transform"};
    q.write(std::filesystem::path(file("quad.gltf")).parent_path().string());
    const scene::Scene s = scene::load_gltf(file("quad.gltf"));
    const scene::Material& mat = s.materials.at(0);
    ASSERT_GE(mat.base_color_texture.texture, 0);
    EXPECT_EQ(mat.base_color_texture.texcoord, 1);
    // T * R(-0.5) * S: rows (cos*sx, sin*sy, ox), (-sin*sx, cos*sy, oy).
    const auto& M = mat.base_color_texture.transform;
    EXPECT_NEAR(M[0], std::cos(0.5) * 2, 1e-6);
    EXPECT_NEAR(M[1], std::sin(0.5) * 3, 1e-6);
    EXPECT_NEAR(M[2], 0.5, 1e-6);
    EXPECT_NEAR(M[3], -std::sin(0.5) * 2, 1e-6);
    EXPECT_NEAR(M[4], std::cos(0.5) * 3, 1e-6);
    EXPECT_NEAR(M[5], -0.25, 1e-6);
    const scene::Sampler& sm = s.textures[size_t(mat.base_color_texture.texture)].sampler;
    EXPECT_EQ(sm.wrap_s, scene::Sampler::Wrap::ClampToEdge);
    EXPECT_EQ(sm.wrap_t, scene::Sampler::Wrap::MirroredRepeat);
    EXPECT_FALSE(sm.mag_linear);
    EXPECT_TRUE(sm.min_linear);
    EXPECT_TRUE(sm.mipmaps);
    EXPECT_FALSE(sm.mip_linear);
    const scene::Sampler& def = s.textures[size_t(mat.normal_texture.texture)].sampler;
    EXPECT_EQ(def.wrap_s, scene::Sampler::Wrap::Repeat);
    EXPECT_TRUE(def.mag_linear && def.min_linear && def.mipmaps && def.mip_linear)
        << "no filter given: trilinear";
    EXPECT_FLOAT_EQ(mat.normal_scale, 0.5f);
    EXPECT_FLOAT_EQ(mat.occlusion_strength, 0.25f);
    EXPECT_EQ(mat.alpha_mode, scene::Material::Alpha::Mask);
    EXPECT_FLOAT_EQ(mat.alpha_cutoff, 0.3f);
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].uvs1.size(), s.meshes[0].positions.size());
    EXPECT_EQ(s.meshes[0].tangents.size(), s.meshes[0].positions.size())
        << "a normal map without TANGENT gets generated tangents";
    EXPECT_EQ(s.textures[size_t(mat.normal_texture.texture)].rgba[3], 1.0f);
}

TEST_F(TexturesLoad, BadSamplersTransformsAndLimitsNameTheElement) {
    auto error = [&](const std::function<void(QuadFile&)>& edit) -> std::string {
        QuadFile q;
        write_png(file("c.png"), checker(4, 1, {1, 1, 1, 1}, {0, 0, 0, 1}));
        q.material()["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", q.texture("c")}};
        edit(q);
        q.write(std::filesystem::path(file("quad.gltf")).parent_path().string());
        try {
            scene::load_gltf(file("quad.gltf"));
        } catch (const Error& e) {
            EXPECT_EQ(int(e.kind()), int(ErrorKind::InputData));
            EXPECT_NE(std::string(e.what()).find("quad.gltf"), std::string::npos) << e.what();
            return e.what();
        }
        return "no error";
    };
    EXPECT_NE(error([](QuadFile& q) {
                  q.j["samplers"][0]["wrapS"] = 7;
              }).find("samplers[0].wrapS: 7 is not a wrap mode"),
              std::string::npos);
    EXPECT_NE(error([](QuadFile& q) {
                  q.j["samplers"][0]["minFilter"] = 1;
              }).find("samplers[0].minFilter"),
              std::string::npos);
    EXPECT_NE(error([](QuadFile& q) {
                  q.material()["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 2;
              }).find("baseColorTexture.texCoord: 2 is not supported"),
              std::string::npos);
    EXPECT_NE(error([](QuadFile& q) {
                  q.material()["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = {
                      {"KHR_texture_transform", {{"scale", {1.0}}}}};
              }).find("KHR_texture_transform/scale: expected 2 numbers"),
              std::string::npos);
    EXPECT_NE(error([](QuadFile& q) {
                  q.material()["alphaMode"] = "FADE";
              }).find("alphaMode: 'FADE' is not OPAQUE, MASK or BLEND"),
              std::string::npos);
    // The texel budget, from the PNG header before decoding: a 4200x4200 claim (17.6 M
    // texels, over 2^24) in a file padded to pass the per-image expansion check.
    const std::string limit = error([&](QuadFile&) {
        std::vector<uint8_t> png = {0x89, 'P',  'N', 'G', '\r', '\n', 0x1a, '\n', 0,    0, 0,
                                    13,   'I',  'H', 'D', 'R',  0,    0,    0x10, 0x68, 0, 0,
                                    0x10, 0x68, 8,   6,   0,    0,    0,    0,    0,    0, 0};
        png.resize(20000, 0); // 4200^2 x 16 bytes decoded / 20000 is within the expansion limit
        std::ofstream(file("c.png"), std::ios::binary)
            .write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
    });
    EXPECT_NE(limit.find("over the limit of 16777216"), std::string::npos) << limit;
    EXPECT_NE(limit.find("images[0]"), std::string::npos) << limit;
}

TEST(Tangents, GeneratedOnesFollowTheMikkTSpaceConventionAndSplitMirrorSeams) {
    // Two quads side by side sharing an edge (vertices 1 and 4): the left one mapped with u
    // to the right, the right one mirrored (u to the left), v down the image on both.
    scene::Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
    m.normals.assign(6, {0, 0, 1});
    m.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}, {0, 1}, {0, 0}};
    m.indices = {0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2};
    scene::generate_tangents(m, 0);
    ASSERT_EQ(m.tangents.size(), m.positions.size());
    EXPECT_EQ(m.positions.size(), 8u) << "the seam's two vertices split by sign";
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        const bool mirrored = t >= 6;
        for (size_t k = 0; k < 3; ++k) {
            const scene::Vec4& tan = m.tangents[m.indices[t + k]];
            // Tangent along +u: +x on the left quad, -x on the mirrored one; the bitangent
            // w * cross(n, t) points up the image (+y) on both.
            EXPECT_NEAR(tan[0], mirrored ? -1.0f : 1.0f, 1e-6f) << "corner " << t + k;
            EXPECT_NEAR(tan[1], 0.0f, 1e-6f);
            const float by = tan[3] * tan[0]; // cross((0,0,1), (tx,0,0)).y = tx
            EXPECT_NEAR(by, 1.0f, 1e-6f) << "corner " << t + k;
        }
    }
}

TEST(Tangents, TheMipChainAveragesTwoByTwo) {
    scene::Texture t;
    t.width = 3;
    t.height = 2;
    t.rgba.resize(24);
    for (size_t i = 0; i < 6; ++i)
        for (size_t c = 0; c < 4; ++c)
            t.rgba[i * 4 + c] = float(i);
    const auto levels = nodes::mip_chain(t);
    ASSERT_EQ(levels.size(), 2u); // 3x2 -> 1x1
    EXPECT_FLOAT_EQ(levels[1][0], (0 + 1 + 3 + 4) / 4.0f);
}

// ---- on the device, against the tracer --------------------------------------------------------

// Thresholds. Both sample the same texels by the same rule; they differ by fp16 texels and
// fp16 colour (2^-11 relative each), fp32 against fp64 interpolation, and the footprint
// (a 2x2 quad's differences against forward differences of neighbouring rays: second order
// in the pixel step). Linear filtering makes those differences continuous: 0.01 worst.
// Nearest filtering flips a pixel whose centre lies within float noise of a texel edge:
// under 1% of the pixels may be off, the mean stays under 0.005.
TEST_F(TexturesOnDevice, CheckerTexturesMatchTheTracerForEverySamplerAndTransform) {
    struct Case {
        const char* name;
        json sampler;
        int texcoord;
        json transform; // null: none
        bool nearest;
    };
    const Case cases[] = {
        {"linear, repeat, transformed",
         {{"magFilter", 9729}},
         0,
         {{"offset", {0.3, 0.1}}, {"rotation", 0.4}, {"scale", {1.5, 1.5}}},
         false},
        {"nearest, mirrored, TEXCOORD_1",
         {{"magFilter", 9728}, {"wrapS", 33648}, {"wrapT", 33648}},
         1,
         nullptr,
         true},
        {"linear, clamped, scaled out",
         {{"wrapS", 33071}, {"wrapT", 33071}},
         0,
         {{"offset", {-0.5, -0.5}}, {"scale", {2.0, 2.0}}},
         false},
    };
    png("c", checker(8, 1, {0.9f, 0.2f, 0.1f, 1}, {0.1f, 0.5f, 0.9f, 1}));
    png("e", checker(4, 2, {0, 0, 0, 1}, {0.6f, 0.6f, 0.2f, 1}));
    png("o", checker(2, 1, {1, 1, 1, 1}, {0.4f, 0.4f, 0.4f, 1}));
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        QuadFile q;
        const int tc = q.texture("c", c.sampler), te = q.texture("e"), to = q.texture("o");
        json info = {{"index", tc}, {"texCoord", c.texcoord}};
        if (!c.transform.is_null()) info["extensions"] = {{"KHR_texture_transform", c.transform}};
        q.material()["pbrMetallicRoughness"]["baseColorTexture"] = info;
        q.material()["emissiveFactor"] = {1.0, 1.0, 1.0};
        q.material()["emissiveTexture"] = {{"index", te}};
        q.material()["occlusionTexture"] = {{"index", to}, {"strength", 0.5}};
        const Renders r = render(q);
        const auto px = interior(r.truth);
        ASSERT_GT(px.size(), 2000u);
        const ColourError e = colour_error(r.color, r.truth.color, px);
        EXPECT_LT(e.mean, 0.005) << "worst " << e.worst;
        if (c.nearest)
            EXPECT_LT(e.over, 0.01) << "worst " << e.worst;
        else
            EXPECT_LT(e.worst, 0.01);
        EXPECT_GT(colour_spread(r.truth.color, px), 0.5) << "the checker is visible";
    }
}

// A 64-texel checker of 1-texel cells seen from far enough that a pixel spans ~6 texels
// (the quad ~10 pixels wide):
// through the mips it is the mean grey (every level past 0 is exactly 0.5); without them
// it would alias into black and white pixels.
TEST_F(TexturesOnDevice, AMinifiedCheckerIsFilteredThroughTheMips) {
    png("c", checker(64, 1, {0, 0, 0, 1}, {1, 1, 1, 1}));
    QuadFile q(20.0);
    q.material()["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", q.texture("c")}};
    const Renders r = render(q);
    const auto px = interior(r.truth);
    ASSERT_GT(px.size(), 16u);
    const ColourError e = colour_error(r.color, r.truth.color, px);
    EXPECT_LT(e.worst, 0.01);
    for (auto [x, y] : px)
        EXPECT_NEAR(r.color.at(x, y)[0], 0.5f, 0.01f) << x << "," << y;
}

// A normal map of one tilted normal, tangents generated: the view-space normal leans
// toward +u (right) and image-up by the map's x and y, as the tracer's does, also where
// the UVs are mirrored (tangent w = -1).
TEST_F(TexturesOnDevice, NormalMapsBendTheNormalAsTheTracerDoes) {
    const float nx = 0.4f, ny = 0.3f, nz = std::sqrt(1 - nx * nx - ny * ny);
    Image nm(4, 4, 4);
    for (uint32_t i = 0; i < 16; ++i) {
        float* p = &nm.data[i * 4];
        p[0] = 0.5f * (nx + 1);
        p[1] = 0.5f * (ny + 1);
        p[2] = 0.5f * (nz + 1);
        p[3] = 1;
    }
    png("n", nm);
    for (bool mirrored : {false, true}) {
        SCOPED_TRACE(mirrored ? "mirrored UVs" : "plain UVs");
        QuadFile q(3.0, mirrored);
        q.material()["normalTexture"] = {{"index", q.texture("n")}};
        const Renders r = render(q);
        const auto px = interior(r.truth);
        ASSERT_GT(px.size(), 2000u);
        double worst_deg = 0;
        for (auto [x, y] : px) {
            const float* g = r.normal.at(x, y);
            const float* t = r.truth.normal.at(x, y);
            // The fp16 normal is unit to 2^-11 only: the cosine of the normalised pair.
            const double c =
                (double(g[0]) * t[0] + double(g[1]) * t[1] + double(g[2]) * t[2]) /
                std::sqrt((double(g[0]) * g[0] + double(g[1]) * g[1] + double(g[2]) * g[2]) *
                          (double(t[0]) * t[0] + double(t[1]) * t[1] + double(t[2]) * t[2]));
            const double dd = std::acos(std::clamp(c, -1.0, 1.0)) * 180 / M_PI;
            worst_deg = std::max(worst_deg, dd);
        }
        // 8-bit texels (1/255 per component) give the same normal to both; fp16 storage
        // and output, 0.1 degree; the threshold leaves room for that and nothing more.
        EXPECT_LT(worst_deg, 0.3);
        // The oracle's own check: u runs along +x or -x (mirrored), image-up is +y; the
        // camera looks down -Z at the quad's front.
        const auto [cx, cy] = px[px.size() / 2];
        const float* t = r.truth.normal.at(cx, cy);
        EXPECT_NEAR(t[0], mirrored ? -nx : nx, 2e-2);
        EXPECT_NEAR(t[1], ny, 2e-2);
        EXPECT_NEAR(t[2], nz, 2e-2);
    }
}

// Roughness and metallic from the metallic-roughness texture (green, blue) into
// scene.material, and alpha MASK cutting the quad where the checker's alpha is below the
// cutoff: the cut pixels are sky in both renders.
TEST_F(TexturesOnDevice, MetallicRoughnessAndAlphaMaskMatchTheTracer) {
    png("mr", checker(4, 1, {0, 0.8f, 0.2f, 1}, {0, 0.3f, 0.9f, 1}));
    png("a", checker(4, 1, {1, 1, 1, 1}, {1, 1, 1, 0.2f}));
    QuadFile q;
    q.material()["pbrMetallicRoughness"] = {
        {"metallicFactor", 1.0},
        {"roughnessFactor", 1.0},
        {"metallicRoughnessTexture", {{"index", q.texture("mr", {{"magFilter", 9728}})}}},
        {"baseColorTexture", {{"index", q.texture("a", {{"magFilter", 9728}})}}}};
    q.material()["alphaMode"] = "MASK";
    const Renders r = render(q);
    size_t hits = 0, cut = 0, coverage_bad = 0, pbr_bad = 0, pixels = 0;
    for (uint32_t y = 1; y + 1 < 95; ++y)
        for (uint32_t x = 1; x + 1 < 95; ++x) {
            const bool truth_hit = r.truth.depth.at(x, y)[0] < 1e9f;
            const bool gpu_hit = r.depth.at(x, y)[0] < 1e9f;
            // Only pixels whose 3x3 neighbourhood agrees in the truth: cut edges are edges.
            bool uniform = true;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    uniform = uniform &&
                              (r.truth.depth.at(uint32_t(int(x) + dx), uint32_t(int(y) + dy))[0] <
                               1e9f) == truth_hit;
            if (!uniform) continue;
            ++pixels;
            coverage_bad += truth_hit != gpu_hit;
            hits += truth_hit;
            // A cut pixel inside the quad's outline (the quad spans 69% of the view).
            cut += !truth_hit && x > 20 && x < 75 && y > 20 && y < 75;
            if (truth_hit && gpu_hit) {
                const float* m = r.material.at(x, y);
                const float* t = r.truth.pbr.at(x, y);
                pbr_bad += std::fabs(m[0] - t[0]) > 0.01 || std::fabs(m[1] - t[1]) > 0.01;
            }
        }
    EXPECT_GT(hits, 500u);
    EXPECT_GT(cut, 500u) << "the mask cuts half the checker away";
    EXPECT_EQ(coverage_bad, 0u) << "of " << pixels;
    // Nearest filtering: a pixel centre within float noise of a texel edge may go either way.
    EXPECT_LE(pbr_bad, hits / 100) << "of " << hits;
}

// The Khronos sample models Debian installs (assimp-testmodels, scripts/install-deps.sh):
// BoxTextured as .gltf and .glb draws its Cesium logo texture, not one flat grey, and
// matches the tracer; so does TextureTransformTest (KHR_texture_transform on every square).
TEST_F(TexturesOnDevice, BoxTexturedSampleModelIsDrawnWithItsTexture) {
    const std::string root = "/usr/share/assimp/models/glTF2/";
    for (const char* file :
         {"BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
          "textureTransform/TextureTransformTest.gltf"}) {
        SCOPED_TRACE(file);
        const std::string path = root + file;
        ASSERT_TRUE(std::filesystem::exists(path))
            << path << " is missing: install assimp-testmodels (make deps)";
        scene::Scene s = scene::load_gltf(path);
        // The G-buffer's ambient term darkens metals (1 - metallic / 2), the Lambertian
        // tracer's does not: the comparison is of the textures, so the metals go.
        for (scene::Material& m : s.materials)
            m.metallic = 0;
        const Renders r = render(s, 128);
        const auto px = interior(r.truth);
        ASSERT_GT(px.size(), 1000u);
        EXPECT_GT(colour_spread(r.color, px), 0.3) << "textured, not flat";
        const ColourError e = colour_error(r.color, r.truth.color, px);
        EXPECT_LT(e.mean, 0.01) << "worst " << e.worst;
        EXPECT_LT(e.over, 0.02) << "worst " << e.worst;
    }
}
