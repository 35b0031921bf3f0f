#!/bin/sh
# Builds the graph-config fuzz target with clang + libFuzzer + ASan and runs it.
#
# usage: tests/fuzz/run.sh [seconds]          (default 60)
# environment:
#   AG_FUZZ_BUILD_DIR  build directory (default: build-fuzz at the repository root)
#   AG_FUZZ_CXX        the clang++ to use (default: clang++)
#   AG_FUZZ_JOBS       parallel build jobs (default 2)
#
# Seeds: graph-configs/*.json and tests/data/fuzz-regressions/. New interesting inputs
# collect in $AG_FUZZ_BUILD_DIR/fuzz-corpus (not committed). A crash stops the run, exits
# non-zero and leaves the input in $AG_FUZZ_BUILD_DIR/fuzz-artifacts/: copy it to
# tests/data/fuzz-regressions/<what-it-is>.json so the normal tests replay it
# (ConfigFuzz.RegressionsAndSeedsReplay), then fix the bug.
set -eu
seconds=${1:-60}
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${AG_FUZZ_BUILD_DIR:-$root/build-fuzz}
cxx=${AG_FUZZ_CXX:-clang++}
jobs=${AG_FUZZ_JOBS:-2}

if ! command -v "$cxx" > /dev/null 2>&1; then
    echo "run.sh: $cxx not found; the fuzz target needs clang with libFuzzer" >&2
    exit 2
fi
if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_COMPILER="$cxx" -DAFTERGLOW_FUZZ=ON \
        -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer" > /dev/null
fi
cmake --build "$build" --target afterglow_fuzz_config -j"$jobs"

mkdir -p "$build/fuzz-corpus" "$build/fuzz-artifacts"
# Only the configs themselves as seeds (not the schema next to them).
seeds="$build/fuzz-seeds"
rm -rf "$seeds"
mkdir -p "$seeds"
cp "$root"/graph-configs/*.json "$seeds/"
if [ -d "$root/tests/data/fuzz-regressions" ]; then
    cp "$root"/tests/data/fuzz-regressions/* "$seeds/" 2> /dev/null || true
fi

# -max_len: real configs are a few KiB; -timeout: a slow input is a bug too (10 s for
# one config on a small scene is far beyond any real one); -rss_limit_mb: likewise memory.
status=0
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} \
    "$build/bin/afterglow_fuzz_config" \
    -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
    -dict="$root/tests/fuzz/config.dict" \
    -artifact_prefix="$build/fuzz-artifacts/" -print_final_stats=1 \
    "$build/fuzz-corpus" "$seeds" || status=$?
echo "fuzz_config: corpus $(ls "$build/fuzz-corpus" | wc -l) inputs"
if [ "$status" -ne 0 ]; then
    echo "fuzz_config: FAILED (exit $status). The input is in $build/fuzz-artifacts/;" \
        "copy it to tests/data/fuzz-regressions/ and fix the bug." >&2
fi
exit "$status"
