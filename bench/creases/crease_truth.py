#!/usr/bin/python3
"""Ground-truth sharp creases of a triangle mesh (OFF), for the crease benchmark.

A crease is a mesh edge shared by exactly two faces whose normals differ by more than
--angle degrees (default 30). It is a ridge when convex (the far vertex of one face lies below
the other face's plane, outward orientation), a valley when concave.

    python3 crease_truth.py MESH.off [--angle 30] [--json out.json]

Prints the mesh checks (closed? consistently oriented? flipped?) and the crease counts and
lengths; --json writes the segments. The benchmark imports load_off() and find_creases().
"""
import argparse
import json
import sys

import numpy as np


def load_off(path):
    """Returns (vertices (V,3) float64, triangles (T,3) int64, polygon count).

    '#' comments and blank lines are skipped anywhere; the counts may follow the magic on its
    line. Polygons are fan-triangulated from their first vertex. Extra per-vertex or per-face
    values (normals, colours) are ignored."""
    with open(path, "r", encoding="utf-8", errors="replace") as f:
        lines = [l.split("#", 1)[0].split() for l in f]
    lines = [l for l in lines if l]
    if not lines or lines[0][0] not in ("OFF", "COFF", "NOFF", "CNOFF"):
        raise ValueError(f"{path}: not an OFF file (no OFF/COFF/NOFF header)")
    counts, li = (lines[0][1:], 1) if len(lines[0]) > 1 else ((lines[1] if len(lines) > 1 else []), 2)
    try:
        nv, nf = int(counts[0]), int(counts[1])
    except (IndexError, ValueError):
        raise ValueError(f"{path}: bad OFF counts line") from None
    if li + nv + nf > len(lines):
        raise ValueError(f"{path}: file ends before {nv} vertices and {nf} faces")
    try:
        verts = np.array([[float(x) for x in lines[li + i][:3]] for i in range(nv)], dtype=np.float64)
    except ValueError:
        raise ValueError(f"{path}: a vertex line is not three numbers") from None
    tris = []
    for j in range(nf):
        rec = lines[li + nv + j]
        n = int(rec[0])
        idx = [int(x) for x in rec[1:1 + n]]
        if len(idx) != n or n < 3:
            raise ValueError(f"{path}: face {j} is malformed")
        if min(idx) < 0 or max(idx) >= nv:
            raise ValueError(f"{path}: face {j} has a vertex index out of range")
        for k in range(1, n - 1):
            tris.append((idx[0], idx[k], idx[k + 1]))
    return verts, np.array(tris, dtype=np.int64).reshape(-1, 3), nf


def weld(verts, tris):
    """Merges vertices with identical coordinates (polygon soups would otherwise have no shared
    edges). Returns (verts, tris, merged count)."""
    uniq, inverse = np.unique(verts, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    return uniq, inverse[tris], len(verts) - len(uniq)


def signed_volume(verts, tris):
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def find_creases(verts, tris, angle_deg=30.0):
    """Returns a dict: 'segments' (C,2,3), 'convex' (C,) bool, 'faces' (C,2) (the input triangles on
    either side), and the mesh checks.

    Orientation: flipped when the signed volume is negative (so normals point outward for a
    closed, consistently oriented mesh). Edges traversed in the same direction by both faces
    are counted as inconsistent; their convexity test would be meaningless, so they are
    classified with the second face flipped to agree with the first."""
    verts, tris, merged = weld(np.asarray(verts, float), np.asarray(tris, np.int64))
    # Degenerate triangles (repeated index) carry no edge information.
    ok = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
    tris = tris[ok]
    original = np.flatnonzero(ok)  # index in the input of each kept triangle
    vol = signed_volume(verts, tris)
    flipped = vol < 0
    if flipped:
        tris = tris[:, [0, 2, 1]]
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    n = np.cross(b - a, c - a)
    area2 = np.linalg.norm(n, axis=1)
    scale = np.linalg.norm(verts.max(0) - verts.min(0))
    good = area2 > 1e-14 * scale * scale
    n = n / np.where(good, area2, 1.0)[:, None]

    # Directed half-edges (u -> v) with their face and the face's third vertex.
    t = len(tris)
    u = tris[:, [0, 1, 2]].reshape(-1)
    v = tris[:, [1, 2, 0]].reshape(-1)
    w = tris[:, [2, 0, 1]].reshape(-1)
    face = np.repeat(np.arange(t), 3)
    lo, hi = np.minimum(u, v), np.maximum(u, v)
    key = lo * (len(verts) + 1) + hi
    order = np.argsort(key, kind="stable")
    key_s = key[order]
    starts = np.flatnonzero(np.r_[True, key_s[1:] != key_s[:-1]])
    counts = np.diff(np.r_[starts, len(key_s)])
    boundary = int((counts == 1).sum())
    nonmanifold = int((counts > 2).sum())
    two = starts[counts == 2]
    h1, h2 = order[two], order[two + 1]
    f1, f2 = face[h1], face[h2]
    inconsistent = u[h1] == u[h2]  # both faces walk the edge the same way
    both_good = good[f1] & good[f2]
    n2 = np.where(inconsistent[:, None], -n[f2], n[f2])
    cosang = np.clip(np.einsum("ij,ij->i", n[f1], n2), -1.0, 1.0)
    sharp = both_good & (cosang < np.cos(np.radians(angle_deg)))
    # Convex when face 2's far vertex lies below face 1's plane (outward normal).
    height = np.einsum("ij,ij->i", n[f1], verts[w[h2]] - verts[u[h1]])
    convex = height < 0
    sel = np.flatnonzero(sharp)
    segs = np.stack([verts[u[h1][sel]], verts[v[h1][sel]]], axis=1)
    lengths = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1)
    return {
        "segments": segs,
        "convex": convex[sel],
        "faces": np.stack([original[f1[sel]], original[f2[sel]]], axis=1),  # input triangles of each crease
        "angle_deg": np.degrees(np.arccos(cosang[sel])),
        "vertices": verts,
        "triangles": tris,
        "checks": {
            "vertices": int(len(verts)),
            "triangles": int(t),
            "welded_vertices": int(merged),
            "degenerate_triangles": int((~ok).sum() + (~good).sum()),
            "boundary_edges": boundary,
            "nonmanifold_edges": nonmanifold,
            "inconsistent_edges": int(inconsistent.sum()),
            "closed": boundary == 0 and nonmanifold == 0,
            "signed_volume": vol,
            "flipped": bool(flipped),
            "creases": int(len(sel)),
            "ridge_creases": int(convex[sel].sum()),
            "valley_creases": int((~convex[sel]).sum()),
            "ridge_length": float(lengths[convex[sel]].sum()),
            "valley_length": float(lengths[~convex[sel]].sum()),
            "diagonal": float(scale),
        },
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh")
    ap.add_argument("--angle", type=float, default=30.0, help="dihedral threshold in degrees (default 30)")
    ap.add_argument("--json", help="write the crease segments and checks here")
    args = ap.parse_args(argv)
    try:
        verts, tris, nfaces = load_off(args.mesh)
    except (OSError, ValueError) as e:
        print(f"crease_truth: {e}", file=sys.stderr)
        return 2
    res = find_creases(verts, tris, args.angle)
    ch = res["checks"]
    print(f"{args.mesh}: {nfaces} faces -> {ch['triangles']} triangles, {ch['vertices']} vertices")
    print("  closed: %s (boundary edges %d, non-manifold %d); inconsistent edges %d; signed volume %.6g%s"
          % (ch["closed"], ch["boundary_edges"], ch["nonmanifold_edges"], ch["inconsistent_edges"],
             ch["signed_volume"], " (flipped)" if ch["flipped"] else ""))
    print("  creases > %g deg: %d ridge (length %.4g), %d valley (length %.4g); diagonal %.4g"
          % (args.angle, ch["ridge_creases"], ch["ridge_length"], ch["valley_creases"], ch["valley_length"],
             ch["diagonal"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"mesh": args.mesh, "angle_deg": args.angle, "checks": ch,
                       "creases": [{"type": "ridge" if cv else "valley", "angle_deg": float(an),
                                    "points": s.tolist()}
                                   for s, cv, an in zip(res["segments"], res["convex"], res["angle_deg"])]},
                      f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
