#!/bin/sh
# Builds one fuzz target with clang + libFuzzer + ASan and runs it.
#
# usage: tests/fuzz/run.sh [seconds] [kind]   (default 60 s, kind config)
#   kind: config (graph configs), exr, cube, gltf, camera
# environment:
#   AG_FUZZ_BUILD_DIR  build directory (default: build-fuzz at the repository root)
#   AG_FUZZ_CXX        the clang++ to use (default: clang++)
#   AG_FUZZ_JOBS       parallel build jobs (default 2)
#
# Seeds: config: graph-configs/*.json and tests/data/fuzz-regressions/*; the others:
# tests/data/fuzz-seeds/<kind>/ and tests/data/fuzz-regressions/<kind>/ (cube also
# graph-configs/luts/, gltf also tests/data/gltf/). New interesting inputs collect in
# $AG_FUZZ_BUILD_DIR/fuzz-corpus-<kind> (not committed). A crash stops the run, exits
# non-zero and leaves the input in $AG_FUZZ_BUILD_DIR/fuzz-artifacts/: copy it to
# tests/data/fuzz-regressions/ (config) or tests/data/fuzz-regressions/<kind>/ so the
# normal tests replay it (ConfigFuzz.RegressionsAndSeedsReplay, InputFuzz.*), then fix the
# bug.
set -eu
seconds=${1:-60}
kind=${2:-config}
case "$kind" in
config | exr | cube | gltf | camera) ;;
*)
    echo "run.sh: unknown kind '$kind' (config, exr, cube, gltf, camera)" >&2
    exit 2
    ;;
esac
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
cmake --build "$build" --target "afterglow_fuzz_$kind" -j"$jobs"

corpus="$build/fuzz-corpus-$kind"
mkdir -p "$corpus" "$build/fuzz-artifacts"
seeds="$build/fuzz-seeds-$kind"
rm -rf "$seeds"
mkdir -p "$seeds"
max_len=8192
dict=""
case "$kind" in
config)
    # Only the configs themselves as seeds (not the schema next to them).
    cp "$root"/graph-configs/*.json "$seeds/"
    cp "$root"/tests/data/fuzz-regressions/* "$seeds/" 2> /dev/null || true
    dict="-dict=$root/tests/fuzz/config.dict"
    ;;
cube) cp "$root"/graph-configs/luts/*.cube "$seeds/" ;;
gltf) cp "$root"/tests/data/gltf/* "$seeds/" && max_len=16384 ;;
exr) max_len=16384 ;;
esac
cp "$root/tests/data/fuzz-seeds/$kind"/* "$seeds/" 2> /dev/null || true
cp "$root/tests/data/fuzz-regressions/$kind"/* "$seeds/" 2> /dev/null || true

# -max_len: real configs are a few KiB; -timeout: a slow input is a bug too (10 s for
# one config on a small scene is far beyond any real one); -rss_limit_mb: likewise memory.
status=0
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} \
    "$build/bin/afterglow_fuzz_$kind" \
    -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 $dict \
    -artifact_prefix="$build/fuzz-artifacts/" -print_final_stats=1 \
    "$corpus" "$seeds" || status=$?
echo "fuzz_$kind: corpus $(ls "$corpus" | wc -l) inputs"
if [ "$status" -ne 0 ]; then
    echo "fuzz_$kind: FAILED (exit $status). The input is in $build/fuzz-artifacts/;" \
        "copy it to tests/data/fuzz-regressions/ and fix the bug." >&2
fi
exit "$status"
