// libFuzzer target for the graph-config loader, builder, compiler and hazard verifier (no
// device). Build and run with tests/fuzz/run.sh; what it checks is in fuzz_config_body.h.
// A crash leaves its input in <build>/fuzz-artifacts/: copy it to
// tests/data/fuzz-regressions/, where ConfigFuzz.RegressionsAndSeedsReplay replays it on
// every build.
#include "fuzz/fuzz_config_body.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // An uncaught FuzzFailure (or any other exception) aborts: libFuzzer records the input.
    ag::fuzz::check_config_bytes(data, size);
    return 0;
}
