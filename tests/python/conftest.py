"""Shared fixtures of the Python tests: analytic clouds with known answers, the CLI to compare with."""
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def sphere(n=4000, radius=10.0, seed=1):
    """n points on a sphere of `radius` about the origin (fixed seed)."""
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3))
    return radius * v / np.linalg.norm(v, axis=1, keepdims=True)


def box(n=30000, size=(40.0, 30.0, 20.0), seed=2):
    """n points on the surface of an axis-aligned box centred at the origin: 12 sharp edges."""
    rng = np.random.default_rng(seed)
    a, b, c = size
    areas = np.array([b * c, b * c, a * c, a * c, a * b, a * b])
    face = rng.choice(6, size=n, p=areas / areas.sum())
    p = (rng.random((n, 3)) - 0.5) * np.array(size)
    axis = face // 2
    sign = np.where(face % 2 == 0, -0.5, 0.5)
    p[np.arange(n), axis] = sign * np.array(size)[axis]
    return p


@pytest.fixture(scope="session")
def cli():
    """The cloudcurves program: $CLOUDCURVES_CLI, build/bin/cloudcurves, or on PATH; else skip."""
    for candidate in (os.environ.get("CLOUDCURVES_CLI"), ROOT / "build" / "bin" / "cloudcurves", shutil.which("cloudcurves")):
        if candidate and Path(candidate).is_file():
            return str(candidate)
    pytest.skip("the cloudcurves CLI is not built (set CLOUDCURVES_CLI): no comparison with it")


def run_cli(cli, *args):
    result = subprocess.run([cli, "--quiet", *map(str, args)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return result
