#!/usr/bin/env bash
# Builds everything and runs the whole test suite (CTest + GoogleTest). The real-data tests use
# CGAL's point sets from Debian's libcgal-demo package, fetched into a cache by
# scripts/cgal_data.sh; without a package mirror they are skipped (and say so). Then the Python
# package: the README's install line into build/venv (reusing build/'s library), and pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DCLOUDCURVES_BUILD_TESTS=ON -DCLOUDCURVES_BUILD_BENCH=ON
if data=$(bash scripts/cgal_data.sh); then
  export CLOUDCURVES_CGAL_DATA_DIR="$data"
else
  echo "test.sh: CGAL data unavailable; the RealData tests will be skipped" >&2
fi
ctest --test-dir build --output-on-failure -j"$(nproc)"

# The Python package with Debian's python3 (not a pyenv or conda one on PATH, which lacks Debian's
# numpy and pybind11), built into build/ beside the C++ targets, then its tests against the CLI.
python=${PYTHON:-/usr/bin/python3}
"$python" -m venv --system-site-packages build/venv
CLOUDCURVES_BUILD_DIR=build build/venv/bin/pip install --no-build-isolation --no-deps -q .
CLOUDCURVES_CLI=build/bin/cloudcurves build/venv/bin/python -m pytest -q tests/python
