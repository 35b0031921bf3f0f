#!/bin/sh
# A project that add_subdirectory()s afterglow and then the sample, configured (not built:
# building the engine a second time would cost minutes of CI for what configuring already
# proves, that the engine's CMake works below another project's).
#   add_subdirectory.sh <afterglow build dir> <afterglow source dir>
set -eu
build=$1
src=$2
work=$build/subdirectory-test
rm -rf "$work"
cmake -S "$src/tests/embed/consumer" -B "$work" -DAFTERGLOW_SOURCE="$src" > "$work.log" 2>&1 ||
  { cat "$work.log"; exit 1; }
grep -q "afterglow-embed" "$work/Makefile" || grep -rq "afterglow-embed" "$work/CMakeFiles/Makefile2"
# The engine's targets live under the consumer's build tree, not at its top.
test -d "$work/afterglow"
