// The ocio node against OpenColorIO's own CPU processor on the same pixels (the values the
// shader read: the sanitised input, exported), through the real builder, compiler and
// executor on lavapipe. The config is tests/data/ocio/config.ocio, written for these tests:
// a matrix, a log curve with a linear toe, a 3D LUT (.cube, tetrahedral), a 1D LUT (.spi1d)
// and a look (CDL). Inputs: HDR values from 2^-12 to 2^6, greys, black, NaN and +-Inf (which
// the graph's input sanitiser turns into 0, 65504 and 0), and negatives (a matrix's output
// on saturated colours, fed to a second ocio node).
//
// Thresholds, shader path (both sides evaluate the same ops in fp32):
//  - the RGBA16F output rounds to nearest or toward zero: one fp16 ulp of the value;
//  - OCIO's CPU processor evaluates log and pow with its own SSE approximations, the
//    shader with lavapipe's, and a LUT's slope amplifies the difference: 1e-4 absolute on
//    curve outputs (a quarter of an 8-bit code; measured, the ulp alone covers it), 1e-5
//    relative on values that went through a matrix only.
// Baked path: the lattice's interpolation error, stated by the test (it is the method's).
#include "engine/base/error.h"
#include "engine/io/half.h"
#include "engine/metrics/ciede2000.h"
#include "support/graph_run.h"
#include "support/input_error.h"
#include "support/vulkan_test.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#if AG_HAVE_OCIO
#include <OpenColorIO/OpenColorIO.h>
namespace OCIO = OCIO_NAMESPACE;
#endif

namespace fs = std::filesystem;

namespace ag {
namespace {

#define EXPECT_HAS(haystack, needle)                                                               \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos)                               \
        << "expected to find: " << (needle) << "\nin: " << (haystack)

const std::string kDir = std::string(AG_TEST_DATA_DIR) + "/ocio";
const std::string kConfig = kDir + "/config.ocio";

// One ocio node on scene.color (params: the JSON object's members), or two in a row.
std::string graph_of(const std::string& params, const std::string& second = "") {
    std::string g = R"({"version": "1.0", "passes": [{"id": "a", "type": "ocio", "inputs": )"
                    R"({"color": "scene.color"}, "params": {)" +
                    params + "}}";
    if (!second.empty())
        g += R"(, {"id": "b", "type": "ocio", "inputs": {"color": "a.color"}, "params": {)" +
             second + "}}";
    return g + R"(], "outputs": {"final": ")" + (second.empty() ? "a" : "b") + R"(.color"}})";
}
// Graph configs name the OCIO config relative to themselves (and may not leave their folder).
std::string with_config(const std::string& params) {
    return "\"config\": \"config.ocio\", " + params;
}

#if AG_HAVE_OCIO

// 64x32 pixels: log-spaced HDR colours (exact in fp16), greys, black, NaN and Inf.
Image test_pixels() {
    Image img(64, 32, 4, 1.0f);
    std::mt19937 rng(28);
    std::uniform_int_distribution<int> mant(1024, 2047), ex(-12, 6);
    for (size_t i = 0; i < size_t(img.width) * img.height; ++i)
        for (int c = 0; c < 3; ++c)
            img.data[4 * i + c] = float(std::ldexp(mant(rng) / 2048.0, ex(rng)));
    for (uint32_t x = 0; x < img.width; ++x) { // row 0: greys from 2^-12 to 2^6, then black
        const float v = x < 57 ? float(std::exp2(-12.0 + x / 3.0)) : 0.0f;
        for (int c = 0; c < 3; ++c)
            img.data[4 * x + c] = half_to_float(float_to_half(v));
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    const float odd[4][3] = {
        {nan, 0.5f, 0.5f}, {inf, 0.2f, 0.1f}, {0.3f, -inf, 1.0f}, {nan, nan, nan}};
    for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 3; ++c)
            img.data[4 * (64 + k) + c] = odd[k][c];
    return img;
}

// What the node does around OCIO: sanitise both ends (shaders/include/ocio_main.glsl).
float sanitize(float v) {
    return std::isnan(v) ? 0.0f : std::clamp(v, -65504.0f, 65504.0f);
}

Image cpu_apply(const OCIO::ConstProcessorRcPtr& proc, Image img) {
    for (float& v : img.data)
        v = sanitize(v);
    OCIO::PackedImageDesc desc(img.data.data(), long(img.width), long(img.height), 4);
    proc->getDefaultCPUProcessor()->apply(desc);
    for (float& v : img.data)
        v = sanitize(v);
    return img;
}

OCIO::ConstConfigRcPtr test_config() {
    return OCIO::Config::CreateFromFile(kConfig.c_str());
}

OCIO::ConstProcessorRcPtr display_view(const std::string& view, const std::string& look = "") {
    const OCIO::ConstConfigRcPtr cfg = test_config();
    OCIO::DisplayViewTransformRcPtr dv = OCIO::DisplayViewTransform::Create();
    dv->setSrc("linear");
    dv->setDisplay("sRGB");
    dv->setView(view.c_str());
    OCIO::LegacyViewingPipelineRcPtr vp = OCIO::LegacyViewingPipeline::Create();
    vp->setDisplayViewTransform(dv);
    if (!look.empty()) {
        vp->setLooksOverrideEnabled(true);
        vp->setLooksOverride(look.c_str());
    }
    return vp->getProcessor(cfg, cfg->getCurrentContext());
}

struct Errors {
    double max_abs = 0, rmse = 0, max_excess = 0; // excess: over the allowed error
    double de_mean = 0, de_max = 0;
};

// RGB errors of `got` against `truth`; `allowed(truth)` the tolerance of each value.
template <class Allowed>
Errors errors_of(const Image& got, const Image& truth, Allowed allowed, bool display = false) {
    Errors e;
    double sq = 0;
    size_t n = 0;
    for (size_t i = 0; i < size_t(got.width) * got.height; ++i)
        for (int c = 0; c < 3; ++c) {
            const double t = truth.data[4 * i + c], d = std::abs(got.data[4 * i + c] - t);
            e.max_abs = std::max(e.max_abs, d);
            e.max_excess = std::max(e.max_excess, d - allowed(t));
            sq += d * d;
            ++n;
        }
    e.rmse = std::sqrt(sq / double(n));
    if (display) {
        const std::vector<float> de = metrics::ciede2000_map(got, truth);
        for (float v : de) {
            e.de_mean += v / double(de.size());
            e.de_max = std::max(e.de_max, double(v));
        }
    }
    return e;
}

double ulp16(double v) {
    return test::half_ulp(v);
}

// Building the graph is enough for every error (no device work).
std::string build_error(const std::string& json, ErrorKind kind,
                        const std::string& graph_path = kDir + "/g.json") {
    return test::error_of(
        [&] {
            config::SceneInfo scene;
            scene.width = scene.height = 8;
            config::build_graph(config::parse(json, graph_path), scene);
        },
        kind);
}

class Ocio : public test::VulkanTest {
  protected:
    // test::run_graph reads its graph as "test.json" of the working directory: the test
    // config's folder, for the relative `config`.
    void SetUp() override {
        VulkanTest::SetUp();
        cwd_ = fs::current_path();
        fs::current_path(kDir);
    }
    // Runs the graph; returns {output, the input the first node read}.
    std::pair<Image, Image> run(const std::string& json,
                                const std::vector<std::string>& more = {}) {
        std::vector<std::string> exports = {"scene.color.sanitized"};
        exports.insert(exports.end(), more.begin(), more.end());
        last_ = test::run_graph(*ctx, *shaders, json, test_pixels(), exports);
        // run_graph uploads no node data: the LUTs go in as Pipeline::run puts them, and the
        // frame runs again (uploads stay in staging from frame to frame).
        for (const nodes::ConstantData& c : last_.built.constants)
            last_.exec->upload_buffer(c.resource, c.bytes.data(), c.bytes.size());
        last_.exec->run();
        return {last_.output(), last_.image("scene.color.sanitized")};
    }
    void TearDown() override {
        last_ = {}; // its executor before the device
        fs::current_path(cwd_);
        VulkanTest::TearDown();
    }
    test::GraphRun last_;
    fs::path cwd_;
};

TEST_F(Ocio, MatrixConversionMatchesTheCpuProcessorAndKeepsNegatives) {
    auto [out, in] = run(graph_of(with_config(R"("src": "linear", "dst": "rec709_linear")")));
    const Image truth = cpu_apply(test_config()->getProcessor("linear", "rec709_linear"), in);
    const Errors e = errors_of(out, truth, [](double t) { return ulp16(t) + 1e-5 * std::abs(t); });
    EXPECT_LE(e.max_excess, 0.0) << "max " << e.max_abs << " rmse " << e.rmse;
    // Saturated AP1 colours leave Rec.709 below zero, and the node passes them on.
    EXPECT_LT(*std::min_element(truth.data.begin(), truth.data.end()), -0.01f);
    EXPECT_LT(*std::min_element(out.data.begin(), out.data.end()), -0.01f);
    // The NaN pixel came in as 0 and left finite.
    for (float v : out.data)
        ASSERT_TRUE(std::isfinite(v));
}

TEST_F(Ocio, LogCurveTakesNegativesThroughItsLinearToe) {
    // a: linear -> Rec.709 (negatives), b: Rec.709 -> log, whose input b read is a's output.
    auto [out, in] = run(graph_of(with_config(R"("src": "linear", "dst": "rec709_linear")"),
                                  with_config(R"("src": "rec709_linear", "dst": "log")")),
                         {"a.color"});
    const Image mid = last_.image("a.color");
    const Image truth = cpu_apply(test_config()->getProcessor("rec709_linear", "log"), mid);
    const Errors e = errors_of(out, truth, [](double t) { return ulp16(t) + 1e-4; });
    EXPECT_LE(e.max_excess, 0.0) << "max " << e.max_abs << " rmse " << e.rmse;
    EXPECT_LT(*std::min_element(mid.data.begin(), mid.data.end()), -0.01f);
    EXPECT_LT(*std::min_element(truth.data.begin(), truth.data.end()), 0.2f); // the toe's range
}

TEST_F(Ocio, FilmViewWithLookMatchesTheCpuProcessor) {
    // log curve, CDL look in log, 3D LUT (tetrahedral), 1D LUT: display-encoded values.
    auto [out, in] =
        run(graph_of(with_config(R"("display": "sRGB", "view": "Film", "look": "warm")")));
    const Image truth = cpu_apply(display_view("Film", "warm"), in);
    const Errors e = errors_of(
        out, truth, [](double t) { return ulp16(t) + 1e-4; }, true);
    EXPECT_LE(e.max_excess, 0.0) << "max " << e.max_abs << " rmse " << e.rmse;
    // Display-referred: a difference under a just-noticeable one (dE2000 of 1) everywhere.
    EXPECT_LT(e.de_max, 0.5) << "mean " << e.de_mean;
    std::printf("[ocio] shader, sRGB/Film + warm: max %.3g rmse %.3g dE2000 mean %.3g max %.3g\n",
                e.max_abs, e.rmse, e.de_mean, e.de_max);
    // The look changed the picture (the test would pass without it otherwise).
    const Image plain = cpu_apply(display_view("Film"), in);
    EXPECT_GT(errors_of(plain, truth, [](double) { return 0.0; }).max_abs, 0.02);
}

TEST_F(Ocio, StandardViewAndTheDefaultView) {
    // No src (the scene_linear role), no view (the display's default, Film) and then the
    // named Standard view: matrix, range clamp, 1D LUT.
    auto [out, in] = run(graph_of(with_config(R"("display": "sRGB", "view": "Standard")")));
    const Image truth = cpu_apply(display_view("Standard"), in);
    const Errors e = errors_of(
        out, truth, [](double t) { return ulp16(t) + 1e-4; }, true);
    EXPECT_LE(e.max_excess, 0.0) << "max " << e.max_abs << " rmse " << e.rmse;
    auto [def, in2] = run(graph_of(with_config(R"("display": "sRGB")")));
    const Image film = cpu_apply(display_view("Film"), in2);
    EXPECT_LE(errors_of(def, film, [](double t) { return ulp16(t) + 1e-4; }).max_excess, 0.0);
}

TEST_F(Ocio, BakedLutStatesItsError) {
    auto [out, in] = run(graph_of(
        with_config(R"("display": "sRGB", "view": "Film", "look": "warm", "method": "baked")")));
    const Image truth = cpu_apply(display_view("Film", "warm"), in);
    const Errors e = errors_of(
        out, truth, [](double) { return 0.0; }, true);
    std::printf(
        "[ocio] baked 33^3, sRGB/Film + warm: max %.3g rmse %.3g dE2000 mean %.3g max %.3g\n",
        e.max_abs, e.rmse, e.de_mean, e.de_max);
    // A 33^3 lattice over 20 stops (0.65 stop a cell) through a 9^3 film LUT: the measured
    // error (max 0.0174, RMSE 5.7e-4) with margin; a shaper off by one cell gave 0.048 and 0.024.
    EXPECT_LT(e.max_abs, 0.02);
    EXPECT_LT(e.rmse, 0.0015);
    EXPECT_LT(e.de_max, 2.0); // 1.39 measured
}

// OCIO 2.1's shader for an exposure/contrast transform reads uniforms (its dynamic
// properties): `auto` bakes it, `shader` says why it cannot.
TEST_F(Ocio, DynamicPropertiesFallBackToTheBakedLut) {
    auto [out, in] = run(graph_of(with_config(R"("src": "linear", "dst": "graded")")));
    const auto& passes = last_.built.graph.passes();
    EXPECT_TRUE(std::any_of(passes.begin(), passes.end(),
                            [](const graph::Pass& p) { return p.label() == "ocio_baked.comp"; }));
    const Image truth = cpu_apply(test_config()->getProcessor("linear", "graded"), in);
    // The baked LUT's domain ends at its shaper's top, 0.18 * 2^10 (it holds the top's value
    // above): the +Inf pixel (65504 after the input) is outside, and left out.
    Image got = out;
    int outside = 0;
    for (size_t i = 0; i < size_t(in.width) * in.height; ++i)
        if (std::max({in.data[4 * i], in.data[4 * i + 1], in.data[4 * i + 2]}) > 0.18 * 1024) {
            for (int c = 0; c < 3; ++c)
                got.data[4 * i + c] = truth.data[4 * i + c];
            ++outside;
        }
    EXPECT_EQ(outside, 1);
    // The lattice interpolates linearly in the shaper's log2 coordinate, where this output,
    // C x^1.2, is an exponential: over a cell of h = 1.2 ln2 * 20/31 stops = 0.54 its
    // relative error is at most h^2 / 8 = 3.6 % (measured 3.65 %, at mid-cell), plus the
    // output's fp16 ulp. (A display transform is close to linear in log2, so its error is
    // far smaller; a scene-linear output wants a bigger lattice or a narrower range.)
    const Errors e =
        errors_of(got, truth, [](double t) { return ulp16(t) + 0.038 * std::abs(t) + 1e-5; });
    EXPECT_LE(e.max_excess, 0.0) << "max " << e.max_abs << " rmse " << e.rmse;
    double worst = 0;
    for (size_t i = 0; i < got.data.size(); ++i)
        if (i % 4 != 3 && truth.data[i] > 0.01)
            worst = std::max(worst, double(std::abs(got.data[i] - truth.data[i]) / truth.data[i]));
    std::printf("[ocio] baked exposure/contrast: largest relative error %.3g\n", worst);
    const std::string m = build_error(
        graph_of(with_config(R"("src": "linear", "dst": "graded", "method": "shader")")),
        ErrorKind::Config);
    EXPECT_HAS(m, "pass 'a', params.method: shader");
    EXPECT_HAS(m, "dynamic properties");
}

TEST_F(Ocio, OcioEnvironmentVariableNamesTheConfig) {
    ::setenv("OCIO", kConfig.c_str(), 1);
    auto [out, in] = run(graph_of(R"("src": "linear", "dst": "log")"));
    ::unsetenv("OCIO");
    const Image truth = cpu_apply(test_config()->getProcessor("linear", "log"), in);
    EXPECT_LE(errors_of(out, truth, [](double t) { return ulp16(t) + 1e-4; }).max_excess, 0.0);
    const std::string m = test::error_of([&] { run(graph_of(R"("src": "linear", "dst": "log")")); },
                                         ErrorKind::Config);
    EXPECT_HAS(m, "$OCIO is not set");
}

TEST(OcioErrors, UnknownNamesAreConfigErrorsNamingTheParameterAndTheFile) {
    struct Case {
        std::string params, where, name;
    } cases[] = {
        {R"("src": "linear", "dst": "rec2020")", "params.dst", "'rec2020'"},
        {R"("src": "lin", "dst": "log")", "params.src", "'lin'"},
        {R"("display": "P3")", "params.display", "'P3'"},
        {R"("display": "sRGB", "view": "Filmic")", "params.view", "'Filmic'"},
        {R"("display": "sRGB", "look": "+warm, -cold")", "params.look", "'cold'"},
        {R"("src": "linear", "dst": "log", "look": "teal")", "params.look", "'teal'"},
    };
    for (const Case& c : cases) {
        const std::string m = build_error(graph_of(with_config(c.params)), ErrorKind::Config);
        EXPECT_HAS(m, "pass 'a', " + c.where);
        EXPECT_HAS(m, c.name);
        EXPECT_HAS(m, kConfig);
        EXPECT_HAS(m, "it has: ");
    }
    EXPECT_HAS(
        build_error(graph_of(with_config(R"("dst": "log", "display": "sRGB")")), ErrorKind::Config),
        "either dst");
    EXPECT_HAS(
        build_error(graph_of(with_config(R"("view": "Film", "dst": "log")")), ErrorKind::Config),
        "view needs a display");
}

TEST(OcioErrors, BadConfigFilesAreInputErrorsNamingTheFile) {
    const fs::path dir =
        fs::temp_directory_path() / ("afterglow-ocio-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const auto write = [&](const std::string& name, const std::string& text) {
        std::ofstream(dir / name) << text;
        return (dir / name).string();
    };
    std::ifstream good(kConfig);
    const std::string text((std::istreambuf_iterator<char>(good)), {});
    const std::string cut = write("cut.ocio", text.substr(0, text.find("colorspaces:") + 40));
    const std::string yaml = write("yaml.ocio", "ocio_profile_version: 2\nroles: [a: {\n");
    std::string missing_lut = text;
    missing_lut.replace(missing_lut.find("film.cube"), 9, "gone.cube");
    const std::string lut = write("lut.ocio", missing_lut);
    fs::create_directories(dir / "luts");
    fs::copy_file(fs::path(kConfig).parent_path() / "luts/display.spi1d",
                  dir / "luts/display.spi1d", fs::copy_options::overwrite_existing);
    write("luts/film.cube", "LUT_3D_SIZE 9\n0 0 0\n1 2\n");
    const std::string bad_cube = write("cube.ocio", text);
    struct Case {
        std::string file, params, says;
    } cases[] = {
        {"absent.ocio", R"("dst": "log")", "absent.ocio"},
        {cut, R"("dst": "log")", "cut.ocio"},
        {yaml, R"("dst": "log")", "line"},
        {lut, R"("display": "sRGB", "view": "Film")", "gone.cube"},
        {bad_cube, R"("display": "sRGB", "view": "Film")", "film.cube"},
    };
    for (const Case& c : cases) {
        const std::string m = build_error(
            graph_of("\"config\": \"" + fs::path(c.file).filename().string() + "\", " + c.params),
            ErrorKind::InputData, (dir / "g.json").string());
        EXPECT_HAS(m, "pass 'a'");
        EXPECT_HAS(m, c.says);
        std::printf("[ocio] %s\n", m.c_str());
        EXPECT_EQ(m.find('\x1b'), std::string::npos);
    }
    fs::remove_all(dir);
}

#else // built without OpenColorIO

TEST(OcioAbsent, TheNodeSaysAfterglowWasBuiltWithoutIt) {
    const std::string m = test::error_of(
        [&] {
            config::SceneInfo scene;
            scene.width = scene.height = 8;
            config::build_graph(config::parse(graph_of(with_config(R"("dst": "log")")), "g.json"),
                                scene);
        },
        ErrorKind::Config);
    EXPECT_HAS(m, "afterglow was built without OpenColorIO; install libopencolorio-dev");
}

#endif

} // namespace
} // namespace ag
