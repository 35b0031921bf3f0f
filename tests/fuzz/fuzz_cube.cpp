// libFuzzer target for the cube reader; what it checks is in fuzz_inputs_body.h. Build and
// run with tests/fuzz/run.sh SECONDS cube. A crash leaves its input in
// <build>/fuzz-artifacts/: copy it to tests/data/fuzz-regressions/cube/, where
// InputFuzz.SeedsAndRegressionsReplay replays it on every build.
#include "fuzz/fuzz_inputs_body.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    ag::fuzz::check_cube_bytes(data, size);
    return 0;
}
