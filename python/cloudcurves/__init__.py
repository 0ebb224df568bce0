"""cloudcurves: curves drawn onto raw 3D point clouds, and feature lines, from numpy.

The same library as the ``cloudcurves`` command, with the same defaults: ``cc.features(cloud)``
gives the lines of ``cloudcurves features`` and ``cc.project`` the points of ``cloudcurves
project``, bit for bit. Every long call releases the GIL, stops on Ctrl+C (KeyboardInterrupt)
and takes an optional ``progress(stage, fraction)`` callback. Bad input raises ValueError with the
library's message; an internal failure RuntimeError (MemoryError when memory runs out).

    import cloudcurves as cc
    cloud = cc.read_cloud("scan.ply")
    lines = cc.features(cloud)
    svg = cc.illustration(cloud, lines)

See docs/python.md.
"""
import json as _json
import os as _os
import warnings as _warnings

import numpy as _np

from . import _core
from ._core import (
    Cloud,
    Curvature,
    Curve,
    FeatureLine,
    FeatureLines,
    Spline,
    set_thread_count,
    thread_count,
)

__version__ = _core.__version__

__all__ = [
    "Cloud", "Curvature", "Curve", "FeatureLine", "FeatureLines", "Hits", "Spline",
    "read_cloud", "write_cloud", "project", "draw", "curvature", "features", "illustration",
    "set_thread_count", "thread_count",
]


def _warn_all(messages):
    for message in messages:
        _warnings.warn(message, RuntimeWarning, stacklevel=3)


def read_cloud(path, *, strict=False, normals=None):
    """Reads a point cloud in any format the CLI reads (.ply, .pcd, .xyz/.txt/.pts/.asc/.csv, .off,
    .obj), chosen by the extension.

    strict: raise ValueError for points with NaN/Inf coordinates instead of dropping them (the
    CLI's --strict); normals: XYZ family only, whether columns 4-6 are normals (True: --normals,
    False: --no-normals, None: from the header). The reader's warnings (dropped points, ...)
    become RuntimeWarning. Raises ValueError naming the file and the line or byte of a fault.
    """
    cloud, messages = _core._read_cloud(_os.fspath(path), strict, normals)
    _warn_all(messages)
    return cloud


def write_cloud(path, cloud, *, ascii=False, precision=9):
    """Writes `cloud` (every array the format can hold) in the format of the extension, atomically.

    ascii: PLY/PCD ascii instead of binary; precision: significant digits of ascii floats (9
    round-trips float32). What the format cannot hold becomes a RuntimeWarning.
    """
    _warn_all(_core._write_cloud(_os.fspath(path), cloud, ascii, precision))


class Hits(_np.ndarray):
    """The (M, 3) float64 points of cc.project, NaN rows for misses, with per-ray attributes:
    status (list of str: 'converged', 'cloud-point', 'iteration-cap', 'miss', as the CLI's
    "status"), iterations and subcloud ((M,) int64) and method."""

    def __array_finalize__(self, obj):
        if obj is None:
            return
        self.status = getattr(obj, "status", None)
        self.iterations = getattr(obj, "iterations", None)
        self.subcloud = getattr(obj, "subcloud", None)
        self.method = getattr(obj, "method", None)


def project(cloud, origins, directions, *, method="robust", eps=1e-6, h=1.0, max_iterations=100, progress=None):
    """Projects the rays {origin, direction} onto the cloud (method.md A.1-A.3), as
    ``cloudcurves project`` does.

    origins, directions: (M, 3) arrays, world coordinates (directions need not be unit, must not
    be zero). method: 'robust' or 'paper'; eps, h, max_iterations as the CLI's flags. Returns a
    Hits array (M, 3) float64 with NaN rows for misses; .status holds one string per ray.
    """
    hits, status, iterations, subcloud, used = _core._project(
        cloud, origins, directions, method=method, eps=eps, h=h, max_iterations=max_iterations, progress=progress)
    out = hits.view(Hits)
    out.status, out.iterations, out.subcloud, out.method = status, iterations, subcloud, used
    return out


def draw(cloud, design, *, mode="smooth-spline", gamma=0.5, degree=3, method="robust", eps=1e-6, h=1.0,
         max_iterations=100, progress=None):
    """Draws the design polylines onto the cloud (method.md A.5-A.7), as ``cloudcurves draw`` does.

    design: the CLI's DESIGN.json document as a dict ({"polylines": [{"vertices": [...],
    "direction": [x, y, z]}]}, or with a "camera" and "pixels"), or the path of such a file.
    mode: 'explicit', 'subdivide', 'smooth', 'spline' or 'smooth-spline'; gamma in [0, 1]; degree
    1..15; the projection keywords as in project(). Returns one Curve per polyline, in order. A
    curve that misses the cloud raises ValueError (as the CLI); a partial one warns.
    """
    if isinstance(design, (str, bytes, _os.PathLike)):
        text, path = "", _os.fspath(design)
        if isinstance(path, bytes):
            path = _os.fsdecode(path)
    else:
        try:
            text, path = _json.dumps(design, allow_nan=False), ""
        except (TypeError, ValueError) as e:
            raise ValueError(f"draw: design is not a JSON document: {e}") from None
    curves = _core._draw(cloud, text, path, mode=mode, gamma=gamma, degree=degree, method=method, eps=eps, h=h,
                         max_iterations=max_iterations, progress=progress)
    for i, c in enumerate(curves):
        if c.status == "partial":
            _warnings.warn(f"draw: /polylines/{i}: {c.missed} node(s) missed the cloud and were dropped",
                           RuntimeWarning, stacklevel=2)
    return curves


def curvature(cloud, *, neighbours=30, progress=None, **options):
    """Per-point normals, principal curvatures k1 >= k2 (1/unit, convex positive) and directions
    (method.md B.1-B.4), as ``cloudcurves curvature`` computes them, in the cloud's order.

    Keywords are the CLI's flags: neighbours, angle, smooth_iterations (absent: from the noise),
    smoothing ('gaussian', 'taubin'), lambda_ (or 'lambda'), mu, sigma (the Gaussian width),
    orient ('visibility', 'outward', 'viewpoint', 'input'), viewpoint=(x, y, z), fit_normals
    ('quadric', 'pca'), all_sheets (every neighbour, also those on a thin wall's far face).
    Returns a Curvature with .normals .k1 .k2 .d1 .d2 .spacing .status.
    """
    return _core._curvature(cloud, neighbours=neighbours, progress=progress, **options)


def features(cloud, *, progress=None, **options):
    """Ridge and valley lines (method.md B.1-B.8), as ``cloudcurves features`` extracts them.

    Keywords are the CLI's flags with underscores: sigma, bend, strength, ring=(inner, outer), axes,
    keep_outliers, no_denoise, noise, slice, min_line, min_branch, sharp, sharp_turn, no_close, junctions,
    no_place, no_trim, no_split_lands, keep_copies, keep_flat, keep_borders (the local mode's stages beyond
    the paper), the estimation flags of curvature() (smooth_sigma for the Gaussian width) and the drawing
    flags style, views, no_align, unit, scale (the defaults of illustration() for these lines). Returns
    FeatureLines: a sequence of FeatureLine (.type 'ridge' | 'valley', .sharp, .points (K, 3)
    world coordinates, .spline), with .report, .parameters and .to_json() (lines.json's text).
    """
    return _core._features(cloud, progress=progress, **options)


def illustration(cloud, lines, **options):
    """The SVG text of the line drawing of `lines` on `cloud` (method.md B.7).

    lines: the FeatureLines of features(cloud) (then the drawing is the CLI's illustration.svg),
    or any sequence of FeatureLine objects or (K, 3) arrays of world coordinates. Keywords: style
    ('lithic', 'analysis'), views ('front,back', ...), no_align, unit, scale (0: automatic).
    """
    return _core._illustration(cloud, lines, **options)
