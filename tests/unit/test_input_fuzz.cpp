// Replays the input fuzz targets' seeds and regressions (tests/data/fuzz-seeds/<kind>/,
// tests/data/fuzz-regressions/<kind>/) through the same bodies the fuzzers run
// (tests/fuzz/fuzz_inputs_body.h), each whole and cut short at a spread of lengths, on
// every build: what the fuzzers once found stays fixed without clang.
#include "fuzz/fuzz_inputs_body.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace fs = std::filesystem;

namespace {

using Body = void (*)(const uint8_t*, size_t);

size_t replay(const std::string& kind, Body body) {
    size_t files = 0;
    for (const char* top : {"fuzz-seeds", "fuzz-regressions"}) {
        const fs::path dir = fs::path(AG_TEST_DATA_DIR) / top / kind;
        if (!fs::is_directory(dir)) continue;
        for (const auto& e : fs::directory_iterator(dir)) {
            std::ifstream in(e.path(), std::ios::binary);
            const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                             std::istreambuf_iterator<char>());
            ++files;
            for (size_t cut : {bytes.size(), bytes.size() * 3 / 4, bytes.size() / 2,
                               bytes.size() / 7, size_t(1), size_t(0)}) {
                try {
                    body(bytes.data(), std::min(cut, bytes.size()));
                } catch (const std::exception& ex) {
                    ADD_FAILURE() << e.path() << " cut to " << cut << " bytes: " << ex.what();
                }
            }
        }
    }
    return files;
}

TEST(InputFuzz, ExrSeedsAndRegressionsReplay) {
    EXPECT_GE(replay("exr", ag::fuzz::check_exr_bytes), 1u);
}
TEST(InputFuzz, CubeSeedsAndRegressionsReplay) {
    EXPECT_GE(replay("cube", ag::fuzz::check_cube_bytes), 2u);
}
TEST(InputFuzz, GltfSeedsAndRegressionsReplay) {
    EXPECT_GE(replay("gltf", ag::fuzz::check_gltf_bytes), 1u);
}
TEST(InputFuzz, CameraSeedsAndRegressionsReplay) {
    EXPECT_GE(replay("camera", ag::fuzz::check_camera_bytes), 2u);
}

// The bodies are live: a loader failing with the wrong kind of error is reported.
TEST(InputFuzz, BodiesReportWrongErrorKinds) {
    EXPECT_THROW(ag::fuzz::expect_input_error_only(
                     "f", [] { ag::fail_config("f: a config error where data was read"); }),
                 ag::fuzz::InputFuzzFailure);
    EXPECT_THROW(ag::fuzz::expect_input_error_only("f", [] { ag::fail_input("no name"); }),
                 ag::fuzz::InputFuzzFailure);
    EXPECT_NO_THROW(ag::fuzz::expect_input_error_only("f", [] { ag::fail_input("f: bad"); }));
}

} // namespace
