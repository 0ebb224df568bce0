#!/usr/bin/python3
"""Reads a DXF file with ezdxf (an independent reader), runs its audit and, given a JSON file of
curves or lines ({"curves"|"lines": [{"points": [[x, y, z], ...]}, ...]}), checks that every
polyline is there with its points, in order, to 1e-6 relative to the drawing's size.

usage: check_dxf.py FILE.dxf [EXPECTED.json]      exit 0 ok, 1 failed, 77 ezdxf missing
"""
import json
import sys

try:
    import ezdxf
except ImportError:
    print("check_dxf: python3-ezdxf is not installed", file=sys.stderr)
    sys.exit(77)


def polylines_of(doc):
    """Point lists of the 3D POLYLINE, LWPOLYLINE and SPLINE (fit or control points) entities."""
    found = []
    for e in doc.modelspace():
        kind = e.dxftype()
        if kind == "POLYLINE":
            found.append([tuple(v.dxf.location) for v in e.vertices])
        elif kind == "SPLINE":
            pts = e.fit_points if len(e.fit_points) else e.control_points
            found.append([tuple(p) for p in pts])
    return found


def main():
    if len(sys.argv) not in (2, 3):
        print(__doc__, file=sys.stderr)
        return 2
    try:
        doc = ezdxf.readfile(sys.argv[1])
    except (IOError, ezdxf.DXFError) as error:
        print(f"check_dxf: {sys.argv[1]}: ezdxf cannot read it: {error}", file=sys.stderr)
        return 1
    auditor = doc.audit()
    if auditor.has_errors:
        for error in auditor.errors:
            print("audit error:", error, file=sys.stderr)
        return 1
    lines = [p for p in polylines_of(doc) if p]
    print(f"check_dxf: {sys.argv[1]}: DXF {doc.dxfversion}, audit clean, {len(lines)} polylines")
    if len(sys.argv) == 3:
        with open(sys.argv[2]) as f:
            expected_doc = json.load(f)
        expected = [c["points"] for c in expected_doc.get("curves", expected_doc.get("lines", []))]
        polylines = [e for e in doc.modelspace() if e.dxftype() == "POLYLINE"]
        if len(polylines) != len(expected):
            print(f"check_dxf: {len(polylines)} POLYLINE entities, expected {len(expected)}", file=sys.stderr)
            return 1
        scale = max(1.0, max(abs(c) for pts in expected for p in pts for c in p))
        for i, (entity, want) in enumerate(zip(polylines, expected)):
            got = [tuple(v.dxf.location) for v in entity.vertices]
            if not entity.is_3d_polyline:
                print(f"check_dxf: polyline {i} is not a 3D polyline", file=sys.stderr)
                return 1
            if len(got) != len(want):
                print(f"check_dxf: polyline {i} has {len(got)} vertices, expected {len(want)}", file=sys.stderr)
                return 1
            for k, (g, w) in enumerate(zip(got, want)):
                if max(abs(a - b) for a, b in zip(g, w)) > 1e-6 * scale:
                    print(f"check_dxf: polyline {i} vertex {k}: {g} != {w}", file=sys.stderr)
                    return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
