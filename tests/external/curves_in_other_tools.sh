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
  # A PNG of 800 px width whose pixels are not all one colour: decode it with the standard library.
  /usr/bin/python3 - "$work/$mode.png" <<'PY'
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
pos, idat, width, height, colour = 8, b"", 0, 0, 0
while pos < len(data):
    length, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + length]
    if kind == b"IHDR":
        width, height, depth, colour = struct.unpack(">IIBB", body[:10])
    elif kind == b"IDAT":
        idat += body
    pos += 12 + length
raw = zlib.decompress(idat)
channels = {6: 4, 2: 3, 4: 2, 0: 1}[colour]
stride = width * channels + 1
distinct = set()
for y in range(0, height, 4):
    row = raw[y * stride + 1:(y + 1) * stride]  # filter byte skipped; filtered bytes still vary
    distinct.update(row[::channels * 7])
assert width == 800 and height > 50, (width, height)
assert len(distinct) > 2, "the rendered SVG is blank"
print(f"rsvg-convert: {sys.argv[1]}: {width} x {height}, drawn")
PY
done
