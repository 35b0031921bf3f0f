#!/bin/sh
# A project that add_subdirectory()s afterglow, built the way another project would: first
# post-processing only (no scene component: OpenEXR and tinygltf never looked up), a program
# that plans a graph; then, in the same build, the embedding sample, whose first frame must
# match this build's CLI on the same frame within one code in 8 bits, with validation on
# (the sample fails on any message).
#   add_subdirectory.sh <afterglow build dir> <afterglow source dir> <build type> [launcher]
# Cost: the consumer compiles the engine once more. To let a compiler cache (the build's
# CMAKE_CXX_COMPILER_LAUNCHER, e.g. ccache with CCACHE_BASEDIR above the checkout) find
# every object of this build, the engine's binary dir sits beside this build dir (same depth
# below the source, so the same relative paths) and the build type is this build's. Without
# a cache it is a full engine build.
set -eu
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
type=$3
launcher=${4:-}
work=$build/subdirectory-test
engine=$(dirname "$build")/$(basename "$build")-subdirectory-engine
rm -rf "$work"
mkdir -p "$work"
set -- -DCMAKE_BUILD_TYPE="$type"
if [ -n "$launcher" ]; then
  set -- "$@" -DCMAKE_CXX_COMPILER_LAUNCHER="$launcher" -DCMAKE_C_COMPILER_LAUNCHER="$launcher"
fi
# First a post-processing-only parent: afterglow's defaults leave the scene component out,
# so OpenEXR and tinygltf are never looked up, and a core program builds and runs.
cmake -S "$src/tests/embed/consumer" -B "$work/build" -DAFTERGLOW_SOURCE="$src" \
      -DAFTERGLOW_BINARY="$engine" -DCONSUMER_CORE_ONLY=ON "$@" > "$work/core.log" 2>&1 ||
  { cat "$work/core.log"; exit 1; }
grep -q "consumer: AFTERGLOW_BUILD_SCENE=OFF" "$work/core.log" ||
  { echo "AFTERGLOW_BUILD_SCENE is not OFF under add_subdirectory" >&2; exit 1; }
# A find_package leaves <Name>_DIR in the cache, found or not.
if grep -Eq "^(OpenEXR|Imath|TinyGLTF|tinygltf)_DIR:" "$work/build/CMakeCache.txt"; then
  echo "a core-only parent looked up OpenEXR or tinygltf:" >&2
  grep -E "^(OpenEXR|Imath|TinyGLTF|tinygltf)_DIR:" "$work/build/CMakeCache.txt" >&2
  exit 1
fi
cmake --build "$work/build" -j2 > "$work/core-build.log" 2>&1 ||
  { tail -50 "$work/core-build.log"; exit 1; }
"$work/build/bin/core-only" | grep -q "core-only: [1-9]"
# Then the embedding sample in the same build: it writes EXR, so the consumer asks for the
# scene component (the engine's objects are reused).
cmake -S "$src/tests/embed/consumer" -B "$work/build" -DCONSUMER_CORE_ONLY=OFF \
      > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
# The engine's targets live where the consumer put them, not in this build.
test -f "$engine/Makefile" || test -f "$engine/build.ninja"
# Under add_subdirectory the viewer, the samples, the tools and the build-time shader check
# are off by default (the consumer adds the embedding sample itself, below).
for opt in AFTERGLOW_BUILD_VIEWER AFTERGLOW_BUILD_SAMPLES AFTERGLOW_SHADER_CHECK \
           AFTERGLOW_BUILD_TOOLS AFTERGLOW_BUILD_TESTS; do
  grep -q "consumer: $opt=OFF" "$work/configure.log" ||
    { echo "$opt is not OFF under add_subdirectory" >&2; cat "$work/configure.log"; exit 1; }
done
# The consumer's whole `all`: afterglow adds its libraries and nothing else to it.
cmake --build "$work/build" -j2 > "$work/build.log" 2>&1 ||
  { tail -50 "$work/build.log"; exit 1; }
if grep -q "Checking shader" "$work/build.log"; then
  echo "glslangValidator ran in the consumer's build" >&2
  exit 1
fi
cmake --build "$work/build" --target help > "$work/targets.log"
for t in afterglow-view afterglow_shader_check afterglow-bench afterglow_tests; do
  if grep -q "\.\.\. $t\$" "$work/targets.log"; then
    echo "target $t exists in the consumer's build" >&2
    exit 1
  fi
done
# Nothing of afterglow's in the consumer's bin/ (only what the consumer builds itself).
if [ -d "$work/build/bin" ] && ls "$work/build/bin" | grep -Ev '^(afterglow-embed|core-only)$' | grep -q .; then
  echo "afterglow wrote into the consumer's bin/: $(ls "$work/build/bin")" >&2
  exit 1
fi
sample=$work/build/bin/afterglow-embed
mkdir -p "$work/run"
cd "$work/run"
"$sample" --out "$work/run" --size 64x48 --frames 3 > sample.log 2>&1 || { cat sample.log; exit 1; }
grep -q "afterglow-embed: ok" sample.log
"$build/bin/afterglow" run --quiet --input "$work/run/frame.exr" --output "$work/run/cli.png"
"$sample" --compare "$work/run/embed.png" "$work/run/cli.png"
