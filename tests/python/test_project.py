"""cc.project: exact answers on a sphere, misses as NaN rows, and the CLI's numbers bit for bit."""
import json

import numpy as np
import pytest

import cloudcurves as cc
from conftest import run_cli, sphere


@pytest.fixture(scope="module")
def ball():
    return cc.Cloud(sphere(20000, radius=10.0))


def rays(m=200, seed=3):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(m, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return 30 * d, -d  # from outside, towards the centre


def test_hits_lie_on_the_sphere(ball):
    origins, directions = rays()
    hits = cc.project(ball, origins, directions)
    assert isinstance(hits, np.ndarray) and hits.shape == (200, 3) and hits.dtype == np.float64
    assert hits.flags.owndata or hits.base is not None
    assert len(hits.status) == 200 and set(hits.status) <= {"converged", "cloud-point", "iteration-cap"}
    assert np.allclose(np.linalg.norm(hits, axis=1), 10.0, atol=0.05)
    assert hits.method == "robust"


def test_misses_are_nan_rows(ball):
    origins = np.array([[0, 0, 30.0], [50, 50, 30.0]])
    directions = np.array([[0, 0, -1.0], [0, 0, 1.0]])
    hits = cc.project(ball, origins, directions, method="paper")
    assert np.all(np.isfinite(hits[0]))
    assert np.all(np.isnan(hits[1])) and hits.status[1] == "miss"


def test_bad_rays_are_value_errors(ball):
    o, d = rays(10)
    with pytest.raises(ValueError, match="10 origins but 9"):
        cc.project(ball, o, d[:9])
    o[4, 2] = np.nan
    with pytest.raises(ValueError, match="origins row 4"):
        cc.project(ball, o, d)
    o, d = rays(10)
    d[7] = 0
    with pytest.raises(ValueError, match="directions row 7"):
        cc.project(ball, o, d)
    with pytest.raises(ValueError, match="shape"):
        cc.project(ball, o[:, :2], d)
    with pytest.raises(ValueError, match="method"):
        cc.project(ball, o, d, method="fast")
    with pytest.raises(ValueError, match="eps"):
        cc.project(ball, o, d, eps=-1)


def test_no_rays(ball):
    hits = cc.project(ball, np.empty((0, 3)), np.empty((0, 3)))
    assert hits.shape == (0, 3) and hits.status == []


def test_float32_and_strided_rays_give_the_same_points(ball):
    o, d = rays(50)
    a = cc.project(ball, o.astype(np.float32), d.astype(np.float32))
    b = cc.project(ball, o.astype(np.float32).astype(np.float64), d.astype(np.float32).astype(np.float64))
    assert np.array_equal(a, b, equal_nan=True)
    c = cc.project(ball, np.asfortranarray(o), np.repeat(d, 2, axis=0)[::2])
    assert np.array_equal(c, cc.project(ball, o, d), equal_nan=True)


@pytest.mark.parametrize("method", ["robust", "paper"])
def test_same_points_as_the_cli_bit_for_bit(tmp_path, cli, method):
    p = sphere(20000, radius=10.0) + np.array([100.0, -50.0, 7.0])
    path = tmp_path / "ball.ply"
    cc.write_cloud(path, cc.Cloud(p))
    cloud = cc.read_cloud(path)
    origins, directions = rays(300)
    origins += np.array([100.0, -50.0, 7.0])
    origins[0] = [1000, 1000, 1000]  # a miss
    (tmp_path / "rays.json").write_text(json.dumps(
        {"rays": [{"p": list(map(float, a)), "n": list(map(float, b))} for a, b in zip(origins, directions)]}))
    run_cli(cli, "project", path, "--rays", tmp_path / "rays.json", "-o", tmp_path / "out.json", "--method", method)
    expected = json.loads((tmp_path / "out.json").read_text())["points"]
    hits = cc.project(cloud, origins, directions, method=method)
    assert hits.status == [e["status"] for e in expected]
    want = np.array([e["p"] if e["p"] is not None else [np.nan] * 3 for e in expected], dtype=np.float64)
    assert np.array_equal(hits, want, equal_nan=True)  # bit for bit: JSON holds every digit
    assert list(hits.iterations) == [e["iterations"] for e in expected]
    # and from the array the file was written from (float32 binary PLY: the same cloud)
    assert np.array_equal(cc.project(cc.Cloud(cloud.points), origins, directions, method=method), want, equal_nan=True)
