#!/bin/sh
# Regenerates the files derived from the node registry (passes/*.cpp):
#   graph-configs/schema/graph.schema.json   (afterglow schema)
#   docs/passes.md                           (afterglow passes --format markdown)
# The tests ConfigGenerated.SchemaIsCurrent / PassesDocIsCurrent fail until this is run
# after a node type or parameter changes.
#
# usage: scripts/gen-docs.sh [build-dir]     (default: build; builds the CLI first)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
cmake --build "$build" --target afterglow
cli="$build/bin/afterglow"

# Write to a temporary file first, so a failing command leaves the committed file alone.
regen() {
    out=$1
    shift
    "$cli" "$@" > "$out.tmp"
    if cmp -s "$out.tmp" "$out"; then
        rm "$out.tmp"
        echo "unchanged: ${out#"$root"/}"
    else
        mv "$out.tmp" "$out"
        echo "updated:   ${out#"$root"/}"
    fi
}
mkdir -p "$root/graph-configs/schema" "$root/docs"
regen "$root/graph-configs/schema/graph.schema.json" schema
regen "$root/docs/passes.md" passes --format markdown
