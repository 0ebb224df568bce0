#!/usr/bin/env bash
# Builds everything and runs the whole test suite (CTest + GoogleTest). The real-data tests use
# CGAL's point sets from Debian's libcgal-demo package, fetched into a cache by
# scripts/cgal_data.sh; without a package mirror they are skipped (and say so).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DCLOUDCURVES_BUILD_TESTS=ON -DCLOUDCURVES_BUILD_BENCH=ON
if data=$(bash scripts/cgal_data.sh); then
  export CLOUDCURVES_CGAL_DATA_DIR="$data"
else
  echo "test.sh: CGAL data unavailable; the RealData tests will be skipped" >&2
fi
ctest --test-dir build --output-on-failure -j"$(nproc)"
