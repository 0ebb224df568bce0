#!/usr/bin/python3
"""Crease benchmark: cloudcurves' feature lines on CGAL's CAD meshes, beside CGAL's VCM.

For each part, density and noise level: sample the mesh (cloudcurves sample mesh), add Gaussian
noise, apply a random rigid pose to the cloud and to the ground truth (the mesh's creases,
crease_truth.py), run `cloudcurves features`, and score its lines against the creases at two
tolerances; run CGAL's VCM detector (vcm_features) on the same cloud and score its flagged
points the same way. See docs/crease_benchmark.md. Needs only Debian's python3-numpy and
python3-scipy; scripts/crease_bench.sh installs them, builds vcm_features and runs this.

    bash scripts/crease_bench.sh [options]              # the usual way
    /usr/bin/python3 bench/creases/crease_bench.py --cloudcurves BIN --vcm BIN [options]
"""
import argparse
import concurrent.futures
import json
import math
import os
import shlex
import subprocess
import sys
import tempfile
import time
import zlib

import numpy as np
from scipy.spatial import cKDTree

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import crease_truth  # noqa: E402

DEV_PARTS = "joint spool dragknob u pipe cross tripod star".split()
TAUS = (0.0025, 0.005)  # tolerances, fractions of the mesh's bounding-box diagonal
PLACEMENT_TAU = 0.005


# ---------------------------------------------------------------------------------------------
# Files


def read_ply_points(path, columns="xyz"):
    """The named columns (x y z) of a PLY's vertex element (ascii or binary, any scalar types);
    lists unsupported. columns: a string of one-letter names, or a list of names."""
    columns = list(columns)
    types = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
             "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
             "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}
    with open(path, "rb") as f:
        if f.readline().strip() != b"ply":
            raise ValueError(f"{path}: not a PLY file")
        fmt, elements = None, []
        while True:
            line = f.readline()
            if not line:
                raise ValueError(f"{path}: no end_header")
            w = line.decode("ascii", "replace").split()
            if not w or w[0] in ("comment", "obj_info"):
                continue
            if w[0] == "format":
                fmt = w[1]
            elif w[0] == "element":
                elements.append((w[1], int(w[2]), []))
            elif w[0] == "property":
                if w[1] == "list":
                    raise ValueError(f"{path}: list properties are not supported here")
                elements[-1][2].append((w[2], types[w[1]]))
            elif w[0] == "end_header":
                break
        if not elements or elements[0][0] != "vertex":
            raise ValueError(f"{path}: the vertex element must come first")
        _, count, props = elements[0]
        if fmt == "ascii":
            data = np.loadtxt(f, max_rows=count, ndmin=2)
            names = [p[0] for p in props]
            return data[:, [names.index(c) for c in columns]].astype(np.float64)
        endian = "<" if fmt == "binary_little_endian" else ">"
        dtype = np.dtype([(n, endian + t) for n, t in props])
        data = np.frombuffer(f.read(dtype.itemsize * count), dtype=dtype, count=count)
        return np.stack([data[c].astype(np.float64) for c in columns], axis=1)


def write_ply_double(path, pts):
    """Binary little-endian PLY with double x y z: full precision, fast to write and read."""
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\ncomment crease benchmark cloud\n"
                 "element vertex %d\nproperty double x\nproperty double y\nproperty double z\nend_header\n"
                 % len(pts)).encode("ascii"))
        f.write(np.ascontiguousarray(pts, dtype="<f8").tobytes())


def write_xyz(path, pts):
    np.savetxt(path, pts, fmt="%.9g")


def read_xyz(path):
    if os.path.getsize(path) == 0:
        return np.zeros((0, 3))
    return np.loadtxt(path, ndmin=2)[:, :3]


# ---------------------------------------------------------------------------------------------
# Geometry


def case_seed(seed, *key):
    """A fixed seed per case, independent of the order the cases run in."""
    return (seed * 1000003 + zlib.crc32(":".join(str(k) for k in key).encode())) % (2**31 - 1)


def random_pose(rng, diag):
    """Uniform random rotation (a normalised Gaussian quaternion) and a translation of length
    uniform in [0, diag / 2] in a uniform random direction."""
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    d = rng.normal(size=3)
    t = d / np.linalg.norm(d) * rng.uniform(0, 0.5) * diag
    return rot, t


def densify(seg_a, seg_b, step):
    """Splits each segment into pieces no longer than step; returns the pieces' midpoints, their
    lengths (the weights) and the index of the segment each came from."""
    length = np.linalg.norm(seg_b - seg_a, axis=1)
    keep = length > 0
    idx = np.flatnonzero(keep)
    m = np.maximum(1, np.ceil(length[idx] / step)).astype(np.int64)
    seg = np.repeat(idx, m)
    first = np.repeat(np.cumsum(m) - m, m)
    t = (np.arange(len(seg)) - first + 0.5) / np.repeat(m, m)
    pts = seg_a[seg] + (seg_b[seg] - seg_a[seg]) * t[:, None]
    return pts, np.repeat(length[idx] / m, m), seg


def point_segment_distance(p, a, b):
    ab = b - a
    denom = np.einsum("ij,ij->i", ab, ab)
    t = np.einsum("ij,ij->i", p - a, ab) / np.where(denom > 0, denom, 1.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p - (a + ab * t[:, None]), axis=1)


class SegmentSet:
    """Distances from points to a set of segments: the k nearest of the segments' dense samples
    propose candidate segments, whose exact distance is taken (so the sampling step does not
    bias the distances, which matters for the placement score)."""

    def __init__(self, seg_a, seg_b, step):
        self.a, self.b = seg_a, seg_b
        self.samples, self.weights, self.seg = densify(seg_a, seg_b, step)
        self.tree = cKDTree(self.samples) if len(self.samples) else None

    def __len__(self):
        return len(self.samples)

    def distance(self, q, k=8):
        if self.tree is None or len(q) == 0:
            return np.full(len(q), np.inf)
        k = min(k, len(self.samples))
        _, nn = self.tree.query(q, k=k)
        nn = nn.reshape(len(q), k)
        best = np.full(len(q), np.inf)
        for j in range(k):
            s = self.seg[nn[:, j]]
            best = np.minimum(best, point_segment_distance(q, self.a[s], self.b[s]))
        return best


def polylines_to_segments(polylines):
    a, b = [], []
    for pl in polylines:
        if len(pl) >= 2:
            a.append(pl[:-1])
            b.append(pl[1:])
    if not a:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.concatenate(a), np.concatenate(b)


def f1_of(p, r):
    if p is None or r is None:
        return 0.0 if (p is not None or r is not None) else None
    return 0.0 if p + r == 0 else 2 * p * r / (p + r)


def score_lines(pred, truth, taus, spacing):
    """pred, truth: SegmentSet. Length-weighted precision / recall / F1 per tau (absolute), the
    mean distance of the predicted samples within the placement tau (in spacings)."""
    out = {"pred_length": float(pred.weights.sum()), "truth_length": float(truth.weights.sum())}
    d_pred = truth.distance(pred.samples) if len(pred) else np.zeros(0)
    d_truth = pred.distance(truth.samples) if len(truth) else np.zeros(0)
    for name, tau in taus.items():
        p = float(pred.weights[d_pred <= tau].sum() / pred.weights.sum()) if len(pred) else None
        r = float(truth.weights[d_truth <= tau].sum() / truth.weights.sum()) if len(truth) else None
        if r is None and p is not None:
            p = 0.0  # predictions where there is no truth of this kind: all false
        out[name] = {"precision": p, "recall": r, "f1": f1_of(p, r)}
        if len(truth) and not len(pred):
            out[name] = {"precision": None, "recall": 0.0, "f1": 0.0}
    close = d_pred <= taus["placement"] if len(pred) else np.zeros(0, bool)
    out["placement_spacings"] = (float((d_pred[close] * pred.weights[close]).sum() / pred.weights[close].sum()
                                       / spacing) if close.any() else None)
    return out


def score_points(flagged, truth, taus, spacing):
    """VCM's flagged points: precision per point, recall per (length-weighted) truth sample."""
    out = {"flagged": int(len(flagged))}
    d_pred = truth.distance(flagged) if len(flagged) else np.zeros(0)
    if len(flagged):
        d_truth, _ = cKDTree(flagged).query(truth.samples)
    else:
        d_truth = np.full(len(truth), np.inf)
    for name, tau in taus.items():
        p = float((d_pred <= tau).mean()) if len(flagged) else None
        r = float(truth.weights[d_truth <= tau].sum() / truth.weights.sum())
        out[name] = {"precision": p, "recall": r, "f1": f1_of(p, r) if p is not None else 0.0}
    close = d_pred <= taus["placement"]
    out["placement_spacings"] = float(d_pred[close].mean() / spacing) if close.any() else None
    return out


# ---------------------------------------------------------------------------------------------
# One case


def run(cmd, what):
    t0 = time.monotonic()
    res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seconds = time.monotonic() - t0
    if res.returncode != 0:
        raise RuntimeError(f"{what} failed (exit {res.returncode}): {' '.join(map(shlex.quote, cmd))}\n"
                           f"{res.stderr.strip()}")
    return res, seconds


def tau_names():
    return {f"tau{t:g}": t for t in TAUS}


def run_case(c):
    """c: dict with the case's settings (picklable, for --jobs)."""
    part, n, noise = c["part"], c["density"], c["noise"]
    work = c["dir"]
    os.makedirs(work, exist_ok=True)
    truth = c["truth"]
    diag = truth["diagonal"]
    rng_noise = np.random.default_rng(case_seed(c["seed"], part, n, noise, "noise"))
    rng_pose = np.random.default_rng(case_seed(c["seed"], part, n, "pose"))

    if c["facing"] is not None:  # a one-sided scan: the points on the faces that face the view
        raw = read_ply_points(c["raw"], ["x", "y", "z", "face"])
        pts = raw[c["facing"][raw[:, 3].astype(np.int64)], :3]
    else:
        pts = read_ply_points(c["raw"])
    # The sampling density's spacing, before noise (noise spreads the points and lengthens the
    # nearest-neighbour distances of the cloud the methods see, which is the placement unit).
    sampling_spacing = float(np.median(cKDTree(pts).query(pts, k=2)[0][:, 1]))
    if noise > 0:
        pts = pts + rng_noise.normal(scale=noise * diag, size=pts.shape)
    # The pose: about the mesh's box centre, so the translation alone moves the part.
    rot, t = random_pose(rng_pose, diag)
    centre = truth["centre"]

    def pose(x):
        return (x - centre) @ rot.T + centre + t

    pts = pose(pts)
    seg = truth["segments"]
    ta, tb = pose(seg[:, 0]), pose(seg[:, 1])
    convex = truth["convex"]
    cloud = os.path.join(work, "cloud.ply")
    write_ply_double(cloud, pts)
    spacing = float(np.median(cKDTree(pts).query(pts, k=2)[0][:, 1]))

    taus = {k: v * diag for k, v in tau_names().items()}
    taus["placement"] = PLACEMENT_TAU * diag
    step = min(TAUS) * diag / 5
    truth_all = SegmentSet(ta, tb, step)
    truth_ridge = SegmentSet(ta[convex], tb[convex], step)
    truth_valley = SegmentSet(ta[~convex], tb[~convex], step)

    rec = {"part": part, "density": n, "noise": noise, "seed": c["sample_seed"], "points": int(len(pts)),
           "view": c["view"],
           "diagonal": diag, "spacing": spacing, "spacing_per_diag": spacing / diag,
           "sampling_spacing": sampling_spacing,
           "rotation": rot.tolist(), "translation": t.tolist(),
           "truth_ridge_length": float(truth_ridge.weights.sum()),
           "truth_valley_length": float(truth_valley.weights.sum())}

    # Ours.
    outdir = os.path.join(work, "features")
    cmd = [c["cloudcurves"], "features", cloud, "-o", outdir, "--no-svg", "-q"] + c["features_args"]
    _, seconds = run(cmd, "cloudcurves features")
    with open(os.path.join(outdir, "lines.json")) as f:
        lines = json.load(f)
    polys = {"ridge": [], "valley": []}
    for line in lines["lines"]:
        polys[line["type"]].append(np.asarray(line["points"], dtype=np.float64).reshape(-1, 3))
    ra, rb = polylines_to_segments(polys["ridge"])
    va, vb = polylines_to_segments(polys["valley"])
    pred_ridge, pred_valley = SegmentSet(ra, rb, step), SegmentSet(va, vb, step)
    pred_all = SegmentSet(np.concatenate([ra, va]), np.concatenate([rb, vb]), step)
    all_score = score_lines(pred_all, truth_all, taus, spacing)
    ridge_score = score_lines(pred_ridge, truth_ridge, taus, spacing)
    valley_score = score_lines(pred_valley, truth_valley, taus, spacing)
    ours = {"seconds": seconds, "ridge_lines": len(polys["ridge"]), "valley_lines": len(polys["valley"]),
            "sharp_lines": sum(1 for l in lines["lines"] if l.get("sharp")),
            "sigma": lines.get("parameters", {}).get("sigma"),
            "length_ratio": (all_score["pred_length"] / all_score["truth_length"] if all_score["truth_length"] > 0
                             else None),
            "placement_spacings": all_score["placement_spacings"]}
    for name in tau_names():
        ours[name] = dict(all_score[name], ridge_f1=ridge_score[name]["f1"], valley_f1=valley_score[name]["f1"])
    rec["ours"] = ours

    # CGAL's VCM.
    if c["vcm"]:
        xyz = os.path.join(work, "cloud.xyz")
        flagged_path = os.path.join(work, "vcm_flagged.xyz")
        write_xyz(xyz, pts)
        res, seconds = run([c["vcm"], xyz, flagged_path] + c["vcm_args"], "vcm_features")
        info = json.loads(res.stdout.strip().splitlines()[-1])
        vs = score_points(read_xyz(flagged_path), truth_all, taus, spacing)
        vcm = {"seconds": seconds, "params": info, "flagged": vs["flagged"],
               "placement_spacings": vs["placement_spacings"]}
        for name in tau_names():
            vcm[name] = vs[name]
        rec["vcm"] = vcm
        if not c["keep"]:
            os.remove(xyz)
    if not c["keep"]:
        os.remove(cloud)
    return rec


# ---------------------------------------------------------------------------------------------
# Tables


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.{digits}f}"


def case_table(rec):
    sampling = (f", noise-free {rec['sampling_spacing'] / rec['diagonal']:.4f}" if "sampling_spacing" in rec else "")
    head = (f"### {rec['part']}, {rec['density']} points, noise {rec['noise']:g} diag "
            f"(spacing {rec['spacing_per_diag']:.4f} diag{sampling})\n\n"
            "| method | tau (diag) | precision | recall | F1 | ridge F1 | valley F1 | length ratio | "
            "placement (spacings) | seconds |\n|---|---|---|---|---|---|---|---|---|---|\n")
    rows = []
    for name, tau in tau_names().items():
        o = rec["ours"]
        rows.append(f"| ours | {tau:g} | {fmt(o[name]['precision'])} | {fmt(o[name]['recall'])} | "
                    f"{fmt(o[name]['f1'])} | {fmt(o[name]['ridge_f1'])} | {fmt(o[name]['valley_f1'])} | "
                    f"{fmt(o['length_ratio'], 2)} | {fmt(o['placement_spacings'], 2)} | {o['seconds']:.1f} |")
    if "vcm" in rec:
        for name, tau in tau_names().items():
            v = rec["vcm"]
            rows.append(f"| VCM | {tau:g} | {fmt(v[name]['precision'])} | {fmt(v[name]['recall'])} | "
                        f"{fmt(v[name]['f1'])} | | | | {fmt(v['placement_spacings'], 2)} | {v['seconds']:.1f} |")
    return head + "\n".join(rows) + "\n"


def mean(values):
    v = [x for x in values if x is not None]
    return sum(v) / len(v) if v else None


def summary_table(records, key, label):
    """Means over the cases of each group (key(rec)), then over all cases."""
    groups = {}
    for r in records:
        groups.setdefault(key(r), []).append(r)
    names = list(tau_names())
    has_vcm = any("vcm" in r for r in records)
    cols = [f"F1 ours @{tau_names()[n]:g}" for n in names]
    if has_vcm:
        cols += [f"F1 VCM @{tau_names()[n]:g}" for n in names]
    cols += [f"ridge F1 @{tau_names()[names[-1]]:g}", f"valley F1 @{tau_names()[names[-1]]:g}",
             "length ratio", "placement ours", "s ours"]
    if has_vcm:
        cols += ["placement VCM", "s VCM"]
    out = [f"| {label} | cases | " + " | ".join(cols) + " |", "|" + "---|" * (len(cols) + 2)]

    def row(name, rs):
        cells = [mean(r["ours"][n]["f1"] for r in rs) for n in names]
        if has_vcm:
            cells += [mean(r["vcm"][n]["f1"] for r in rs if "vcm" in r) for n in names]
        cells += [mean(r["ours"][names[-1]]["ridge_f1"] for r in rs),
                  mean(r["ours"][names[-1]]["valley_f1"] for r in rs)]
        text = [fmt(x) for x in cells]
        text += [fmt(mean(r["ours"]["length_ratio"] for r in rs), 2),
                 fmt(mean(r["ours"]["placement_spacings"] for r in rs), 2),
                 fmt(mean(r["ours"]["seconds"] for r in rs), 1)]
        if has_vcm:
            text += [fmt(mean(r["vcm"]["placement_spacings"] for r in rs if "vcm" in r), 2),
                     fmt(mean(r["vcm"]["seconds"] for r in rs if "vcm" in r), 1)]
        out.append(f"| {name} | {len(rs)} | " + " | ".join(text) + " |")

    for g in groups:  # in the order the cases ran (the command line's order)
        row(g if isinstance(g, str) else f"{g:g}", groups[g])
    row("**all**", records)
    return "\n".join(out) + "\n"


def summaries(records):
    text = "#### By part (means over densities and noise levels)\n\n"
    text += summary_table(records, lambda r: r["part"], "part")
    text += "\n#### By noise level (fraction of the diagonal; means over parts and densities)\n\n"
    text += summary_table(records, lambda r: r["noise"], "noise")
    text += "\n#### By density (points; means over parts and noise levels)\n\n"
    text += summary_table(records, lambda r: r["density"], "points")
    text += "\n#### By density and noise level (means over parts)\n\n"
    text += summary_table(records, lambda r: f"{r['density']} / {r['noise']:g}", "points / noise")
    return text


# ---------------------------------------------------------------------------------------------
# Driver


def cgal_data():
    script = os.path.join(REPO, "scripts", "cgal_data.sh")
    res = subprocess.run(["bash", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if res.returncode != 0:
        sys.exit(f"crease_bench: scripts/cgal_data.sh could not provide CGAL's data "
                 f"(exit {res.returncode}): {res.stderr.strip()}")
    return res.stdout.strip().splitlines()[-1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cloudcurves", default=os.path.join(REPO, "build", "bin", "cloudcurves"))
    ap.add_argument("--vcm", default=os.path.join(REPO, "build", "crease-bench", "vcm_features"),
                    help="the vcm_features program (scripts/crease_bench.sh builds it)")
    ap.add_argument("--no-vcm", action="store_true", help="skip CGAL's VCM")
    ap.add_argument("--vcm-args", default="", help="extra arguments for vcm_features, e.g. '--R-spacings 6'")
    ap.add_argument("--vcm-max-points", type=int, default=0,
                    help="run VCM only on clouds of at most this many points (0: all)")
    ap.add_argument("--parts", default=" ".join(DEV_PARTS), help="mesh names in CGAL's data/meshes")
    ap.add_argument("--densities", default="50000 200000")
    ap.add_argument("--noise", default="0 0.0025 0.005", help="Gaussian sigma, fractions of the diagonal")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--angle", type=float, default=30.0, help="crease dihedral threshold, degrees")
    ap.add_argument("--features-args", default="", help="extra arguments for cloudcurves features")
    ap.add_argument("--work", help="work folder (default: a new folder under build/crease-bench)")
    ap.add_argument("--keep", action="store_true", help="keep the posed clouds in the work folder")
    ap.add_argument("--jobs", type=int, default=1, help="cases run at once (timings are then shared)")
    ap.add_argument("--json", help="write all results here")
    ap.add_argument("--mesh-dir", help="folder of the .off meshes (default: from scripts/cgal_data.sh)")
    ap.add_argument("--view", action="store_true",
                    help="one-sided scans: only the faces that face a random direction per part (their normal "
                         "within 84 degrees of it), and only the creases between two such faces")
    ap.add_argument("--from-json", metavar="FILE", help="only print the tables of an earlier run's --json")
    args = ap.parse_args(argv)
    if args.from_json:
        with open(args.from_json) as f:
            saved = json.load(f)
        for rec in saved["cases"]:
            print(case_table(rec))
        print("## Summary\n")
        print(summaries(saved["cases"]))
        return 0

    split = lambda s: s.replace(",", " ").split()
    parts = split(args.parts)
    densities = [int(float(x)) for x in split(args.densities)]
    noises = [float(x) for x in split(args.noise)]
    cc = os.path.abspath(args.cloudcurves)
    if not (os.path.isfile(cc) and os.access(cc, os.X_OK)):
        sys.exit(f"crease_bench: no cloudcurves program at {cc} (build it, or pass --cloudcurves PATH)")
    vcm = None
    if not args.no_vcm:
        vcm = os.path.abspath(args.vcm)
        if not (os.path.isfile(vcm) and os.access(vcm, os.X_OK)):
            sys.exit(f"crease_bench: no vcm_features program at {vcm} (scripts/crease_bench.sh builds it; "
                     "or pass --no-vcm)")
    mesh_dir = args.mesh_dir or os.path.join(cgal_data(), "meshes")
    for p in parts:
        if not os.path.isfile(os.path.join(mesh_dir, p + ".off")):
            sys.exit(f"crease_bench: no mesh {p}.off in {mesh_dir}")
    if args.work:
        work = os.path.abspath(args.work)
        os.makedirs(work, exist_ok=True)
    else:
        base = os.path.join(REPO, "build", "crease-bench")
        os.makedirs(base, exist_ok=True)
        work = tempfile.mkdtemp(prefix="run-", dir=base)
    print(f"crease_bench: work folder {work}", file=sys.stderr)

    t_start = time.monotonic()
    meshes, cases = {}, []
    for p in parts:
        path = os.path.join(mesh_dir, p + ".off")
        verts, tris, _ = crease_truth.load_off(path)
        res = crease_truth.find_creases(verts, tris, args.angle)
        lo, hi = res["vertices"].min(0), res["vertices"].max(0)
        facing, view = None, None
        if args.view:
            # What a scanner sees from one side (occlusion aside): the faces turned towards it, whose
            # edges then end in open borders; the creases between two of them are the truth.
            view = np.random.default_rng(case_seed(args.seed, p, "view")).normal(size=3)
            view /= np.linalg.norm(view)
            t = np.asarray(tris, np.int64)
            normals = np.cross(verts[t[:, 1]] - verts[t[:, 0]], verts[t[:, 2]] - verts[t[:, 0]])
            length = np.linalg.norm(normals, axis=1)
            if res["checks"]["flipped"]:
                normals = -normals
            facing = length > 0
            facing[facing] = (normals[facing] @ view) / length[facing] > 0.1
            seen = facing[res["faces"]].all(axis=1)
            if not seen.any():
                print(f"crease_bench: {p} left out: no crease between two faces that face its view", file=sys.stderr)
                continue
            res["segments"], res["convex"] = res["segments"][seen], res["convex"][seen]
            length = np.linalg.norm(res["segments"][:, 1] - res["segments"][:, 0], axis=1)
            print(f"{p}: seen from its view {int(res['convex'].sum())} ridge / {int((~res['convex']).sum())} valley "
                  f"creases, lengths {length[res['convex']].sum() / res['checks']['diagonal']:.2f} / "
                  f"{length[~res['convex']].sum() / res['checks']['diagonal']:.2f} diag", file=sys.stderr)
        truth = {"segments": res["segments"], "convex": res["convex"], "diagonal": float(np.linalg.norm(hi - lo)),
                 "centre": (lo + hi) / 2}
        meshes[p] = res["checks"]
        ch = res["checks"]
        notes = []
        if not ch["closed"]:
            notes.append(f"NOT closed ({ch['boundary_edges']} boundary, {ch['nonmanifold_edges']} non-manifold edges)")
        if ch["inconsistent_edges"]:
            notes.append(f"{ch['inconsistent_edges']} inconsistently oriented edges")
        if ch["flipped"]:
            notes.append("inward oriented: flipped")
        if ch["welded_vertices"]:
            notes.append(f"{ch['welded_vertices']} duplicate vertices welded")
        print(f"{p}: {ch['ridge_creases']} ridge / {ch['valley_creases']} valley creases, lengths "
              f"{ch['ridge_length'] / ch['diagonal']:.2f} / {ch['valley_length'] / ch['diagonal']:.2f} diag"
              + ("; " + "; ".join(notes) if notes else ""), file=sys.stderr)
        if ch["creases"] == 0:
            print(f"crease_bench: warning: {p} has no crease above {args.angle} degrees", file=sys.stderr)
        for n in densities:
            sseed = case_seed(args.seed, p, n, "sample")
            raw = os.path.join(work, f"{p}-{n}-raw.ply")
            run([cc, "sample", "mesh", "--mesh", path, "-n", str(n), "--seed", str(sseed), "-o", raw, "-q"],
                "cloudcurves sample mesh")
            for nz in noises:
                cases.append({"part": p, "density": n, "noise": nz, "seed": args.seed, "sample_seed": sseed,
                              "raw": raw, "truth": truth, "cloudcurves": cc, "facing": facing,
                              "view": None if view is None else view.tolist(),
                              "vcm": vcm if (vcm and (args.vcm_max_points <= 0 or n <= args.vcm_max_points)) else None,
                              "vcm_args": shlex.split(args.vcm_args), "features_args": shlex.split(args.features_args),
                              "keep": args.keep, "dir": os.path.join(work, f"{p}-{n}-{nz:g}")})

    records = []
    if args.jobs > 1:
        with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
            futures = [pool.submit(run_case, c) for c in cases]
            for fut in futures:
                records.append(fut.result())
                print(case_table(records[-1]), flush=True)
    else:
        for c in cases:
            records.append(run_case(c))
            print(case_table(records[-1]), flush=True)
    total = time.monotonic() - t_start
    if not args.keep:
        for raw in sorted({c["raw"] for c in cases}):
            os.remove(raw)

    print("## Summary\n")
    print(summaries(records))
    print(f"{len(records)} cases in {total:.0f} s (cloudcurves: {sum(r['ours']['seconds'] for r in records):.0f} s, "
          f"VCM: {sum(r['vcm']['seconds'] for r in records if 'vcm' in r):.0f} s)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"cloudcurves": cc, "vcm": vcm, "vcm_args": args.vcm_args, "features_args": args.features_args,
                       "parts": parts, "densities": densities, "noise": noises, "seed": args.seed, "view": args.view,
                       "angle_deg": args.angle, "taus": list(TAUS), "placement_tau": PLACEMENT_TAU,
                       "meshes": meshes, "total_seconds": total, "cases": records}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
