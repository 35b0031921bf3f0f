#!/bin/sh
# The embedding sample built the way another project would: against `cmake --install` of
# this build (no source tree, no build tree on its include or link line), then run from a
# directory of its own with validation on, and its first frame compared with this build's
# CLI on the same frame. Costs one small compile: the prefix is this build's, not a second
# build of the engine.
#   find_package.sh <afterglow build dir> <afterglow source dir>
set -eu
build=$1
src=$2
work=$build/package-test
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/lib/cmake/afterglow/afterglowConfig.cmake"
test -f "$work/prefix/lib/cmake/afterglow/afterglowConfigVersion.cmake"
test -f "$work/prefix/include/afterglow/engine/pipeline.h"
# Every header under include/afterglow/: none at generic top-level paths a host may have.
for d in engine passes afterglow_generated; do
  test ! -e "$work/prefix/include/$d" || { echo "include/$d installed outside include/afterglow/" >&2; exit 1; }
done
# COMPONENTS core: a post-processing-only host builds and runs without OpenEXR or tinygltf
# on its configure or link line.
cmake -S "$src/tests/embed/core_only" -B "$work/core-build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/core-configure.log"
cmake --build "$work/core-build" -j2 > "$work/core-build.log"
if grep -qi "openexr\|tinygltf" "$work/core-build/CMakeCache.txt" \
     "$work/core-build/CMakeFiles/core-only.dir/link.txt"; then
  echo "COMPONENTS core still finds or links OpenEXR/tinygltf" >&2
  exit 1
fi
"$work/core-build/core-only" | grep -q "core-only: [1-9]"
# Nor OpenColorIO: core's ocio node backend is the one that says afterglow was built without it.
if grep -qi "opencolorio\|afterglow_ocio\.a" "$work/core-build/CMakeFiles/core-only.dir/link.txt"; then
  echo "COMPONENTS core links OpenColorIO" >&2
  exit 1
fi
# COMPONENTS ocio, where this build has OpenColorIO, links the real backend in its place.
if [ -f "$work/prefix/lib/cmake/afterglow/afterglowOcioTargets.cmake" ]; then
  cmake -S "$src/tests/embed/core_only" -B "$work/ocio-build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        "-DAFTERGLOW_COMPONENTS=core;ocio" -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/ocio-configure.log"
  cmake --build "$work/ocio-build" -j2 > "$work/ocio-build.log"
  link="$work/ocio-build/CMakeFiles/core-only.dir/link.txt"
  grep -q "libafterglow_ocio\.a" "$link" && grep -qi "opencolorio" "$link" &&
    ! grep -q "afterglow_ocio_absent" "$link" || { echo "COMPONENTS ocio: wrong backend linked" >&2; exit 1; }
  "$work/ocio-build/core-only" | grep -q "core-only: [1-9]"
fi
# An unknown component is refused by name.
if cmake -S "$src/tests/embed/core_only" -B "$work/bad-build" -DAFTERGLOW_COMPONENTS=colour \
     -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/bad-configure.log" 2>&1; then
  echo "COMPONENTS colour was accepted" >&2
  exit 1
fi
grep -q "no component 'colour'" "$work/bad-configure.log"
# The sample's sources, copied out of the checkout: only the prefix supplies afterglow.
mkdir -p "$work/sample"
cp "$src/samples/embed/CMakeLists.txt" "$src/samples/embed/main.cpp" "$src/samples/embed/host.h" \
   "$src/samples/embed/described.h" "$work/sample/"
cmake -S "$work/sample" -B "$work/sample-build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/sample-build" -j2 > "$work/build.log"
if grep -q "$src/engine" "$work/sample-build/CMakeFiles/afterglow-embed.dir/flags.make"; then
  echo "the installed package points into the source tree" >&2
  exit 1
fi
mkdir -p "$work/run"
cd "$work/run"
"$work/sample-build/afterglow-embed" --out "$work/run" --size 64x48 --frames 3
test -s "$work/run/embed.png"
# Its first frame against this build's CLI on the same frame: one code in 8 bits at most.
"$build/bin/afterglow" run --quiet --input "$work/run/frame.exr" --output "$work/run/cli.png"
"$work/sample-build/afterglow-embed" --compare "$work/run/embed.png" "$work/run/cli.png"
