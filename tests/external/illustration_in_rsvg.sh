#!/usr/bin/env bash
# The illustration of the synthetic stone tool (its ground-truth ridges as lines), in both styles
# and with all four views, rendered by an independent renderer (rsvg-convert, librsvg) and the
# pixels checked: both faces drawn side by side, black on white only in the lithic style, red
# ridges over grey shading in the analysis style. Exit 77 (skipped) if a tool is missing.
#   usage: illustration_in_rsvg.sh STONE_ILLUSTRATION_BINARY SOURCE_DIR
set -euo pipefail
draw=$1
src=$2
for tool in /usr/bin/python3 rsvg-convert; do
  command -v "$tool" >/dev/null || { echo "missing $tool (scripts/deps.sh installs it)"; exit 77; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
check="/usr/bin/python3 $src/tests/external/check_png.py"
"$draw" "$work/lithic.svg" -n 60000
rsvg-convert --format png --width 600 -o "$work/lithic.png" "$work/lithic.svg"
$check "$work/lithic.png" --width 600 --drawn --dark-halves --neutral
"$draw" "$work/analysis.svg" -n 60000 --style analysis
rsvg-convert --format png --width 600 -o "$work/analysis.png" "$work/analysis.svg"
$check "$work/analysis.png" --width 600 --drawn --dark-halves --colour red
"$draw" "$work/views.svg" -n 60000 --views left,front,right,back --labels
rsvg-convert --format png --width 900 -o "$work/views.png" "$work/views.svg"
$check "$work/views.png" --width 900 --drawn --dark-halves --neutral
