// A sequence with taa split into shards renders what one run does: the CLI's warm-up frames
// (samples/cli/warmup.h: the least k with (1 - feedback)^k <= half a code / 2^16) bring a
// cold history to the single run's. EXR frames of a texture under per-frame noise, so the
// history carries something; feedback 0.5 keeps the warm-up (25 frames) short enough for
// a shard to start past it.
#include "engine/io/exr.h"
#include "support/cli_checks.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

namespace {

using ag::test::code_difference;
using ag::test::run_cli;

// Frame k: a checker with noise of +-30% that changes every frame (an integer hash).
void write_noisy_frame(const std::string& path, uint32_t size, int k) {
    std::map<std::string, std::vector<float>> ch;
    for (const char* c : {"R", "G", "B"})
        ch[c].resize(size_t(size) * size);
    for (uint32_t y = 0; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x) {
            uint32_t h = (x * 73856093u) ^ (y * 19349663u) ^ (uint32_t(k) * 83492791u);
            h = (h ^ (h >> 13)) * 0x5bd1e995u;
            const float noise = float(h >> 8) / float(1u << 24) * 0.6f - 0.3f;
            const float v = (((x / 4 + y / 4) & 1) ? 0.8f : 0.15f) * (1 + noise);
            const size_t i = size_t(y) * size + x;
            ch["R"][i] = v;
            ch["G"][i] = v * 0.7f;
            ch["B"][i] = v * 0.4f;
        }
    ag::write_exr_channels(path, size, size, ch, false);
}

class TaaShards : public ag::test::ScratchDir {};

} // namespace

// 64 frames, shard 1/2 (frames 33-64, shards count from 0) warms up from frame 8. Its frames must
// equal the single run's within 1 code (the warm-up's bound: under half a code per temporal node).
TEST_F(TaaShards, ShardsEqualOneRun) {
    write("g.json", R"({"version": "1.0", "passes": [
        {"id": "aa", "type": "taa", "inputs": {"color": "scene.color"},
         "params": {"feedback": 0.5}},
        {"id": "tm", "type": "tonemap", "inputs": {"color": "aa.color"}},
        {"id": "out", "type": "gamma", "inputs": {"color": "tm.color"}}],
      "outputs": {"final": "out.color"}})");
    const int n = 64;
    std::filesystem::create_directories(file("in"));
    auto name = [&](const std::string& stem, int k, const char* ext) {
        char b[32];
        std::snprintf(b, sizeof b, ".%04d", k);
        return file(stem + b + ext);
    };
    for (int k = 1; k <= n; ++k)
        write_noisy_frame(name("in/s", k, ".exr"), 32, k);
    ag::test::CommandResult r =
        run_cli({"plan", "--graph", file("g.json"), "--input", name("in/s", 1, ".exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("warm-up: 25 frames"), std::string::npos) << r.out;
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/s.####.exr"), "--output",
                 file("one/s.####.png")});
    ASSERT_EQ(r.status, 0) << r.out;
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/s.####.exr"), "--output",
                 file("shard/s.####.png"), "--shard", "1/2"});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("25 warm-up frames first"), std::string::npos) << r.out;
    int worst = 0, differing = 0;
    for (int k = 33; k <= n; ++k) {
        const int d = code_difference(name("one/s", k, ".png"), name("shard/s", k, ".png"));
        worst = std::max(worst, d);
        differing += d != 0;
    }
    std::printf(
        "taa shard 1/2 (frames 33-64) vs one run: %d of %d frames differ, by at most %d code(s)\n",
        differing, n / 2, worst);
    EXPECT_LE(worst, 1);
}
