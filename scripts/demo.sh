#!/usr/bin/env bash
# The main job on the embedded samples (no download): builds, writes the sample clouds, draws the
# stone tool's feature lines as a lithic illustration and the designer's style lines on the last
# (topline, vamp line, quarter lines, featherline). Output goes to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DCLOUDCURVES_BUILD_TESTS=OFF -DCLOUDCURVES_BUILD_BENCH=OFF >&2
out=out/demo
mkdir -p "$out"
cli=build/bin/cloudcurves
"$cli" sample stone -n 200000 -o "$out/stone_tool.ply"
"$cli" sample last -n 200000 -o "$out/shoe_last.ply" --design "$out/last_style_lines.json"
"$cli" sample patch -n 100000 -o "$out/bspline_patch.ply"
"$cli" info "$out/stone_tool.ply" | tee "$out/stone_tool.info.txt"
# Feature lines of the stone tool (method.md Part B) and its line drawing, front and back, to scale.
"$cli" features "$out/stone_tool.ply" -o "$out/stone_tool_features" --dxf
# The last's style lines (written by `sample last --design`, the same as examples/last_design.json)
# drawn onto its cloud (method.md Part A, smooth projected splines), with a light SVG preview.
for ext in obj svg json; do
  "$cli" draw "$out/shoe_last.ply" --design "$out/last_style_lines.json" --mode smooth-spline -o "$out/last_curves.$ext"
done
echo
echo "output: $(pwd)/$out"
echo "  clouds: stone_tool.ply shoe_last.ply bspline_patch.ply (info: stone_tool.info.txt)"
echo "  stone tool illustration: stone_tool_features/illustration.svg (lines: ridges.obj valleys.obj lines.json lines.dxf)"
echo "  style lines on the last (topline, vamp, quarter_lateral, quarter_medial, featherline):"
echo "    design: last_style_lines.json; drawn: last_curves.obj last_curves.svg (side view) last_curves.json"
