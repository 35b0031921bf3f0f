// HDR outputs carry their metadata (issue 28, item 2): 16-bit PNGs with cICP, cHRM and gAMA
// where they apply, EXRs with the chromaticities attribute. Read back by independent
// readers: pypng (Debian's python3-png, which also checks every chunk's CRC) and OpenEXR's
// exrheader (Debian's openexr), besides afterglow's own PNG reader for the pixels.
#include "engine/base/error.h"
#include "engine/io/exr.h"
#include "engine/io/png.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <cmath>
#include <fstream>
#include <gtest/gtest.h>
#include <limits>

namespace ag {
namespace {

using test::run_command;
using test::shell_quote;

#define EXPECT_HAS(haystack, needle)                                                               \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

// pypng's view of a PNG: "bits B planes P", then one line per chunk, "TYPE hexdata" (IDAT
// left out), then the first row's samples.
std::string pypng(const std::string& path) {
    const char* script = R"(import png, sys
r = png.Reader(filename=sys.argv[1])
for t, d in r.chunks():
    t = t.decode()
    if t == 'IHDR': print('IHDR depth', d[8], 'colour', d[9])
    elif t != 'IDAT': print(t, d.hex())
    if t == 'IEND': break
w, h, rows, info = png.Reader(filename=sys.argv[1]).read()
print('bits', info['bitdepth'], 'planes', info['planes'])
print('row0', ' '.join(str(v) for v in next(iter(rows))))
)";
    const test::CommandResult r =
        run_command("/usr/bin/python3 -c " + shell_quote(script) + " " + shell_quote(path));
    EXPECT_EQ(r.status, 0) << r.out;
    return r.out;
}

// A 4x2 ramp with the edge values: 0, 1, out of range, NaN.
Image ramp() {
    Image img(4, 2, 3);
    const float v[8] = {0.0f,  0.25f, 0.5f,  1.0f,
                        -0.5f, 1.5f,  0.75f, std::numeric_limits<float>::quiet_NaN()};
    for (size_t i = 0; i < 8; ++i)
        for (int c = 0; c < 3; ++c)
            img.data[i * 3 + c] = v[i];
    return img;
}

class HdrOutputs : public test::ScratchDir {};

TEST_F(HdrOutputs, PqPngIs16BitWithCicpAndBt2020Chromaticities) {
    const std::string path = file("pq.png");
    write_png(path, ramp(), {Transfer::Pq, Primaries::Bt2020});
    const std::string out = pypng(path);
    EXPECT_HAS(out, "IHDR depth 16 colour 2");
    EXPECT_HAS(out, "bits 16 planes 3");
    // cICP: BT.2020 primaries (9), PQ (16), RGB (0), full range (1) (ITU-T H.273).
    EXPECT_HAS(out, "cICP 09100001");
    // cHRM, x 100000 big-endian: white 31270 32900, red 70800 29200, green 17000 79700,
    // blue 13100 4600.
    EXPECT_HAS(out, "cHRM 00007a2600008084000114900000721000004268000137540000332c000011f8");
    EXPECT_EQ(out.find("gAMA"), std::string::npos) << "gAMA does not apply to PQ: " << out;
    // Chunk order: cICP before the pixels (PNG 3rd edition).
    EXPECT_LT(out.find("cICP"), out.find("IEND"));
    // Samples: round(clamp(v) * 65535), NaN 0.
    EXPECT_HAS(out, "row0 0 0 0 16384 16384 16384 32768 32768 32768 65535 65535 65535");
    const Image back = read_png(path);
    EXPECT_FLOAT_EQ(back.at(1, 0)[0], 16384.0f / 65535.0f);
    EXPECT_EQ(back.at(0, 1)[0], 0.0f);
    EXPECT_EQ(back.at(1, 1)[0], 1.0f);
    EXPECT_EQ(back.at(3, 1)[0], 0.0f) << "NaN";
}

TEST_F(HdrOutputs, HlgSrgbAndPowerCarryTheirOwnChunks) {
    write_png(file("hlg.png"), ramp(), {Transfer::Hlg, Primaries::Bt2020});
    std::string out = pypng(file("hlg.png"));
    EXPECT_HAS(out, "cICP 09120001"); // HLG: 18
    EXPECT_HAS(out, "IHDR depth 16");
    // sRGB in BT.2020: 16 bits, cICP 9/13, gAMA 45455 (1/2.2, PNG's customary sRGB value).
    write_png(file("srgb2020.png"), ramp(), {Transfer::Srgb, Primaries::Bt2020});
    out = pypng(file("srgb2020.png"));
    EXPECT_HAS(out, "cICP 090d0001");
    EXPECT_HAS(out, "gAMA 0000b18f");
    EXPECT_HAS(out, "IHDR depth 16");
    // sRGB in BT.709: 8 bits, BT.709's chromaticities (red 64000 33000).
    write_png(file("srgb.png"), ramp(), {Transfer::Srgb, Primaries::Bt709});
    out = pypng(file("srgb.png"));
    EXPECT_HAS(out, "IHDR depth 8");
    EXPECT_HAS(out, "cICP 010d0001");
    EXPECT_HAS(out, "cHRM 00007a26000080840000fa00000080e8");
    EXPECT_HAS(out, "row0 0 0 0 64 64 64 128 128 128 255 255 255");
    // A power of 2.4 has no H.273 code: gAMA 41667 (1/2.4) alone says it.
    ColourEncoding power{Transfer::Power, Primaries::Bt709};
    power.gamma = 2.4;
    write_png(file("power.png"), ramp(), power, 16);
    out = pypng(file("power.png"));
    EXPECT_HAS(out, "gAMA 0000a2c3");
    EXPECT_EQ(out.find("cICP"), std::string::npos) << out;
}

TEST_F(HdrOutputs, EightBitPqAndScrgbPngsAreRefusedAndNothingIsWritten) {
    auto config_error = [&](const ColourEncoding& c, int bits) -> std::string {
        try {
            write_png(file("x.png"), ramp(), c, bits);
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Config);
            return e.what();
        }
        return "";
    };
    std::string m = config_error({Transfer::Pq, Primaries::Bt2020}, 8);
    EXPECT_HAS(m, file("x.png") + ": an 8-bit PNG of PQ data would band visibly");
    m = config_error({Transfer::Hlg, Primaries::Bt2020}, 8);
    EXPECT_HAS(m, "8-bit PNG of HLG");
    m = config_error({Transfer::Linear, Primaries::Bt709}, 0);
    EXPECT_HAS(m, "scRGB (linear, extended range) needs an .exr output");
    m = config_error({Transfer::Srgb, Primaries::Bt709}, 12);
    EXPECT_HAS(m, "8 or 16 bits, not 12");
    EXPECT_FALSE(std::filesystem::exists(file("x.png")));
}

// exrheader's view of the chromaticities and whiteLuminance attributes.
std::string exrheader(const std::string& path) {
    const test::CommandResult r = run_command("exrheader " + shell_quote(path));
    EXPECT_EQ(r.status, 0) << r.out;
    return r.out;
}

TEST_F(HdrOutputs, ExrCarriesTheChromaticitiesAndScrgbItsWhiteLuminance) {
    Image img(2, 2, 4, 0.5f);
    img.data[0] = -0.25f; // scRGB's extended range survives in half
    const ColourEncoding bt2020{Transfer::Pq, Primaries::Bt2020};
    write_exr(file("a.exr"), img, true, &bt2020);
    std::string out = exrheader(file("a.exr"));
    EXPECT_HAS(out, "red   (0.708 0.292)");
    EXPECT_HAS(out, "green (0.17 0.797)");
    EXPECT_HAS(out, "blue  (0.131 0.046)");
    EXPECT_HAS(out, "white (0.3127 0.329)");
    EXPECT_EQ(out.find("whiteLuminance"), std::string::npos) << out;
    ColourEncoding scrgb{Transfer::Linear, Primaries::Bt709};
    scrgb.white_nits = 80;
    write_exr(file("b.exr"), img, true, &scrgb);
    out = exrheader(file("b.exr"));
    EXPECT_HAS(out, "red   (0.64 0.33)");
    EXPECT_HAS(out, "whiteLuminance (type float): 80");
    EXPECT_EQ(read_exr(file("b.exr")).channels.at("R")[0], -0.25f);
    // Without an encoding: no attribute, as before.
    write_exr(file("c.exr"), img, true);
    EXPECT_EQ(exrheader(file("c.exr")).find("chromaticities"), std::string::npos);
}

// The CLI reads each output's encoding from its gamma node.
TEST_F(HdrOutputs, CliWritesPqAs16BitPngAndRefusesScrgbPngBeforeRendering) {
    const std::string graph = write("pq.json", R"({"version": "1.0", "passes": [
        {"id": "tm", "type": "tonemap", "inputs": {"color": "scene.color"},
         "params": {"operator": "bt2390"}},
        {"id": "out", "type": "gamma", "inputs": {"color": "tm.color"},
         "params": {"curve": "pq"}}], "outputs": {"final": "out.color"}})");
    test::CommandResult r =
        test::run_cli({"run", "--graph", graph, "--size", "32x16", "--output", file("pq.png")});
    ASSERT_EQ(r.status, 0) << r.out;
    const std::string out = pypng(file("pq.png"));
    EXPECT_HAS(out, "IHDR depth 16");
    EXPECT_HAS(out, "cICP 09100001");
    r = test::run_cli({"run", "--graph", graph, "--size", "32x16", "--output", file("pq.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(exrheader(file("pq.exr")), "red   (0.708 0.292)");
    // scRGB cannot be a PNG: exit 2, before anything renders or is written.
    r = test::run_cli({"run", "--graph", graph, "--set", "out.curve=scrgb", "--size", "32x16",
                       "--output", file("sc.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "output 'final' is scRGB (linear, extended range), which a PNG cannot hold");
    EXPECT_FALSE(std::filesystem::exists(file("sc.png")));
    r = test::run_cli({"run", "--graph", graph, "--set", "out.curve=scrgb", "--size", "32x16",
                       "--output", file("sc.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(exrheader(file("sc.exr")), "whiteLuminance (type float): 80");
}

} // namespace
} // namespace ag
