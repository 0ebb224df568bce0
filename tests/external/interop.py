#!/usr/bin/python3
"""Point files read both ways between cloudcurves and Open3D, CloudCompare and PCL.

Every format `cloudcurves convert` writes is read by each tool that reads that format, and every
file the tools write is read by cloudcurves; positions, colours and normals must come back
exactly (float32 values bit for bit, georeferenced ones as the doubles they are). A combination
no tool supports is listed as such; a tool that is missing is reported and skipped, never
counted as a pass.

usage: interop.py --cli CLOUDCURVES --readers open3d,cloudcompare,pcl [--pcl-helper PCL_IO]
Exit: 0 all checked combinations agree, 1 a mismatch, 77 none of the readers is available.
"""
import argparse
import os
import shutil
import struct
import subprocess
import sys
import tempfile

# (tool, file): why the tool cannot read that file exactly. Still checked: if it starts to agree,
# the run fails, so that the limit is dropped here and in docs/reliability.md.
KNOWN_LIMITS = {
    ("open3d", "cc_off.off"): "Open3D reads OFF as a mesh and refuses one without faces",
    ("open3d", "geo.off"): "Open3D reads OFF as a mesh and refuses one without faces",
    ("open3d", "cc_obj.obj"): "Open3D reads OBJ as a mesh and keeps no vertex without a face",
    ("open3d", "geo.obj"): "Open3D reads OBJ as a mesh and keeps no vertex without a face",
    ("pcl", "geo.obj"): "PCL's OBJ reader stores float32, which cannot hold georeferenced coordinates",
}

# What a tool's reader returns for a format, beyond points (Open3D's .xyz reader reads x y z only,
# its .pts reader no normals).
READER_HOLDS = {
    ("open3d", ".xyz"): set(), ("open3d", ".pts"): {"colours"}, ("open3d", ".off"): {"normals"},
    ("open3d", ".obj"): {"normals"},
}
# CloudCompare stores normals quantised (a few 1e-4 off); its normals are compared within this.
CLOUDCOMPARE_NORMAL_TOLERANCE = 2e-3


def f32(value):
    return struct.unpack("<f", struct.pack("<f", value))[0]


def reference_cloud():
    """40 points with arbitrary float32 coordinates (every mantissa bit used) from 0.01 to 5000 in
    magnitude, as scans have them (fixed-point text writers cannot show smaller values exactly),
    colours, axis normals and an intensity field."""
    points, colours, normals, intensity = [], [], [], []
    axes = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0, 0), (0, -1, 0), (0, 0, -1)]
    for i in range(40):
        points.append((f32(0.1 * i - 2.35), f32((i * 0.37 + 0.2) ** 1.5), f32(-1.0 / (i + 1) * 1000)))
        colours.append((i * 6 % 256, 255 - i * 5, (i * 37) % 256))
        normals.append(axes[i % 6])
        intensity.append(float(i * 3 - 20))
    return points, colours, normals, intensity


def georeferenced_cloud():
    """Coordinates float32 cannot hold (5.4e6 with 1/8 steps): they must come back as doubles."""
    return [(651234.125 + i * 0.5, 5402311.25 - i * 0.125, 250.5 + i) for i in range(20)]


def write_reference(path, points, colours, normals, intensity):
    with open(path, "w") as f:
        f.write("ply\nformat ascii 1.0\nelement vertex %d\n" % len(points))
        for name in ("x", "y", "z"):
            f.write("property float %s\n" % name)
        if normals:
            f.write("property float nx\nproperty float ny\nproperty float nz\n")
        if colours:
            f.write("property uchar red\nproperty uchar green\nproperty uchar blue\n")
        if intensity:
            f.write("property float intensity\n")
        f.write("end_header\n")
        for i, p in enumerate(points):
            row = ["%.17g" % v for v in p]
            if normals:
                row += ["%g" % v for v in normals[i]]
            if colours:
                row += ["%d" % v for v in colours[i]]
            if intensity:
                row.append("%.9g" % intensity[i])
            f.write(" ".join(row) + "\n")


def write_georeferenced(path, points):
    with open(path, "w") as f:
        f.write("ply\nformat ascii 1.0\nelement vertex %d\n" % len(points))
        f.write("property double x\nproperty double y\nproperty double z\nend_header\n")
        for p in points:
            f.write("%.17g %.17g %.17g\n" % p)


class Case:
    """One file: what it should hold (points as float32 or as doubles, optional colours/normals)."""

    def __init__(self, name, points, colours=None, normals=None, double=False):
        self.name, self.points, self.colours, self.normals, self.double = name, points, colours, normals, double


def same_points(got, want, double):
    if len(got) != len(want):
        return "%d points, expected %d" % (len(got), len(want))
    for i, (g, w) in enumerate(zip(got, want)):
        g = tuple(g) if double else tuple(f32(v) for v in g)
        if g != tuple(w):
            return "point %d is %r, expected %r" % (i, g, tuple(w))
    return None


def compare(case, points, colours=None, normals=None, holds=("colours", "normals"), normal_tolerance=0.0):
    """None when what a reader got agrees with the case (in what the reader `holds`), else the
    first difference."""
    problem = same_points(points, case.points, case.double)
    if problem:
        return problem
    if case.colours is not None and "colours" in holds:
        if colours is None or len(colours) != len(case.colours):
            return "no colours"
        for i, (g, w) in enumerate(zip(colours, case.colours)):
            if tuple(int(round(v)) for v in g) != tuple(w):
                return "colour %d is %r, expected %r" % (i, tuple(g), w)
    if case.normals is not None and "normals" in holds:
        if normals is None or len(normals) != len(case.normals):
            return "no normals"
        for i, (g, w) in enumerate(zip(normals, case.normals)):
            if any(abs(f32(a) - float(b)) > normal_tolerance for a, b in zip(g, w)):
                return "normal %d is %r, expected %r" % (i, tuple(g), w)
    return None


# ---- cloudcurves itself: what it reads from a file, through an exact text dump ----

def cloudcurves_read(cli, path, work):
    """(points, colours, normals) as cloudcurves reads `path`: converted to .xyz with 17 digits."""
    out = os.path.join(work, "dump_%d.xyz" % abs(hash(path)))
    subprocess.run([cli, "-q", "convert", path, out, "--precision", "17"], check=True)
    with open(out) as f:
        names = f.readline().split()
        rows = [[float(t) for t in line.split()] for line in f if line.strip()]
    os.remove(out)
    col = {n: i for i, n in enumerate(names)}
    points = [(r[col["x"]], r[col["y"]], r[col["z"]]) for r in rows]
    colours = [(r[col["red"]], r[col["green"]], r[col["blue"]]) for r in rows] if "red" in col else None
    normals = [(r[col["nx"]], r[col["ny"]], r[col["nz"]]) for r in rows] if "nx" in col else None
    return points, colours, normals


# ---- Open3D ----

def open3d_available():
    try:
        import open3d  # noqa: F401
        return None
    except ImportError:
        return "python3-open3d is not installed (apt-get install python3-open3d)"


def open3d_read(path):
    import numpy as np
    import open3d as o3d
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    ext = os.path.splitext(path)[1].lower()
    if ext in (".off", ".obj"):
        mesh = o3d.io.read_triangle_mesh(path)
        normals = np.asarray(mesh.vertex_normals).tolist() if mesh.has_vertex_normals() else None
        return np.asarray(mesh.vertices).tolist(), None, normals
    cloud = o3d.io.read_point_cloud(path)
    colours = (np.asarray(cloud.colors) * 255).tolist() if cloud.has_colors() else None
    normals = np.asarray(cloud.normals).tolist() if cloud.has_normals() else None
    return np.asarray(cloud.points).tolist(), colours, normals


def open3d_write(case, work):
    """Files Open3D writes from `case`; returns their paths."""
    import numpy as np
    import open3d as o3d
    cloud = o3d.geometry.PointCloud()
    cloud.points = o3d.utility.Vector3dVector(np.array(case.points, dtype=np.float64))
    if case.colours:
        cloud.colors = o3d.utility.Vector3dVector(np.array(case.colours, dtype=np.float64) / 255)
    if case.normals:
        cloud.normals = o3d.utility.Vector3dVector(np.array(case.normals, dtype=np.float64))
    written = []
    for name, kwargs in [("o3d_binary.ply", {}), ("o3d_ascii.ply", {"write_ascii": True}),
                         ("o3d_binary.pcd", {}), ("o3d_ascii.pcd", {"write_ascii": True}),
                         ("o3d_compressed.pcd", {"compressed": True}), ("o3d.xyz", {}), ("o3d.pts", {})]:
        path = os.path.join(work, name)
        if not o3d.io.write_point_cloud(path, cloud, **kwargs):
            raise RuntimeError("Open3D could not write " + name)
        written.append(path)
    return written


# ---- CloudCompare (its command line, headless) ----

def cloudcompare_available():
    if shutil.which("CloudCompare") is None:
        return "CloudCompare is not installed (apt-get install cloudcompare)"
    return None


def cloudcompare(args, work):
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    result = subprocess.run(["CloudCompare", "-SILENT", "-NO_TIMESTAMP", "-AUTO_SAVE", "OFF"] + args, cwd=work,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=300)
    return result.stdout.decode(errors="replace")


def cloudcompare_read(path, work):
    """What CloudCompare reads, saved by it as an ASCII table with a header naming the columns."""
    out = os.path.join(work, "cc_dump.asc")
    if os.path.exists(out):
        os.remove(out)
    log = cloudcompare(["-O", "-GLOBAL_SHIFT", "AUTO", path, "-C_EXPORT_FMT", "ASC", "-PREC", "17", "-ADD_HEADER",
                        "-SAVE_CLOUDS", "FILE", out], work)
    if not os.path.exists(out):
        raise RuntimeError("CloudCompare read nothing:\n" + log[-2000:])
    with open(out) as f:
        header = f.readline().lstrip("/").replace(",", " ").split()
        rows = [[float(t) for t in line.replace(",", " ").split()] for line in f if line.strip()]
    col = {n.lower(): i for i, n in enumerate(header)}
    points = [(r[col["x"]], r[col["y"]], r[col["z"]]) for r in rows]
    colours = [(r[col["r"]], r[col["g"]], r[col["b"]]) for r in rows] if "r" in col else None
    normals = [(r[col["nx"]], r[col["ny"]], r[col["nz"]]) for r in rows] if "nx" in col else None
    return points, colours, normals


def cloudcompare_write(source, work):
    """Files CloudCompare writes after reading `source` (an ascii PLY it reads exactly)."""
    written = []
    for name, args in [("cc.asc", ["-C_EXPORT_FMT", "ASC", "-PREC", "12", "-ADD_HEADER"]),
                       ("cc.txt", ["-C_EXPORT_FMT", "ASC", "-PREC", "12", "-EXT", "txt", "-ADD_HEADER"]),
                       ("cc.csv", ["-C_EXPORT_FMT", "ASC", "-PREC", "12", "-SEP", "COMMA", "-EXT", "csv", "-ADD_HEADER"]),
                       ("cc_ascii.ply", ["-C_EXPORT_FMT", "PLY", "-PLY_EXPORT_FMT", "ASCII"]),
                       ("cc_binary.ply", ["-C_EXPORT_FMT", "PLY", "-PLY_EXPORT_FMT", "BINARY_LE"])]:
        path = os.path.join(work, name)
        log = cloudcompare(["-O", source] + args + ["-SAVE_CLOUDS", "FILE", path], work)
        if not os.path.exists(path):
            raise RuntimeError("CloudCompare did not write %s:\n%s" % (name, log[-2000:]))
        written.append(path)
    return written


# ---- PCL (a small program built against libpcl-dev: tests/external/pcl_io.cpp) ----

def pcl_read(helper, path):
    run = subprocess.run([helper, "read", path], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if run.returncode != 0:
        raise RuntimeError(run.stderr.decode(errors="replace"))
    out = run.stdout.decode()
    lines = out.splitlines()
    fields = lines[0].split()
    rows = [[float(t) for t in line.split()] for line in lines[1:] if line.strip()]
    col = {n: i for i, n in enumerate(fields)}
    points = [(r[col["x"]], r[col["y"]], r[col["z"]]) for r in rows]
    colours = [(r[col["r"]], r[col["g"]], r[col["b"]]) for r in rows] if "r" in col else None
    normals = [(r[col["nx"]], r[col["ny"]], r[col["nz"]]) for r in rows] if "nx" in col else None
    return points, colours, normals


def pcl_write(helper, source, work):
    out = subprocess.run([helper, "write", source, work], check=True, stdout=subprocess.PIPE).stdout.decode()
    return [os.path.join(work, name) for name in out.split()]


# ---- the matrix ----

def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", required=True)
    parser.add_argument("--readers", default="open3d,cloudcompare,pcl")
    parser.add_argument("--pcl-helper")
    args = parser.parse_args()
    wanted = [r for r in args.readers.split(",") if r]

    missing = {}
    if "open3d" in wanted and open3d_available():
        missing["open3d"] = open3d_available()
    if "cloudcompare" in wanted and cloudcompare_available():
        missing["cloudcompare"] = cloudcompare_available()
    if "pcl" in wanted and not (args.pcl_helper and os.access(args.pcl_helper, os.X_OK)):
        missing["pcl"] = "the PCL helper is not built (scripts/interop.sh builds it against libpcl-dev)"
    for tool, why in missing.items():
        print("SKIP %s: %s" % (tool, why))
    tools = [t for t in wanted if t not in missing]
    if not tools:
        print("interop: no reader available; nothing was checked")
        return 77

    work = tempfile.mkdtemp(prefix="cloudcurves_interop_")
    failures, checked = [], 0
    try:
        points, colours, normals, intensity = reference_cloud()
        full = os.path.join(work, "full.ply")
        write_reference(full, points, colours, normals, intensity)
        bare = os.path.join(work, "bare.ply")
        write_reference(bare, points, None, None, None)
        geo = os.path.join(work, "geo.ply")
        write_georeferenced(geo, georeferenced_cloud())

        # What cloudcurves writes, each with what it must hold.
        ours = []
        for ext, extra, holds_normals, holds_colours in [
                ("ply", [], True, True), ("ply", ["--ascii"], True, True), ("pcd", [], True, True),
                ("pcd", ["--ascii"], True, True), ("xyz", [], True, True), ("txt", [], True, True),
                ("csv", [], True, True), ("asc", [], True, True), ("pts", [], False, True),
                ("off", [], False, False), ("obj", [], True, False)]:
            name = "cc_%s%s.%s" % (ext, "_ascii" if extra else "", ext)
            subprocess.run([args.cli, "-q", "convert", full, os.path.join(work, name)] + extra, check=True)
            ours.append(Case(name, points, colours if holds_colours else None, normals if holds_normals else None))
        subprocess.run([args.cli, "-q", "convert", bare, os.path.join(work, "bare.pts")], check=True)
        ours.append(Case("bare.pts", points))
        subprocess.run([args.cli, "-q", "convert", full, os.path.join(work, "intensity_colours.pts")], check=True)
        ours.append(Case("intensity_colours.pts", points, colours))
        for ext in ("ply", "pcd", "xyz", "pts", "off", "obj"):
            name = "geo." + ext if ext != "ply" else "geo_out.ply"
            subprocess.run([args.cli, "-q", "convert", geo, os.path.join(work, name)], check=True)
            ours.append(Case(name, georeferenced_cloud(), double=True))

        readers = {
            "open3d": (lambda p: open3d_read(p), {".ply", ".pcd", ".xyz", ".pts", ".off", ".obj"}),
            "cloudcompare": (lambda p: cloudcompare_read(p, work),
                             {".ply", ".xyz", ".txt", ".csv", ".asc", ".pts", ".off", ".obj"}),
            "pcl": (lambda p: pcl_read(args.pcl_helper, p), {".ply", ".pcd", ".obj"}),
        }
        print("%-28s %s" % ("file written by cloudcurves", "  ".join("%-13s" % t for t in tools)))
        for case in ours:
            cells = []
            for tool in tools:
                read, extensions = readers[tool]
                ext = os.path.splitext(case.name)[1]
                if ext not in extensions:
                    cells.append("n/a")
                    continue
                holds = READER_HOLDS.get((tool, ext), {"colours", "normals"})
                tolerance = CLOUDCOMPARE_NORMAL_TOLERANCE if tool == "cloudcompare" else 0.0
                try:
                    problem = compare(case, *read(os.path.join(work, case.name)), holds=holds,
                                      normal_tolerance=tolerance)
                except Exception as e:  # a reader that fails outright is a finding too
                    problem = "reader failed: %s" % e
                limit = KNOWN_LIMITS.get((tool, case.name))
                if limit:
                    cells.append("known limit" if problem else "EXACT (limit gone?)")
                    if not problem:
                        failures.append("%s reads %s exactly now: drop the known limit" % (tool, case.name))
                    continue
                checked += 1
                cells.append("exact" if problem is None else "MISMATCH")
                if problem:
                    failures.append("%s reading %s: %s" % (tool, case.name, problem))
            print("%-28s %s" % (case.name, "  ".join("%-13s" % c for c in cells)))

        # What the tools write, read here. A file holds what its writer put in it (Open3D and PCL
        # print 6 to 8 digits in ascii, CloudCompare quantises normals): the writer's own reading
        # is the truth, and cloudcurves must agree with it exactly.
        print("\n%-28s %s" % ("file written by a tool", "cloudcurves reads it as the tool does"))
        theirs = []
        if "open3d" in tools:
            theirs += [(p, open3d_read, 0.0) for p in open3d_write(Case("", points, colours, normals), work)]
        if "cloudcompare" in tools:
            cc_source = os.path.join(work, "cc_source.ply")
            write_reference(cc_source, points, colours, normals, None)
            # CloudCompare quantises normals again when it reads its own file: within the tolerance.
            theirs += [(p, lambda q: cloudcompare_read(q, work), CLOUDCOMPARE_NORMAL_TOLERANCE)
                       for p in cloudcompare_write(cc_source, work)]
        if "pcl" in tools:
            theirs += [(p, lambda q: pcl_read(args.pcl_helper, q), 0.0) for p in pcl_write(args.pcl_helper, full, work)]
        for path, own_reading, tolerance in theirs:
            try:
                got_points, got_colours, got_normals = own_reading(path)
                truth = Case(path, [tuple(f32(v) for v in p) for p in got_points],
                             [tuple(int(round(v)) for v in c) for c in got_colours] if got_colours else None,
                             [tuple(f32(v) for v in n) for n in got_normals] if got_normals else None)
                problem = compare(truth, *cloudcurves_read(args.cli, path, work), normal_tolerance=tolerance)
                if problem is None and len(got_points) != len(points):
                    problem = "the tool itself reads %d of the %d points" % (len(got_points), len(points))
            except Exception as e:
                problem = "failed: %s" % e
            checked += 1
            print("%-28s %s" % (os.path.basename(path), "exact" if problem is None else "MISMATCH"))
            if problem:
                failures.append("cloudcurves reading %s: %s" % (os.path.basename(path), problem))
    finally:
        shutil.rmtree(work, ignore_errors=True)

    print("\n%d combinations checked with %s" % (checked, ", ".join(tools)))
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
