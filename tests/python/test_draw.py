"""cc.draw: curves on a sphere in every mode, the CLI's curves bit for bit, bad designs."""
import json

import numpy as np
import pytest

import cloudcurves as cc
from conftest import run_cli, sphere


@pytest.fixture(scope="module")
def ball():
    return cc.Cloud(sphere(20000, radius=10.0))


DESIGN = {"polylines": [
    {"id": "equator", "vertices": [[12, 0, 0], [0, 12, 0], [-12, 0, 0]], "directions": [[-1, 0, 0], [0, -1, 0], [1, 0, 0]]},
    {"vertices": [[-5, -5, 20], [5, 5, 20]], "direction": [0, 0, -1]},
]}


@pytest.mark.parametrize("mode", ["explicit", "subdivide", "smooth", "spline", "smooth-spline"])
def test_curves_lie_on_the_sphere(ball, mode):
    curves = cc.draw(ball, DESIGN, mode=mode, gamma=0.5)
    assert len(curves) == 2 and curves[0].id == "equator" and curves[1].id == ""
    for c in curves:
        assert c.points.dtype == np.float64 and c.points.shape[1] == 3 and len(c.points) >= 2
        # the smooth modes trade closeness for smoothness (gamma pulls towards the shortest chain)
        assert np.allclose(np.linalg.norm(c.points, axis=1), 10, atol=0.5 if mode.startswith("smooth") else 0.05)
        if mode.endswith("spline"):
            assert c.spline.degree == 3
            assert len(c.spline.knots) == len(c.spline.control_points) + 4
        else:
            assert c.spline is None


def test_draw_from_a_design_file_same_as_the_cli(tmp_path, cli, ball):
    path = tmp_path / "ball.ply"
    cc.write_cloud(path, ball)
    (tmp_path / "design.json").write_text(json.dumps(DESIGN))
    run_cli(cli, "draw", path, "--design", tmp_path / "design.json", "--mode", "smooth-spline", "-o", tmp_path / "c.json")
    want = json.loads((tmp_path / "c.json").read_text())["curves"]
    curves = cc.draw(cc.read_cloud(path), tmp_path / "design.json", mode="smooth-spline")
    for c, w in zip(curves, want):
        assert np.array_equal(c.points, np.array(w["points"]))
        assert np.array_equal(c.spline.control_points, np.array(w["spline"]["control_points"]))
        assert np.array_equal(c.spline.knots, np.array(w["spline"]["knots"]))


def test_draw_errors(ball, tmp_path):
    with pytest.raises(ValueError, match="polylines"):
        cc.draw(ball, {"lines": []})
    with pytest.raises(ValueError, match="misses"):
        cc.draw(ball, {"polylines": [{"vertices": [[50, 50, 0], [60, 50, 0]], "direction": [0, 0, 1]}]})
    with pytest.raises(ValueError, match="gamma"):
        cc.draw(ball, DESIGN, gamma=2)
    with pytest.raises(ValueError, match="mode"):
        cc.draw(ball, DESIGN, mode="freehand")
    with pytest.raises(ValueError):
        cc.draw(ball, {"polylines": [{"vertices": [[float("nan"), 0, 0], [1, 0, 0]], "direction": [0, 0, 1]}]})
    with pytest.raises(ValueError, match="nothing.json"):
        cc.draw(ball, tmp_path / "nothing.json")
