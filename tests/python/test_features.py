"""cc.features and cc.illustration: lines on a box's sharp edges, the CLI's lines.json and SVG bit
for bit, options as the CLI's flags, progress, Ctrl+C and the GIL."""
import json
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import cloudcurves as cc
from conftest import ROOT, box, run_cli


@pytest.fixture(scope="module")
def box_cloud():
    return cc.Cloud(box(30000))


@pytest.fixture(scope="module")
def box_lines(box_cloud):
    return cc.features(box_cloud)


def test_the_box_edges_are_sharp_ridges(box_lines):
    assert len(box_lines) > 0
    ridges = [l for l in box_lines if l.type == "ridge"]
    assert ridges and all(l.sharp for l in ridges)
    for line in box_lines:
        assert line.type in ("ridge", "valley")
        assert line.points.dtype == np.float64 and line.points.ndim == 2 and line.points.shape[1] == 3
    # ridge points lie near an edge: two of |x|, |y|, |z| near their half sizes
    half = np.array([20.0, 15.0, 10.0])
    p = np.vstack([l.points for l in ridges])
    near = (np.abs(np.abs(p) - half) < 1.5).sum(axis=1)
    assert np.mean(near >= 2) > 0.9
    assert box_lines[0].spline is None or box_lines[0].spline.control_points.shape[1] == 3
    assert box_lines.report["estimated_points"] > 0


def test_sharp_means_the_surface_folds_by_sharp_turn(box_cloud, box_lines):
    # A box's faces meet at 90 degrees: each edge line measures a turn near 90, so it is sharp
    # at the default 60 and not when a fold of 120 is asked for.
    ridges = [l for l in box_lines if l.type == "ridge"]
    turns = [l.turn_deg for l in ridges if not np.isnan(l.turn_deg)]
    assert len(turns) >= 0.8 * len(ridges) and all(75 <= t <= 105 for t in turns)
    steep = cc.features(box_cloud, sharp_turn=120)
    assert steep.parameters["sharp_rule"] == "turn" and steep.parameters["sharp_turn_deg"] == 120
    assert not any(l.sharp for l in steep if not np.isnan(l.turn_deg))
    with pytest.raises(ValueError, match="sharp_turn"):
        cc.features(box_cloud, sharp_turn=200)


def test_same_lines_as_the_cli_bit_for_bit(tmp_path, cli, box_cloud):
    path = tmp_path / "box.ply"
    cc.write_cloud(path, box_cloud)
    cloud = cc.read_cloud(path)
    run_cli(cli, "features", path, "-o", tmp_path / "out", "--min-line", 5)
    text = (tmp_path / "out" / "lines.json").read_text()
    expected = json.loads(text)
    lines = cc.features(cloud, min_line=5)
    assert lines.to_json() == text  # the same bytes, parameters and report included
    assert len(lines) == len(expected["lines"])
    for line, want in zip(lines, expected["lines"]):
        assert line.id == want["id"] and line.type == want["type"] and line.sharp == want["sharp"]
        assert np.array_equal(line.points, np.array(want["points"], dtype=np.float64))
        assert list(line.source_points) == want["source_points"]
        if "spline" in want:
            assert np.array_equal(line.spline.knots, np.array(want["spline"]["knots"]))
            assert np.array_equal(line.spline.control_points, np.array(want["spline"]["control_points"]))
    svg = (tmp_path / "out" / "illustration.svg").read_text()
    assert cc.illustration(cloud, lines) == svg


def test_cli_options_as_keywords(tmp_path, cli, box_cloud):
    path = tmp_path / "box.ply"
    cc.write_cloud(path, box_cloud)
    cloud = cc.read_cloud(path)
    flags = ["--sigma", "0.05", "--axes", "xy", "--junctions", "split", "--no-close", "--neighbours", "24",
             "--smooth-iterations", "2", "--ring", "5", "10", "--style", "analysis", "--views", "front,left"]
    run_cli(cli, "features", path, "-o", tmp_path / "out", *flags)
    lines = cc.features(cloud, sigma=0.05, axes="xy", junctions="split", no_close=True, neighbours=24,
                        smooth_iterations=2, ring=(5, 10), style="analysis", views="front,left")
    assert lines.to_json() == (tmp_path / "out" / "lines.json").read_text()
    assert cc.illustration(cloud, lines) == (tmp_path / "out" / "illustration.svg").read_text()


def test_the_local_stages_switched_off_as_keywords(tmp_path, cli, box_cloud):
    path = tmp_path / "box.ply"
    cc.write_cloud(path, box_cloud)
    cloud = cc.read_cloud(path)
    run_cli(cli, "features", path, "-o", tmp_path / "out", "--no-place", "--no-trim", "--no-split-lands",
            "--keep-copies")
    lines = cc.features(cloud, no_place=True, no_trim=True, no_split_lands=True, keep_copies=True)
    assert lines.to_json() == (tmp_path / "out" / "lines.json").read_text()
    p = lines.parameters
    assert not p["place_on_crease"] and not p["trim_off_crease"] and not p["split_lands"]
    assert p["duplicate_spacings"] == 0 and lines.report["duplicate_lines"] == 0
    placed = cc.features(cloud).parameters
    assert placed["place_on_crease"] and placed["trim_off_crease"] and placed["split_lands"]
    assert placed["duplicate_spacings"] > 0 and placed["face_turn_sigmas"] > 0
    flat = cc.features(cloud, keep_flat=True)
    assert flat.parameters["face_turn_sigmas"] == 0 and flat.parameters["place_on_crease"]
    assert flat.report["flat_lines"] == 0 and "face_turn" not in flat.report
    run_cli(cli, "features", path, "-o", tmp_path / "flat", "--keep-flat")
    assert flat.to_json() == (tmp_path / "flat" / "lines.json").read_text()
    assert placed["drop_open_borders"]
    borders = cc.features(cloud, keep_borders=True)
    assert not borders.parameters["drop_open_borders"] and borders.report["border_lines"] == 0
    run_cli(cli, "features", path, "-o", tmp_path / "borders", "--keep-borders")
    assert borders.to_json() == (tmp_path / "borders" / "lines.json").read_text()


def test_illustration_of_lines_from_elsewhere(box_cloud, box_lines):
    svg = cc.illustration(box_cloud, [l.points for l in box_lines])
    assert svg.startswith("<?xml") or svg.startswith("<svg")
    assert "</svg>" in svg
    other = cc.Cloud(box(20000, seed=9))
    assert "</svg>" in cc.illustration(other, box_lines, style="analysis")
    assert "</svg>" in cc.illustration(box_cloud, [])


@pytest.mark.parametrize("options, message", [
    ({"sigma": -1}, "sigma"),
    ({"strength": "height"}, "strength"),
    ({"ring": (12, 6)}, "ring"),
    ({"slice": 0}, "slice"),
    ({"neighbours": 2}, "neighbours"),
    ({"junctions": "merge"}, "junctions"),
    ({"orient": "viewpoint"}, "viewpoint"),
    ({"views": "top"}, "top"),
    ({"colour": "red"}, "unknown option 'colour'"),
    ({"sigma": "high"}, "sigma"),
])
def test_bad_options_are_value_errors(box_cloud, options, message):
    with pytest.raises(ValueError, match=message):
        cc.features(box_cloud, **options)


def test_too_few_points():
    with pytest.raises(ValueError):
        cc.features(cc.Cloud([[0, 0, 0]]))
    with pytest.raises(ValueError):
        cc.features(cc.Cloud(np.zeros((100, 3))))


def test_collinear_points_give_no_lines_or_a_value_error():
    line = np.c_[np.linspace(0, 10, 500), np.zeros(500), np.zeros(500)]
    try:
        lines = cc.features(cc.Cloud(line))
    except ValueError:
        return
    assert len(lines) == 0


def test_progress_reports_stages(box_cloud):
    seen = []
    cc.features(box_cloud, progress=lambda stage, f: seen.append((stage, f)))
    stages = {s for s, _ in seen}
    assert {"neighbours", "curvature"} <= stages
    assert all(0.0 <= f <= 1.0 for _, f in seen)


def test_an_exception_in_progress_stops_the_call(box_cloud):
    class Stop(Exception):
        pass

    def progress(stage, fraction):
        if stage == "normals":
            raise Stop(stage)

    with pytest.raises(Stop):
        cc.features(box_cloud, progress=progress)
    with pytest.raises(KeyboardInterrupt):
        cc.curvature(box_cloud, progress=lambda s, f: (_ for _ in ()).throw(KeyboardInterrupt()))
    assert len(cc.features(box_cloud)) > 0  # and the module still works


def test_the_gil_is_released(box_cloud):
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    cc.features(box_cloud)
    seconds = time.perf_counter() - start
    done.set()
    t.join()
    assert len(ticks) > 0.2 * seconds / 0.001 * 0.5  # the other thread ran during the call


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT")
def test_ctrl_c_stops_a_long_call():
    script = textwrap.dedent("""
        import sys, time, numpy as np
        sys.path.insert(0, %r)
        import cloudcurves as cc
        from conftest import box
        cloud = cc.Cloud(box(400000))
        print("ready", flush=True)
        start = time.perf_counter()
        try:
            cc.features(cloud)
        except KeyboardInterrupt:
            print("interrupted after %%.1f s" %% (time.perf_counter() - start), flush=True)
            sys.exit(3)
        print("finished", flush=True)
    """ % str(ROOT / "tests" / "python"))
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    try:
        out, _ = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("features did not stop within 60 s of SIGINT")
    assert proc.returncode == 3, out
    assert "interrupted" in out
