"""The crease benchmark's own tools on a mesh whose creases are known by hand: a box.

crease_truth.py must find its 12 edges (all ridges, 90 degrees, 4 x (a + b + c) long),
crease_bench.py must score the lines of a clean sampled box near 1, and crease_diagnose.py must
account for what little is missed and drawn off the edges. Needs scipy (Debian's python3-scipy)
and the CLI; skipped without them.
"""
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

BENCH = ROOT / "bench" / "creases"
SIZE = (40.0, 30.0, 20.0)


def write_box_off(path):
    x, y, z = (s / 2 for s in SIZE)
    verts = [(sx * x, sy * y, sz * z) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    with open(path, "w") as f:
        f.write(f"OFF\n{len(verts)} {len(quads)} 0\n")
        for v in verts:
            f.write("%g %g %g\n" % v)
        for q in quads:
            f.write("4 %d %d %d %d\n" % q)


@pytest.fixture(scope="module")
def box_run(tmp_path_factory, cli):
    pytest.importorskip("scipy")
    tmp = tmp_path_factory.mktemp("crease_bench")
    meshes = tmp / "meshes"
    meshes.mkdir()
    write_box_off(meshes / "box.off")
    report = tmp / "run.json"
    work = tmp / "work"
    subprocess.run([sys.executable, str(BENCH / "crease_bench.py"), "--cloudcurves", cli, "--no-vcm",
                    "--parts", "box", "--densities", "20000", "--noise", "0 0.0025", "--mesh-dir", str(meshes),
                    "--work", str(work), "--keep", "--json", str(report)],
                   check=True, capture_output=True, text=True, timeout=600)
    return {"meshes": meshes, "work": work, "report": report, "run": json.loads(report.read_text())}


def test_the_truth_of_a_box_is_its_twelve_edges(tmp_path):
    pytest.importorskip("scipy")
    sys.path.insert(0, str(BENCH))
    import crease_truth

    path = tmp_path / "box.off"
    write_box_off(path)
    verts, tris, _ = crease_truth.load_off(str(path))
    res = crease_truth.find_creases(verts, tris, 30.0)
    checks = res["checks"]
    assert checks["closed"] and not checks["flipped"] and checks["inconsistent_edges"] == 0
    assert checks["creases"] == 12 and checks["ridge_creases"] == 12 and checks["valley_creases"] == 0
    assert checks["ridge_length"] == pytest.approx(4 * sum(SIZE))
    assert res["angle_deg"] == pytest.approx([90.0] * 12)


def test_a_clean_box_scores_near_one(box_run):
    cases = {r["noise"]: r for r in box_run["run"]["cases"]}
    assert set(cases) == {0.0, 0.0025}
    clean = cases[0.0]["ours"]
    assert clean["tau0.005"]["f1"] >= 0.95
    assert clean["tau0.0025"]["f1"] >= 0.9
    assert clean["ridge_lines"] > 0 and clean["valley_lines"] == 0
    # The pose is random but recorded: a rotation (orthonormal, det +1) and a translation.
    rot = np.array(cases[0.0]["rotation"])
    assert np.allclose(rot @ rot.T, np.eye(3), atol=1e-9) and np.linalg.det(rot) == pytest.approx(1.0)


def diagnose(box_run, *extra):
    return subprocess.run([sys.executable, str(BENCH / "crease_diagnose.py"), str(box_run["report"]), "--work",
                           str(box_run["work"]), "--mesh-dir", str(box_run["meshes"]), *extra],
                          capture_output=True, text=True, timeout=300)


def test_the_diagnosis_accounts_for_the_box(box_run):
    res = diagnose(box_run, "--noise", "0")
    assert res.returncode == 0, res.stderr
    out = res.stdout
    recall = box_run["run"]["cases"][0]["ours"]["tau0.005"]["recall"]
    missed = float(re.search(r"missed: ([0-9.]+) of the truth", out).group(1))
    assert missed == pytest.approx(1 - recall, abs=0.011)
    # Every edge is a 90-degree one; only near the corners is another edge across it, and the
    # corners, which the lines round, are where the little that is missed lies.
    assert re.search(r"dihedral  80-100 deg: 1\.00 of the truth", out)
    far = re.search(r"next crease  over 8 spacings across: ([0-9.]+) of the truth, ([0-9.]+) of it missed", out)
    near = re.search(r"next crease     0-2 spacings across: ([0-9.]+) of the truth, ([0-9.]+) of it missed", out)
    assert far and float(far.group(1)) >= 0.9
    assert near and float(near.group(2)) > float(far.group(2))
    false = float(re.search(r"false: ([0-9.]+) of the lines", out).group(1))
    assert false <= 0.05
    # A box has no weaker edges, so nothing is near one.
    assert re.search(r"near a 15-30 degree mesh edge: 0\.00", out)


def test_the_diagnosis_refuses_what_it_cannot_read(box_run, tmp_path):
    res = diagnose(box_run, "--parts", "nosuchpart")
    assert res.returncode != 0 and "no case of the run matches" in res.stderr
    bad = tmp_path / "bad.json"
    bad.write_text('{"cases": 3}')
    res = subprocess.run([sys.executable, str(BENCH / "crease_diagnose.py"), str(bad), "--work", str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode != 0 and "not a crease_bench.py --json file" in res.stderr
    res = subprocess.run([sys.executable, str(BENCH / "crease_diagnose.py"), str(box_run["report"]), "--work",
                          str(tmp_path / "empty"), "--mesh-dir", str(box_run["meshes"])],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode != 0 and "missing" in res.stderr
