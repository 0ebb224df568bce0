#!/usr/bin/env python3
"""Checks a PNG rendered by an independent tool (rsvg-convert) with the standard library alone.

usage: check_png.py PNG --width W [--drawn] [--dark-halves] [--neutral] [--colour blue|red]...
  --drawn        the pixels are not all one colour
  --dark-halves  ink (dark or strongly coloured pixels) in the left and in the right half of the
                 top four fifths (two views side by side; the scale bar is below them)
  --neutral      every pixel grey (r = g = b): black on white only
  --colour C     some pixels clearly blue or red (the analysis style's lines)
"""
import struct
import sys
import zlib


def decode(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat = 8, b""
    width = height = depth = colour = 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    assert depth == 8, f"bit depth {depth}"
    channels = {6: 4, 2: 3, 4: 2, 0: 1}[colour]
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(channels, stride):
                line[i] = (line[i] + line[i - channels]) & 255
        elif f == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif f == 3:
            for i in range(stride):
                left = line[i - channels] if i >= channels else 0
                line[i] = (line[i] + (left + prev[i]) // 2) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - channels] if i >= channels else 0
                b = prev[i]
                c = prev[i - channels] if i >= channels else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line

    def pixel(x, y):  # (r, g, b) composited on white
        v = rows[y][x * channels:(x + 1) * channels]
        if channels in (1, 2):
            rgb, alpha = (v[0],) * 3, (v[1] if channels == 2 else 255)
        else:
            rgb, alpha = tuple(v[:3]), (v[3] if channels == 4 else 255)
        return tuple((c * alpha + 255 * (255 - alpha)) // 255 for c in rgb)

    return width, height, pixel


def main():
    args = sys.argv[1:]
    path = args.pop(0)
    width, height, pixel = decode(path)
    want_width = None
    checks = []
    while args:
        a = args.pop(0)
        if a == "--width":
            want_width = int(args.pop(0))
        elif a == "--colour":
            checks.append(("colour", args.pop(0)))
        else:
            checks.append((a, None))
    if want_width is not None:
        assert width == want_width, (width, want_width)
    assert height > 50, height
    px = [pixel(x, y) for y in range(0, height, 2) for x in range(0, width, 2)]
    for check, arg in checks:
        if check == "--drawn":
            assert len(set(px)) > 2, "the rendered SVG is blank"
        elif check == "--dark-halves":
            for half in (0, 1):
                xs = range(half * width // 2, (half + 1) * width // 2, 2)
                ink = sum(1 for y in range(0, height * 4 // 5, 2) for x in xs
                          if max(pixel(x, y)) < 80 or max(pixel(x, y)) - min(pixel(x, y)) > 60)
                assert ink > 100, f"no drawing in the {'left' if half == 0 else 'right'} half ({ink} ink pixels)"
        elif check == "--neutral":
            coloured = [p for p in px if max(p) - min(p) > 8]
            assert not coloured, f"{len(coloured)} coloured pixels in a black-on-white drawing, e.g. {coloured[0]}"
        elif check == "colour":
            if arg == "blue":
                hits = sum(1 for r, g, b in px if b > r + 60 and b > 120)
            elif arg == "red":
                hits = sum(1 for r, g, b in px if r > b + 60 and r > 120)
            else:
                raise SystemExit(f"unknown colour {arg}")
            assert hits > 50, f"no {arg} pixels ({hits})"
        else:
            raise SystemExit(f"unknown check {check}")
    print(f"{path}: {width} x {height}, checks passed: {' '.join(c if a is None else f'{c}={a}' for c, a in checks)}")


if __name__ == "__main__":
    main()
