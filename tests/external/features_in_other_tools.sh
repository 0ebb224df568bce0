#!/usr/bin/env bash
# `cloudcurves features` outputs read back by independent tools: lines.dxf by ezdxf (clean audit,
# every line's points as in lines.json), illustration.svg in both styles rendered by
# rsvg-convert to a PNG with drawn pixels. Exit 77 (skipped) if a tool is missing.
#   usage: features_in_other_tools.sh CLOUDCURVES_BINARY SOURCE_DIR
set -euo pipefail
cli=$1
src=$2
command -v rsvg-convert >/dev/null || { echo "missing rsvg-convert (librsvg2-bin)"; exit 77; }
/usr/bin/python3 -c "import ezdxf" 2>/dev/null || { echo "missing python3-ezdxf"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cli" -q sample stone -n 40000 -o "$work/stone.ply"
"$cli" -q features "$work/stone.ply" -o "$work/lithic" --dxf
"$cli" -q features "$work/stone.ply" -o "$work/analysis" --style analysis --views front,back,left
/usr/bin/python3 "$src/tests/external/check_dxf.py" "$work/lithic/lines.dxf" "$work/lithic/lines.json"
for style in lithic analysis; do
  rsvg-convert --format png --width 900 -o "$work/$style.png" "$work/$style/illustration.svg"
done
# Lithic: black on white, both views drawn; analysis: red ridges over the shaded points.
/usr/bin/python3 "$src/tests/external/check_png.py" "$work/lithic.png" --width 900 --drawn --dark-halves --neutral
/usr/bin/python3 "$src/tests/external/check_png.py" "$work/analysis.png" --width 900 --drawn --colour red
