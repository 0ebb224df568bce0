#!/usr/bin/env python3
"""cc.features on an N-point numpy array against `cloudcurves features` on the same cloud.

Usage: python3 bench/python_features_bench.py [--points 1000000] [--repeats 3] [--cli build/bin/cloudcurves]

The cloud is the CLI's sample stone tool (`cloudcurves sample stone -n N`), written as a binary PLY;
Python gets it as a float64 numpy array (read_cloud(...).points), so both see the same cloud. The
CLI runs with --no-svg (cc.features draws nothing either) and its wall time includes reading the
PLY and writing ridges.obj, valleys.obj and lines.json; Python's includes cc.Cloud(array) and
cc.features. Prints a table of the median of the repeats and checks that the lines agree.
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
import numpy as np  # noqa: E402

try:
    import cloudcurves as cc  # installed (pip install .)
except ImportError:
    sys.path.insert(0, str(ROOT / "python"))  # or built in place (scripts/test.sh)
    import cloudcurves as cc


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cli", default=str(ROOT / "build" / "bin" / "cloudcurves"))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        ply = tmp / "stone.ply"
        subprocess.run([args.cli, "--quiet", "sample", "stone", "-n", str(args.points), "-o", str(ply)], check=True)
        points = cc.read_cloud(ply).points  # (N, 3) float64
        cli_times, py_times = [], []
        for r in range(args.repeats):
            out = tmp / f"out{r}"
            t0 = time.perf_counter()
            subprocess.run([args.cli, "--quiet", "features", str(ply), "-o", str(out), "--no-svg"], check=True)
            cli_times.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            lines = cc.features(cc.Cloud(points))
            py_times.append(time.perf_counter() - t0)
        want = json.loads((tmp / "out0" / "lines.json").read_text())["lines"]
        same = len(want) == len(lines) and all(
            np.array_equal(l.points, np.array(w["points"])) and l.type == w["type"] for l, w in zip(lines, want))
    cli_s, py_s = statistics.median(cli_times), statistics.median(py_times)
    cpu = platform.processor() or platform.machine()
    try:
        cpu = next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    print(f"machine: {cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}")
    print(f"cloud: sample stone, {args.points} points; {len(lines)} lines; median of {args.repeats}")
    print()
    print("| run | seconds (median) | all runs |")
    print("|---|---|---|")
    print(f"| `cloudcurves features --no-svg` (read PLY + features + write) | {cli_s:.2f} | "
          f"{', '.join(f'{t:.2f}' for t in cli_times)} |")
    print(f"| `cc.features(cc.Cloud(array))` | {py_s:.2f} | {', '.join(f'{t:.2f}' for t in py_times)} |")
    print(f"| Python / CLI | {py_s / cli_s:.3f} | |")
    print()
    print(f"lines identical to the CLI's lines.json: {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
