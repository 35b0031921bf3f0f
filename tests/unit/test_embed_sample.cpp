// The embedding sample (samples/embed), run as a host would run it: its own device, its own
// HDR image filled on the GPU, the default graph recorded into its command buffers with two
// frames in flight. Its first frame must match the CLI's on the same input within one code
// in 8 bits, with zero validation and synchronisation-validation messages (the sample fails
// on any; ctest's environment turns them on).
#include "engine/io/png.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <algorithm>
#include <cmath>

using namespace ag;

namespace {
class EmbedSample : public test::ScratchDir {
  protected:
    // The sample with its output image in `out_format` (empty: the graph's, rgba32f) against
    // the CLI on the sample's first frame.
    void matches_the_cli(const std::string& out_format);
};
} // namespace

void EmbedSample::matches_the_cli(const std::string& out_format) {
    const auto sample = test::run_command(
        test::shell_quote(AG_EMBED_SAMPLE_PATH) + " --out " + test::shell_quote(file("")) +
        " --size 96x64 --frames 4" + (out_format.empty() ? "" : " --out-format " + out_format));
    ASSERT_EQ(sample.status, 0) << sample.out;
    EXPECT_NE(sample.out.find("afterglow-embed: ok"), std::string::npos) << sample.out;
    EXPECT_EQ(sample.out.find("[validation]"), std::string::npos) << sample.out;

    const auto cli =
        test::run_cli({"run", "--input", file("frame.exr"), "--output", file("cli.png")});
    ASSERT_EQ(cli.status, 0) << cli.out;
    const Image a = read_png(file("embed.png")), b = read_png(file("cli.png"));
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    ASSERT_EQ(a.channels, b.channels);
    float worst = 0;
    for (size_t i = 0; i < a.data.size(); ++i)
        worst = std::max(worst, std::abs(a.data[i] - b.data[i]) * 255.0f);
    // The same graph, shaders and device on the same input: one code of rounding at most.
    EXPECT_LE(worst, 1.0f);
    // Not trivially equal: the frame has a light, a gradient and bloom around it.
    float lo = 1, hi = 0;
    for (float v : a.data) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    EXPECT_GT(hi - lo, 0.3f);
}

TEST_F(EmbedSample, FirstFrameMatchesTheCliWithinOneCode) {
    matches_the_cli("");
}

// Host outputs in the host's own formats: RGBA8 UNORM is written by the graph's last pass
// directly; sRGB and BGRA8 cannot be storage images, so the compiler adds a copy (and, for
// BGRA, a swizzle fused into the last chain). The 8-bit image holds the gamma node's
// display-encoded values, as the CLI's PNG does: one code of rounding at most.
TEST_F(EmbedSample, Rgba8HostOutputMatchesTheCli) {
    matches_the_cli("rgba8");
}

TEST_F(EmbedSample, SrgbHostOutputMatchesTheCli) {
    matches_the_cli("srgb");
}

TEST_F(EmbedSample, Bgra8SrgbHostOutputMatchesTheCli) {
    matches_the_cli("bgra8_srgb");
}
