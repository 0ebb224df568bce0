#!/usr/bin/env bash
# Curves written by `cloudcurves draw` read back by independent tools: the DXF by ezdxf (its audit
# must be clean and every polyline must carry the JSON output's points), the SVG rendered by
# rsvg-convert (librsvg) to a PNG that has drawn pixels. Exit 77 (skipped) if a tool is missing.
#   usage: curves_in_other_tools.sh CLOUDCURVES_BINARY SOURCE_DIR
set -euo pipefail
cli=$1
src=$2
for tool in /usr/bin/python3 rsvg-convert; do
  command -v "$tool" >/dev/null || { echo "missing $tool (scripts/deps.sh installs it)"; exit 77; }
done
/usr/bin/python3 -c "import ezdxf" 2>/dev/null || { echo "missing python3-ezdxf"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cli" -q sample last -n 40000 -o "$work/last.ply"
for mode in smooth-spline subdivide; do
  for ext in json dxf svg; do
    "$cli" -q draw "$work/last.ply" --design "$src/examples/last_design.json" --mode "$mode" -o "$work/$mode.$ext"
  done
  /usr/bin/python3 "$src/tests/external/check_dxf.py" "$work/$mode.dxf" "$work/$mode.json"
  rsvg-convert --format png --width 800 -o "$work/$mode.png" "$work/$mode.svg"
  # A PNG of 800 px width whose pixels are not all one colour, decoded with the standard library.
  /usr/bin/python3 "$src/tests/external/check_png.py" "$work/$mode.png" --width 800 --drawn
done
