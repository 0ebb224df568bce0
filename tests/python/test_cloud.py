"""cc.Cloud from numpy, cc.read_cloud and cc.write_cloud: shapes, dtypes, layouts, bad input."""
import numpy as np
import pytest

import cloudcurves as cc
from conftest import box, sphere


def test_points_round_trip_float32_exactly():
    p = sphere(1000).astype(np.float32)
    cloud = cc.Cloud(p)
    assert len(cloud) == 1000
    out = cloud.points
    assert out.dtype == np.float64 and out.shape == (1000, 3)
    assert np.array_equal(out, p.astype(np.float64))
    assert cloud.normals is None
    assert out.flags.owndata or out.base is None or out.flags.c_contiguous


def test_float64_points_kept_to_float32_precision_or_exactly():
    p = sphere(1000)
    out = cc.Cloud(p).points
    assert np.allclose(out, p, rtol=0, atol=1e-5)


def test_georeferenced_coordinates_keep_their_precision():
    p = sphere(2000) + np.array([512345.123, 5123456.789, 321.5])
    cloud = cc.Cloud(p)
    assert cloud.origin != (0.0, 0.0, 0.0)
    assert np.allclose(cloud.points, p, rtol=0, atol=1e-6)


@pytest.mark.parametrize("layout", ["fortran", "strided_rows", "column_slice", "reversed"])
def test_non_contiguous_arrays_read_as_the_contiguous_copy(layout):
    base = box(3000)
    if layout == "fortran":
        p = np.asfortranarray(base)
    elif layout == "strided_rows":
        p = np.repeat(base, 2, axis=0)[::2]
    elif layout == "column_slice":
        p = np.hstack([base, base])[:, 1:4][:, [2, 0, 1]]
        base = np.ascontiguousarray(p)
    else:
        p = base[::-1]
        base = np.ascontiguousarray(p)
    assert not p.flags.c_contiguous
    assert np.array_equal(cc.Cloud(p).points, cc.Cloud(np.ascontiguousarray(base)).points)


def test_integers_and_lists_are_converted():
    p = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert np.array_equal(cc.Cloud(np.array(p, dtype=np.int32)).points, np.array(p, float))
    assert np.array_equal(cc.Cloud(p).points, np.array(p, float))


@pytest.mark.parametrize("shape", [(10, 2), (10, 4), (3,), (10, 3, 1), ()])
def test_wrong_shapes_are_value_errors(shape):
    with pytest.raises(ValueError, match="shape"):
        cc.Cloud(np.zeros(shape))


@pytest.mark.parametrize("dtype", [np.complex128, np.bool_, object, "U3", np.float16])
def test_wrong_dtypes_are_value_errors(dtype):
    with pytest.raises(ValueError, match="dtype"):
        cc.Cloud(np.zeros((10, 3), dtype=dtype))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_points_are_value_errors_naming_the_row(bad):
    p = sphere(100)
    p[42, 1] = bad
    with pytest.raises(ValueError, match="row 42"):
        cc.Cloud(p)


def test_all_nan_array():
    with pytest.raises(ValueError, match="row 0"):
        cc.Cloud(np.full((50, 3), np.nan))


def test_empty_cloud_is_allowed_but_the_computations_refuse_it():
    cloud = cc.Cloud(np.empty((0, 3)))
    assert len(cloud) == 0 and cloud.points.shape == (0, 3)
    with pytest.raises(ValueError):
        cc.features(cloud)
    with pytest.raises(ValueError):
        cc.project(cloud, [[0, 0, 10]], [[0, 0, -1]])


def test_normals_are_stored_unit():
    p = sphere(500)
    cloud = cc.Cloud(p, normals=2 * p)
    assert np.allclose(cloud.normals, p / 10, atol=1e-6)
    with pytest.raises(ValueError, match="rows"):
        cc.Cloud(p, normals=p[:10])


def test_not_an_array():
    with pytest.raises(ValueError):
        cc.Cloud("points")


@pytest.mark.parametrize("ext", [".ply", ".pcd", ".xyz"])
def test_write_then_read(tmp_path, ext):
    p = sphere(800).astype(np.float32)
    cloud = cc.Cloud(p, normals=p)
    path = tmp_path / f"c{ext}"
    cc.write_cloud(path, cloud)
    back = cc.read_cloud(path, normals=True if ext == ".xyz" else None)
    assert back.source == str(path)
    assert len(back) == 800
    assert np.allclose(back.points, p, atol=1e-6)
    assert np.allclose(back.normals, cloud.normals, atol=1e-6)


def test_read_errors_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="missing.ply"):
        cc.read_cloud(tmp_path / "missing.ply")
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n")
    with pytest.raises(ValueError, match="bad.ply"):
        cc.read_cloud(bad)
    with pytest.raises(ValueError):
        cc.read_cloud(tmp_path / "cloud.unknown")
    with pytest.raises(ValueError):
        cc.write_cloud(tmp_path / "x.unknown", cc.Cloud(sphere(10)))


def test_reader_drops_nan_points_with_a_warning_and_strict_refuses(tmp_path):
    path = tmp_path / "n.xyz"
    path.write_text("0 0 0\nnan 1 2\n1 1 1\n")
    with pytest.warns(RuntimeWarning, match="dropped 1"):
        cloud = cc.read_cloud(path)
    assert len(cloud) == 2
    with pytest.raises(ValueError):
        cc.read_cloud(path, strict=True)
