#!/usr/bin/env python3
"""Where a crease-benchmark case loses: the truth it misses and the lines it draws off the truth.

Reads a run of crease_bench.py made with --json (its --work folder keeps each case's lines.json)
and, per case, bins by length at tau = 0.5% of the diagonal (--tau):

- missed truth: the crease length farther than tau from every line, by the crease's dihedral
  angle and by the distance across to the nearest other crease (in sampling spacings): two
  creases closer than the estimates' reach read as one;
- false lines: the line length farther than tau from every crease of over 30 degrees (the
  truth), by what is near it instead: a weaker mesh edge of 15-30 or 5-15 degrees within tau (a
  real fold of the sampled surface that the truth leaves out, such as a tessellated cylinder's
  facets), a line between two creases (a crease within 6 spacings on one side and another within
  8 on the other: a narrow flat or rim read as one rounded edge), or nothing (noise, a face).

    python3 bench/creases/crease_diagnose.py RUN.json --work WORK [--parts "rotor turbine"]
        [--densities 50000] [--noise 0.0025]

The meshes come from --mesh-dir or, by default, from scripts/cgal_data.sh.
"""
import argparse
import json
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crease_bench  # noqa: E402
import crease_truth  # noqa: E402

ANGLE_BINS = [(30, 45), (45, 60), (60, 80), (80, 100), (100, 181)]
NEIGHBOUR_BINS = [(0, 2), (2, 4), (4, 8), (8, np.inf)]  # spacings


def posed_truth(mesh_dir, rec, cache):
    """All mesh edges with their dihedral angle (any angle), posed like the case's cloud."""
    part = rec["part"]
    if part not in cache:
        v, t, _ = crease_truth.load_off(os.path.join(mesh_dir, part + ".off"))
        cache[part] = crease_truth.find_creases(v, t, 0.0)
    res = cache[part]
    verts = res["vertices"]
    centre = (verts.min(0) + verts.max(0)) / 2
    rot, shift = np.array(rec["rotation"]), np.array(rec["translation"])
    seg = res["segments"]
    a = (seg[:, 0] - centre) @ rot.T + centre + shift
    b = (seg[:, 1] - centre) @ rot.T + centre + shift
    return a, b, res["angle_deg"]


def share(weights, mask):
    total = weights.sum()
    return float(weights[mask].sum() / total) if total > 0 else 0.0


def nearest_across(seg_a, seg_b, spacing, reach):
    """Per crease segment sample (every half spacing): the distance to the nearest other crease
    sample that lies across it (its offset mostly perpendicular to the crease), within reach;
    inf where none. Returns the samples and the distances."""
    samples, _, seg = crease_bench.densify(seg_a, seg_b, 0.5 * spacing)
    d = seg_b[seg] - seg_a[seg]
    directions = d / np.maximum(np.linalg.norm(d, axis=1), 1e-300)[:, None]
    tree = cKDTree(samples)
    pairs = tree.sparse_distance_matrix(tree, reach, output_type="ndarray")
    i, j, dist = pairs["i"], pairs["j"], pairs["v"]
    off = samples[j] - samples[i]
    along = np.abs(np.einsum("ij,ij->i", off, directions[i]))
    ok = (dist > 0.5 * spacing) & (along < 0.5 * dist)
    best = np.full(len(samples), np.inf)
    np.minimum.at(best, i[ok], dist[ok])
    return samples, best


def opposite_sides(points, truth_samples, spacing):
    """Per point: distance to the nearest truth sample (d1) and to the nearest one on the other
    side of the point from it (d2), within 12 spacings; inf where none."""
    tree = cKDTree(truth_samples)
    d1, j1 = tree.query(points)
    d2 = np.full(len(points), np.inf)
    reach = 12 * spacing
    for i in np.flatnonzero(np.isfinite(d1) & (d1 < reach)):
        u = truth_samples[j1[i]] - points[i]
        u /= max(np.linalg.norm(u), 1e-300)
        near = tree.query_ball_point(points[i], reach)
        if not near:
            continue
        w = truth_samples[near] - points[i]
        dw = np.linalg.norm(w, axis=1)
        opposite = (dw > 0) & (w @ u < -0.5 * dw)
        if opposite.any():
            d2[i] = dw[opposite].min()
    return d1, d2


def diagnose(rec, work, mesh_dir, tau_frac, cache):
    diag, spacing = rec["diagonal"], rec.get("sampling_spacing", rec["spacing"])
    tau, step = tau_frac * diag, 0.0005 * diag
    a, b, angle = posed_truth(mesh_dir, rec, cache)
    strong = angle > 30
    truth = crease_bench.SegmentSet(a[strong], b[strong], step)
    weak15 = crease_bench.SegmentSet(a[(angle >= 15) & ~strong], b[(angle >= 15) & ~strong], step)
    weak5 = crease_bench.SegmentSet(a[(angle >= 5) & (angle < 15)], b[(angle >= 5) & (angle < 15)], step)
    case = f"{rec['part']}-{rec['density']}-{rec['noise']:g}"
    with open(os.path.join(work, case, "features", "lines.json")) as f:
        lines = json.load(f)["lines"]
    pa, pb = crease_bench.polylines_to_segments([np.asarray(l["points"], float).reshape(-1, 3) for l in lines])
    pred = crease_bench.SegmentSet(pa, pb, step)
    out = [f"### {case}: spacing {spacing / diag * 100:.3f}% of the diagonal, tau {tau / spacing:.2f} spacings"]

    # Missed truth.
    missed = pred.distance(truth.samples) > tau
    sample_angle = angle[strong][truth.seg]
    coarse, coarse_across = nearest_across(truth.a, truth.b, spacing, 12 * spacing)
    across = coarse_across[cKDTree(coarse).query(truth.samples)[1]] / spacing
    w = truth.weights
    out.append(f"missed: {share(w, missed):.2f} of the truth's length")
    for lo, hi in ANGLE_BINS:
        m = (sample_angle >= lo) & (sample_angle < hi)
        if m.any():
            out.append(f"  dihedral {lo:3d}-{hi:<3d} deg: {share(w, m):.2f} of the truth, {share(w[m], missed[m]):.2f} of it missed")
    for lo, hi in NEIGHBOUR_BINS:
        m = (across >= lo) & ((across < hi) | ~np.isfinite(hi))
        if m.any():
            label = f"{lo:g}-{hi:g}" if np.isfinite(hi) else f"over {lo:g}"
            out.append(f"  next crease {label:>7} spacings across: {share(w, m):.2f} of the truth, "
                       f"{share(w[m], missed[m]):.2f} of it missed")

    # False lines.
    if len(pred) == 0:
        out.append("false: no lines")
        return "\n".join(out)
    pw = pred.weights
    off = truth.distance(pred.samples) > tau
    near15 = off & (weak15.distance(pred.samples) <= tau)
    near5 = off & ~near15 & (weak5.distance(pred.samples) <= tau)
    rest = off & ~near15 & ~near5
    d1, d2 = opposite_sides(pred.samples[rest], truth.samples, spacing)
    between = np.zeros(len(pw), bool)
    between[np.flatnonzero(rest)] = (d1 < 6 * spacing) & (d2 < 8 * spacing)
    out.append(f"false: {share(pw, off):.2f} of the lines' length")
    out.append(f"  near a 15-30 degree mesh edge: {share(pw, near15):.2f}")
    out.append(f"  near a 5-15 degree mesh edge:  {share(pw, near5):.2f}")
    out.append(f"  between two creases:           {share(pw, between):.2f}")
    out.append(f"  near no edge of 5 degrees:     {share(pw, rest & ~between):.2f}")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", help="the --json of a crease_bench.py run")
    ap.add_argument("--work", required=True, help="that run's --work folder")
    ap.add_argument("--mesh-dir", help="folder of the .off meshes (default: from scripts/cgal_data.sh)")
    ap.add_argument("--parts", default="", help="only these parts")
    ap.add_argument("--densities", default="", help="only these densities")
    ap.add_argument("--noise", default="", help="only these noise levels")
    ap.add_argument("--tau", type=float, default=0.005, help="tolerance, fraction of the diagonal")
    args = ap.parse_args(argv)
    if not (0 < args.tau < 1):
        sys.exit(f"crease_diagnose: --tau {args.tau} must lie in (0, 1)")
    try:
        with open(args.run) as f:
            run = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"crease_diagnose: cannot read {args.run}: {e}")
    if not isinstance(run, dict) or not isinstance(run.get("cases"), list):
        sys.exit(f"crease_diagnose: {args.run} is not a crease_bench.py --json file (no 'cases')")
    mesh_dir = args.mesh_dir or os.path.join(crease_bench.cgal_data(), "meshes")
    split = lambda s: s.replace(",", " ").split()
    parts = set(split(args.parts))
    densities = {int(float(x)) for x in split(args.densities)}
    noises = {float(x) for x in split(args.noise)}
    cache = {}
    chosen = [r for r in run["cases"] if (not parts or r["part"] in parts) and
              (not densities or r["density"] in densities) and (not noises or r["noise"] in noises)]
    if not chosen:
        sys.exit("crease_diagnose: no case of the run matches --parts / --densities / --noise")
    for rec in chosen:
        try:
            print(diagnose(rec, args.work, mesh_dir, args.tau, cache) + "\n")
        except FileNotFoundError as e:
            sys.exit(f"crease_diagnose: {e.filename} is missing (is --work the run's work folder?)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
