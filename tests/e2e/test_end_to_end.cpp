// Whole graphs on lavapipe against an fp64 CPU reference of the same three nodes
// (sanitise → exposure → ACES fitted → sRGB), through the embedding API and the CLI.
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/io/exr.h"
#include "engine/io/png.h"
#include "engine/pipeline.h"
#include "engine/scene/test_frame.h"
#include "support/reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <unistd.h>

using namespace ag;
namespace fs = std::filesystem;

namespace {

const std::string kGraph = std::string(AG_TEST_DATA_DIR) + "/e2e_graph.json";
constexpr double kCompensationEv = 0.5; // as in e2e_graph.json

// The display-encoded value of one channel, in fp64.
void reference_pixel(const float* in, double out[3]) {
    const double scale = std::exp2(kCompensationEv);
    double c[3];
    for (int i = 0; i < 3; ++i)
        c[i] = ref::sanitize(in[i]) * scale;
    double t[3];
    ref::aces_fitted(c, t);
    for (int i = 0; i < 3; ++i)
        out[i] = ref::srgb_encode(t[i]);
}

// A frame with a bit of everything: the test frame plus NaN, Inf, -Inf, 65504, negatives.
Image hard_frame(uint32_t w, uint32_t h, unsigned seed) {
    Image img = make_test_frame(w, h);
    std::mt19937 rng(seed);
    const float specials[] = {std::numeric_limits<float>::quiet_NaN(),
                              std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(),
                              65504.0f,
                              1e6f,
                              -3.0f,
                              0.0f};
    const size_t n = img.pixel_count();
    for (size_t k = 0; k < std::max<size_t>(1, n / 50); ++k) {
        const size_t px = rng() % n;
        img.data[px * 4 + rng() % 3] = specials[rng() % std::size(specials)];
    }
    return img;
}

struct Compare {
    double max_codes = 0;
    double mean_codes = 0;
    double exact_fraction = 0;
};

// GPU output (display-encoded floats) against the reference, in 8-bit codes.
Compare compare_codes(const Image& input, const Image& output, bool quantised) {
    Compare c;
    size_t exact = 0, total = 0;
    for (uint32_t y = 0; y < input.height; ++y)
        for (uint32_t x = 0; x < input.width; ++x) {
            double want[3];
            reference_pixel(input.at(x, y), want);
            for (int i = 0; i < 3; ++i) {
                const double got = output.at(x, y)[i];
                EXPECT_TRUE(std::isfinite(got)) << "pixel " << x << "," << y;
                const double want_code = std::round(want[i] * 255.0);
                const double got_code = quantised ? std::round(got * 255.0) : got * 255.0;
                const double d = quantised ? std::abs(got_code - want_code)
                                           : std::abs(got_code - want[i] * 255.0);
                c.max_codes = std::max(c.max_codes, d);
                c.mean_codes += d;
                exact += quantised ? d == 0 : d < 0.5;
                ++total;
            }
        }
    c.exact_fraction = double(exact) / double(total);
    c.mean_codes /= double(total);
    return c;
}

class EndToEnd : public test::VulkanTest {};

} // namespace

// Tolerance: three fp16 roundings (sanitise, exposure, tonemap outputs) give a relative
// error below 3·2^-11 ≈ 1.5e-3 before the sRGB curve. Measured on lavapipe: mean 0.026
// to 0.065 and max 0.35 of an 8-bit code before quantisation (the mean grows with the
// share of mid-tones); the bounds leave about 2x room.
TEST_F(EndToEnd, MatchesTheFp64ReferenceAtHardSizes) {
    const struct { uint32_t w, h; } sizes[] = {{1, 1}, {3, 7}, {64, 64}, {513, 257}};
    for (auto s : sizes) {
        const Image in = hard_frame(s.w, s.h, s.w * 31 + s.h);
        config::SceneInfo scene;
        scene.width = s.w;
        scene.height = s.h;
        Pipeline p(*ctx, *shaders, config::load_file(kGraph), scene);
        p.run({in, {}, {}});
        const Image out = p.output("final");
        ASSERT_EQ(out.width, s.w);
        ASSERT_EQ(out.height, s.h);
        const Compare c = compare_codes(in, out, false);
        EXPECT_LT(c.max_codes, 0.75) << s.w << "x" << s.h;
        EXPECT_LT(c.mean_codes, 0.15) << s.w << "x" << s.h;
        std::printf("%ux%u: max %.3f mean %.4f codes\n", s.w, s.h, c.max_codes, c.mean_codes);
    }
}

TEST_F(EndToEnd, AliasingOnAndOffGiveIdenticalPixels) {
    const Image in = hard_frame(97, 41, 3);
    config::SceneInfo scene;
    scene.width = in.width;
    scene.height = in.height;
    config::GraphConfig c = config::load_file(kGraph);
    // Unfused, so that the graph has intermediates to alias.
    Pipeline on(*ctx, *shaders, c, scene, {.aliasing = true, .fusion = false});
    Pipeline off(*ctx, *shaders, c, scene, {.aliasing = false, .fusion = false});
    ASSERT_LT(on.plan().physicals.size(), off.plan().physicals.size()); // aliasing did something
    on.run({in, {}, {}});
    off.run({in, {}, {}});
    EXPECT_EQ(on.output("final").data, off.output("final").data);
}

TEST_F(EndToEnd, RerunsAreDeterministicAndFollowNewInput) {
    config::SceneInfo scene;
    scene.width = 16;
    scene.height = 8;
    Pipeline p(*ctx, *shaders, config::load_file(kGraph), scene);
    const Image a = hard_frame(16, 8, 1);
    Image b = a;
    for (float& v : b.data)
        v *= 0.25f;
    p.run({a, {}, {}});
    const Image first = p.output("final");
    p.run({b, {}, {}});
    const Image second = p.output("final");
    p.run({a, {}, {}});
    EXPECT_EQ(p.output("final").data, first.data);
    EXPECT_NE(second.data, first.data);
    ASSERT_EQ(p.timings().size(), p.plan().steps.size());
    for (const auto& t : p.timings())
        EXPECT_GE(t.ms, 0.0) << t.name;
    EXPECT_GT(p.gpu_frame_ms(), 0.0);
}

TEST_F(EndToEnd, WrongSizedFrameIsAnInputError) {
    config::SceneInfo scene;
    scene.width = 16;
    scene.height = 8;
    Pipeline p(*ctx, *shaders, config::load_file(kGraph), scene);
    try {
        p.run({Image(8, 8, 4), {}, {}});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::InputData);
        EXPECT_NE(std::string(e.what()).find("8x8"), std::string::npos);
    }
}

// The CLI end to end: EXR in, PNG out, compared in 8-bit codes.
TEST(EndToEndCli, ExrInPngOut) {
    const fs::path dir = fs::temp_directory_path() / ("ag_e2e_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const Image in = hard_frame(37, 23, 9);
    write_exr((dir / "in.exr").string(), in, /*half=*/false);
    const std::string cmd = std::string(AG_CLI_PATH) + " run --graph " + kGraph + " --input " +
                            (dir / "in.exr").string() + " --output " + (dir / "out.png").string() +
                            " > " + (dir / "log.txt").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const Image out = read_png((dir / "out.png").string());
    ASSERT_EQ(out.width, in.width);
    // After quantisation a value within e of a code boundary flips with probability ~2e:
    // at most one code off, and most codes exact.
    const Compare c = compare_codes(in, out, true);
    EXPECT_LE(c.max_codes, 1.0);
    EXPECT_GT(c.exact_fraction, 0.8);
    fs::remove_all(dir);
}
