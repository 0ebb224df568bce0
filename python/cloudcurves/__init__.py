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
    Spline,
    set_thread_count,
    thread_count,
)

__version__ = _core.__version__

__all__ = [
    "Cloud", "Spline", "read_cloud", "write_cloud", "set_thread_count", "thread_count",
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
