// Frame patterns, --frames ranges, shards and Slurm arrays, and warm-up counts: the CLI's
// sequence arithmetic (samples/cli/frame_range.h, warmup.h), without a device.
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "samples/cli/frame_range.h"
#include "samples/cli/warmup.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace ag::cli;

namespace {

int exit_code_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const ag::Error& e) {
        return e.exit_code();
    }
    return 0;
}

class SequenceInputs : public ag::test::ScratchDir {};

} // namespace

TEST(FramePattern, HashesAndPrintf) {
    auto p = find_frame_token("shot/beauty.####.exr", "--input");
    ASSERT_TRUE(p);
    EXPECT_EQ(frame_path(*p, 7), "shot/beauty.0007.exr");
    EXPECT_EQ(frame_path(*p, 12345), "shot/beauty.12345.exr");
    p = find_frame_token("out/f.%04d.png", "--output");
    ASSERT_TRUE(p);
    EXPECT_EQ(frame_path(*p, 1001), "out/f.1001.png");
    p = find_frame_token("f%d.png", "--output");
    ASSERT_TRUE(p);
    EXPECT_EQ(frame_path(*p, 3), "f3.png");
    EXPECT_FALSE(find_frame_token("plain.png", "--output"));
    EXPECT_FALSE(find_frame_token("100%.png", "--output"));
    EXPECT_EQ(exit_code_of([] { find_frame_token("a.##.#.png", "--output"); }), 2);
}

TEST(FrameRange, RangesStepsAndErrors) {
    EXPECT_EQ(parse_frame_range("1001-1005").frames(),
              (std::vector<int64_t>{1001, 1002, 1003, 1004, 1005}));
    EXPECT_EQ(parse_frame_range("1-10x4").frames(), (std::vector<int64_t>{1, 5, 9}));
    EXPECT_EQ(parse_frame_range("42").frames(), (std::vector<int64_t>{42}));
    for (const char* bad : {"", "5-1", "1-5x0", "a-b", "1-", "-3", "1-5x", "1--5", "3x2"})
        EXPECT_EQ(exit_code_of([&] { parse_frame_range(bad); }), 2) << bad;
}

TEST(Shards, ContiguousChunksCoverTheRangeOnce) {
    for (size_t n : {1u, 5u, 24u, 100u})
        for (int64_t count : {1, 2, 3, 4, 7}) {
            size_t next = 0;
            for (int64_t i = 0; i < count; ++i) {
                const auto [b, e] = shard_chunk(n, {i, count});
                EXPECT_EQ(b, next) << n << " " << i << "/" << count;
                EXPECT_LE(e - b, n / size_t(count) + 1);
                next = e;
            }
            EXPECT_EQ(next, n);
        }
    EXPECT_EQ(shard_chunk(24, {3, 4}), (std::pair<size_t, size_t>{18, 24}));
    EXPECT_EQ(parse_shard("2/4").index, 2);
    for (const char* bad : {"4/4", "1", "-1/4", "1/0", "a/b"})
        EXPECT_EQ(exit_code_of([&] { parse_shard(bad); }), 2) << bad;
}

TEST(Shards, SlurmArrayVariables) {
    std::map<std::string, std::string> env;
    auto get = [&](const char* n) -> const char* {
        auto it = env.find(n);
        return it == env.end() ? nullptr : it->second.c_str();
    };
    EXPECT_FALSE(shard_from_slurm(get)); // not in an array
    env = {{"SLURM_ARRAY_TASK_ID", "12"},
           {"SLURM_ARRAY_TASK_COUNT", "4"},
           {"SLURM_ARRAY_TASK_MIN", "10"}};
    auto s = shard_from_slurm(get);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->index, 2);
    EXPECT_EQ(s->count, 4);
    env["SLURM_ARRAY_TASK_STEP"] = "2"; // --array=10-16:2 → 10, 12, 14, 16
    env["SLURM_ARRAY_TASK_ID"] = "16";
    EXPECT_EQ(shard_from_slurm(get)->index, 3);
    env["SLURM_ARRAY_TASK_ID"] = "30"; // --array=10,30: past the count
    env.erase("SLURM_ARRAY_TASK_STEP");
    env["SLURM_ARRAY_TASK_COUNT"] = "2";
    EXPECT_EQ(exit_code_of([&] { shard_from_slurm(get); }), 2);
}

TEST_F(SequenceInputs, PatternDirectoryAndHoles) {
    for (int f : {1001, 1002, 1003})
        write("beauty." + std::to_string(f) + ".exr", "x");
    write("beauty.1003.exr.tmp", "x");
    write("other.1004.exr", "x");
    SequenceInput s = resolve_sequence(file("beauty.####.exr"), "");
    EXPECT_EQ(s.frames, (std::vector<int64_t>{1001, 1002, 1003}));
    EXPECT_EQ(s.paths[2], file("beauty.1003.exr"));
    s = resolve_sequence(file("beauty.%04d.exr"), "1002-1003");
    EXPECT_EQ(s.frames, (std::vector<int64_t>{1002, 1003}));
    // A directory takes its .exr files in name order, numbered by their names.
    s = resolve_sequence(dir_.string(), "");
    EXPECT_EQ(s.frames, (std::vector<int64_t>{1001, 1002, 1003, 1004}));
    EXPECT_EQ(s.paths[3], file("other.1004.exr"));

    EXPECT_EQ(exit_code_of([&] { resolve_sequence(file("nothing.####.exr"), ""); }), 3);
    EXPECT_EQ(exit_code_of([&] { resolve_sequence(file("beauty.####.exr"), "1-5"); }), 3);
    EXPECT_EQ(exit_code_of([&] { resolve_sequence(file("beauty.1001.exr"), "1-5"); }), 2);
    write("beauty.1005.exr", "x"); // 1004 is now a hole
    try {
        resolve_sequence(file("beauty.####.exr"), "");
        FAIL() << "a range with holes was accepted";
    } catch (const ag::Error& e) {
        EXPECT_EQ(e.exit_code(), 3);
        EXPECT_NE(std::string(e.what()).find("frame 1004 is missing"), std::string::npos)
            << e.what();
    }
}

// The warm-up counts from the closed forms in warmup.h, at 24 fps.
TEST(WarmUp, FromTheNodesTimeConstants) {
    const ag::config::GraphConfig c = ag::config::parse(R"({"version": "1.0", "passes": [
        {"id": "ex", "type": "exposure", "inputs": {"color": "scene.color"},
         "params": {"mode": "auto_average", "speed_up": 48, "speed_down": 24}},
        {"id": "tr", "type": "trail", "inputs": {"color": "ex.color"}, "params": {"alpha": 0.5}},
        {"id": "g", "type": "film_grain", "inputs": {"color": "tr.color"}}],
      "outputs": {"final": "g.color"}})",
                                                        "w.json");
    const WarmUp w = warm_up_frames(c, 1.0 / 24);
    ASSERT_EQ(w.reasons.size(), 2u);
    // exposure: 10 EV * 2^-k <= log2(1 + 0.5/255) -> k = ceil(log2(10 / 0.002821)) = 12.
    // trail: a = 1 - 0.5^2.5 = 0.8232, 65504 * 0.1768^k <= 0.5/255 / 2^16 -> k = 17.
    EXPECT_EQ(w.frames, 17);
    EXPECT_NE(w.reasons[1].find(": 17 frames"), std::string::npos) << w.reasons[1];
    const ag::config::GraphConfig still = ag::config::parse(
        R"({"version": "1.0", "passes": [{"id": "g", "type": "film_grain",
            "inputs": {"color": "scene.color"}}], "outputs": {"final": "g.color"}})",
        "s.json");
    EXPECT_EQ(warm_up_frames(still, 1.0 / 24).frames, 0);
}
