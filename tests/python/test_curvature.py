"""cc.curvature: a sphere's 1/R, the cloud's order, the CLI's values bit for bit."""
import numpy as np
import pytest

import cloudcurves as cc
from conftest import run_cli, sphere


@pytest.fixture(scope="module")
def ball():
    return cc.Cloud(sphere(20000, radius=10.0))


def test_sphere_curvature_is_one_over_r(ball):
    est = cc.curvature(ball, neighbours=30)
    assert len(est) == len(ball)
    for name in ("k1", "k2"):
        a = getattr(est, name)
        assert a.shape == (20000,) and a.dtype == np.float64
    ok = est.status == 0
    assert ok.mean() > 0.99
    assert np.median(est.k1[ok]) == pytest.approx(0.1, rel=0.05)
    assert np.median(est.k2[ok]) == pytest.approx(0.1, rel=0.05)
    assert np.all(est.k1[ok] >= est.k2[ok])
    # normals point out of the sphere, d1 and d2 are tangent
    p = ball.points
    assert np.mean(np.sum(est.normals * p, axis=1) > 0) > 0.99
    assert np.abs(np.sum(est.d1[ok] * est.normals[ok], axis=1)).max() < 1e-3
    assert est.d2.shape == (20000, 3)


def test_results_follow_the_cloud_order(ball):
    p = ball.points
    perm = np.random.default_rng(5).permutation(len(p))
    a = cc.curvature(ball)
    b = cc.curvature(cc.Cloud(p[perm]))
    assert np.allclose(a.k1[perm], b.k1, atol=1e-4, equal_nan=True)


def test_same_values_as_the_cli(tmp_path, cli):
    path = tmp_path / "ball.ply"
    cc.write_cloud(path, cc.Cloud(sphere(5000, radius=3.0)))
    run_cli(cli, "curvature", path, "-o", tmp_path / "k.ply", "--neighbours", "20")
    want = cc.read_cloud(tmp_path / "k.ply")
    est = cc.curvature(cc.read_cloud(path), neighbours=20)
    f = want.fields
    assert np.array_equal(est.k1, f["k1"].astype(np.float64), equal_nan=True)
    assert np.array_equal(est.k2, f["k2"].astype(np.float64), equal_nan=True)
    assert np.array_equal(est.d1[:, 0], f["d1x"].astype(np.float64), equal_nan=True)
    assert np.array_equal(est.status, f["status"].astype(np.uint8))
    assert np.allclose(est.normals, want.normals, atol=1e-6, equal_nan=True)


def plate(n, size=(40.0, 30.0, 1.0), seed=4):
    """Points uniform by area on the surface of a box centred at 0, and which face each is on."""
    rng = np.random.default_rng(seed)
    half = np.asarray(size) / 2
    area = np.array([size[1] * size[2]] * 2 + [size[0] * size[2]] * 2 + [size[0] * size[1]] * 2)
    face = rng.choice(6, n, p=area / area.sum())
    pts = (rng.random((n, 3)) - 0.5) * np.asarray(size)
    axis, side = face // 2, np.where(face % 2 == 1, 1.0, -1.0)
    pts[np.arange(n), axis] = side * half[axis]
    return pts, face


def test_a_thin_plate_reads_flat_on_its_own_sheet():
    # 5 spacings thick: the 30 nearest neighbours reach the far face (sheets.h); with all_sheets
    # the faces read as bent as creases.
    pts, face = plate(15000)
    cloud = cc.Cloud(pts)
    inner = (face >= 4) & (np.abs(pts[:, 0]) < 17) & (np.abs(pts[:, 1]) < 12)
    spacing = 0.2
    own = cc.curvature(cloud)
    mixed = cc.curvature(cloud, all_sheets=True)
    bend_own = np.nanmedian(np.abs(own.k1[inner])) * spacing
    bend_mixed = np.nanmedian(np.abs(mixed.k1[inner])) * spacing
    assert bend_own < 0.005, bend_own
    assert bend_mixed > 0.02, bend_mixed
    assert (np.sign(own.normals[inner, 2]) == np.where(face[inner] == 5, 1, -1)).mean() > 0.999


def test_curvature_bad_options(ball):
    with pytest.raises(ValueError, match="neighbours"):
        cc.curvature(ball, neighbours=1)
    with pytest.raises(ValueError, match="orient"):
        cc.curvature(ball, orient="inwards")
    with pytest.raises(ValueError, match="input"):
        cc.curvature(ball, orient="input")  # no normals
    with pytest.raises(ValueError, match="unknown option"):
        cc.curvature(ball, neighbors=10)
