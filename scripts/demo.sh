#!/usr/bin/env bash
# The main job on the embedded samples (no download): builds, writes the sample clouds, draws the
# stone tool's feature lines as a lithic illustration and style lines on the last. Output goes to
# out/demo/.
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
# Feature lines of the stone tool (method.md Part B) and its line drawing, front and back, to scale.
"$cli" features "$out/stone_tool.ply" -o "$out/stone_tool_features" --dxf
# Style lines drawn onto the last (method.md Part A, smooth projected splines), with an SVG preview.
"$cli" draw "$out/shoe_last.ply" --design examples/last_design.json --mode smooth-spline -o "$out/last_curves.obj"
"$cli" draw "$out/shoe_last.ply" --design examples/last_design.json --mode smooth-spline -o "$out/last_curves.svg"
"$cli" draw "$out/shoe_last.ply" --design examples/last_design.json --mode smooth-spline -o "$out/last_curves.json"
echo
echo "output: $(pwd)/$out"
echo "  clouds: stone_tool.ply shoe_last.ply bspline_patch.ply (info: stone_tool.info.txt)"
echo "  stone tool illustration: stone_tool_features/illustration.svg (lines: ridges.obj valleys.obj lines.json lines.dxf)"
echo "  curves on the last: last_curves.obj last_curves.svg last_curves.json"
