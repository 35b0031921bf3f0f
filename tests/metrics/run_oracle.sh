#!/bin/sh
# The npm oracle for engine/metrics (ctest metrics_node): installs the pinned colorjs.io and
# ssim.js into BUILD/npm-oracle when they are absent, runs oracle.mjs there (an ES module
# resolves packages beside itself, not through NODE_PATH), and hands its JSON to the
# checker. Any failure, npm's included, fails the test: there is no skip.
# Usage: run_oracle.sh BUILD_DIR SOURCE_DIR CHECKER
set -eu
build=$1 src=$2 checker=$3
dir=$build/npm-oracle
# Pinned: the oracle's answers must not move under the test.
pins="colorjs.io@0.7.1 ssim.js@3.5.0"
have() { # name version
    node -e "process.exit(require('$dir/node_modules/$1/package.json').version === '$2' ? 0 : 1)" 2>/dev/null
}
if ! have colorjs.io 0.7.1 || ! have ssim.js 3.5.0; then
    mkdir -p "$dir"
    npm install --prefix "$dir" --no-audit --no-fund --save-exact $pins ||
        { echo "metrics_node: npm could not install $pins" >&2; exit 1; }
fi
cp "$src/tests/metrics/oracle.mjs" "$dir/oracle.mjs"
node "$dir/oracle.mjs" > "$dir/oracle.json"
exec "$checker" "$dir/oracle.json"
