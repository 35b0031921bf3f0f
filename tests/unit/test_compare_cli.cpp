// `afterglow compare A B` (samples/cli/compare_command.cpp) as a user's CI runs it: the
// printed metrics are the library's, thresholds set the exit code, the heatmap is the
// error map, and bad input of each kind gets its exit code and names the file.
#include "engine/io/exr.h"
#include "engine/io/png.h"
#include "engine/metrics/colour.h"
#include "engine/metrics/compare.h"
#include "engine/metrics/flip.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

using namespace ag;
using namespace ag::test;

namespace {

// A 64x48 picture: a gradient, a bright square, some texture.
Image picture(float square) {
    Image img(64, 48, 3);
    for (uint32_t y = 0; y < 48; ++y)
        for (uint32_t x = 0; x < 64; ++x) {
            float* p = img.at(x, y);
            p[0] = x / 63.0f;
            p[1] = 0.3f + 0.2f * float((x * 7 + y * 3) % 5) / 5.0f;
            p[2] = y / 47.0f;
            if (x >= 20 && x < 36 && y >= 16 && y < 32) p[0] = p[1] = square;
        }
    return img;
}

// The value printed on the line "name value".
double printed(const std::string& out, const std::string& name) {
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);)
        if (line.rfind(name + " ", 0) == 0) return std::strtod(line.c_str() + name.size(), nullptr);
    ADD_FAILURE() << name << " not printed in:\n" << out;
    return NAN;
}

class CompareCli : public ScratchDir {
  protected:
    // a.png (the square at 0.8) and b.png (the square at `square`) in the scratch directory.
    std::pair<std::string, std::string> two_pictures(float square) {
        write_png(file("a.png"), picture(0.8f));
        write_png(file("b.png"), picture(square));
        return {file("a.png"), file("b.png")};
    }
};

} // namespace

TEST_F(CompareCli, IdenticalImagesScoreZeroAndPass) {
    const std::string a = file("a.png");
    write_png(a, picture(0.8f));
    const CommandResult r =
        run_cli({"compare", a, a, "--threshold", "flip_mean=0", "--threshold", "ssim=1"});
    EXPECT_EQ(r.status, 0) << r.out;
    for (const char* m : {"rmse", "max", "de2000_mean", "de2000_p95", "de2000_p99", "flip_mean",
                          "flip_p95", "flip_p99"})
        EXPECT_EQ(printed(r.out, m), 0.0) << m;
    EXPECT_EQ(printed(r.out, "ssim"), 1.0);
    EXPECT_NE(r.out.find("LDR-FLIP"), std::string::npos) << r.out;
}

TEST_F(CompareCli, PrintsTheLibrarysMetrics) {
    const auto [a, b] = two_pictures(0.6f);
    const CommandResult r = run_cli({"compare", a, b});
    ASSERT_EQ(r.status, 0) << r.out;
    // What the files hold after 8-bit rounding, through the library directly.
    const metrics::Comparison c =
        metrics::compare(read_png(a), metrics::Encoding::Display, read_png(b),
                         metrics::Encoding::Display, metrics::default_ppd());
    // Printed to 6 significant digits.
    auto near = [](double v) { return std::abs(v) * 1e-5 + 1e-9; };
    EXPECT_NEAR(printed(r.out, "rmse"), c.rmse, near(c.rmse));
    EXPECT_NEAR(printed(r.out, "max"), c.max_abs, near(c.max_abs));
    EXPECT_NEAR(printed(r.out, "de2000_p99"), c.de2000.p99, near(c.de2000.p99));
    EXPECT_NEAR(printed(r.out, "flip_mean"), c.flip.mean, near(c.flip.mean));
    EXPECT_NEAR(printed(r.out, "flip_p95"), c.flip.p95, near(c.flip.p95));
    EXPECT_NEAR(printed(r.out, "ssim"), c.ssim, near(c.ssim));
    // The difference is a 16x16 square of 64x48: a visible one, and a local one.
    EXPECT_GT(c.flip.max, 0.3);
    EXPECT_GT(c.de2000.max, 10.0);
    EXPECT_LT(c.flip.mean, c.flip.max / 2);
    EXPECT_LT(c.ssim, 0.99);
}

TEST_F(CompareCli, ThresholdsSetTheExitCode) {
    const auto [a, b] = two_pictures(0.7f);
    const CommandResult base = run_cli({"compare", a, b});
    ASSERT_EQ(base.status, 0) << base.out;
    const double flip = printed(base.out, "flip_mean"), ssim = printed(base.out, "ssim");
    auto with = [&](const std::string& t) { return run_cli({"compare", a, b, "--threshold", t}); };
    EXPECT_EQ(with("flip_mean=" + std::to_string(flip * 1.01)).status, 0);
    const CommandResult over = with("flip_mean=" + std::to_string(flip * 0.99));
    EXPECT_EQ(over.status, 1) << over.out;
    EXPECT_NE(over.out.find("flip_mean"), std::string::npos) << over.out;
    EXPECT_NE(over.out.find("above the threshold"), std::string::npos) << over.out;
    // SSIM is better when higher: a threshold above it fails, one below passes.
    EXPECT_EQ(with("ssim=" + std::to_string(ssim - 0.001)).status, 0);
    const CommandResult low = with("ssim=" + std::to_string(ssim + 0.001));
    EXPECT_EQ(low.status, 1) << low.out;
    EXPECT_NE(low.out.find("below the threshold"), std::string::npos) << low.out;
    // Several: any one over fails.
    EXPECT_EQ(run_cli({"compare", a, b, "--threshold", "rmse=1", "--threshold", "de2000_p99=0.01"})
                  .status,
              1);
}

TEST_F(CompareCli, HeatmapIsTheErrorMapInMagma) {
    const auto [a, b] = two_pictures(0.4f);
    const std::string h = file("heat.png");
    const CommandResult r = run_cli({"compare", a, b, "--heatmap", h});
    ASSERT_EQ(r.status, 0) << r.out;
    const Image heat = read_png(h);
    ASSERT_EQ(heat.width, 64u);
    ASSERT_EQ(heat.height, 48u);
    // Far from the square FLIP is 0: magma's black (0, 0, 4)/255. Inside it is bright.
    EXPECT_LT(heat.at(2, 2)[0], 0.01f);
    EXPECT_NEAR(heat.at(2, 2)[2], 4.0f / 255, 0.5f / 255);
    EXPECT_GT(heat.at(28, 24)[0] + heat.at(28, 24)[1], 0.8f);
    // CIEDE2000 as the map, and a map that cannot be written: exit 4, nothing left behind.
    EXPECT_EQ(run_cli({"compare", a, b, "--heatmap", h, "--heatmap-metric", "de2000"}).status, 0);
    const CommandResult bad = run_cli({"compare", a, b, "--heatmap", file("no/such/dir/h.png")});
    EXPECT_EQ(bad.status, 4) << bad.out;
    EXPECT_NE(bad.out.find("h.png"), std::string::npos) << bad.out;
    EXPECT_EQ(listing(), (std::vector<std::string>{"a.png", "b.png", "heat.png"}));
}

TEST_F(CompareCli, AnExrIsLinearLight) {
    // The same picture as a PNG and as its linear decoding in an EXR (float): nothing
    // differs, and the comparison runs in linear light with HDR-FLIP.
    const std::string png = file("a.png"), exr = file("a.exr");
    write_png(png, picture(0.8f));
    Image lin = read_png(png);
    for (size_t i = 0; i < lin.data.size(); ++i)
        if (i % 4 != 3) lin.data[i] = float(metrics::srgb_to_linear(lin.data[i]));
    write_exr(exr, lin, false);
    const CommandResult r = run_cli({"compare", exr, png});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("HDR-FLIP"), std::string::npos) << r.out;
    EXPECT_LT(printed(r.out, "rmse"), 1e-6);
    EXPECT_LT(printed(r.out, "flip_max"), 1e-4);
    EXPECT_LT(printed(r.out, "de2000_max"), 1e-3);
}

TEST_F(CompareCli, SizesMustMatch) {
    const std::string a = file("a.png"), b = file("b.png");
    write_png(a, picture(0.8f));
    write_png(b, Image(63, 48, 3, 0.5f));
    const CommandResult r = run_cli({"compare", a, b});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("64x48"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("63x48"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("b.png"), std::string::npos) << r.out;
}

TEST_F(CompareCli, BadInputNamesTheFileAndExits) {
    const std::string a = file("a.png");
    write_png(a, picture(0.8f));
    const std::string junk = write("junk.png", "not a png at all");
    struct Case {
        std::vector<std::string> args;
        int status;
        std::string names;
    };
    Image nan_img(8, 8, 4, 0.5f);
    nan_img.at(3, 5)[1] = NAN;
    const std::string nan_exr = file("nan.exr");
    write_exr(nan_exr, nan_img, false);
    const std::vector<Case> cases = {
        {{"compare", a, file("missing.png")}, 3, "missing.png"},
        {{"compare", junk, a}, 3, "junk.png"},
        {{"compare", nan_exr, nan_exr}, 3, "(3, 5)"},
        {{"compare", a, file("b.tiff")}, 2, "b.tiff"},
        {{"compare", a}, 2, "two images"},
        {{"compare", a, a, a}, 2, "two images"},
        {{"compare", a, a, "--threshold", "flip=0.1"}, 2, "flip_mean"},
        {{"compare", a, a, "--threshold", "flip_mean=nan"}, 2, "flip_mean=nan"},
        {{"compare", a, a, "--threshold", "flip_mean=0.1x"}, 2, "flip_mean=0.1x"},
        {{"compare", a, a, "--threshold", "flip_mean"}, 2, "metric=number"},
        {{"compare", a, a, "--ppd", "0"}, 2, "--ppd"},
        {{"compare", a, a, "--heatmap", file("h.jpg")}, 2, "h.jpg"},
        {{"compare", a, a, "--heatmap-metric", "ssim", "--heatmap", file("h.png")}, 2, "ssim"},
        {{"compare", a, a, "--bogus"}, 2, "--bogus"},
        // What is echoed is escaped: a terminal escape in a name stays text.
        {{"compare", a, file("x\x1b[31m.png")}, 3, "\\x1b[31m.png"},
    };
    for (const Case& c : cases) {
        const CommandResult r = run_cli(c.args);
        EXPECT_EQ(r.status, c.status) << c.args.back() << "\n" << r.out;
        EXPECT_NE(r.out.find(c.names), std::string::npos) << c.args.back() << "\n" << r.out;
        EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << r.out;
    }
    EXPECT_EQ(listing(), (std::vector<std::string>{"a.png", "junk.png", "nan.exr"}));
}

TEST_F(CompareCli, HelpDescribesIt) {
    const CommandResult r = run_cli({"compare", "--help"});
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("--threshold m=v"), std::string::npos) << r.out;
    const CommandResult all = run_cli({"--help"});
    EXPECT_NE(all.out.find("afterglow compare A B"), std::string::npos) << all.out;
}
