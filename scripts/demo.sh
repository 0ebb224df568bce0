#!/usr/bin/env bash
# The main job on the embedded samples (no download): builds, writes the sample clouds and
# reports on them. Output goes to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DCLOUDCURVES_BUILD_TESTS=OFF -DCLOUDCURVES_BUILD_BENCH=OFF >&2
out=out/demo
mkdir -p "$out"
cli=build/bin/cloudcurves
"$cli" sample stone -n 200000 -o "$out/stone_tool.ply"
"$cli" sample last -n 200000 -o "$out/shoe_last.ply"
"$cli" sample patch -n 100000 -o "$out/bspline_patch.ply"
"$cli" info "$out/stone_tool.ply" | tee "$out/stone_tool.info.txt"
echo
echo "output: $(pwd)/$out (stone_tool.ply, shoe_last.ply, bspline_patch.ply, stone_tool.info.txt)"
